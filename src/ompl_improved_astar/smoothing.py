"""
smoothing.py
------------

Cubic uniform B-spline smoothing of a pruned path (section 2.3, eq. (8) of the
paper), made collision-free by local repair. NumPy layer.

The curve
---------
Control points ``Q_0 .. Q_{N-1}``; piece ``j`` (``j = 0 .. N-4``) is

    C_j(t) = [t^3, t^2, t, 1] . M . [Q_j, Q_{j+1}, Q_{j+2}, Q_{j+3}]^T,  t in [0, 1]

with the paper's basis matrix ``M = 1/6 [[-1, 3, -3, 1], [3, -6, 3, 0],
[-3, 0, 3, 0], [1, 4, 1, 0]]``. The pieces join with C2 continuity.

*End conditions.* The control polygon is the pruned path with its first and
last points **tripled** (``P_0, P_0, P_0, P_1, ..., P_m, P_m, P_m``). Then
``C_0(0) = P_0`` and ``C_last(1) = P_m`` exactly, the curve leaves the start
along the first leg and reaches the goal along the last one (the first and
last pieces are straight pieces of those legs). The samples at the two ends
are set to the start and goal points bit for bit.

*Sampling.* Each piece is sampled on its own: its start (t = 0), then
``ceil(L_j / spacing) - 1`` more points at even arc length within it (``L_j``
its arc length, from a dense chord sum), so no gap is longer than
``spacing`` metres and each sample lies on the curve. Per piece rather than
over the whole curve (where one change moves every later sample) because the
samples of a piece then depend only on its four control points: the
compiled loop (exact grid checker) re-samples and re-checks in each repair
round only the pieces whose control windows changed, so it costs about one
pass over the samples; the NumPy loop (any other checker) re-samples the
whole curve each round and returns the same points bit for bit. The
compiled loop also skips the chord checks of a piece whose Bezier hull box
(or of a run of samples whose sub-curve's hull box) is free, by the grid's
summed-area table of blocked cells, since its chords lie in that hull
(docs/improved.md). It also settles some verdicts without the samples,
each a proof that the chord-by-chord answer is the same: a piece with a
point of its arc-length table deeper inside the obstacles than half a
spacing (plus the table's interpolation error) collides, since a sample
or its end lies within that distance (no table is built for it); a chord
whose two ends lie inside one free cell or two sharing an edge is free (no
grid walk). The arc-length table itself is computed in SIMD lanes of
independent points (AVX where the CPU has it, no fused multiply-add) with
the running sum in order, so every sample has the same bits everywhere
(tests/test_smoothing_samples.py). The price
is at most one extra sample per piece (the gaps at a piece's end are not
padded up to ``spacing``).

Collision repair
----------------
A B-spline cuts the corners of its control polygon, so the sampled curve is
checked with the segment checker (every chord between consecutive samples).
For each piece whose chords collide, the edges of its four-point control
window are bisected (their midpoints become new control points), which pulls
the curve towards the collision-free control polygon there. When a colliding
window's edges are already shorter than ``min_edge`` (a corner that touches
an obstacle), its interior control points are tripled, which makes the curve
pass through that corner (every piece then lies on one leg of the polygon).
This repeats until the sampled curve is free. If it cannot succeed (the
control polygon itself collides, checked first, or ``max_repairs`` rounds are
used up) the input polyline is returned with ``fallback=True`` and a message
(logged at DEBUG level: it is normal operation; a WARNING only when that
polyline itself collides). A colliding curve is never returned.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._checks import integer, positive, seconds
from .checkers import GridSegmentChecker
from .errors import InputError
from .metrics import as_path
from .typed import ArrayLike, BatchSegmentChecker, NDArray, SegmentChecker

__all__ = ["BSPLINE_BASIS", "SmoothResult", "bspline_points", "smooth", "segments_free"]

log = logging.getLogger(__name__)

#: the paper's eq. (8): cubic uniform B-spline basis matrix, rows = t^3, t^2, t, 1
BSPLINE_BASIS = np.array(
    [[-1.0, 3.0, -3.0, 1.0], [3.0, -6.0, 3.0, 0.0], [-3.0, 0.0, 3.0, 0.0], [1.0, 4.0, 1.0, 0.0]]
) / 6.0

# Defaults
#: repair rounds before falling back to the polyline
DEFAULT_MAX_REPAIRS = 64
#: control edges shorter than this fraction of the spacing are not split further
MIN_EDGE_FRACTION = 0.01
#: refuse to sample more points than this (spacing too small for the path)
MAX_SAMPLES = 2_000_000


@dataclass
class SmoothResult:
    """
    A smoothed path.

    Attributes
    ----------
    points : (n, 2) float, metres
      The sampled B-spline (start first, goal last), or the input polyline
      when ``fallback``.
    ok : bool
      True iff ``points`` is a collision-free sampled B-spline.
    fallback : bool
      True iff the curve could not be made collision-free and ``points`` is
      the input polyline.
    repairs : int
      Repair rounds that were needed (0: the first curve was already free).
    message : str
      What happened, for logs and reports.
    control_points : (N, 2) float, metres
      The final control points (with the tripled ends and repeats).
    sharp_corners : int
      Corners that had to be tripled (the curve passes through them).
    stopped : bool
      True iff the ``time_limit`` passed before a collision-free curve was
      found; then ``fallback`` is True and ``points`` is the input polyline.
    """

    points: NDArray[np.float64]
    ok: bool
    fallback: bool
    repairs: int
    message: str
    control_points: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    sharp_corners: int = 0
    stopped: bool = False


def bspline_points(
    control: ArrayLike, spacing: float, extra_u: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """
    Sample the cubic uniform B-spline of a control sequence at even arc length
    within each piece (see the module notes): piece ``j``'s samples have
    ``u = j + t``, ``t`` in ``[0, 1)``, the first one at ``u = j``; the last
    sample is the end, ``u = N - 3``.

    Parameters
    ----------
    control : (N, 2) float, metres
      Control points, used as given (N >= 4; repeat end points yourself to
      clamp the curve).
    spacing : float, metres
      Largest distance between consecutive samples (along the curve), > 0.
    extra_u : (k,) float, optional
      Curve parameters that must be samples too (e.g. sharp corners).

    Returns
    -------
    points : (n, 2) float, metres
    u : (n,) float
      Global curve parameter of each sample (piece index + local t).
    """
    E = np.ascontiguousarray(as_path(control, "control", min_points=4), dtype=np.float64)
    h = positive(spacing, "spacing")
    extra = np.zeros(0) if extra_u is None else np.ascontiguousarray(extra_u, dtype=np.float64).reshape(-1)
    out = _core.bspline_sample(E, h, extra, float(MAX_SAMPLES))  # the sampling below, in one compiled pass
    if out is None:
        win = np.hypot(*np.diff(E, axis=0).T)
        total_poly = float(np.sum(win[:-2] + win[1:-1] + win[2:]))
        raise InputError(f"`spacing` {spacing!r} m is too small for a path of ~{total_poly / 3:.4g} m")
    return out[0], out[1]


def segments_free(points: NDArray[np.float64], segment_free: SegmentChecker) -> NDArray[np.bool_]:
    """Per-chord collision check of a polyline with a segment checker ((n-1,) bool, True = free)."""
    return _pairs_free(points[:-1], points[1:], segment_free)


#: the NumPy loop checks only the chords of pieces whose control windows it has not seen
#: (a piece's samples are a function of its window); False re-checks every chord every round
REUSE_VERDICTS = True


def _pairs_free(P: NDArray[np.float64], Q: NDArray[np.float64], segment_free: SegmentChecker) -> NDArray[np.bool_]:
    """segment_free's verdicts on the segments P[i] -> Q[i] (one batch call where it has one; the
    library's grid checker is tested by its class first, without the runtime protocol check)."""
    if type(segment_free) is GridSegmentChecker or isinstance(segment_free, BatchSegmentChecker):
        return np.asarray(segment_free.many(P, Q), dtype=bool)
    return np.array([bool(segment_free(a, b)) for a, b in zip(P, Q)], dtype=bool)


