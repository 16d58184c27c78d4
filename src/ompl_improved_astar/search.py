"""
search.py
---------

Grid A* and the exact grid line of sight, wrapped around the compiled core.

The core works in cell units; this module converts from world metres, checks
inputs and documents the API.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .errors import InputError
from .grid import OccupancyGrid
from .typed import ArrayLike, NDArray

__all__ = ["SearchResult", "astar", "GridSegmentChecker", "HEURISTICS", "CONNECTIVITIES", "ALGORITHMS"]

HEURISTICS = ("euclidean", "octile", "manhattan")
CONNECTIVITIES = (4, 8)
ALGORITHMS = ("astar", "jps")
_RUNNING = 1  # AStarSearch.step() state while the query is unfinished


@dataclass
class SearchResult:
    """
    The outcome of one grid search.

    Attributes
    ----------
    found : bool
      False when no path exists (not an error).
    cells : (n, 2) int
      (col, row) cells from the start cell to the goal cell; empty if not found.
    path : (m, 2) float, metres
      The world path: the start point, the centres of the interior cells, the
      goal point. Empty if not found.
    cost : float
      Grid cost of ``cells`` in cells (1 per straight move, sqrt(2) per
      diagonal); ``inf`` if not found.
    expansions : int
      Nodes expanded by the search.
    time_s : float
      Wall time of the search, seconds.
    stopped : bool
      True when ``should_stop`` ended the search before it finished (then
      ``found`` is False and nothing is proven about the query).
    """

    found: bool
    cells: NDArray[np.int64]
    path: NDArray[np.float64]
    cost: float
    expansions: int
    time_s: float
    options: dict = field(default_factory=dict)
    stopped: bool = False

    @property
    def length(self) -> float:
        """Euclidean length of ``path`` in metres (inf if not found)."""
        if not self.found:
            return math.inf
        return float(np.sum(np.linalg.norm(np.diff(self.path, axis=0), axis=1)))


def _searcher(grid: OccupancyGrid) -> _core.AStarSearch:
    if grid._search is None:
        grid._search = _core.AStarSearch(grid.occupied_u8)
    return grid._search


def astar(
    grid: OccupancyGrid,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    connectivity: int = 8,
    heuristic: str = "euclidean",
    corner_cutting: bool = False,
    cells: bool = False,
    algorithm: str = "astar",
    should_stop: Callable[[], bool] | None = None,
    chunk: int = 50_000,
) -> SearchResult:
    """
    A* between two points (or cells) of an occupancy grid.

    Parameters
    ----------
    grid : OccupancyGrid
      The (already inflated) grid.
    start, goal : (2,) float, metres; or (col, row) ints with ``cells=True``
      Query points. A world point plans from the cell that contains it (the free
      one when it lies on the edge between an obstacle cell and a free cell).
    connectivity : {4, 8}
      Moves per cell; 8 adds diagonals (cost sqrt(2)).
    heuristic : {"euclidean", "octile", "manhattan"}
      Euclidean (the paper's, admissible), octile (admissible, tighter and
      faster for 8-connected grids) or Manhattan (admissible only for
      4-connected grids).
    corner_cutting : bool
      False (default): a diagonal move needs both side cells free. True: one
      free side cell suffices (never between two diagonal obstacles).
    cells : bool
      Read ``start`` and ``goal`` as (col, row) cells and plan between their
      centres.
    algorithm : {"astar", "jps"}
      ``"jps"``: jump point search, an exact speed-up for 8-connected grids
      without corner cutting; it returns a path of the same optimal cost (the
      cells may differ among equally short paths), and ``expansions`` counts
      expanded jump points.
    should_stop : callable, optional
      Polled every ``chunk`` expansions (e.g. an OMPL
      ``PlannerTerminationCondition``); when it returns True the search ends
      with ``stopped=True``.
    chunk : int
      Expansions between polls of ``should_stop``, >= 1.

    Returns
    -------
    SearchResult

    Raises
    ------
    QueryError
      Start or goal not finite, outside the grid or occupied.
    InputError
      Bad option values.
    """
    if connectivity not in CONNECTIVITIES:
        raise InputError(f"`connectivity` must be 4 or 8, got {connectivity!r}")
    if heuristic not in HEURISTICS:
        raise InputError(f"`heuristic` must be one of {', '.join(HEURISTICS)}, got {heuristic!r}")
    if algorithm not in ALGORITHMS:
        raise InputError(f"`algorithm` must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    if algorithm == "jps" and (connectivity != 8 or corner_cutting):
        raise InputError("`algorithm` 'jps' needs connectivity 8 without corner cutting")
    if cells:
        s_cell = grid.check_cell(start, "start")
        g_cell = grid.check_cell(goal, "goal")
        s_pt, g_pt = grid.cell_to_world(s_cell), grid.cell_to_world(g_cell)
    else:
        s_pt = grid.check_point(start, "start")
        g_pt = grid.check_point(goal, "goal")
        s_cell, g_cell = grid.query_cell(s_pt), grid.query_cell(g_pt)
    t0 = time.perf_counter()
    ends = (int(s_cell[0]), int(s_cell[1]), int(g_cell[0]), int(g_cell[1]))
    h_index = HEURISTICS.index(heuristic)
    searcher = _searcher(grid)
    stopped = False
    if should_stop is None:
        if algorithm == "jps":
            raw, expansions, cost = searcher.search_jps(*ends, h_index)
        else:
            raw, expansions, cost = searcher.search(*ends, connectivity, h_index, bool(corner_cutting), 1.0)
    else:
        if int(chunk) < 1:
            raise InputError(f"`chunk` must be >= 1, got {chunk!r}")
        searcher.begin(*ends, connectivity, h_index, bool(corner_cutting), 1.0, ALGORITHMS.index(algorithm))
        while searcher.step(int(chunk)) == _RUNNING:
            if should_stop():
                stopped = True
                break
        raw, expansions, cost = searcher.result()
    elapsed = time.perf_counter() - t0
    opts = dict(connectivity=connectivity, heuristic=heuristic, corner_cutting=corner_cutting,
                algorithm=algorithm)
    if raw is None:
        empty = np.zeros((0, 2))
        return SearchResult(False, empty.astype(np.int64), empty, math.inf, int(expansions), elapsed, opts,
                            stopped)
    cell_path = np.asarray(raw, dtype=np.int64)
    path = grid.cell_to_world(cell_path)
    if len(path) == 1:  # start and goal in one cell
        path = np.array([s_pt, g_pt])
    elif corner_cutting:
        # a corner-cutting move from an off-centre point can clip the cut corner: go
        # through the cell centre there (a segment inside one free cell is free)
        los = GridSegmentChecker(grid)
        head = [s_pt] + ([path[0]] if not los(s_pt, path[1]) else [])
        tail = ([path[-1]] if not los(path[-2], g_pt) else []) + [g_pt]
        path = np.vstack([np.array(head), path[1:-1], np.array(tail)])
    else:
        path[0], path[-1] = s_pt, g_pt
    return SearchResult(True, cell_path, path, float(cost), int(expansions), elapsed, opts)


class GridSegmentChecker:
    """
    Exact line of sight on an occupancy grid, as a segment checker.

    ``checker(p, q)`` is True iff the closed segment between world points p
    and q avoids the interior of every obstacle cell and every corner shared
    by two diagonally touching obstacle cells (touching an obstacle edge from
    outside is free; outside the grid is an obstacle). Coordinates within
    1e-9 cells of a grid line count as on it.

    Thread-safe (stateless apart from the counter ``checks``).
    """

    def __init__(self, grid: OccupancyGrid):
        self.grid = grid
        self.checks = 0
        self._x0, self._y0 = (float(v) for v in grid.origin)
        self._res = float(grid.resolution)

    def __call__(self, p: ArrayLike, q: ArrayLike) -> bool:
        self.checks += 1
        x0, y0, res = self._x0, self._y0, self._res
        return _core.segment_free(
            self.grid.occupied_u8,
            (float(p[0]) - x0) / res, (float(p[1]) - y0) / res,
            (float(q[0]) - x0) / res, (float(q[1]) - y0) / res,
        )

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, True = free."""
        a = self.grid.world_to_grid_units(np.atleast_2d(p))
        b = self.grid.world_to_grid_units(np.atleast_2d(q))
        segs = np.ascontiguousarray(np.hstack([a, b]), dtype=np.float64)
        self.checks += len(segs)
        return np.asarray(_core.segments_free(self.grid.occupied_u8, segs))

    def point_free(self, p: ArrayLike) -> bool:
        """True iff the world point is not in an obstacle (same rules as segments)."""
        a = self.grid.world_to_grid_units(p)
        return _core.point_free(self.grid.occupied_u8, float(a[0]), float(a[1]))

    def prune(self, points: ArrayLike) -> NDArray[np.int64]:
        """Compiled version of the paper's one-way pruning; returns the kept indices."""
        u = np.ascontiguousarray(self.grid.world_to_grid_units(points), dtype=np.float64)
        kept, checks, complete = _core.prune(self.grid.occupied_u8, u)
        if not complete:
            raise InputError(f"path is not collision-free: no collision-free segment leaves point {kept[-1]}")
        self.checks += int(checks)
        return np.asarray(kept, dtype=np.int64)

    def clearance(self, points: ArrayLike, max_dist: float = math.inf, border: bool = False) -> NDArray:
        """
        Exact distance (metres) from each segment of a polyline to the nearest
        obstacle cell, capped at ``max_dist``; ``border`` also counts the area
        outside the grid as obstacle. One point gives that point's clearance.
        """
        u = np.ascontiguousarray(self.grid.world_to_grid_units(points), dtype=np.float64)
        return np.asarray(_core.polyline_clearance(self.grid.occupied_u8, u, self._cap(max_dist), bool(border))) * self.grid.resolution

    def min_clearance(self, points: ArrayLike, max_dist: float = math.inf, border: bool = False) -> float:
        """
        The smallest of :meth:`clearance` (metres), computed in one pass that
        searches each segment only up to the best distance found so far.
        """
        u = np.ascontiguousarray(self.grid.world_to_grid_units(points), dtype=np.float64)
        d = _core.polyline_min_clearance(self.grid.occupied_u8, u, self._cap(max_dist), bool(border))
        return float(d) * self.grid.resolution

    def _cap(self, max_dist: float) -> float:
        """A clearance cap in cells; no obstacle lies farther than twice the grid's larger side."""
        if math.isfinite(max_dist):
            return max_dist / self.grid.resolution
        return float(max(self.grid.shape) * 2)
