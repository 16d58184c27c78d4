"""
repair.py
---------

The grid search of the grid planners and the cell-blocking repair: a grid
path that the space information's motion validator rejects has its
offending moves' cells blocked, and the search runs again (at most
``MAX_REPAIRS`` rounds).
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np

from ...checkers import GridSegmentChecker
from ...grid import OccupancyGrid
from ...search import SearchResult, astar, resolve_algorithm
from ...smoothing import segments_free
from ...typed import SegmentChecker
from .query import _NOT_FOUND, MAX_GOAL_QUERIES, QueryResolution, _NotFound, _ready, _Target

log = logging.getLogger(__name__)

__all__ = ["GridSearchRepair", "MAX_REPAIRS"]

#: a grid path that fails the space information's motion validator is repaired by
#: blocking the offending cells and searching again, at most this many rounds
MAX_REPAIRS = 128


class GridSearchRepair(QueryResolution):
    """A layer of :class:`~.grid_planner.GridPlanner` (single inheritance, as nanobind requires): grid search with cell-blocking repair."""


    def _astar(
        self, work: OccupancyGrid, start: np.ndarray, goal: np.ndarray, ptc: Callable[[], bool]
    ) -> SearchResult:
        r = astar(
            work, start, goal, connectivity=self._connectivity, heuristic=self._heuristic,
            algorithm=resolve_algorithm(self._algorithm, self._connectivity, False), should_stop=ptc,
        )  # fmt: skip
        self._m["expansions"] += r.expansions
        self._m["astar_time_s"] += r.time_s
        return r

    def _search(
        self,
        work: OccupancyGrid,
        start: np.ndarray,
        targets: list[_Target],
        ptc: Callable[[], bool],
    ) -> tuple[SearchResult | _NotFound, _Target] | None:
        """A* to the best target; None if ptc fired before any path was found."""
        m = self._m
        m.setdefault("expansions", 0)
        m.setdefault("astar_time_s", 0.0)
        order = sorted(targets, key=lambda t: float(np.hypot(*(t.point - start))))
        best: tuple[SearchResult, _Target] | None = None
        queries = 0
        for t in order[:MAX_GOAL_QUERIES]:
            # straight-line distance between the cells: a lower bound of the grid cost
            lower = float(np.hypot(*(work.query_cell(t.point) - work.query_cell(start))))
            if best is not None and lower >= best[0].cost:
                break
            if ptc():
                if best is None:
                    log.info("%s: termination condition fired during the search", self.getName())
                    return None
                break
            r = self._astar(work, start, t.point, ptc)
            queries += 1
            if r.stopped:
                if best is None:
                    log.info("%s: termination condition fired during the search", self.getName())
                    return None
                break
            if r.found and (best is None or r.cost < best[0].cost):
                best = (r, t)
        m["goal_queries"] = queries
        if best is None:
            return _NOT_FOUND, order[0]
        return best

    def _repair(
        self,
        work: OccupancyGrid,
        result: SearchResult,
        start: np.ndarray,
        target: _Target,
        ptc: Callable[[], bool],
    ) -> tuple[np.ndarray | None, OccupancyGrid, SearchResult]:
        """
        Block the cells where the grid path fails the full segment checker and
        search again, until the path passes (each round blocks one cell per
        failing segment: the end cell, or the start cell of the segment when
        the end is the goal's).
        """
        checker = _ready(self._qchecker, "the query checker")
        m = self._m
        m["repairs"] = 0
        if isinstance(checker, GridSegmentChecker):
            # the grid's own line of sight: A* moves are free by construction
            return result.path, work, result
        keep = {tuple(work.query_cell(start)), tuple(work.query_cell(target.point))}
        while True:
            pts = result.path
            ok = segments_free(pts, checker)
            if np.all(ok):
                return pts, work, result
            if m["repairs"] >= MAX_REPAIRS or ptc():
                break
            occ = work.occupied.copy()
            blocked = 0
            cells = result.cells
            for bad in np.flatnonzero(~ok):
                if bad + 1 >= len(cells):
                    continue
                a, b = cells[bad], cells[bad + 1]
                if tuple(b) in keep:
                    a, b = b, a
                if tuple(b) in keep:
                    continue
                occ[b[1], b[0]] = True
                blocked += 1
                blocked += self._trace_blocked_moves(work, occ, checker, a, b, keep)
            if not blocked:
                break
            work = OccupancyGrid(occ, work.resolution, work.origin, work.name)
            m["repairs"] += 1
            result = self._astar(work, start, target.point, ptc)
            if not result.found:
                break
        log.error(
            "%s: could not repair the grid path against the motion validator "
            "(%d repair rounds); try a finer resolution",
            self.getName(),
            m["repairs"],
        )
        return None, work, result

    @staticmethod
    def _trace_blocked_moves(
        work: OccupancyGrid,
        occ: np.ndarray,
        checker: SegmentChecker,
        a: np.ndarray,
        b: np.ndarray,
        keep: set[tuple[int, ...]],
    ) -> int:
        """
        The move a -> b (adjacent cells) failed: a thin obstacle crosses it. Follow
        that obstacle sideways: while the same move shifted perpendicular to it
        also fails, block its end cell too. Returns the number of cells blocked.
        """
        d = np.asarray(b) - np.asarray(a)
        perp = np.array([-d[1], d[0]])
        n = 0
        for sign in (1, -1):
            for k in range(1, max(work.rows, work.cols)):
                a2 = np.asarray(a) + sign * k * perp
                b2 = np.asarray(b) + sign * k * perp
                if work.cell_is_occupied(a2) or occ[a2[1], a2[0]]:
                    break
                if work.cell_is_occupied(b2) or occ[b2[1], b2[0]] or tuple(b2) in keep:
                    break
                if checker(work.cell_to_world(a2), work.cell_to_world(b2)):
                    break
                occ[b2[1], b2[0]] = True
                n += 1
        return n
