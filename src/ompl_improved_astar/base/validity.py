"""
validity.py
-----------

:class:`FclStateValidityChecker`, an ``ob.StateValidityChecker`` over an
:class:`~ompl_improved_astar.collision.FclWorld`, and the robot
:class:`Footprint` it places: a disc (radius >= 0) or a simple polygon given
in the robot frame, extruded like the obstacles. States of
``RealVectorStateSpace(2)`` are (x, y) points; of ``SE2StateSpace`` (and the
Dubins and Reeds-Shepp spaces) (x, y, yaw) poses.

A state is exact for every footprint: a disc is one distance query; a
polygon is split into convex pieces, each tested as one ``fcl.Convex``
prism, after a fast accept (the disc of the footprint's reach about the
reference point is free). The motions are in
:mod:`ompl_improved_astar.base.motion_validators`.

The C++ validity counters are not reachable from Python, so the checker
keeps its own ``valid_count`` / ``invalid_count``
(:class:`VerdictCounter`).
"""

from __future__ import annotations

import logging
import math
import threading
from typing import cast

import numpy as np
from ompl import base as ob

from .._checks import non_negative
from ..errors import InputError
from ..fcl import FclWorld, convex_pieces
from ..typed import ArrayLike, NDArray, Number
from .spaces import _is_se2, space_kind, state_pose

log = logging.getLogger(__name__)

__all__ = ["Footprint", "FclStateValidityChecker", "VerdictCounter", "state_pose"]


class Footprint:
    """
    A planar robot shape in the robot frame (metres; the state's (x, y) is the frame's origin).

    Use :meth:`disc`, :meth:`polygon` or :meth:`coerce`.
    """

    def __init__(self, radius: float | None = None, vertices: NDArray[np.float64] | None = None):
        #: the disc's radius, metres (None for a polygon)
        self.radius = radius
        #: the polygon's (n, 2) vertices in the robot frame (None for a disc)
        self.vertices = vertices
        self.pieces = None if vertices is None else convex_pieces(vertices)
        #: largest distance of a footprint point from the frame origin (metres)
        self.reach = (
            float(radius or 0.0)
            if vertices is None
            else float(np.max(np.linalg.norm(vertices, axis=1)))
        )

    @classmethod
    def disc(cls, radius: Number = 0.0) -> Footprint:
        """A disc of ``radius`` metres (>= 0; 0 is a point robot) centred on the reference point."""
        return cls(radius=non_negative(radius, "radius"))

    @classmethod
    def polygon(cls, vertices: ArrayLike) -> Footprint:
        """A simple polygon, (n, 2) vertices in order in the robot frame (convex or not)."""
        v = np.asarray(vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
            raise InputError(
                "footprint `vertices` must be (n, 2) finite numbers with n >= 3, "
                f"got {np.asarray(vertices).tolist()!r}"
            )
        return cls(vertices=v)

    @classmethod
    def coerce(cls, footprint: Footprint | Number | ArrayLike | None) -> Footprint:
        """A :class:`Footprint` from None (a point), a disc radius or polygon vertices."""
        if footprint is None:
            return cls.disc(0.0)
        if isinstance(footprint, Footprint):
            return footprint
        if np.isscalar(footprint):
            return cls.disc(cast(Number, footprint))  # disc() checks it is a number
        return cls.polygon(footprint)

    @property
    def is_disc(self) -> bool:
        return self.vertices is None

    def placed(self, x: float, y: float, yaw: float) -> list[NDArray[np.float64]]:
        """The convex pieces at pose (x, y, yaw), world metres."""
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, -s], [s, c]])
        if self.pieces is None:
            raise InputError("a disc footprint has no polygon pieces")
        return [piece @ rot.T + (x, y) for piece in self.pieces]

    def __repr__(self) -> str:
        if self.vertices is None:
            return f"Footprint.disc({self.radius:g})"
        return f"Footprint.polygon({self.vertices.tolist()!r})"


