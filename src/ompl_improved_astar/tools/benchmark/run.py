"""
run.py
------

Running one :class:`WorkUnit`: a one-run ``ompl.tools.Benchmark`` of one
planner on one problem, returning a :class:`RunRecord` of plain data.

Why not the post-run callback for our properties: in OMPL 2.0.1 the
properties a Python post-run event writes are lost (the event gets a copy),
and when the callback runs the solution has already been simplified in place.
So the one-run Benchmark runs with ``Request.simplify = False``; the post-run
event records the raw solution, runs OMPL's simplifier on a copy exactly as
``Benchmark.cpp`` does (``simplifyMax`` of the setup's path simplifier, same
column names) and our PathSimplifier, and appends everything to a Python list
that is merged into the run afterwards.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ...metrics import inflection_points, path_metrics
from ...typed import SpaceKind
from .inputs import OUR_PLANNERS
from .records import METRIC_COLUMNS, RunRecord, WorkUnit
from .setup import CheckCounts, install_checkers
from .world import BenchmarkWorld, world

__all__ = ["run_unit"]


def _exact_valid(points: np.ndarray, checker: Any) -> bool:
    if len(points) == 0:
        return False
    if not checker.point_free(points[0]):
        return False
    if len(points) == 1:
        return True
    return bool(np.all(checker.many(points[:-1], points[1:])))


def _min_clearance(w: BenchmarkWorld, points: np.ndarray) -> float:
    """
    Exact distance (metres) from a path's centre line to the nearest raw
    obstacle, outside the map included (as in the validity checks).
    """
    return w.clearance.min_clearance(points, border=True)


def _metric_props(prefix: str, points: np.ndarray, w: BenchmarkWorld, curve: bool = False) -> dict:
    """Our metrics of one path as run properties named ``"<prefix> <metric> <TYPE>"``."""
    out = {}
    m = path_metrics(points, None, curve=curve)
    m["min_clearance"] = _min_clearance(w, points) - w.radius
    for key, (suffix, typ) in METRIC_COLUMNS.items():
        v = m.get(key)
        if v is None:
            continue
        out[f"{prefix} {suffix} {typ}"] = str(int(v)) if typ == "INTEGER" else repr(float(v))
    out[f"{prefix} turns INTEGER"] = str(inflection_points(points, curve=True))
    out[f"{prefix} exact valid BOOLEAN"] = str(int(_exact_valid(points, w.exact)))
    return out


def _make_planner(name: str, si: Any, w: BenchmarkWorld) -> Any:
    if name in OUR_PLANNERS:
        from ...geometric import planners as _planners

        planner = getattr(_planners, name)(si, grid=w.raw, world=w.fcl)
        planner.setRobotRadius(w.radius)
        return planner
    from ompl import geometric as og

    return getattr(og, name)(si)


def _planner_counters(planner: Any) -> dict:
    """A* expansions and internal segment checks our planners report after a run (if any)."""
    m = getattr(planner, "last_run_metrics", None)
    if not isinstance(m, dict):
        return {}
    return {k: int(m[k]) for k in ("expansions", "collision_checks") if m.get(k) is not None}


def run_unit(unit: WorkUnit) -> RunRecord:
    """
    Execute one work unit: a one-run ``ompl.tools.Benchmark`` of one planner.

    Returns plain data (picklable), see :class:`RunRecord`.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import tools as ot
    from ompl import util as ou

    from ...base.spaces import array_to_state

    w = world(unit.problem.map_path, unit.radius, unit.collision)
    grid = w.grid
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    (xmin, ymin), (xmax, ymax) = grid.bounds
    bounds.setLow(0, float(xmin))
    bounds.setLow(1, float(ymin))
    bounds.setHigh(0, float(xmax))
    bounds.setHigh(1, float(ymax))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    counts = install_checkers(ss, si, w, unit.motion_validator == "exact")
    start = array_to_state(si, unit.problem.start)
    goal = array_to_state(si, unit.problem.goal)
    ss.setStartAndGoalStates(start, goal)
    planner = _make_planner(unit.planner, si, w)
    bench = ot.Benchmark(ss, unit.problem.name)
    bench.addPlanner(planner)
    collected: list[dict] = []
    errors: list[BaseException] = []

    def post_run(p: Any, run: Any) -> None:
        try:
            collected.append(_post_run(ss, si, p, w, unit, counts))
        except BaseException as exc:  # re-raised after benchmark(): never into C++
            errors.append(exc)

    def pre_run(p: Any) -> None:  # Benchmark's setup sampled states: count from here
        counts.reset()

    bench.setPreRunEvent(pre_run)
    bench.setPostRunEvent(post_run)
    req = ot.Request(unit.time_limit, unit.memory_limit, 1, 0.05, False, False, False)
    bench.benchmark(req)
    if errors:
        raise errors[0]
    data = bench.getRecordedExperimentData()
    pe = data.planners[0]
    props = dict(pe.runs[0].to_dict())
    # OMPL seeds its generators once per process: the seed this run's process started from
    props["seed INTEGER"] = str(int(ou.RNG.getSeed()))
    extra = collected[0] if collected else {"props": {}, "paths": {}}
    props.update(extra["props"])
    experiment = {
        "name": data.name,
        "host": data.host,
        "cpuInfo": data.cpuInfo,
        "setupInfo": data.setupInfo,
        "seed": int(data.seed),
        "startTime": data.startTime.isoformat(),
        "totalDuration": float(data.totalDuration),
        "maxMem": float(data.maxMem),
        "maxTime": float(data.maxTime),
    }
    progress = [dict(x) for x in pe.runsProgressData[0]] if len(pe.runsProgressData) else []
    common = dict(pe.common.to_dict())
    # OMPL fills `common` from planner.params(), which our Python planners cannot use in
    # 2.0.1: add their own registry, so the database's planner configuration shows them
    if hasattr(planner, "get_params"):
        common.update(planner.get_params())
    return RunRecord(
        unit=unit,
        planner_name=pe.name,
        common=common,
        properties=props,
        progress_names=list(pe.progressPropertyNames),
        progress=progress,
        paths=extra["paths"],
        experiment=experiment,
    )


