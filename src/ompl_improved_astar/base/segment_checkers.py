"""
segment_checkers.py
-------------------

Segment checkers (the project's protocol, :class:`~ompl_improved_astar.typed.SegmentChecker`)
on the OMPL side: :class:`StateSegmentChecker` asks a ``SpaceInformation``
(its validity checker and motion validator), :class:`AllSegmentChecker` is
the conjunction of several checkers.
"""

from __future__ import annotations

import math

import numpy as np
from ompl import base as ob

from ..typed import ArrayLike, BatchSegmentChecker, NDArray, PointChecker, SegmentChecker
from .spaces import set_state, space_kind

__all__ = ["StateSegmentChecker", "AllSegmentChecker"]


class StateSegmentChecker:
    """
    A segment checker (``checker(p, q) -> bool`` on (2,) world points, plus
    ``many``, ``point_free``, ``checks``) backed by a ``SpaceInformation``:
    ``si.isValid`` on both end states and ``si.checkMotion`` on the segment,
    i.e. whatever motion validator the problem uses (OMPL's
    DiscreteMotionValidator by default).

    For SE2 the robot is taken to translate along the segment facing its
    direction (both end states get the heading of p -> q).

    Parameters
    ----------
    si : ompl.base.SpaceInformation

    Not thread-safe (two scratch states).
    """

    def __init__(self, si: ob.SpaceInformation):
        self.si = si
        self.kind = space_kind(si)
        self._a = si.allocState()
        self._b = si.allocState()
        self.checks = 0

    def _load(self, p: ArrayLike, q: ArrayLike) -> None:
        yaw = math.atan2(float(q[1]) - float(p[1]), float(q[0]) - float(p[0]))
        set_state(self._a, (p[0], p[1], yaw), self.kind)
        set_state(self._b, (q[0], q[1], yaw), self.kind)

    def __call__(self, p: ArrayLike, q: ArrayLike) -> bool:
        self.checks += 1
        self._load(p, q)
        si = self.si
        return bool(
            si.satisfiesBounds(self._a)
            and si.satisfiesBounds(self._b)
            and si.isValid(self._a)
            and si.isValid(self._b)
            and si.checkMotion(self._a, self._b)
        )

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, True = free."""
        P, Q = np.atleast_2d(p), np.atleast_2d(q)
        return np.array([self(a, b) for a, b in zip(P, Q, strict=True)], dtype=bool)

    def point_free(self, p: ArrayLike) -> bool:
        """True iff the state at p (heading 0 for SE2) is in bounds and valid."""
        set_state(self._a, (p[0], p[1], 0.0), self.kind)
        return bool(self.si.satisfiesBounds(self._a) and self.si.isValid(self._a))


class AllSegmentChecker:
    """
    The conjunction of several segment checkers: free iff every one says free
    (asked in order, so put the cheap exact ones first). ``checks`` counts
    calls of this object; ``point_free`` asks the checkers that can test points.

    Parameters
    ----------
    *checkers : SegmentChecker or None
      None entries are dropped.
    """

    def __init__(self, *checkers: SegmentChecker | None):
        self.checkers = [c for c in checkers if c is not None]
        self.checks = 0

    def __call__(self, p: ArrayLike, q: ArrayLike) -> bool:
        self.checks += 1
        return all(c(p, q) for c in self.checkers)

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool; each checker sees only the segments still free."""
        P, Q = np.atleast_2d(p), np.atleast_2d(q)
        out = np.ones(len(P), dtype=bool)
        self.checks += len(P)
        for c in self.checkers:
            idx = np.flatnonzero(out)
            if len(idx) == 0:
                break
            if isinstance(c, BatchSegmentChecker):
                out[idx] = np.asarray(c.many(P[idx], Q[idx]), dtype=bool)
            else:
                out[idx] = [bool(c(a, b)) for a, b in zip(P[idx], Q[idx], strict=True)]
        return out

    def point_free(self, p: ArrayLike) -> bool:
        return all(c.point_free(p) for c in self.checkers if isinstance(c, PointChecker))
