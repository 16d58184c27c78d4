"""
motion_validators.py
--------------------

:class:`FclMotionValidator`, an ``ob.MotionValidator`` over an
:class:`~ompl_improved_astar.collision.FclWorld` for a robot
:class:`~ompl_improved_astar.base.validity.Footprint`, on
``RealVectorStateSpace(2)`` and ``SE2StateSpace`` (not Dubins / Reeds-Shepp:
their motions are curves).

What is exact:

* **disc** (any space): motions are exact. The motion of a disc centred on
  the reference point does not depend on the rotation, and its swept area is
  the capsule along the segment (see :meth:`FclWorld.segment_free`).
* **polygon, translation only** (R^2, or SE2 motions with equal yaw): exact.
  The footprint is split into convex pieces; the area one piece sweeps under
  a translation is the convex hull of its start and end copies, tested with
  one ``fcl.Convex`` prism.
* Polygons first try a fast accept: if the disc of the footprint's reach (its
  circumscribed disc about the reference point) sweeps free space, so does
  the footprint, whatever it does on the way.
* **polygon with rotation** (SE2): conservative. The motion follows OMPL's SE2
  interpolation (x, y linear, yaw the shorter way); it is cut into sub-motions
  whose rotation is small enough that each piece point deviates at most
  ``tolerance`` metres from the straight chord between its end positions, and
  each sub-motion is tested with the hull of the piece's end copies grown by
  ``tolerance``. A motion accepted is free; a motion passing within
  ``tolerance`` of an obstacle may be rejected.

FCL's ``continuousCollide`` is not used: in python-fcl it has no BVH-vs-convex
guarantees we could test, while the hulls above are exact or conservative by
construction.
"""

from __future__ import annotations

import math

import numpy as np
from ompl import base as ob

from .._checks import positive
from ..fcl import FclWorld
from ..typed import ArrayLike, NDArray, Number, SpaceKind
from .spaces import space_kind, state_pose
from .validity import Footprint, VerdictCounter, _check_world

__all__ = ["FclMotionValidator"]


def _angle_diff(a: float, b: float) -> float:
    """OMPL's SO2 interpolation direction: b - a the shorter way, in [-pi, pi]."""
    d = b - a
    if abs(d) <= math.pi:
        return d
    return d - 2.0 * math.pi if d > 0 else d + 2.0 * math.pi


