"""
validation.py
-------------

Validation of a grid planner's stages against the space information (every
state in bounds and valid, every motion valid), best stage first, within the
time budget.

A stage's check is resumable (:class:`StageCheck`): a planner can validate a
fallback stage while a compiled stage runs in a worker thread
(:func:`~.budget.run_polled`'s ``idle``), so that when the termination
condition fires, a validated stage is already at hand and the solve returns
at once instead of validating one after the deadline.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from ...typed import SpaceKind
from ..paths import array_to_path, drop_straight, end_state_asked, states_in_bounds
from .repair import GridSearchRepair

log = logging.getLogger(__name__)

__all__ = ["PathValidation", "StageCheck"]


#: the polyline without its straight-on vertices (paths.drop_straight; old name)
_drop_collinear = drop_straight


#: (state check(x, y), motion check(x0, y0, x1, y1)) on plain floats
XYChecks = tuple[Callable[[float, float], bool], Callable[[float, float, float, float], bool]]


def xy_checks(si: ob.SpaceInformation) -> XYChecks | None:
    """
    ``si.isValid`` and ``si.checkMotion`` as checks on plain floats, when both are the
    project's FCL classes and their verdicts depend on the states' (x, y) only (an R2
    space, or disc footprints): the same Python queries on the same floats as OMPL's
    per-state / per-motion callbacks, without building OMPL states or crossing into
    C++ and back for every one (``SpaceInformation::isValid`` / ``checkMotion`` only
    forward to the checker / validator). None for any other checker (a user's
    callback, OMPL's own motion validators): then the states are asked through ``si``.
    """
    # python-fcl loads only when a world is used: without the FCL classes loaded, si has none
    root = __package__.split(".")[0] if __package__ else "ompl_improved_astar"
    validity = sys.modules.get(f"{root}.base.validity")
    motion = sys.modules.get(f"{root}.base.motion_validators")
    if validity is None or motion is None:
        return None
    svc, mv = si.getStateValidityChecker(), si.getMotionValidator()
    if (isinstance(svc, validity.FclStateValidityChecker) and isinstance(mv, motion.FclMotionValidator)
            and svc.xy_only and mv.xy_only):  # fmt: skip
        return svc.valid_xy, mv.motion_valid_xy
    return None


def _polyline_checks(batch: tuple, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    (poses_free_xy of the points, motions_free_xy between consecutive points) of the
    validity checker and motion validator ``batch`` (uncounted); one
    ``FclWorld.polyline_free_xy`` when both are discs of the same radius on one world.
    """
    svc, mv = batch
    fs, fm = svc.footprint, mv.footprint
    if svc.world is mv.world and fs.is_disc and fm.is_disc and fs.reach == fm.reach:
        return svc.world.polyline_free_xy(pts, fs.reach)
    return svc.poses_free_xy(pts), mv.motions_free_xy(pts[:-1], pts[1:])


#: motions a batched stage check asks at once (``ptc`` / ``pause`` are polled between batches)
BATCH = 512


class StageCheck:
    """
    The validation of one stage's polyline against ``si``, resumable: each
    :meth:`run` goes on from the last motion checked.

    Valid means: every state satisfies the bounds and is valid, and every
    motion ``si.checkMotion(s_i, s_i+1)`` is valid (the states are asked too:
    a motion validator may be more lenient at its end state than the validity
    checker, see :func:`~ompl_improved_astar.geometric.paths.path_valid`; OMPL's
    ``DiscreteMotionValidator`` asks them itself, so they are not asked twice,
    :func:`~ompl_improved_astar.geometric.paths.end_state_asked`). With the project's
    FCL checkers the same queries run on the points' floats (:func:`xy_checks`), in
    batches (``FclWorld.polyline_free_xy``: FCL is asked only about the motions that
    pass near a wall; the same verdicts and counts).

    Attributes
    ----------
    stage : str
    points : (n, 2) float
      The polyline checked (and returned with :attr:`path`).
    verdict : bool or None
      None until the check has finished.
    motions : int
      ``si.checkMotion`` calls made so far.
    """

    def __init__(self, si: ob.SpaceInformation, stage: str, points: np.ndarray, start_yaw: float | None,
                 goal_yaw: float | None):  # fmt: skip
        self.si = si
        self.stage = stage
        self.points = points
        self._yaws = (start_yaw, goal_yaw)
        self.path: og.PathGeometric | None = None
        self.verdict: bool | None = None
        self.motions = 0
        self._i = 0  # next state to check
        #: the space information's own checks on floats (xy_checks), or None: through si
        self.xy = xy_checks(si)
        #: (validity checker, motion validator) for their batch queries, or None: one float check each
        self.batch = None if self.xy is None else (si.getStateValidityChecker(), si.getMotionValidator())

    def _build(self) -> og.PathGeometric:
        if self.path is None:
            self.path = array_to_path(
                self.si, self.points, start_yaw=self._yaws[0], goal_yaw=self._yaws[1]
            )
            if not self._in_bounds():
                self.verdict = False
        return self.path

    def _in_bounds(self) -> bool:
        """Every state in bounds (a cheap exact test first: strictly inside is in bounds)."""
        assert self.path is not None
        return states_in_bounds(self.si, self.path, self.points)

    def run(self, ptc: Callable[[], bool] | None = None, pause: Callable[[], bool] | None = None,
            ) -> bool | None:  # fmt: skip
        """
        Check on until the verdict (returned), or until ``ptc()`` or
        ``pause()`` says stop (both polled before every motion, or before every
        batch of :data:`BATCH` motions with the FCL checkers; then None).
        """
        if self.verdict is not None:
            return self.verdict
        path = self._build()
        if self.verdict is not None:
            return self.verdict
        if self.xy is not None:
            if self.batch is not None:
                return self._run_batch(self.batch, ptc, pause)
            return self._run_xy(self.xy, ptc, pause)
        si = self.si
        n = path.getStateCount()
        # OMPL's DiscreteMotionValidator asks si.isValid(s) itself (paths.end_state_asked)
        ask = not end_state_asked(si)
        if not ask and self._i == 0 and pause is None and n - 1 <= BATCH:
            # a fresh check of up to BATCH motions (ptc polled once, as between the FCL batches):
            # PathGeometric.check() asks the same questions in the same order in C++ (isValid of
            # the first state, then checkMotion of each motion); a failure is located below,
            # state by state, for the exact motions count
            if ptc is not None and ptc():
                return None
            if path.check():
                self.motions += max(n - 1, 0)
                self._i = n
                self.verdict = True
                return True
        if self._i == 0:
            if not si.isValid(path.getState(0)):
                self.verdict = False
                return False
            self._i = 1
        prev = path.getState(self._i - 1)
        while self._i < n:
            if (ptc is not None and ptc()) or (pause is not None and pause()):
                return None
            s = path.getState(self._i)
            self.motions += 1
            if not ((not ask or si.isValid(s)) and si.checkMotion(prev, s)):
                self.verdict = False
                return False
            prev = s
            self._i += 1
        self.verdict = True
        return True

    def _run_xy(self, xy: XYChecks, ptc: Callable[[], bool] | None,
                pause: Callable[[], bool] | None) -> bool | None:  # fmt: skip
        """:meth:`run` on the points' floats (the same checks, in the same order, as through si)."""
        valid, motion = xy
        pts = self.points[:, :2].tolist()
        n = len(pts)
        if self._i == 0:
            if not valid(*pts[0]):
                self.verdict = False
                return False
            self._i = 1
        while self._i < n:
            if (ptc is not None and ptc()) or (pause is not None and pause()):
                return None
            (x0, y0), (x1, y1) = pts[self._i - 1], pts[self._i]
            self.motions += 1
            if not (valid(x1, y1) and motion(x0, y0, x1, y1)):
                self.verdict = False
                return False
            self._i += 1
        self.verdict = True
        return True

    def _run_batch(self, batch: tuple, ptc: Callable[[], bool] | None,
                   pause: Callable[[], bool] | None) -> bool | None:  # fmt: skip
        """
        :meth:`_run_xy` with up to :data:`BATCH` states and motions asked at once: the same
        verdicts, the same motions count and the same validity / motion counts as one by
        one (the checks after the first failure of a batch are not counted).
        """
        svc, mv = batch
        pts = np.ascontiguousarray(self.points[:, :2], dtype=np.float64)
        n = len(pts)
        while self._i < n:
            i = self._i
            if i and ((ptc is not None and ptc()) or (pause is not None and pause())):
                return None
            j = min(n, max(i, 1) + BATCH)
            # the states of pts[i - 1 : j] (from the first state: it is checked first) and the
            # motions between them
            sv, mvv = _polyline_checks(batch, pts[max(i - 1, 0) : j])
            if i == 0:
                ok0 = bool(sv[0])
                svc.add_counts(int(ok0), int(not ok0))
                if not ok0:
                    self.verdict = False
                    return False
                self._i = i = 1
                if n == 1:
                    break
                if (ptc is not None and ptc()) or (pause is not None and pause()):
                    return None
            sv = sv[1:]
            ok = sv & mvv
            if ok.all():
                svc.add_counts(j - i, 0)
                mv.add_counts(j - i, 0)
                self.motions += j - i
                self._i = j
                continue
            f = int(np.argmin(ok))  # the first failure: state f invalid, or its motion
            self.motions += f + 1
            state_ok = bool(sv[f])
            svc.add_counts(f + int(state_ok), int(not state_ok))
            mv.add_counts(f, int(state_ok))
            self._i = i + f
            self.verdict = False
            return False
        self.verdict = True
        return True

    @property
    def cost(self) -> int:
        """Motions left to check (what an uninterrupted finish costs)."""
        return max(len(self.points) - max(self._i, 1), 0)


class PathValidation(GridSearchRepair):
    """A layer of :class:`~.grid_planner.GridPlanner` (single inheritance, as nanobind requires): the final path check against si."""

    #: validate (and return) the stages without the vertices where they go on straight
    #: (the same polyline, fewer motions to check); ImprovedAStar sets it, AStar keeps its cells
    _merge_straight = False
    #: StageCheck of each stage of the current query (filled by _stage_check)
    _stage_checks: dict[str, StageCheck]

    def _straight_dropped(self, pts: np.ndarray) -> np.ndarray:
        """
        ``pts`` without the vertices where it goes on straight: the same motions in R2. Not
        in SE2, where the states' headings follow the path: dropping a vertex would spread a
        turn in place over a whole segment (another swept area for a non-round robot).
        """
        return pts if self._kind is SpaceKind.SE2 else _drop_collinear(pts)

    def _stage_check(self, stages: dict[str, np.ndarray], stage: str, start_yaw: float | None,
                     goal_yaw: float | None) -> StageCheck:  # fmt: skip
        """The (cached) resumable check of ``stage``."""
        checks = self._stage_checks
        hit = checks.get(stage)
        if hit is not None:
            return hit
        pts = stages[stage]
        chk = StageCheck(self._si, stage, self._straight_dropped(pts) if self._merge_straight else pts,
                         start_yaw, goal_yaw)  # fmt: skip
        checks[stage] = chk
        return chk

    def _forget_checks(self) -> None:
        self._stage_checks = {}

    def _validate(
        self,
        stages: dict[str, np.ndarray],
        start_yaw: float | None,
        goal_yaw: float | None,
        ptc: Callable[[], bool],
    ) -> tuple[str, np.ndarray, og.PathGeometric] | None:
        """
        The best stage whose path passes si, as (stage, points, path), or None.

        Stages are tried best (last) first. When ``ptc`` fires, the best stage
        already validated (e.g. while a compiled stage ran) is returned at once;
        if there is none, the remaining stages are validated to the end, fewest
        motions first and without the vertices where the path goes on straight
        (the same polyline, fewer motions): a valid path is always returned if
        one exists, and the overrun is the validation of the smallest valid stage.
        """
        name = self.getName()
        m = self._m
        order = list(reversed(list(stages)))
        pending = list(order)
        late = False
        # a fallback whose check was started (while a compiled stage ran) is finished first
        # when no fallback is validated yet: its few remaining motions are cheap beside the
        # best stage's, and a stop inside that one then returns it at once
        checks = self._stage_checks
        started = [st for st in order[1:] if st in checks and checks[st].verdict is None and checks[st].motions]
        if started and not any(st in checks and checks[st].verdict for st in order[1:]):
            if checks[started[0]].run(ptc) is None:
                late = True
                m.setdefault("stopped_stage", "validation")
        while pending:
            if not late and ptc():
                late = True
                m.setdefault("stopped_stage", "validation")
            if late:
                done = [st for st in pending if self._stage_check(stages, st, start_yaw, goal_yaw).verdict]
                if done:
                    stage = done[0]  # best first
                    chk = self._stage_check(stages, stage, start_yaw, goal_yaw)
                    break
                pending.sort(key=lambda st: self._late_cost(stages, st, start_yaw, goal_yaw))
            stage = pending.pop(0)
            chk = self._stage_check(stages, stage, start_yaw, goal_yaw)
            if late and chk.verdict is None and chk.motions == 0 and not self._merge_straight:
                # out of time: the same polyline with fewer (longer) motions to check
                chk = self._merged(stages, stage, start_yaw, goal_yaw)
            ok = chk.run(None if late or not pending else ptc)
            if ok is None:  # interrupted: finish the others first, this one last
                late = True
                m.setdefault("stopped_stage", "validation")
                log.info(
                    "%s: termination condition fired while validating the %s path", name, stage
                )
                pending.append(stage)
                continue
            if ok:
                break
            log.warning(
                "%s: the %s path fails the space information's checks; falling back", name, stage
            )
        else:
            self._count_motions()
            return None
        self._count_motions()
        assert chk.path is not None
        return stage, chk.points, chk.path

    def _count_motions(self) -> None:
        checks = self._stage_checks
        self._m["motion_checks"] = self._m.get("motion_checks", 0) + sum(c.motions for c in checks.values())

    def _merged(self, stages: dict[str, np.ndarray], stage: str, start_yaw: float | None,
                goal_yaw: float | None) -> StageCheck:  # fmt: skip
        """A fresh check of ``stage`` without its straight-on vertices (replaces the cached one)."""
        checks = self._stage_checks
        chk = StageCheck(self._si, stage, self._straight_dropped(stages[stage]), start_yaw, goal_yaw)
        checks[stage] = chk
        return chk

    def _late_cost(self, stages: dict[str, np.ndarray], stage: str, start_yaw: float | None,
                   goal_yaw: float | None) -> int:  # fmt: skip
        chk = self._stage_checks.get(stage)
        if chk is not None and chk.motions > 0:
            return chk.cost
        return len(self._straight_dropped(stages[stage]))
