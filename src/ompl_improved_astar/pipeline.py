"""
pipeline.py
-----------

The whole improved A* as one call: grid A* -> two-way pruning (bisection +
pruning, the paper's section 2.2) -> collision-free cubic B-spline (section
2.3), with the metrics of every stage and the reduction rates of the paper's
Table 1. NumPy layer.

>>> import numpy as np
>>> from ompl_improved_astar import OccupancyGrid
>>> from ompl_improved_astar.pipeline import plan
>>> occ = np.zeros((10, 10), bool); occ[3:7, 3:7] = True
>>> r = plan(OccupancyGrid(occ), (0.5, 0.5), (9.5, 9.5))
>>> r.found, list(r.stages)
(True, ['astar', 'improved', 'smoothed'])
>>> r.stages["improved"].metrics["length"] <= r.stages["astar"].metrics["length"]
True
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core, defaults
from ._checks import non_negative, positive, seconds
from .checkers import GridSegmentChecker
from .errors import InputError
from .grid import OccupancyGrid
from .metrics import path_metrics
from .search import SearchResult, astar, resolve_algorithm
from .simplify import PRUNING_MODES, bisect, bisection_factor_value, prune_two_way_timed
from .smoothing import SmoothResult, segments_free, smooth
from .taut import taut_stage_path
from .typed import (
    ArrayLike,
    NDArray,
    PruningMode,
    SegmentChecker,
    StageName,
    checks_answered,
)

__all__ = ["Stage", "PlanResult", "Improvement", "improve_path", "plan", "plan_cells", "no_path_result", "reduction_pct", "DEFAULT_SPACING_CELLS"]

log = logging.getLogger(__name__)

#: default B-spline sample spacing, in cells (times grid.resolution gives metres); see defaults.py
DEFAULT_SPACING_CELLS = defaults.SPACING_CELLS


@dataclass
class Stage:
    """
    One stage of the pipeline.

    Attributes
    ----------
    name : str
      ``"astar"`` (the grid search, whichever algorithm ran: the key is kept
      for compatibility, ``extras["algorithm"]`` names the search),
      ``"improved"``, ``"smoothed"`` or ``"shortest"`` (with ``plan(shortest=True)``).
    points : (n, 2) float, metres
      The path, start first (empty when no path was found).
    time_s : float
      Wall time of this stage alone, seconds.
    metrics : dict
      :func:`~ompl_improved_astar.metrics.path_metrics` of ``points`` (None
      values when there is no path). ``min_clearance`` is the distance (m)
      from the path, the robot's centre line, to the obstacles of the
      clearance checker (the real map's with ``clearance_checker``); with a
      robot ``radius``, ``clearance_margin`` = ``min_clearance - radius`` is
      the gap left between the robot's edge and the nearest obstacle.
    extras : dict
      Stage-specific facts (search: ``algorithm`` (``"astar"`` or ``"jps"``,
      the search that ran), ``expansions``, ``cost`` (the grid cost in
      *cells*, 1 per straight and sqrt(2) per diagonal move, as Moving AI's
      optimal lengths; ``metrics["length"]`` is in metres); improved:
      ``rounds``, ``checks`` (segment checks the checker counted; the
      compiled prune fast path of ``GridSegmentChecker`` does not count its
      own); smoothed: ``fallback``, ``repairs``, ``sharp_corners``,
      ``message``; all: ``collision_free`` (the checker's verdict on every
      segment), ``points`` (vertex count)).
    """

    name: str
    points: NDArray[np.float64]
    time_s: float
    metrics: dict
    extras: dict = field(default_factory=dict)

    def to_dict(self, include_path: bool = True) -> dict:
        """Plain JSON types; non-finite numbers become None (strict JSON has no inf or NaN)."""
        d = {}
        if include_path:
            d["path"] = np.asarray(self.points).tolist()
        d.update(self.metrics)
        d["time_s"] = self.time_s
        d.update(self.extras)
        return {key: _finite_or_none(v) for key, v in d.items()}


def _finite_or_none(v: object) -> object:
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


@dataclass
class PlanResult:
    """
    The outcome of :func:`plan`.

    Attributes
    ----------
    found : bool
      False when A* found no path (then only the ``"astar"`` stage exists).
    start, goal : (2,) float, metres
      The query points the paths start and end at.
    stages : dict[str, Stage]
      Ordered ``astar``, ``improved``, ``smoothed`` (only with smoothing
      on), ``shortest`` (only with ``shortest=True``).
    reduction : dict
      Reduction rates (percent, positive = better than A*), as the paper's
      Table 1: ``length_pct``, ``inflection_points_pct`` (improved vs A*) and
      ``smoothed_length_pct`` (smoothed vs A*). None where undefined.
    map : str or None
      The grid's name.
    options : dict
      The options used.
    """

    found: bool
    start: NDArray[np.float64]
    goal: NDArray[np.float64]
    stages: dict
    reduction: dict
    map: str | None = None
    options: dict = field(default_factory=dict)

    @property
    def path(self) -> NDArray[np.float64]:
        """The final path: the smoothed curve if there is one, else the improved path, else A*'s."""
        for name in ("smoothed", "improved", "astar"):
            if name in self.stages:
                return self.stages[name].points
        return np.zeros((0, 2))

    def to_dict(self, include_paths: bool = True) -> dict:
        """The JSON object the CLI prints (plain Python types)."""
        d: dict[str, Any] = {
            "found": self.found,
            "map": self.map,
            "start": [float(v) for v in self.start],
            "goal": [float(v) for v in self.goal],
        }
        for name, st in self.stages.items():
            d[name] = st.to_dict(include_paths)
        if self.found:
            d["reduction"] = {key: _finite_or_none(v) for key, v in self.reduction.items()}
        d["options"] = dict(self.options)
        return d


def reduction_pct(before: float | None, after: float | None) -> float | None:
    """``100 (before - after) / before``; 0 when both are 0, None when undefined."""
    if before is None or after is None:
        return None
    if before == 0:
        return 0.0 if after == 0 else None
    pct = 100.0 * (before - after) / before
    return 0.0 if abs(pct) < 1e-9 else pct  # float noise of equal lengths


def _stage(
    name: str,
    points: NDArray[np.float64],
    time_s: float,
    checker: SegmentChecker,
    extras: dict[str, Any],
    spacing: float | None,
    curve: bool = False,
    clearance: SegmentChecker | None = None,
    radius: float = 0.0,
    free: bool | None = None,
) -> Stage:
    """``free``: the ``collision_free`` flag when the caller already holds ``checker``'s verdict on
    every segment of ``points`` (:func:`_smoothed_verdict`); None: ask ``checker``."""
    m = path_metrics(points, checker if clearance is None else clearance, curve=curve, spacing=spacing)
    if "min_clearance" not in m:
        m["min_clearance"] = None
    if radius > 0.0:
        m["clearance_margin"] = None if m["min_clearance"] is None else m["min_clearance"] - radius
    extras = dict(extras)
    extras["points"] = int(len(points))
    if free is None:
        free = _all_free(points, checker) if len(points) > 1 else True
    elif type(checker) is GridSegmentChecker:
        checker.checks += len(points) - 1  # (the chords the flag stands for, counted as asking them was)
    extras["collision_free"] = free
    return Stage(name, points, float(time_s), m, extras)


def _all_free(points: NDArray[np.float64], checker: SegmentChecker) -> bool:
    """
    ``segments_free(points, checker).all()``. For the library's exact grid checker itself (its
    class, not a subclass) in the core (``_core.polyline_free_los``, on the grid's line of sight
    and summed-area table): a chord whose box, grown past the checker's 1e-9 snapping band,
    lies inside the grid with no blocked cell is free under the checker's rules (it cannot
    meet an obstacle interior or a corner shared by two obstacle cells), the others get the
    checker's own compiled segment test (its ``many``); the checker counts the chords as
    ``many`` would.
    """
    if type(checker) is GridSegmentChecker:
        from .simplify import _line_of_sight

        checker.checks += len(points) - 1
        return bool(_core.polyline_free_los(_line_of_sight(checker.grid), checker._units(points)))
    return bool(segments_free(points, checker).all())


def _smoothed_verdict(checker: SegmentChecker, sm: SmoothResult) -> bool | None:
    """
    ``checker``'s verdict on every chord of the smoothed stage's points, when the smoothing
    already has it: True for a curve (``ok``, not ``fallback``) that the compiled loop of
    :func:`~ompl_improved_astar.smoothing.smooth` made with the library's exact grid checker
    itself (``type(checker) is GridSegmentChecker``, not a subclass: the compiled loop asks
    the grid, not the subclass's methods). That loop returns a curve only when every chord of
    its samples is free under that checker: each chord checked by the same compiled segment
    test as :meth:`GridSegmentChecker.many`, or lying in a Bezier hull box with no blocked
    cell (grown past the checker's snapping band), where that test says free; the NumPy loop,
    which checks every chord with ``checker.many``, returns the same points
    (tests/test_smoothing_exact.py). None (ask the checker) otherwise: any other checker (a
    user's may be stateful, or stricter than the grid), a fallback polyline, start == goal
    (the two equal points smooth() returns without running the loop; a curve the loop made
    has more points or distinct ends).
    """
    if type(checker) is not GridSegmentChecker or not sm.ok or sm.fallback or sm.stopped:
        return None
    pts = sm.points
    if len(pts) <= 2 and np.array_equal(pts[0], pts[-1]):  # start == goal: the loop did not run
        return None
    return True



@dataclass
class Improvement:
    """
    The outcome of :func:`improve_path`, the one stage chain after the search
    (used by :func:`plan`, the OMPL planners and the path simplifier).

    Attributes
    ----------
    stages : dict[str, (n, 2) float]
      ``"improved"`` (bisected and pruned; only bisected with pruning
      ``"none"``) and, when smoothing ran, ``"smoothed"`` (the curve, or the
      improved polyline when ``smoothing.fallback``). Ordered.
    times : dict[str, float]
      Wall time of each stage, seconds.
    rounds : int
      Pruning rounds run (0 with pruning ``"none"``).
    checks : int
      Segment checks the checker counted during pruning (0 if it does not count).
    smoothing : SmoothResult or None
      The B-spline stage's result (None when it did not run).
    stopped : str or None
      The stage that ``should_stop`` (before it) or ``time_limit`` (before or
      inside it) interrupted, else None. A pruning stopped inside its round
      still gives an ``"improved"`` stage (its valid progress, never longer
      than the input); a stopped smoothing gives no ``"smoothed"`` stage.
    """

    stages: dict
    times: dict
    rounds: int = 0
    checks: int = 0
    smoothing: SmoothResult | None = None
    stopped: str | None = None

    @property
    def path(self) -> NDArray[np.float64]:
        """The last stage's path."""
        return next(reversed(self.stages.values()))


def improve_path(
    path: ArrayLike,
    checker: SegmentChecker,
    *,
    bisection_factor: int = defaults.BISECTION_FACTOR,
    pruning: PruningMode | str = defaults.PRUNING,
    max_rounds: int = defaults.MAX_ROUNDS,
    smoothing: bool = defaults.SMOOTHING,
    spacing: float,
    should_stop: Callable[[], bool] | None = None,
    grid_optimal: bool = False,
    time_limit: float = math.inf,
) -> Improvement:
    """
    The improved A*'s stages after the search: bisection + two-way pruning,
    then the cubic B-spline. ``path`` must be collision-free under ``checker``.
    ``grid_optimal``: see :func:`~ompl_improved_astar.simplify.prune_two_way`.

    ``should_stop`` (e.g. OMPL's termination condition) is polled before each
    stage; when it says stop, the stages reached so far are returned and
    ``stopped`` names the stage that did not run. ``time_limit`` (seconds
    from the call; ``inf``: none) is also kept *inside* the pruning (modes
    paper / repeat) and the smoothing, which check it in their compiled or
    NumPy loops and stop promptly with a valid result.
    """
    mode = PruningMode.parse(pruning, "pruning")
    pts = np.asarray(path, dtype=np.float64)
    deadline = time.perf_counter() + seconds(time_limit, "time_limit")

    def stop() -> bool:
        return (should_stop is not None and bool(should_stop())) or time.perf_counter() >= deadline

    out = Improvement(stages={}, times={})
    if stop():
        out.stopped = StageName.IMPROVED.value
        out.stages[StageName.IMPROVED.value] = pts
        return out
    t0 = time.perf_counter()
    if mode is PruningMode.TAUT and len(pts) >= 2:  # (first: the stage is a few us)
        improved, out.checks = taut_stage_path(pts, checker, k=bisection_factor, search_path=grid_optimal)
        out.rounds = 1
    elif len(pts) < 2:
        improved = pts
    elif mode is PruningMode.NONE:
        improved = bisect(pts, bisection_factor)
    else:
        checks0 = checks_answered(checker)
        pruned = prune_two_way_timed(pts, checker, k=bisection_factor, mode=mode.value, max_rounds=max_rounds,
                                     grid_optimal=grid_optimal, time_limit=deadline - time.perf_counter())
        improved, out.rounds = pruned.points, pruned.rounds
        if pruned.stopped:
            out.stopped = StageName.IMPROVED.value
        out.checks = checks_answered(checker) - checks0
    out.times[StageName.IMPROVED.value] = time.perf_counter() - t0
    out.stages[StageName.IMPROVED.value] = improved
    if not smoothing or out.stopped is not None:
        return out
    if stop():
        out.stopped = StageName.SMOOTHED.value
        return out
    t0 = time.perf_counter()
    sm = smooth(improved, checker, spacing, time_limit=deadline - t0)
    out.times[StageName.SMOOTHED.value] = time.perf_counter() - t0
    if sm.stopped:
        out.stopped = StageName.SMOOTHED.value
        return out
    out.smoothing = sm
    if sm.fallback:
        log.debug("improve_path: smoothing kept the pruned polyline: %s", sm.message)
    out.stages[StageName.SMOOTHED.value] = np.asarray(sm.points, dtype=np.float64)
    return out


def plan(
    grid: OccupancyGrid,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    cells: bool = False,
    connectivity: int = defaults.CONNECTIVITY,
    heuristic: str = defaults.HEURISTIC,
    corner_cutting: bool = False,
    algorithm: str | None = None,
    bisection_factor: int = defaults.BISECTION_FACTOR,
    pruning: PruningMode | str = defaults.PRUNING,
    max_rounds: int = defaults.MAX_ROUNDS,
    smoothing: bool = defaults.SMOOTHING,
    spacing: float | None = None,
    checker: SegmentChecker | None = None,
    clearance_checker: SegmentChecker | None = None,
    radius: float = 0.0,
    shortest: bool = False,
) -> PlanResult:
    """
    Plan with the improved A*: grid search -> two-way pruning -> B-spline.

    Parameters
    ----------
    grid : OccupancyGrid
      The already inflated grid (inflate it yourself for a robot radius).
    start, goal : (2,) float, metres; or (col, row) ints with ``cells=True``
    cells : bool
      Read ``start``/``goal`` as cells (the paths then run between cell centres).
    connectivity, heuristic, corner_cutting
      Passed to :func:`~ompl_improved_astar.search.astar`.
    algorithm : {"jps", "astar"} or None
      The grid search. None (default): jump point search (the same optimal
      length as A*, much faster on large maps) where it applies, 8-connected
      without corner cutting, else A*
      (:func:`~ompl_improved_astar.search.resolve_algorithm`); ``"astar"``:
      the paper's plain A*. The ``"astar"`` stage and ``options`` record
      which one ran.
    bisection_factor : int
      k of the bisection, >= 1 (the paper: 2).
    pruning : {"paper", "repeat", "taut"}
      The paper's single two-way round, rounds until the length stops improving,
      or the path pulled taut (:func:`~ompl_improved_astar.taut.taut_prune`).
    max_rounds : int
      Cap for ``"repeat"``.
    smoothing : bool
      Add the ``"smoothed"`` stage.
    spacing : float, metres, optional
      Sample spacing of the B-spline; default ``0.25 * grid.resolution``.
    checker : segment checker, optional
      Used for pruning, smoothing, the collision flags and (unless
      ``clearance_checker`` is given) clearance; default
      ``GridSegmentChecker(grid)`` (exact line of sight).
    clearance_checker : clearance checker, optional
      What ``min_clearance`` is measured with. With a robot radius, pass the
      checker of the *raw* map (e.g. ``GridSegmentChecker(raw_grid)``): then
      ``min_clearance`` is the distance from the path (the robot's centre
      line) to the map's real obstacles, not to the inflated ones.
    radius : float, metres
      The robot radius the grid was inflated by (0: a point robot). When > 0
      every stage also reports ``clearance_margin = min_clearance - radius``,
      the gap between the robot's edge and the nearest obstacle.
    shortest : bool
      Add the ``"shortest"`` stage: the exact any-angle (Euclidean) shortest
      path on ``grid`` (:func:`~ompl_improved_astar.shortest.shortest_path`,
      the grid's blocked set, i.e. the inflated grid for a robot radius), the
      optimum every other stage is measured against. Its ``collision_free``
      flag is ``checker``'s verdict; :attr:`PlanResult.path` stays the
      improved A*'s. No stage when the goal is unreachable.

    Returns
    -------
    PlanResult

    Raises
    ------
    QueryError
      Bad start or goal (outside, occupied, not finite).
    InputError
      Bad options.
    """
    mode = PruningMode.parse(pruning, "pruning")
    if mode.value not in (*PRUNING_MODES, PruningMode.TAUT.value):
        raise InputError(f"`pruning` must be one of {', '.join((*PRUNING_MODES, 'taut'))}, got {pruning!r}")
    spacing = defaults.SPACING_CELLS * grid.resolution if spacing is None else positive(spacing, "spacing")
    radius = non_negative(radius, "radius")
    if checker is None:
        checker = GridSegmentChecker(grid)
    k = bisection_factor_value(bisection_factor)
    algorithm = resolve_algorithm(algorithm, connectivity, bool(corner_cutting))
    options = dict(
        connectivity=connectivity, heuristic=heuristic, corner_cutting=bool(corner_cutting),
        algorithm=algorithm, bisection_factor=k, pruning=mode.value, smoothing=bool(smoothing), spacing=spacing,
    )
    if radius > 0.0:
        options["radius"] = radius
    if shortest:
        options["shortest"] = True
    res = astar(grid, start, goal, connectivity=connectivity, heuristic=heuristic,
                corner_cutting=corner_cutting, cells=cells, algorithm=algorithm)
    if cells:
        s_pt, g_pt = grid.cell_to_world(np.asarray(start)), grid.cell_to_world(np.asarray(goal))
    else:
        s_pt, g_pt = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    if not res.found:
        return no_path_result(grid, s_pt, g_pt, options, res.time_s, res.expansions)
    stages: dict[str, Stage] = {}

    path = _fix_endpoints(grid, res, checker)
    measure: dict[str, Any] = dict(clearance=clearance_checker, radius=radius)
    stages["astar"] = _stage("astar", path, res.time_s, checker,
                             {"algorithm": algorithm, "expansions": res.expansions, "cost": res.cost}, spacing,
                             **measure)
    # an optimal search path on the checker's own grid lets the compiled pruning reject exactly
    optimal = (isinstance(checker, GridSegmentChecker) and checker.grid is grid
               and (connectivity == 4 or heuristic in ("euclidean", "octile")))
    imp = improve_path(path, checker, bisection_factor=k, pruning=mode, max_rounds=max_rounds,
                       smoothing=bool(smoothing), spacing=spacing, grid_optimal=optimal)
    improved_name, smoothed_name = StageName.IMPROVED.value, StageName.SMOOTHED.value
    stages[improved_name] = _stage(improved_name, imp.stages[improved_name], imp.times[improved_name], checker,
                                   {"rounds": imp.rounds, "checks": imp.checks}, spacing,
                             clearance=clearance_checker, radius=radius)
    sm = imp.smoothing
    if sm is not None:
        stages[smoothed_name] = _stage(smoothed_name, sm.points, imp.times[smoothed_name], checker,
                                       {"fallback": sm.fallback, "repairs": sm.repairs,
                                        "sharp_corners": sm.sharp_corners, "message": sm.message},
                                       spacing, curve=not sm.fallback,
                                       clearance=clearance_checker, radius=radius,
                                       free=_smoothed_verdict(checker, sm))
    a, i = stages["astar"].metrics, stages["improved"].metrics
    red = {
        "length_pct": reduction_pct(a["length"], i["length"]),
        "inflection_points_pct": reduction_pct(a["inflection_points"], i["inflection_points"]),
    }
    if "smoothed" in stages:
        red["smoothed_length_pct"] = reduction_pct(a["length"], stages["smoothed"].metrics["length"])
    if shortest:
        stages[StageName.SHORTEST.value] = _shortest_stage(grid, s_pt, g_pt, checker, spacing, measure)
    return PlanResult(True, s_pt, g_pt, stages, red, grid.name, options)


def _shortest_stage(grid: OccupancyGrid, start: NDArray[np.float64], goal: NDArray[np.float64],
                    checker: SegmentChecker, spacing: float, measure: dict[str, Any]) -> Stage:
    """The ``"shortest"`` stage of :func:`plan`: the exact optimum on ``grid`` (reachable goals only)."""
    from .shortest import shortest_path

    r = shortest_path(grid, start, goal)
    if not r.found:  # pragma: no cover - plan's A* found a path on the same grid
        raise RuntimeError("shortest_path found no path although A* did on the same grid")
    return _stage(StageName.SHORTEST.value, r.path, r.time_s, checker,
                  {"expansions": int(r.expansions), "checks": int(r.checks)}, spacing, **measure)


def no_path_result(grid: OccupancyGrid, start: ArrayLike, goal: ArrayLike, options: Mapping[str, Any],
                   time_s: float = 0.0, expansions: int = 0) -> PlanResult:
    """The :class:`PlanResult` of a query without a path: one ``"astar"`` stage of None metrics."""
    options = dict(options)
    options["algorithm"] = resolve_algorithm(options.get("algorithm"), options.get("connectivity", defaults.CONNECTIVITY),
                                             bool(options.get("corner_cutting", False)))
    none = {key: None for key in ("length", "inflection_points", "turning_angle", "smoothness",
                                  "max_curvature", "min_clearance")}
    stage = Stage("astar", np.zeros((0, 2)), float(time_s), none,
                  {"algorithm": options.get("algorithm"), "expansions": int(expansions), "cost": None, "points": 0,
                   "collision_free": None})
    return PlanResult(False, np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64),
                      {"astar": stage}, {}, grid.name, options)


