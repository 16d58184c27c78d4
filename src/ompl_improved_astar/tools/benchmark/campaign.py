"""
campaign.py
-----------

:func:`run_campaign`: check every input, expand the campaign into work units,
run them on an engine (this process, a local Dask cluster, a Dask scheduler
anywhere), journal every finished run the moment it arrives, then write the
OMPL logs, ``benchmark.db``, ``summary.md``, ``paths.json`` and the figures
from the journal. :func:`rebuild` writes those outputs again from a journal
without running anything.

Interrupting (SIGINT / SIGTERM): no new unit starts, the units running
finish and are journaled, the outputs are written for everything finished,
and :class:`CampaignInterrupted` is raised (the CLI exits 130 / 143). A
second signal abandons the running units. ``resume=True`` then runs only the
units missing from the journal.
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ...errors import QueryError
from .engine import StopFlag, dask_client, quiet_ompl, run_dask, run_serial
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
from .journal import (
    JOURNAL_NAME,
    FolderLock,
    Journal,
    campaign_header,
    read_journal,
    record_from_json,
    unit_key,
)
from .log import write_database, write_log
from .problems import file_stem, make_units, parse_map_spec
from .records import CampaignResult, Problem, RunRecord, WorkUnit
from .summary import save_paths, summarize, summary_markdown
from .world import world

log = logging.getLogger(__name__)

__all__ = ["run_campaign", "rebuild", "CampaignInterrupted"]


class CampaignInterrupted(Exception):
    """
    A campaign stopped by SIGINT / SIGTERM after writing its outputs for the
    runs that finished; ``result`` is the :class:`CampaignResult`, ``signum``
    the signal.
    """

    def __init__(self, result: CampaignResult, signum: int):
        self.result = result
        self.signum = int(signum)
        name = signal.Signals(self.signum).name
        super().__init__(
            f"interrupted by {name}: {result.done} of {result.total} runs done "
            f"(journal {result.out / JOURNAL_NAME}); run again with resume=True to finish"
        )


def _check_names(problems: Sequence[Problem]) -> None:
    """Refuse problems whose names (or file names: the OMPL log, the figures) collide."""
    seen: dict[str, str] = {}
    stems: dict[str, str] = {}
    for p in problems:
        if p.name in seen:
            raise BenchmarkError(f"problem {p.name!r} is given twice")
        seen[p.name] = p.name
        stem = file_stem(p.name)
        other = stems.get(stem.lower())
        if other is not None:
            raise BenchmarkError(
                f"problems {other!r} and {p.name!r} would write the same files "
                f"({stem}.log, {stem}_*.png): rename a map file or give only one of them"
            )
        stems[stem.lower()] = p.name


def _check_queries(problems: Sequence[Problem], radius: float, collision: str) -> None:
    for p in problems:
        w = world(p.map_path, radius, collision)
        for what, q in (("start", p.start), ("goal", p.goal)):
            if radius > 0:
                w.grid.check_point(q, f"{p.name}: {what} (grid inflated by radius {radius:g} m)")
            if not w.point_free(*q):
                raise QueryError(
                    f"{p.name}: {what} ({q[0]:g}, {q[1]:g}) is in collision ({collision} check)"
                )


def write_outputs(
    problems: Sequence[Problem],
    units: Sequence[WorkUnit],
    records: Sequence[RunRecord],
    out: Path,
    plots: bool,
    *,
    done: int | None = None,
) -> CampaignResult:
    """The OMPL logs, ``benchmark.db``, ``summary.md``, ``paths.json`` and figures of ``records``."""
    order = {unit_key(u): k for k, u in enumerate(units)}
    records = sorted(records, key=lambda r: order.get(unit_key(r.unit), len(order)))
    logs = []
    for p in problems:
        recs = [r for r in records if r.unit.problem.name == p.name]
        if recs:
            logs.append(write_log(recs, out / f"{file_stem(p.name)}.log"))
    database = write_database(logs, out / "benchmark.db")
    rows = summarize(records)
    summary_path = out / "summary.md"
    summary_path.write_text(summary_markdown(rows))
    save_paths(records, out / "paths.json")
    figures = []
    if plots and logs:
        from .plots import plot_campaign

        figures = plot_campaign(database, records, out)
    crashed = sum(r.properties.get("worker deaths INTEGER") is not None for r in records)
    return CampaignResult(
        out,
        database,
        logs,
        figures,
        list(records),
        rows,
        summary_path,
        done=len(records) if done is None else done,
        total=len(units),
        crashed=crashed,
    )


def _progress_bar(total: int, initial: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        desc="benchmark",
        unit="run",
        file=sys.stderr,
        dynamic_ncols=True,
    )


def run_campaign(
    maps: Sequence[str],
    planners: str | Sequence[str] = ("ImprovedAStar", "AStar", "RRTstar", "PRM"),
    runs: int = 10,
    time: float = 1.0,
    out: str | Path = "benchmark",
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    client: Any = None,
    resume: bool = False,
    seed: int | None = None,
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
      Output folder: the journal (``journal.jsonl``), one OMPL log per
      problem (``<problem>.log``), ``benchmark.db``, ``summary.md``,
      ``paths.json`` and PNG figures. Locked while the campaign runs.
    jobs : int
      Worker processes (>= 1). 1 runs every unit in this process (no Dask);
      N > 1 starts a Dask ``LocalCluster`` of N single-threaded workers.
    scheduler : str, optional
      Address of a running Dask scheduler (``tcp://host:8786``): the units
      run on its workers (``jobs`` is then ignored).
    client : dask.distributed.Client, optional
      Run on this client's cluster (overrides ``scheduler`` and ``jobs``).
    resume : bool
      Continue the campaign journaled in ``out``: only units missing from
      the journal run. The journal must be of the same campaign (planners,
      runs, budget, options, problems); otherwise BenchmarkError names the
      difference.
    seed : int, optional
      Run every unit in a fresh process whose OMPL random seed is
      ``seed + i`` (unit ``i`` in campaign order: problem, run, planner), so
      that any run can be repeated alone (same unit, same seed; see
      docs/benchmark.md). Costs a process start per unit. Without it, each
      worker process is seeded once by OMPL and its runs draw from one
      stream; the ``seed`` column records each run's process seed either way.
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
      Show a tqdm progress bar on stderr (runs done / total, workers,
      crashed units).

    Returns
    -------
    CampaignResult

    Raises
    ------
    BenchmarkError
      Bad planners, budget, jobs, options, output folder (or one in use by
      another campaign), colliding problem names, a journal of another
      campaign (before any run).
    MapFileNotFoundError, MapFormatError, QueryError
      Bad maps or queries (before any run).
    MissingDependencyError
      ``jobs > 1`` or ``scheduler`` without dask.distributed installed.
    CampaignInterrupted
      SIGINT / SIGTERM arrived; the outputs of the finished runs are written.
    """
    names = check_planners(planners)
    runs, time_limit = check_budget(runs, time)
    jobs = check_jobs(jobs)
    check_choice(motion_validator, "motion_validator", MOTION_VALIDATORS)
    check_choice(collision, "collision", COLLISION_BACKENDS)
    radius = check_radius(radius)
    if seed is not None:
        seed = _check_seed(seed)
    if isinstance(maps, (str, os.PathLike)):
        maps = [maps]
    if not maps:
        raise BenchmarkError("no maps given")
    problems: list[Problem] = []
    for spec in maps:
        problems.extend(parse_map_spec(str(spec), start, goal, radius=radius, collision=collision))
    _check_names(problems)
    _check_queries(problems, radius, collision)
    out = check_out(out)
    options = dict(
        memory_limit=float(memory_limit),
        motion_validator=motion_validator,
        simplify=bool(simplify),
        radius=radius,
        collision=collision,
    )
    units = make_units(problems, names, runs, time_limit, **options)
    header = campaign_header(problems, names, runs, {"time": time_limit, **options, "seed": seed})
    with FolderLock(out):
        path = out / JOURNAL_NAME
        if not resume and path.exists():
            _refuse_unfinished(path)
        journal = Journal(path, header, resume=resume)
        # from here to the last output file a signal only sets `stop` (see engine.py)
        with StopFlag() as stop:
            closing = None
            try:
                todo = [i for i, u in enumerate(units) if unit_key(u) not in journal.done]
                log.info(
                    "benchmark: %d problems x %d planners x %d runs (%d to run)",
                    len(problems),
                    len(names),
                    runs,
                    len(todo),
                )
                closing = _run(
                    units,
                    todo,
                    journal,
                    stop,
                    stop_progress=progress,
                    jobs=jobs,
                    scheduler=scheduler,
                    client=client,
                    seed=seed,
                )
            finally:
                journal.close()
                stop.on_signal = _on_signal_while_writing
            try:
                records = [record_from_json(d) for d in journal.done.values()]
                result = write_outputs(problems, units, records, out, plots)
            finally:
                if closing is not None:  # the local cluster shut down meanwhile
                    closing.join()
    if stop:
        raise CampaignInterrupted(result, stop.signum or signal.SIGINT)
    return result


