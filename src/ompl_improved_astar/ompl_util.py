"""
ompl_util.py
------------

The boundary between OMPL objects and the NumPy layer: states and
``og.PathGeometric`` to ``(n, 2)`` / ``(n, 3)`` arrays and back, for
``RealVectorStateSpace(2)`` and ``SE2StateSpace``, plus small helpers the
planners and the path simplifier share (space bounds, segment checkers built
from a ``SpaceInformation``).

Rules (OMPL 2.0.1 Python bindings): states are allocated with
``si.allocState()`` and never freed by hand (``si.freeState`` double-frees);
``PathGeometric.getStates()`` is a copy of the pointer list, and
``PathGeometric.append`` clones the state it is given, so a path built here
owns its states.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .errors import InputError
from .typed import ArrayLike, NDArray

log = logging.getLogger(__name__)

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

SPACE_R2 = "R2"
SPACE_SE2 = "SE2"


def space_kind(si_or_space) -> str:
    """
    Which of the supported 2-D state spaces ``si`` (or a state space) uses.

    Returns
    -------
    kind : {"R2", "SE2"}

    Raises
    ------
    InputError
      For any other state space (e.g. R^3, SO2, a custom compound space).
    """
    space = (
        si_or_space.getStateSpace() if isinstance(si_or_space, ob.SpaceInformation) else si_or_space
    )
    if isinstance(space, ob.SE2StateSpace):
        return SPACE_SE2
    if isinstance(space, ob.RealVectorStateSpace) and space.getDimension() == 2:
        return SPACE_R2
    raise InputError(
        "state space must be RealVectorStateSpace(2) or SE2StateSpace, got "
        f"{type(space).__name__} {space.getName()!r}"
    )


def space_bounds(si_or_space) -> NDArray[np.float64]:
    """
    The position bounds of a 2-D space.

    Returns
    -------
    bounds : (2, 2) float, metres
      ``[[xmin, ymin], [xmax, ymax]]``.

    Raises
    ------
    InputError
      If the bounds are not finite or empty.
    """
    space = (
        si_or_space.getStateSpace() if isinstance(si_or_space, ob.SpaceInformation) else si_or_space
    )
    space_kind(space)
    b = space.getBounds()
    out = np.array([list(b.low)[:2], list(b.high)[:2]], dtype=np.float64)
    if out.shape != (2, 2) or not np.all(np.isfinite(out)) or np.any(out[1] <= out[0]):
        raise InputError(f"state space bounds must be finite and non-empty, got {out.tolist()!r}")
    return out


def state_to_array(state, kind: str) -> NDArray[np.float64]:
    """
    One state as an array.

    Returns
    -------
    value : (2,) float for R2 (x, y metres); (3,) float for SE2 (x, y metres, yaw radians)
    """
    if kind == SPACE_SE2:
        return np.array([state.getX(), state.getY(), state.getYaw()], dtype=np.float64)
    return np.array([state[0], state[1]], dtype=np.float64)


def wrap_yaw(yaw: float) -> float:
    """
    An angle in OMPL's SO2 range [-pi, pi), radians.

    ``SO2StateSpace.satisfiesBounds`` rejects +pi (``atan2(0, -1)``, a robot
    facing -x), so every yaw written into a state goes through this.
    Angles already in [-pi, pi) are returned unchanged (bit for bit).
    """
    v = math.remainder(float(yaw), 2.0 * math.pi)
    return v - 2.0 * math.pi if v >= math.pi else v


def set_state(state, value: ArrayLike, kind: str) -> None:
    """
    Write (x, y) or (x, y, yaw) into an allocated state; an SE2 yaw defaults
    to 0 and is wrapped into OMPL's [-pi, pi) (:func:`wrap_yaw`).
    """
    v = np.asarray(value, dtype=np.float64).reshape(-1)
    if kind == SPACE_SE2:
        state.setXY(float(v[0]), float(v[1]))
        state.setYaw(wrap_yaw(v[2]) if len(v) > 2 else 0.0)
    else:
        state[0] = float(v[0])
        state[1] = float(v[1])


def array_to_state(si: ob.SpaceInformation, value: ArrayLike, kind: str | None = None):
    """
    A new state (allocated by ``si.allocState()``) holding ``value``.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    value : (2,) float, metres; or (3,) float (x, y, yaw) for SE2
    kind : {"R2", "SE2"} or None
      The space kind; looked up from ``si`` when None.
    """
    kind = kind or space_kind(si)
    s = si.allocState()
    set_state(s, value, kind)
    return s


def path_to_array(path: og.PathGeometric, kind: str | None = None) -> NDArray[np.float64]:
    """
    The states of a path as an array (the path is not modified).

    Parameters
    ----------
    path : ompl.geometric.PathGeometric
    kind : {"R2", "SE2"} or None
      Inferred from the type of the path's states when None (an empty path
      gives a (0, 2) array).

    Returns
    -------
    points : (n, 2) float, metres, for R2; (n, 3) float (x, y, yaw) for SE2
    """
    n = path.getStateCount()
    if kind is None:
        kind = SPACE_SE2 if n and isinstance(path.getState(0), ob.SE2StateType) else SPACE_R2
    width = 3 if kind == SPACE_SE2 else 2
    out = np.empty((n, width), dtype=np.float64)
    for i in range(n):
        out[i] = state_to_array(path.getState(i), kind)
    return out


def headings(points: ArrayLike) -> NDArray[np.float64]:
    """
    Heading along a polyline: each vertex faces its outgoing segment, the last
    vertex its incoming one; zero-length segments inherit the previous heading.

    Parameters
    ----------
    points : (n, 2) float, metres

    Returns
    -------
    yaw : (n,) float, radians in [-pi, pi) (OMPL's SO2 range: facing -x is -pi)
    """
    p = np.asarray(points, dtype=np.float64)[:, :2]
    n = len(p)
    yaw = np.zeros(n)
    if n < 2:
        return yaw
    d = np.diff(p, axis=0)
    seg = np.arctan2(d[:, 1], d[:, 0])
    nonzero = np.hypot(d[:, 0], d[:, 1]) > 0.0
    last = 0.0
    if np.any(nonzero):
        last = float(seg[np.argmax(nonzero)])
    for i in range(n - 1):
        if nonzero[i]:
            last = float(seg[i])
        yaw[i] = last
    yaw[-1] = yaw[-2]
    yaw[yaw >= math.pi] = -math.pi
    return yaw


def array_to_path(
    si: ob.SpaceInformation,
    points: ArrayLike,
    *,
    start_yaw: float | None = None,
    goal_yaw: float | None = None,
) -> og.PathGeometric:
    """
    A new ``og.PathGeometric`` through the given points.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      An R2 or SE2 space information.
    points : (n, 2) float, metres; or (n, 3) float (x, y, yaw) for SE2
      Vertices. For SE2 and (n, 2) input, each state's heading follows the
      path (:func:`headings`), with the first and last yaw replaced by
      ``start_yaw`` / ``goal_yaw`` when given.
    start_yaw, goal_yaw : float or None, radians
      SE2 only.

    Returns
    -------
    path : ompl.geometric.PathGeometric
      Owns clones of freshly allocated states.
    """
    kind = space_kind(si)
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in (2, 3) or not np.all(np.isfinite(p)):
        raise InputError(f"`points` must be a finite (n, 2) or (n, 3) array, got shape {p.shape}")
    if kind == SPACE_SE2 and p.shape[1] == 2:
        yaw = headings(p)
        if len(p):
            if start_yaw is not None:
                yaw[0] = start_yaw
            if goal_yaw is not None:
                yaw[-1] = goal_yaw
        p = np.column_stack([p, yaw])
    path = og.PathGeometric(si)
    for row in p:
        path.append(array_to_state(si, row, kind))
    return path


def path_valid(si: ob.SpaceInformation, path: og.PathGeometric) -> tuple[bool, int]:
    """
    Is every state of ``path`` in bounds and valid, and every motion valid, for ``si``?

    Like ``PathGeometric.check()`` but strict (no state is "fixed"), and it
    stops at the first failure.

    Returns
    -------
    valid : bool
    motion_checks : int
      ``si.checkMotion`` calls made.
    """
    checks = 0
    prev = None
    for i in range(path.getStateCount()):
        s = path.getState(i)
        if not (si.satisfiesBounds(s) and si.isValid(s)):
            return False, checks
        if prev is not None:
            checks += 1
            if not si.checkMotion(prev, s):
                return False, checks
        prev = s
    return True, checks


class StateSegmentChecker:
    """
    A segment checker (the project's protocol: ``checker(p, q) -> bool`` on
    (2,) world points, ``many``, ``point_free``, ``checks``) backed by a
    ``SpaceInformation``: ``si.isValid`` on the end state and
    ``si.checkMotion`` on the segment, i.e. whatever motion validator the
    problem uses (OMPL's DiscreteMotionValidator by default).

    For SE2 the robot is taken to translate along the segment facing its
    direction (both end states get the heading of p -> q).

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    """

    def __init__(self, si: ob.SpaceInformation):
        self.si = si
        self.kind = space_kind(si)
        self._a = si.allocState()
        self._b = si.allocState()
        self.checks = 0

    def _load(self, p, q) -> None:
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
    The conjunction of several segment checkers: free iff every one says free.
    ``checks`` counts calls of this object.
    """

    def __init__(self, *checkers):
        self.checkers = [c for c in checkers if c is not None]
        self.checks = 0

    def __call__(self, p: ArrayLike, q: ArrayLike) -> bool:
        self.checks += 1
        return all(c(p, q) for c in self.checkers)

    def many(self, p: ArrayLike, q: ArrayLike) -> NDArray[np.bool_]:
        P, Q = np.atleast_2d(p), np.atleast_2d(q)
        out = np.ones(len(P), dtype=bool)
        self.checks += len(P)
        for c in self.checkers:
            idx = np.flatnonzero(out)
            if len(idx) == 0:
                break
            if hasattr(c, "many"):
                out[idx] = np.asarray(c.many(P[idx], Q[idx]), dtype=bool)
            else:
                out[idx] = [bool(c(a, b)) for a, b in zip(P[idx], Q[idx], strict=True)]
        return out

    def point_free(self, p: ArrayLike) -> bool:
        return all(c.point_free(p) for c in self.checkers if hasattr(c, "point_free"))
