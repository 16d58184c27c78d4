"""
any_angle.py
------------

:class:`AnyAngleShortest`: the exact any-angle (Euclidean) shortest path of a
point on the planner's grid as an OMPL planner, from
:func:`~ompl_improved_astar.shortest.shortest_path`. The grid A* of
:class:`~ompl_improved_astar.geometric.planners.grid_planner.GridPlanner`
runs first (goal choice, connectivity, repairs against ``si``); the shortest
path is then a stage after it, and the A* path is the fallback if the
shortest path fails the space information's checks or the termination
condition fires first.

Time budget: ``ptc`` is polled before the search and, since the compiled
mesh search cannot be interrupted midway, every few milliseconds by the
calling thread while the search runs in a worker thread
(:func:`~.budget.run_polled`, as ``ImprovedAStar``'s compiled pruning); the
segment checks of the result go through :class:`~.budget.BudgetChecker`. When it fires, ``solve()`` returns
at once with ``EXACT_SOLUTION`` and the A* path (``final_stage`` ``"astar"``,
``last_stopped_stage`` ``"shortest"``); an abandoned compiled search runs to
its end in its daemon thread and its result is dropped. ``TIMEOUT`` only when
no path was found in time (as for the other grid planners).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from ompl import base as ob

from ... import metrics as _metrics
from ...errors import QueryError
from ...grid import OccupancyGrid
from ...shortest import ShortestResult, shortest_path
from ...typed import StageName
from .budget import BudgetChecker, Stopped, run_polled
from .grid_planner import GridPlanner, log

__all__ = ["AnyAngleShortest", "SHORTEST_STAGE"]

#: the stage name of the exact shortest path (the JSON key of ``plan --shortest``)
SHORTEST_STAGE = StageName.SHORTEST.value


class AnyAngleShortest(GridPlanner):
    """
    The exact Euclidean shortest path on the grid as an OMPL planner.

    Same constructor forms, parameters (``connectivity``, ``heuristic``,
    ``resolution``, ``robot_radius``), status codes and time-budget handling
    as :class:`~ompl_improved_astar.geometric.planners.ImprovedAStar`. The path
    bends only at convex obstacle corners of the (inflated) grid and is the
    shortest among all paths free under the exact grid line of sight
    (:func:`~ompl_improved_astar.shortest.shortest_path`; with a given grid:
    exact; with a raster, the raster's optimum). Its segments are then
    checked with the planner's full segment checker (the swept disc of a
    world, a raster's ``si`` checks) and the final path with ``si``; a path
    that fails them falls back to the A* path. ``last_run_metrics`` adds ``shortest_time_s``,
    ``shortest_length``, ``shortest_checks`` and ``shortest_expansions``.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      ``RealVectorStateSpace(2)`` or ``SE2StateSpace`` with finite bounds.
    grid : OccupancyGrid or None
      Plan on this grid; None rasterises the validity checker.
    world : collision.FclWorld or None
      The FCL world of ``grid`` (with ``robot_radius`` > 0 the shortest
      path's segments are also checked for the swept disc).

    Examples
    --------
    >>> from ompl import base as ob, geometric as og
    >>> space = ob.RealVectorStateSpace(2)
    >>> space.setBounds(0.0, 10.0)
    >>> ss = og.SimpleSetup(space)
    >>> ss.setStateValidityChecker(lambda s: not (4 < s[0] < 6 and s[1] < 8))
    >>> start, goal = space.allocState(), space.allocState()
    >>> start[0], start[1], goal[0], goal[1] = 1.0, 1.0, 9.0, 1.0
    >>> ss.setStartAndGoalStates(start, goal)
    >>> ss.setPlanner(AnyAngleShortest(ss.getSpaceInformation()))
    >>> bool(ss.solve(5.0))
    True
    """

    def __init__(
        self, si: ob.SpaceInformation, grid: OccupancyGrid | None = None, world: Any = None
    ):
        super().__init__(si, "AnyAngleShortest", grid=grid, world=world)

    def _improve(self, stages: dict[str, np.ndarray], ptc: Callable[[], bool]) -> None:
        if self._query is None:
            return
        m = self._m
        if ptc():  # the budget is spent: the A* path is the result
            m["stopped_stage"] = SHORTEST_STAGE
            log.info("%s: termination condition fired before the shortest-path search", self.getName())
            return
        work, start, target = self._query
        checker = BudgetChecker(self._query_checker(), ptc)  # polls ptc between visibility checks

        def search() -> ShortestResult:
            return shortest_path(work, start, target.point, checker=checker)

        try:
            # a compiled search cannot poll ptc: it runs in a worker thread while this one polls
            r = run_polled(search, ptc)
        except QueryError as exc:  # e.g. a start on a pinch corner: keep the A* path
            log.info("%s: no shortest path: %s", self.getName(), exc)
            return
        except Stopped:
            m["stopped_stage"] = SHORTEST_STAGE
            log.info("%s: termination condition fired in the shortest-path search", self.getName())
            return
        m["shortest_time_s"] = r.time_s
        m["shortest_checks"] = int(r.checks)
        m["shortest_expansions"] = int(r.expansions)
        if not r.found:  # the checker is stricter than the grid (a raster's si checks)
            log.info("%s: no shortest path under the segment checker", self.getName())
            return
        m["shortest_length"] = _metrics.path_length(r.path)
        stages[SHORTEST_STAGE] = np.asarray(r.path, dtype=np.float64)
