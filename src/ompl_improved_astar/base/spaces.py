"""
spaces.py
---------

The 2-D state spaces the library plans in, and states as arrays:
:func:`space_kind` (the ONE place a space is classified as R2 or SE2),
:func:`space_bounds`, :func:`state_to_array` / :func:`array_to_state` /
:func:`set_state`, :func:`state_pose` and :func:`wrap_yaw`.

Rules (OMPL 2.0.1 Python bindings): states are allocated with
``si.allocState()`` and never freed by hand (``si.freeState`` double-frees:
the returned ``shared_ptr``'s deleter already frees the state).
"""

from __future__ import annotations

import math

import numpy as np
from ompl import base as ob

from ..errors import InputError
from ..typed import ArrayLike, NDArray, SpaceKind

__all__ = [
    "SpaceKind",
    "space_kind",
    "space_bounds",
    "state_to_array",
    "array_to_state",
    "set_state",
    "state_pose",
    "wrap_yaw",
]

#: state spaces whose motions are curves (Dubins, Reeds-Shepp): SE2 for states only
_CURVED = tuple(
    getattr(ob, name) for name in ("DubinsStateSpace", "ReedsSheppStateSpace") if hasattr(ob, name)
)


def _space(si_or_space: ob.SpaceInformation | ob.StateSpace) -> ob.StateSpace:
    if isinstance(si_or_space, ob.SpaceInformation):
        return si_or_space.getStateSpace()
    return si_or_space


def _is_se2(kind: SpaceKind | str) -> bool:
    """``kind`` is SE2 (a member, or its value in any case: ``"se2"`` was validity.py's spelling)."""
    if kind is SpaceKind.SE2:
        return True
    if kind is SpaceKind.R2:
        return False
    return SpaceKind.parse(kind, "kind") is SpaceKind.SE2


def space_kind(si_or_space: ob.SpaceInformation | ob.StateSpace, *, straight_motions: bool = False) -> SpaceKind:
    """
    Which of the supported 2-D state spaces ``si`` (or a state space) uses.

    Parameters
    ----------
    si_or_space : ompl.base.SpaceInformation or ompl.base.StateSpace
    straight_motions : bool
      Also require that motions are straight (x, y linear): refuses the
      Dubins and Reeds-Shepp spaces, which are SE2 for their states only.

    Returns
    -------
    kind : SpaceKind
      ``SpaceKind.R2`` (``RealVectorStateSpace(2)``) or ``SpaceKind.SE2``
      (``SE2StateSpace`` and its subclasses).

    Raises
    ------
    InputError
      For any other state space (e.g. R^3, SO2, a custom compound space), or
      a curved one with ``straight_motions``.
    """
    space = _space(si_or_space)
    if straight_motions and _CURVED and isinstance(space, _CURVED):
        raise InputError(
            f"state space {space.getName()!r} interpolates along curves; straight SE2 "
            "motions only (use OMPL's DiscreteMotionValidator there)"
        )
    if isinstance(space, ob.SE2StateSpace):
        return SpaceKind.SE2
    if isinstance(space, ob.RealVectorStateSpace) and space.getDimension() == 2:
        return SpaceKind.R2
    raise InputError(
        "state space must be RealVectorStateSpace(2) or SE2StateSpace, got "
        f"{type(space).__name__} {space.getName()!r}"
    )


def space_bounds(si_or_space: ob.SpaceInformation | ob.StateSpace) -> NDArray[np.float64]:
    """
    The position bounds of a 2-D space.

    Returns
    -------
    bounds : (2, 2) float, metres
      ``[[xmin, ymin], [xmax, ymax]]``.

    Raises
    ------
    InputError
      If the space is not 2-D, or its bounds are not finite or empty.
    """
    space = _space(si_or_space)
    space_kind(space)
    b = space.getBounds()
    out = np.array([list(b.low)[:2], list(b.high)[:2]], dtype=np.float64)
    if out.shape != (2, 2) or not np.all(np.isfinite(out)) or np.any(out[1] <= out[0]):
        raise InputError(f"state space bounds must be finite and non-empty, got {out.tolist()!r}")
    return out


def state_to_array(state: ob.State, kind: SpaceKind | str) -> NDArray[np.float64]:
    """
    One state as an array.

    Returns
    -------
    value : (2,) float for R2 (x, y metres); (3,) float for SE2 (x, y metres, yaw radians)
    """
    if _is_se2(kind):
        return np.array([state.getX(), state.getY(), state.getYaw()], dtype=np.float64)
    return np.array([state[0], state[1]], dtype=np.float64)


def state_pose(state: ob.State, kind: SpaceKind | str) -> tuple[float, float, float]:
    """(x, y, yaw) of a state, metres and radians; yaw 0 for R2."""
    if _is_se2(kind):
        return state.getX(), state.getY(), state.getYaw()
    return state[0], state[1], 0.0


def wrap_yaw(yaw: float) -> float:
    """
    An angle in OMPL's SO2 range [-pi, pi), radians.

    ``SO2StateSpace.satisfiesBounds`` rejects +pi (``atan2(0, -1)``, a robot
    facing -x), so every yaw written into a state goes through this.
    Angles already in [-pi, pi) are returned unchanged (bit for bit).
    """
    v = math.remainder(float(yaw), 2.0 * math.pi)
    return v - 2.0 * math.pi if v >= math.pi else v


def set_state(state: ob.State, value: ArrayLike, kind: SpaceKind | str) -> None:
    """
    Write (x, y) or (x, y, yaw) into an allocated state; an SE2 yaw defaults
    to 0 and is wrapped into OMPL's [-pi, pi) (:func:`wrap_yaw`).
    """
    v = np.asarray(value, dtype=np.float64).reshape(-1)
    if _is_se2(kind):
        state.setXY(float(v[0]), float(v[1]))
        state.setYaw(wrap_yaw(v[2]) if len(v) > 2 else 0.0)
    else:
        state[0] = float(v[0])
        state[1] = float(v[1])


def array_to_state(
    si: ob.SpaceInformation, value: ArrayLike, kind: SpaceKind | str | None = None
) -> ob.State:
    """
    A new state (allocated by ``si.allocState()``) holding ``value``.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    value : (2,) float, metres; or (3,) float (x, y, yaw) for SE2
    kind : SpaceKind or None
      The space kind; looked up from ``si`` when None.
    """
    kind = space_kind(si) if kind is None else kind
    s = si.allocState()
    set_state(s, value, kind)
    return s
