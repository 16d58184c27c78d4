"""The command line: JSON contract, exit codes (0 path, 1 no path, 2 bad input), scenarios."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import movingai
from reference import reference_segment_free

from ompl_improved_astar import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios

CLI = [sys.executable, "-m", "ompl_improved_astar"]


def run(*args, cwd=None):
    return subprocess.run(
        CLI + [str(a) for a in args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


@pytest.fixture
def walled_map(tmp_path):
    p = tmp_path / "walled.map"
    rows = ["." * 10] * 3 + ["@" * 10] + ["." * 10] * 2
    p.write_text("type octile\nheight 6\nwidth 10\nmap\n" + "\n".join(rows) + "\n")
    return p


def test_plan_json_contract():
    arena = movingai("arena.map")
    res = run("plan", arena, "--cells", "--start", 1, 3, "--goal", 40, 40, "--json")
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    assert len(lines) == 1  # exactly one JSON object on stdout
    rec = json.loads(lines[0])
    grid = OccupancyGrid.from_movingai(arena)
    for stage in ("astar", "improved", "smoothed"):
        st = rec[stage]
        for key in ("path", "length", "inflection_points", "time_s"):
            assert key in st, (stage, key)
        path = np.asarray(st["path"])
        np.testing.assert_allclose(path[0], (1.5, 3.5))  # cell centres, world units
        np.testing.assert_allclose(path[-1], (40.5, 40.5))
        assert abs(st["length"] - np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1))) < 1e-6
        for p, q in zip(path[:-1], path[1:]):
            assert reference_segment_free(grid.occupied, p, q), (stage, p, q)
    assert rec["astar"]["expansions"] > 0
    assert rec["improved"]["length"] <= rec["astar"]["length"]
    assert rec["reduction"]["length_pct"] >= 0


def test_plan_human_summary_and_world_points():
    res = run("plan", movingai("arena.map"), "--start", 1.7, 3.2, "--goal", 40.1, 40.9)
    assert res.returncode == 0, res.stderr
    assert "astar" in res.stdout and "improved" in res.stdout and "length" in res.stdout
    res = run(
        "plan",
        movingai("arena.map"),
        "--start",
        1.7,
        3.2,
        "--goal",
        40.1,
        40.9,
        "--json",
        "--no-smoothing",
        "--connectivity",
        4,
        "--heuristic",
        "manhattan",
    )
    rec = json.loads(res.stdout)
    assert "smoothed" not in rec
    assert rec["astar"]["path"][0] == [1.7, 3.2] and rec["astar"]["path"][-1] == [40.1, 40.9]
    steps = np.abs(np.diff(np.asarray(rec["astar"]["path"][1:-1]), axis=0))
    assert np.all(steps.min(axis=1) == 0)  # 4-connected: no diagonal moves


def test_plan_no_path_exit_1(walled_map):
    res = run("plan", walled_map, "--cells", "--start", 0, 0, "--goal", 9, 5, "--json")
    assert res.returncode == 1
    rec = json.loads(res.stdout)
    assert rec["found"] is False and rec["astar"]["path"] == []
    assert "no path exists" in res.stderr


@pytest.mark.parametrize(
    "args, match",
    [
        (["--start", 0, 3, "--goal", 9, 5], "start .*occupied"),
        (["--start", 0.5, 0.5, "--goal", 99, 5], "goal .*outside"),
        (["--start", "nan", 0.5, "--goal", 9, 5], "start .*not finite"),
        (["--start", 0.5, 0.5, "--goal", 9, 5, "--radius", -1], "--radius"),
        (["--start", 0.5, 0.5, "--goal", 9, 5, "--bisection", 0], "--bisection"),
        (["--start", 0.5, 0.5, "--goal", 9, 5, "--spacing", 0], "--spacing"),
        (
            ["--start", 0.5, 0.5, "--goal", 9, 5, "--plot", "/nonexistent/dir/x.png"],
            "does not exist",
        ),
    ],
)
def test_plan_bad_input_exit_2(walled_map, args, match):
    res = run("plan", walled_map, *args)
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and __import__("re").search(match, err[0]), err


def test_plan_bad_map_exit_2(tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 1\nwidth 2\nmap\n.Z\n")
    for path, match in [
        (bad, "unknown terrain character 'Z'"),
        (tmp_path / "missing.map", "does not exist"),
    ]:
        res = run("plan", path, "--start", 0.5, 0.5, "--goal", 1.5, 0.5)
        assert res.returncode == 2 and match in res.stderr and "Traceback" not in res.stderr


def test_plan_radius_inflates(tmp_path):
    p = tmp_path / "gap.map"
    rows = ["....@....", "....@....", ".........", "....@....", "....@...."]
    p.write_text("type octile\nheight 5\nwidth 9\nmap\n" + "\n".join(rows) + "\n")
    args = ["plan", p, "--cells", "--start", 0, 2, "--goal", 8, 2, "--json"]
    assert run(*args, "--radius", 0.4).returncode == 0
    # a robot of radius 0.6 m no longer fits through the one-cell gap
    blocked = run(*args, "--radius", 0.6)
    assert blocked.returncode == 1 and json.loads(blocked.stdout)["found"] is False


def test_plan_plot_writes_png(tmp_path):
    out = tmp_path / "plan.png"
    res = run(
        "plan", movingai("arena.map"), "--cells", "--start", 1, 3, "--goal", 40, 40, "--plot", out
    )
    assert res.returncode == 0, res.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scenarios_jsonl_in_file_order(tmp_path):
    scen = movingai("arena.map.scen")
    out = tmp_path / "arena.jsonl"
    res = run("scenarios", scen, "--limit", 12, "--jsonl", out)
    assert res.returncode == 0, res.stderr
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    problems = read_scenarios(scen)[:12]
    assert len(recs) == 12
    for rec, prob in zip(recs, problems):
        assert rec["optimal_length"] == prob.optimal_length
        assert rec["astar"]["path"][0] == [prob.start[0] + 0.5, prob.start[1] + 0.5]
        assert rec["astar"]["path"][-1] == [prob.goal[0] + 0.5, prob.goal[1] + 0.5]
        assert abs(rec["astar"]["length"] - prob.optimal_length) < 1e-6
        assert rec["improved"]["length"] <= rec["astar"]["length"] + 1e-9
    summary = res.stdout.strip().splitlines()[-1]
    assert "12 problems" in summary and "12 paths found" in summary


def test_scenarios_stdout_and_errors(tmp_path):
    res = run("scenarios", movingai("arena.map.scen"), "--limit", 3)
    assert res.returncode == 0
    assert len([ln for ln in res.stdout.splitlines() if ln.startswith("{")]) == 3
    bad = tmp_path / "bad.scen"
    bad.write_text("version 1\n0\tarena.map\t49\t49\t1\t1\n")
    res = run("scenarios", bad)
    assert res.returncode == 2 and "expected 9 fields" in res.stderr
    res = run("scenarios", movingai("arena.map.scen"), "--limit", 0)
    assert res.returncode == 2 and "--limit" in res.stderr


def test_plan_collision_fcl_agrees_with_grid_backend():
    arena = movingai("arena.map")
    common = ["plan", arena, "--cells", "--start", 1, 3, "--goal", 40, 40, "--json"]
    grid_rec = json.loads(run(*common, "--collision", "grid").stdout)
    fcl = run(*common, "--collision", "fcl")
    assert fcl.returncode == 0, fcl.stderr
    fcl_rec = json.loads(fcl.stdout)
    for stage in ("astar", "improved"):
        np.testing.assert_allclose(fcl_rec[stage]["path"], grid_rec[stage]["path"])
    assert fcl_rec["smoothed"]["collision_free"]
    grid = OccupancyGrid.from_movingai(arena)
    path = np.asarray(fcl_rec["smoothed"]["path"])
    for p, q in zip(path[:-1], path[1:]):
        assert reference_segment_free(grid.occupied, p, q)


def test_plan_jps_same_optimal_length():
    common = [
        "plan",
        movingai("Paris_1_256.map"),
        "--cells",
        "--start",
        3,
        3,
        "--goal",
        250,
        240,
        "--json",
    ]
    a = json.loads(run(*common).stdout)
    j = json.loads(run(*common, "--algorithm", "jps").stdout)
    assert abs(a["astar"]["length"] - j["astar"]["length"]) < 1e-9
    assert j["improved"]["length"] <= j["astar"]["length"]
    assert run(*common, "--algorithm", "jps", "--connectivity", "4").returncode == 2


def _one_error_line(res, match):
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert "Traceback" not in res.stderr
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and __import__("re").search(match, err[0]), err


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf"])
def test_plan_rejects_a_non_positive_resolution_for_every_map_kind(walled_map, value):
    # --resolution used to be ignored silently for .map/.yaml files (exit 0)
    res = run("plan", walled_map, "--start", 0.5, 0.5, "--goal", 9.5, 0.5, "--resolution", value)
    _one_error_line(res, "--resolution")


def test_plan_huge_radius_is_no_path_not_a_traceback(walled_map):
    res = run("plan", walled_map, "--start", 0.5, 0.5, "--goal", 9.5, 0.5, "--radius", "1e300")
    _one_error_line(
        res, "start .*occupied.*--radius 1e\\+300"
    )  # every cell is within reach of the wall


def test_plot_write_failure_is_one_line_and_leaves_no_file(walled_map, tmp_path, monkeypatch):
    from ompl_improved_astar import InputError
    from ompl_improved_astar.cli import build_parser
    from ompl_improved_astar.plot import _mpl

    Figure = _mpl()[0]  # matplotlib's Figure (imported through plot.py, the only module that may)

    def full_disk(self, fname, *a, **k):
        Path(fname).write_bytes(b"\x89PNG half")  # a partial file, then the error
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", full_disk)
    out_dir = tmp_path / "figures"
    out_dir.mkdir()
    args = build_parser().parse_args(
        [
            "plan",
            str(walled_map),
            "--start",
            "0.5",
            "0.5",
            "--goal",
            "9.5",
            "0.5",
            "--plot",
            str(out_dir / "plan.png"),
        ]
    )
    with pytest.raises(InputError, match="No space left"):
        args.run(args)
    assert list(out_dir.iterdir()) == []  # neither plan.png nor a temporary file


def test_reproduce_out_that_cannot_be_a_folder_exit_2(tmp_path):
    afile = tmp_path / "taken"
    afile.write_text("x")
    for out in (afile, afile / "sub"):
        res = run("reproduce", "--out", out, cwd=tmp_path)
        _one_error_line(res, "--out")
    assert afile.read_text() == "x"


def test_scenarios_with_radius_skips_infeasible_problems_and_completes(tmp_path):
    # a 1-cell obstacle at (col 4, row 2); a robot of radius 0.75 m cannot stand in its 8 neighbours
    rows = ["........."] * 2 + ["....@...."] + ["........."] * 2
    (tmp_path / "dot.map").write_text(
        "type octile\nheight 5\nwidth 9\nmap\n" + "\n".join(rows) + "\n"
    )
    problems = [
        ((3, 2), (8, 4)),
        ((0, 0), (8, 0)),
        ((0, 4), (5, 3)),
    ]  # start blocked, free, goal blocked
    scen = tmp_path / "dot.map.scen"
    scen.write_text(
        "version 1\n"
        + "".join(f"0\tdot.map\t9\t5\t{s[0]}\t{s[1]}\t{g[0]}\t{g[1]}\t1.0\n" for s, g in problems)
    )
    out = tmp_path / "o.jsonl"
    res = run("scenarios", scen, "--radius", 0.75, "--jsonl", out)
    assert res.returncode == 0, res.stderr
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["index"] for r in recs] == [0, 1, 2]
    assert [r["found"] for r in recs] == [False, True, False]
    assert (
        "start" in recs[0]["skipped"] and "goal" in recs[2]["skipped"] and "skipped" not in recs[1]
    )
    assert recs[0]["astar"]["path"] == [] and recs[0]["start"] == [3.5, 2.5]
    assert "2 skipped" in res.stdout
    # a start blocked on the map itself is still bad input
    scen.write_text("version 1\n0\tdot.map\t9\t5\t4\t2\t8\t4\t1.0\n")
    _one_error_line(run("scenarios", scen, "--radius", 0.75), "start .*occupied")


def test_scenario_file_with_a_byte_order_mark(tmp_path):
    # editors on Windows save "version 1" with a UTF-8 BOM; it used to be rejected as line 1
    scen = tmp_path / "bom.scen"
    scen.write_bytes(
        "\ufeffversion 1\r\n0\tx.map\t4\t3\t0\t0\t3\t2\t3.41421356\r\n".encode("utf-8")
    )
    (s,) = read_scenarios(scen)
    assert (s.map_name, s.start, s.goal, s.optimal_length) == ("x.map", (0, 0), (3, 2), 3.41421356)
    scen.write_text("version 1.0\n0\tx.map\t4\t3\t0\t0\t3\t2\t3.41421356\n")  # older files say 1.0
    assert read_scenarios(scen)[0].goal == (3, 2)


def test_closed_stdout_pipe_stops_quietly():
    # `scenarios ... | head -1` used to end in a BrokenPipeError traceback
    proc = subprocess.Popen(
        CLI + ["scenarios", str(movingai("arena.map.scen"))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.read(100)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == 141
    assert "Traceback" not in err and "Broken pipe" not in err


def test_io_error_reading_an_input_is_one_line_exit_2(walled_map):
    code = (
        "import pathlib, sys\n"
        "def fail(self, *a, **k):\n"
        "    raise OSError(5, 'Input/output error', str(self))\n"
        "pathlib.Path.read_text = pathlib.Path.read_bytes = fail\n"
        "from ompl_improved_astar.cli import main\n"
        f"sys.exit(main(['plan', {str(walled_map)!r}, '--start', '0.5', '0.5', '--goal', '9.5', '0.5']))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    _one_error_line(res, "walled.map.*Input/output error")


@pytest.mark.parametrize(
    "args, match",
    [
        (["--start", 1, "--goal", 2, 2], "--start: expected 2 arguments"),
        (
            ["--start", 0.5, 0.5, "--goal", 9.5, 0.5, "--bisection", 2.5],
            "--bisection: invalid int value: '2.5'",
        ),
        (
            ["--start", 0.5, 0.5, "--goal", 9.5, 0.5, "--connectivity", 6],
            "--connectivity: invalid choice",
        ),
    ],
)
def test_usage_errors_are_one_line_exit_2(walled_map, args, match):
    # argparse used to print the (multi-line) usage block before the error
    _one_error_line(run("plan", walled_map, *args), match)


def test_outputs_never_overwrite_their_input(tmp_path):
    img = tmp_path / "room.png"
    a = np.full((6, 8), 255, np.uint8)
    a[2:4, 3] = 0
    __import__("PIL.Image", fromlist=["Image"]).fromarray(a).save(img)
    before = img.read_bytes()
    _one_error_line(
        run("plan", img, "--start", 0.5, 0.5, "--goal", 7.5, 5.5, "--plot", img), "--plot .*input"
    )
    assert img.read_bytes() == before
    scen = tmp_path / "s.scen"
    scen.write_text("version 1\n0\tx.map\t4\t3\t0\t0\t3\t2\t3.41421356\n")
    _one_error_line(run("scenarios", scen, "--jsonl", scen), "--jsonl .*input")
    assert scen.read_text().startswith("version 1")


def test_scenarios_summary_when_every_problem_is_skipped(tmp_path):
    rows = ["........."] * 2 + ["....@...."] + ["........."] * 2
    (tmp_path / "dot.map").write_text(
        "type octile\nheight 5\nwidth 9\nmap\n" + "\n".join(rows) + "\n"
    )
    scen = tmp_path / "dot.map.scen"
    scen.write_text("version 1\n0\tdot.map\t9\t5\t3\t2\t8\t4\t1.0\n")
    res = run("scenarios", scen, "--radius", 0.75)
    assert res.returncode == 0, res.stderr
    summary = res.stderr.strip().splitlines()[-1]
    assert "0 paths found, 1 skipped" in summary and "nan" not in summary and "n/a" in summary


# -- hardening (issue 11) -----------------------------------------------------------------

ROOT_DIR = Path(__file__).resolve().parents[1]


def test_version():
    from ompl_improved_astar import __version__

    res = run("--version")
    assert res.returncode == 0 and res.stdout.strip() == f"ompl-improved-astar {__version__}"


def test_plan_bundled_name_and_the_one_default_query(tmp_path):
    # `plan paper40` said the file does not exist; without --start/--goal every command plans the
    # paper's query on the paper map (the README's table) and the corner cells elsewhere
    res = run("plan", "paper40", "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    rec = json.loads(res.stdout)
    assert rec["start"] == [1.5, 1.5] and rec["goal"] == [38.5, 38.5]
    res = run("plan", ROOT_DIR / "maps" / "paper40.map", "--json")
    assert json.loads(res.stdout)["goal"] == [38.5, 38.5]
    res = run("plan", movingai("arena.map"), "--json")
    assert res.returncode == 0, res.stderr
    from ompl_improved_astar.io import default_query, load_map

    want = default_query(load_map(movingai("arena.map")))
    rec = json.loads(res.stdout)
    assert (tuple(rec["start"]), tuple(rec["goal"])) == want
    _one_error_line(run("plan", "paper40", "--start", 1.5, 1.5, cwd=tmp_path), "both --start and --goal")
    _one_error_line(run("plan", "no_such_map", cwd=tmp_path), "no_such_map.*not a file, nor a bundled map")


@pytest.mark.parametrize("name", ["walled.map", "m.yaml"])
def test_plan_refuses_resolution_where_it_does_not_apply(tmp_path, walled_map, name):
    from PIL import Image

    Image.fromarray(np.full((6, 10), 254, np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n")
    res = run("plan", tmp_path / name, "--start", 0.5, 0.5, "--goal", 2.5, 0.5, "--resolution", 0.1)
    _one_error_line(res, "--resolution applies to plain image maps only")


def test_plan_plot_refuses_to_overwrite_the_yaml_image(tmp_path):
    from PIL import Image

    Image.fromarray(np.full((6, 10), 254, np.uint8)).save(tmp_path / "w.png")
    (tmp_path / "w.yaml").write_text("image: w.png\nresolution: 0.5\norigin: [0, 0, 0]\n")
    before = (tmp_path / "w.png").read_bytes()
    res = run("plan", tmp_path / "w.yaml", "--plot", tmp_path / "w.png")
    _one_error_line(res, "--plot .*input")
    assert (tmp_path / "w.png").read_bytes() == before


def test_plan_huge_bisection_is_refused_quickly():
    import time

    t0 = time.perf_counter()
    _one_error_line(run("plan", "paper40", "--bisection", 1_000_000), "bisection factor")
    _one_error_line(run("plan", "paper40", "--bisection", 10**8), "bisection factor")
    assert time.perf_counter() - t0 < 20


@pytest.mark.parametrize("collision", ["grid", "fcl"])
def test_plan_clearance_with_a_radius_is_measured_to_the_real_obstacles(collision):
    # min_clearance used to be measured against the inflated grid (0.0004 m on depot.yaml where the
    # obstacles are 0.22 m away): it is the distance from the robot's centre line to the map's obstacles
    radius = 0.2
    res = run("plan", ROOT_DIR / "maps" / "warehouse.yaml", "--radius", radius, "--json", "--collision", collision)
    assert res.returncode == 0, res.stderr
    rec = json.loads(res.stdout)
    from ompl_improved_astar.checkers import GridSegmentChecker
    from ompl_improved_astar.io import load_map

    raw = GridSegmentChecker(load_map(ROOT_DIR / "maps" / "warehouse.yaml"))
    for stage in ("astar", "improved", "smoothed"):
        st = rec[stage]
        true = raw.min_clearance(np.asarray(st["path"]))
        assert st["min_clearance"] == pytest.approx(true, abs=1e-6)
        assert st["min_clearance"] >= radius - 1e-6
        assert st["clearance_margin"] == pytest.approx(st["min_clearance"] - radius)


def test_plot_legend_is_not_cut_off_on_tall_maps(tmp_path):
    from PIL import Image

    p = tmp_path / "tall.map"
    rows = ["." * 12] * 20 + ["." + "@" * 10 + "."] * 40 + ["." * 12] * 20
    p.write_text(f"type octile\nheight {len(rows)}\nwidth 12\nmap\n" + "\n".join(rows) + "\n")
    out = tmp_path / "tall.png"
    assert run("plan", p, "--start", 0.5, 0.5, "--goal", 11.5, 79.5, "--plot", out).returncode == 0
    a = np.asarray(Image.open(out).convert("L"))
    assert a[:, -4:].min() > 200, "something drawn reaches the right edge of the image (cut off)"
    assert a.shape[0] <= 10 * 120 + 100  # a tall map does not make a metre-high page


def test_plan_tiny_spacing_is_refused_quickly():
    import time

    t0 = time.perf_counter()
    _one_error_line(run("plan", "paper40", "--spacing", "1e-6"), "spacing")
    assert time.perf_counter() - t0 < 20


def test_plan_on_a_yaml_image_says_where_the_origin_is(tmp_path):
    import shutil

    for name in ("warehouse.yaml", "warehouse.pgm"):
        shutil.copy(ROOT_DIR / "maps" / name, tmp_path / name)
    res = run("plan", tmp_path / "warehouse.pgm", "--resolution", 0.05, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "warehouse.pgm is the image of warehouse.yaml" in res.stderr


def test_plan_yaml_with_a_subnormal_resolution_is_one_line_exit_2(tmp_path):
    # OccupancyGrid accepted 1e-320 and plan then raised IndexError (traceback, exit 1)
    from PIL import Image

    Image.fromarray(np.full((6, 10), 254, np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 1e-320\norigin: [0, 0, 0]\n")
    _one_error_line(run("plan", tmp_path / "m.yaml"), "resolution")


def test_plan_on_a_folder_or_device_is_one_line_exit_2(tmp_path):
    (tmp_path / "d.map").mkdir()
    _one_error_line(run("plan", tmp_path / "d.map"), "is a folder")
    _one_error_line(run("plan", "/dev/zero"), "is a device")


def test_scenarios_jsonl_never_overwrites_the_map(tmp_path):
    import shutil

    shutil.copy(movingai("arena.map"), tmp_path / "arena.map")
    shutil.copy(movingai("arena.map.scen"), tmp_path / "arena.map.scen")
    before = (tmp_path / "arena.map").read_bytes()
    res = run("scenarios", tmp_path / "arena.map.scen", "--limit", 1, "--jsonl", tmp_path / "arena.map")
    _one_error_line(res, "--jsonl .*input")
    assert (tmp_path / "arena.map").read_bytes() == before


# -- --shortest (issue 13.2) -----------------------------------------------------------------------


def test_plan_shortest_stage_json_text_and_plot(tmp_path):
    from ompl_improved_astar.shortest import shortest_path

    arena = movingai("arena.map")
    grid = OccupancyGrid.from_movingai(arena)
    args = ["plan", arena, "--cells", "--start", 1, 3, "--goal", 40, 40]
    res = run(*args, "--json", "--shortest")
    assert res.returncode == 0, res.stderr
    rec = json.loads(res.stdout)
    st = rec["shortest"]
    for key in ("path", "length", "inflection_points", "time_s", "turning_angle", "min_clearance",
                "expansions", "checks", "points", "collision_free"):
        assert key in st, key
    assert set(rec["smoothed"]) - {"fallback", "repairs", "sharp_corners", "message"} <= set(st)
    path = np.asarray(st["path"])
    np.testing.assert_allclose(path[[0, -1]], [(1.5, 3.5), (40.5, 40.5)])
    assert st["length"] == pytest.approx(shortest_path(grid, (1, 3), (40, 40), cells=True).length, abs=1e-9)
    for p, q in zip(path[:-1], path[1:]):
        assert reference_segment_free(grid.occupied, p, q), (p, q)
    for other in ("astar", "improved", "smoothed"):
        assert st["length"] <= rec[other]["length"] + 1e-9
    assert rec["options"]["shortest"] is True
    assert "shortest" not in json.loads(run(*args, "--json").stdout)  # only when asked for

    text = run(*args, "--shortest").stdout
    row = next(ln for ln in text.splitlines() if ln.startswith("shortest "))
    assert float(row.split()[1]) == pytest.approx(st["length"], abs=1e-3)
    assert "length over the exact optimum: astar +" in text
    assert "shortest" not in run(*args).stdout

    out = tmp_path / "p.png"
    assert run(*args, "--shortest", "--plot", out).returncode == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_draws_the_shortest_stage_in_its_own_style(tmp_path):
    from PIL import Image

    from ompl_improved_astar.pipeline import plan
    from ompl_improved_astar.plot import STAGE_STYLE, plot_plan

    occ = np.zeros((20, 20), bool)
    occ[4:16, 8:12] = True
    grid = OccupancyGrid(occ)
    r = plan(grid, (1.5, 1.5), (18.5, 18.5), shortest=True)
    style = STAGE_STYLE["shortest"]
    assert style["color"] not in {STAGE_STYLE[s]["color"] for s in ("astar", "improved", "smoothed")}
    out = plot_plan(grid, r, tmp_path / "s.png", stages=["shortest"])
    a = np.asarray(Image.open(out).convert("RGB")).astype(int)
    want = np.array([int(style["color"][i:i + 2], 16) for i in (1, 3, 5)])
    assert (np.abs(a - want).sum(axis=2) < 30).sum() > 50  # the path is drawn in the shortest colour
    out = plot_plan(grid, r, tmp_path / "n.png", stages=["smoothed"])
    a = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert (np.abs(a - want).sum(axis=2) < 30).sum() == 0


def test_plan_shortest_with_a_radius_is_on_the_inflated_grid_and_no_stage_without_a_path(tmp_path):
    from ompl_improved_astar.checkers import GridSegmentChecker
    from ompl_improved_astar.shortest import shortest_path

    p = tmp_path / "block.map"
    rows = ["." * 14] * 5 + ["......@@......"] * 4 + ["." * 14] * 5
    p.write_text("type octile\nheight 14\nwidth 14\nmap\n" + "\n".join(rows) + "\n")
    raw = OccupancyGrid.from_movingai(p)
    args = ["plan", p, "--cells", "--start", 1, 6, "--goal", 12, 7, "--json", "--shortest"]
    lengths = []
    for r in (0.0, 0.4, 1.0, 1.6):
        rec = json.loads(run(*args, "--radius", r).stdout)
        m = rec["shortest"]
        want = shortest_path(raw.inflate(r), (1, 6), (12, 7), cells=True).length
        assert m["length"] == pytest.approx(want, abs=1e-9)
        assert m["min_clearance"] == pytest.approx(GridSegmentChecker(raw).min_clearance(np.asarray(m["path"])))
        if r > 0:
            assert m["clearance_margin"] == pytest.approx(m["min_clearance"] - r)
        assert m["length"] <= rec["improved"]["length"] + 1e-9
        lengths.append(m["length"])
    assert lengths[0] == lengths[1] < lengths[2] < lengths[3]  # the radius pushes it off the block

    p = tmp_path / "gap.map"
    rows = ["....@....", "....@....", ".........", "....@....", "....@...."]
    p.write_text("type octile\nheight 5\nwidth 9\nmap\n" + "\n".join(rows) + "\n")
    args = ["plan", p, "--cells", "--start", 0, 0, "--goal", 8, 0, "--json", "--shortest"]
    assert "shortest" in json.loads(run(*args, "--radius", 0.4).stdout)
    blocked = run(*args, "--radius", 0.6)  # the robot no longer fits through the gap
    assert blocked.returncode == 1
    rec = json.loads(blocked.stdout)
    assert rec["found"] is False and "shortest" not in rec


def test_scenarios_shortest_stage_and_summary(tmp_path):
    from ompl_improved_astar.shortest import shortest_path

    scen = movingai("arena.map.scen")
    out = tmp_path / "arena.jsonl"
    res = run("scenarios", scen, "--limit", 6, "--every", 7, "--shortest", "--jsonl", out)
    assert res.returncode == 0, res.stderr
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    grid = OccupancyGrid.from_movingai(movingai("arena.map"))
    problems = read_scenarios(scen)[::7][:6]
    for rec, prob in zip(recs, problems, strict=True):
        want = shortest_path(grid, prob.start, prob.goal, cells=True).length
        assert rec["shortest"]["length"] == pytest.approx(want, abs=1e-9)
        assert rec["shortest"]["length"] <= rec["optimal_length"] + 1e-9  # any-angle <= octile grid
    summary = res.stdout.strip().splitlines()[-1]
    assert "mean length over the exact optimum: astar +" in summary and "improved +" in summary
    res = run("scenarios", scen, "--limit", 2, "--jsonl", out)
    assert "exact optimum" not in res.stdout
    assert all("shortest" not in json.loads(line) for line in out.read_text().splitlines())
