"""
setup.py
--------

Installing the world's checks on an ``og.SimpleSetup``: the state validity
checker and (for exact motions) the motion validator, with counters of the
checks each run makes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .world import BenchmarkWorld

__all__ = ["CheckCounts", "install_checkers"]


class CheckCounts:
    """
    State / motion check counters of one unit's checkers.

    ``state()`` and ``motion()`` read them, ``reset()`` zeroes both; ``keep``
    holds the Python checker objects OMPL uses, alive as long as the unit runs.
    """

    def __init__(
        self,
        state: Callable[[], int],
        motion: Callable[[], int],
        reset: Callable[[], None],
        keep: tuple = (),
    ):
        self.state, self.motion, self.reset = state, motion, reset
        self.keep = keep


def install_checkers(ss: Any, si: Any, world: BenchmarkWorld, exact_motion: bool) -> CheckCounts:
    """
    The world's state validity checker (and, with ``exact_motion``, its exact
    motion validator) on the setup; returns their counters. "fcl": the
    ``FclStateValidityChecker`` / ``FclMotionValidator`` (disc of the robot
    radius); "grid": the inflated grid's exact point check and a
    :class:`~ompl_improved_astar.base.grid_motion_validator.GridMotionValidator`
    over its exact segment check.
    """
    if world.collision == "fcl" and world.fcl is not None:
        from ...base.motion_validators import FclMotionValidator
        from ...base.validity import FclStateValidityChecker

        svc = FclStateValidityChecker(si, world.fcl, world.radius)
        ss.setStateValidityChecker(svc)
        fmv = None
        if exact_motion:
            fmv = FclMotionValidator(si, world.fcl, world.radius)
            si.setMotionValidator(fmv)

        def reset_fcl() -> None:
            svc.reset_counts()
            if fmv is not None:
                fmv.reset_counts()

        return CheckCounts(
            lambda: svc.valid_count + svc.invalid_count,
            lambda: 0 if fmv is None else fmv.valid_count + fmv.invalid_count,
            reset_fcl,
            (svc, fmv),
        )
    from ...base.grid_motion_validator import GridMotionValidator

    n = {"state": 0}
    point_free = world.point_free

    def is_valid(state: Any) -> bool:
        n["state"] += 1
        return point_free(state[0], state[1])

    ss.setStateValidityChecker(is_valid)
    mv = None
    if exact_motion:
        mv = GridMotionValidator(si, world.exact)
        si.setMotionValidator(mv)

    def reset() -> None:
        n["state"] = 0
        if mv is not None:
            mv.reset_counts()

    return CheckCounts(
        lambda: n["state"],
        lambda: 0 if mv is None else mv.valid_count + mv.invalid_count,
        reset,
        (is_valid, mv),
    )