def _curve_chords_free(curve: NDArray[np.float64], u: NDArray[np.float64], E: NDArray[np.float64],
                       segment_free: SegmentChecker, verdicts: dict[bytes, bool]) -> NDArray[np.bool_]:
    """
    Per-chord verdicts of a sampled curve (as :func:`segments_free`, for the repair rule).

    A chord belongs to the piece of its first sample (``floor(u)``). A piece's samples,
    chords and end (the next piece's t = 0 sample, or the goal) depend only on its four
    control points and on whether it is the first or last piece, so a piece whose window
    was checked in an earlier round keeps its verdict: a free one all chords free, a
    colliding one its first chord colliding (the repair only asks which pieces collide).
    """
    pieces = len(E) - 3
    owner = np.minimum(np.floor(u[:-1]).astype(np.int64), pieces - 1)
    W = np.ascontiguousarray(np.concatenate([E[:-3], E[1:-2], E[2:-1], E[3:]], axis=1))
    # one bytes key per row (a void view: no Python loop over the rows)
    keys: list[bytes] = [bytes(k) for k in W.view(np.dtype((np.void, W.shape[1] * W.itemsize))).ravel().tolist()]
    keys[0] += b"first"
    keys[-1] += b"last"
    seen = np.array([k in verdicts for k in keys], dtype=bool)
    free = np.ones(len(curve) - 1, dtype=bool)
    todo = np.nonzero(~seen[owner])[0]
    if len(todo):
        free[todo] = _pairs_free(curve[todo], curve[todo + 1], segment_free)
    for j in np.nonzero(seen)[0]:
        if not verdicts[keys[j]]:
            free[np.searchsorted(u, float(j))] = False
    ok = np.ones(pieces, dtype=bool)
    np.logical_and.at(ok, owner[todo], free[todo])
    for j in np.nonzero(~seen)[0]:
        verdicts[keys[j]] = bool(ok[j])
    return free


