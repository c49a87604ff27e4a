"""hirl.irl: MaxEnt IRL against its definitions, brute force, and the peer irl-maxent."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.special import logsumexp

from hirl.augment import augment_mdp
from hirl.irl import (MaxEntIRL, cell_features, expected_state_visitation, fold_absorbing, local_features,
                      log_likelihood, logsumexp_rows, one_hot_states, per_progress, plain_features,
                      planned_outcomes, progress_features, soft_policy, soft_values)
from hirl.maxent_checks import (as_arrays, brute_force_maxent, causal_by_hand, cliff_corridor, cliff_walker,
                                deterministic_mdp, enumerate_trajectories, gradient_check, icy_world,
                                peer_visitation, random_mdp, room_problem)
from hirl.mdp import TabularMDP, expected_return, sample_trajectories, value_iteration

# --- the passes against their definitions --------------------------------------


def test_logsumexp_rows_matches_scipy():
    rng = np.random.default_rng(0)
    for A in (1, 4, 20):
        Q = rng.normal(scale=50, size=(30, A))
        Q[3] = -np.inf
        Q[4, 0] = 800.0  # would overflow without the shift
        np.testing.assert_allclose(logsumexp_rows(Q), logsumexp(Q, axis=1), rtol=1e-14, atol=0)


@pytest.mark.parametrize(
    "horizon, discount, variant, objective, ends",
    [
        (6, 1.0, "causal", "likelihood", "zero"),
        (6, 1.0, "causal", "feature_matching", "zero"),
        (6, 1.0, "trajectory", "likelihood", "zero"),
        (6, 0.9, "causal", "likelihood", "zero"),
        (6, 0.9, "causal", "feature_matching", "zero"),
        (None, 0.8, "causal", "likelihood", "zero"),
        (None, 0.8, "causal", "feature_matching", "zero"),
        (6, 0.9, "causal", "likelihood", "absorbing"),
        (6, 0.9, "causal", "feature_matching", "absorbing"),
        (None, 0.8, "causal", "likelihood", "absorbing"),
    ],
)
def test_gradient_matches_finite_differences(horizon, discount, variant, objective, ends):
    mdp, rng = random_mdp(S=5, A=3, horizon=horizon, discount=discount, terminal=(4,), seed=1)
    # demonstrations: some end in the terminal state, some at the horizon, some are cut short
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, rng.normal(size=(5, 3))), 9, rng=2,
                                    horizon=horizon or 7)
    st[0, 3:], ac[0, 2:] = -1, -1
    F = rng.normal(size=(5, 3, 4))  # state-action features
    theta = rng.normal(size=4)
    fd, g = gradient_check(mdp, F, st, ac, theta, variant=variant, objective=objective, ends=ends)
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("horizon, discount, objective",
                         [(6, 0.9, "likelihood"), (6, 0.9, "feature_matching"), (None, 0.8, "likelihood")])
def test_gradient_with_a_pinned_failure_matches_finite_differences(horizon, discount, objective):
    """State 4 is a failure whose reward is pinned to the worst live state's: the chain
    rule must carry its entry value's gradient to that state (unique here, so the
    likelihood is differentiable at theta)."""
    mdp, rng = random_mdp(S=5, A=3, horizon=horizon, discount=discount, terminal=(3, 4), seed=1)
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, rng.normal(size=(5, 3))), 9, rng=2,
                                    horizon=horizon or 7)
    F = rng.normal(size=(5, 3, 4))
    theta = rng.normal(size=4)
    m = (F @ theta).mean(axis=1)[:3]
    assert np.sort(m)[1] - np.sort(m)[0] > 1e-3  # one worst live state: no kink at theta
    kw = dict(variant="causal", objective=objective, ends="absorbing", failure_states=[4])
    fd, g = gradient_check(mdp, F, st, ac, theta, **kw)
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-7)
    # and the pin is used: the same fit with state 4's reward learned is another likelihood
    r = F @ theta
    assert abs(log_likelihood(mdp, r, st, ac, **kw)
               - log_likelihood(mdp, r, st, ac, variant="causal", objective=objective, ends="absorbing")) > 1e-6


def test_deterministic_dynamics_equal_brute_force_enumeration():
    """P(d | s0) ~ exp R(d): every variant's marginals and likelihoods equal enumeration."""
    mdp = deterministic_mdp()
    r = np.random.default_rng(3).normal(size=(4, 2))
    D, trajs, logp = brute_force_maxent(mdp, r)
    assert len(trajs) > 10
    for variant in ("causal", "trajectory", "2008"):
        Dv = expected_state_visitation(mdp, r, variant=variant, per_step=True)
        np.testing.assert_allclose(Dv, D, atol=1e-13)
    st, ac = as_arrays(trajs, mdp.horizon)
    for variant in ("causal", "trajectory"):
        ll = [log_likelihood(mdp, r, st[i:i + 1], ac[i:i + 1], variant=variant) for i in range(len(trajs))]
        np.testing.assert_allclose(ll, logp, atol=1e-12)
    # The distribution sums to one over every trajectory from each start.
    for s0 in (0, 1):
        mask = st[:, 0] == s0
        np.testing.assert_allclose(np.exp(logp[mask]).sum(), 1.0, rtol=1e-12)


