"""
path_simplifier.py
------------------

The improved A*'s post-processing (node bisection, two-way pruning, cubic
B-spline) for the ``og.PathGeometric`` of any OMPL planner (RRT*, PRM, ...),
shaped like ``og.PathSimplifier``: each operation mutates the path in place
and returns "changed?", and :meth:`PathSimplifier.simplify` returns False iff
the result is not valid. :meth:`PathSimplifier.simplify` runs the library's
one stage chain, :func:`~ompl_improved_astar.pipeline.improve_path`.

Every step is checked before it is kept: its result must pass the space
information's validity checker and motion validator (and the extra segment
checker, if one is given) and must not be longer; otherwise the path is left
as it was. So the simplifier never turns a valid path into an invalid or a
longer one.
"""

from __future__ import annotations

import logging
import sys
from typing import TYPE_CHECKING, Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .. import defaults
from .. import metrics as _metrics
from .. import simplify as _simplify
from .. import smoothing as _smoothing
from .._checks import non_negative, positive
from ..base.segment_checkers import AllSegmentChecker, StateSegmentChecker
from ..base.spaces import space_kind
from ..checkers import GridSegmentChecker
from ..errors import InputError
from ..grid import OccupancyGrid
from ..pipeline import Improvement, improve_path
from ..search import astar
from ..typed import (
    ArrayLike,
    GridBackedChecker,
    NDArray,
    PruningMode,
    SegmentChecker,
    SpaceKind,
    StageName,
)
from ._quiet import quiet_warnings
from .paths import array_to_path, path_to_array, path_valid

if TYPE_CHECKING:  # python-fcl and trimesh load only when a world is used
    from ..fcl import FclWorld

log = logging.getLogger(__name__)

__all__ = ["PathSimplifier"]

# Defaults (one commented block; the shared ones are in ompl_improved_astar.defaults)
#: B-spline spacing without a grid: the space's maximum extent / 200
SPACING_EXTENT_FRACTION = 1.0 / 200.0
#: two paths whose lengths differ by less than this (relative) count as equally long
LENGTH_RTOL = 1e-9
#: after simplifyMax (si only), the pruning from a point tests the points at most this many of
#: the path's segments ahead (x the bisection factor): OMPL's shortcutting took the long
#: shortcuts already (8x8 maze, k = 2: 3 segments ahead were as short as unlimited, in 1/4 the time)
LOCAL_PRUNING_SEGMENTS = 2
#: bisection factor of that pruning (at least the ``k`` given): finer points cut the corners of
#: OMPL's result closer (RRTConnect paths on the 8x8 and 10x10 mazes of
#: benchmarks/path_simplifier_maze.py: with 16 or 10 never longer than an independent
#: simplifyMax run on 59 paths, with 6 longer on 2 of 39, with 2 on about half)
LOCAL_BISECTION_FACTOR = 16
#: a local pruning round may at most multiply the vertex count by this (corner cuts add vertices)
LOCAL_MAX_GROWTH = 2


def _prune_local(
    pts: NDArray[np.float64], checker: SegmentChecker, window: int, reverse: bool = False
) -> NDArray[np.float64] | None:
    """
    The paper's pruning (from each kept point, jump to the farthest point in line of
    sight, testing the farthest first) with the candidates limited to the next
    ``window`` points. Every segment is tested in the path's direction (as
    ``PathGeometric.check()`` does). A kept point that no free segment leaves (a
    sampling motion validator can reject a part of a motion it accepts whole) is
    given up: the point before it takes its next candidate instead, each candidate
    tested once. None if no chain of free segments is found.
    """
    p = pts[::-1] if reverse else pts
    n = len(p)
    kept = [0]
    cap: dict[int, int] = {}  # kept point -> its candidates must be below this
    while kept[-1] < n - 1:
        s = kept[-1]
        nxt = -1
        for d in range(min(n - 1, s + window, cap.get(s, n) - 1), s, -1):
            if checker(p[d], p[s]) if reverse else checker(p[s], p[d]):
                nxt = d
                break
        if nxt >= 0:
            kept.append(nxt)
            continue
        kept.pop()
        if not kept:
            return None
        cap[kept[-1]] = s
    out = p[kept]
    return out[::-1].copy() if reverse else out