class VerdictCounter:
    """Thread-safe valid / invalid verdict counts (OMPL's C++ counters are unreachable)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.valid_count = 0
        self.invalid_count = 0

    def count(self, ok: bool) -> bool:
        """Count ``ok`` and return it."""
        with self._lock:
            if ok:
                self.valid_count += 1
            else:
                self.invalid_count += 1
        return ok

    def add(self, valid: int, invalid: int) -> None:
        """Count ``valid`` valid and ``invalid`` invalid verdicts at once (batches)."""
        with self._lock:
            self.valid_count += valid
            self.invalid_count += invalid

    def reset(self) -> None:
        with self._lock:
            self.valid_count = self.invalid_count = 0


def _check_world(world: object) -> FclWorld:
    if not isinstance(world, FclWorld):
        raise InputError(f"`world` must be an FclWorld, got {type(world).__name__}")
    return world


class FclStateValidityChecker(ob.StateValidityChecker):
    """
    A state is valid iff the robot footprint at its pose is free in the FCL world.

    Parameters
    ----------
    si : ob.SpaceInformation
      Of a ``RealVectorStateSpace(2)`` or an ``SE2StateSpace``.
    world : FclWorld
      The obstacles (``FclWorld.from_grid(grid)`` or ``FclWorld.from_mesh(path, z)``).
    footprint : Footprint, float or (n, 2) array
      A :class:`Footprint`, a disc radius in metres, or polygon vertices in the
      robot frame. Default: a point.

    Attributes
    ----------
    valid_count, invalid_count : int
      ``isValid`` verdicts so far.

    Thread-safe: the world's FCL probes are per thread and the counters are locked.
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        world: FclWorld,
        footprint: Footprint | Number | ArrayLike | None = None,
    ) -> None:
        super().__init__(si)
        self.world = _check_world(world)
        self.footprint = Footprint.coerce(footprint)
        self._kind = space_kind(si)
        self._counter = VerdictCounter()

    @property
    def valid_count(self) -> int:
        return self._counter.valid_count

    @property
    def invalid_count(self) -> int:
        return self._counter.invalid_count

    def reset_counts(self) -> None:
        self._counter.reset()

    def add_counts(self, valid: int, invalid: int) -> None:
        """Count verdicts of a batch query (``valid`` valid and ``invalid`` invalid ones)."""
        self._counter.add(valid, invalid)

    def pose_free(self, x: float, y: float, yaw: float = 0.0) -> bool:
        """True iff the footprint at the world pose is free (no counting)."""
        fp = self.footprint
        w = self.world
        if fp.is_disc:
            return w.point_free_xy(x, y, fp.reach)  # a disc's reach is its radius
        # fast accept: the disc circumscribing the footprint is free
        if w.point_free_xy(x, y, fp.reach):
            return True
        return w.pieces_free(fp.placed(x, y, yaw))

    def isValid(self, state: ob.State) -> bool:
        x, y, yaw = state_pose(state, self._kind)
        return self._counter.count(self.pose_free(x, y, yaw))

    @property
    def xy_only(self) -> bool:
        """
        True iff a verdict depends on the state's (x, y) only: an R2 space (yaw 0), or a
        disc footprint (its pose check ignores the yaw). Then :meth:`valid_xy` is ``isValid``.
        """
        return self.footprint.is_disc or not _is_se2(self._kind)

    def valid_xy(self, x: float, y: float) -> bool:
        """
        ``isValid`` of a state at (x, y) without an OMPL state (counted): the same
        verdict, bit for bit, when :attr:`xy_only` (the same query on the same floats;
        for batch validation that skips OMPL's per-state Python callback).
        """
        return self._counter.count(self.pose_free(x, y, 0.0))

    def poses_free_xy(self, points: NDArray[np.float64]) -> NDArray[np.bool_]:
        """
        :meth:`pose_free` at yaw 0 of every row of an (m, 2) float64 array (no counting):
        the verdicts of :meth:`valid_xy`, batched (:meth:`FclWorld.points_free_xy`; a polygon
        asks its pieces only where the disc of its reach is not free, as :meth:`pose_free`).
        """
        fp = self.footprint
        ok = self.world.points_free_xy(points, fp.reach)  # a disc's reach is its radius
        if not fp.is_disc:
            w = self.world
            for i in np.flatnonzero(~ok).tolist():
                x, y = float(points[i, 0]), float(points[i, 1])
                ok[i] = w.pieces_free(fp.placed(x, y, 0.0))
        return ok

    def clearance(self, state: ob.State) -> float:
        """Distance (metres) from the footprint to the nearest obstacle or bound; 0 if invalid."""
        x, y, yaw = state_pose(state, self._kind)
        fp = self.footprint
        w = self.world
        if fp.is_disc:
            if not w.point_free_xy(x, y, fp.reach):  # a disc's reach is its radius
                return 0.0
            return max(0.0, w.clearance((x, y)) - fp.reach)
        pieces = fp.placed(x, y, yaw)
        if not w.pieces_free(pieces):
            return 0.0
        return min(w.polygon_clearance(p) for p in pieces)