def test_stochastic_dynamics_trajectory_is_exact_and_2008_is_not():
    """REPRODUCTION.md section 6 on a random 3-state, 2-action, 4-step MDP."""
    mdp, rng = random_mdp(S=3, A=2, horizon=4, terminal=(), seed=4)
    r = rng.normal(size=(3, 2))
    D, trajs, logp = brute_force_maxent(mdp, r)
    D_traj = expected_state_visitation(mdp, r, variant="trajectory", per_step=True)
    np.testing.assert_allclose(D_traj, D, atol=1e-13)
    D_2008 = expected_state_visitation(mdp, r, variant="2008", per_step=True)
    assert np.abs(D_2008.sum(0) - D.sum(0)).sum() > 0.1  # the published pass is not the marginal
    # log P(d | s0) minus the dynamics' log-probabilities, for every enumerated trajectory
    st, ac = as_arrays(trajs, 4)
    P = mdp.dense()
    for i, (s, a, w) in enumerate(trajs):
        log_dyn = sum(np.log(P[s[t], a[t], s[t + 1]]) for t in range(len(a)))
        ll = log_likelihood(mdp, r, st[i:i + 1], ac[i:i + 1], variant="trajectory")
        assert ll + log_dyn == pytest.approx(logp[i], abs=1e-12)


def test_causal_variant_matches_its_definition_on_stochastic_dynamics():
    mdp, rng = random_mdp(S=4, A=3, horizon=4, terminal=(3,), seed=5)
    r = rng.normal(size=(4, 3))
    V, pi = causal_by_hand(mdp, r)
    sv = soft_values(mdp, r)
    np.testing.assert_allclose(sv.V[:, ~mdp.terminal], V[:, ~mdp.terminal], atol=1e-13)
    np.testing.assert_allclose(sv.policy()[:, ~mdp.terminal], pi[:, ~mdp.terminal], atol=1e-13)
    # visitation = marginal of P(d) = p0 prod pi_t(a|s) P(s'|s,a), enumerated
    trajs = enumerate_trajectories(mdp)
    D = np.zeros((5, 4))
    st, ac = as_arrays(trajs, 4)
    ll_by_hand = []
    for (s, a, w) in trajs:
        p = w * np.prod([pi[t, s[t], a[t]] for t in range(len(a))])
        for t, x in enumerate(s):
            D[t, x] += p
        ll_by_hand.append(sum(np.log(pi[t, s[t], a[t]]) for t in range(len(a))))
    np.testing.assert_allclose(expected_state_visitation(mdp, r, per_step=True), D, atol=1e-13)
    # the likelihood of demonstrations is sum_t log pi_t(a_t | s_t)
    pick = np.arange(0, len(trajs), 7)
    np.testing.assert_allclose(log_likelihood(mdp, r, st[pick], ac[pick]),
                               np.mean(np.array(ll_by_hand)[pick]), atol=1e-12)


def test_feature_matching_holds_at_the_optimum():
    mdp, rng = random_mdp(S=5, A=2, horizon=6, terminal=(4,), seed=6)
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, rng.normal(size=(5, 2))), 60, rng=7)
    F = rng.normal(size=(5, 3))
    est = MaxEntIRL(objective="feature_matching", tol=1e-10).fit(mdp, F, st, ac)
    np.testing.assert_allclose(est.expected_features_, est.empirical_features_, atol=1e-7)
    # ... and equals feature counts of the fitted reward's visitation from the demos' starts
    p0 = np.bincount(st[:, 0], minlength=5) / len(st)
    D = expected_state_visitation(mdp, est.reward_, initial=p0, state_action=True)
    np.testing.assert_allclose(F.T @ D.sum(1), est.empirical_features_, atol=1e-7)


# --- episode ends: absorbing success and failure ------------------------------


def _cliff_demos(n=20, eps=0.1, seed=0):
    mdp, succ, fail = cliff_corridor()
    st, ac, _ = sample_trajectories(mdp, cliff_walker(mdp.n_states, eps), n, rng=seed)
    return mdp, succ, fail, st, ac


