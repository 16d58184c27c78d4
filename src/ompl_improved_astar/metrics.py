"""
metrics.py
----------

Path quality measures on ``(n, 2)`` world paths (metres): length, inflection
(turning) points, total turning angle, curvature-based smoothness, maximum
curvature and minimum clearance. NumPy layer: no OMPL import.

Definitions (shared by every function here)
-------------------------------------------
*Reduced vertices.* Consecutive duplicate points are dropped, then interior
vertices whose heading change is at most ``tol_deg`` are dropped greedily (the
heading is measured from the last *kept* vertex, so a gently curving run of
nearly collinear points still accumulates its turn). What is left are the
vertices where the path really turns.

*Inflection point* (the paper's "turning point", not the calculus notion):

* polyline (``curve=False``, the A* and improved paths): every reduced
  interior vertex, i.e. every vertex where the heading changes by more than
  ``tol_deg``. Collinear and duplicate points do not count, so bisecting a
  path does not change its count.
* sampled curve (``curve=True``, the B-spline): every sample of a smooth
  curve turns a little, so counting vertices would just count samples.
  A turning point of a curve is a *turn*: a maximal run of consecutive
  samples that all turn the same way (left or right) with a curvature above
  ``min_curvature`` (1e-3 1/m, a 1 km radius). A straight stretch or a change
  of turning direction ends a turn. The count does not depend on the
  sampling density.

*Turning angle*: the sum of absolute heading changes over the reduced
vertices, radians.

*Smoothness*: the discrete bending energy ``sum_i theta_i**2 / lbar_i``
(1/metre) over the interior vertices, with ``theta_i`` the heading change at
vertex i and ``lbar_i`` the mean length of its two adjacent segments, computed
on the reduced vertices *resampled* so that no segment is longer than
``spacing`` (each segment is split into equal parts; vertices are kept).

* For a smooth curve sampled at ``spacing`` or finer this converges to
  ``integral kappa**2 ds``: it does not depend on how densely (or how evenly)
  the curve was sampled.
* A polyline's true ``integral kappa**2 ds`` is infinite (its corners have
  infinite curvature). On the resampling each corner counts as its turn
  spread over about one ``spacing``, ``~ theta**2 / spacing``, so a polyline
  scores ``sum theta_i**2 / spacing``: many or sharp corners cost more, and
  collinear points (bisection) change nothing. Compare paths at the same
  ``spacing`` (the pipeline uses its B-spline sample spacing for every stage).
* ``spacing=None`` uses the reduced vertices as they are.

Lower is smoother; 0 for a straight path.

*Maximum curvature*: ``max_i theta_i / lbar_i`` (1/metre) on the same
resampling (the curvature of a dense curve; for a polyline ~ the largest
corner angle / ``spacing``). 0 for a straight path.

Implementation: the vertex reduction, the resampling, the chord lengths, the sums and the
clearance search run in the compiled core (``_core.MetricPass``, ``reduce_indices``,
``densify``, ``path_min_clearance``; src/cpp/metrics.cpp) with the same rules, libm calls
and summation order as the NumPy / Python definitions, which tests/test_metrics.py keeps and
compares them with; the headings and the wrap of their changes stay NumPy's (its SIMD
``arctan2`` differs from libm's in the last bit; a change below 2**-27 is its own wrap, one
equal to an already wrapped change takes that wrap), so every float metric is NumPy's. The
curve turn count, an integer, is compiled (``_core.curve_turns``) with a margin around every
threshold and +-pi inside which it defers to the NumPy count: the same count.
"""

from __future__ import annotations

import logging
import math
import threading

import numpy as np

from . import _core, defaults
from ._checks import non_negative, positive
from .checkers import GridSegmentChecker
from .errors import InputError
from .typed import (
    ArrayLike,
    ClearanceChecker,
    GridBackedChecker,
    MinClearanceChecker,
    NDArray,
    SegmentChecker,
)

__all__ = [
    "as_path",
    "path_length",
    "reduced_vertices",
    "inflection_points",
    "turning_angle",
    "smoothness",
    "max_curvature",
    "min_clearance",
    "path_metrics",
    "METRIC_KEYS",
]

log = logging.getLogger(__name__)

#: keys of :func:`path_metrics` (``min_clearance`` only with a clearance-capable checker)
METRIC_KEYS = ("length", "inflection_points", "turning_angle", "smoothness", "max_curvature", "min_clearance")

