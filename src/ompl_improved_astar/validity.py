"""
validity.py
-----------

OMPL adapters over an :class:`~ompl_improved_astar.collision.FclWorld`:
:class:`FclStateValidityChecker` (``ob.StateValidityChecker``) and
:class:`FclMotionValidator` (``ob.MotionValidator``), for
``RealVectorStateSpace(2)`` (states are (x, y) points) and ``SE2StateSpace``
(x, y, yaw; Dubins and Reeds-Shepp spaces for states only, since their motions
are curves), with a robot :class:`Footprint`: a disc (radius >= 0) or a simple
polygon given in the robot frame, extruded like the obstacles.

What is exact:

* **disc** (any space): states and motions are exact. The motion of a disc
  centred on the reference point does not depend on the rotation, and its
  swept area is the capsule along the segment (see :meth:`FclWorld.segment_free`).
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

The C++ motion counters are not reachable from Python, so both classes keep
their own ``valid_count`` / ``invalid_count``.
"""

from __future__ import annotations

import logging
import math
import threading

import numpy as np
from ompl import base as ob

from .collision import FclWorld, _check_radius, convex_pieces
from .errors import InputError
from .typed import ArrayLike, NDArray, Number

log = logging.getLogger(__name__)

__all__ = ["Footprint", "FclStateValidityChecker", "FclMotionValidator", "state_pose"]


class Footprint:
    """
    A planar robot shape in the robot frame (metres; the state's (x, y) is the frame's origin).

    Use :meth:`disc` or :meth:`polygon`.
    """

    def __init__(self, radius: float | None = None, vertices: NDArray[np.float64] | None = None):
        self.radius = radius
        self.vertices = vertices
        self.pieces = None if vertices is None else convex_pieces(vertices)
        #: largest distance of a footprint point from the frame origin (metres)
        self.reach = radius if vertices is None else float(np.max(np.linalg.norm(vertices, axis=1)))

    @classmethod
    def disc(cls, radius: Number = 0.0) -> Footprint:
        """A disc of ``radius`` metres (>= 0; 0 is a point robot) centred on the reference point."""
        return cls(radius=_check_radius(radius))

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

    @property
    def is_disc(self) -> bool:
        return self.vertices is None

    def placed(self, x: float, y: float, yaw: float) -> list[NDArray[np.float64]]:
        """The convex pieces at pose (x, y, yaw), world metres."""
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, -s], [s, c]])
        return [piece @ rot.T + (x, y) for piece in self.pieces]

    def __repr__(self) -> str:
        if self.is_disc:
            return f"Footprint.disc({self.radius:g})"
        return f"Footprint.polygon({self.vertices.tolist()!r})"


def _as_footprint(footprint) -> Footprint:
    if footprint is None:
        return Footprint.disc(0.0)
    if isinstance(footprint, Footprint):
        return footprint
    if np.isscalar(footprint):
        return Footprint.disc(footprint)
    return Footprint.polygon(footprint)


_CURVED = tuple(
    getattr(ob, name) for name in ("DubinsStateSpace", "ReedsSheppStateSpace") if hasattr(ob, name)
)


def _space_kind(si: ob.SpaceInformation, motions: bool = False) -> str:
    space = si.getStateSpace()
    if motions and _CURVED and isinstance(space, _CURVED):
        raise InputError(
            f"state space {space.getName()!r} interpolates along curves; FclMotionValidator "
            "checks straight SE2 motions only (use OMPL's DiscreteMotionValidator there)"
        )
    if isinstance(space, ob.SE2StateSpace):  # also Dubins / Reeds-Shepp for states
        return "se2"
    if isinstance(space, ob.RealVectorStateSpace) and space.getDimension() == 2:
        return "r2"
    raise InputError(
        f"state space {space.getName()!r} is not supported: "
        "use RealVectorStateSpace(2) or SE2StateSpace"
    )


def state_pose(state, kind: str) -> tuple[float, float, float]:
    """(x, y, yaw) of an OMPL state; ``kind`` is ``"r2"`` (yaw 0) or ``"se2"``."""
    if kind == "se2":
        return state.getX(), state.getY(), state.getYaw()
    return state[0], state[1], 0.0


def _angle_diff(a: float, b: float) -> float:
    """OMPL's SO2 interpolation direction: b - a the shorter way, in [-pi, pi]."""
    d = b - a
    if abs(d) <= math.pi:
        return d
    return d - 2.0 * math.pi if d > 0 else d + 2.0 * math.pi


