"""Run every script in examples/ as a subprocess: exit code 0 and the expected report lines."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
PAPER40 = ROOT / "maps" / "paper40.map"
ARENA = ROOT.parent / "shared" / "data" / "movingai" / "arena.map"
MAP = PAPER40 if PAPER40.exists() else ARENA


def run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--map", str(MAP), *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )


def test_every_example_is_covered():
    scripts = {p.name for p in EXAMPLES.glob("*.py") if not p.name.startswith("_")}
    assert scripts == {"plan_bundled_map.py", "simplify_rrtstar.py"}, (
        "add a test for the new example"
    )


@pytest.mark.parametrize(
    "extra",
    [[], ["--planner", "AStar"], ["--se2"], ["--rasterise"]],
    ids=["improved", "astar", "se2", "rasterise"],
)
def test_plan_bundled_map(extra):
    r = run("plan_bundled_map.py", *extra)
    assert r.returncode == 0, r.stderr
    assert "status     EXACT_SOLUTION" in r.stdout
    assert re.search(r"valid True", r.stdout)
    m = re.search(r"length\s+([\d.]+) m \(A\* ([\d.]+) m\)", r.stdout)
    assert m, r.stdout
    length, astar_length = float(m.group(1)), float(m.group(2))
    assert length <= astar_length + 1e-9


def test_plan_bundled_map_reports_unreachable_goal():
    r = run("plan_bundled_map.py", "--goal", "-5", "-5")  # outside the map
    assert r.returncode == 1
    assert "INVALID_GOAL" in r.stdout


@pytest.mark.parametrize("planner", ["RRTstar", "PRM"])
def test_simplify_rrtstar(planner):
    r = run("simplify_rrtstar.py", "--planner", planner, "--time", "0.3")
    assert r.returncode == 0, r.stderr + r.stdout
    ours = next(ln for ln in r.stdout.splitlines() if ln.startswith("+ PathSimplifier"))
    assert "exact free" in ours and "OMPL check True" in ours
    assert "PathSimplifier.simplify -> True" in r.stdout


@pytest.mark.parametrize("script", ["plan_bundled_map.py", "simplify_rrtstar.py"])
def test_examples_report_a_missing_map_in_one_line(script, tmp_path):
    missing = tmp_path / "nope.map"
    r = subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--map", str(missing)],
        capture_output=True, text=True, timeout=120, cwd=ROOT,
    )  # fmt: skip
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "nope.map" in r.stderr