#: default heading-change tolerance, degrees: below it a vertex counts as collinear (defaults.py)
DEFAULT_TOL_DEG = defaults.TOL_DEG
#: default curvature below which a curve sample goes straight on, 1/metre (radius 1 km; defaults.py)
DEFAULT_MIN_CURVATURE = defaults.MIN_CURVATURE
#: the resampling of smoothness / max_curvature makes at most this many points (memory bound)
MAX_RESAMPLED_POINTS = 2_000_000
#: heading changes within this many ulps of the coordinates' magnitude (per chord) are rounding noise
_NOISE_ULPS = 64.0


def as_path(points: ArrayLike, name: str = "points", min_points: int = 2) -> NDArray[np.float64]:
    """
    Validate a path and return it as a C-contiguous ``(n, 2) float64`` array.

    Raises
    ------
    InputError
      Not an ``(n, 2)`` array of numbers, fewer than ``min_points`` points, or
      NaN / infinite coordinates. The message names ``name``.
    """
    try:
        p = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"`{name}` must be an (n, 2) array of numbers ({exc})") from None
    if p.ndim == 1 and p.size == 0:
        p = p.reshape(0, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"`{name}` must have shape (n, 2), got shape {p.shape}")
    if len(p) < min_points:
        raise InputError(f"`{name}` must have at least {min_points} points, got {len(p)}")
    if not np.isfinite(p).all():  # (one flat pass; the row is looked up only for the message)
        i = int(np.argmax(~np.isfinite(p).all(axis=1)))
        raise InputError(f"`{name}` has a non-finite coordinate at index {i}: {p[i].tolist()!r}")
    return np.ascontiguousarray(p)


def _check_tol(tol_deg: float) -> float:
    return non_negative(tol_deg, "tol_deg")


def path_length(points: ArrayLike) -> float:
    """
    Euclidean length of a polyline.

    Parameters
    ----------
    points : (n, 2) float, metres
      n >= 1 (a single point has length 0).

    Returns
    -------
    float, metres
    """
    p = as_path(points, min_points=1)
    return float(np.sum(np.hypot(*np.diff(p, axis=0).T)))


def _dedup(p: NDArray[np.float64]) -> NDArray[np.float64]:
    """Drop points closer than 1e-9 (relative to the path's extent) to the previous kept one;
    the last point is kept (the one before it goes instead). ``p``: an :func:`as_path` array.
    Compiled (``_core.dedup_indices``; tests/test_metrics.py keeps the Python loop it matches)."""
    if len(p) < 2:
        return p
    kept = _core.dedup_indices(p)
    return p if len(kept) == len(p) else p[kept]


def _reduce(p: NDArray[np.float64], tol_rad: float) -> NDArray[np.float64]:
    """Drop (near-)duplicates and, greedily, vertices turning by at most tol_rad (the heading
    measured from the last kept vertex, wrapped by ``remainder(., 2 pi)``). Compiled
    (``_core.reduce_indices``; the Python loop it matches is kept in tests/test_metrics.py)."""
    kept = _core.reduce_indices(p, tol_rad)
    return p if len(kept) == len(p) else p[kept]


def _densify(p: NDArray[np.float64], spacing: float) -> NDArray[np.float64]:
    """Split every segment longer than spacing into equal parts (vertices kept): p_i + (k / parts)
    (p_i+1 - p_i) for k < parts = max(1, ceil(length / spacing - 1e-6)), then the last point;
    ``p`` itself when no segment is split. Compiled (``_core.densify``, the same floats as the
    NumPy expression kept in tests/test_metrics.py)."""
    try:
        out = _core.densify(p, spacing, MAX_RESAMPLED_POINTS)
    except ValueError:
        length = float(np.hypot(*np.diff(p, axis=0).T).sum())
        raise InputError(
            f"`spacing` {spacing!r} m is too small for a path of {length:.4g} m "
            f"(more than {MAX_RESAMPLED_POINTS} resampled points)"
        ) from None
    return p if out is None else out


