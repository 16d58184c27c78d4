"""
campaign.py
-----------

:func:`run_campaign`: check every input, expand the campaign into work units,
run them (in-process or in a pool of worker processes), then write the OMPL
logs, ``benchmark.db``, ``summary.md``, ``paths.json`` and the figures.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from ...errors import QueryError
from . import run as _run
from .inputs import (
    COLLISION_BACKENDS,
    MOTION_VALIDATORS,
    BenchmarkError,
    check_budget,
    check_choice,
    check_jobs,
    check_out,
    check_planners,
    check_radius,
)
from .log import write_database, write_log
from .problems import file_stem, make_units, parse_map_spec
from .records import CampaignResult, Problem, RunRecord, WorkUnit
from .summary import save_paths, summarize, summary_markdown
from .world import world

log = logging.getLogger(__name__)

__all__ = ["run_campaign"]


def _run_all(units: Sequence[WorkUnit], jobs: int, progress) -> list[RunRecord]:
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=len(units), desc="benchmark", unit="run", file=sys.stderr, dynamic_ncols=True
        )
    records: list[RunRecord | None] = [None] * len(units)
    try:
        if jobs <= 1:
            for i, u in enumerate(units):
                if bar is not None:
                    bar.set_postfix_str(f"{u.problem.name} {u.planner}", refresh=False)
                records[i] = _run.run_unit(u)
                if bar is not None:
                    bar.update(1)
        else:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor, as_completed

            ctx = mp.get_context("spawn")
            level = logging.getLogger().getEffectiveLevel()
            with ProcessPoolExecutor(
                max_workers=jobs, mp_context=ctx, initializer=_init_worker, initargs=(level,)
            ) as pool:
                futures = {pool.submit(_run.run_unit, u): i for i, u in enumerate(units)}
                for fut in as_completed(futures):
                    records[futures[fut]] = fut.result()
                    if bar is not None:
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return [r for r in records if r is not None]


def _init_worker(level: int = logging.WARNING) -> None:
    """
    Worker process set-up: the parent's log level, quiet OMPL, and no
    nanobind leak report at exit (results travel back through the pool).
    """
    import atexit

    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    _quiet_ompl()

    def _mute_stderr() -> None:
        try:
            sys.stderr.flush()
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 2)
        except OSError:  # pragma: no cover
            pass

    atexit.register(_mute_stderr)


def _quiet_ompl() -> None:
    """OMPL logs each run at INFO; keep warnings only unless our logging is at DEBUG."""
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_DEBUG if log.isEnabledFor(logging.DEBUG) else ou.LOG_WARN)


def run_campaign(
    maps: Sequence[str],
    planners: str | Sequence[str] = ("ImprovedAStar", "AStar", "RRTstar", "PRM"),
    runs: int = 10,
    time: float = 1.0,
    out: str | Path = "benchmark",
    *,
    jobs: int = 1,
    motion_validator: str = "exact",
    collision: str = "grid",
    simplify: bool = True,
    radius: float = 0.0,
    start=None,
    goal=None,
    memory_limit: float = 4096.0,
    plots: bool = True,
    progress: bool = True,
) -> CampaignResult:
    """
    Benchmark planners on maps with ``ompl.tools.Benchmark``.

    Parameters
    ----------
    maps : sequence of str
      Map specs (see :func:`parse_map_spec`): files, bundled names,
      ``FILE.scen:0,10``.
    planners : str or sequence of str
      Planner names (comma-separated string allowed); see
      :func:`available_planners`.
    runs : int
      Runs per planner and problem, >= 1.
    time : float, seconds
      Time budget per run, > 0.
    out : path
      Output folder: one OMPL log per problem (``<problem>.log``),
      ``benchmark.db``, ``summary.md``, ``paths.json`` and PNG figures.
    jobs : int
      Parallel worker processes (>= 1); work units are independent.
    motion_validator : {"exact", "discrete"}
      Motion checks for sampling planners (see :class:`WorkUnit`).
    collision : {"grid", "fcl"}
      Collision backend of the world (see :class:`WorkUnit`).
    simplify : bool
      Run OMPL's and our simplifiers on every solution.
    radius : float, metres
      Robot radius (a disc; see ``collision``).
    start, goal : (2,) float, metres, or None
      Query for maps given without a scenario selection.
    memory_limit : float, MB
    plots : bool
      Write the figures (matplotlib).
    progress : bool
      Show a tqdm progress bar on stderr.

    Returns
    -------
    CampaignResult

    Raises
    ------
    BenchmarkError
      Bad planners, budget, jobs, options or output folder (before any run).
    MapFileNotFoundError, MapFormatError, QueryError
      Bad maps or queries (before any run).
    """
    names = check_planners(planners)
    runs, time_limit = check_budget(runs, time)
    jobs = check_jobs(jobs)
    check_choice(motion_validator, "motion_validator", MOTION_VALIDATORS)
    check_choice(collision, "collision", COLLISION_BACKENDS)
    radius = check_radius(radius)
    if isinstance(maps, (str, os.PathLike)):
        maps = [maps]
    if not maps:
        raise BenchmarkError("no maps given")
    problems: list[Problem] = []
    for spec in maps:
        problems.extend(parse_map_spec(str(spec), start, goal, radius=radius, collision=collision))
    seen = set()
    for p in problems:
        if p.name in seen:
            raise BenchmarkError(f"problem {p.name!r} is given twice")
        seen.add(p.name)
    for p in problems:
        w = world(p.map_path, radius, collision)
        for what, q in (("start", p.start), ("goal", p.goal)):
            if radius > 0:
                w.grid.check_point(q, f"{p.name}: {what} (grid inflated by radius {radius:g} m)")
            if not w.point_free(*q):
                raise QueryError(
                    f"{p.name}: {what} ({q[0]:g}, {q[1]:g}) is in collision ({collision} check)"
                )
    out = check_out(out)
    units = make_units(
        problems,
        names,
        runs,
        time_limit,
        memory_limit=float(memory_limit),
        motion_validator=motion_validator,
        simplify=bool(simplify),
        radius=radius,
        collision=collision,
    )
    log.info("benchmark: %d problems x %d planners x %d runs", len(problems), len(names), runs)
    _quiet_ompl()
    records = _run_all(units, int(jobs), progress)
    logs = []
    for p in problems:
        recs = [r for r in records if r.unit.problem.name == p.name]
        logs.append(write_log(recs, out / f"{file_stem(p.name)}.log"))
    database = write_database(logs, out / "benchmark.db")
    rows = summarize(records)
    summary_path = out / "summary.md"
    summary_path.write_text(summary_markdown(rows))
    save_paths(records, out / "paths.json")
    figures = []
    if plots:
        from .plots import plot_campaign

        figures = plot_campaign(database, records, out)
    return CampaignResult(out, database, logs, figures, records, rows, summary_path)
