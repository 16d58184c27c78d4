"""
simplify.py
-----------

The path optimisation of the improved A* (section 2.2 of the paper): node
bisection, one-way pruning and two-way pruning. NumPy layer: paths are
``(n, 2)`` world points (metres) and collision checking is a pluggable
*segment checker* ``segment_free(p, q) -> bool`` (True = free).

* :func:`bisect` divides every segment into ``k`` equal parts, so ``n``
  nodes become ``(n - 1) k + 1``.
* :func:`prune` is the paper's one-way pruning: keep the first node ``s``;
  test ``s -> last``, ``s -> last - 1``, ... and keep the first (farthest)
  node the segment reaches without collision; make it ``s``; repeat until the
  last node is kept.
* :func:`prune_two_way` is the paper's two-way optimisation: bisect, prune
  from start to goal, bisect, prune from goal to start (the result is
  returned in start -> goal order). ``mode="repeat"`` repeats rounds of that
  until the length stops improving.

Pruning only ever replaces a sub-path by the straight segment between two of
its points, so (triangle inequality) it never makes a path longer.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from . import _core, defaults
from ._checks import integer, seconds
from ._grid_cache import derived
from .checkers import GridSegmentChecker
from .errors import InputError
from .grid import OccupancyGrid
from .metrics import as_path, path_length
from .typed import ArrayLike, BatchSegmentChecker, GridBackedChecker, NDArray, SegmentChecker

__all__ = [
    "bisect",
    "prune",
    "prune_indices",
    "prune_loop",
    "prune_two_way",
    "prune_two_way_timed",
    "PruneOutcome",
    "improve",
    "bisection_factor_value",
    "PRUNING_MODES",
    "MAX_BISECTED_POINTS",
]

log = logging.getLogger(__name__)

#: two-way pruning variants: the paper's single round, or rounds until no gain
#: (:class:`~ompl_improved_astar.typed.PruningMode` without ``none``)
PRUNING_MODES = ("paper", "repeat")

# the defaults, under their historical names (the values live in defaults.py)
DEFAULT_BISECTION_FACTOR = defaults.BISECTION_FACTOR
DEFAULT_MAX_ROUNDS = defaults.MAX_ROUNDS
REPEAT_REL_TOL = defaults.REPEAT_REL_TOL


#: :func:`bisect` refuses to make more points than this (a huge k would only cost memory and time)
MAX_BISECTED_POINTS = 2_000_000


def bisection_factor_value(k: object) -> int:
    """The bisection factor ``k`` as an int >= 1 (InputError naming `k` otherwise)."""
    try:
        return integer(k, "k", minimum=1)
    except InputError:
        raise InputError(f"`k` (bisection factor) must be an integer >= 1, got {k!r}") from None


def bisect(points: ArrayLike, k: int = defaults.BISECTION_FACTOR) -> NDArray[np.float64]:
    """
    Divide every segment of a polyline into ``k`` equal parts.

    Parameters
    ----------
    points : (n, 2) float, metres
      n >= 2, finite.
    k : int
      Parts per segment, >= 1 (1 returns a copy).

    Returns
    -------
    (m, 2) float, metres
      ``m = (n - 1) k + 1`` points; the original nodes are at indices
      ``0, k, 2k, ...``.

    Raises
    ------
    InputError
      Fewer than two points, non-finite coordinates, ``k`` not an integer >= 1,
      or more than :data:`MAX_BISECTED_POINTS` points to make.

    Examples
    --------
    >>> bisect([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]], k=2).tolist()
    [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0]]
    """
    p = as_path(points)
    k = bisection_factor_value(k)
    if k == 1:
        return p.copy()
    _check_bisection_cost(len(p), k)
    t = (np.arange(k, dtype=np.float64) / k)[None, :, None]  # (1, k, 1)
    a, b = p[:-1, None, :], p[1:, None, :]
    inner = (a + t * (b - a)).reshape(-1, 2)
    return np.vstack([inner, p[-1:]])


def _check_bisection_cost(n_points: int, k: int) -> None:
    """InputError if bisecting ``n_points`` points by ``k`` would make more than MAX_BISECTED_POINTS."""
    total = (n_points - 1) * k + 1
    if total > MAX_BISECTED_POINTS:
        raise InputError(
            f"`k` = {k} would bisect the path's {n_points - 1} segments into {total} points, more than "
            f"{MAX_BISECTED_POINTS}: use a smaller bisection factor (the paper's is {defaults.BISECTION_FACTOR})"
        )


def _segment_free_fn(segment_free: SegmentChecker) -> SegmentChecker:
    if isinstance(segment_free, GridSegmentChecker):  # a class test: much cheaper than the protocol's
        return segment_free
    if not isinstance(segment_free, SegmentChecker):
        raise InputError(f"`segment_free` must be a callable segment checker, got {segment_free!r}")
    return segment_free


#: candidates tested per ``many`` call in the batched pruning loop
PRUNE_BATCH = 32


def _farthest_free(p: NDArray[np.float64], s: int, segment_free: SegmentChecker) -> int:
    """The paper's test order from s: n-1, n-2, ..., s+1; the first free index, or -1."""
    n = len(p)
    if not isinstance(segment_free, BatchSegmentChecker):
        for d in range(n - 1, s, -1):
            if segment_free(p[s], p[d]):
                return d
        return -1
    # same result, tested PRUNE_BATCH candidates (in the same order) per call
    hi = n - 1
    while hi > s:
        lo = max(s + 1, hi - PRUNE_BATCH + 1)
        cand = np.arange(hi, lo - 1, -1)
        ok = np.asarray(segment_free.many(np.repeat(p[s : s + 1], len(cand), axis=0), p[cand]), dtype=bool)
        if ok.any():
            return int(cand[int(np.argmax(ok))])
        hi = lo - 1
    return -1