def test_fold_absorbing_equals_an_absorbing_state_that_keeps_paying():
    """Written out: make the terminal states ordinary self-looping states that keep
    collecting their reward; the optimal Q of the folded reward with terminal value 0
    must equal that MDP's Q on every non-terminal state."""
    mdp, rng = random_mdp(S=6, A=3, horizon=None, discount=0.85, terminal=(4, 5), seed=11)
    r = rng.normal(size=(6, 3))
    r[4:] = r[4:].mean(axis=1, keepdims=True)  # an absorbing state has no choice to make
    P = mdp.dense().copy()
    P[4:] = 0.0
    P[4, :, 4] = P[5, :, 5] = 1.0
    forever = TabularMDP.create(P, mdp.initial, horizon=None, discount=0.85,
                                terminal=np.zeros(6, dtype=bool))
    _, Q_forever, _ = value_iteration(forever, r, tol=1e-13)
    _, Q_fold, _ = value_iteration(mdp, fold_absorbing(mdp, r), tol=1e-13)
    np.testing.assert_allclose(Q_fold[:4], Q_forever[:4], atol=1e-9)


def test_constant_shift_is_a_symmetry_of_the_absorbing_likelihood_only():
    """Infinite horizon: r + c changes every trajectory's value by c / (1 - gamma) when the
    ends are absorbing, so the likelihood is unchanged; with ends worth 0 and
    demonstrations of different lengths it is not."""
    mdp, succ, fail, st, ac = _cliff_demos()
    inf = mdp.with_horizon(None, 0.9)
    r = np.random.default_rng(3).normal(size=mdp.n_states)
    for c in (-2.0, 1.5):
        assert log_likelihood(inf, r + c, st, ac, ends="absorbing") == pytest.approx(
            log_likelihood(inf, r, st, ac, ends="absorbing"), abs=1e-9)
        assert abs(log_likelihood(inf, r + c, st, ac) - log_likelihood(inf, r, st, ac)) > 0.1


def test_shifting_a_learned_reward_changes_the_planned_success_only_with_ends_worth_zero():
    """REPRODUCTION.md section 7: with absorbing success and failure the offset MaxEnt
    leaves free no longer decides whether the optimum crashes, hovers or succeeds."""
    mdp, succ, fail, st, ac = _cliff_demos()
    shifts = (-2.0, -0.5, 0.0, 0.5, 2.0)

    def planned(ends):
        est = MaxEntIRL(l2=0.1, ends=ends).fit(mdp, one_hot_states(mdp.n_states), st, ac)
        return [planned_outcomes(mdp, est.reward_ + c, [succ], discount=0.9, horizon=30, ends=ends)
                for c in shifts]

    new = planned("absorbing")
    assert len({round(o["success"], 12) for o in new}) == 1
    assert new[0]["success"] > 0.5  # and the invariant optimum does the task
    old = [o["success"] for o in planned("zero")]
    assert max(old) - min(old) > 0.1


def test_a_pinned_failure_is_not_learned_and_keeps_the_shift_symmetry():
    """failure_states: the failure pays the worst live state's reward whatever its own
    reward or features say; adding a constant to every reward still changes no
    likelihood (the pin moves with it), and the fit leaves the failure's parameter at 0."""
    mdp, succ, fail, st, ac = _cliff_demos()
    inf = mdp.with_horizon(None, 0.9)
    kw = dict(ends="absorbing", failure_states=[fail])
    r = np.random.default_rng(3).normal(size=mdp.n_states)
    ll = log_likelihood(inf, r, st, ac, **kw)
    r2 = r.copy()
    r2[fail] += 5.0  # its own reward is never used
    assert log_likelihood(inf, r2, st, ac, **kw) == pytest.approx(ll, abs=1e-12)
    for c in (-2.0, 1.5):
        assert log_likelihood(inf, r + c, st, ac, **kw) == pytest.approx(ll, abs=1e-9)
    est = MaxEntIRL(l2=0.1, **kw).fit(mdp, one_hot_states(mdp.n_states), st, ac)
    assert est.theta_[fail] == 0.0
    live = ~mdp.terminal
    assert est.reward_[fail] == est.reward_[live].min()


