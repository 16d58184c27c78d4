"""
query.py
--------

Start and goal resolution of the grid planners: which start and goal
points a query asks for (goal states, state sets and sampleable regions),
whether they are usable on the grid, and the work grid that frees their
cells when the inflation covers them.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
from ompl import base as ob

from ...base.spaces import set_state, state_to_array
from ...checkers import GridSegmentChecker
from ...grid import OccupancyGrid
from ...typed import SegmentChecker, SpaceKind

log = logging.getLogger(__name__)

__all__ = ["QueryResolution", "MAX_GOAL_SAMPLES", "MAX_GOAL_QUERIES", "GOAL_CELLS_PER_POLL"]

#: goal regions: at most this many sampled goal states are considered
MAX_GOAL_SAMPLES = 64
#: goal regions: at most this many A* queries (nearest target first) per solve
MAX_GOAL_QUERIES = 32
#: goal regions tested at cell centres: ptc is polled once per this many cells
GOAL_CELLS_PER_POLL = 4096

STATUS = ob.PlannerStatus

_T = TypeVar("_T")


def _ready(value: _T | None, what: str) -> _T:
    """``value``, built by setup() / solve(); RuntimeError when it is missing (a planner bug)."""
    if value is None:
        raise RuntimeError(f"{what} used before setup()")
    return value




@dataclass
class _Target:
    point: np.ndarray  # (2,) metres
    yaw: float | None  # SE2 goal heading (None: follow the path)


class _NotFound:
    found = False
    cost = math.inf
    expansions = 0


_NOT_FOUND = _NotFound()


class QueryResolution(ob.Planner):
    """A layer of :class:`~.grid_planner.GridPlanner` (single inheritance, as nanobind requires): the query's start and goal targets."""

    # set by GridPlanner.__init__ / solve(); declared here, once, for the layers above it
    _si: Any
    _m: dict[str, Any]
    _grid: OccupancyGrid | None
    _world: Any
    _kind: SpaceKind
    _connectivity: int
    _heuristic: str
    _algorithm: str | None
    _deadline: float
    _yaws: tuple[float | None, float | None]
    _robot_radius: float
    _qchecker: SegmentChecker | None
    _base_grid: OccupancyGrid | None
    _rasterised: bool

    def _usable_point(self, p: np.ndarray, what: str) -> bool:
        """
        Can a start / goal (already valid for si) be planned from on the grid?

        Outside the grid: no. In an obstacle cell of the given grid: no (of a
        raster: yes, the raster only samples cell centres). In a cell that only
        the robot-radius inflation blocked: yes iff the point itself is at least
        the radius away from the obstacles (exact clearance); its cell is then
        freed for the search (:meth:`_work_grid`).
        """
        g, base, name = (
            _ready(self._grid, "the grid"),
            _ready(self._base_grid, "the grid"),
            self.getName(),
        )
        if not g.contains(p):
            log.warning("%s: %s (%g, %g) lies outside the grid %r", name, what, p[0], p[1], g)
            return False
        cell = base.query_cell(p)
        if base.cell_is_occupied(cell):
            if self._rasterised:
                return True
            log.warning(
                "%s: %s (%g, %g) lies in occupied grid cell (col %d, row %d)",
                name, what, p[0], p[1], cell[0], cell[1],
            )  # fmt: skip
            return False
        if g.cell_is_occupied(cell):
            clearance = float(
                GridSegmentChecker(base).clearance(np.asarray(p, dtype=np.float64)[None, :])[0]
            )
            if clearance < self._robot_radius:
                log.warning(
                    "%s: %s (%g, %g) is %.3g m from an obstacle, closer than the robot radius %g m",
                    name, what, p[0], p[1], clearance, self._robot_radius,
                )  # fmt: skip
                return False
        return True

    def _goal_targets(self, goal: ob.Goal, ptc: Callable[[], bool]) -> list[_Target] | None:
        si, kind, g = self._si, self._kind, _ready(self._grid, "the grid")
        se2 = kind is SpaceKind.SE2
        out: list[_Target] = []

        def add_state(st: ob.State) -> None:
            if not (si.satisfiesBounds(st) and si.isValid(st)):
                return
            v = state_to_array(st, kind)
            if self._usable_point(v[:2], "goal"):
                out.append(_Target(v[:2].copy(), float(v[2]) if se2 else None))

        if hasattr(goal, "getState") and goal.hasType(ob.GOAL_STATE):
            add_state(goal.getState())
            return out
        if goal.hasType(ob.GOAL_STATES) and hasattr(goal, "getStateCount"):
            for i in range(min(goal.getStateCount(), MAX_GOAL_SAMPLES)):
                add_state(goal.getState(i))
            return out
        if goal.hasType(ob.GOAL_SAMPLEABLE_REGION) and hasattr(goal, "sampleGoal"):
            n = min(int(goal.maxSampleCount()), MAX_GOAL_SAMPLES)
            st = si.allocState()
            for _ in range(n):
                if ptc():
                    break
                goal.sampleGoal(st)
                add_state(st)
            if out:
                return out
            # fall through: test cell centres
        if goal.hasType(ob.GOAL_REGION) or goal.hasType(ob.GOAL_ANY):
            st = si.allocState()
            free_r, free_c = np.nonzero(~g.occupied)
            centres = g.cell_to_world(np.column_stack([free_c, free_r]))
            for i, p in enumerate(centres):
                if i % GOAL_CELLS_PER_POLL == 0 and ptc():
                    break
                set_state(st, (p[0], p[1], 0.0), kind)
                if si.satisfiesBounds(st) and goal.isSatisfied(st) and si.isValid(st):
                    out.append(_Target(p.copy(), 0.0 if se2 else None))
            return out
        return None

    def _work_grid(self, start: np.ndarray, targets: list[_Target]) -> OccupancyGrid:
        """
        The grid to search: the cells of the start and the goals are freed when
        the inflation (or the raster) blocked them but :meth:`_usable_point`
        accepted the point.
        """
        g = _ready(self._grid, "the grid")
        cells = [g.query_cell(start)] + [g.query_cell(t.point) for t in targets]
        if not any(g.cell_is_occupied(c) for c in cells):
            return g
        occ = g.occupied.copy()
        for c in cells:
            occ[c[1], c[0]] = False
        return OccupancyGrid(occ, g.resolution, g.origin, g.name)