class PathSimplifier:
    """
    Bisection, two-way pruning and B-spline smoothing for any planner's path.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      ``RealVectorStateSpace(2)`` or ``SE2StateSpace``; its validity checker
      and motion validator judge every step.
    checker : None, segment checker, OccupancyGrid or collision.FclWorld
      Collision checking for the pruning and smoothing searches:

      * None: the space information's own motion validator (``si.checkMotion``);
      * a segment checker (``checker(p, q) -> bool`` on (2,) metres, e.g.
        ``GridSegmentChecker`` or ``FclSegmentChecker``): used for the
        searches, and every kept result must pass it *and* ``si``;
      * an ``OccupancyGrid``: its exact line of sight (on the grid inflated
        by ``radius``, when > 0, as ``OccupancyGrid.inflate``);
      * an ``FclWorld``: ``FclSegmentChecker(world, radius)``.
    radius : float, metres
      Robot radius for an ``OccupancyGrid`` or ``FclWorld`` checker (default 0).
    grid : OccupancyGrid or None
      The map, for :meth:`repair` (searched inflated by ``radius``) when the
      checker is not a grid itself (e.g. an ``FclWorld``).

    Notes
    -----
    For SE2 the position is simplified and each new state faces along the
    path (the first and last yaw are kept); lengths are compared on the
    positions. Thread-compatible, not thread-safe (counters).

    Examples
    --------
    >>> from ompl import base as ob
    >>> from ompl_improved_astar.geometric import array_to_path
    >>> space = ob.RealVectorStateSpace(2)
    >>> space.setBounds(0.0, 10.0)
    >>> si = ob.SpaceInformation(space)
    >>> si.setStateValidityChecker(lambda s: not (4 < s[0] < 6 and s[1] < 8))
    >>> si.setup()
    >>> path = array_to_path(si, [[1, 1], [1, 9], [9, 9], [9, 1]])  # a detour, 24 m
    >>> ps = PathSimplifier(si)
    >>> ps.simplify(path), path.check(), path.length() < 24.0
    (True, True, True)
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        checker: SegmentChecker | OccupancyGrid | FclWorld | None = None,
        *,
        radius: float = 0.0,
        grid: OccupancyGrid | None = None,
    ):
        self.si = si
        self.kind = space_kind(si)
        self._ensure_setup()
        radius = non_negative(radius, "radius")
        self._si_checker = StateSegmentChecker(si)
        if grid is not None and not isinstance(grid, OccupancyGrid):
            raise InputError(f"`grid` must be an OccupancyGrid or None, got {type(grid).__name__}")
        #: the grid :meth:`repair` searches (inflated by ``radius``) and the spacing derives from
        self.grid: OccupancyGrid | None = None
        if checker is None:
            self.checker: SegmentChecker = self._si_checker
            self._extra: SegmentChecker | None = None
        else:
            self._extra = self._coerce_checker(checker, radius)
            # searches ask the given checker first (cheap, exact), then si
            self.checker = AllSegmentChecker(self._extra, self._si_checker)
        if grid is not None:
            self.grid = grid.inflate(radius) if radius > 0.0 else grid
        #: steps attempted / kept / rejected (result invalid or longer)
        self.stats = {"attempted": 0, "kept": 0, "rejected": 0}

    def _coerce_checker(self, checker: Any, radius: float) -> SegmentChecker:
        if isinstance(checker, OccupancyGrid):
            self.grid = checker.inflate(radius) if radius > 0.0 else checker
            return GridSegmentChecker(self.grid)
        world_module = sys.modules.get(f"{__package__.rsplit('.', 1)[0]}.fcl.world")
        if world_module is not None and isinstance(checker, world_module.FclWorld):
            from ..fcl import FclSegmentChecker  # an FclWorld exists, so fcl is loaded already

            return FclSegmentChecker(checker, radius)
        if isinstance(checker, SegmentChecker):
            if isinstance(checker, GridBackedChecker) and isinstance(checker.grid, OccupancyGrid):
                self.grid = checker.grid
            return checker
        raise InputError(
            "`checker` must be None, a segment checker, an OccupancyGrid or an FclWorld, "
            f"got {type(checker).__name__}"
        )

    # -- validity ---------------------------------------------------------------------------

    def _ensure_setup(self) -> None:
        """
        Set ``si`` up if it is not (yet, or again after ``setStateValidityChecker``), as
        ``PathGeometric.check()`` does: before ``setup()`` OMPL's motion validator
        accepts every motion, so nothing here could be checked.
        """
        if self.si.isSetup():
            return
        log.info("PathSimplifier: the SpaceInformation was not set up; calling si.setup()")
        try:
            self.si.setup()
        except Exception as exc:
            raise InputError(
                f"`si` is not set up and si.setup() failed: {type(exc).__name__}: {exc}"
            ) from exc

    def is_valid(self, path: og.PathGeometric) -> bool:
        """True iff every state and motion passes ``si`` and every segment the extra checker."""
        return self._is_valid(path)

    def _is_valid(self, path: og.PathGeometric, arr: NDArray[np.float64] | None = None) -> bool:
        """:meth:`is_valid`; ``arr``: the path's states as :func:`path_to_array` gives them."""
        self._ensure_setup()
        memo = getattr(self, "_validated", None)  # inside simplify(): the states last found valid
        if arr is None and (memo is not None or self._extra is not None):
            arr = path_to_array(path, self.kind)
        key = None if arr is None else (arr.shape, arr.tobytes())
        if memo is not None and key == memo[0]:
            return True
        # the extra checker first (cheap, exact, compiled for a grid), then si
        if self._extra is not None and path.getStateCount() > 1:
            assert arr is not None
            ok = _smoothing.segments_free(arr[:, :2], self._extra)
            if not np.all(ok):
                return False
        if not path_valid(self.si, path, arr)[0]:
            return False
        if memo is not None:
            memo[0] = key
        return True

    # -- the in-place replacement --------------------------------------------------------------

    def _points(
        self, path: og.PathGeometric
    ) -> tuple[NDArray[np.float64], float | None, float | None]:
        arr = path_to_array(path, self.kind)
        yaw0 = yaw1 = None
        if self.kind is SpaceKind.SE2 and len(arr):
            yaw0, yaw1 = float(arr[0, 2]), float(arr[-1, 2])
        return arr[:, :2].copy(), yaw0, yaw1

    def _commit(
        self,
        path: og.PathGeometric,
        old_pts: NDArray[np.float64],
        new_pts: ArrayLike,
        yaw0: float | None,
        yaw1: float | None,
        what: str,
    ) -> bool:
        """Replace the path's states by new_pts iff valid and not longer; return changed."""
        new_pts = np.asarray(new_pts, dtype=np.float64)
        if new_pts.shape == old_pts.shape and np.array_equal(new_pts, old_pts):
            return False
        self.stats["attempted"] += 1
        old_len = _metrics.path_length(old_pts)
        new_len = _metrics.path_length(new_pts)
        if new_len > old_len * (1.0 + LENGTH_RTOL) + 1e-12:
            log.debug("PathSimplifier: %s rejected: longer (%.6g > %.6g)", what, new_len, old_len)
            self.stats["rejected"] += 1
            return False
        cand = array_to_path(self.si, new_pts, start_yaw=yaw0, goal_yaw=yaw1)
        # an R2 candidate's states are new_pts, bit for bit (array_to_path writes the floats)
        r2 = self.kind is SpaceKind.R2 and new_pts.ndim == 2 and new_pts.shape[1] == 2
        if not self._is_valid(cand, np.ascontiguousarray(new_pts) if r2 else None):
            log.info("PathSimplifier: %s rejected: the result would not be valid", what)
            self.stats["rejected"] += 1
            return False
        path.assign(cand)  # frees the old states, clones the candidate's
        self.stats["kept"] += 1
        return True

    # -- operations (og.PathSimplifier shape) ----------------------------------------------------

    def bisect(self, path: og.PathGeometric, k: int = defaults.BISECTION_FACTOR) -> bool:
        """
        Split every segment into ``k`` equal parts (simplify.bisect).

        Parameters
        ----------
        path : og.PathGeometric
          Modified in place.
        k : int
          Parts per segment, >= 1 (the paper: 2; 1 changes nothing).

        Returns
        -------
        changed : bool
        """
        self._ensure_setup()
        if path.getStateCount() < 2:
            return False
        pts, y0, y1 = self._points(path)
        return self._commit(path, pts, _simplify.bisect(pts, k), y0, y1, f"bisect(k={k})")

    def prune(self, path: og.PathGeometric, reverse: bool = False) -> bool:
        """
        The paper's one-way pruning (simplify.prune): from the first (or, with
        ``reverse``, the last) vertex, jump to the farthest vertex in line of
        sight, repeatedly.

        Returns
        -------
        changed : bool
        """
        self._ensure_setup()
        if path.getStateCount() < 3:
            return False
        pts, y0, y1 = self._points(path)
        new = _simplify.prune(pts, self.checker, reverse=reverse)
        return self._commit(path, pts, new, y0, y1, "prune")

    def pruneTwoWay(
        self,
        path: og.PathGeometric,
        k: int = defaults.BISECTION_FACTOR,
        mode: PruningMode | str = defaults.PRUNING,
    ) -> bool:
        """
        The paper's two-way optimisation (simplify.prune_two_way): bisect,
        prune forward, bisect, prune backward.

        Parameters
        ----------
        path : og.PathGeometric
          Modified in place.
        k : int
          Bisection factor, >= 1 (the paper: 2).
        mode : {"paper", "repeat", "none", "taut"}
          One round (the paper's; ``"two_way"`` is an alias), rounds until the
          length stops improving, nothing, or the path pulled taut on the grid
          (``taut.taut_prune``: the shortest path homotopic to the pruned one;
          needs a grid, else the paper pruning) (see ``typed.PruningMode``).

        Returns
        -------
        changed : bool
        """
        self._ensure_setup()
        pm: PruningMode = PruningMode.parse(mode, "mode")
        if pm is PruningMode.NONE or path.getStateCount() < 2:
            return False
        pts, y0, y1 = self._points(path)
        if pm is PruningMode.TAUT:
            # pulled taut on the grid when one is known (then checked with si and the checker
            # like every step); without a grid taut_prune keeps the paper pruning
            from ..taut import taut_prune

            with quiet_warnings():
                new = taut_prune(pts, self.checker, k=k, grid=self.grid).path
            return self._commit(path, pts, new, y0, y1, "pruneTwoWay(taut)")
        new, _rounds = _simplify.prune_two_way(pts, self.checker, k=k, mode=pm.value)
        return self._commit(path, pts, new, y0, y1, "pruneTwoWay")

    def repair(self, path: og.PathGeometric) -> bool:
        """
        Replace every segment that fails the checker by the grid A* path
        between its end points (needs a grid: an ``OccupancyGrid`` checker or
        a grid-backed one). This is how a sampling planner's path that clips
        obstacle corners between its motion validator's samples is made
        exactly collision-free before pruning.

        Returns
        -------
        changed : bool
          False when nothing collided, there is no grid, or a segment could not
          be repaired (its end point lies in an obstacle cell, or no grid path).
        """
        self._ensure_setup()
        if self.grid is None or path.getStateCount() < 2:
            return False
        pts, y0, y1 = self._points(path)
        ok = _smoothing.segments_free(pts, self.checker)
        if np.all(ok):
            return False
        out = [pts[:1]]
        for i in range(len(pts) - 1):
            if ok[i]:
                out.append(pts[i + 1 : i + 2])
                continue
            try:
                r = astar(self.grid, pts[i], pts[i + 1])
            except InputError as exc:
                log.info("PathSimplifier: repair impossible at segment %d: %s", i, exc)
                return False
            if not r.found:
                log.info("PathSimplifier: repair impossible at segment %d: no grid path", i)
                return False
            out.append(r.path[1:])
        new = np.vstack(out)
        # a repaired path may be longer than the colliding one: only validity is required here
        cand = array_to_path(self.si, new, start_yaw=y0, goal_yaw=y1)
        self.stats["attempted"] += 1
        if not self.is_valid(cand):
            self.stats["rejected"] += 1
            log.info("PathSimplifier: repair rejected: the repaired path is still not valid")
            return False
        path.assign(cand)
        self.stats["kept"] += 1
        return True

    def default_spacing(self) -> float:
        """
        B-spline spacing used when none is given, metres: 0.25 x the grid
        resolution with a grid; else the finest of what ``si`` resolves (its
        state validity checking resolution x its maximum extent, the step of
        OMPL's DiscreteMotionValidator) and the maximum extent / 200.
        """
        if self.grid is not None:
            return defaults.SPACING_CELLS * self.grid.resolution
        extent = self.si.getMaximumExtent()
        return max(SPACING_EXTENT_FRACTION, self.si.getStateValidityCheckingResolution()) * extent

    def _spacing(self, spacing: float | None) -> float:
        return self.default_spacing() if spacing is None else positive(spacing, "spacing")

    def smoothBSpline(self, path: og.PathGeometric, spacing: float | None = None) -> bool:
        """
        Replace the path by the paper's cubic uniform B-spline through its
        start and goal, sampled every ``spacing`` metres and collision-repaired
        (smoothing.smooth). Kept only if valid and not longer.

        Parameters
        ----------
        path : og.PathGeometric
          Modified in place.
        spacing : float or None, metres
          Sample spacing; None = :meth:`default_spacing`.

        Returns
        -------
        changed : bool
        """
        self._ensure_setup()
        if path.getStateCount() < 3:
            return False
        h = self._spacing(spacing)
        pts, y0, y1 = self._points(path)
        r = _smoothing.smooth(pts, self.checker, h)
        if r.fallback:
            log.info("PathSimplifier: smoothBSpline kept the path: %s", r.message)
            return False
        return self._commit(path, pts, r.points, y0, y1, "smoothBSpline")

    def shortcut(self, path: og.PathGeometric) -> bool:
        """
        OMPL's own shortcutting (``og.PathSimplifier``: ``reduceVertices``
        until it stops helping (at most 6 rounds), ``collapseCloseVertices``,
        ``partialShortcutPath`` up to 5 rounds) on a copy of the path, kept
        only if the result is valid (``si`` and the extra checker) and not
        longer. Random (OMPL's RNG): cheap long-range shortcuts that the
        paper's pruning, which only joins vertices, cannot find.

        Returns
        -------
        changed : bool
        """
        self._ensure_setup()
        if path.getStateCount() < 3:
            return False
        cand = og.PathGeometric(path)
        ops = og.PathSimplifier(self.si)
        more = ops.reduceVertices(cand)
        ops.collapseCloseVertices(cand)
        rounds = 0
        while more and rounds < 5:
            more = ops.reduceVertices(cand)
            rounds += 1
        for _ in range(5):
            if not ops.partialShortcutPath(cand):
                break
        pts, y0, y1 = self._points(path)
        return self._commit(path, pts, self._points(cand)[0], y0, y1, "shortcut (OMPL)")

    def polish(self, path: og.PathGeometric) -> bool:
        """
        OMPL's ``simplifyMax`` on a copy of the path, kept only if the result
        is valid (``si`` and the extra checker) and not longer. (OMPL 2.0.1's
        ``simplifyMax`` can return an invalid path; this never does.)

        Returns
        -------
        changed : bool
        """
        self._ensure_setup()
        if path.getStateCount() < 3:
            return False
        cand = og.PathGeometric(path)
        og.PathSimplifier(self.si).simplifyMax(cand)
        pts, y0, y1 = self._points(path)
        return self._commit(path, pts, self._points(cand)[0], y0, y1, "simplifyMax (OMPL)")

    def _prune_after_polish(self, path: og.PathGeometric, k: int, mode: PruningMode) -> bool:
        """
        Rounds of bisect -> prune forward -> bisect -> prune backward on the (few) vertices of
        OMPL's result, with the bisection factor ``max(k, LOCAL_BISECTION_FACTOR)`` and each
        pruning limited to :data:`LOCAL_PRUNING_SEGMENTS` of the path's segments ahead, while
        the length improves (one round for ``"paper"``). Each round is kept only if valid and
        shorter. A pass that finds no chain of free segments (see :func:`_prune_local`) is
        dropped and the round keeps the other one; a round with both dropped is tried once
        with k = 1. Returns changed.
        """
        changed = False
        k = max(k, LOCAL_BISECTION_FACTOR)
        rounds = 1 if mode is PruningMode.PAPER else defaults.MAX_ROUNDS
        for _ in range(rounds):
            if path.getStateCount() < 2:
                break
            pts, y0, y1 = self._points(path)
            old_len = _metrics.path_length(pts)
            kept = False
            for kk in dict.fromkeys((k, 1)):
                w = LOCAL_PRUNING_SEGMENTS * kk
                # each pass that is not stuck gives a path whose every segment was checked
                fwd = _prune_local(_simplify.bisect(pts, kk), self.checker, w)
                base = pts if fwd is None else fwd
                new = _prune_local(_simplify.bisect(base, kk), self.checker, w, reverse=True)
                if new is None:
                    new = fwd
                if new is None or len(new) > LOCAL_MAX_GROWTH * len(pts):
                    continue  # stuck, or too many vertices: try k = 1
                if _metrics.path_length(new) >= old_len * (1.0 - LENGTH_RTOL):
                    break  # not shorter (k = 1 would not do better)
                if self._commit(path, pts, new, y0, y1, f"pruneTwoWay(k={kk}, local)"):
                    kept = True
                    break
            if not kept:
                break
            changed = True
        return changed

    def _report_invalid(self, path: og.PathGeometric) -> bool:
        """Log the first state / motion of the user's path that fails ``si``; True iff valid."""
        si = self.si
        prev = None
        for i in range(path.getStateCount()):
            s = path.getState(i)
            if not (si.satisfiesBounds(s) and si.isValid(s)):
                log.warning("PathSimplifier: state %d of the input path is not valid", i)
                return False
            if prev is not None and not si.checkMotion(prev, s):
                log.warning(
                    "PathSimplifier: the motion from state %d to state %d of the input path "
                    "is not valid", i - 1, i,
                )  # fmt: skip
                return False
            prev = s
        if self._extra is not None and path.getStateCount() > 1:
            pts = path_to_array(path, self.kind)[:, :2]
            bad = np.flatnonzero(~_smoothing.segments_free(pts, self._extra))
            if len(bad):
                log.warning(
                    "PathSimplifier: the segment from state %d to state %d of the input path "
                    "fails the checker (%d segment(s) in all)", bad[0], bad[0] + 1, len(bad),
                )  # fmt: skip
                return False
        return True

    def _improve(self, pts: NDArray[np.float64], k: int, mode: PruningMode, smooth: bool, h: float) -> Improvement:
        """:func:`improve_path` with the stages' own warnings (indices into internal,
        bisected point lists) turned into debug messages: :meth:`simplify` reports
        what it keeps and why in terms of the user's path."""
        # the exact compiled grid checker alone runs the stages (si's checks through Python
        # would cost one checkMotion per chord of every repair round): every result is
        # committed only after si has validated it (_commit), so si still decides
        checker = self._extra if isinstance(self._extra, GridSegmentChecker) else self.checker
        with quiet_warnings():
            return improve_path(
                pts, checker, bisection_factor=k, pruning=mode, smoothing=smooth, spacing=h
            )

    def simplify(
        self,
        path: og.PathGeometric,
        k: int = defaults.BISECTION_FACTOR,
        mode: PruningMode | str = defaults.PRUNING,
        smooth: bool | None = None,
        spacing: float | None = None,
        shortcut: bool = True,
    ) -> bool:
        """
        The full post-processing, each step kept only if its result is valid
        (``si`` and the extra checker) and not longer:

        1. with a grid, an input path that fails the checker is repaired
           (:meth:`repair`); an invalid input is reported with the index of
           its first failing state or motion;
        2. OMPL's shortcutting (:meth:`shortcut`);
        3. the library's stage chain :func:`~ompl_improved_astar.pipeline.improve_path`:
           bisect -> prune forward -> bisect -> prune backward (as
           :meth:`pruneTwoWay`), then the B-spline (as :meth:`smoothBSpline`);
        4. if no B-spline was kept, OMPL's ``simplifyMax`` (:meth:`polish`).

        Without our B-spline (``smooth`` False, the default with ``si`` alone) the order is
        OMPL's first, so the result is never longer than what ``simplifyMax`` returned on
        the copy: 2. :meth:`polish` (or, if its result is rejected and ``shortcut``,
        :meth:`shortcut`); 3. the two-way pruning on its few vertices, with the bisection
        factor ``max(k, LOCAL_BISECTION_FACTOR)`` and candidates at most
        ``LOCAL_PRUNING_SEGMENTS`` segments ahead (rounds for ``"repeat"``).

        Parameters
        ----------
        path : og.PathGeometric
          Modified in place.
        k : int
          Bisection factor; pruning is run again with 1 when a sampling motion
          validator rejects a part of a motion it accepts whole (OMPL's
          DiscreteMotionValidator samples other points on the part).
        mode : {"paper", "repeat", "none"}
          Pruning mode (``typed.PruningMode``).
        smooth : bool or None
          Run our B-spline stage. None (default): when a checker was given
          (grid, world, segment checker). With ``si`` alone every chord of the
          curve costs a ``checkMotion`` that only samples the segment, so the
          curve is left to OMPL's ``smoothBSpline`` inside :meth:`polish` (an
          order of magnitude faster with a Python validity checker).
        spacing : float or None, metres
          B-spline sample spacing; None = :meth:`default_spacing`.
        shortcut : bool
          Run :meth:`shortcut` first (default True).

        Returns
        -------
        valid : bool
          False iff the final path is not valid (which only happens when the
          input was not valid and no step could repair it).
        """
        # within one call si does not change: a path already found valid is not checked again
        self._validated: list | None = [None]
        try:
            return self._simplify(path, k, mode, smooth, spacing, shortcut)
        finally:
            self._validated = None

    def _simplify(
        self,
        path: og.PathGeometric,
        k: int,
        mode: PruningMode | str,
        smooth: bool | None,
        spacing: float | None,
        shortcut: bool,
    ) -> bool:
        self._ensure_setup()
        pm: PruningMode = PruningMode.parse(mode, "mode")
        h = self._spacing(spacing)
        if smooth is None:
            smooth = self._extra is not None
        k = _simplify.bisection_factor_value(k)
        valid = self._report_invalid(path)
        if not valid and self.grid is not None:
            valid = self.repair(path)
        if not smooth and not (pm is PruningMode.TAUT and self.grid is not None):
            # OMPL's simplifyMax first (so never longer than it), then our pruning on its few
            # vertices; if its result is rejected, OMPL's shortcutting and the same pruning
            kept = self.polish(path)
            if not kept and shortcut:
                kept = self.shortcut(path)
            if pm is not PruningMode.NONE:
                kept = self._prune_after_polish(path, k, pm) or kept
            # every kept step was validated (si and the extra checker) before it was kept
            valid = valid or kept or self.is_valid(path)
            if not valid:
                log.warning(
                    "PathSimplifier: Solution path may slightly touch on an invalid region "
                    "of the state space"
                )
            return valid
        if shortcut:
            self.shortcut(path)
        curve = False
        if path.getStateCount() >= 2:
            pts, y0, y1 = self._points(path)
            if pm is PruningMode.TAUT and self.grid is not None:
                # improve_path cannot see the grid behind the combined checker: pull taut here,
                # then run the chain's B-spline on the result
                self.pruneTwoWay(path, k=k, mode=pm)
                pts, y0, y1 = self._points(path)
                pm = PruningMode.NONE
                k = 1
            imp = self._improve(pts, k, pm, bool(smooth), h)
            improved = imp.stages[StageName.IMPROVED.value]
            if pm is not PruningMode.NONE and k > 1 and len(improved) > 1:
                if not _smoothing.segments_free(improved, self.checker).all():
                    # a sampling motion validator (OMPL's DiscreteMotionValidator) rejected a
                    # part of a motion it accepts whole: pruning got stuck at a bisection point
                    log.info(
                        "PathSimplifier: the motion validator rejects part of a motion it "
                        "accepts whole; pruning again without bisection (k=1)"
                    )
                    imp = self._improve(pts, 1, pm, bool(smooth), h)
                    improved = imp.stages[StageName.IMPROVED.value]
            if pm is not PruningMode.NONE:
                self._commit(path, pts, improved, y0, y1, "pruneTwoWay")
            sm = imp.smoothing
            if sm is not None and len(improved) >= 3 and path.getStateCount() >= 3:
                if sm.fallback:
                    log.debug("PathSimplifier: smoothBSpline kept the path: %s", sm.message)
                else:
                    cur = self._points(path)[0]
                    # (every sample is kept, also where the curve runs straight: the FCL
                    # clearance metric of a long segment can be off by ~1e-4 m, measured)
                    curve = self._commit(path, cur, sm.points, y0, y1, "smoothBSpline")
        if not curve:
            self.polish(path)
        # a kept curve was validated (si and the extra checker) as it was committed
        valid = curve or self.is_valid(path)
        if not valid:
            log.warning(
                "PathSimplifier: Solution path may slightly touch on an invalid region "
                "of the state space"
            )
        return valid