def test_the_optimum_of_a_pinned_failure_fit_does_what_the_true_reward_does():
    """The cliff corridor with risky steps: in cells 1-4 walking right risks a fall (0.3),
    walking left does not, "jump" falls at once, and the expert walks right to the goal;
    only demonstrations that reached it are kept, as the parking demonstrator's. Pinned
    to the worst live state's reward, the fall is never worth a jump (a pin to the best
    state's would make jumping at once optimal): the fitted reward's optimum has the
    outcomes of the success reward's own optimum."""
    mdp, succ, fail = cliff_corridor(n_cells=6, slip=0.0)
    P = mdp.dense().copy()
    for c in range(1, 5):
        P[c, 1] = 0.0
        P[c, 1, c + 1], P[c, 1, fail] = 0.7, 0.3
    risky = TabularMDP.create(P, mdp.initial, horizon=30, discount=0.9, terminal=mdp.terminal)
    st, ac, _ = sample_trajectories(risky, np.tile([0.1, 0.85, 0.05], (mdp.n_states, 1)), 400, rng=0)
    keep = np.any(st == succ, axis=1)
    st, ac = st[keep], ac[keep]
    pinned = MaxEntIRL(l2=0.1, ends="absorbing", failure_states=[fail]).fit(
        risky, one_hot_states(mdp.n_states), st, ac)
    plan = dict(discount=0.9, horizon=30, ends="absorbing")
    true = planned_outcomes(risky, np.eye(mdp.n_states)[succ] * 0.1, [succ], **plan)
    out = planned_outcomes(risky, pinned.reward_, [succ], **plan)
    assert out["success"] == pytest.approx(true["success"], abs=1e-12)
    assert out["failure"] == pytest.approx(true["failure"], abs=1e-12)
    best = pinned.reward_.copy()
    best[fail] = best[~mdp.terminal].max()
    assert planned_outcomes(risky, best, [succ], **plan)["failure"] == pytest.approx(1.0)
    assert pinned.reward_[fail] < pinned.reward_[succ]


def test_failure_states_are_checked():
    mdp, succ, fail, st, ac = _cliff_demos()
    F = one_hot_states(mdp.n_states)
    with pytest.raises(ValueError, match="needs ends='absorbing'"):
        MaxEntIRL(failure_states=[fail]).fit(mdp, F, st, ac)
    with pytest.raises(ValueError, match="must be terminal states"):
        MaxEntIRL(ends="absorbing", failure_states=[0]).fit(mdp, F, st, ac)
    with pytest.raises(ValueError, match="must lie in"):
        MaxEntIRL(ends="absorbing", failure_states=[mdp.n_states]).fit(mdp, F, st, ac)
    with pytest.raises(ValueError, match="is empty"):
        log_likelihood(mdp, np.zeros(mdp.n_states), st, ac, ends="absorbing", failure_states=[])
    with pytest.raises(ValueError, match="mask must have shape"):
        log_likelihood(mdp, np.zeros(mdp.n_states), st, ac, ends="absorbing", failure_states=np.ones(3, bool))


def test_planned_outcomes_of_the_true_reward_by_hand():
    """Paying 1 on success only, the optimum always walks right; from the first cell
    it reaches success in n steps unless a slip jumps off the cliff on the way: a
    chain whose outcome probabilities are computed here by their recursion."""
    n, slip = 4, 0.2
    mdp, succ, fail = cliff_corridor(n_cells=n, slip=slip)
    out = planned_outcomes(mdp, fold_absorbing(mdp, np.eye(mdp.n_states)[succ] * 0.1), [succ],
                           discount=0.9, horizon=200)
    # walking right: P(right) = 1 - slip + slip/3, P(left) = P(jump) = slip/3
    pr, pl, pj = 1 - 2 * slip / 3, slip / 3, slip / 3
    # x_c = P(success | cell c): x_c = pr x_{c+1} + pl x_{max(c-1,0)}, x_n = 1 (jump: 0)
    M = np.zeros((n, n))
    b = np.zeros(n)
    for c in range(n):
        M[c, c] += 1
        M[c, max(c - 1, 0)] -= pl
        if c + 1 < n:
            M[c, c + 1] -= pr
        else:
            b[c] = pr
    x = np.linalg.solve(M, b)
    assert out["success"] == pytest.approx(x[0], abs=1e-9)
    assert out["success"] + out["failure"] + out["neither"] == pytest.approx(1.0, abs=1e-12)
    assert out["neither"] < 1e-9


# --- recovering a known reward --------------------------------------------------

@pytest.mark.parametrize("noise, variant", [(0.1, "causal"), (0.0, "trajectory")])
def test_fit_recovers_a_reward_with_the_same_optimal_policy(noise, variant):
    mdp, F, theta = room_problem(noise)
    r_true = F @ theta
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, r_true, variant), 300, rng=0)
    est = MaxEntIRL(variant=variant).fit(mdp, F, st, ac)
    assert est.result_.success
    _, _, pi_true = value_iteration(mdp, r_true)
    _, _, pi_fit = value_iteration(mdp, est.reward_)
    live = ~mdp.terminal
    assert np.mean(pi_fit[0][live] == pi_true[0][live]) >= 0.95
    best = expected_return(mdp, pi_true, r_true)
    assert expected_return(mdp, pi_fit, r_true) >= best - 0.01 * abs(best)


