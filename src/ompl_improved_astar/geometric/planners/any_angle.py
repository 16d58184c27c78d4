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
"""

from __future__ import annotations

from typing import Any

import numpy as np
from ompl import base as ob

from ... import metrics as _metrics
from ...errors import QueryError
from ...grid import OccupancyGrid
from ...shortest import shortest_path
from .budget import BudgetChecker, Stopped
from .grid_planner import GridPlanner, log

__all__ = ["AnyAngleShortest", "SHORTEST_STAGE"]

#: the stage name of the exact shortest path (the JSON key of ``plan --shortest``)
SHORTEST_STAGE = "shortest"


class AnyAngleShortest(GridPlanner):
    """
    The exact Euclidean shortest path on the grid as an OMPL planner.

    Same constructor forms, parameters (``connectivity``, ``heuristic``,
    ``resolution``, ``robot_radius``), status codes and time-budget handling
    as :class:`~ompl_improved_astar.geometric.planners.ImprovedAStar`. The path
    bends only at convex obstacle corners of the (inflated) grid and is the
    shortest among all paths free under the exact grid line of sight (with a
    given grid: exact; with a raster, the raster's optimum, then checked with
    ``si``). ``last_run_metrics`` adds ``shortest_time_s``,
    ``shortest_length``, ``shortest_checks`` and ``shortest_expansions``.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      ``RealVectorStateSpace(2)`` or ``SE2StateSpace`` with finite bounds.
    grid : OccupancyGrid or None
      Plan on this grid; None rasterises the validity checker.
    world : collision.FclWorld or None
      The FCL world of ``grid`` (with ``robot_radius`` > 0 the shortest
      path's visibility checks also test the swept disc).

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

    def _improve(self, stages: dict[str, np.ndarray], ptc) -> None:
        if self._query is None or ptc():
            return
        work, start, target = self._query
        m = self._m
        try:
            r = shortest_path(work, start, target.point, checker=BudgetChecker(self._qchecker, ptc))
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
