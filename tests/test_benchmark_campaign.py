"""Benchmark campaigns that survive: the journal, rebuild, resume, the folder lock, SIGINT/SIGTERM."""

from __future__ import annotations

import json
import os
import shlex
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_benchmark import GOAL, START, write_map

import ompl_improved_astar
from ompl_improved_astar import MissingDependencyError
from ompl_improved_astar.tools import benchmark
from ompl_improved_astar.tools.benchmark import BenchmarkError, rebuild, run_campaign
from ompl_improved_astar.tools.benchmark.journal import JOURNAL_NAME, FolderLock, read_journal

SRC = str(Path(ompl_improved_astar.__file__).resolve().parents[1])


def env():
    e = dict(os.environ)
    e["PYTHONPATH"] = SRC + os.pathsep + e.get("PYTHONPATH", "")
    return e


def db_rows(database):
    """Every run as (experiment, planner, status, solved, our length column), in db order."""
    con = sqlite3.connect(database)
    try:
        return con.execute(
            "SELECT e.name, p.name, r.status, r.solved, r.solution_length, r.seed, r.time "
            "FROM runs r JOIN experiments e ON r.experimentid = e.id "
            "JOIN plannerConfigs p ON r.plannerid = p.id ORDER BY r.id"
        ).fetchall()
    finally:
        con.close()


def counts(database):
    out: dict = {}
    for exp, planner, *_ in db_rows(database):
        out[(exp, planner)] = out.get((exp, planner), 0) + 1
    return out


def journal_keys(out):
    lines = (Path(out) / JOURNAL_NAME).read_text().splitlines()
    return [json.loads(x)["key"] for x in lines[1:]]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    d = tmp_path_factory.mktemp("small")
    m = write_map(d / "tiny.map")
    res = run_campaign(
        [str(m)],
        "AStar,RRTConnect",
        runs=2,
        time=0.2,
        out=d / "out",
        start=START,
        goal=GOAL,
        plots=False,
        progress=False,
    )
    return m, res


def test_journal_holds_one_line_per_run(small):
    _, res = small
    keys = journal_keys(res.out)
    assert sorted(keys) == sorted(f"tiny/{p}/{r}" for p in ("AStar", "RRTConnect") for r in (0, 1))


def test_rebuild_reproduces_the_database(small, tmp_path):
    _, res = small
    before = db_rows(res.database)
    summary = res.summary_path.read_text()
    for name in ("benchmark.db", "summary.md", "paths.json", "tiny.log"):
        (res.out / name).unlink()
    again = rebuild(res.out, plots=False)
    assert db_rows(again.database) == before
    assert again.summary_path.read_text() == summary
    assert (res.out / "paths.json").exists() and (res.out / "tiny.log").exists()


def test_each_run_records_its_seed(small):
    _, res = small
    seeds = {row[5] for row in db_rows(res.database)}
    assert None not in seeds and all(isinstance(s, int) and s > 0 for s in seeds)


def test_resume_of_a_finished_campaign_runs_nothing(small, monkeypatch):
    m, res = small

    def fail(unit):
        raise AssertionError("a journaled unit ran again")

    monkeypatch.setattr(benchmark.run, "run_unit", fail)
    again = run_campaign(
        [str(m)],
        "AStar,RRTConnect",
        runs=2,
        time=0.2,
        out=res.out,
        start=START,
        goal=GOAL,
        plots=False,
        progress=False,
        resume=True,
    )
    assert again.done == again.total == 4


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(planners="AStar,PRM"), r"planners: journal \['AStar', 'RRTConnect'\], this campaign"),
        (dict(runs=3), "runs: journal 2, this campaign 3"),
        (dict(time=0.5), "time: journal 0.2, this campaign 0.5"),
        (
            dict(goal=(14.5, 1.5)),
            r"problem tiny: journal .*14\.5, 14\.5.*this campaign .*14\.5, 1\.5",
        ),
        (dict(radius=0.2), "radius: journal 0.0, this campaign 0.2"),
    ],
)
def test_resume_refuses_another_campaign(small, change, match):
    m, res = small
    args = dict(planners="AStar,RRTConnect", runs=2, time=0.2, start=START, goal=GOAL)
    args.update(change)
    with pytest.raises(BenchmarkError, match=match):
        run_campaign([str(m)], out=res.out, plots=False, progress=False, resume=True, **args)


def test_a_second_campaign_in_the_same_folder_is_refused(small):
    m, res = small
    with FolderLock(res.out):
        with pytest.raises(BenchmarkError, match="in use by another benchmark campaign"):
            run_campaign(
                [str(m)],
                "AStar",
                runs=1,
                time=0.1,
                out=res.out,
                start=START,
                goal=GOAL,
                plots=False,
                progress=False,
            )
        with pytest.raises(BenchmarkError, match="in use"):
            rebuild(res.out, plots=False)


def test_problem_names_that_collide_as_file_names_are_refused(tmp_path):
    a = write_map(tmp_path / "arena#73.map")
    b = write_map(tmp_path / "arena_73.map")
    with pytest.raises(
        BenchmarkError, match="'arena#73' and 'arena_73' would write the same files"
    ):
        run_campaign(
            [str(a), str(b)],
            "AStar",
            runs=1,
            time=0.1,
            out=tmp_path / "o",
            start=START,
            goal=GOAL,
            progress=False,
        )
    assert not (tmp_path / "o" / JOURNAL_NAME).exists()