def _dedup(p: NDArray[np.float64]) -> NDArray[np.float64]:
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.any(np.diff(p, axis=0) != 0.0, axis=1)
    return p[keep]


def smooth(
    points: ArrayLike,
    segment_free: SegmentChecker,
    spacing: float,
    *,
    max_repairs: int = DEFAULT_MAX_REPAIRS,
    min_edge: float | None = None,
    time_limit: float = math.inf,
) -> SmoothResult:
    """
    Collision-free cubic uniform B-spline through the start and goal of a path.

    Parameters
    ----------
    points : (n, 2) float, metres
      The (pruned) path used as the control polygon; it should be
      collision-free under ``segment_free``. n >= 2.
    segment_free : callable
      Segment checker ``segment_free(p, q) -> bool`` (``.many`` is used when
      present).
    spacing : float, metres
      Arc-length distance between samples of the returned curve, > 0.
    max_repairs : int
      Repair rounds before giving up (then the polyline is returned).
    min_edge : float, metres, optional
      Control edges shorter than this are not split again; the corner is made
      sharp instead. Default ``0.01 * spacing``.
    time_limit : float, seconds
      Give up after this long (from the call; ``inf``: no limit, ``<= 0``:
      at once): checked every few dozen chord checks in the compiled loop and
      every repair round in the NumPy one. Then the input polyline is returned
      with ``stopped=True`` (never a curve that was not fully checked).

    Returns
    -------
    SmoothResult

    Raises
    ------
    InputError
      Fewer than two points, NaN coordinates, ``spacing`` <= 0 or a NaN
      ``time_limit``.

    Examples
    --------
    >>> import numpy as np
    >>> from ompl_improved_astar import OccupancyGrid, GridSegmentChecker
    >>> occ = np.zeros((10, 10), bool); occ[0:6, 3:7] = True
    >>> ch = GridSegmentChecker(OccupancyGrid(occ))
    >>> r = smooth([[1.5, 0.5], [2.5, 6.5], [7.5, 6.5], [8.5, 0.5]], ch, spacing=0.1)
    >>> r.ok, r.points[0].tolist(), r.points[-1].tolist(), r.repairs > 0
    (True, [1.5, 0.5], [8.5, 0.5], True)
    """
    p = as_path(points)
    h = positive(spacing, "spacing")
    # (the concrete class first: a runtime protocol check costs more than the rest of this layer)
    if not isinstance(segment_free, GridSegmentChecker) and not isinstance(segment_free, SegmentChecker):
        raise InputError(f"`segment_free` must be a callable segment checker, got {segment_free!r}")
    max_repairs = integer(max_repairs, "max_repairs", minimum=0)
    min_edge = MIN_EDGE_FRACTION * h if min_edge is None else positive(min_edge, "min_edge")
    limit = seconds(time_limit, "time_limit")
    if isinstance(segment_free, GridSegmentChecker):  # the compiled loop drops the duplicates itself
        return _smooth_compiled(p, segment_free, h, max_repairs, min_edge, spacing, limit)
    deadline = math.inf if limit == math.inf else time.perf_counter() + limit

    ctrl = _dedup(p)
    if len(ctrl) < 2:  # start == goal
        return _coincide(p)
    if limit <= 0.0:
        return _stopped(p, 0)
    poly_free = segments_free(ctrl, segment_free)
    if not poly_free.all():
        # the repair converges to the control polygon, so it cannot succeed here
        return _fallback(p, segment_free, f"the control polygon (input path) collides on "
                         f"{int(np.count_nonzero(~poly_free))} segment(s)", 0)
    mult = np.ones(len(ctrl), dtype=np.int64)
    mult[0] = mult[-1] = 3
    repairs = 0
    verdicts: dict[bytes, bool] = {}
    while True:
        if deadline < math.inf and time.perf_counter() >= deadline:
            return _stopped(p, repairs)
        E = np.repeat(ctrl, mult, axis=0)
        owner = np.repeat(np.arange(len(ctrl)), mult)
        # the curve passes exactly through tripled corners (at the joint u = first copy's index):
        # sample them, or a chord would cut the corner
        sharp_idx = np.nonzero(mult[1:-1] >= 3)[0] + 1
        first_copy = (np.cumsum(mult) - mult)[sharp_idx]
        curve, u = bspline_points(E, h, first_copy)
        curve[0], curve[-1] = p[0], p[-1]
        if len(sharp_idx):
            curve[np.searchsorted(u, first_copy)] = ctrl[sharp_idx]
        free = _curve_chords_free(curve, u, E, segment_free, verdicts) if REUSE_VERDICTS else (
            segments_free(curve, segment_free))
        if deadline < math.inf and time.perf_counter() >= deadline:
            return _stopped(p, repairs)
        if free.all():
            sharp = int(np.count_nonzero(mult[1:-1] >= 3))
            msg = "B-spline collision-free" + (
                f" after {repairs} repair round(s) ({len(ctrl) - len(_dedup(p))} control points inserted"
                f"{f', {sharp} sharp corner(s)' if sharp else ''})" if repairs else " without repair"
            )
            return SmoothResult(curve, True, False, repairs, msg, E, sharp)
        if repairs >= max_repairs:
            return _fallback(p, segment_free, f"B-spline still collides after {repairs} repair rounds", repairs)
        # pieces touched by colliding chords
        pieces = len(E) - 3
        bad = np.nonzero(~free)[0]
        j0 = np.minimum(np.floor(u[bad]).astype(np.int64), pieces - 1)
        j1 = np.minimum(np.ceil(u[bad + 1]).astype(np.int64) - 1, pieces - 1)
        # union of the piece ranges [j0, max(j0, j1)] (a difference array)
        cover = np.zeros(pieces + 1, dtype=np.int64)
        np.add.at(cover, j0, 1)
        np.add.at(cover, np.maximum(j0, j1) + 1, -1)
        bad_pieces = np.nonzero(np.cumsum(cover[:-1]) > 0)[0]
        # each bad piece's control window holds the consecutive ctrl indices lo .. hi
        lo, hi = owner[bad_pieces], owner[bad_pieces + 3]
        edge = lo[:, None] + np.arange(3)[None, :]  # ctrl edges (i, i+1), i in [lo, hi)
        edge_len = np.hypot(*np.diff(ctrl, axis=0).T)
        valid = (edge < hi[:, None]) & (edge_len[np.minimum(edge, len(edge_len) - 1)] > min_edge)
        split = set(np.unique(edge[valid]).tolist())  # ctrl edges (i, i+1) to bisect
        stuck = ~valid.any(axis=1)  # windows with no edge left to split: sharpen their turning vertices
        sharpen: set[int] = set()
        if stuck.any():
            vert = lo[stuck][:, None] + np.arange(4)[None, :]
            ok = (vert <= hi[stuck][:, None]) & (vert > 0) & (vert < len(ctrl) - 1)
            sharpen = {int(i) for i in np.unique(vert[ok]) if mult[i] < 3 and _turns(ctrl, int(i))}
        if not split and not sharpen:
            return _fallback(p, segment_free, "B-spline collides where its control polygon cannot be refined", repairs)
        for i in sharpen:
            mult[i] = 3
        if split:
            order = sorted(split)
            mids = 0.5 * (ctrl[np.array(order)] + ctrl[np.array(order) + 1])
            ctrl = np.insert(ctrl, np.array(order) + 1, mids, axis=0)
            mult = np.insert(mult, np.array(order) + 1, 1)
        repairs += 1


