"""
taut.py
-------

The ``"taut"`` pruning mode: a path pulled tight like a string, bending only at
obstacle corners, i.e. the shortest path *homotopic* to the path it starts
from (same way around every obstacle). NumPy layer over the compiled core.

How (``src/cpp/taut.cpp``, linear in the number of cells the path visits):

1. the path's **corridor**: the 4-connected chain of free cells it passes
   through (a diagonal move through a lattice point goes via a free side cell;
   a piece along a grid line uses a free cell beside it), each cell widened to
   its *run*, the maximal horizontal stretch of free cells around it (a run
   visited twice closes a loop, which is cut out: never longer, still free);
2. the **funnel** (string pulling, Lee and Preparata's deque version) over the
   portals between consecutive runs (their overlap on the grid line between
   the two rows): the shortest path inside the corridor.

Every run ends at an obstacle or the map border, so every reflex vertex of the
corridor is an obstacle corner and one funnel pass gives the shortest path of
the homotopy class. (A corridor of single cells would also have free lattice
points as vertices, and the funnel would bend at them.) The result is checked
segment by segment with the exact grid line of sight. The blocked set is the
one of :class:`~ompl_improved_astar.search.GridSegmentChecker` (touching an
obstacle edge or corner from outside is free, diagonal pinch points are
blocked, outside the grid is obstacle).

:func:`taut_prune` is the pipeline's stage, one compiled call (GIL released)
on the grid's :class:`TautMap <ompl_improved_astar._core.TautMap>` (built once per
grid): the straight segment when it is free (the optimum); else the A* path
pulled taut and, when an obstacle island lies within reach, the paper's
two-way-pruned path pulled taut (a shortcut can pass an island on its other
side) and two more corridors from an A* over the graph of free runs with
Euclidean lengths (one search from each end; they often pass islands on
other sides than the octile grid search does). The shortest wins, then
island flips. So it is never longer than the paper's result on the same A*
path. On a map without islands (e.g. a perfect maze) every path between two
points is homotopic and the taut path is the exact shortest path.

>>> import numpy as np
>>> from ompl_improved_astar import OccupancyGrid, astar
>>> from ompl_improved_astar.taut import pull_taut
>>> occ = np.zeros((10, 10), bool); occ[3:7, 3:7] = True   # one 4x4 block
>>> grid = OccupancyGrid(occ)
>>> path = astar(grid, (1.5, 5.0), (8.5, 5.0)).path
>>> pull_taut(grid, path).tolist()                           # bends at two corners
[[1.5, 5.0], [3.0, 7.0], [7.0, 7.0], [8.5, 5.0]]
"""

from __future__ import annotations

import logging
import time
import weakref
from dataclasses import dataclass

import numpy as np

from . import _core, defaults
from ._checks import finite_points
from ._grid_cache import derived
from .checkers import GridSegmentChecker
from .errors import InputError
from .grid import OccupancyGrid
from .metrics import path_length
from .simplify import bisection_factor_value, prune_two_way
from .typed import ArrayLike, CountingChecker, GridBackedChecker, NDArray, SegmentChecker

__all__ = ["TautResult", "pull_taut", "taut_prune", "taut_stage_path", "obstacle_islands"]

log = logging.getLogger(__name__)

#: TautSource in taut.h
_SOURCES = ("astar", "paper", "pruned", "runs", "straight")
#: why the core gave no path (TautStatus in taut.h)
_STATUS = {1: "the path is not collision-free", 2: "the path is degenerate",
           3: "the taut path failed the exact check"}


@dataclass
class TautResult:
    """
    The outcome of :func:`taut_prune`.

    Attributes
    ----------
    path : (n, 2) float, metres
      The taut path, start first.
    length : float, metres
    source : str
      Which candidate won: ``"astar"`` (the A* path pulled taut), ``"paper"``
      (the paper's pruned path pulled taut), ``"runs"`` (a corridor of the
      search over free runs, pulled taut), ``"straight"`` (the free straight
      segment, the optimum) or ``"pruned"`` (the paper's pruned path itself,
      when no pull succeeded).
    candidates : dict[str, float]
      Length of every candidate tried (metres).
    flips : int
      Obstacle islands passed on their other side after the pull (each flip
      a shorter homotopy class; see :data:`MAX_FLIPS`).
    checks : int
      Segment checks of the paper pruning (as the checker counted them; the
      pulls read the grid directly).
    time_s : float
    """

    path: NDArray[np.float64]
    length: float
    source: str
    candidates: dict
    flips: int = 0
    checks: int = 0
    time_s: float = 0.0


def _pull_units(grid: OccupancyGrid, points: NDArray[np.float64]) -> tuple[NDArray[np.float64] | None, str, int, int]:
    """(path in world metres or None, status message, corridor cells, corridor runs)."""
    u = np.ascontiguousarray(grid.world_to_grid_units(points), dtype=np.float64)
    out, status, cells, runs = _core.taut_polyline(grid.occupied_u8, u)
    if out is None:
        return None, _STATUS.get(int(status), f"status {status}"), int(cells), int(runs)
    path = grid.grid_units_to_world(np.asarray(out, dtype=np.float64))
    path[0], path[-1] = points[0], points[-1]  # exactly the input's end points
    return path, "", int(cells), int(runs)