def test_missing_dask_names_the_cluster_extra(tmp_path, monkeypatch):
    m = write_map(tmp_path / "tiny.map")
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(MissingDependencyError, match=r'pip install "\.\[cluster\]"'):
        run_campaign(
            [str(m)],
            "AStar",
            runs=1,
            time=0.1,
            out=tmp_path / "o",
            jobs=2,
            start=START,
            goal=GOAL,
            progress=False,
        )


def test_torn_last_journal_line_is_ignored(small, tmp_path):
    _, res = small
    j = tmp_path / JOURNAL_NAME
    data = (res.out / JOURNAL_NAME).read_bytes()
    j.write_bytes(data + b'{"key": "tiny/AStar/9", "rec')
    header, entries, good = read_journal(j)
    assert len(entries) == 4 and good == len(data)


# -- signals: a real CLI process ------------------------------------------------------------


def wait_for_lines(path, n, proc, timeout=60.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if path.exists() and len(path.read_bytes().splitlines()) >= n:
            return
        if proc.poll() is not None:
            raise AssertionError(f"campaign ended early: {proc.communicate()}")
        time.sleep(0.05)
    raise AssertionError(f"journal {path} did not reach {n} lines")


@pytest.mark.parametrize(
    "sig, code, jobs",
    [(signal.SIGINT, 130, 1), (signal.SIGTERM, 143, 1), (signal.SIGINT, 130, 2)],
)
def test_interrupted_campaign_resumes_without_duplicates(tmp_path, sig, code, jobs):
    """The signal goes to the whole process group, as Ctrl-C in a terminal does."""
    m = write_map(tmp_path / "tiny.map")
    out = tmp_path / "out"
    runs, planners = 16, ("AStar", "PRM")
    cmd = [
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
        "--jobs",
        str(jobs),
    ]
    proc = subprocess.Popen(
        cmd,
        env=env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        wait_for_lines(out / JOURNAL_NAME, 2, proc)  # header + one run: the campaign runs
        if sig == signal.SIGINT:
            # a second campaign into the same folder is refused while the first one runs
            other = subprocess.run(cmd, env=env(), capture_output=True, text=True, timeout=60)
            assert other.returncode == 2, other.stderr
            assert "in use by another benchmark campaign" in other.stderr
        wait_for_lines(out / JOURNAL_NAME, 3, proc)
        os.killpg(proc.pid, sig)  # the campaign and its local cluster's workers
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == code, stderr
    assert "terminate called" not in stderr
    done = len(journal_keys(out))
    assert 2 <= done < runs * len(planners), stderr
    assert f"interrupted: {done} of {runs * len(planners)} runs done" in stderr
    # the outputs were written for the finished runs
    assert sum(counts(out / "benchmark.db").values()) == done
    resume = stderr.split("resume with: ", 1)[1].strip().splitlines()[0]
    words = shlex.split(resume)
    assert words[:2] == ["ompl-improved-astar", "benchmark"] and words[-1] == "--resume"
    assert ("--jobs" in words) == (jobs > 1)
    again = subprocess.run(
        [sys.executable, "-m", "ompl_improved_astar", *words[1:]],
        env=env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert again.returncode == 0, again.stderr
    keys = journal_keys(out)
    expected = [f"tiny/{p}/{r}" for p in planners for r in range(runs)]
    assert sorted(keys) == sorted(expected)  # no duplicate, none missing
    assert counts(out / "benchmark.db") == {("tiny", f"geometric_{p}"): runs for p in planners}


def test_a_seeded_run_repeats_alone(tmp_path):
    """With a seed, unit i runs in a fresh process seeded seed + i: a run can be repeated alone."""
    m = write_map(tmp_path / "tiny.map")
    args = dict(start=START, goal=GOAL, plots=False, progress=False, time=2.0)
    first = run_campaign([str(m)], "RRTConnect", runs=2, out=tmp_path / "a", seed=1000, **args)
    rows = db_rows(first.database)
    assert [r[5] for r in rows] == [1000, 1001]
    # RRTConnect stops at its first solution: given the seed, its path no longer depends on time
    alone = run_campaign([str(m)], "RRTConnect", runs=1, out=tmp_path / "b", seed=1001, **args)
    (again,) = db_rows(alone.database)
    assert again[5] == 1001 and again[4] == pytest.approx(rows[1][4], rel=0, abs=1e-12)
    assert rows[0][4] != rows[1][4]  # different seeds, different samples


def test_serial_campaign_does_not_import_dask(tmp_path):
    m = write_map(tmp_path / "tiny.map")
    code = (
        "import sys\n"
        "from ompl_improved_astar.tools.benchmark import run_campaign\n"
        f"run_campaign([{str(m)!r}], 'AStar', runs=1, time=0.1, out={str(tmp_path / 'o')!r},\n"
        f"             start={START!r}, goal={GOAL!r}, plots=False, progress=False)\n"
        "print(sorted(m for m in ('dask', 'distributed') if m in sys.modules))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], env=env(), capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]"


def test_no_scheduler_at_the_address(tmp_path):
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    m = write_map(tmp_path / "tiny.map")
    with pytest.raises(BenchmarkError, match=f"no Dask scheduler at 'tcp://127.0.0.1:{port}'"):
        run_campaign(
            [str(m)],
            "AStar",
            runs=1,
            time=0.1,
            out=tmp_path / "o",
            start=START,
            goal=GOAL,
            progress=False,
            scheduler=f"tcp://127.0.0.1:{port}",
        )
