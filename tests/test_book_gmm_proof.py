"""hirl.book.gmm_proof: the GMM proof sketch's checks and tables, on small cases.

The tests recompute what each function reports by another route (numpy's lstsq, the
random stream itself, plain loops over the components) and check the properties the
chapter reads off the data.
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hirl.book import gmm_proof as chapter  # noqa: E402

A = np.array([[0.9, 0.2, 0.0], [-0.1, 0.8, 0.1], [0.0, 0.3, 0.7]])
b = np.array([0.5, -1.0, 0.2])
A_TRUE = [0.9 * np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]]),
          np.diag([0.7, 0.95]), np.array([[0.8, 0.3], [0.0, 0.8]])]
CENTRES = [np.array([0.0, 0.0]), np.array([6.0, 0.0]), np.array([3.0, 5.0])]
SYSTEM = dict(n_demos=2, regime_steps=150, noise=0.3)


def test_simulate_linear_adds_the_seeded_unit_noise_to_the_affine_map():
    x = chapter.simulate_linear(A, b, 40, seed=7)
    assert x.shape == (41, 3) and np.all(x[0] == 0)
    w = x[1:] - x[:-1] @ A.T - b
    np.testing.assert_allclose(w, np.random.default_rng(7).standard_normal((40, 3)), atol=1e-12)
    with pytest.raises(ValueError, match="A must be square"):
        chapter.simulate_linear(A[:2], b, 5, 0)
    with pytest.raises(ValueError, match="b"):
        chapter.simulate_linear(A, b[:2], 5, 0)


def test_conditional_map_is_least_squares_seed_by_seed():
    gaps = chapter.conditional_vs_least_squares(A, b, 300, n_seeds=3, first_seed=2)
    assert len(gaps) == 3 and max(gaps) < 1e-10
    # the least-squares side, recomputed with numpy's solver on [x_t, 1]
    x = chapter.simulate_linear(A, b, 300, 2)
    K, c, _, _ = chapter.both_estimates(x)
    coef = np.linalg.lstsq(np.hstack([x[:-1], np.ones((300, 1))]), x[1:], rcond=None)[0]
    np.testing.assert_allclose(K, coef[:3].T, atol=1e-10)
    np.testing.assert_allclose(c, coef[3], atol=1e-10)


def test_convergence_table_rows_follow_sizes_and_entries_are_the_estimates_error():
    sizes = [400, 25, 1600]
    conv = chapter.convergence_table(A, b, sizes, n_seeds=3, first_seed=1)
    assert [r[0] for r in conv["rows"]] == sizes and conv["error"].shape == (3, 3)
    x = chapter.simulate_linear(A, b, 1600, 2)              # the second seed, one simulation of max(sizes)
    K = chapter.both_estimates(x[:26])[0]
    assert conv["error"][1, 1] == np.linalg.norm(K - A)
    for j, row in enumerate(conv["rows"]):
        assert row[1] == pytest.approx(conv["error"][:, j].mean()) and row[2] <= row[1] <= row[3]
    assert conv["rows"][2][1] < conv["rows"][0][1] < conv["rows"][1][1]   # more pairs, less error
    with pytest.raises(ValueError, match="sizes must list"):
        chapter.convergence_table(A, b, [], 2)


def test_homogeneous_coordinates_give_the_affine_map_about_the_centre():
    rng = np.random.default_rng(0)
    M = chapter.homogeneous(A_TRUE[0], CENTRES[2])
    for x in rng.normal(size=(4, 2)):
        np.testing.assert_allclose(M @ np.append(x, 1.0), np.append(CENTRES[2] + A_TRUE[0] @ (x - CENTRES[2]), 1.0))
    np.testing.assert_allclose(M @ np.append(CENTRES[2], 1.0), np.append(CENTRES[2], 1.0))  # a fixed point


def test_local_models_components_are_weighted_regressions_and_the_oracle_is_least_squares():
    rows, gm, data = chapter.local_models(100, A_TRUE, CENTRES, **SYSTEM)
    assert [r["component"] for r in rows] == [0, 1, 2] and gm.n_components == 3
    X = np.vstack([d[:-1, :2] for d in data.demonstrations])
    Y = np.vstack([d[1:, :2] for d in data.demonstrations])
    regime = np.concatenate([r[1:] for r in data.regimes])
    resp = gm.predict_proba(np.hstack([X, Y]))
    for r in rows:
        assert r["gap_wls"] < 1e-8                          # part 1, weighted
        mass = np.bincount(regime, weights=resp[:, r["component"]], minlength=3)
        assert r["regime"] == int(mass.argmax()) and r["purity"] == pytest.approx(mass.max() / mass.sum())
        i = r["regime"]
        coef = np.linalg.lstsq(np.hstack([X[regime == i], np.ones(((regime == i).sum(), 1))]), Y[regime == i],
                               rcond=None)[0]
        assert r["err_oracle"] == pytest.approx(np.linalg.norm(coef[:2].T - A_TRUE[i]), abs=1e-9)


def test_local_models_table_averages_components_per_simulation_then_over_simulations():
    loc = chapter.local_models_table(A_TRUE, CENTRES, n_seeds=2, first_seed=100, **SYSTEM)
    df = loc["components"]
    assert [r[0] for r in loc["rows"]] == [1, 2, 3] and len(df) == 6
    for row in loc["rows"]:
        per_seed = [np.mean([e for e, g, s in zip(df.err_mixture, df.regime, df.seed) if g == row[0] - 1 and s == seed])
                    for seed in (100, 101) if ((df.regime == row[0] - 1) & (df.seed == seed)).any()]
        assert row[1] == len(per_seed) and row[2] == pytest.approx(np.mean(per_seed))
    assert loc["ratios"] == [r[2] / r[5] for r in loc["rows"]]
    one = [sorted(df.regime[df.seed == s]) == [0, 1, 2] for s in (100, 101)]
    assert loc["one_per_regime"] == np.mean(one)
    with pytest.raises(ValueError, match="n_seeds must be a positive integer"):
        chapter.local_models_table(A_TRUE, CENTRES, n_seeds=0, **SYSTEM)


def test_plot_convergence_reference_line_has_slope_minus_one_half():
    sizes = [25, 100, 400]
    conv = chapter.convergence_table(A, b, sizes, n_seeds=2)
    fig, ax = plt.subplots()
    chapter.plot_convergence(ax, sizes, conv["ci"])
    mean_line, ref = ax.get_lines()
    np.testing.assert_array_equal(mean_line.get_ydata(), conv["ci"].mean)
    np.testing.assert_allclose(ref.get_ydata(), conv["ci"].mean[0] * np.array([1, 0.5, 0.25]))
    plt.close(fig)