def _refuse_unfinished(path: Path) -> None:
    """Without resume, an unfinished journal is not silently thrown away."""
    try:
        old, entries, _ = read_journal(path)
    except BenchmarkError:
        return  # not ours / unreadable: it is replaced
    total = len(old.get("problems", [])) * len(old.get("planners", [])) * int(old.get("runs", 0))
    if 0 < len(entries) < total:
        raise BenchmarkError(
            f"{str(path)!r} holds an unfinished campaign ({len(entries)} of {total} runs); "
            "pass --resume (resume=True) to finish it, or remove the journal or choose another "
            "--out to start over"
        )


def _check_seed(seed: Any) -> int:
    from ... import _checks

    try:
        return _checks.integer(seed, "seed", 1, 2**32 - 1)
    except BenchmarkError:
        raise
    except ValueError as exc:
        raise BenchmarkError(str(exc)) from None


def _on_signal_while_writing(signum: int) -> None:
    try:
        sys.stderr.write(
            f"\n{signal.Signals(signum).name}: writing the outputs of the finished runs first\n"
        )
    except (OSError, ValueError):  # pragma: no cover
        pass


def _run(
    units, todo, journal, stop: StopFlag, *, stop_progress: bool, jobs: int, scheduler, client, seed
) -> None:
    """Run the units ``todo`` on the chosen engine, journaling each, until done or ``stop``."""
    quiet_ompl()
    bar = _progress_bar(len(units), len(units) - len(todo), stop_progress)
    failures = {"crashed": 0, "workers": 1}

    def status() -> None:
        if bar is not None:
            bar.set_postfix_str(
                f"workers={failures['workers']} crashed={failures['crashed']}", refresh=True
            )

    def on_done(i: int, record: dict) -> None:
        journal.append(unit_key(units[i]), record)
        if record["properties"].get("worker deaths INTEGER") is not None:
            failures["crashed"] += 1
            status()
        if bar is not None:
            bar.update(1)

    def on_status(workers: int, crashed: int) -> None:
        failures["workers"] = workers
        status()

    serial = client is None and scheduler is None and jobs <= 1

    def on_signal(signum: int) -> None:
        name = signal.Signals(signum).name
        if not stop.hard:
            msg = (
                f"\n{name}: no new runs start; waiting for the running one(s) (again to abandon)\n"
            )
        elif serial:
            # the running unit is inside OMPL (C++) in this very thread: it cannot be unwound
            # safely, so leave now; every finished run is already on disk in the journal
            msg = (
                f"\n{name} again: abandoned the running unit; {len(journal.done)} runs are in "
                f"{journal.path} (finish with --resume, or write the outputs with --rebuild)\n"
            )
            try:
                sys.stderr.write(msg)
                sys.stderr.flush()
            finally:
                os._exit(128 + signum)
        else:
            msg = f"\n{name} again: abandoning the running units\n"
        try:
            sys.stderr.write(msg)
        except (OSError, ValueError):  # pragma: no cover
            pass

    own_client = own_cluster = None
    stop.on_signal = on_signal
    try:
        if serial:
            run_serial(units, todo, on_done, stop, bar, seed)
        else:
            if client is None:
                own_client, own_cluster = dask_client(scheduler, jobs)
                client = own_client
            from .engine import _worker_count

            failures["workers"] = _worker_count(client)
            status()
            run_dask(units, todo, on_done, stop, bar, client, on_status, seed)
    finally:
        if bar is not None:
            bar.close()
        closing = None
        if own_client is not None:
            closing = threading.Thread(
                target=_shut_down, args=(own_client, own_cluster), name="close-cluster"
            )
            closing.start()
    return closing


def _shut_down(client, cluster) -> None:
    try:
        client.close()
    finally:
        if cluster is not None:
            cluster.close()


def rebuild(out: str | Path, plots: bool = True) -> CampaignResult:
    """
    Write a campaign's OMPL logs, ``benchmark.db``, ``summary.md``,
    ``paths.json`` and figures again from its journal, running nothing.

    Raises
    ------
    BenchmarkError
      No journal in ``out``, or the folder is in use by a running campaign.
    """
    out = Path(out)
    if not (out / JOURNAL_NAME).is_file():
        raise BenchmarkError(f"no campaign journal {str(out / JOURNAL_NAME)!r} to rebuild from")
    with FolderLock(out):
        header, entries, _ = read_journal(out / JOURNAL_NAME)
        records = [record_from_json(d) for d in entries.values()]
        problems = [
            Problem(**{**p, "start": tuple(p["start"]), "goal": tuple(p["goal"])})
            for p in header["problems"]
        ]
        options = {
            k: header[k]
            for k in ("memory_limit", "motion_validator", "simplify", "radius", "collision")
        }
        units = make_units(problems, header["planners"], header["runs"], header["time"], **options)
        return write_outputs(problems, units, records, out, plots)
