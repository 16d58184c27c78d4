"""
search.py
---------

Grid A* (and jump point search), wrapped around the compiled core.

The core works in cell units; this module converts from world metres, checks
inputs and documents the API. The compiled search workspace (a few arrays the
size of the grid, reused between queries) is cached here, **per thread and
per grid**: the grid itself holds no search state, so any number of threads
may search one grid at once (the compiled search releases the GIL).
"""

from __future__ import annotations

import math
import threading
import time
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import _core, defaults
from ._checks import integer
from .checkers import GridSegmentChecker
from .errors import InputError
from .grid import OccupancyGrid
from .typed import ArrayLike, NDArray

__all__ = ["SearchResult", "astar", "resolve_algorithm", "drop_workspace", "GridSegmentChecker", "HEURISTICS",
           "CONNECTIVITIES", "ALGORITHMS"]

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
    options: dict[str, object] = field(default_factory=dict)
    stopped: bool = False

    @property
    def length(self) -> float:
        """Euclidean length of ``path`` in metres (inf if not found)."""
        if not self.found:
            return math.inf
        return float(np.sum(np.linalg.norm(np.diff(self.path, axis=0), axis=1)))


def resolve_algorithm(algorithm: str | None, connectivity: int, corner_cutting: bool) -> str:
    """
    The search that runs: ``algorithm`` itself, or for None the default search
    of the planning entry points (``plan()``, the ``plan`` / ``scenarios``
    commands, the planners): :data:`defaults.ALGORITHM` (jump point search)
    where it applies, i.e. 8-connected without corner cutting, else ``"astar"``.
    An explicit ``"jps"`` with other options is refused by :func:`astar`.

    >>> resolve_algorithm(None, 8, False), resolve_algorithm(None, 4, False), resolve_algorithm("astar", 8, False)
    ('jps', 'astar', 'astar')
    """
    if algorithm is not None:
        return algorithm
    if defaults.ALGORITHM == "jps" and (connectivity != 8 or corner_cutting):
        return "astar"
    return defaults.ALGORITHM


#: per-thread cache of compiled workspaces: ``_workspaces.by_grid[id(grid)] = (weakref(grid), search)``
_workspaces = threading.local()


def _searcher(grid: OccupancyGrid) -> _core.AStarSearch:
    """This thread's compiled A* workspace for ``grid`` (built on first use, dropped with the grid)."""
    cache = getattr(_workspaces, "by_grid", None)
    if cache is None:
        cache = _workspaces.by_grid = {}
    hit = cache.get(id(grid))
    if hit is not None and hit[0]() is grid:
        return hit[1]
    for key in [k for k, (ref, _) in cache.items() if ref() is None]:  # grids that are gone
        del cache[key]
    search = _core.AStarSearch(grid.occupied_u8)
    cache[id(grid)] = (weakref.ref(grid), search)
    return search


def drop_workspace(grid: OccupancyGrid) -> None:
    """
    Free this thread's compiled search workspace of ``grid`` (up to about 10
    bytes per cell, 14 once JPS ran: a padded copy of the grid, g-values and
    parents, of which only the pages that searches touched are mapped; JPS
    adds the grid as bit rows and bit columns); the next search on it builds
    a new one. For callers that search a huge grid once for one purpose and
    then differently.
    """
    cache = getattr(_workspaces, "by_grid", None)
    if cache is not None:
        cache.pop(id(grid), None)


def astar(
    grid: OccupancyGrid,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    connectivity: int = defaults.CONNECTIVITY,
    heuristic: str = defaults.HEURISTIC,
    corner_cutting: bool = False,
    cells: bool = False,
    algorithm: str = "astar",
    should_stop: Callable[[], bool] | None = None,
    chunk: int = defaults.PTC_POLL_EXPANSIONS,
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
      ``"astar"`` (default here: this function is the plain A*; the planning
      entry points default to jump point search, see
      :func:`resolve_algorithm`). ``"jps"``: jump point search, an exact
      speed-up for 8-connected grids without corner cutting; it returns a path
      of the same optimal cost (the cells may differ among equally short
      paths), and ``expansions`` counts expanded jump points.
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
    if isinstance(connectivity, (bool, np.bool_)) or not isinstance(connectivity, (int, np.integer)) or (
        connectivity not in CONNECTIVITIES
    ):
        raise InputError(f"`connectivity` must be 4 or 8 (an integer), got {connectivity!r}")
    connectivity = int(connectivity)
    if not isinstance(heuristic, str) or heuristic not in HEURISTICS:
        raise InputError(f"`heuristic` must be one of {', '.join(HEURISTICS)}, got {heuristic!r}")
    if not isinstance(algorithm, str) or algorithm not in ALGORITHMS:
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
    h_index = _core.Heuristic(HEURISTICS.index(heuristic))
    searcher = _searcher(grid)
    stopped = False
    if should_stop is None:
        if algorithm == "jps":
            raw, expansions, cost = searcher.search_jps(*ends, h_index)
        else:
            raw, expansions, cost = searcher.search(*ends, connectivity, h_index, bool(corner_cutting), 1.0)
    else:
        chunk = integer(chunk, "chunk", minimum=1)
        searcher.begin(*ends, connectivity, h_index, bool(corner_cutting), 1.0, _core.Algorithm(ALGORITHMS.index(algorithm)))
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
