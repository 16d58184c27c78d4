"""
log.py
------

Merging the records of one problem into one OMPL experiment and writing it
with OMPL's own writer (``Benchmark.saveResultsToFile``), and building the
SQLite database of ``ompl_benchmark_statistics`` (Planner Arena loads it)
from those logs.

The records are merged into a fresh ``Benchmark`` whose recorded experiment
data (a reference in OMPL 2.0.1, checked at run time) receives the planners
and runs; ``readBenchmarkLog`` / ``computeViews`` (the code behind the
``ompl_benchmark_statistics`` script) build ``benchmark.db``.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path

from .inputs import BenchmarkError
from .records import Problem, RunRecord, WorkUnit

__all__ = ["write_log", "write_database"]


def _experiment_parameters(problem: Problem, unit: WorkUnit) -> list[tuple[str, str, str]]:
    params = [
        ("map", "VARCHAR(512)", Path(problem.map_path).name),
        ("start_x", "REAL", repr(problem.start[0])),
        ("start_y", "REAL", repr(problem.start[1])),
        ("goal_x", "REAL", repr(problem.goal[0])),
        ("goal_y", "REAL", repr(problem.goal[1])),
        ("robot_radius", "REAL", repr(unit.radius)),
        ("motion_validator", "VARCHAR(16)", unit.motion_validator),
        ("collision", "VARCHAR(16)", unit.collision),
    ]
    if problem.index is not None:
        params.append(("scenario_problem", "INTEGER", str(problem.index)))
    if problem.optimal_length is not None:
        params.append(("optimal_length", "REAL", repr(problem.optimal_length)))
    return params


def _merged_setup_info(records: Sequence[RunRecord]) -> str:
    """The first unit's setup text, with the specs section of every planner (one unit each)."""
    marker = "Properties of benchmarked planners:\n"
    head, sep, _ = records[0].experiment["setupInfo"].partition(marker)
    if not sep:
        return records[0].experiment["setupInfo"]
    sections, seen = [], set()
    for r in records:
        if r.planner_name in seen:
            continue
        seen.add(r.planner_name)
        sections.append(r.experiment["setupInfo"].partition(marker)[2])
    return head + marker + "".join(sections)


def _crashed(r: RunRecord) -> bool:
    return "crashed" in r.experiment


def write_log(records: Sequence[RunRecord], path: str | Path) -> Path:
    """
    Write the records of one problem as one OMPL benchmark log (OMPL's writer).

    A fresh ``ompl.tools.Benchmark`` gets the problem's experiment parameters;
    its recorded experiment data (a reference into the Benchmark in OMPL
    2.0.1) receives the merged planners and runs; ``saveResultsToFile`` writes
    the log. Planners keep the order of their first record.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import tools as ot

    if not records:
        raise BenchmarkError("no records to write")
    # crashed units (their worker died) carry no OMPL experiment data: describe the
    # experiment by the runs that did run
    ran = [r for r in records if not _crashed(r)] or list(records)
    first = ran[0]
    problem = first.unit.problem
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 1.0)
    ss = og.SimpleSetup(space)
    bench = ot.Benchmark(ss, problem.name)
    for name, typ, value in _experiment_parameters(problem, first.unit):
        bench.addExperimentParameter(name, typ, value)
    data = bench.getRecordedExperimentData()
    exp = first.experiment
    data.name = problem.name
    data.host = exp["host"]
    data.cpuInfo = exp["cpuInfo"]
    data.setupInfo = _merged_setup_info(ran)
    data.seed = exp["seed"]
    data.startTime = datetime.fromisoformat(min(r.experiment["startTime"] for r in records))
    data.totalDuration = float(sum(r.experiment["totalDuration"] for r in records))
    data.maxMem = exp["maxMem"]
    data.maxTime = exp["maxTime"]
    by_planner: dict[str, list[RunRecord]] = {}
    for r in records:
        by_planner.setdefault(r.planner_name, []).append(r)
    data.runCount = max(len(v) for v in by_planner.values())
    planners = []
    for name, recs in by_planner.items():
        recs = sorted(recs, key=lambda r: r.unit.run)
        pe = ot.PlannerExperiment()
        pe.name = name
        common = ot.RunProperties()
        for k, v in next((r for r in recs if not _crashed(r)), recs[0]).common.items():
            common[k] = v
        pe.common = common
        runs = []
        for r in recs:
            rp = ot.RunProperties()
            for k, v in r.properties.items():
                rp[k] = v
            runs.append(rp)
        pe.runs = runs
        with_progress = [r for r in recs if r.progress]
        pe.progressPropertyNames = (with_progress or recs)[0].progress_names
        if with_progress:
            progress = [r.progress for r in recs]
            if not progress[0]:  # OMPL's writer takes the names from the first run's first sample
                progress[0] = [{k: "" for k in with_progress[0].progress[0]}]
            pe.runsProgressData = progress
        planners.append(pe)
    data.planners = planners
    # the data is a reference: make sure our properties really are in what OMPL saves
    check = bench.getRecordedExperimentData()
    for pe, recs in zip(check.planners, by_planner.values(), strict=True):
        for rp, r in zip(pe.runs, sorted(recs, key=lambda r: r.unit.run), strict=True):
            missing = [k for k in r.properties if k not in rp]
            if missing:
                raise RuntimeError(f"OMPL dropped run properties {missing[:3]} before saving")
    path = Path(path)
    if not bench.saveResultsToFile(str(path)):
        raise BenchmarkError(f"could not write the OMPL log {str(path)!r}")
    return path


def write_database(logs: Sequence[str | Path], database: str | Path) -> Path:
    """
    Build the SQLite database from OMPL logs, as ``ompl_benchmark_statistics
    LOG... -d DATABASE`` does (overwrites an existing file).
    """
    from ompl.tools import computeViews, readBenchmarkLog

    database = Path(database)
    if database.exists():
        database.unlink()
    with contextlib.redirect_stdout(io.StringIO()):  # it prints "Processing ..." lines
        readBenchmarkLog(str(database), [str(p) for p in logs], False)
        computeViews(str(database), False)
    return database