class _Counter:
    def __init__(self):
        self._lock = threading.Lock()
        self.valid_count = 0
        self.invalid_count = 0

    def count(self, ok: bool) -> bool:
        with self._lock:
            if ok:
                self.valid_count += 1
            else:
                self.invalid_count += 1
        return ok

    def reset(self) -> None:
        with self._lock:
            self.valid_count = self.invalid_count = 0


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

    def __init__(self, si: ob.SpaceInformation, world: FclWorld, footprint=None):
        super().__init__(si)
        if not isinstance(world, FclWorld):
            raise InputError(f"`world` must be an FclWorld, got {type(world).__name__}")
        self.world = world
        self.footprint = _as_footprint(footprint)
        self._kind = _space_kind(si)
        self._counter = _Counter()

    @property
    def valid_count(self) -> int:
        return self._counter.valid_count

    @property
    def invalid_count(self) -> int:
        return self._counter.invalid_count

    def reset_counts(self) -> None:
        self._counter.reset()

    def pose_free(self, x: float, y: float, yaw: float = 0.0) -> bool:
        """True iff the footprint at the world pose is free (no counting)."""
        fp = self.footprint
        if fp.is_disc:
            return self.world._point_free(x, y, fp.radius / self.world._scale)
        # fast accept: the disc circumscribing the footprint is free
        if self.world._point_free(x, y, fp.reach / self.world._scale):
            return True
        return self.world.pieces_free(fp.placed(x, y, yaw))

    def isValid(self, state) -> bool:
        x, y, yaw = state_pose(state, self._kind)
        return self._counter.count(self.pose_free(x, y, yaw))

    def clearance(self, state) -> float:
        """Distance (metres) from the footprint to the nearest obstacle or bound; 0 if invalid."""
        x, y, yaw = state_pose(state, self._kind)
        fp = self.footprint
        if fp.is_disc:
            if not self.world._point_free(x, y, fp.radius / self.world._scale):
                return 0.0
            return max(0.0, self.world.clearance((x, y)) - fp.radius)
        pieces = fp.placed(x, y, yaw)
        if not self.world.pieces_free(pieces):
            return 0.0
        return min(self.world.polygon_clearance(p) for p in pieces)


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
      As for :class:`FclStateValidityChecker`.
    tolerance : float, metres, optional
      For rotating polygon footprints only: how far a sub-motion's test hull
      may extend beyond the swept area; default 1% of the footprint's reach.

    Attributes
    ----------
    valid_count, invalid_count : int
      ``checkMotion`` verdicts so far (OMPL's C++ counters are unreachable).

    Only the two-argument ``checkMotion(s1, s2)`` is overridable from Python.
    Thread-safe: the world's FCL probes are per thread and the counters are locked.
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        world: FclWorld,
        footprint=None,
        tolerance: Number | None = None,
    ):
        super().__init__(si)
        if not isinstance(world, FclWorld):
            raise InputError(f"`world` must be an FclWorld, got {type(world).__name__}")
        self.world = world
        self.footprint = _as_footprint(footprint)
        self._kind = _space_kind(si, motions=True)
        if tolerance is None:
            tolerance = 0.01 * (self.footprint.reach or 1.0)
        tol = float(tolerance)
        if not math.isfinite(tol) or tol <= 0.0:
            raise InputError(f"`tolerance` must be a finite number > 0, got {tolerance!r}")
        self.tolerance = tol
        self._counter = _Counter()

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

    def checkMotion(self, s1, s2) -> bool:
        a = state_pose(s1, self._kind)
        b = state_pose(s2, self._kind)
        return self._counter.count(self.motion_free(a, b))

    def motion_free(self, a: tuple[float, float, float], b: tuple[float, float, float]) -> bool:
        """True iff the footprint moving from pose a to pose b (x, y, yaw) is free."""
        fp = self.footprint
        w = self.world
        if fp.is_disc:
            return w._segment_free(a[0], a[1], b[0], b[1], fp.radius / w._scale)
        # fast accept: every footprint point stays within `reach` of the reference point's segment
        if w._segment_free(a[0], a[1], b[0], b[1], fp.reach / w._scale):
            return True
        dyaw = _angle_diff(a[2], b[2]) if self._kind == "se2" else 0.0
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
