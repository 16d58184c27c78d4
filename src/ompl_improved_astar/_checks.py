"""
_checks.py
----------

Input checks shared by every module: each raises :class:`InputError` (a
``ValueError``) whose message names the input and the value it got, so a user
sees *which* argument was wrong. ``what`` is the name printed, e.g. ``"radius"``
or ``"--spacing"``.
"""

from __future__ import annotations

import math
import numbers
import operator
from typing import Any

import numpy as np

from .errors import InputError
from .typed import ArrayLike, NDArray


def _as_float(value: Any, what: str) -> float:
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"`{what}` must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"`{what}` must be a number, got {value!r}") from None


def finite(value: Any, what: str) -> float:
    """``value`` as a finite float."""
    v = _as_float(value, what)
    if not math.isfinite(v):
        raise InputError(f"`{what}` must be a finite number, got {value!r}")
    return v


def positive(value: Any, what: str) -> float:
    """``value`` as a finite float > 0."""
    v = _as_float(value, what)
    if not math.isfinite(v) or v <= 0.0:
        raise InputError(f"`{what}` must be a finite number > 0, got {value!r}")
    return v


def non_negative(value: Any, what: str) -> float:
    """``value`` as a finite float >= 0."""
    v = _as_float(value, what)
    if not math.isfinite(v) or v < 0.0:
        raise InputError(f"`{what}` must be a finite number >= 0, got {value!r}")
    return v


def seconds(value: Any, what: str) -> float:
    """``value`` as a time limit in seconds: a float, not NaN (``inf``: no limit; ``<= 0``: already expired)."""
    v = _as_float(value, what)
    if math.isnan(v):
        raise InputError(f"`{what}` must be a number of seconds (inf for no limit), got {value!r}")
    return v


def integer(value: Any, what: str, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int (a Python or NumPy integer, not a float or bool) within bounds."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise InputError(f"`{what}` must be an integer, got {value!r}")
    v = operator.index(value)
    if minimum is not None and v < minimum:
        raise InputError(f"`{what}` must be >= {minimum}, got {v}")
    if maximum is not None and v > maximum:
        raise InputError(f"`{what}` must be <= {maximum}, got {v}")
    return v


def finite_points(points: ArrayLike, what: str, dim: int = 2) -> NDArray[np.float64]:
    """``points`` as a C-contiguous ``(n, dim)`` float64 array of finite values."""
    try:
        p = np.ascontiguousarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"`{what}` must be an (n, {dim}) array of numbers") from None
    if p.ndim == 1 and p.shape == (dim,):
        p = p.reshape(1, dim)
    if p.ndim != 2 or p.shape[1] != dim:
        raise InputError(f"`{what}` must be an (n, {dim}) array, got shape {p.shape}")
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"`{what}` has a non-finite value at index {i}: {p[i].tolist()}")
    return p


def finite_point(point: ArrayLike, what: str, dim: int = 2) -> NDArray[np.float64]:
    """``point`` as a ``(dim,)`` float64 array of finite values."""
    try:
        p = np.asarray(point, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"`{what}` must be {dim} numbers, got {point!r}") from None
    if p.shape != (dim,) or not np.all(np.isfinite(p)):
        raise InputError(f"`{what}` must be {dim} finite numbers, got {point!r}")
    return p


__all__ = ["finite", "positive", "non_negative", "seconds", "integer", "finite_points", "finite_point"]
