"""
grid_motion_validator.py
------------------------

:class:`GridMotionValidator`: an ``ob.MotionValidator`` over any segment
checker of the NumPy layer (typically the exact grid line of sight of
:class:`~ompl_improved_astar.search.GridSegmentChecker` on the grid inflated
by the robot radius), for ``RealVectorStateSpace(2)`` states. The benchmark
installs it so that sampling planners check motions exactly, as our grid
planners do, instead of OMPL's ``DiscreteMotionValidator`` (which samples the
segment and may clip obstacle corners).
"""

from __future__ import annotations

import threading
from typing import Any

from ompl import base as ob

from ..typed import SegmentChecker

__all__ = ["GridMotionValidator"]


class GridMotionValidator(ob.MotionValidator):
    """
    A motion is valid iff ``checker`` finds the straight segment between the
    two states' (x, y) free.

    Parameters
    ----------
    si : ob.SpaceInformation
      Of a ``RealVectorStateSpace(2)``.
    checker : SegmentChecker
      ``checker(p, q) -> bool`` on (x, y) metres.

    Attributes
    ----------
    valid_count, invalid_count : int
      ``checkMotion`` verdicts so far (OMPL's C++ counters are unreachable
      from Python).

    Only the two-argument ``checkMotion(s1, s2)`` is overridable from Python.
    Thread-safe if ``checker`` is (the counters are locked).
    """

    def __init__(self, si: ob.SpaceInformation, checker: SegmentChecker):
        super().__init__(si)
        if not isinstance(checker, SegmentChecker):
            from ..errors import InputError

            raise InputError(
                f"`checker` must be a segment checker checker(p, q) -> bool, "
                f"got {type(checker).__name__}"
            )
        self.checker = checker
        self._lock = threading.Lock()
        self._valid = 0
        self._invalid = 0

    @property
    def valid_count(self) -> int:
        return self._valid

    @property
    def invalid_count(self) -> int:
        return self._invalid

    def reset_counts(self) -> None:
        """Set both counters to 0."""
        with self._lock:
            self._valid = self._invalid = 0

    def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 - OMPL API
        ok = bool(self.checker((s1[0], s1[1]), (s2[0], s2[1])))
        with self._lock:
            if ok:
                self._valid += 1
            else:
                self._invalid += 1
        return ok
