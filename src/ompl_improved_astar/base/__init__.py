"""
base
----

The ``ompl.base`` side of the library: state spaces and states as arrays
(:mod:`.spaces`), segment checkers over a ``SpaceInformation``
(:mod:`.segment_checkers`), and the FCL state validity checker and motion
validator (:mod:`.validity`, :mod:`.motion_validators`; imported on first
use, since they load python-fcl and trimesh).
"""

from __future__ import annotations

from .._lazy import lazy_exports
from .segment_checkers import AllSegmentChecker, StateSegmentChecker
from .spaces import (
    SpaceKind,
    array_to_state,
    set_state,
    space_bounds,
    space_kind,
    state_pose,
    state_to_array,
    wrap_yaw,
)

#: names loaded on first access (they import fcl / trimesh)
_LAZY = {
    "Footprint": ".validity",
    "FclStateValidityChecker": ".validity",
    "FclMotionValidator": ".motion_validators",
}

__all__ = [
    "SpaceKind",
    "space_kind",
    "space_bounds",
    "state_to_array",
    "array_to_state",
    "set_state",
    "state_pose",
    "wrap_yaw",
    "StateSegmentChecker",
    "AllSegmentChecker",
    *_LAZY,
]


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())