def prune_loop(p: NDArray[np.float64], segment_free: SegmentChecker, deadline: float = math.inf) -> list[int]:
    """
    The paper's one-way pruning as a plain loop over ``segment_free`` (batched
    through ``many`` when the checker has it): the kept indices. The reference
    for the compiled ``prune`` fast path, and what :func:`prune_indices` falls
    back to when the input path collides somewhere.

    ``deadline`` (a ``time.perf_counter()`` value) is read before each kept
    point; once it has passed the loop stops and the kept indices end with the
    current anchor (not with n - 1).
    """
    n = len(p)
    kept = [0]
    s = 0
    while s < n - 1:
        if deadline < math.inf and time.perf_counter() >= deadline:
            break
        nxt = _farthest_free(p, s, segment_free)
        if nxt < 0:
            # the input itself collides here: keep its own segment (pruning adds no new collision)
            log.warning(
                "prune: no collision-free segment leaves point %d (%g, %g); keeping the input's segment",
                s, p[s][0], p[s][1],
            )
            nxt = s + 1
        kept.append(nxt)
        s = nxt
    return kept


def prune_indices(points: ArrayLike, segment_free: SegmentChecker, reverse: bool = False) -> NDArray[np.int64]:
    """
    The paper's one-way pruning; returns the indices of the kept points.

    Parameters
    ----------
    points : (n, 2) float, metres
      The path (n >= 2); each of its segments should be collision-free.
    segment_free : callable
      Segment checker ``segment_free(p, q) -> bool``. If it has a ``prune``
      method (e.g. :class:`~ompl_improved_astar.search.GridSegmentChecker`,
      compiled), that fast path is used; it has the same semantics.
    reverse : bool
      Prune from the last point towards the first (the path is reversed,
      pruned forward, and the indices mapped back).

    Returns
    -------
    (m,) int
      Increasing indices into ``points``, starting with 0 and ending with n - 1.

    Notes
    -----
    If no segment leaving a kept point is free (the input path itself
    collides there), the next input point is kept, so pruning never adds a
    collision that was not in the input (a warning is logged).
    """
    p = as_path(points)
    fn = _segment_free_fn(segment_free)
    q = p[::-1].copy() if reverse else p
    idx = None
    if isinstance(fn, GridBackedChecker):
        try:
            idx = np.asarray(fn.prune(q), dtype=np.int64)
        except InputError:
            idx = None  # the input collides somewhere: use the tolerant Python loop
    if idx is None:
        idx = np.asarray(prune_loop(q, fn), dtype=np.int64)
    if reverse:
        idx = (len(p) - 1 - idx)[::-1]
    return idx


