"""The package's one seed derivation (hirl.streams): episode seeds, sub-seeds, stream states."""

from __future__ import annotations

import numpy as np
import pytest

from hirl.streams import episode_seeds, seed_streams, sub_seed


@pytest.mark.parametrize("seed", [0, 7, 2**40 + 3])
def test_episode_seeds_are_a_prefix_of_longer_requests(seed):
    # 5 demonstrations must be the first 5 of 25: the first m seeds do not depend on n
    longest = episode_seeds(seed, 50)
    for m in (0, 1, 5, 25, 49):
        assert episode_seeds(seed, m) == longest[:m]


def test_episode_seeds_are_the_words_of_the_seed_sequence():
    # the derivation itself, pinned: a change here changes every chapter's episodes
    words = np.random.SeedSequence(123).generate_state(4, np.uint32)
    assert episode_seeds(123, 4) == [int(w) for w in words]
    assert episode_seeds(7, 3) == [2083679832, 3939563265, 4185785210]


def test_episode_seeds_are_python_ints_and_distinct():
    s = episode_seeds(5, 200)
    # gymnasium's reset(seed=...) refuses numpy integers
    assert all(type(x) is int and 0 <= x < 2**32 for x in s)
    assert len(set(s)) == 200
    assert set(s).isdisjoint(episode_seeds(6, 200))  # another seed, other episodes


def test_sub_seed_is_the_first_word_of_the_keyed_sequence():
    assert sub_seed(9, 1) == int(np.random.SeedSequence([9, 1]).generate_state(1)[0])
    assert sub_seed(9, 1, 4) == int(np.random.SeedSequence([9, 1, 4]).generate_state(1)[0])
    assert sub_seed(9) == episode_seeds(9, 1)[0]  # no key: the run's own first word
    assert len({sub_seed(9, k) for k in range(4)}) == 4  # each purpose its own seed
    # SeedSequence pads its entropy with zeros, so trailing zero keys are invisible:
    # documented in sub_seed, pinned here so that nobody relies on key 0 being new
    assert sub_seed(9, 0) == sub_seed(9, 0, 0) == sub_seed(9)
    assert sub_seed(9, 0, 1) != sub_seed(9, 1)
    assert sub_seed(9, 1) != sub_seed(1, 9)  # the key is not symmetric with the seed
    assert type(sub_seed(9, 1)) is int


def test_seed_streams_share_the_derivation_of_sub_seed():
    # same SeedSequence, 64-bit word: its low half is the 32-bit sub-seed
    st = seed_streams([3, 11], 2)
    assert st.dtype == np.uint64
    assert [int(x) & 0xFFFFFFFF for x in st] == [sub_seed(3, 2), sub_seed(11, 2)]
    assert [int(x) & 0xFFFFFFFF for x in seed_streams([3])] == [sub_seed(3)]


@pytest.mark.parametrize("call, match", [
    (lambda: episode_seeds(1, -1), "number of episodes n must be"),
    (lambda: episode_seeds(1, 2.5), "number of episodes n must be"),
    (lambda: episode_seeds(1.5, 2), "seed must be"),
    (lambda: episode_seeds(-3, 2), "seed must be a non-negative integer, got -3"),
    (lambda: sub_seed(1, -2), r"key\[0\] must be"),
    (lambda: sub_seed(1, 0, "a"), r"key\[1\] must be"),
    (lambda: seed_streams([1], -1), r"key\[0\] must be"),
])
def test_bad_seeds_and_keys_are_named(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


# --- the numpy generators: each equals the derivation it replaced, bit for bit ----------

def _same_stream(a: np.random.Generator, b: np.random.Generator) -> bool:
    # the generator state and the draws: equal states give equal streams for ever
    return (a.bit_generator.state == b.bit_generator.state
            and np.array_equal(a.integers(0, 2**63, 64), b.integers(0, 2**63, 64))
            and np.array_equal(a.random(64), b.random(64)))


@pytest.mark.parametrize("seed", [0, 5, 2083679832, 2**40 + 3])
def test_named_generators_are_the_derivations_they_replace(seed):
    from hirl.streams import (DEMONSTRATIONS, EXPLORATION, demonstration_rng, exploration_rng, keyed_rng,
                              named_rng)

    # the grid experiments passed SeedSequence([seed, 1]) to grid_demonstrations (which calls default_rng on it)
    assert _same_stream(demonstration_rng(seed), np.random.default_rng(np.random.SeedSequence([seed, 1])))
    # the acrobot and pinball demonstrators explored with default_rng([episode_seed, 1])
    assert _same_stream(exploration_rng(seed), np.random.default_rng([seed, 1]))
    # the summary's bootstrap drew with default_rng([seed, crc32(prefix)])
    import zlib
    assert _same_stream(named_rng(seed, "parking"), np.random.default_rng([seed, zlib.crc32(b"parking")]))
    assert _same_stream(keyed_rng(seed), np.random.default_rng(seed))           # no key: the bare seed
    assert _same_stream(keyed_rng(seed, 2, 7), np.random.default_rng([seed, 2, 7]))
    assert DEMONSTRATIONS == EXPLORATION == 1
    # and the generators share the words of sub_seed's rule: different keys, different streams
    assert not _same_stream(keyed_rng(seed, 1), keyed_rng(seed, 2))
    assert not _same_stream(named_rng(seed, "a"), named_rng(seed, "b"))


def test_named_generators_refuse_bad_seeds_keys_and_names():
    from hirl.streams import keyed_rng, named_rng

    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        keyed_rng(-1, 1)
    with pytest.raises(ValueError, match=r"key\[0\]"):
        keyed_rng(3, -1)
    with pytest.raises(TypeError, match="name must be a str"):
        named_rng(3, 12)


def test_no_module_derives_a_generator_by_hand():
    """Every keyed derivation goes through hirl.streams: no ``default_rng([`` or
    ``SeedSequence([`` elsewhere in the package's code (docstrings may quote them)."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "hirl"
    found = []
    for path in sorted(root.rglob("*.py")):
        if path.name == "streams.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("default_rng", "SeedSequence")
                    and node.args and isinstance(node.args[0], (ast.List, ast.Tuple))):
                found.append(f"{path.relative_to(root.parent)}:{node.lineno} {node.func.attr}([...])")
    assert not found, "derive keyed generators with hirl.streams: " + ", ".join(found)