def test_causal_and_trajectory_fits_agree_under_deterministic_dynamics():
    mdp, F, theta = room_problem(0.0)
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, F @ theta), 50, rng=1)
    a = MaxEntIRL(variant="causal", tol=1e-9).fit(mdp, F, st, ac)
    b = MaxEntIRL(variant="trajectory", tol=1e-9).fit(mdp, F, st, ac)
    c = MaxEntIRL(variant="causal", objective="feature_matching", tol=1e-9).fit(mdp, F, st, ac)
    np.testing.assert_allclose(a.theta_, b.theta_, atol=1e-5)
    np.testing.assert_allclose(a.theta_, c.theta_, atol=1e-5)
    assert a.log_likelihood_ == pytest.approx(b.log_likelihood_, abs=1e-9)


# --- the independent implementation irl-maxent ----------------------------------


@pytest.fixture
def peer_world():
    pytest.importorskip("irl_maxent")
    return icy_world(5, slip=0.2, seed=8)


def test_same_visitation_as_irl_maxent_2008(peer_world):
    """Ziebart 2008's Algorithm 1 as irl-maxent implements it, on its own stochastic grid
    (the conventions are reconciled in :func:`hirl.maxent_checks.peer_visitation`); our
    horizon is long enough (200) that no mass is left."""
    world, P, term, p0, r = peer_world
    d_peer = peer_visitation(world, p0, r, "2008")
    mdp = TabularMDP.create(P, p0, horizon=200, terminal=term)
    d = expected_state_visitation(mdp, r, variant="2008", discounted=False)
    np.testing.assert_allclose(d, d_peer, atol=1e-6)
    assert np.max(np.abs(d - d_peer)) < 1e-10


def test_same_visitation_as_irl_maxent_causal(peer_world):
    """Maximum causal entropy, discounted, as irl-maxent implements it (Ziebart 2010)."""
    world, P, term, p0, r = peer_world
    g = 0.9
    d_peer = peer_visitation(world, p0, r, "causal", discount=g)
    assert not hasattr(np, "float")  # the alias irl-maxent needs is gone again
    mdp = TabularMDP.create(P, p0, horizon=None, discount=g, terminal=term)
    d = expected_state_visitation(mdp, r, discounted=False)
    np.testing.assert_allclose(d, d_peer, atol=1e-6)
    assert np.max(np.abs(d - d_peer)) < 1e-9


def test_gradient_check_catches_a_wrong_gradient(monkeypatch):
    """The oracle can fail: a gradient scaled by 1.01 is told apart from the true one."""
    import hirl.irl as irl

    mdp, rng = random_mdp(S=4, A=2, horizon=4, terminal=(3,), seed=2)
    st, ac, _ = sample_trajectories(mdp, np.full((4, 2), 0.5), 6, rng=0)
    F, theta = rng.normal(size=(4, 2, 3)), rng.normal(size=3)
    fd, g = gradient_check(mdp, F, st, ac, theta)
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-7)
    true = irl.log_likelihood
    monkeypatch.setattr(irl, "log_likelihood", lambda *a, return_grad=False, **k: (
        (lambda v: (v[0], 1.01 * v[1]))(true(*a, return_grad=True, **k)) if return_grad else true(*a, **k)))
    fd, g = gradient_check(mdp, F, st, ac, theta)
    assert np.max(np.abs(g - fd)) > 1e-4


# --- segment features over the augmented MDP ------------------------------------


def test_reward_variants_over_the_augmented_mdp():
    mdp, rng = random_mdp(S=4, A=2, horizon=3, terminal=(), seed=9)
    R = np.array([[0, 1, 0, 0], [0, 0, 1, 0]], dtype=bool)
    aug = augment_mdp(mdp, R)
    F = rng.normal(size=(4, 3))
    for base in (F, sp.csr_array(F)):
        plain = plain_features(aug, base)
        prog = progress_features(aug, base)
        loc = local_features(aug, base)
        dense = [x.toarray() if sp.issparse(x) else x for x in (plain, prog, loc)]
        assert [d.shape for d in dense] == [(12, 3), (12, 5), (12, 9)]
        theta_f, theta_s = rng.normal(size=3), rng.normal(size=2)
        v = aug.progress_bits()
        # the paper's f^T theta_f + v^T theta_s
        np.testing.assert_allclose(dense[1] @ np.r_[theta_f, theta_s],
                                   F[aug.base_state] @ theta_f + v @ theta_s)
        # per-progress copies: reward of progress j is f^T theta_j
        thetas = rng.normal(size=(3, 3))
        rew = dense[2] @ thetas.ravel()
        for j in range(3):
            np.testing.assert_allclose(rew[aug.progress == j], F @ thetas[j])
        # per_progress reads the same blocks without knowing the layout
        np.testing.assert_allclose(per_progress(aug, rew), thetas @ F.T, atol=1e-13)
        np.testing.assert_allclose(dense[0], F[aug.base_state])
    assert np.array_equal(per_progress(aug, np.arange(12))[:, 2], aug.index(2, np.arange(3)))
    with pytest.raises(ValueError, match=r"one entry per augmented state, shape \(12,\), got \(4,\)"):
        per_progress(aug, np.zeros(4))