def prune(points: ArrayLike, segment_free: SegmentChecker, reverse: bool = False) -> NDArray[np.float64]:
    """
    The paper's one-way pruning; returns the kept points in input order.

    See :func:`prune_indices` for the parameters. With ``reverse=True`` the
    pruning runs from the last point to the first, but the result is still
    ordered like the input (first point first).

    Returns
    -------
    (m, 2) float, metres
    """
    p = as_path(points)
    return p[prune_indices(p, segment_free, reverse=reverse)]


def _two_way_round(p: NDArray[np.float64], segment_free: SegmentChecker, k: int,
                   deadline: float = math.inf) -> tuple[NDArray[np.float64], bool]:
    """One two-way round in NumPy: (path, stopped); a stopped round returns its valid progress."""
    if deadline == math.inf:
        p = prune(bisect(p, k), segment_free)
        return prune(bisect(p, k), segment_free, reverse=True), False
    for reverse in (False, True):
        b = bisect(p, k)
        q = b[::-1].copy() if reverse else b
        kept = prune_loop(q, segment_free, deadline)
        if kept[-1] != len(q) - 1:  # stopped: kept points, then the rest of this pass's input
            q = np.vstack([q[kept], q[kept[-1] + 1 :]])
            return (q[::-1].copy() if reverse else q), True
        p = q[kept][::-1].copy() if reverse else q[kept]
    return p, False


@dataclass(frozen=True)
class PruneOutcome:
    """
    The result of :func:`prune_two_way_timed`.

    Attributes
    ----------
    points : (m, 2) float, metres
      Start -> goal, never longer than the input and as collision-free as it.
      When ``stopped`` inside a round: that round's progress (the points its
      current pass kept, then the rest of that pass's bisected input from the
      current anchor on; every segment was checked free or lies on an input
      segment).
    rounds : int
      Rounds completed (0 when the first round was interrupted).
    stopped : bool
      True iff ``time_limit`` passed before the pruning finished.
    """

    points: NDArray[np.float64]
    rounds: int
    stopped: bool


def prune_two_way(
    points: ArrayLike,
    segment_free: SegmentChecker,
    k: int = defaults.BISECTION_FACTOR,
    mode: str = defaults.PRUNING,
    max_rounds: int = defaults.MAX_ROUNDS,
    *,
    grid_optimal: bool = False,
    time_limit: float = math.inf,
) -> tuple[NDArray[np.float64], int]:
    """
    The paper's two-way optimisation of a path.

    ``"paper"``: bisect (k) -> prune start -> goal -> bisect (k) -> prune
    goal -> start, exactly once. ``"repeat"``: repeat that round while it
    shortens the path (by more than a relative 1e-9), at most
    ``max_rounds`` rounds.

    Parameters
    ----------
    points : (n, 2) float, metres
      A collision-free path, start first (n >= 2).
    segment_free : callable
      Segment checker (see :func:`prune_indices`).
    k : int
      Bisection factor, >= 1 (the paper: 2).
    mode : {"paper", "repeat"}
    max_rounds : int
      Cap on rounds for ``"repeat"`` (>= 1).
    grid_optimal : bool
      Promise that ``points`` is an optimal path of the grid search on the
      checker's grid (start point, cell centres, goal point, as
      :func:`~ompl_improved_astar.search.astar` returns it with an admissible
      heuristic). With a :class:`~ompl_improved_astar.checkers.GridSegmentChecker`
      this enables an exact early rejection in the compiled round (segments
      that the path's own length proves blocked are not walked); the result
      is the same either way. Do not set it for other paths.
    time_limit : float, seconds
      Stop after this long (from the call); see :func:`prune_two_way_timed`,
      which also says whether it stopped. Default: no limit.

    Returns
    -------
    points : (m, 2) float, metres
      Start -> goal; never longer than the input.
    rounds : int
      Rounds run: 1 for ``"paper"``; for ``"repeat"`` the number of rounds
      performed, including the last one that found no improvement (unless
      ``max_rounds`` stopped it).

    Examples
    --------
    >>> import numpy as np
    >>> from ompl_improved_astar import OccupancyGrid, GridSegmentChecker, astar
    >>> occ = np.zeros((8, 8), bool); occ[2:6, 2:6] = True
    >>> grid = OccupancyGrid(occ)
    >>> path = astar(grid, (0.5, 0.5), (7.5, 7.5), connectivity=4).path
    >>> out, rounds = prune_two_way(path, GridSegmentChecker(grid))
    >>> len(path), len(out), rounds
    (15, 3, 1)
    """
    out = prune_two_way_timed(points, segment_free, k, mode, max_rounds, grid_optimal=grid_optimal,
                              time_limit=time_limit)
    return out.points, out.rounds


