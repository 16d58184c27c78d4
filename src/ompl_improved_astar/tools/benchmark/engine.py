"""
engine.py
---------

Where the work units run: in this process (``jobs=1``, no Dask import), or
on a Dask cluster -- a ``LocalCluster`` of ``jobs`` worker processes started
here, a running scheduler at an address, or a ``dask.distributed.Client``
given from Python. The engine hands every finished run to a callback at once
(the campaign journals it) and stops submitting when :class:`StopFlag` is
set (SIGINT / SIGTERM); units already running finish and are kept.

Faults: a worker process that dies (killed, segfault, out of memory) takes
only the unit it was running with it. The scheduler retries it on another
worker (``allowed-failures``; the ``LocalCluster`` here allows 1); if it
kills that one too, the unit is recorded as a crashed run (OMPL's status
``CRASH``). With a scheduler that allows 0 failures the engine resubmits the
unit once itself.

Why the C++ abort on Ctrl-C happened (``terminate called without an active
exception``, exit 134): Python's default SIGINT handler raises
KeyboardInterrupt inside whichever Python callback OMPL is running (our state
validity checker, say); nanobind turns it into a C++ exception that unwinds
through ``Benchmark::benchmark`` while its progress-collector ``std::thread``
is still joinable, and destroying a joinable thread calls
``std::terminate``. So during a campaign SIGINT / SIGTERM only set a flag,
which the engines check between units; nothing is raised inside OMPL.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

from ...errors import MissingDependencyError
from .records import WorkUnit

log = logging.getLogger(__name__)

__all__ = [
    "StopFlag",
    "quiet_ompl",
    "execute",
    "crash_record",
    "run_serial",
    "run_dask",
    "dask_client",
]

#: the scheduler's retries after a worker death before a unit counts as crashed
ALLOWED_FAILURES = 1
#: worker resource that admits one unit at a time (``dask worker ... --resources benchmark=1``):
#: the scheduler then places no second unit on a busy worker, so a worker's death is blamed
#: only on the unit it was running (Dask counts a death against every task assigned to it)
UNIT_RESOURCE = "benchmark"

_CLUSTER_HINT = 'pip install ".[cluster]"  (or: pip install "dask[distributed]")'


class StopFlag:
    """
    Set by SIGINT / SIGTERM while installed (``with StopFlag() as stop``):
    the engines stop submitting units. A second signal abandons the units
    still running (``stop.hard``).
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.hard = False
        self._old: dict[int, Any] = {}
        self.on_signal: Callable[[int], None] | None = None

    def __bool__(self) -> bool:
        return self.signum is not None

    def set(self, signum: int = signal.SIGINT) -> None:
        if self.signum is not None:
            self.hard = True
        else:
            self.signum = signum
        if self.on_signal is not None:
            self.on_signal(signum)

    def _handler(self, signum, frame) -> None:  # runs in the main thread, between bytecodes
        self.set(signum)

    def __enter__(self) -> StopFlag:
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc: object) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old.clear()


# ---------------------------------------------------------------------------------------
# the task (runs in a worker: this process, a LocalCluster process or a remote dask worker)

_UNIT_LOCK = threading.Lock()
_PREPARED: dict[str, bool] = {}


def quiet_ompl(level: int | None = None) -> None:
    """OMPL logs each run at INFO; keep warnings only unless our logging is at DEBUG."""
    from ompl import util as ou

    if level is None:
        level = logging.getLogger().getEffectiveLevel()
    ou.setLogLevel(ou.LOG_DEBUG if level <= logging.DEBUG else ou.LOG_WARN)


def _prepare_process(level: int, worker: bool) -> None:
    """
    Once per process: quiet OMPL; in a worker process also the campaign's log
    level and no nanobind leak report at exit (results travel back to the
    client, nothing useful is on the worker's stderr then).
    """
    if _PREPARED.get("done"):
        return
    _PREPARED["done"] = True
    quiet_ompl(level)
    if worker:
        import atexit

        if not logging.getLogger().handlers:
            logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")

        def _mute_stderr() -> None:
            try:
                sys.stderr.flush()
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, 2)
            except OSError:  # pragma: no cover
                pass

        atexit.register(_mute_stderr)


def execute(unit: WorkUnit, level: int = logging.WARNING, worker: bool = True) -> dict:
    """
    Run one unit and return its record as plain JSON data (the task a worker
    runs). One unit at a time per process, whatever the worker's thread count:
    OMPL's timings and our per-process world cache assume it.
    """
    from . import run as _run
    from .journal import record_to_json

    with _UNIT_LOCK:
        _prepare_process(level, worker)
        return record_to_json(_run.run_unit(unit))


