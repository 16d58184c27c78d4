"""
validation.py
-------------

Validation of a grid planner's stages against the space information (every
state valid, every motion valid), best stage first, within the time budget.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import numpy as np
from ompl import geometric as og

from ...grid import OccupancyGrid
from ...typed import SegmentChecker, SpaceKind
from ..paths import array_to_path
from .repair import GridSearchRepair

log = logging.getLogger(__name__)

__all__ = ["PathValidation"]


def _drop_collinear(pts: np.ndarray) -> np.ndarray:
    """The polyline without its interior vertices that continue straight on (same curve)."""
    if len(pts) < 3:
        return pts
    d = np.diff(pts, axis=0)
    a, b = d[:-1], d[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    scale = np.hypot(a[:, 0], a[:, 1]) * np.hypot(b[:, 0], b[:, 1])
    straight = (np.abs(cross) <= 1e-12 * scale) & (dot > 0.0)
    keep = np.ones(len(pts), dtype=bool)
    keep[1:-1] = ~straight
    return pts[keep]


class PathValidation(GridSearchRepair):
    """A layer of :class:`~.grid_planner.GridPlanner` (single inheritance, as nanobind requires): the final path check against si."""

    # set by GridPlanner.__init__ / solve(); declared here for type checkers
    _si: Any
    _m: dict[str, Any]
    _grid: OccupancyGrid | None
    _world: Any
    _kind: SpaceKind
    _connectivity: int
    _heuristic: str
    _robot_radius: float
    _qchecker: SegmentChecker | None

    def _valid(self, path: og.PathGeometric, ptc: Callable[[], bool] | None = None) -> bool | None:
        """
        Every state in bounds and valid, every motion valid for si (strict, as
        :func:`path_valid`); None if ``ptc`` fired before the answer.
        """
        si = self._si
        m = self._m
        prev = None
        for i in range(path.getStateCount()):
            if ptc is not None and ptc():
                return None
            s = path.getState(i)
            if not (si.satisfiesBounds(s) and si.isValid(s)):
                return False
            if prev is not None:
                m["motion_checks"] = m.get("motion_checks", 0) + 1
                if not si.checkMotion(prev, s):
                    return False
            prev = s
        return True

    def _validate(
        self,
        stages: dict[str, np.ndarray],
        start_yaw: float | None,
        goal_yaw: float | None,
        ptc: Callable[[], bool],
    ) -> tuple[str, np.ndarray, og.PathGeometric] | None:
        """
        The best stage whose path passes si, as (stage, points, path), or None.

        Stages are tried best (last) first. When ``ptc`` fires, the stage being
        validated is put last and the remaining ones are validated to the end,
        fewest states first and without the vertices where the path goes on
        straight (the same polyline, fewer motions): a valid path is always
        returned if one exists, and the overrun is the validation of the
        smallest valid stage.
        """
        name = self.getName()
        pending = list(reversed(list(stages)))
        late = False
        deferred: list[str] = []
        while pending or deferred:
            if not late and ptc():
                late = True
                self._m.setdefault("stopped_stage", "validation")
            if late and not pending:
                pending, deferred = deferred, []
            elif late:
                pending.sort(key=lambda st: len(_drop_collinear(stages[st])))
            stage = pending.pop(0)
            pts = stages[stage]
            if late:  # out of time: the same polyline with fewer (longer) motions to check
                pts = _drop_collinear(pts)
            path = array_to_path(self._si, pts, start_yaw=start_yaw, goal_yaw=goal_yaw)
            ok = self._valid(path, None if late or not (pending or deferred) else ptc)
            if ok is None:  # interrupted: finish the others first, this one last
                late = True
                self._m.setdefault("stopped_stage", "validation")
                log.info(
                    "%s: termination condition fired while validating the %s path", name, stage
                )
                deferred.append(stage)
                continue
            if ok:
                return stage, pts, path
            log.warning(
                "%s: the %s path fails the space information's checks; falling back", name, stage
            )
        return None