def _turns(
    p: NDArray[np.float64], tol_rad: float, spacing: float | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Signed heading changes (rad) at the interior vertices of the reduced (and resampled)
    path, and the mean lengths of their adjacent segments."""
    return _turns_of(_reduce(p, tol_rad), spacing)


def _turns_of(
    q: NDArray[np.float64], spacing: float | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`_turns` of an already reduced path ``q``."""
    if spacing is not None and len(q) >= 3:
        q = _densify(q, spacing)
    if len(q) < 3:
        return np.zeros(0), np.zeros(0)
    seg = np.diff(q, axis=0)
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    lens = np.hypot(seg[:, 0], seg[:, 1])
    return _wrapped(np.diff(heading)), 0.5 * (lens[:-1] + lens[1:])


#: heading changes of a smaller magnitude are their own wrap: ``exp(1j x)`` is ``1 + 1j x``
#: exactly there (glibc's sincos: ``sin x = x``, ``cos x = 1`` below 2**-27; correctly rounded,
#: also) and ``arctan2(x, 1) = x`` (tests/test_metrics.py checks both over the range)
_TINY = 2.0**-27


def _wrapped(dh: NDArray[np.float64]) -> NDArray[np.float64]:
    """``angle(exp(1j dh))``, the heading changes wrapped to (-pi, pi], evaluated only where
    ``|dh| >= _TINY`` (a smaller change is its own wrap, a zero's +0): most of a resampled
    polyline's changes are exactly 0 or rounding noise (the parts of one segment), and the
    complex exponential is the costly part. The same values: both functions are elementwise."""
    big = np.flatnonzero(np.abs(dh) >= _TINY)
    if len(big) == len(dh):
        return np.angle(np.exp(1j * dh))
    out = dh + 0.0  # (-0.0 + 0.0 is +0.0)
    out[big] = np.angle(np.exp(1j * dh[big]))
    return out


class _Scratch(threading.local):
    """Per-thread work arrays of :func:`_metric_values`, kept between calls: arrays of a long
    path freed and allocated again on every call are mapped and faulted in again by the
    allocator each time, which costs more than the passes over them. Up to ``_SCRATCH_CAP``
    elements per array are kept; ``busy`` guards against a nested call on the same thread
    (it then takes fresh arrays)."""

    def __init__(self) -> None:
        self.arrays: dict[str, NDArray] = {}
        self.busy = False

    def get(self, key: str, n: int, dtype: type = np.float64) -> NDArray:
        a = self.arrays.get(key)
        if a is None or len(a) < n:
            if n > _SCRATCH_CAP:
                return np.empty(n, dtype)
            a = self.arrays[key] = np.empty(min(max(n, 2 * (0 if a is None else len(a))), _SCRATCH_CAP), dtype)
        return a[:n]


#: the largest work array :class:`_Scratch` keeps (elements)
_SCRATCH_CAP = 1 << 18
_scratch = _Scratch()


def _metric_values(p: NDArray[np.float64], tol: float, spacing: float | None) -> tuple[float, int, float, float, float]:
    """
    :func:`path_metrics`' length, turn count of the reduced vertices q, turning angle,
    smoothness and maximum curvature: the values of the definition (:func:`_turns_of` of q and
    of ``_densify(q, spacing)``, the sums by ``np.sum``), computed in three compiled steps
    around NumPy's arctan2 and complex exponential (``_core.MetricPass``).

    1. ``metric_parts``: the reduction, the resampling and the chord lengths (libm's hypot,
       NumPy's; a chord that is one of ``p``'s or q's is measured once).
    2. NumPy's arctan2 gives the headings (its SIMD values, which libm's do not match bit for
       bit; on the chords' components as contiguous rows, lane by lane the values it gives the
       (n, 2) columns, ~3x faster than gathering a column; a chord whose parts are equal bit for
       bit asks one heading for all, their changes being +0); ``turn_values`` takes their
       differences and fills in the wraps known without the complex exponential: a change
       below ``_TINY`` is its own, and a resampling change equal to q's at the same vertex (an
       unsplit chord either side: the same operands) has q's. Only the rest go through
       ``angle(exp(1j x))`` (``1j x`` made by the core, the exponential in place, the angle
       ``arctan2(imag, real)`` as ``np.angle`` takes it), in one call.
    3. ``metric_values``: the sums by NumPy's pairwise summation (the same additions in the
       same order), the maximum.

    The same floats as the definition (tests/test_metrics.py). The arrays between the steps
    are this thread's scratch (:class:`_Scratch`).
    """
    try:
        mp = _core.MetricPass(p, tol, 0.0 if spacing is None else spacing, MAX_RESAMPLED_POINTS)
    except ValueError:
        _densify(_reduce(p, tol), float(spacing))  # type: ignore[arg-type]  # raises the spacing error
        raise  # pragma: no cover - _densify raised
    sc = _scratch
    if sc.busy:  # a nested call on this thread (e.g. from a signal handler)
        return _metric_values_fresh(mp)
    sc.busy = True
    try:
        nq, nd = mp.sizes()
        qx, qy, hq = sc.get("qx", nq), sc.get("qy", nq), sc.get("hq", nq)
        hd = None
        if nd:
            dx, dy = sc.get("dx", nd), sc.get("dy", nd)
            mp.chords(qx, qy, dx, dy)
            hd = np.arctan2(dy, dx, out=sc.get("hd", nd))
        else:
            mp.chords(qx, qy, None, None)
        np.arctan2(qy, qx, out=hq)
        z = sc.get("z", nq + nd, np.complex128)
        z = z[: mp.turns(hq, hd, _TINY, z)]
        np.exp(z, out=z)
        w = sc.get("w", len(z))
        np.arctan2(z.imag, z.real, out=w)  # np.angle(z)
        return mp.finish(w)
    finally:
        sc.busy = False


def _metric_values_fresh(mp: _core.MetricPass) -> tuple[float, int, float, float, float]:
    """:func:`_metric_values`' steps with fresh arrays."""
    nq, nd = mp.sizes()
    qx, qy, dx, dy = np.empty(nq), np.empty(nq), np.empty(nd), np.empty(nd)
    mp.chords(qx, qy, dx if nd else None, dy if nd else None)
    z = np.empty(nq + nd, np.complex128)
    z = z[: mp.turns(np.arctan2(qy, qx), np.arctan2(dy, dx) if nd else None, _TINY, z)]
    return mp.finish(np.angle(np.exp(z)))


def _check_spacing(spacing: float | None) -> float | None:
    return None if spacing is None else positive(spacing, "spacing")


def reduced_vertices(points: ArrayLike, tol_deg: float = DEFAULT_TOL_DEG) -> int:
    """Number of interior vertices left after dropping duplicates and collinear points."""
    p = as_path(points, min_points=1)
    return _interior(_reduce(p, math.radians(_check_tol(tol_deg))))


def _interior(q: NDArray[np.float64]) -> int:
    """Interior vertices of a reduced path (the length of its :func:`_turns_of`)."""
    return max(len(q) - 2, 0)


def inflection_points(
    points: ArrayLike,
    tol_deg: float = DEFAULT_TOL_DEG,
    *,
    curve: bool = False,
    min_curvature: float = DEFAULT_MIN_CURVATURE,
) -> int:
    """
    Number of inflection (turning) points of a path.

    Parameters
    ----------
    points : (n, 2) float, metres
    tol_deg : float, degrees
      Polylines: heading changes up to this are "straight on" (collinear);
      default 1e-3.
    curve : bool
      False: count turning vertices of a polyline. True: the points sample a
      smooth curve; count turns (maximal runs of samples turning the same
      way), see the module docstring.
    min_curvature : float, 1/metre
      Curves: a sample whose discrete curvature (heading change / mean
      adjacent chord) is at most this goes straight on (default 1e-3, a radius
      of 1 km). A curvature threshold, unlike an angle, does not depend on the
      sampling density.

    Returns
    -------
    int
    """
    p = as_path(points, min_points=1)
    tol = math.radians(_check_tol(tol_deg))
    if not curve:
        return _interior(_reduce(p, tol))
    return _curve_turns(p, non_negative(min_curvature, "min_curvature"))


#: ``_NOISE_ULPS * eps``: the noise scale is this times the largest coordinate magnitude
_NOISE_COEF = float(_NOISE_ULPS * np.finfo(np.float64).eps)


def _curve_turns(p: NDArray[np.float64], kmin: float) -> int:
    """:func:`inflection_points` with ``curve=True`` of an :func:`as_path` array. Compiled
    (``_core.curve_turns``: bounds from the chords' cross and dot products, libm's atan2 and a
    +-2 pi wrap near a threshold); where a heading change is
    within a margin of a threshold or of +-pi, so that the last bits of those could decide it,
    the core says undecided and :func:`_curve_turns_numpy` (the definition's values there)
    counts. The same count either way (tests/test_metrics.py)."""
    n = _core.curve_turns(p, _NOISE_COEF, kmin)
    return n if n >= 0 else _curve_turns_numpy(p, kmin)


def _curve_turns_numpy(p: NDArray[np.float64], kmin: float) -> int:
    """:func:`_curve_turns` in NumPy (the reference the compiled count is tested against)."""
    p = _dedup(p)
    if len(p) < 3:
        return 0
    seg = np.diff(p, axis=0)
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    dh = np.diff(heading)
    # rounding noise of the coordinates: far from the origin (or at a tiny resolution) the
    # samples of a straight curve wobble by ~eps * |x|, a heading change of ~eps * |x| / chord
    scale = _NOISE_COEF * float(np.max(np.abs(p)))
    d, lbar = _turns_for_signs(seg, dh, scale, kmin)
    noise = scale / lbar
    kappa = d / lbar
    kappa = np.where(np.abs(d) > noise, kappa, 0.0)
    sign = np.where(kappa > kmin, 1, np.where(kappa < -kmin, -1, 0))
    starts = (sign != 0) & np.concatenate([[True], sign[1:] != sign[:-1]])
    return int(np.count_nonzero(starts))


def _turns_for_signs(seg: NDArray[np.float64], dh: NDArray[np.float64], scale: float,
                     kmin: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    The heading changes wrapped to (-pi, pi] and the mean chords for :func:`_curve_turns`'s
    sign tests (``|d| > noise = scale / lbar``, ``d / lbar > kmin``, ``< -kmin``).

    The definition wraps with ``angle(exp(1j dh))`` (as :func:`_turns_of`) and measures the
    chords with ``hypot``, which cost most of the count. Adding or subtracting 2 pi gives the
    same wrap up to an ulp of it (plus 2.4e-16, the rounding of 2 pi), ``sqrt(x*x + y*y)`` the
    same chord up to two ulps. Where that could decide a test (a value within a margin,
    hundreds of times those errors, of a threshold; near +-pi, whose sign the two wraps may
    pick differently; a chord that is not finite), the definition's values are taken, so
    the count is the definition's exactly.
    """
    sx, sy = seg[:, 0], seg[:, 1]
    lens = np.sqrt(sx * sx + sy * sy)
    lbar = 0.5 * (lens[:-1] + lens[1:])
    d = np.where(dh > math.pi, dh - 2.0 * math.pi, np.where(dh <= -math.pi, dh + 2.0 * math.pi, dh))
    ad = np.abs(d)
    margin = 1e-12 * ad + 1e-13
    noise = scale / lbar
    kthr = kmin * lbar
    near = ((np.abs(ad - noise) <= margin + 1e-12 * noise) | (np.abs(ad - kthr) <= margin + 1e-12 * kthr)
            | (ad >= math.pi - 1e-9))
    if near.any() or not np.isfinite(lbar).all():
        lens = np.hypot(sx, sy)
        return np.angle(np.exp(1j * dh)), 0.5 * (lens[:-1] + lens[1:])
    return d, lbar


def turning_angle(points: ArrayLike, tol_deg: float = DEFAULT_TOL_DEG) -> float:
    """Total absolute heading change along the path, radians."""
    p = as_path(points, min_points=1)
    d, _ = _turns(p, math.radians(_check_tol(tol_deg)))
    return float(np.sum(np.abs(d)))


def smoothness(points: ArrayLike, spacing: float | None = None, tol_deg: float = DEFAULT_TOL_DEG) -> float:
    """
    Discrete bending energy ``sum theta**2 / lbar`` (1/metre), ~ the integral
    of curvature squared over arc length, on the path resampled at ``spacing``
    metres; see the module docstring. Lower is smoother; 0 for a straight path.
    """
    p = as_path(points, min_points=1)
    d, lbar = _turns(p, math.radians(_check_tol(tol_deg)), _check_spacing(spacing))
    return float(np.sum(d * d / lbar)) if len(d) else 0.0


def max_curvature(points: ArrayLike, spacing: float | None = None, tol_deg: float = DEFAULT_TOL_DEG) -> float:
    """Largest discrete curvature ``theta / lbar`` (1/metre) on the resampled path; 0 if straight."""
    p = as_path(points, min_points=1)
    d, lbar = _turns(p, math.radians(_check_tol(tol_deg)), _check_spacing(spacing))
    return float(np.max(np.abs(d) / lbar)) if len(d) else 0.0


def min_clearance(points: ArrayLike, checker: SegmentChecker) -> float | None:
    """
    Smallest distance (metres) from the path to an obstacle.

    Uses ``checker.min_clearance(points)`` (exact, e.g.
    :meth:`GridSegmentChecker.min_clearance`, which searches each segment
    only up to the best distance so far), else the minimum of
    ``checker.clearance(points)``. Returns None when the checker has neither,
    and when no obstacle exists (the clearance is unbounded: a map without
    obstacle cells; the area outside the map does not count). A value of 0
    means the path touches an obstacle (which the exact grid check allows),
    not that it collides.
    """
    return _min_clearance(as_path(points, min_points=1), checker)


def _capabilities(checker: object) -> tuple[bool, bool, bool]:
    """isinstance of ``checker`` for ClearanceChecker, MinClearanceChecker, GridBackedChecker.
    The library's GridSegmentChecker is all three: answered without the runtime protocol
    checks (~15 us each in Python 3.11, three per stage of plan())."""
    if type(checker) is GridSegmentChecker:
        return True, True, True
    return (isinstance(checker, ClearanceChecker), isinstance(checker, MinClearanceChecker),
            isinstance(checker, GridBackedChecker))


#: paths of this many points or more take the grid's summed-area table (:func:`_grid_min_clearance`;
#: a sampled curve's chords mostly skip their search; a grid path's cell-centre chords, which tie with
#: the bound, skip little and pay the look-ups)
_TABLE_MIN_POINTS = 64


def _grid_min_clearance(checker: GridSegmentChecker, p: NDArray[np.float64]) -> float:
    """``checker.min_clearance(p)`` (the same value: the same points in cell units, the same
    cap, the same coarse pass) with the grid's summed-area table: a segment whose box grown by
    the bound so far holds no blocked cell is not searched (``_core.path_min_clearance_los``).
    The table is the line of sight's, built once per grid (plan()'s pruning and smoothing have
    built it already). A search path of free cell centres linked by 8-neighbour moves that pass
    no obstacle corner, one of whose cells has an obstacle as a 4-neighbour, is 0.5 cells from
    the obstacles, which the core returns in closed form (the search's value, exactly)."""
    from .simplify import _line_of_sight

    u = checker._units(p)
    d = _core.path_min_clearance_los(_line_of_sight(checker.grid), u, checker._cap(math.inf), False)
    return float(d) * checker.grid.resolution


def _min_clearance(p: NDArray[np.float64], checker: object) -> float | None:
    """:func:`min_clearance` of an :func:`as_path` array (the exact grid checker's value for a
    path of ``_TABLE_MIN_POINTS`` or more from :func:`_grid_min_clearance`, the same value)."""
    has_clearance, has_min, grid_backed = _capabilities(checker)
    if has_min:
        if grid_backed and not checker.grid.occupied.any():  # type: ignore[attr-defined]
            return None  # no obstacle: the clearance is unbounded (the search would report its cap)
        if type(checker) is GridSegmentChecker and len(p) >= _TABLE_MIN_POINTS:
            m = _grid_min_clearance(checker, p)
        else:
            m = float(checker.min_clearance(p))  # type: ignore[attr-defined]
    elif has_clearance:
        c = np.asarray(checker.clearance(p), dtype=np.float64)  # type: ignore[attr-defined]
        m = float(np.min(c)) if c.size else math.inf
    else:
        return None
    return m if math.isfinite(m) else None


def path_metrics(
    points: ArrayLike,
    checker: SegmentChecker | None = None,
    *,
    curve: bool = False,
    spacing: float | None = None,
    tol_deg: float = DEFAULT_TOL_DEG,
) -> dict[str, float | int | None]:
    """
    All metrics of one path as a dict.

    Keys: ``length`` (m), ``inflection_points`` (int), ``turning_angle``
    (rad), ``smoothness`` (1/m), ``max_curvature`` (1/m), and
    ``min_clearance`` (m) only when ``checker`` has a ``clearance`` method.
    ``curve`` selects how inflection points are counted (see
    :func:`inflection_points`); ``spacing`` (metres) is the resampling of
    :func:`smoothness` and :func:`max_curvature`.
    """
    p = as_path(points, min_points=1)
    tol = math.radians(_check_tol(tol_deg))
    spacing = _check_spacing(spacing)
    length, turns, turning, smooth, kmax = _metric_values(p, tol, spacing)
    out: dict[str, float | int | None] = {
        "length": length,  # path_length(p)
        "inflection_points": _curve_turns(p, DEFAULT_MIN_CURVATURE) if curve else turns,
        "turning_angle": turning,
        "smoothness": smooth,
        "max_curvature": kmax,
    }
    if checker is not None and _capabilities(checker)[0]:
        out["min_clearance"] = _min_clearance(p, checker)
    return out
