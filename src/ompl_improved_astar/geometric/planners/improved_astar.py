"""
improved_astar.py
-----------------

:class:`ImprovedAStar`: the improved A* of the paper as an OMPL planner. Grid
A* (:class:`~ompl_improved_astar.geometric.planners.grid_planner.GridPlanner`),
then the one stage chain of the library,
:func:`~ompl_improved_astar.pipeline.improve_path` (node bisection + two-way
pruning, then the cubic uniform B-spline).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from ompl import base as ob

from ... import defaults
from ... import metrics as _metrics
from ...checkers import GridSegmentChecker
from ...errors import InputError
from ...grid import OccupancyGrid
from ...pipeline import Improvement, improve_path
from ...typed import PruningMode, StageName, checks_answered
from .._quiet import quiet_warnings
from .budget import INLINE_POINTS, BudgetChecker, Stopped, run_polled
from .grid_planner import GridPlanner, _ready
from .params import parse_bool, parse_float, parse_int

__all__ = ["ImprovedAStar"]

#: metrics.inflection_points' default tolerance, radians
_TOL_RAD = math.radians(_metrics.DEFAULT_TOL_DEG)


def _length(points: np.ndarray) -> float:
    """
    ``metrics.path_length`` of a stage (a finite C-contiguous (n, 2) float64 array: no input
    checks; the same sum of the same hypots).
    """
    d = points[1:] - points[:-1]
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


#: B-spline sample spacing, metres; 0 means defaults.SPACING_CELLS x the grid resolution
DEFAULT_SPACING = 0.0


class ImprovedAStar(GridPlanner):
    """
    The improved A* as an OMPL planner: grid A*, then node bisection, two-way
    pruning and a cubic uniform B-spline, each stage collision-checked.

    Drop-in for any 2-D problem: with no grid, ``setup()`` rasterises the space
    information's validity checker over the space bounds (``setResolution``);
    the final path is always checked with the space information's validity
    checker and motion validator, falling back to the previous stage
    (improved, then A*) if a stage's path fails them.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      ``RealVectorStateSpace(2)`` or ``SE2StateSpace`` with finite bounds.
    grid : OccupancyGrid or None
      Plan on this grid (e.g. the map the validity checker was built from);
      None rasterises the validity checker at ``getResolution()``.
    world : collision.FclWorld or None
      The FCL world of ``grid``; with ``robot_radius`` > 0 the improvement
      stages also check the swept disc against it.

    Parameters (``get_params()`` / ``set_params()``; OMPL range strings)
    ---------------------------------------------------------------------
    bisection_factor : int, "1:1:8"
      k, segments split into k parts before each pruning pass (the paper: 2).
    pruning : {"paper", "repeat", "none"}
      The paper's two-way pruning once (``"two_way"`` is accepted as an
      alias), repeated until no gain, or none (see ``typed.PruningMode``).
    smoothing : bool, "0,1"
      Run the B-spline stage (default on).
    spacing : float, metres
      B-spline sample spacing; 0 = 0.25 x the grid resolution.
    connectivity : {4, 8}
    heuristic : {"euclidean", "octile", "manhattan"}
    algorithm : {"jps", "astar"}
      The grid search: jump point search by default when 8-connected (the
      same optimal cost as A*, much faster), A* when 4-connected.
    resolution : float, metres
      Raster cell side; 0 = longer side of the bounds / 200.
    robot_radius : float, metres
      Obstacle inflation.

    Attributes
    ----------
    last_run_metrics : dict
      Of the last ``solve()``: ``status``, ``time_s``, ``algorithm`` (the
      grid search that ran, "jps" or "astar"), ``raster_time_s``,
      ``astar_time_s``, ``improve_time_s``, ``validate_time_s``,
      ``expansions``, ``collision_checks`` (segment checks of the improvement
      stages), ``motion_checks`` (si.checkMotion calls in validation),
      ``repairs``, ``goal_queries``, ``astar_length``, ``pruned_length``,
      ``smoothed_length``, ``final_length`` (m), ``astar_inflection_points``,
      ``final_inflection_points``, ``final_stage`` (a ``typed.StageName``
      value: ``astar``, ``improved`` or ``smoothed``), ``vertices``,
      ``prune_rounds``, ``smoothing_fallback``, ``smoothing_message`` (why the
      B-spline kept the pruned polyline: part of normal operation, logged at
      debug level only), ``stopped_stage`` (see :attr:`last_stopped_stage`).
    last_stages : dict
      ``{stage name: (n, 2) polyline}`` of the last ``solve()``.

    References
    ----------
    .. [1] "Mobile Robot Path Planning Algorithm Based on Improved A Star",
       J. Phys.: Conf. Ser. 1848 (2021) 012013.

    Examples
    --------
    >>> from ompl import base as ob, geometric as og
    >>> space = ob.RealVectorStateSpace(2)
    >>> space.setBounds(0.0, 10.0)
    >>> ss = og.SimpleSetup(space)
    >>> ss.setStateValidityChecker(lambda s: not (4 < s[0] < 6 and s[1] < 8))
    >>> start, goal = space.allocState(), space.allocState()
    >>> start[0], start[1], goal[0], goal[1] = 1.0, 1.0, 9.0, 1.0
    >>> ss.setStartAndGoalStates(start, goal)
    >>> ss.setPlanner(ImprovedAStar(ss.getSpaceInformation()))
    >>> bool(ss.solve(1.0))
    True
    """

    #: the stages are validated and returned without their straight-on vertices (the same
    #: polylines: a B-spline is straight between collinear control points)
    _merge_straight = True

    def __init__(
        self, si: ob.SpaceInformation, grid: OccupancyGrid | None = None, world: Any = None
    ):
        super().__init__(si, "ImprovedAStar", grid=grid, world=world)
        self._bisection_factor = defaults.BISECTION_FACTOR
        self._pruning = PruningMode.parse(defaults.PRUNING)
        self._smoothing = defaults.SMOOTHING
        self._spacing = DEFAULT_SPACING
        self.declare_param(
            "bisection_factor", self.setBisectionFactor, self.getBisectionFactor, "1:1:8", "int"
        )
        self.declare_param(
            "pruning", self.setPruning, self.getPruning, ",".join(PruningMode.values()), "str"
        )
        self.declare_param("smoothing", self.setSmoothing, self.getSmoothing, "0,1", "bool")
        self.declare_param("spacing", self.setSpacing, self.getSpacing, "0.:0.01:10.", "float")

    def setBisectionFactor(self, k: int) -> None:
        """
        k: each segment is split into k equal parts before each pruning pass,
        so pruning can cut corners between cell centres. The paper uses 2;
        larger values find slightly shorter paths at more collision checks.
        """
        v = parse_int("bisection_factor", k)
        if v < 1:
            raise InputError(f"`bisection_factor` must be an integer >= 1, got {k!r}")
        self._bisection_factor = v

    def getBisectionFactor(self) -> int:
        return self._bisection_factor

    def setPruning(self, pruning: PruningMode | str) -> None:
        """
        "paper" (default: the paper's bisect -> prune forward -> bisect ->
        prune backward, once; "two_way" is the same), "repeat" (rounds until
        no gain) or "none" (bisection only).
        """
        self._pruning = PruningMode.parse(pruning, "pruning")

    def getPruning(self) -> PruningMode:
        return self._pruning

    def setSmoothing(self, on: bool) -> None:
        """Run the B-spline stage (default True)."""
        self._smoothing = parse_bool("smoothing", on)

    def getSmoothing(self) -> bool:
        return self._smoothing

    def setSpacing(self, spacing: float) -> None:
        """B-spline sample spacing in metres; 0 (default) = 0.25 x the grid resolution."""
        v = parse_float("spacing", spacing)
        if v < 0.0:
            raise InputError(
                f"`spacing` must be >= 0 (0 = 0.25 x the grid resolution), got {spacing!r}"
            )
        self._spacing = v

    def getSpacing(self) -> float:
        return self._spacing

    def _improve(self, stages: dict[str, np.ndarray], ptc: Callable[[], bool]) -> None:
        m = self._m
        pts = stages[StageName.ASTAR.value]
        if len(pts) <= 2:  # a straight grid path: nothing to bisect, prune or smooth
            return
        spacing = (
            self._spacing
            if self._spacing > 0.0
            else defaults.SPACING_CELLS * _ready(self._grid, "the grid").resolution
        )
        qchecker = self._query_checker()
        # the exact grid checker prunes and smooths compiled (releasing the GIL): the stage runs
        # in a worker thread while this one polls ptc and validates the best fallback stage
        # meanwhile; other checkers are wrapped to poll ptc inside the stage
        exact = isinstance(qchecker, GridSegmentChecker)
        checker = qchecker if exact else BudgetChecker(qchecker, ptc)
        improved_name, smoothed_name = StageName.IMPROVED.value, StageName.SMOOTHED.value
        # the search path is optimal on the exact checker's own grid (an admissible heuristic):
        # the compiled pruning may then reject segments exactly without walking them
        work = self._query[0] if self._query is not None else None
        admissible = self._connectivity == 4 or self._heuristic in ("euclidean", "octile")
        search_optimal = admissible and isinstance(qchecker, GridSegmentChecker) and qchecker.grid is work

        def chain(path: np.ndarray, pruning: PruningMode, k: int, smoothing: bool,
                  optimal: bool = False) -> Improvement | None:  # fmt: skip
            def run() -> Improvement:
                deadline = self._deadline
                with quiet_warnings():  # a smoothing fallback is a result field, not a warning
                    return improve_path(
                        path, checker, bisection_factor=k, pruning=pruning, smoothing=smoothing,
                        spacing=spacing, should_stop=ptc, grid_optimal=optimal,
                        time_limit=deadline - time.perf_counter() if deadline < math.inf else math.inf,
                    )  # fmt: skip

            # a long compiled stage runs in a worker thread: this one polls ptc (the deadline
            # of a termination condition object is unknown; a known one the stage keeps
            # itself) and validates the fallback stage meanwhile
            threaded = exact and len(path) > INLINE_POINTS
            try:
                return run_polled(run, ptc, idle=self._prevalidate(stages)) if threaded else run()
            except Stopped:
                return None

        # with a checker that asks si, the stages are slow: validate the best fallback first
        # (cheap beside them), so that a stop returns a validated path at once
        if not exact:
            self._stage_check(stages, StageName.ASTAR.value, *self._yaws).run(ptc)
        # the stage chain in two calls (pruning, then smoothing), so that a stop inside the
        # B-spline keeps the pruned path (improve_path returns it too: one call when nothing
        # runs between the stages, i.e. the exact checker, no fallback validated in between,
        # and stages short enough never to run in a worker thread: at most (n - 1) k^2 + 1
        # points after the paper's two bisections, the same inline calls as in two)
        k = self._bisection_factor
        one_call = (exact and self._smoothing and self._pruning in (PruningMode.PAPER, PruningMode.NONE)
                    and (len(pts) - 1) * k * k + 1 <= INLINE_POINTS)  # fmt: skip
        checks0 = checks_answered(qchecker) if one_call else 0
        imp = chain(pts, self._pruning, k, one_call, optimal=search_optimal)
        if imp is None or imp.stopped == improved_name:
            m["stopped_stage"] = improved_name
            partial = None if imp is None else imp.stages.get(improved_name)
            if partial is not None and len(partial) < len(pts):
                stages[improved_name] = partial  # stopped inside the round: its valid progress
            return  # else the A* path is the result
        improved = imp.stages[improved_name]
        stages[improved_name] = improved
        if self._pruning is not PruningMode.NONE:
            p = np.ascontiguousarray(improved, dtype=np.float64)  # (as metrics.as_path)
            m["pruned_length"] = _length(p)
            m["pruned_inflection_points"] = _metrics._interior(_metrics._reduce(p, _TOL_RAD))
            m["prune_rounds"] = int(imp.rounds)
        if not self._smoothing or len(improved) <= 2:  # off, or a straight line
            if one_call:  # its B-spline ran: not a stage of the result, its checks not counted
                self._uncounted_checks += checks_answered(qchecker) - checks0 - imp.checks
            return
        if one_call:
            sm_imp: Improvement | None = imp
        else:
            if not exact:
                self._stage_check(stages, improved_name, *self._yaws).run(ptc)
            sm_imp = chain(improved, PruningMode.NONE, 1, True)
        sm = None if sm_imp is None else sm_imp.smoothing
        if sm_imp is None or sm is None:
            m["stopped_stage"] = smoothed_name
            return
        m["smoothing_fallback"] = bool(sm.fallback)
        m["smoothing_message"] = sm.message
        if sm.fallback:
            return
        smoothed = sm_imp.stages[smoothed_name]
        stages[smoothed_name] = smoothed
        p = np.ascontiguousarray(smoothed, dtype=np.float64)
        m["smoothed_length"] = _length(p)
        m["smoothed_inflection_points"] = _metrics._curve_turns(p, _metrics.DEFAULT_MIN_CURVATURE)

    def _prevalidate(self, stages: dict[str, np.ndarray]) -> Callable[[Callable[[], bool]], bool]:
        """
        Work for the waiting thread (:func:`~.budget.run_polled`'s ``idle``): validate
        the best stage reached so far, so that a stop returns a validated path at once.
        """

        def idle(pause: Callable[[], bool]) -> bool:
            for stage in reversed(list(stages)):
                verdict = self._stage_check(stages, stage, *self._yaws).run(pause=pause)
                if verdict is None:
                    return True  # paused: more to do
                if verdict:
                    return False  # a valid fallback at hand
            return False

        return idle