def test_ten_to_the_five_states_run_on_sparse_matrices():
    """10^5 augmented states, one-hot features per progress value: a pass takes seconds."""
    n = 100
    S, A = n * n, 4
    rc = np.stack(np.divmod(np.arange(S), n), axis=1)[:, None] + np.array([[-1, 0], [1, 0], [0, -1], [0, 1]])
    nxt = np.clip(rc, 0, n - 1)
    P = sp.csr_array((np.full(S * A, 0.9), (np.arange(S * A), (nxt[..., 0] * n + nxt[..., 1]).ravel())),
                     shape=(S * A, S)) + sp.csr_array(
        (np.full(S * A, 0.1), (np.arange(S * A), np.repeat(np.arange(S), A))), shape=(S * A, S))
    p0 = np.zeros(S)
    p0[0] = 1.0
    base = TabularMDP.create(P, p0, horizon=8, n_actions=A)
    R = np.zeros((9, S), dtype=bool)
    R[np.arange(9), [1, 2, 3, 103, 203, 204, 205, 305, 405]] = True
    aug = augment_mdp(base, R)
    assert aug.mdp.n_states == 100_000
    feats = local_features(aug, one_hot_states(S))  # 10^5 sparse features
    st, ac, _ = sample_trajectories(aug.mdp, np.full((aug.mdp.n_states, A), 0.25), 3, rng=0)
    theta = np.zeros(feats.shape[1])
    v, g = log_likelihood(aug.mdp, -np.ones(aug.mdp.n_states), st, ac, return_grad=True)
    assert np.isfinite(v) and g.shape == (100_000, 4)
    D = expected_state_visitation(aug.mdp, feats @ theta)
    assert D.sum() == pytest.approx(9.0)  # 9 states visited per episode, T + 1 with T = 8


# --- bad input --------------------------------------------------------------------


def test_bad_input_raises_clear_errors():
    mdp, rng = random_mdp(S=4, A=2, horizon=4, terminal=(3,), seed=10)
    st, ac, _ = sample_trajectories(mdp, np.full((4, 2), 0.5), 5, rng=0)
    F = rng.normal(size=(4, 2))
    with pytest.raises(ValueError, match="features have 5 rows, expected 4"):
        MaxEntIRL().fit(mdp, rng.normal(size=(5, 2)), st, ac)
    with pytest.raises(ValueError, match="features contain NaN"):
        MaxEntIRL().fit(mdp, np.where(np.eye(4, 2) > 0, np.nan, F), st, ac)
    bad = st.copy()
    bad[1, 1] = 7
    with pytest.raises(ValueError, match="leave the state space: state 7 in demonstration 1"):
        MaxEntIRL().fit(mdp, F, bad, ac)
    with pytest.raises(ValueError, match="action 5"):
        MaxEntIRL().fit(mdp, F, st, np.where(ac >= 0, 5, ac))
    with pytest.raises(ValueError, match=r"states \(N, T\+1\) and actions \(N, T\)"):
        MaxEntIRL().fit(mdp, F, st[:, :-1], ac)
    # a transition the dynamics cannot make (0 -a=0-> 1 is the only move)
    det = deterministic_mdp()
    with pytest.raises(ValueError, match=r"probability 0 under the MDP at step 0: s=0, a=0 -> s'=2"):
        log_likelihood(det, np.zeros(4), np.array([[0, 2, -1]]), np.array([[0, -1]]))
    with pytest.raises(ValueError, match="continues after entering terminal state 3"):
        log_likelihood(det, np.zeros(4), np.array([[0, 1, 3, 3]]), np.array([[0, 1, 0]]))
    with pytest.raises(ValueError, match="2008"):
        MaxEntIRL(variant="2008").fit(mdp, F, st, ac)
    with pytest.raises(ValueError, match="variant must be one of"):
        MaxEntIRL(variant="maxent").fit(mdp, F, st, ac)
    with pytest.raises(ValueError, match="discount 1"):
        expected_state_visitation(mdp.with_horizon(None, 0.9), np.zeros(4), variant="trajectory")