def _coincide(p: NDArray[np.float64]) -> SmoothResult:
    """start == goal: the two points."""
    ends = np.array([p[0], p[-1]])
    return SmoothResult(ends, True, False, 0, "start and goal coincide", ends.copy())


def _smooth_compiled(p: NDArray[np.float64], checker: GridSegmentChecker, h: float,
                     max_repairs: int, min_edge: float, spacing: float, time_limit: float) -> SmoothResult:
    """The loop of :func:`smooth` in the compiled core (same rules and messages), for the exact grid checker."""
    from .simplify import _line_of_sight

    if not np.any(p != p[0]):  # start == goal (all points the same)
        return _coincide(p)
    grid = checker.grid
    x0, y0 = (float(v) for v in grid.origin)
    status, points, control, repairs, sharp, inserted, bad, checks = _line_of_sight(grid).smooth(
        np.ascontiguousarray(p, dtype=np.float64), x0, y0, float(grid.resolution), h, min_edge, int(max_repairs),
        float(MAX_SAMPLES), time_limit)
    checker.checks += int(checks)
    if status == _core.SmoothStatus.STOPPED:
        return _stopped(p, int(repairs))
    if status == _core.SmoothStatus.OK:
        msg = "B-spline collision-free" + (
            f" after {repairs} repair round(s) ({inserted} control points inserted"
            f"{f', {sharp} sharp corner(s)' if sharp else ''})" if repairs else " without repair"
        )
        return SmoothResult(np.asarray(points), True, False, int(repairs), msg, np.asarray(control), int(sharp))
    if status == _core.SmoothStatus.POLYGON_COLLIDES:
        return _fallback(p, checker, f"the control polygon (input path) collides on {bad} segment(s)", 0)
    if status == _core.SmoothStatus.MAX_REPAIRS:
        return _fallback(p, checker, f"B-spline still collides after {repairs} repair rounds", int(repairs))
    if status == _core.SmoothStatus.CANNOT_REFINE:
        return _fallback(p, checker, "B-spline collides where its control polygon cannot be refined", int(repairs))
    ctrl = _dedup(p)
    mult = np.ones(len(ctrl), dtype=np.int64)
    mult[0] = mult[-1] = 3
    bspline_points(np.repeat(ctrl, mult, axis=0), spacing)  # raises the spacing error with its numbers
    raise InputError(f"`spacing` {spacing!r} m is too small for this path")


