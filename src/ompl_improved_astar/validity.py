"""
validity.py
-----------

Deprecated: moved to ompl_improved_astar.base.validity (Footprint,
FclStateValidityChecker) and ompl_improved_astar.base.motion_validators
(FclMotionValidator); this alias goes in 0.3.
"""

from __future__ import annotations

from .base.motion_validators import FclMotionValidator
from .base.spaces import state_pose
from .base.validity import FclStateValidityChecker, Footprint

__all__ = ["Footprint", "FclStateValidityChecker", "FclMotionValidator", "state_pose"]