def test_non_stochastic_transitions_and_zero_horizon_are_rejected():
    P = np.full((3, 2, 3), 0.3)  # rows sum to 0.9
    with pytest.raises(ValueError, match="sum to 1"):
        TabularMDP.create(P, [1, 0, 0], horizon=3)
    with pytest.raises(ValueError, match="horizon must be a positive integer"):
        TabularMDP.create(np.full((3, 2, 3), 1 / 3), [1, 0, 0], horizon=0)
    # A TabularMDP assembled by hand bypasses create(); the IRL entry points check again.
    good = TabularMDP.create(np.full((3, 2, 3), 1 / 3), [1, 0, 0], horizon=3)
    raw = TabularMDP(sp.csr_array(P.reshape(6, 3)), good.initial, 3, 2, 3, 1.0, good.terminal)
    with pytest.raises(ValueError, match="not stochastic"):
        expected_state_visitation(raw, np.zeros(3))
    zero = TabularMDP(good.P, good.initial, 3, 2, 0, 1.0, good.terminal)
    with pytest.raises(ValueError, match="horizon must be a positive integer"):
        expected_state_visitation(zero, np.zeros(3))
    with pytest.raises(ValueError, match="reward has shape"):
        expected_state_visitation(good, np.zeros(4))


@pytest.mark.parametrize("variant", ["causal", "trajectory"])
def test_long_horizon_passes_equal_a_plain_recursion(variant):
    """The compiled passes (which copy V once it stops changing) against a numpy loop."""
    mdp, F, theta = room_problem(0.1)
    mdp = mdp.with_horizon(120)
    r = F @ theta - 2.0  # costly enough that the soft values converge (log 4 < 2.7)
    sv = soft_values(mdp, r, variant)
    assert 0 <= sv.stationary_until < 100  # the shortcut was taken
    R = np.repeat(r[:, None], 4, axis=1)
    for t in range(mdp.horizon):
        q = sv.problem.q_from(R, sv.V[t + 1])[0]
        np.testing.assert_allclose(sv.V[t], logsumexp_rows(q), rtol=1e-13, atol=1e-13)
    pi = sv.policy()
    P = mdp.dense()
    D = np.zeros((mdp.horizon + 1, mdp.n_states))
    D[0] = mdp.initial
    for t in range(mdp.horizon):
        rho = (D[t] * ~mdp.terminal)[:, None] * pi[t]
        if variant == "trajectory":  # tilted transitions
            Vm = np.where(mdp.terminal, 0.0, sv.V[t + 1])
            tilt = P * np.exp(Vm)[None, None, :]
            tilt /= tilt.sum(axis=2, keepdims=True)
            D[t + 1] = np.einsum("sa,sax->x", rho, tilt)
        else:
            D[t + 1] = np.einsum("sa,sax->x", rho, P)
    np.testing.assert_allclose(expected_state_visitation(mdp, r, variant=variant, per_step=True), D,
                               atol=1e-12)


