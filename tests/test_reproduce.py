"""Tests of the paper's experiment: the bundled map, `reproduce` and the figures (plot.py)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from ompl_improved_astar import OccupancyGrid, QueryError, load_map
from ompl_improved_astar.cli import build_parser
from ompl_improved_astar.cli.reproduce import PAPER
from ompl_improved_astar.io.bundled import bundled_map_path
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.plot import plot_paper_figures, plot_plan

ROOT = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_cli(argv, capsys):
    """Run a subcommand in-process (not cli.main: it may os._exit when ompl is loaded)."""
    args = build_parser().parse_args(argv)
    code = args.run(args)
    return code, capsys.readouterr().out


def test_bundled_map_is_paper_like():
    grid = load_map(ROOT / "maps" / "paper40.map")
    assert grid.shape == (40, 40)
    labels, n = ndimage.label(grid.occupied)
    assert n >= 5  # several block obstacles
    sizes = ndimage.sum(grid.occupied, labels, range(1, n + 1))
    assert min(sizes) >= 4
    # the default query: free cells near opposite corners, and connected
    (sx, sy), (gx, gy) = (1.5, 1.5), (38.5, 38.5)
    assert not grid.occupied[int(sy), int(sx)] and not grid.occupied[int(gy), int(gx)]
    assert plan(grid, (sx, sy), (gx, gy), smoothing=False).found


def test_reproduce_json_and_figures(tmp_path, capsys):
    code, out = run_cli(["reproduce", "--out", str(tmp_path / "figs"), "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    assert doc["paper"] == PAPER
    r8, r4 = doc["runs"]["8-connected"], doc["runs"]["4-connected"]
    for r in (r8, r4):
        assert r["found"]
        assert r["improved"]["length"] <= r["astar"]["length"] + 1e-9
        assert r["smoothed"]["collision_free"] and r["improved"]["collision_free"]
        la, li = r["astar"]["length"], r["improved"]["length"]
        assert r["reduction"]["length_pct"] == pytest.approx(100 * (la - li) / la)
    # a 4-connected optimum is never shorter than the 8-connected one, and improving it gains more
    assert r4["astar"]["length"] >= r8["astar"]["length"] - 1e-9
    assert r4["reduction"]["length_pct"] >= r8["reduction"]["length_pct"]
    names = {"fig4", "fig5", "fig6", "4conn_fig4", "4conn_fig5", "4conn_fig6"}
    assert set(doc["figures"]) == names
    for f in doc["figures"].values():
        data = Path(f).read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 10_000
    assert (tmp_path / "figs" / "fig5_improved.png").is_file()


def test_reproduce_table_text(tmp_path, capsys):
    code, out = run_cli(["reproduce", "--out", str(tmp_path), "--no-figures"], capsys)
    assert code == 0
    for needle in (
        "63.038",
        "53.616",
        "15.8 %",
        "66.7 %",
        "A*, 8-connected",
        "A*, 4-connected",
        "improved A* (from 8-conn.)",
        "improved A* (from 4-conn.)",
    ):
        assert needle in out
    assert not any(tmp_path.iterdir())


def test_reproduce_other_map_and_query(tmp_path, capsys):
    from conftest import movingai

    code, out = run_cli(
        [
            "reproduce",
            "--map",
            str(movingai("arena.map")),
            "--start",
            "3.5",
            "1.5",
            "--goal",
            "40.5",
            "40.5",
            "--no-figures",
            "--json",
        ],
        capsys,
    )
    assert code == 0
    doc = json.loads(out)
    assert doc["start"] == [3.5, 1.5] and doc["goal"] == [40.5, 40.5]
    assert doc["runs"]["8-connected"]["astar"]["path"][0] == [3.5, 1.5]


def test_reproduce_from_another_folder_finds_the_bundled_map(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    # the source tree (editable install) or the copy shipped in the wheel: the same map either way
    assert bundled_map_path().read_bytes() == (ROOT / "maps" / "paper40.map").read_bytes()
    code, _ = run_cli(["reproduce", "--no-figures"], capsys)
    assert code == 0
    code, _ = run_cli(["reproduce", "--map", "maps/paper40.map", "--no-figures"], capsys)
    assert code == 0


def test_reproduce_bad_start_is_an_input_error(capsys):
    with pytest.raises(QueryError, match="start"):
        run_cli(["reproduce", "--start", "15.5", "5.5", "--no-figures"], capsys)  # inside a block


def test_reproduce_exit_code_2_end_to_end(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "ompl_improved_astar",
            "reproduce",
            "--map",
            str(tmp_path / "nope.map"),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert r.returncode == 2
    assert "nope.map" in r.stderr and "Traceback" not in r.stderr


def test_plot_plan_no_path_and_stage_subset(tmp_path):
    occ = np.zeros((6, 6), bool)
    occ[:, 3] = True
    grid = OccupancyGrid(occ.copy(), name="wall")
    r = plan(grid, (0.5, 0.5), (5.5, 5.5))
    assert not r.found
    f = plot_plan(grid, r, tmp_path / "sub" / "none.png")
    assert f.read_bytes()[:8] == PNG_MAGIC
    occ[0, 3] = False
    r = plan(OccupancyGrid(occ), (0.5, 0.5), (5.5, 5.5))
    figs = plot_paper_figures(OccupancyGrid(occ), r, tmp_path, prefix="t_")
    assert sorted(p.name for p in figs.values()) == [
        "t_fig4_astar.png",
        "t_fig5_improved.png",
        "t_fig6_smoothed.png",
    ]