def _fix_endpoints(grid: OccupancyGrid, res: SearchResult, checker: SegmentChecker) -> NDArray[np.float64]:
    """
    The A* path runs from the start *point* to the next cell centre. With
    corner cutting (or a stricter checker) that first segment can clip an
    obstacle when the start is off its cell centre; then route it through the
    start cell's centre (a segment inside one free cell is free). Same at the goal.
    """
    path = res.path
    if len(res.cells) < 2:
        return path
    centres = grid.cell_to_world(res.cells[[0, -1]])
    head = [path[0]]
    if not np.array_equal(path[0], centres[0]) and not checker(path[0], path[1]):
        head.append(centres[0])
    tail = [path[-1]]
    if not np.array_equal(path[-1], centres[1]) and not checker(path[-2], path[-1]):
        tail.insert(0, centres[1])
    if len(head) == 1 and len(tail) == 1:
        return path
    log.info("plan: routed the A* path through the start/goal cell centre (corner cutting)")
    return np.vstack([np.array(head), path[1:-1], np.array(tail)])


def plan_cells(grid: OccupancyGrid, start_cell: ArrayLike, goal_cell: ArrayLike, **kwargs: Any) -> PlanResult:
    """:func:`plan` between the centres of two (col, row) cells (Moving AI scenarios)."""
    return plan(grid, start_cell, goal_cell, cells=True, **kwargs)
