"""Checks at the package's public boundaries.

A wrong input must fail at once, with a message that names the argument and
what is wrong with it, before any work starts: a NaN learning rate or a seed of
-1 otherwise surfaces minutes later as a NaN curve that reads as "did not
learn", or as numpy's own message about some internal array. Every public
function and constructor of the package calls these few helpers first.

All of them raise :class:`WrongTypeError` for a value of the wrong kind (a
string where a number belongs, 2.5 where an integer belongs) and ``ValueError``
for a value of the right kind outside its range, and return the value converted
(Python ``int``/``float``, or a numpy array). ``WrongTypeError`` is both a
``TypeError`` and a ``ValueError`` (as numpy's ``AxisError`` is both an
``IndexError`` and a ``ValueError``), so callers that caught ``ValueError`` for a
non-integer seed before these checks existed still do.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["WrongTypeError", "check_int", "check_real", "check_seed", "check_seeds", "check_seed_block", "check_array",
           "check_choice", "check_epsilon", "check_rng", "check_reset_options", "check_reset_called"]


class WrongTypeError(TypeError, ValueError):
    """An argument of the wrong kind (e.g. 2.5 or "3" where an integer belongs)."""


def _describe(value) -> str:
    r = repr(value)
    return r if len(r) <= 60 else r[:57] + "..."


def check_int(name: str, value, *, low: int | None = None, high: int | None = None) -> int:
    """An integer in ``[low, high]`` (either bound may be None).

    Integral floats (``3.0``) are accepted, as from a YAML or CLI parameter;
    booleans, ``3.5``, NaN and infinity are not.
    """
    if isinstance(value, (bool, np.bool_)):
        raise WrongTypeError(f"{name} must be an integer, got the boolean {value!r}")
    if isinstance(value, numbers.Integral):
        v = int(value)
    elif isinstance(value, numbers.Real):
        f = float(value)
        if not math.isfinite(f) or f != int(f):
            raise WrongTypeError(f"{name} must be an integer, got {_describe(value)}")
        v = int(f)
    else:
        raise WrongTypeError(f"{name} must be an integer, got {type(value).__name__} {_describe(value)}")
    if (low is not None and v < low) or (high is not None and v > high):
        if high is None and low in (0, 1):
            want = "a positive integer" if low == 1 else "a non-negative integer"
        elif high is None:
            want = f"an integer >= {low}"
        elif low is None:
            want = f"an integer <= {high}"
        else:
            want = f"an integer in [{low}, {high}]"
        raise ValueError(f"{name} must be {want}, got {v}")
    return v


def check_real(name: str, value, *, low: float | None = None, high: float | None = None,
               low_open: bool = False, high_open: bool = False, allow_inf: bool = False) -> float:
    """A real number, finite (unless ``allow_inf``), within the given bounds.

    ``low_open`` / ``high_open`` make a bound strict: ``check_real("x", v, low=0,
    low_open=True)`` asks for ``v > 0``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise WrongTypeError(f"{name} must be a real number, got {type(value).__name__} {_describe(value)}")
    v = float(value)
    if math.isnan(v):
        raise ValueError(f"{name} must be a number, got NaN")
    if math.isinf(v) and not allow_inf:
        raise ValueError(f"{name} must be finite, got {v}")
    below = low is not None and (v < low or (low_open and v == low))
    above = high is not None and (v > high or (high_open and v == high))
    if below or above:
        if low is not None and high is not None:
            want = f"lie in {'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
        elif low is not None:
            want = f"be {'>' if low_open else '>='} {low}"
        else:
            want = f"be {'<' if high_open else '<='} {high}"
        raise ValueError(f"{name} must {want}, got {v}")
    return v


def check_seed(name: str, value) -> int:
    """A random seed: a non-negative integer (what ``numpy.random.SeedSequence`` takes)."""
    v = check_int(name, value, low=0)
    if v > 2**63 - 1:  # SeedSequence takes more, but our seed arrays are int64
        raise ValueError(f"{name} must be below 2**63, got {v}")
    return v


def check_seed_block(n_seeds, first_seed) -> tuple[int, int]:
    """``(n_seeds, first_seed)`` of a block of consecutive seeds: at least one seed (every
    interval and example of a table comes from them), and a valid first seed."""
    return check_int("n_seeds", n_seeds, low=1), check_seed("first_seed", first_seed)


def check_seeds(name: str, seeds, *, allow_empty: bool = False) -> np.ndarray:
    """A sequence of seeds (a single seed is a sequence of one) as an int64 array."""
    arr = np.atleast_1d(np.asarray(seeds, dtype=object))
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D sequence of seeds, got shape {arr.shape}")
    if arr.size == 0 and not allow_empty:
        raise ValueError(f"{name} must contain at least one seed")
    out = np.empty(arr.size, dtype=np.int64)
    for i, s in enumerate(arr):
        try:
            out[i] = check_seed(f"{name}[{i}]", s)
        except ValueError as err:
            raise type(err)(f"{name} must be non-negative integers: {err}") from None
    return out


