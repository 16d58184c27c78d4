"""
paths.py
--------

``og.PathGeometric`` to and from ``(n, 2)`` / ``(n, 3)`` arrays, headings
along a polyline, and a strict validity test of a path against a
``SpaceInformation``.

Rules (OMPL 2.0.1 Python bindings): ``PathGeometric.getStates()`` is a copy
of the pointer list, ``PathGeometric.append`` clones the state it is given
(so a path built here owns its states), ``PathGeometric.clear()`` frees its
states, and a path has no ``getSpaceInformation()`` (the space kind of a path
is inferred from the type of its first state).
"""

from __future__ import annotations

import math

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .._checks import finite_points
from ..base.spaces import array_to_state, space_bounds, space_kind, state_to_array
from ..errors import InputError
from ..typed import ArrayLike, NDArray, SpaceKind

__all__ = [
    "path_to_array", "array_to_path", "headings", "path_valid", "drop_straight", "end_state_asked",
    "states_in_bounds",
]


def drop_straight(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """
    The (n, 2) polyline without its interior vertices where it goes on straight
    (the same polyline, fewer states: an R2 path's motions cover the same points;
    not for SE2 states, whose headings follow the path).
    """
    pts = np.asarray(points)
    if len(pts) < 3:
        return pts
    # (the segments' lengths once each: the same products as hypot(a) * hypot(b) per vertex)
    d = pts[1:] - pts[:-1]
    dx, dy = d[:, 0], d[:, 1]
    ax, ay, bx, by = dx[:-1], dy[:-1], dx[1:], dy[1:]
    h = np.hypot(dx, dy)
    cross = ax * by - ay * bx
    dot = ax * bx + ay * by
    straight = (np.abs(cross) <= 1e-12 * (h[:-1] * h[1:])) & (dot > 0.0)
    if not straight.any():
        return pts
    keep = np.ones(len(pts), dtype=bool)
    keep[1:-1] = ~straight
    return pts[keep]


def path_to_array(
    path: og.PathGeometric, kind: SpaceKind | str | None = None
) -> NDArray[np.float64]:
    """
    The states of a path as an array (the path is not modified).

    Parameters
    ----------
    path : ompl.geometric.PathGeometric
    kind : SpaceKind or None
      Inferred from the type of the path's states when None (an empty path
      gives a (0, 2) array).

    Returns
    -------
    points : (n, 2) float, metres, for R2; (n, 3) float (x, y, yaw) for SE2
    """
    n = path.getStateCount()
    if kind is None:
        se2 = bool(n) and isinstance(path.getState(0), ob.SE2StateType)
        kind = SpaceKind.SE2 if se2 else SpaceKind.R2
    kind = SpaceKind.parse(kind, "kind")
    if kind is SpaceKind.SE2:
        out = np.empty((n, 3), dtype=np.float64)
        for i in range(n):
            out[i] = state_to_array(path.getState(i), kind)
        return out
    # R2: two lists of floats, one array (a per-state array costs more than the state access;
    # floats are not tracked by the garbage collector, per-row lists are)
    get = path.getState
    xs, ys = [0.0] * n, [0.0] * n
    for i in range(n):
        st = get(i)
        xs[i] = st[0]
        ys[i] = st[1]
    out = np.empty((n, 2), dtype=np.float64)
    out[:, 0], out[:, 1] = xs, ys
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
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise InputError(f"`points` must be a finite (n, 2) or (n, 3) array, got shape {p.shape}")
    p = finite_points(p, "points", dim=p.shape[1])
    if kind is SpaceKind.SE2 and p.shape[1] == 2:
        yaw = headings(p)
        if len(p):
            if start_yaw is not None:
                yaw[0] = start_yaw
            if goal_yaw is not None:
                yaw[-1] = goal_yaw
        p = np.column_stack([p, yaw])
    path = og.PathGeometric(si)
    if kind is SpaceKind.SE2:
        for row in p:
            path.append(array_to_state(si, row, kind))
        return path
    # R2: one scratch state, copied by append (PathGeometric owns a clone of what it is given);
    # the coordinates as two lists of floats (per-row lists would cost garbage collections)
    st = si.allocState()
    append = path.append
    for x, y in zip(p[:, 0].tolist(), p[:, 1].tolist()):
        st[0] = x
        st[1] = y
        append(st)
    return path


def end_state_asked(si: ob.SpaceInformation) -> bool:
    """
    True iff ``si.checkMotion(s1, s2)`` itself asks ``si.isValid(s2)``: si's motion
    validator is OMPL's own C++ ``DiscreteMotionValidator`` (what ``si.setup()``
    installs for R2 and SE2; it has no Python binding of its own, so it shows as the
    bare ``ob.MotionValidator``), whose ``checkMotion`` begins with
    ``if (!si_->isValid(s2)) return false``. Asking ``si.isValid(s2)`` before it then
    asks the same question twice. A validator written in Python (the project's FCL
    one, a user's) is a subclass and is not trusted with the end state: the FCL
    swept capsule is more lenient there than the FCL state check (by up to the
    world's ``GRID_EPS`` shrink, measured).
    """
    mv = si.getMotionValidator()
    return mv is not None and type(mv) is ob.MotionValidator


def states_in_bounds(si: ob.SpaceInformation, path: og.PathGeometric,
                     points: NDArray[np.float64] | None = None) -> bool:  # fmt: skip
    """
    Every state of ``path`` satisfies si's bounds. With the path's (n, >= 2) ``points``
    of an R2 space (or an SE2 path made by :func:`array_to_path`, whose yaws are
    wrapped), a state strictly inside the position bounds is in bounds (a cheap exact
    test) and si is asked only about the others.
    """
    n = path.getStateCount()
    todo: list[int] | range = range(n)
    if points is not None and len(points) == n:
        try:
            (x0, y0), (x1, y1) = space_bounds(si)
            p = points
            inside = (p[:, 0] > x0) & (p[:, 0] < x1) & (p[:, 1] > y0) & (p[:, 1] < y1)
            todo = np.flatnonzero(~inside).tolist()
        except InputError:
            pass
    return all(si.satisfiesBounds(path.getState(i)) for i in todo)


def path_valid(si: ob.SpaceInformation, path: og.PathGeometric,
               points: NDArray[np.float64] | None = None) -> tuple[bool, int]:  # fmt: skip
    """
    Is every state of ``path`` in bounds and valid, and every motion valid, for ``si``?

    Like ``PathGeometric.check()`` but strict (no state is "fixed"), and it
    stops at the first failure. Every state is asked, not only the first
    (OMPL's check relies on ``checkMotion`` testing its end state; a motion
    validator can be more lenient there than the validity checker: the FCL
    swept capsule against the FCL disc state check, by up to the world's
    ``GRID_EPS`` shrink, measured) -- unless the motion validator is OMPL's
    ``DiscreteMotionValidator`` (:func:`end_state_asked`), which asks it itself:
    then the bounds are tested here and ``PathGeometric.check()`` asks the rest in
    C++ (the same questions, once each).

    Parameters
    ----------
    points : (n, 2) or (n, 3) float, optional
      The path's states as an array (:func:`path_to_array`), for a cheap bounds test.

    Returns
    -------
    valid : bool
    motion_checks : int
      ``si.checkMotion`` calls made (for ``PathGeometric.check()``: all of them if
      valid, else an upper bound).
    """
    n = path.getStateCount()
    if n and end_state_asked(si):
        # (an SE2 path's yaws may be out of range: SE2 states are asked about their bounds)
        r2 = space_kind(si) is SpaceKind.R2
        if not states_in_bounds(si, path, points if r2 else None):
            return False, 0
        return bool(path.check()), n - 1
    checks = 0
    prev = None
    for i in range(n):
        s = path.getState(i)
        if not (si.satisfiesBounds(s) and si.isValid(s)):
            return False, checks
        if prev is not None:
            checks += 1
            if not si.checkMotion(prev, s):
                return False, checks
        prev = s
    return True, checks
