"""
collision.py
------------

Deprecated: moved to :mod:`ompl_improved_astar.fcl` (``FclWorld``,
``FclSegmentChecker``, the polygon geometry) and
:mod:`ompl_improved_astar.checkers` (``make_segment_checker``); this alias
goes in 0.3.
"""

from __future__ import annotations

from .checkers import BACKENDS, make_segment_checker
from .errors import MissingDependencyError
from .fcl import *  # noqa: F403
from .fcl import __all__ as _fcl_all
from .fcl import check_radius as _check_radius  # noqa: F401  (old private name)

__all__ = [*_fcl_all, "make_segment_checker", "MissingDependencyError", "BACKENDS"]