def prune_two_way_timed(
    points: ArrayLike,
    segment_free: SegmentChecker,
    k: int = defaults.BISECTION_FACTOR,
    mode: str = defaults.PRUNING,
    max_rounds: int = defaults.MAX_ROUNDS,
    *,
    grid_optimal: bool = False,
    time_limit: float = math.inf,
) -> PruneOutcome:
    """
    :func:`prune_two_way` under a time limit.

    ``time_limit`` (seconds from the call, ``inf``: none; ``<= 0``: stop at
    once) is checked every few dozen segment checks in the compiled round and
    before every kept point in the NumPy one. When it passes, the call returns
    promptly with ``stopped=True`` and the best valid path so far (see
    :class:`PruneOutcome`). Without a stop the points are exactly those of
    :func:`prune_two_way`.

    Raises
    ------
    InputError
      As :func:`prune_two_way`, or ``time_limit`` NaN / not a number.
    """
    limit = seconds(time_limit, "time_limit")
    deadline = math.inf if limit == math.inf else time.perf_counter() + limit
    p = as_path(points)
    fn = _segment_free_fn(segment_free)
    k = bisection_factor_value(k)
    if mode not in PRUNING_MODES:
        raise InputError(f"`mode` (pruning) must be one of {', '.join(PRUNING_MODES)}, got {mode!r}")
    max_rounds = integer(max_rounds, "max_rounds", minimum=1)
    _check_bisection_cost(len(p), k)  # the compiled round bisects internally: bound it here too
    if deadline < math.inf and time.perf_counter() >= deadline:
        return PruneOutcome(p.copy(), 0, True)
    # the exact grid checker: one compiled call tests the input's segments and runs the first round
    first = _compiled_round(p, fn, k, grid_optimal, deadline, check_input=True)
    if first is not None and isinstance(fn, GridSegmentChecker):
        fn.checks += len(p) - 1  # the input segments it tested, as _chords_free counts them
        best, stopped = first
    else:
        free = _chords_free(p, fn)
        if not free.all():
            return _prune_free_runs(p, fn, free, k, mode, max_rounds, deadline)
        best, stopped = _round(p, fn, k, grid_optimal, deadline)
    if stopped:
        return PruneOutcome(best, 0, True)
    rounds = 1
    if mode == "paper":
        return PruneOutcome(best, rounds, False)
    best_len = path_length(best)
    while rounds < max_rounds:
        cand, stopped = _round(best, fn, k, False, deadline)
        if stopped:  # the interrupted round's progress, if it is already shorter
            if path_length(cand) < best_len:
                best = cand
            return PruneOutcome(best, rounds, True)
        rounds += 1
        cand_len = path_length(cand)
        if cand_len < best_len * (1.0 - REPEAT_REL_TOL):
            best, best_len = cand, cand_len
        else:
            break
    return PruneOutcome(best, rounds, False)