def _post_run(
    ss: Any, si: Any, planner: Any, w: BenchmarkWorld, unit: WorkUnit, counts: CheckCounts
) -> dict:
    """The post-run event's work: metrics of the raw, OMPL-simplified and our simplified paths."""
    from ompl import geometric as og

    from ...geometric.paths import path_to_array

    props: dict[str, Any] = {}
    ours = _planner_counters(planner)
    if "expansions" in ours:
        props["astar expansions INTEGER"] = str(ours["expansions"])
    n_state, n_motion = counts.state(), counts.motion()
    props["state checks INTEGER"] = str(n_state)
    if unit.motion_validator == "exact":
        props["motion checks INTEGER"] = str(n_motion)
    props["collision checks INTEGER"] = str(n_state + n_motion + ours.get("collision_checks", 0))
    counts.reset()
    paths: dict = {}
    if not ss.haveSolutionPath():
        return {"props": props, "paths": paths}
    raw = ss.getSolutionPath()
    raw_pts = path_to_array(raw, SpaceKind.R2)
    paths["solution"] = raw_pts
    smoothed = (getattr(planner, "last_run_metrics", None) or {}).get("final_stage") == "smoothed"
    props.update(_metric_props("solution", raw_pts, w, curve=smoothed))
    if not unit.simplify:
        return {"props": props, "paths": paths}
    # OMPL's simplification, as Benchmark.cpp does it (on a copy: the raw path stays)
    simp = og.PathGeometric(raw)
    t0 = time.perf_counter()
    ss.getPathSimplifier().simplifyMax(simp)
    props["simplification time REAL"] = repr(time.perf_counter() - t0)
    props["simplified solution length REAL"] = repr(simp.length())
    props["simplified solution smoothness REAL"] = repr(simp.smoothness())
    props["simplified solution clearance REAL"] = repr(simp.clearance())
    props["simplified solution segments INTEGER"] = str(simp.getStateCount() - 1)
    props["simplified correct solution BOOLEAN"] = str(int(simp.check()))
    space = si.getStateSpace()
    factor = space.getValidSegmentCountFactor()
    space.setValidSegmentCountFactor(factor * 4)
    props["simplified correct solution strict BOOLEAN"] = str(int(simp.check()))
    space.setValidSegmentCountFactor(factor)
    simp_pts = path_to_array(simp, SpaceKind.R2)
    paths["simplified solution"] = simp_pts
    props.update(_metric_props("simplified solution", simp_pts, w))
    pts, dt, smoothed = _our_simplified(si, raw, w.exact)
    paths["ias simplified solution"] = pts
    props["ias simplification time REAL"] = repr(dt)
    props["ias simplified solution length REAL"] = repr(
        float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
    )
    props["ias simplified solution segments INTEGER"] = str(len(pts) - 1)
    props.update(_metric_props("ias simplified solution", pts, w, curve=smoothed))
    return {"props": props, "paths": paths}


def _our_simplified(si: Any, raw: Any, checker: Any) -> tuple[np.ndarray, float, bool]:
    """
    Our PathSimplifier on a copy of the raw path (``simplify`` = two-way
    pruning, then the B-spline): (points, seconds, smoothed?).
    """
    from ompl import geometric as og

    from ...geometric.path_simplifier import PathSimplifier
    from ...geometric.paths import path_to_array

    path = og.PathGeometric(raw)
    t0 = time.perf_counter()
    ps = PathSimplifier(si, checker)
    ps.simplify(path, smooth=False)
    smoothed = bool(ps.smoothBSpline(path))
    return path_to_array(path, SpaceKind.R2), time.perf_counter() - t0, smoothed