def test_cell_features_put_the_cells_first_and_one_indicator_per_outcome_last():
    centres = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 1.0]])
    np.testing.assert_array_equal(cell_features(centres).toarray(), np.eye(5))  # the tabular ablation
    F = cell_features(centres, lambda X: np.c_[X, X.sum(axis=1)]).toarray()
    expected = np.zeros((5, 5))
    expected[:3, :3] = np.c_[centres, centres.sum(axis=1)]
    expected[3, 3] = expected[4, 4] = 1.0
    np.testing.assert_array_equal(F, expected)

    class TwoBins:  # a feature map with active(): which half of [0, 1] x falls in
        n_features = 2

        def active(self, x):
            return np.array([int(x[0] >= 0.5)]), np.array([1.0])

    F = cell_features(centres, TwoBins(), n_outcomes=1).toarray()
    np.testing.assert_array_equal(F, [[1, 0, 0], [0, 1, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="feature_map returned shape"):
        cell_features(centres, lambda X: np.ones((2, 2)))
    with pytest.raises(TypeError, match="feature_map"):
        cell_features(centres, "tiles")


def test_bad_ends_are_named():
    mdp, succ, fail, st, ac = _cliff_demos(n=3)
    with pytest.raises(ValueError, match="ends must be one of"):
        MaxEntIRL(ends="forever").fit(mdp, one_hot_states(mdp.n_states), st, ac)
    with pytest.raises(ValueError, match="needs a discount < 1"):
        log_likelihood(mdp.with_horizon(30, 1.0), np.zeros(mdp.n_states), st, ac, ends="absorbing")
    with pytest.raises(ValueError, match="every success state must be terminal"):
        planned_outcomes(mdp, np.zeros(mdp.n_states), [0], discount=0.9, horizon=5)


# --- the fit's passes on the reachable states only ---------------------------------


def _fit_pieces(mdp, states, actions, variant="causal", objective="likelihood", ends="zero"):
    import hirl.irl as I

    prob = I._Problem(mdp, variant, ends)
    demos = I.Demonstrations(states, actions).check_on(mdp)
    return I, prob, demos, I._sources(prob, demos, objective)


def test_needed_states_are_the_sets_a_forward_pass_can_reach():
    """N_0 = the states where sources enter at step 0, N_{t+1} = N_t, the live successors'
    targets and the sources entering at t + 1: written out with dense matrices here."""
    mdp, _, _ = cliff_corridor(n_cells=20, slip=0.1, horizon=12)
    rng = np.random.default_rng(0)
    st, ac, _ = sample_trajectories(mdp, cliff_walker(mdp.n_states, 0.3), 4, rng=rng)
    I, prob, demos, src = _fit_pieces(mdp, st, ac)
    order, count = I._needed_states(prob, src)
    reach = (mdp.dense().sum(axis=1) > 0) & ~mdp.terminal[:, None]  # (S, S'): s -> s' by some action
    S, T = mdp.n_states, mdp.horizon
    entering = src.toarray() != 0
    N = entering[0].copy()
    for t in range(T + 1):
        if t > 0:
            N = N | (N @ reach) | entering[t]
        assert set(order[:count[t]].tolist()) == set(np.flatnonzero(N).tolist()), t
    assert count[0] < count[T] < S  # the corridor is long: the sets are partial, and grow
    # every state the forward pass puts mass on is in the set of its step
    sv, _ = I._backward(prob, prob.fold(np.zeros((S, 3))))
    D_t = I._forward(sv, src, per_step=True)[2]
    for t in range(T + 1):
        assert set(np.flatnonzero(D_t[t]).tolist()) <= set(order[:count[t]].tolist())


@pytest.mark.parametrize("variant, objective, ends, horizon", [
    ("causal", "likelihood", "absorbing", 12),
    ("causal", "feature_matching", "zero", 12),
    ("trajectory", "likelihood", "zero", 12),
    ("causal", "likelihood", "zero", 200),   # long: the fixed-point shortcut fires on the sets
    ("trajectory", "likelihood", "zero", 200),
])
def test_fit_objective_on_the_needed_states_equals_the_full_pass_bit_for_bit(variant, objective, ends, horizon):
    """The fit's backward pass computes V on the reachable sets only; its value and
    gradient must be the full pass's, bit for bit (not merely close)."""
    discount = 1.0 if variant == "trajectory" or ends == "zero" and horizon == 200 else 0.9
    mdp, _, _ = cliff_corridor(n_cells=20, slip=0.1, horizon=horizon, discount=discount)
    rng = np.random.default_rng(1)
    st, ac, _ = sample_trajectories(mdp, cliff_walker(mdp.n_states, 0.3), 5, rng=rng, horizon=min(horizon, 15))
    st[0, 4:], ac[0, 3:] = -1, -1  # one demonstration cut short
    I, prob, demos, src = _fit_pieces(mdp, st, ac, variant, objective, ends)
    r = rng.normal(size=(mdp.n_states, 3)) - 2.0  # costly: values converge (and the shortcut fires) when long
    needed = I._needed_states(prob, src)
    full = I._all_states(prob)
    assert needed[1][0] < mdp.n_states  # the restriction is real
    v_n, g_n = I._objective(prob, r, demos, objective, src=src, needed=needed)
    v_f, g_f = I._objective(prob, r, demos, objective, src=src, needed=full)
    assert np.float64(v_n).tobytes() == np.float64(v_f).tobytes()
    assert g_n.tobytes() == g_f.tobytes()
    sv, _ = I._backward(prob, prob.fold(r), needed=needed)
    sv_f, _ = I._backward(prob, prob.fold(r), needed=full)
    if horizon == 200:
        assert 0 <= sv.stationary_until and 0 <= sv_f.stationary_until
    inside = np.zeros_like(sv.V, dtype=bool)  # V agrees wherever it was computed
    for t in range(horizon + 1):
        inside[t, needed[0][:needed[1][t]]] = True
    assert sv.V[inside].tobytes() == sv_f.V[inside].tobytes()


def test_fit_attributes_equal_a_fresh_evaluation_at_the_fitted_theta():
    """The fit reuses its last evaluation at the optimum instead of a new pass: the
    attributes must be what a new pass at theta_ gives."""
    mdp, F, theta = room_problem(0.1)
    rng = np.random.default_rng(3)
    st, ac, _ = sample_trajectories(mdp, soft_policy(mdp, F @ theta), 20, rng=rng)
    est = MaxEntIRL(l2=0.01).fit(mdp, F, st, ac)
    value, g_r = log_likelihood(mdp, est.reward_, st, ac, return_grad=True)
    assert np.float64(value).tobytes() == np.float64(est.log_likelihood_).tobytes()
    np.testing.assert_array_equal(est.empirical_features_ - F.T @ g_r.sum(axis=1), est.expected_features_)