def _prune_free_runs(p: NDArray[np.float64], fn: SegmentChecker, free: NDArray[np.bool_], k: int, mode: str,
                     max_rounds: int, deadline: float) -> PruneOutcome:
    """Prune only the collision-free runs of ``p``; keep its colliding segments (``~free``) as they are."""
    bad = np.nonzero(~free)[0]
    log.warning("prune_two_way: %d segment(s) of the input path collide; they are kept unchanged", len(bad))
    cuts = np.concatenate([[0], np.repeat(bad, 2) + np.tile([0, 1], len(bad)), [len(p) - 1]])
    pieces, rounds, stopped = [], 0, False
    for a, b in zip(cuts[::2], cuts[1::2]):
        if b > a and not stopped:
            sub = prune_two_way_timed(p[a : b + 1], fn, k=k, mode=mode, max_rounds=max_rounds,
                                      time_limit=deadline - time.perf_counter())
            q, stopped = sub.points, sub.stopped
            rounds = max(rounds, sub.rounds)
        else:
            q = p[a : b + 1]  # one point between two colliding segments, or (stopped) the input's piece
        pieces.append(q)
    return PruneOutcome(np.vstack(pieces), max(rounds, 1) if not stopped else rounds, stopped)


def _line_of_sight(grid: OccupancyGrid) -> _core.LineOfSight:
    """The grid's compiled line of sight with free radii (built once per grid, read-only, shared)."""
    return derived(grid, ("line_of_sight",), lambda: _core.LineOfSight(grid.occupied_u8))


def _compiled_round(p: NDArray[np.float64], segment_free: SegmentChecker, k: int, grid_optimal: bool,
                    deadline: float = math.inf, check_input: bool = False) -> tuple[NDArray[np.float64], bool] | None:
    """
    One two-way round in the compiled core, (path, stopped), for the exact grid checker; None for
    other checkers, when a pass got stuck (the input collides somewhere), or (``check_input``)
    when one of the input's segments collides.
    """
    if not isinstance(segment_free, GridSegmentChecker):
        return None
    grid = segment_free.grid
    x0, y0 = (float(v) for v in grid.origin)
    limit = math.inf if deadline == math.inf else deadline - time.perf_counter()
    out, checks, complete, stopped = _line_of_sight(grid).prune_two_way(
        np.ascontiguousarray(p, dtype=np.float64), x0, y0, float(grid.resolution), k, bool(grid_optimal), limit,
        check_input)
    segment_free.checks += int(checks)
    if not complete:
        return None
    return np.asarray(out), bool(stopped)


def _round(p: NDArray[np.float64], segment_free: SegmentChecker, k: int, grid_optimal: bool,
           deadline: float = math.inf) -> tuple[NDArray[np.float64], bool]:
    """One two-way round, (path, stopped): in the compiled core for the exact grid checker, else in NumPy."""
    out = _compiled_round(p, segment_free, k, grid_optimal, deadline)
    if out is not None:
        return out
    # another checker, or the input collides somewhere: the tolerant NumPy round logs it
    return _two_way_round(p, segment_free, k, deadline)


def _chords_free(p: NDArray[np.float64], segment_free: SegmentChecker) -> NDArray[np.bool_]:
    if isinstance(segment_free, BatchSegmentChecker):
        return np.asarray(segment_free.many(p[:-1], p[1:]), dtype=bool)
    return np.array([bool(segment_free(a, b)) for a, b in zip(p[:-1], p[1:])], dtype=bool)


def improve(
    points: ArrayLike, segment_free: SegmentChecker, k: int = defaults.BISECTION_FACTOR, mode: str = defaults.PRUNING
) -> NDArray[np.float64]:
    """:func:`prune_two_way` without the round count."""
    return prune_two_way(points, segment_free, k=k, mode=mode)[0]