def check_array(name: str, x, *, shape: tuple | None = None, ndim: int | None = None,
                dtype=np.float64, finite: bool = True, low: float | None = None,
                high: float | None = None, min_size: int = 0) -> np.ndarray:
    """``x`` as a numpy array of ``dtype``, checked.

    ``shape`` is a tuple whose entries are ints or None (any length); ``ndim`` a
    number of dimensions. With an integer ``dtype``, a float array is accepted
    only if every entry is integral. ``finite`` refuses NaN and infinities;
    ``low``/``high`` bound every entry (inclusive).
    """
    kind = np.dtype(dtype).kind
    try:
        raw = np.asarray(x)
    except ValueError:  # ragged nested lists
        raise ValueError(f"{name} must be a rectangular array, got ragged nested sequences") from None
    if raw.dtype == object:
        raise ValueError(f"{name} must be a rectangular numeric array (got ragged or non-numeric input)")
    if raw.dtype.kind not in "biuf":
        raise WrongTypeError(f"{name} must be numeric, got dtype {raw.dtype}")
    if kind in "iu":
        if raw.dtype.kind == "f":
            if not np.all(np.isfinite(raw)) or np.any(raw != np.round(raw)):
                raise WrongTypeError(f"{name} must hold integers, got non-integral values")
        elif raw.dtype.kind == "b":
            raise WrongTypeError(f"{name} must hold integers, got booleans")
    arr = raw.astype(dtype, copy=False)
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-D, got shape {arr.shape}")
    if shape is not None:
        if arr.ndim != len(shape) or any(e is not None and e != a for e, a in zip(shape, arr.shape)):
            want = "(" + ", ".join("any" if e is None else str(e) for e in shape) + ("," if len(shape) == 1 else "") + ")"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if arr.size < min_size:
        raise ValueError(f"{name} must have at least {min_size} entries, got {arr.size}")
    if finite and kind == "f" and not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"{name} contains NaN or infinite values (first at index {tuple(int(i) for i in bad)})")
    if arr.size and low is not None and arr.min() < low:
        raise ValueError(f"{name} must be >= {low} everywhere, got a minimum of {arr.min()}")
    if arr.size and high is not None and arr.max() > high:
        raise ValueError(f"{name} must be <= {high} everywhere, got a maximum of {arr.max()}")
    return arr


def check_choice(name: str, value, choices) -> object:
    """One of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {sorted(map(repr, choices))}, got {_describe(value)}")
    return value


def check_epsilon(epsilon) -> float:
    """``epsilon`` as a float after checking it is a random-action rate in [0, 1] (the
    demonstrators' rate of random actions; one check for every domain's expert)."""
    if isinstance(epsilon, bool) or not isinstance(epsilon, (int, float, np.number)) \
            or not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must lie in [0, 1], got {epsilon!r}")
    return float(epsilon)


def check_reset_options(env_name: str, options, allowed=()) -> dict:
    """``options`` of a gymnasium ``reset``: refuse keys the environment would ignore.

    ``reset(options={"state": s})`` on an environment that cannot start from a
    given state must not quietly start from its usual start state instead.
    """
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise WrongTypeError(f"{env_name}.reset options must be a dict or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        takes = f"takes only {sorted(allowed)}" if allowed else "takes no options"
        raise ValueError(f"{env_name}.reset {takes}; got unsupported option(s) {unknown}")
    return dict(options)


def check_reset_called(env) -> None:
    """Raise gymnasium's ``ResetNeeded`` if ``env.reset()`` has not been called yet.

    ``gym.make`` enforces the order with a wrapper; the raw classes would
    otherwise step from a placeholder state.
    """
    if not getattr(env, "_hirl_reset_done", False):
        from gymnasium.error import ResetNeeded

        raise ResetNeeded(f"call {type(env).__name__}.reset() before step()")


def check_rng(name: str, rng):
    """What ``numpy.random.default_rng`` takes, with seeds checked: None, a
    Generator, BitGenerator or SeedSequence, a non-negative integer, or a
    sequence of them. Returns it unchanged (a seed as a Python int)."""
    if rng is None or isinstance(rng, (np.random.Generator, np.random.BitGenerator, np.random.SeedSequence)):
        return rng
    if isinstance(rng, (numbers.Real, np.number, bool, np.bool_)):
        return check_seed(f"{name} (a seed)", rng)
    if isinstance(rng, (list, tuple, np.ndarray)):
        check_seeds(f"{name} (seeds)", rng)
        return rng
    raise WrongTypeError(f"{name} must be a seed, a numpy Generator or None, got {type(rng).__name__}")