def execute_fresh(unit: WorkUnit, seed: int, level: int = logging.WARNING) -> dict:
    """
    Run one unit in a new Python process whose OMPL random seed is ``seed``
    (set before any OMPL generator exists, so the run can be repeated alone:
    same unit, same seed). Costs a process start (~1-2 s) per unit.

    The child runs in its own session: a Ctrl-C in the terminal reaches only
    the campaign, which lets the child finish its unit.
    """
    import subprocess
    import tempfile

    from .journal import unit_to_json

    with tempfile.TemporaryDirectory(prefix="ias-unit-") as tmp:
        job = os.path.join(tmp, "unit.json")
        result = os.path.join(tmp, "record.json")
        with open(job, "w") as f:
            json.dump({"unit": unit_to_json(unit), "seed": int(seed), "level": level}, f)
        proc = subprocess.run(
            [sys.executable, "-m", __name__, job, result],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        if proc.returncode != 0 or not os.path.exists(result):
            raise RuntimeError(
                f"the process running {unit.planner} on {unit.problem.name} (run {unit.run}) "
                f"failed with exit code {proc.returncode}: {proc.stderr.strip()[-800:]}"
            )
        with open(result) as f:
            return json.load(f)


def _fresh_main(job: str, result: str) -> int:
    """Entry point of :func:`execute_fresh`'s child process."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with open(job) as f:
        spec = json.load(f)
    from ompl import util as ou

    ou.RNG.setSeed(int(spec["seed"]))  # before any generator: the run depends on it alone
    from .journal import unit_from_json

    record = execute(unit_from_json(spec["unit"]), int(spec["level"]), worker=True)
    with open(result + ".part", "w") as f:
        json.dump(record, f)
    os.replace(result + ".part", result)
    return 0


def crash_record(unit: WorkUnit, attempts: int, message: str) -> dict:
    """The record of a unit whose worker died on every attempt: OMPL status CRASH, not solved."""
    import socket
    from datetime import datetime

    from ompl import base as ob

    from .journal import record_to_json
    from .records import RunRecord

    crash = ob.PlannerStatus.CRASH
    props = {
        "status ENUM": str(int(getattr(crash, "value", crash))),
        "solved BOOLEAN": "0",
        "approximate solution BOOLEAN": "0",
        "correct solution BOOLEAN": "0",
        "worker deaths INTEGER": str(int(attempts)),
    }
    rec = RunRecord(
        unit=unit,
        planner_name=f"geometric_{unit.planner}",
        common={},
        properties=props,
        progress_names=[],
        progress=[],
        paths={},
        experiment={
            "name": unit.problem.name,
            "host": socket.gethostname(),
            "cpuInfo": "",
            "setupInfo": "",
            "seed": 0,
            "startTime": datetime.now().isoformat(),
            "totalDuration": 0.0,
            "maxMem": float(unit.memory_limit),
            "maxTime": float(unit.time_limit),
            "crashed": message,
        },
    )
    return record_to_json(rec)


# ---------------------------------------------------------------------------------------
# engines

OnDone = Callable[[int, dict], None]


def run_serial(
    units: Sequence[WorkUnit],
    todo: Sequence[int],
    on_done: OnDone,
    stop: StopFlag,
    bar,
    seed: int | None = None,
) -> None:
    """
    Run the units ``todo`` (indices) one after another in this process (with
    ``seed``: each in a fresh process seeded ``seed + index``).
    """
    level = logging.getLogger().getEffectiveLevel()
    for i in todo:
        if stop:
            return
        u = units[i]
        if bar is not None:
            bar.set_postfix_str(
                f"workers=1 crashed=0 | {u.problem.name} {u.planner}", refresh=False
            )
        if seed is None:
            on_done(i, execute(u, level, worker=False))
        else:
            on_done(i, execute_fresh(u, seed + i, level))


def dask_client(scheduler: str | None, jobs: int):
    """
    A ``dask.distributed.Client`` of the scheduler at ``scheduler``, or of a
    new ``LocalCluster`` of ``jobs`` single-threaded worker processes; returns
    ``(client, cluster or None)``.

    Raises
    ------
    MissingDependencyError
      If dask.distributed is not installed (the message names the extra).
    """
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError:
        raise MissingDependencyError(
            "--jobs > 1 and --scheduler run on Dask, which is not installed: " + _CLUSTER_HINT
        ) from None
    if scheduler is not None:
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError) as exc:
            from .inputs import BenchmarkError

            raise BenchmarkError(
                f"no Dask scheduler at {scheduler!r} ({exc}); start one with `dask scheduler` "
                f"and workers with `dask worker ADDRESS --nthreads 1 --resources {UNIT_RESOURCE}=1`"
            ) from None
    if not log.isEnabledFor(logging.DEBUG):  # the cluster's INFO chatter is not ours to show
        logging.getLogger("distributed").setLevel(logging.ERROR)
    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
        # the workers inherit an ignored SIGINT: a Ctrl-C in the terminal reaches the whole
        # process group, and only this process decides what to do about it
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            cluster = LocalCluster(
                n_workers=jobs,
                threads_per_worker=1,
                resources={UNIT_RESOURCE: 1},
                processes=True,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
        finally:
            signal.signal(signal.SIGINT, old)
        return Client(cluster), cluster


def _allowed_failures(client) -> int:
    try:
        return int(client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.allowed_failures))
    except Exception:  # noqa: BLE001 - an old or locked-down scheduler: assume dask's default
        return 3


def _workers(client) -> dict:
    try:
        return client.scheduler_info(n_workers=-1)["workers"]
    except TypeError:  # older distributed: no n_workers argument
        return client.scheduler_info()["workers"]


def _unit_resource(client) -> dict | None:
    """``{UNIT_RESOURCE: 1}`` if the workers offer that resource, else None (with a warning)."""
    workers = _workers(client)
    have = [w for w in workers.values() if w.get("resources", {}).get(UNIT_RESOURCE)]
    if have:
        if len(have) < len(workers):
            log.warning(
                "%d of %d Dask workers lack the resource %s=1 and get no units",
                len(workers) - len(have),
                len(workers),
                UNIT_RESOURCE,
            )
        return {UNIT_RESOURCE: 1}
    log.warning(
        "the Dask workers do not offer the resource %s=1 (dask worker ... --resources %s=1): "
        "a worker's death then also counts against units queued on it",
        UNIT_RESOURCE,
        UNIT_RESOURCE,
    )
    return None


def _worker_count(client) -> int:
    try:
        return len(client.scheduler_info(n_workers=-1)["workers"])
    except TypeError:  # older distributed: no n_workers argument
        return len(client.scheduler_info()["workers"])


def run_dask(
    units: Sequence[WorkUnit],
    todo: Sequence[int],
    on_done: OnDone,
    stop: StopFlag,
    bar,
    client,
    on_status: Callable[[int, int], None] | None = None,
    seed: int | None = None,
) -> None:
    """
    Run the units ``todo`` on a Dask cluster, one outstanding unit per
    worker, so a stop request waits only for the units running.
    """
    from distributed import wait
    from distributed.scheduler import KilledWorker

    level = logging.getLogger().getEffectiveLevel()
    allowed = _allowed_failures(client)
    resources = _unit_resource(client)
    tag = f"{os.getpid()}-{time.time_ns()}"
    queue = list(todo)
    queue.reverse()  # pop() from the end = campaign order
    pending: dict[Any, tuple[int, int]] = {}  # future -> (unit index, submission)
    crashes = 0
    workers = _worker_count(client)
    last_count = time.monotonic()
    threads: int | None = None
    last_threads = 0.0

    def submit(i: int, attempt: int) -> None:
        key = f"ias-unit-{tag}-{i}-{attempt}"
        if seed is None:
            fut = client.submit(execute, units[i], level, key=key, pure=False, resources=resources)
        else:
            fut = client.submit(
                execute_fresh, units[i], seed + i, level, key=key, pure=False, resources=resources
            )
        pending[fut] = (i, attempt)

    try:
        while queue or pending:
            now = time.monotonic()
            if now - last_count > 2.0:
                workers, last_count = _worker_count(client), now
                if on_status is not None:
                    on_status(workers, crashes)
            if stop.hard:
                return
            if queue and not stop and (threads is None or now - last_threads > 2.0):
                # one unit per worker process (units in a process run one at a time anyway):
                # a stop request then waits only for the units actually running
                threads, last_threads = max(1, len(client.nthreads())), now
            while queue and not stop and len(pending) < (threads or 1):
                submit(queue.pop(), 0)
            if not pending:
                return
            try:
                done, _ = wait(list(pending), timeout=0.25, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            for fut in done:
                i, attempt = pending.pop(fut)
                if fut.status == "finished":
                    on_done(i, fut.result())
                    continue
                if fut.status == "cancelled":
                    continue
                exc = fut.exception()
                if isinstance(exc, KilledWorker):
                    deaths = (attempt + 1) * (allowed + 1)
                    if deaths < 2 and not stop:
                        log.warning("unit %d: its worker died; retrying on another worker", i)
                        submit(i, attempt + 1)
                        continue
                    crashes += 1
                    log.warning("unit %d crashed %d worker(s); recorded as CRASH", i, deaths)
                    on_done(i, crash_record(units[i], deaths, str(exc)))
                    if on_status is not None:
                        on_status(workers, crashes)
                    continue
                raise exc
    finally:
        for fut in list(pending):
            fut.cancel()


if __name__ == "__main__":
    sys.exit(_fresh_main(sys.argv[1], sys.argv[2]))
