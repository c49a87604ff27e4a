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