def _checks_of(checker: object) -> int:
    """The checker's segment-check counter (0 if it does not count)."""
    return int(checker.checks) if isinstance(checker, CountingChecker) else 0


def pull_taut(grid: OccupancyGrid, path: ArrayLike) -> NDArray[np.float64]:
    """
    The shortest path homotopic to a collision-free polyline (pulled taut).

    Parameters
    ----------
    grid : OccupancyGrid
      The (already inflated) grid.
    path : (n, 2) float, metres
      A collision-free path (under the exact grid line of sight), n >= 2.

    Returns
    -------
    (m, 2) float, metres
      Same end points; interior vertices are obstacle corners. Never longer
      than ``path``.

    Raises
    ------
    InputError
      ``path`` is not an (n, 2) array of finite numbers with n >= 2, or it is
      not collision-free.
    """
    if not isinstance(grid, OccupancyGrid):
        raise InputError(f"`grid` must be an OccupancyGrid, got {type(grid).__name__}")
    p = finite_points(path, "path")
    if len(p) < 2:
        raise InputError(f"`path` needs at least 2 points, got {len(p)}")
    out, why, _, _ = _pull_units(grid, p)
    if out is None:
        raise InputError(f"cannot pull `path` taut: {why}")
    return out


#: at most this many island flips (detours on an island's other side) per taut path
MAX_FLIPS = 16


def _taut_map(grid: OccupancyGrid) -> _core.TautMap:
    """The grid's compiled taut data (grid copy, free radii, islands, run graph), built once per grid."""
    return derived(grid, ("taut_map",), lambda: _core.TautMap(grid.occupied_u8))


#: (weak reference to the last grid staged on, its origin and resolution objects, (its TautMap,
#: origin x, origin y, resolution)): the stage's arguments without the cache's key building and
#: the float conversions (one tuple, replaced whole, so threads read a consistent entry;
#: dropped with the grid, as the cache's entries are)
_LAST_STAGE: tuple = (type(None), None, None, None)  # (no grid yet: a "reference" giving None)


def _forget_stage(ref: weakref.ref) -> None:
    """The last grid was collected: drop its entry (and with it the TautMap)."""
    global _LAST_STAGE
    if _LAST_STAGE[0] is ref:
        _LAST_STAGE = (type(None), None, None, None)


def _stage_args(grid: OccupancyGrid) -> tuple[_core.TautMap, float, float, float]:
    """The grid's TautMap and its origin and resolution as floats (the last grid's kept)."""
    global _LAST_STAGE
    ref, origin, resolution, args = _LAST_STAGE
    if ref() is grid and grid.origin is origin and grid.resolution is resolution:
        return args
    origin, resolution = grid.origin, grid.resolution
    args = (_taut_map(grid), float(origin[0]), float(origin[1]), float(resolution))
    _LAST_STAGE = (weakref.ref(grid, _forget_stage), origin, resolution, args)
    return args


def obstacle_islands(grid: OccupancyGrid) -> NDArray[np.int32]:
    """
    Bounding boxes of a grid's obstacle *islands* (cached per grid).

    An island is an 8-connected component of obstacle cells that touches no
    border of the grid (diagonal neighbours connect: their shared corner is a
    blocked pinch point). Without islands every free region is simply
    connected: all paths between two points are homotopic, so a taut path is
    the exact shortest path.

    Returns
    -------
    (k, 4) int32
      ``[col0, row0, col1, row1]`` (inclusive cells) per island.
    """
    return np.asarray(_taut_map(grid).islands(), dtype=np.int32)


def taut_stage_path(
    points: ArrayLike,
    checker: SegmentChecker,
    *,
    k: int = defaults.BISECTION_FACTOR,
    search_path: bool = False,
) -> tuple[NDArray[np.float64], int]:
    """
    The path and segment checks of :func:`taut_prune` (the same call, the same
    path), for the pipeline: the usual case (an ``(n, 2)`` array, n >= 2, a
    :class:`~ompl_improved_astar.checkers.GridSegmentChecker`) goes straight to
    the compiled stage without building the :class:`TautResult` (its
    candidates and timing); anything else, and a stage that gives no path,
    goes through :func:`taut_prune`.

    Returns
    -------
    (path, checks)
    """
    if type(k) is int and k >= 1 and isinstance(checker, GridSegmentChecker):
        grid = checker.grid
        ref, origin, resolution, args = _LAST_STAGE  # _stage_args's cache, read inline (the stage is a few us)
        if ref() is not grid or grid.origin is not origin or grid.resolution is not resolution:
            args = _stage_args(grid)
        tm, ox, oy, res = args
        try:
            # the binding reads a float64 C-contiguous numpy array in place (another dtype or layout
            # is converted, the values are the same): not an array (TypeError) or a wrong shape
            # (ValueError) goes to taut_prune, which names the input
            path, checks = tm.stage_path(points, ox, oy, res, k, search_path is True or bool(search_path), MAX_FLIPS)
        except (TypeError, ValueError):
            path = None
        if path is not None:
            checker.checks += checks
            return path, checks
    r = taut_prune(points, checker, k=k, search_path=search_path)
    return r.path, r.checks


