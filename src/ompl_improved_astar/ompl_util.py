"""
ompl_util.py
------------

Deprecated: moved to ompl_improved_astar.base.spaces (space kinds, bounds,
states), ompl_improved_astar.base.segment_checkers and
ompl_improved_astar.geometric.paths (paths as arrays); this alias goes in 0.3.
"""

from __future__ import annotations

from .base.segment_checkers import AllSegmentChecker, StateSegmentChecker
from .base.spaces import (
    array_to_state,
    set_state,
    space_bounds,
    space_kind,
    state_to_array,
    wrap_yaw,
)
from .geometric.paths import array_to_path, headings, path_to_array, path_valid
from .typed import SpaceKind

SPACE_R2 = SpaceKind.R2
SPACE_SE2 = SpaceKind.SE2

__all__ = [
    "SPACE_R2",
    "SPACE_SE2",
    "space_kind",
    "space_bounds",
    "state_to_array",
    "array_to_state",
    "set_state",
    "wrap_yaw",
    "path_to_array",
    "array_to_path",
    "headings",
    "path_valid",
    "StateSegmentChecker",
    "AllSegmentChecker",
]
