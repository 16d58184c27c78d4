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

from ..typed import (
    ArrayLike,
    BatchSegmentChecker,
    NDArray,
    PointChecker,
    PointLike,
    SegmentChecker,
    SpaceKind,
)
from .spaces import set_state, space_kind, wrap_yaw

__all__ = ["StateSegmentChecker", "AllSegmentChecker"]


class StateSegmentChecker:
    """
    A segment checker (``checker(p, q) -> bool`` on (2,) world points, plus
    ``many``, ``point_free``, ``checks``) backed by a ``SpaceInformation``:
    bounds and ``si.isValid`` on the start state, bounds and ``si.checkMotion``
    (which, by OMPL's contract, tests the end state) on the segment, i.e.
    whatever motion validator the problem uses (OMPL's DiscreteMotionValidator
    by default). The last valid start and end poses are remembered, so the
    many segments pruning tests from one anchor, and a chain of chords, test
    their shared point once.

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
        self._se2 = self.kind is SpaceKind.SE2
        self._a = si.allocState()
        self._b = si.allocState()
        #: the last start pose found valid: pruning tests many segments from one anchor
        self._valid_a: tuple[float, float, float] | None = None
        self._valid_b: tuple[float, float, float] | None = None
        self.checks = 0

    def _put(self, state: ob.State, x: float, y: float, yaw: float) -> None:
        if self._se2:
            state.setXY(x, y)
            state.setYaw(wrap_yaw(yaw))
        else:
            state[0] = x
            state[1] = y

    def __call__(self, p: PointLike, q: PointLike) -> bool:
        self.checks += 1
        px, py, qx, qy = float(p[0]), float(p[1]), float(q[0]), float(q[1])
        yaw = math.atan2(qy - py, qx - px) if self._se2 else 0.0
        si, a, b = self.si, self._a, self._b
        self._put(a, px, py, yaw)
        self._put(b, qx, qy, yaw)
        key = (px, py, yaw)
        if key != self._valid_a and key != self._valid_b:
            if not (si.satisfiesBounds(a) and si.isValid(a)):
                return False
            self._valid_a = key
        # checkMotion tests s2 (OMPL's contract: the motion includes its end state)
        ok = bool(si.satisfiesBounds(b) and si.checkMotion(a, b))
        if ok:  # a chain of segments (a B-spline's chords) starts where the last one ended
            self._valid_b = (qx, qy, yaw)
        return ok

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        """(m, 2), (m, 2) metres -> (m,) bool, True = free."""
        P, Q = np.atleast_2d(p), np.atleast_2d(q)
        return np.array([self(a, b) for a, b in zip(P, Q, strict=True)], dtype=bool)

    def point_free(self, p: PointLike) -> bool:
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

    def __call__(self, p: PointLike, q: PointLike) -> bool:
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

    def point_free(self, p: PointLike) -> bool:
        return all(c.point_free(p) for c in self.checkers if isinstance(c, PointChecker))
