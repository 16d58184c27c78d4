"""
Benchmark campaigns on a real Dask cluster: a ``dask scheduler`` and two ``dask worker``
processes on localhost (free ports, torn down afterwards). The same campaign through
``--scheduler`` gives the serial run's database; a worker killed mid-campaign loses no unit;
a unit that kills every worker it runs on is retried once, then recorded as CRASH (with the
scheduler's default ``allowed-failures``: the campaign counts worker deaths itself).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import distributed  # the cluster extra is part of the test extra
import pytest
from test_benchmark import GOAL, START, write_map
from test_benchmark_campaign import counts, journal_keys
from test_benchmark_campaign import env as package_env

from ompl_improved_astar.tools.benchmark import EXTRA_PROPERTIES, run_campaign
from ompl_improved_astar.tools.benchmark.journal import JOURNAL_NAME

TESTS = Path(__file__).resolve().parent
CRASH_UNIT = "tiny/PRM/1"


def dask_command() -> list[str]:
    """The ``dask`` command of this interpreter's environment."""
    exe = Path(sys.executable).parent / "dask"
    assert exe.exists(), f"no `dask` command beside the interpreter ({exe}): install the cluster extra"
    return [str(exe)]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def env():
    """The campaign tests' environment, plus this folder (the crash plugin) and the unit to crash."""
    e = package_env()
    e["PYTHONPATH"] = os.pathsep.join([str(TESTS), e["PYTHONPATH"]])
    e["IAS_TEST_CRASH_UNIT"] = CRASH_UNIT
    return e


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """(address, {worker name: Popen}) of a scheduler and two nanny-managed workers."""
    logs = tmp_path_factory.mktemp("dask")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []

    def start(args, name):
        f = open(logs / f"{name}.log", "w")  # noqa: SIM115 - closed with the process
        p = subprocess.Popen(args, env=env(), stdout=f, stderr=subprocess.STDOUT)
        procs.append((p, f))
        return p

    start(
        [
            *dask_command(),
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--no-dashboard",
        ],
        "scheduler",
    )
    for k in range(2):
        start(
            [
                *dask_command(),
                "worker",
                address,
                "--nthreads",
                "1",
                "--name",
                f"w{k}",
                "--no-dashboard",
                "--nworkers",
                "1",
                "--preload",
                "benchmark_crash_preload",
                "--death-timeout",
                "60",
                "--worker-port",
                str(free_port()),
                "--nanny-port",
                str(free_port()),
            ],
            f"w{k}",
        )
    try:
        with distributed.Client(address, timeout="60s") as c:
            c.wait_for_workers(2, timeout=90)
        yield address, logs
    finally:
        for p, _ in procs[::-1]:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p, f in procs[::-1]:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
            f.close()


def runs_table(database):
    con = sqlite3.connect(database)
    try:
        cur = con.execute(
            "SELECT e.name AS experiment, p.name AS planner, r.* FROM runs r "
            "JOIN experiments e ON r.experimentid = e.id "
            "JOIN plannerConfigs p ON r.plannerid = p.id ORDER BY r.id"
        )
        names = [d[0] for d in cur.description]
        rows = [dict(zip(names, row, strict=True)) for row in cur.fetchall()]
        experiments = con.execute("SELECT name, runcount FROM experiments").fetchall()
    finally:
        con.close()
    return rows, set(names), experiments


def cli(args, timeout=150, **kw):
    return subprocess.run(
        [sys.executable, "-m", "ompl_improved_astar", "benchmark", *args],
        env=env(),
        capture_output=True,
        text=True,
        timeout=timeout,
        **kw,
    )


