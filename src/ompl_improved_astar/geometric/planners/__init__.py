"""
planners
--------

Drop-in OMPL planners on a 2-D occupancy grid (the ``ompl.geometric.planners``
side): :class:`ImprovedAStar` (A*, then node bisection, two-way pruning and a
cubic B-spline) and :class:`AStar` (the plain grid A* the paper compares
against) and :class:`AnyAngleShortest` (the exact any-angle shortest path), all on
:class:`GridPlanner`.
"""

from __future__ import annotations

from .any_angle import AnyAngleShortest
from .astar import AStar
from .grid_planner import GridPlanner, rasterize
from .improved_astar import ImprovedAStar
from .params import ParamRegistry

__all__ = [
    "AStar",
    "ImprovedAStar",
    "AnyAngleShortest",
    "GridPlanner",
    "rasterize",
    "ParamRegistry",
]