def _turns(ctrl: NDArray[np.float64], i: int) -> bool:
    """True iff the control polygon turns at vertex i (not collinear with its neighbours)."""
    a, b = ctrl[i] - ctrl[i - 1], ctrl[i + 1] - ctrl[i]
    cross = a[0] * b[1] - a[1] * b[0]
    return abs(cross) > 1e-12 * np.hypot(*a) * np.hypot(*b) or float(np.dot(a, b)) < 0.0


def _stopped(p: NDArray[np.float64], repairs: int) -> SmoothResult:
    """The input polyline, because the time limit passed (a debug message, not a warning)."""
    msg = f"time limit reached after {repairs} repair round(s); returning the pruned polyline"
    log.debug("smooth: %s", msg)
    return SmoothResult(p.copy(), False, True, repairs, msg, p.copy(), 0, stopped=True)


def _fallback(p: NDArray[np.float64], segment_free: SegmentChecker, why: str, repairs: int) -> SmoothResult:
    poly_free = bool(segments_free(p, segment_free).all())
    msg = f"{why}; returning the pruned polyline" + ("" if poly_free else " (which itself is NOT collision-free)")
    # keeping a free polyline is normal operation (a field of the result); a colliding one is not
    (log.debug if poly_free else log.warning)("smooth: %s", msg)
    return SmoothResult(p.copy(), False, True, repairs, msg, p.copy(), 0)
