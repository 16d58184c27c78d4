"""
astar.py
--------

:class:`AStar`: the plain grid A* as an OMPL planner (the paper's baseline).
"""

from __future__ import annotations

from typing import Any

from ompl import base as ob

from ...grid import OccupancyGrid
from .grid_planner import GridPlanner

__all__ = ["AStar"]


class AStar(GridPlanner):
    """
    Plain grid A* as an OMPL planner (the paper's baseline).

    The path runs from the start through the centres of the A* cells to the
    goal. Like :class:`ImprovedAStar` it searches with jump point search by
    default when 8-connected (an exact A*: the same optimal cost);
    ``setAlgorithm("astar")`` runs the plain A*. Parameters: ``connectivity``,
    ``heuristic``, ``algorithm``, ``resolution``,
    ``robot_radius`` (see :class:`~ompl_improved_astar.geometric.planners.ImprovedAStar`).

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      R2 or SE2 space information.
    grid : OccupancyGrid or None
      Plan on this grid; None rasterises the validity checker.
    world : collision.FclWorld or None
      FCL world of ``grid`` (used with ``robot_radius`` > 0).
    """

    def __init__(
        self, si: ob.SpaceInformation, grid: OccupancyGrid | None = None, world: Any = None
    ):
        super().__init__(si, "AStar", grid=grid, world=world)