def test_scheduler_run_matches_the_serial_run(cluster, tmp_path):
    address, _ = cluster
    m = write_map(tmp_path / "tiny.map")
    common = [
        "--planners",
        "ImprovedAStar,RRTConnect",
        "--runs",
        "3",
        "--time",
        "5",  # generous: ImprovedAStar must finish every stage even on a loaded machine
        "--start",
        *map(str, START),
        "--goal",
        *map(str, GOAL),
        "--no-plots",
    ]
    serial = run_campaign(
        [str(m)],
        "ImprovedAStar,RRTConnect",
        runs=3,
        time=5.0,
        out=tmp_path / "serial",
        start=START,
        goal=GOAL,
        plots=False,
        progress=False,
    )
    proc = cli(
        [str(m), *common, "--out", str(tmp_path / "dask"), "--scheduler", address, "--no-progress"]
    )
    assert proc.returncode == 0, proc.stderr
    s_rows, s_cols, s_exp = runs_table(serial.database)
    d_rows, d_cols, d_exp = runs_table(tmp_path / "dask" / "benchmark.db")
    assert s_exp == d_exp == [("tiny", 3)]
    assert (
        counts(serial.database)
        == counts(tmp_path / "dask" / "benchmark.db")
        == {("tiny", "geometric_ImprovedAStar"): 3, ("tiny", "geometric_RRTConnect"): 3}
    )
    assert s_cols == d_cols
    ours = {" ".join(p.split()[:-1]).replace(" ", "_") for p in EXTRA_PROPERTIES}
    assert ours - {"motion_checks"} <= d_cols
    for r in d_rows:
        assert r["solved"] == 1 and r["solution_length"] > 0 and r["seed"] > 0
        assert r["solution_inflection_points"] is not None
    # ImprovedAStar is deterministic: the same path length whatever the engine
    lengths = {
        (r["planner"], round(r["solution_length"], 9))
        for r in s_rows + d_rows
        if r["planner"] == "geometric_ImprovedAStar"
    }
    assert len(lengths) == 1


def test_dead_workers_lose_no_unit(cluster, tmp_path):
    """One worker is killed mid-campaign; one unit kills every worker it runs on."""
    address, logs = cluster
    m = write_map(tmp_path / "tiny.map")
    out = tmp_path / "out"
    runs, planners = 4, ("PRM", "RRTstar")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "ompl_improved_astar",
            "benchmark",
            str(m),
            "--planners",
            ",".join(planners),
            "--runs",
            str(runs),
            "--time",
            "0.5",
            "--out",
            str(out),
            "--start",
            *map(str, START),
            "--goal",
            *map(str, GOAL),
            "--no-plots",
            "--no-progress",
            "--scheduler",
            address,
        ],
        env=env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        journal = out / JOURNAL_NAME
        t0 = time.monotonic()
        while not (journal.exists() and len(journal.read_bytes().splitlines()) >= 2):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() - t0 < 90
            time.sleep(0.05)
        # kill one worker process (its nanny starts a new one) while it runs a unit; the
        # crashing unit may be taking a worker down at this very moment: ask until it answers
        with distributed.Client(address, timeout="30s") as c:
            for _ in range(50):
                try:
                    pids = {
                        w: p
                        for w, p in c.run(os.getpid, on_error="return").items()
                        if isinstance(p, int)
                    }
                    busy = [w for w, keys in c.processing().items() if keys and w in pids]
                except (OSError, distributed.comm.CommClosedError):
                    pids, busy = {}, []
                if busy:
                    break
                time.sleep(0.1)
            assert busy, "no worker ran a unit"
            os.kill(pids[busy[0]], signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=150)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    expected = sorted(f"tiny/{p}/{r}" for p in planners for r in range(runs))
    assert sorted(journal_keys(out)) == expected  # every unit exactly once
    assert counts(out / "benchmark.db") == {("tiny", f"geometric_{p}"): runs for p in planners}
    from ompl import base as ob

    crash = ob.PlannerStatus.CRASH.value
    rows, _, _ = runs_table(out / "benchmark.db")
    statuses = [r["status"] for r in rows]
    assert statuses.count(crash) == 1, statuses  # the crashing unit, after one retry
    record = [
        json.loads(x)["record"]
        for x in journal.read_text().splitlines()[1:]
        if json.loads(x)["key"] == CRASH_UNIT
    ][0]
    assert record["properties"]["status ENUM"] == str(crash)
    assert int(record["properties"]["worker deaths INTEGER"]) == 2
    assert "1 crashed run" in stderr


def test_run_campaign_on_a_client_from_python(cluster, tmp_path):
    address, _ = cluster
    m = write_map(tmp_path / "tiny.map")
    with distributed.Client(address, timeout="30s") as client:
        res = run_campaign(
            [str(m)],
            "AStar,RRTConnect",
            runs=2,
            time=0.3,
            out=tmp_path / "o",
            start=START,
            goal=GOAL,
            plots=False,
            progress=False,
            client=client,
        )
        assert client.status == "running"  # the caller's client stays open
    assert counts(res.database) == {("tiny", "geometric_AStar"): 2, ("tiny", "geometric_RRTConnect"): 2}
    assert res.done == res.total == 4 and res.crashed == 0