def taut_prune(
    points: ArrayLike,
    checker: SegmentChecker,
    *,
    k: int = defaults.BISECTION_FACTOR,
    grid: OccupancyGrid | None = None,
    search_path: bool = False,
) -> TautResult:
    """
    The taut pruning stage: the shortest of several taut candidates, then
    island flips (see ``docs/taut.md``).

    The straight segment start -> goal when it is free (the global optimum).
    Else the A* path pulled taut; and, when an obstacle island lies within
    the path's bounding box, also the paper's pruned path pulled taut (a
    shortcut can pass an island on its other side: another homotopy class)
    and two corridors of an A* over the free-run graph with Euclidean
    lengths (from start and from goal), pulled taut. When no island lies
    within the box no shortcut can change the class (a loop of free segments
    cannot enclose an obstacle that reaches the border), so the pulled A*
    path is already no longer than the paper's result and the rest is
    skipped. Last, each island the path bends around is tried on its other
    side (a free detour along its bounding box, pulled taut); a shorter
    result is kept (at most :data:`MAX_FLIPS` times). Everything runs in one
    compiled call with the GIL released.

    Parameters
    ----------
    points : (n, 2) float, metres
      The (collision-free) A* path.
    checker : segment checker
      A grid-backed checker (:class:`~ompl_improved_astar.checkers.GridSegmentChecker`)
      supplies the grid; the stage then runs compiled on it. Any other checker
      is used by the paper pruning alone (logged), unless ``grid`` is given.
    k : int
      Bisection factor of the paper pruning, >= 1.
    grid : OccupancyGrid, optional
      The grid to pull on when ``checker`` is not grid-backed.
    search_path : bool
      ``points`` is an optimal grid search path on the checker's grid (start
      point, cell centres, goal point); passed to the paper pruning as
      ``grid_optimal`` (see :func:`~ompl_improved_astar.simplify.prune_two_way`:
      the same result, faster).

    Returns
    -------
    TautResult
      Never longer than the paper pruning's result on ``points``.
    """
    t0 = time.perf_counter()
    if type(points) is np.ndarray and points.dtype == np.float64 and points.ndim == 2 and points.shape[1] == 2:
        p = points  # the pipeline's own arrays: the compiled stage checks finiteness (Degenerate)
    else:
        p = finite_points(points, "points")
    k = k if type(k) is int and k >= 1 else bisection_factor_value(k)
    # the concrete class first: a runtime Protocol check costs ~25 us, the whole stage ~50 us
    if grid is None and (isinstance(checker, GridSegmentChecker) or isinstance(checker, GridBackedChecker)):
        grid = checker.grid
    if grid is None or len(p) < 2:
        if grid is None:
            log.info("taut_prune: the checker has no grid to pull on; kept the paper pruning")
        checks0 = _checks_of(checker)
        paper, _ = prune_two_way(p, checker, k=k, mode="paper") if len(p) >= 2 else (p, 0)
        length = path_length(paper)
        checks = _checks_of(checker) - checks0
        return TautResult(paper, length, "pruned", {"pruned": length}, checks=checks,
                          time_s=time.perf_counter() - t0)
    # the rejection's promise (an optimal search path) is about the checker's own grid
    optimal = bool(search_path) and isinstance(checker, GridSegmentChecker) and checker.grid is grid
    tm, ox, oy, res = _stage_args(grid)
    out, status, source, length, la, lp, lr, lrun, flips, checks = tm.stage(
        p if p.flags.c_contiguous else np.ascontiguousarray(p), ox, oy, res, k, optimal, MAX_FLIPS)
    if isinstance(checker, GridSegmentChecker):
        checker.checks += checks
    if out is None:
        if status == 2:  # degenerate: not finite, or fewer than 2 points
            p = finite_points(p, "points")  # raises, naming the input, when not finite
        # the A* path collides somewhere: the tolerant paper pruning, pulled taut if it can be
        log.warning("taut_prune: %s; falling back to the paper pruning", _STATUS.get(int(status), status))
        paper_w, _ = prune_two_way(p, checker, k=k, mode="paper")
        best = TautResult(paper_w, path_length(paper_w), "pruned", {"pruned": path_length(paper_w)})
        pulled, _, _, _ = _pull_units(grid, paper_w)
        if pulled is not None and path_length(pulled) <= best.length:
            best = TautResult(pulled, path_length(pulled), "paper", {**best.candidates, "paper": path_length(pulled)})
        best.time_s = time.perf_counter() - t0
        return best
    name = _SOURCES[source]
    candidates = {"astar": la} if la >= 0.0 else {}
    if lp >= 0.0:
        candidates["paper"] = lp
    if lr >= 0.0:
        candidates["pruned"] = lr
    if lrun >= 0.0:
        candidates["runs"] = lrun
    if flips:
        candidates["flipped"] = length
    elif name == "straight":
        candidates["straight"] = length
    return TautResult(out, length, name, candidates, flips=flips, checks=checks, time_s=time.perf_counter() - t0)