class FclMotionValidator(ob.MotionValidator):
    """
    A motion is valid iff the robot sweeps free space between two states (see the module notes).

    Parameters
    ----------
    si : ob.SpaceInformation
      Of a ``RealVectorStateSpace(2)`` or an ``SE2StateSpace``.
    world : FclWorld
      The obstacles.
    footprint : Footprint, float or (n, 2) array
      As for :class:`~ompl_improved_astar.base.validity.FclStateValidityChecker`.
    tolerance : float, metres, optional
      For rotating polygon footprints only: how far a sub-motion's test hull
      may extend beyond the swept area; default 1% of the footprint's reach.

    Attributes
    ----------
    valid_count, invalid_count : int
      ``checkMotion`` verdicts so far (OMPL's C++ counters are unreachable).

    Only the two-argument ``checkMotion(s1, s2)`` is overridable from Python.
    :meth:`motions_free_xy` checks many motions at once (the grid planners' final check).
    Thread-safe: the world's FCL probes are per thread and the counters are locked.
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        world: FclWorld,
        footprint: Footprint | Number | ArrayLike | None = None,
        tolerance: Number | None = None,
    ) -> None:
        super().__init__(si)
        self.world = _check_world(world)
        self.footprint = Footprint.coerce(footprint)
        self._kind = space_kind(si, straight_motions=True)
        if tolerance is None:
            tolerance = 0.01 * (self.footprint.reach or 1.0)
        self.tolerance = positive(tolerance, "tolerance")
        self._counter = VerdictCounter()

    @property
    def valid_count(self) -> int:
        return self._counter.valid_count

    @property
    def invalid_count(self) -> int:
        return self._counter.invalid_count

    def valid_fraction(self) -> float:
        n = self.valid_count + self.invalid_count
        return self.valid_count / n if n else 1.0

    def reset_counts(self) -> None:
        self._counter.reset()

    def add_counts(self, valid: int, invalid: int) -> None:
        """Count verdicts of a batch query (``valid`` valid and ``invalid`` invalid ones)."""
        self._counter.add(valid, invalid)

    def checkMotion(self, s1: ob.State, s2: ob.State) -> bool:
        a = state_pose(s1, self._kind)
        b = state_pose(s2, self._kind)
        return self._counter.count(self.motion_free(a, b))

    @property
    def xy_only(self) -> bool:
        """
        True iff a verdict depends on the states' (x, y) only: an R2 space (yaw 0), or a
        disc footprint (its swept capsule ignores the yaw). Then :meth:`motion_valid_xy`
        is ``checkMotion``.
        """
        return self.footprint.is_disc or self._kind is not SpaceKind.SE2

    def motion_valid_xy(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """
        ``checkMotion`` between states at (x0, y0) and (x1, y1) without OMPL states
        (counted): the same verdict, bit for bit, when :attr:`xy_only` (for batch
        validation that skips OMPL's per-motion Python callback).
        """
        return self._counter.count(self.motion_free((x0, y0, 0.0), (x1, y1, 0.0)))

    def motions_free_xy(self, P: NDArray[np.float64], Q: NDArray[np.float64]) -> NDArray[np.bool_]:
        """
        :meth:`motion_free` between (P[i], yaw 0) and (Q[i], yaw 0) for the rows of (m, 2)
        float64 arrays (no counting): the verdicts of :meth:`motion_valid_xy`, batched
        (:meth:`FclWorld.segments_free_xy`: few FCL queries; a polygon tries its pieces
        only where the disc of its reach does not pass, as :meth:`motion_free`).
        """
        fp = self.footprint
        ok = self.world.segments_free_xy(P, Q, fp.reach)  # a disc's reach is its radius
        if not fp.is_disc:
            for i in np.flatnonzero(~ok).tolist():
                a = (float(P[i, 0]), float(P[i, 1]), 0.0)
                b = (float(Q[i, 0]), float(Q[i, 1]), 0.0)
                ok[i] = self.motion_free(a, b)
        return ok

    def motion_free(self, a: tuple[float, float, float], b: tuple[float, float, float]) -> bool:
        """True iff the footprint moving from pose a to pose b (x, y, yaw) is free."""
        fp = self.footprint
        w = self.world
        if fp.is_disc:
            return w.segment_free_xy(
                a[0], a[1], b[0], b[1], fp.reach
            )  # a disc's reach is its radius
        # fast accept: every footprint point stays within `reach` of the reference point's segment
        if w.segment_free_xy(a[0], a[1], b[0], b[1], fp.reach):
            return True
        dyaw = _angle_diff(a[2], b[2]) if self._kind is SpaceKind.SE2 else 0.0
        if not w.pieces_free(fp.placed(*a)):
            return False
        if dyaw == 0.0:
            steps, grow = 1, 0.0
        else:
            # a point at distance rho from the origin strays <= rho (1 - cos(dtheta/2)) off chord
            rho = fp.reach
            cap = 2.0 * math.acos(max(-1.0, 1.0 - self.tolerance / rho)) if rho > 0 else math.pi
            steps = max(1, math.ceil(abs(dyaw) / cap))
            grow = rho * (1.0 - math.cos(abs(dyaw) / steps / 2.0))
        prev = fp.placed(*a)
        for k in range(1, steps + 1):
            t = k / steps
            pose = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * dyaw)
            cur = fp.placed(*pose)
            for p0, p1 in zip(prev, cur):
                if not w.convex_free(np.vstack([p0, p1]), grow):
                    return False
            prev = cur
        return True
