"""
planners.py
-----------

Deprecated: moved to ompl_improved_astar.geometric.planners; this alias goes in 0.3.
"""

from __future__ import annotations

from .geometric.planners import AStar, GridPlanner, ImprovedAStar, rasterize
from .typed import PruningMode

#: the ``pruning`` parameter's values (``"two_way"`` is still accepted as an alias of "paper")
PRUNING_CHOICES = PruningMode.values()

__all__ = ["ImprovedAStar", "AStar", "GridPlanner", "rasterize", "PRUNING_CHOICES"]
