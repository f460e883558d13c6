"""Argument checks shared by the helpers, with messages written for students.

Every message names the argument, the value it received and what was expected, so that a
student who passes ``bins=-3`` reads "bins must be ... got -3" rather than a NumPy traceback
from three calls deeper.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def check_int(name: str, value: object, *, minimum: int) -> int:
    """Return ``value`` as an ``int`` if it is a whole number >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be a whole number (an int), got {value!r} of type {type(value).__name__}.")
    if value < minimum:
        raise ValueError(f"{name} must be at least {minimum}, got {value}.")
    return int(value)


def check_number(
    name: str,
    value: object,
    *,
    low: float,
    high: float,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``value`` as a ``float`` if it is a finite number inside the given interval."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {value!r} of type {type(value).__name__}.")
    value = float(value)
    left = "(" if low_open else "["
    right = ")" if high_open else "]"
    interval = f"{left}{low:g}, {high:g}{right}"
    if math.isnan(value):
        raise ValueError(f"{name} must be a number in {interval}, got NaN.")
    too_low = value <= low if low_open else value < low
    too_high = value >= high if high_open else value > high
    if too_low or too_high:
        raise ValueError(f"{name} must be in {interval}, got {value:g}.")
    return value


def check_flag(name: str, value: object) -> bool:
    """Return ``value`` as a ``bool`` if it is True or False (NumPy's bool included)."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be True or False, got {value!r}.")
    return bool(value)


def check_rng(rng: object) -> np.random.Generator:
    """Insist on an explicit ``np.random.Generator`` (never the global ``np.random`` state)."""
    if not isinstance(rng, np.random.Generator):
        got = "the np.random module" if rng is np.random else f"{type(rng).__name__} {rng!r:.40}"
        raise TypeError(f"rng must be a NumPy random Generator, made with np.random.default_rng(seed); got {got}.")
    return rng


def check_seed(name: str, seed: object) -> int:
    """A seed is a whole number >= 0, as ``env.reset(seed=...)`` and ``default_rng`` expect."""
    return check_int(name, seed, minimum=0)
