"""
grid_planner.py
---------------

:class:`GridPlanner`, the ``ob.Planner`` base of the grid planners
(:class:`~ompl_improved_astar.geometric.planners.AStar`,
:class:`~ompl_improved_astar.geometric.planners.ImprovedAStar`): the grid (given,
or rasterised from the validity checker by :func:`rasterize`, inflated by the
robot radius), its parameters, setup / clear / solve and the per-solve
metrics. Its layers, one concept each (a chain of single bases, since
nanobind classes take no second base): start / goal resolution
(:mod:`.query`), the grid search with cell-blocking repair (:mod:`.repair`),
validation of the final path (:mod:`.validation`); the raster is
:mod:`.raster`.

OMPL anatomy (``RRTstar.cpp``, ``demos/RandomWalkPlanner.py``): the
constructor names the planner and declares its parameters, ``setup()`` does
the one-time work, ``solve(ptc)`` returns an ``ob.PlannerStatus`` (it never
raises) and adds an ``og.PathGeometric`` to the problem definition.
``clear()`` drops every data structure (the raster or the inflated grid, the
segment checkers, the last query's stages): the next ``solve()`` rebuilds them.
``clearQuery()`` forgets only the query and keeps them. A grid / world given
to the constructor (or :meth:`GridPlanner.setGrid`) is configuration and is kept by both.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from ompl import base as ob

from ... import defaults
from ... import metrics as _metrics
from ...base.segment_checkers import AllSegmentChecker, StateSegmentChecker
from ...base.spaces import space_bounds, space_kind, state_to_array
from ...checkers import GridSegmentChecker
from ...errors import InputError
from ...grid import OccupancyGrid
from ...search import ALGORITHMS, CONNECTIVITIES, HEURISTICS, resolve_algorithm
from ...typed import SegmentChecker, SpaceKind, StageName, checks_answered
from .params import ParamRegistry, parse_float, parse_int, parse_str
from .query import _NotFound, _ready, _Target
from .raster import (
    DEFAULT_RESOLUTION,
    RASTER_CELLS_PER_EXTENT,
    _check_grid_world,
    rasterize,
)
from .validation import PathValidation

log = logging.getLogger(__name__)

__all__ = ["GridPlanner", "rasterize"]

# -- limits of the grid planners: raster.py (raster size), query.py (goal regions),
# repair.py (repair rounds); here only the robot radius default
#: robot radius, metres: the grid is inflated by it (0 = point robot / already inflated)
DEFAULT_ROBOT_RADIUS = 0.0

STATUS = ob.PlannerStatus


# -- helpers ----------------------------------------------------------------------------------


def as_seconds(ptc: Any) -> float | None:
    """``ptc`` as a number of seconds, or None if it is a termination condition."""
    if isinstance(ptc, (int, float, np.integer, np.floating)) and not isinstance(
        ptc, (bool, np.bool_)
    ):
        return float(ptc)
    return None


def as_ptc(ptc: Any) -> Any:
    """A termination condition from a ptc, or a number of seconds (OMPL's ``solve(double)``)."""
    seconds = as_seconds(ptc)
    return ptc if seconds is None else ob.timedPlannerTerminationCondition(seconds)


def _checks(checker: SegmentChecker | None) -> int:
    """The checks a counting checker has answered (0 for others)."""
    return checks_answered(checker)


class GridPlanner(PathValidation):
    """
    Common machinery of the grid planners: the grid, the parameter registry,
    goal handling, validation against the space information and the
    per-solve metrics. Not meant to be used directly; subclasses add stages
    after the grid search in :meth:`_improve`.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
      ``RealVectorStateSpace(2)`` or ``SE2StateSpace`` with finite bounds.
    name : str
      The planner's name (Benchmark logs it as ``geometric_<name>``).
    grid : OccupancyGrid or None
      Plan on this grid; None rasterises the validity checker.
    world : collision.FclWorld or None
      The FCL world of ``grid`` (used with ``robot_radius`` > 0).
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        name: str,
        grid: OccupancyGrid | None = None,
        world: Any = None,
    ):
        super().__init__(si, name)
        self._si = si
        self._kind = space_kind(si)
        # configuration: kept by clear() and clearQuery()
        self._grid_given, self._world = _check_grid_world(grid, world)
        self._params = ParamRegistry(name)
        self._connectivity = defaults.CONNECTIVITY
        self._heuristic = defaults.HEURISTIC
        self._algorithm: str | None = None  # None: search.resolve_algorithm's default
        self._resolution = DEFAULT_RESOLUTION
        self._robot_radius = DEFAULT_ROBOT_RADIUS
        # data structures (products of setup(); dropped by clear())
        self._reset_data()
        # per-solve state (reset at the start of every solve())
        self._m: dict[str, Any] = {}
        self._qchecker: SegmentChecker | None = None
        #: (grid searched, start point, target) of the current query, for _improve
        self._query: tuple[OccupancyGrid, np.ndarray, _Target] | None = None
        self._stage_checks = {}
        #: perf_counter time the current solve must end by, when solve() was given seconds
        self._deadline = math.inf
        #: (start yaw, goal yaw) of the current query (SE2; None for R2)
        self._yaws: tuple[float | None, float | None] = (None, None)
        #: metrics of the last solve() (see the class docstring); {} before the first
        self.last_run_metrics: dict[str, Any] = {}
        #: the polylines of each stage of the last solve, (n, 2) metres (for plots)
        self.last_stages: dict[str, np.ndarray] = {}
        self.declare_param("connectivity", self.setConnectivity, self.getConnectivity, "4,8", "int")
        self.declare_param(
            "heuristic", self.setHeuristic, self.getHeuristic, ",".join(HEURISTICS), "str"
        )
        self.declare_param(
            "algorithm", self.setAlgorithm, self.getAlgorithm, ",".join(ALGORITHMS), "str"
        )
        self.declare_param(
            "resolution", self.setResolution, self.getResolution, "0.:0.01:10.", "float"
        )
        self.declare_param(
            "robot_radius", self.setRobotRadius, self.getRobotRadius, "0.:0.01:10.", "float"
        )

    def _reset_data(self) -> None:
        """Forget every data structure built by setup() (the next solve() rebuilds them)."""
        self._prepared = False
        self._rasterised = False
        #: what a raster was sampled from (validity checker object, bounds): a change re-rasterises
        self._raster_source: tuple[Any, tuple | None] | None = None
        self._base_grid: OccupancyGrid | None = None  # given or rasterised, not inflated
        self._grid: OccupancyGrid | None = None  # inflated: what the search plans on
        self._checker: SegmentChecker | None = None
        self._raster_time = 0.0

    # -- parameter registry (OMPL's ParamSet is unusable from Python in 2.0.1) ---------------

    def declare_param(
        self, name: str, setter: Callable, getter: Callable, range_suggestion: str, kind: str
    ) -> None:
        """Register a parameter like OMPL's ``Planner::declareParam`` (see :class:`ParamRegistry`)."""
        self._params.declare(name, setter, getter, range_suggestion, kind)

    def get_params(self) -> dict[str, str]:
        """All parameters as ``{name: value string}`` (bools as "0"/"1", like OMPL)."""
        return self._params.values()

    def get_param_ranges(self) -> dict[str, str]:
        """``{name: OMPL range suggestion}``."""
        return self._params.ranges()

    def get_param_types(self) -> dict[str, str]:
        """
        ``{name: "BOOLEAN" | "INTEGER" | "REAL" | "TEXT"}``, the column types for
        ``ompl.tools.Benchmark.addExperimentParameter``.
        """
        return self._params.types()

    def set_params(self, mapping: dict[str, Any]) -> None:
        """
        Set several parameters from ``{name: value}`` (values may be strings).

        Raises
        ------
        InputError
          Unknown name, or a value its setter rejects (nothing after it is set).
        """
        self._params.set(mapping)

    # -- setters / getters --------------------------------------------------------------------

    def setConnectivity(self, connectivity: int) -> None:
        """Grid moves per cell: 8 (default, diagonals cost sqrt 2) or 4."""
        c = parse_int("connectivity", connectivity)
        if c not in CONNECTIVITIES:
            raise InputError(f"`connectivity` must be 4 or 8, got {connectivity!r}")
        if c != 8 and self._algorithm == "jps":
            raise InputError(
                f"`connectivity` {c} does not work with the algorithm 'jps' set before "
                "(jump point search is 8-connected): set the algorithm to 'astar' first"
            )
        self._connectivity = c

    def getConnectivity(self) -> int:
        return self._connectivity

    def setHeuristic(self, heuristic: str) -> None:
        """A* heuristic: "euclidean" (default, the paper's), "octile" or "manhattan"."""
        h = parse_str("heuristic", heuristic)
        if h not in HEURISTICS:
            raise InputError(
                f"`heuristic` must be one of {', '.join(HEURISTICS)}, got {heuristic!r}"
            )
        self._heuristic = h

    def getHeuristic(self) -> str:
        return self._heuristic

    def setAlgorithm(self, algorithm: str) -> None:
        """
        The grid search: "jps" (jump point search: the same optimal cost as A*,
        several times faster on large maps; 8-connected only) or "astar" (the
        paper's plain A*). Unset, the planner uses jump point search when
        8-connected, A* when 4-connected (``search.resolve_algorithm``).
        """
        a = parse_str("algorithm", algorithm)
        if a not in ALGORITHMS:
            raise InputError(
                f"`algorithm` must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}"
            )
        if a == "jps" and self._connectivity != 8:
            raise InputError(
                f"`algorithm` 'jps' needs connectivity 8, the planner's is {self._connectivity}"
            )
        self._algorithm = a

    def getAlgorithm(self) -> str:
        """The search the next solve() runs ("jps" or "astar")."""
        return resolve_algorithm(self._algorithm, self._connectivity, False)

    def setResolution(self, resolution: float) -> None:
        """
        Cell side (metres) of the grid rasterised from the validity checker.

        0 (default) is automatic: the step at which ``si`` checks motions
        (``si.getStateValidityCheckingResolution() * si.getMaximumExtent()``,
        the spacing of OMPL's DiscreteMotionValidator's samples: what the
        problem can resolve), but no coarser than the longer side of the
        bounds / 200. Ignored (with a warning) when a grid was given; the
        grid's own resolution is used then.
        """
        r = parse_float("resolution", resolution)
        if r < 0.0:
            raise InputError(f"`resolution` must be >= 0 (0 = automatic), got {resolution!r}")
        if self._grid_given is not None and r > 0.0 and r != self._grid_given.resolution:
            log.warning(
                "%s: resolution %g ignored: the given grid's resolution is %g",
                self.getName(),
                r,
                self._grid_given.resolution,
            )
        if r != self._resolution:
            self._resolution = r
            self._prepared = False

    def getResolution(self) -> float:
        """The effective resolution, metres (the given grid's, or the raster's)."""
        if self._grid_given is not None:
            return self._grid_given.resolution
        if self._resolution > 0.0:
            return self._resolution
        return self._auto_resolution()

    def _auto_resolution(self) -> float:
        """min(the motion-checking step of si, longer side of the bounds / 200); 0 if unknown."""
        try:
            (x0, y0), (x1, y1) = space_bounds(self._si)
        except InputError:
            return 0.0
        coarsest = float(max(x1 - x0, y1 - y0) / RASTER_CELLS_PER_EXTENT)
        si = self._si
        step = si.getStateValidityCheckingResolution() * si.getMaximumExtent()
        if math.isfinite(step) and step > 0.0:
            return min(coarsest, float(step))
        return coarsest

    def setRobotRadius(self, radius: float) -> None:
        """Robot radius, metres: obstacles are inflated by it (default 0)."""
        r = parse_float("robot_radius", radius)
        if r < 0.0:
            raise InputError(f"`robot_radius` must be >= 0, got {radius!r}")
        if r != self._robot_radius:
            self._robot_radius = r
            self._prepared = False

    def getRobotRadius(self) -> float:
        return self._robot_radius

    def setGrid(self, grid: OccupancyGrid | None, world: Any = None) -> None:
        """Plan on this grid (None: rasterise the validity checker again)."""
        self._grid_given, self._world = _check_grid_world(grid, world)
        self._prepared = False

    @property
    def last_stopped_stage(self) -> str | None:
        """
        The stage the termination condition stopped in the last ``solve()``
        (``"improved"``, ``"smoothed"``, ``"validation"``), or None if it did
        not fire after a path was found (``last_run_metrics["stopped_stage"]``).
        """
        return self.last_run_metrics.get("stopped_stage")

    def getGrid(self) -> OccupancyGrid | None:
        """The (inflated) grid the search plans on, after setup(); None before and after clear()."""
        return self._grid

    # -- OMPL overrides -----------------------------------------------------------------------

    def setup(self) -> None:
        """
        One-time work: rasterise (or take the grid), inflate, build the segment checker.

        Raises
        ------
        InputError
          A configuration the planner cannot work with (e.g. a resolution
          giving more than ``MAX_RASTER_CELLS`` cells), as OMPL's ``setup()``
          throws for setup bugs. Any other error (a validity checker that
          raises while it is rasterised) is logged and not raised, since
          ``SimpleSetup.solve()`` calls ``setup()``: the following
          ``solve()`` tries again and returns ``CRASH``.
        """
        super().setup()
        try:
            self._prepare()
        except InputError:
            raise
        except Exception as exc:  # the user's validity checker: never raise through ss.solve()
            log.error(
                "%s: setup failed while rasterising the validity checker: %s: %s",
                self.getName(), type(exc).__name__, exc,
            )  # fmt: skip
            self._reset_data()

    def clear(self) -> None:
        """
        Drop all data structures, as OMPL's ``Planner::clear()``: the raster (or
        the inflated copy of the given grid), the segment checkers and the last
        query's stages. The given grid / world and the parameters are kept; the
        next ``solve()`` rebuilds what it needs (``last_run_metrics`` still
        describes the last run).
        """
        super().clear()
        self._reset_data()
        self._forget_query()

    def clearQuery(self) -> None:
        """
        Forget the last query (its start / goal states and stages) but keep the
        data structures (raster, inflated grid, segment checkers) for the next
        query, as OMPL's ``Planner::clearQuery()`` intends.
        """
        # Planner::clearQuery() in C++ calls clear(): reset the input states directly instead
        pis = self.getPlannerInputStates()
        pis.clear()
        pis.update()
        self._forget_query()

    def _query_checker(self) -> SegmentChecker:
        """The segment checker of the current query."""
        assert self._qchecker is not None, "no query is being solved"
        return self._qchecker

    def _forget_query(self) -> None:
        self._forget_checks()
        self.last_stages = {}
        self._qchecker = None
        self._query = None

    def solve(self, ptc: ob.PlannerTerminationCondition | float) -> ob.PlannerStatus:
        """
        Plan one query. Never raises: every failure is a status code, logged
        with the planner's name.

        Parameters
        ----------
        ptc : ob.PlannerTerminationCondition, or float seconds
          When to give up. A number of seconds is turned into
          ``ob.timedPlannerTerminationCondition(seconds)``, like OMPL's
          ``Planner::solve(double)`` overload (a Python override hides it).

        Returns
        -------
        ompl.base.PlannerStatus
          ``EXACT_SOLUTION`` (a path was added to the problem definition),
          ``INVALID_START``, ``INVALID_GOAL``, ``TIMEOUT`` (``ptc`` fired
          before a path was found), ``INFEASIBLE`` (no path on the grid),
          ``UNRECOGNIZED_GOAL_TYPE``, ``ABORT`` (no grid path passes the space
          information's motion validator) or ``CRASH`` (an unexpected error,
          logged with its traceback).
        """
        t0 = time.perf_counter()
        # a number of seconds is a known deadline, which the compiled stages keep themselves
        seconds = as_seconds(ptc)
        self._deadline = math.inf if seconds is None else t0 + seconds
        self._m = {"status": "", "time_s": 0.0}
        self._qchecker = None
        self._query = None
        self._forget_checks()
        try:
            status = self._solve(as_ptc(ptc))
        except Exception as exc:  # never let an exception escape into OMPL
            log.exception("%s: planning failed with an unexpected error: %s", self.getName(), exc)
            status = STATUS.CRASH
        self._m["status"] = status.name
        self._m["time_s"] = time.perf_counter() - t0
        self.last_run_metrics = self._m
        return ob.PlannerStatus(status)

    # -- one-time work ------------------------------------------------------------------------

    def _raster_source_now(self) -> tuple[Any, tuple | None]:
        """(validity checker object, (position bounds, resolution)) a raster is sampled from."""
        try:
            bounds = tuple(space_bounds(self._si).ravel().tolist())
        except InputError:
            bounds = None
        return self._si.getStateValidityChecker(), (bounds, self.getResolution())

    def _raster_is_stale(self) -> bool:
        """True iff the grid was rasterised from another validity checker, bounds or resolution."""
        if not (self._prepared and self._rasterised and self._raster_source is not None):
            return False
        old_checker, old_bounds = self._raster_source
        checker, bounds = self._raster_source_now()
        return checker is not old_checker or bounds != old_bounds

    def _prepare(self, ptc: Callable[[], bool] | None = None) -> bool:
        if self._raster_is_stale():
            log.info(
                "%s: the validity checker or the bounds changed: rasterising again", self.getName()
            )
            self._prepared = False
        if self._prepared:
            return True
        t0 = time.perf_counter()
        base: OccupancyGrid | None
        if self._grid_given is not None:
            base = self._grid_given
            self._rasterised = False
        else:
            res = self.getResolution()
            if res <= 0.0:
                raise InputError(
                    f"{self.getName()}: cannot derive a resolution from the space bounds"
                )
            source = self._raster_source_now()
            raster = rasterize(self._si, res, ptc)
            if raster is None:
                return False
            base = raster
            self._rasterised = True
            # the checker object is held, so an identity test finds a replaced one
            self._raster_source = source
        self._base_grid = base
        self._grid = base.inflate(self._robot_radius) if self._robot_radius > 0.0 else base
        self._checker = self._make_checker(self._grid)
        self._raster_time = time.perf_counter() - t0
        self._prepared = True
        log.debug(
            "%s: prepared %r (%s) in %.3f s",
            self.getName(),
            self._grid,
            "rasterised" if self._rasterised else "given",
            self._raster_time,
        )
        return True

    def _make_checker(self, grid: OccupancyGrid) -> SegmentChecker:
        """The segment checker of the improvement stages (grid LOS, + FCL / si when needed)."""
        parts: list[SegmentChecker] = [GridSegmentChecker(grid)]
        if self._world is not None and self._robot_radius > 0.0:
            from ...fcl import FclSegmentChecker

            parts.append(FclSegmentChecker(self._world, self._robot_radius))
        if self._grid_given is None:
            # a raster samples the validity checker at cell centres only: ask it too
            parts.append(StateSegmentChecker(self._si))
        return parts[0] if len(parts) == 1 else AllSegmentChecker(*parts)

    # -- the query ----------------------------------------------------------------------------

    def _solve(self, ptc: Callable[[], bool]) -> Any:
        name = self.getName()
        if ptc():
            log.info("%s: termination condition fired before planning", name)
            return STATUS.TIMEOUT
        if not self._prepared or self._raster_is_stale():
            if not self._prepare(ptc):
                log.info("%s: termination condition fired while rasterising", name)
                return STATUS.TIMEOUT
        pdef = self.getProblemDefinition()
        if pdef is None:
            log.error("%s: no problem definition", name)
            return STATUS.ABORT
        grid = _ready(self._grid, "the grid")
        m = self._m
        m.update(
            algorithm=self.getAlgorithm(),
            raster_time_s=self._raster_time,
            grid_cols=grid.cols,
            grid_rows=grid.rows,
            resolution=grid.resolution,
        )

        # start: the first valid start state whose cell is usable. PlannerInputStates
        # already skips invalid / out-of-bounds starts; restart() makes repeated solve()
        # calls see them again. (pdef.getStartState(i) is not used: in 2.0.1 its result
        # is owned by Python and freed twice.)
        pis = self.getPlannerInputStates()
        pis.restart()
        start = start_yaw = None
        se2 = self._kind is SpaceKind.SE2
        while True:
            st = pis.nextStart()
            if st is None:
                break
            v = state_to_array(st, self._kind)
            if self._usable_point(v[:2], "start"):
                start, start_yaw = v[:2], (float(v[2]) if se2 else None)
                break
        if start is None:
            log.error("%s: There are no valid initial states!", name)
            return STATUS.INVALID_START

        goal = pdef.getGoal()
        if goal is None:
            log.error("%s: no goal", name)
            return STATUS.INVALID_GOAL
        targets = self._goal_targets(goal, ptc)
        if targets is None:
            log.error("%s: unrecognized goal type %s", name, goal.getType())
            return STATUS.UNRECOGNIZED_GOAL_TYPE
        if ptc():  # before INVALID_GOAL: the goal scan may have been cut short
            log.info("%s: termination condition fired while looking for goal cells", name)
            return STATUS.TIMEOUT
        if not targets:
            log.error("%s: There are no valid goal states!", name)
            return STATUS.INVALID_GOAL

        # grid search (nearest target first; a target farther than the best cost can't win)
        work = self._work_grid(start, targets)
        self._qchecker = self._checker if work is grid else self._make_checker(work)
        res = self._search(work, start, targets, ptc)
        if res is None:
            return STATUS.TIMEOUT
        result, target = res
        if isinstance(result, _NotFound) or not result.found:
            log.info("%s: no path exists on the %dx%d grid", name, grid.cols, grid.rows)
            return STATUS.INFEASIBLE

        # repair: block cells where the grid path fails the full segment checker
        path_pts, work, result = self._repair(work, result, start, target, ptc)
        if path_pts is None:
            return STATUS.ABORT if not ptc() else STATUS.TIMEOUT
        stages = {StageName.ASTAR.value: path_pts}
        self.last_stages = stages
        self._yaws = (start_yaw, target.yaw)
        self._query = (work, start, target)
        m["astar_length"] = _metrics.path_length(path_pts)
        m["astar_inflection_points"] = _metrics.inflection_points(path_pts)

        # improvement stages (subclasses); stop early when ptc fires
        checks0 = _checks(self._qchecker)
        self._uncounted_checks = 0  # checks of work _improve discarded (not a stage's)
        t1 = time.perf_counter()
        self._improve(stages, ptc)
        m["improve_time_s"] = time.perf_counter() - t1
        m["collision_checks"] = _checks(self._qchecker) - checks0 - self._uncounted_checks

        # to states; validate with si; fall back through the stages
        t2 = time.perf_counter()
        chosen = self._validate(stages, start_yaw, target.yaw, ptc)
        m["validate_time_s"] = time.perf_counter() - t2
        if chosen is None:
            log.error("%s: no stage's path passes the motion validator", name)
            return STATUS.ABORT
        stage, pts, path = chosen
        if not goal.isSatisfied(path.getState(path.getStateCount() - 1)):
            log.error("%s: the path's last state does not satisfy the goal", name)
            return STATUS.ABORT
        m["final_stage"] = stage
        # the stage's own figures, measured when it was made (pts may lack its straight-on
        # vertices: the same polyline); measured here only if the stage did not record them
        prefix = {StageName.IMPROVED.value: "pruned"}.get(stage, stage)
        full = stages[stage]
        length, turns = m.get(f"{prefix}_length"), m.get(f"{prefix}_inflection_points")
        m["final_length"] = _metrics.path_length(full) if length is None else length
        m["final_inflection_points"] = (
            _metrics.inflection_points(full, curve=stage == StageName.SMOOTHED)
            if turns is None
            else turns
        )
        m["vertices"] = int(path.getStateCount())
        pdef.addSolutionPath(path)
        return STATUS.EXACT_SOLUTION

    # -- helpers of _solve ----------------------------------------------------------------------

    def _improve(self, stages: dict[str, np.ndarray], ptc: Callable[[], bool]) -> None:
        """Subclasses add stages after ``"astar"`` (in order; the last valid one is returned)."""
