"""Benchmark campaigns: OMPL log + SQLite database with our columns, plots, map specs, bad input."""

from __future__ import annotations

import json
import math
import os
import sqlite3
import subprocess
import sys

import numpy as np
import pytest
from conftest import movingai
from reference import reference_point_free, reference_segment_free

from ompl_improved_astar import OccupancyGrid
from ompl_improved_astar.fcl.geometry import GRID_EPS
from ompl_improved_astar.scenarios import read_scenarios
from ompl_improved_astar.tools import benchmark
from ompl_improved_astar.tools.benchmark import BenchmarkError, parse_map_spec, run_campaign

# a 16x16 Moving AI map: a wall with a gap, a block, and two diagonally touching cells
ROWS = [
    "................",
    "................",
    "......@.........",
    "......@.........",
    "......@...@@@...",
    "......@...@@@...",
    "......@.........",
    "......@.........",
    "......@......@..",
    "......@.....@...",
    "................",
    "................",
    "......@.........",
    "......@.........",
    "......@.........",
    "................",
]
START, GOAL = (1.5, 1.5), (14.5, 14.5)


def write_map(path):
    path.write_text("type octile\nheight 16\nwidth 16\nmap\n" + "\n".join(ROWS) + "\n")
    return path


def occupancy():
    return np.array([[c == "@" for c in row] for row in ROWS])


def table_columns(con, table):
    return {row[1] for row in con.execute(f"PRAGMA table_info({table})")}


def runs_by_planner(con):
    rows = con.execute(
        "SELECT p.name, r.* FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id ORDER BY r.id"
    )
    names = [d[0] for d in rows.description]
    out = {}
    for row in rows.fetchall():
        d = dict(zip(names[1:], row[1:], strict=True))
        out.setdefault(row[0], []).append(d)
    return out


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    d = tmp_path_factory.mktemp("bench")
    m = write_map(d / "tiny.map")
    cwd = tmp_path_factory.mktemp("cwd")  # run from an empty folder: nothing may land there
    old = os.getcwd()
    os.chdir(cwd)
    try:
        res = run_campaign(
            [str(m)],
            "ImprovedAStar,RRTConnect",
            runs=2,
            time=0.5,
            out=d / "out",
            start=START,
            goal=GOAL,
            progress=False,
        )
    finally:
        os.chdir(old)
    res.cwd = cwd
    return res


def test_nothing_is_written_into_the_working_directory(campaign):
    """OMPL's Benchmark writes <host>_<date>.console into the cwd unless told not to."""
    assert sorted(p.name for p in campaign.cwd.iterdir()) == []


def test_our_planner_parameters_reach_the_database(campaign):
    """OMPL fills a planner's configuration from params(), unusable from Python in 2.0.1."""
    from ompl import base as ob

    from ompl_improved_astar.planners import ImprovedAStar

    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 16.0)
    expected = ImprovedAStar(ob.SpaceInformation(space), grid=OccupancyGrid(occupancy()))
    con = sqlite3.connect(campaign.database)
    ((settings,),) = con.execute(
        "SELECT settings FROM plannerConfigs WHERE name = 'geometric_ImprovedAStar'"
    ).fetchall()
    got = dict(
        (k.strip(), v.strip())
        for k, _, v in (ln.lstrip(";").partition("=") for ln in settings.splitlines())
        if k.strip()
    )
    for name, value in expected.get_params().items():
        assert got.get(name) == value, (name, settings)
    # and OMPL's own space parameters are still there
    assert "longest_valid_segment_fraction" in got


def test_database_holds_every_planner_and_run(campaign):
    con = sqlite3.connect(campaign.database)
    by_planner = runs_by_planner(con)
    assert set(by_planner) == {"geometric_ImprovedAStar", "geometric_RRTConnect"}
    assert all(len(v) == 2 for v in by_planner.values())
    ((name, runcount),) = con.execute("SELECT name, runcount FROM experiments").fetchall()
    assert name == "tiny" and runcount == 2
    # ompl_benchmark_statistics' views (Planner Arena reads them) and the enum table
    views = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'view'")}
    assert {"bestPlannerConfigs", "bestPlannerConfigsPerExperiment"} <= views
    assert con.execute("SELECT count(*) FROM enums WHERE name = 'status'").fetchone()[0] > 0


def test_database_has_our_columns(campaign):
    con = sqlite3.connect(campaign.database)
    cols = table_columns(con, "runs")
    ours = {" ".join(p.split()[:-1]).replace(" ", "_") for p in benchmark.EXTRA_PROPERTIES}
    # astar expansions exist only for our planners, motion checks only with the exact validator
    assert ours <= cols, sorted(ours - cols)
    # beside OMPL's own columns
    assert {"time", "solution_length", "simplified_solution_length", "status", "solved"} <= cols


def test_metric_values_are_plausible(campaign):
    con = sqlite3.connect(campaign.database)
    straight = math.dist(START, GOAL)
    for planner, runs in runs_by_planner(con).items():
        for r in runs:
            assert r["solved"] == 1, planner
            for prefix in ("solution", "simplified_solution", "ias_simplified_solution"):
                length = r[f"{prefix}_length"]
                assert length >= straight - 1e-9
                assert r[f"{prefix}_inflection_points"] >= 0
                assert float(r[f"{prefix}_inflection_points"]).is_integer()
                assert r[f"{prefix}_turning_angle"] >= 0
                assert r[f"{prefix}_bending_energy"] >= 0
                assert r[f"{prefix}_min_clearance"] >= 0
                # the straight line crosses the wall: a valid path must turn
                assert r[f"{prefix}_turning_angle"] > 0
                assert r[f"{prefix}_exact_valid"] == 1  # every motion was checked exactly
            assert r["state_checks"] > 0 and r["collision_checks"] >= r["state_checks"]
            if planner == "geometric_ImprovedAStar":
                assert r["astar_expansions"] > 0
            else:
                assert r["astar_expansions"] is None


def test_log_and_database_agree(campaign):
    """Our properties are in OMPL's log text, and the database holds the same values."""
    (log,) = campaign.logs
    text = log.read_text()
    assert "solution inflection points INTEGER" in text
    assert "ias simplified solution length REAL" in text
    # parse the log the OMPL way: property names, then "; "-separated runs
    lines = text.splitlines()
    i = lines.index("geometric_RRTConnect")
    ncommon = int(lines[i + 1].split()[0])
    j = i + 2 + ncommon
    nprops = int(lines[j].split()[0])
    props = lines[j + 1 : j + 1 + nprops]
    nruns = int(lines[j + 1 + nprops].split()[0])
    values = [ln.split("; ")[:-1] for ln in lines[j + 2 + nprops : j + 2 + nprops + nruns]]
    k = props.index("solution turning angle REAL")
    con = sqlite3.connect(campaign.database)
    db = [r["solution_turning_angle"] for r in runs_by_planner(con)["geometric_RRTConnect"]]
    assert [float(v[k]) for v in values] == pytest.approx(db)


def test_recorded_paths_are_collision_free_and_connect_the_query(campaign):
    occ = occupancy()
    kinds = set()
    for r in campaign.records:
        for kind, pts in r.paths.items():
            kinds.add((r.unit.planner, kind))
            assert np.allclose(pts[0], START) and np.allclose(pts[-1], GOAL)
            assert all(
                reference_segment_free(occ, pts[i], pts[i + 1]) for i in range(len(pts) - 1)
            ), (r.unit.planner, kind)
    assert {
        (p, k) for p in ("ImprovedAStar", "RRTConnect") for k in benchmark.PATH_PREFIXES
    } == kinds
    # paths.json holds the same paths
    saved = json.loads((campaign.out / "paths.json").read_text())
    assert len(saved) == sum(len(r.paths) for r in campaign.records)
    by_key = {(p["planner"], p["run"], p["kind"]): np.array(p["points"]) for p in saved}
    for r in campaign.records:
        for kind, pts in r.paths.items():
            assert np.allclose(by_key[(r.unit.planner, r.unit.run, kind)], pts, atol=1e-6)


def obstacle_geometry():
    """Shapely union of the obstacle cells and a frame outside the map (independent of the code)."""
    from shapely.geometry import box
    from shapely.ops import unary_union

    cells = [box(c, r, c + 1, r + 1) for r, c in np.argwhere(occupancy())]
    frame = box(-1, -1, 17, 17).difference(box(0, 0, 16, 16))
    return unary_union([*cells, frame])


def test_min_clearance_matches_shapely(campaign):
    from shapely.geometry import LineString

    obstacles = obstacle_geometry()
    for r in campaign.records:
        for kind, pts in r.paths.items():
            d = LineString(pts).distance(obstacles)
            got = float(r.properties[f"{kind} min clearance REAL"])
            assert got == pytest.approx(d, abs=1e-9), (r.unit.planner, kind)


def test_figures_are_written(campaign):
    names = {f.name for f in campaign.figures}
    assert names == {"tiny_boxplots.png", "tiny_paths.png"}
    for f in campaign.figures:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f.parent == campaign.database.parent


def test_figures_can_be_redrawn_from_the_database(campaign, tmp_path):
    from ompl_improved_astar.tools.benchmark.plots import plot_campaign, read_runs

    runs = read_runs(campaign.database)
    assert set(runs["tiny"]) == {"ImprovedAStar", "RRTConnect"}
    assert all(len(v["time"]) == 2 for v in runs["tiny"].values())
    figures = plot_campaign(campaign.database, out=tmp_path)  # paths from paths.json
    assert sorted(f.name for f in figures) == ["tiny_boxplots.png", "tiny_paths.png"]
    assert all(f.read_bytes()[:4] == b"\x89PNG" for f in figures)


def test_summary_table_lists_every_planner(campaign):
    text = campaign.summary_path.read_text()
    rows = [ln for ln in text.splitlines() if ln.startswith("| tiny |")]
    assert [r.split("|")[2].strip() for r in rows] == ["ImprovedAStar", "RRTConnect"]
    assert all("100%" in r.split("|")[3] for r in rows)


def test_exact_valid_flag_matches_reference_with_discrete_validator(tmp_path):
    """OMPL's discrete validator may clip corners: the flag says what the exact reference says."""
    m = write_map(tmp_path / "tiny.map")
    res = run_campaign(
        [str(m)],
        "RRT,PRM",
        runs=3,
        time=0.2,
        out=tmp_path / "out",
        start=START,
        goal=GOAL,
        motion_validator="discrete",
        plots=False,
        progress=False,
    )
    occ = occupancy()
    seen = 0
    for r in res.records:
        assert "motion checks INTEGER" not in r.properties
        for kind in ("solution", "simplified solution", "ias simplified solution"):
            pts = r.paths.get(kind)
            if pts is None:
                continue
            seen += 1
            expected = all(
                reference_segment_free(occ, pts[i], pts[i + 1]) for i in range(len(pts) - 1)
            )
            assert r.properties[f"{kind} exact valid BOOLEAN"] == str(int(expected)), kind
    assert seen >= 6


def test_parallel_jobs_give_every_unit(tmp_path):
    m = write_map(tmp_path / "tiny.map")
    res = run_campaign(
        [str(m)],
        ["AStar", "RRTConnect"],
        runs=2,
        time=0.2,
        out=tmp_path / "out",
        start=START,
        goal=GOAL,
        jobs=2,
        plots=False,
        progress=False,
    )
    con = sqlite3.connect(res.database)
    counts = dict(
        con.execute(
            "SELECT p.name, count(*) FROM runs r "
            "JOIN plannerConfigs p ON r.plannerid = p.id GROUP BY p.name"
        ).fetchall()
    )
    assert counts == {"geometric_AStar": 2, "geometric_RRTConnect": 2}


# -- map specs ------------------------------------------------------------------------------


def test_scenario_selection_uses_scenario_cells():
    scen = movingai("arena.map.scen")
    problems = parse_map_spec(f"{scen}:3,7-8")
    assert [p.index for p in problems] == [3, 7, 8]
    sc = read_scenarios(scen)
    for p in problems:
        s = sc[p.index]
        assert p.start == (s.start[0] + 0.5, s.start[1] + 0.5)
        assert p.goal == (s.goal[0] + 0.5, s.goal[1] + 0.5)
        assert p.optimal_length == s.optimal_length
    # FILE.map:SEL finds the .scen beside the map
    assert parse_map_spec(f"{movingai('arena.map')}:3") == problems[:1]


def test_default_query_is_free_and_reachable(tmp_path):
    m = write_map(tmp_path / "tiny.map")
    (p,) = parse_map_spec(str(m))
    occ = occupancy()
    assert reference_point_free(occ, p.start) and reference_point_free(occ, p.goal)
    assert math.dist(p.start, (0, 0)) < 3 and math.dist(p.goal, (16, 16)) < 3
    grid = OccupancyGrid.from_movingai(m)
    from ompl_improved_astar import astar

    assert astar(grid, p.start, p.goal).found


@pytest.mark.parametrize(
    "spec, match",
    [
        ("arena.map.scen:99999", "out of range"),
        ("arena.map.scen:a,b", "problem selection"),
    ],
)
def test_bad_scenario_selection(spec, match):
    with pytest.raises(BenchmarkError, match=match):
        parse_map_spec(str(movingai("arena.map.scen")).replace("arena.map.scen", spec))


# -- bad input: clear errors before any run -------------------------------------------------


@pytest.fixture
def no_runs(monkeypatch):
    def fail(unit):
        raise AssertionError("a run started before the input was checked")

    monkeypatch.setattr(benchmark.run, "run_unit", fail)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            dict(planners="RRTstar,NoSuchPlanner"),
            r"unknown planner 'NoSuchPlanner'; valid names: .*ImprovedAStar.*RRTstar",
        ),
        (dict(planners=""), "empty"),
        (dict(planners="PRM,PRM"), "twice"),
        (dict(time=0), "`time`"),
        (dict(time=-1.0), "`time`"),
        (dict(time=float("nan")), "`time`"),
        (dict(runs=0), "`runs`"),
        (dict(runs=2.5), "`runs`"),
        (dict(jobs=0), "`jobs`"),
        (dict(motion_validator="fuzzy"), "motion_validator"),
    ],
)
def test_bad_input_raises_before_any_run(tmp_path, no_runs, kwargs, match):
    m = write_map(tmp_path / "tiny.map")
    args = dict(planners="PRM", runs=1, time=0.1, out=tmp_path / "out", progress=False)
    args.update(kwargs)
    with pytest.raises(BenchmarkError, match=match):
        run_campaign([str(m)], **args)
    assert not (tmp_path / "out" / "benchmark.db").exists()


def test_unwritable_output_folder(tmp_path, no_runs):
    m = write_map(tmp_path / "tiny.map")
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    with pytest.raises(BenchmarkError, match="not writable"):
        run_campaign([str(m)], "PRM", runs=1, time=0.1, out=blocker / "sub", progress=False)


def test_missing_map(tmp_path, no_runs):
    from ompl_improved_astar import MapFileNotFoundError

    with pytest.raises(MapFileNotFoundError, match="nope.map"):
        run_campaign(
            [str(tmp_path / "nope.map")], "PRM", runs=1, time=0.1, out=tmp_path, progress=False
        )


def test_cli_bad_planner_exit_code_2(tmp_path):
    m = write_map(tmp_path / "tiny.map")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ompl_improved_astar",
            "benchmark",
            str(m),
            "--planners",
            "RRTstar,Bogus",
            "--runs",
            "1",
            "--time",
            "0.1",
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "unknown planner 'Bogus'" in proc.stderr and "RRTConnect" in proc.stderr
    assert proc.stdout == ""


def test_fcl_backend_keeps_the_disc_clear(tmp_path):
    """collision="fcl": every path keeps a disc of the radius off the obstacles (shapely check)."""
    from shapely.geometry import LineString

    radius = 0.3
    m = write_map(tmp_path / "tiny.map")
    res = run_campaign(
        [str(m)],
        "ImprovedAStar,RRTConnect",
        runs=2,
        time=2.0,  # RRTConnect stops at its first solution; room for a loaded machine
        out=tmp_path / "out",
        start=START,
        goal=GOAL,
        collision="fcl",
        radius=radius,
        plots=False,
        progress=False,
    )
    obstacles = obstacle_geometry()
    checked = 0
    for r in res.records:
        assert r.properties["solved BOOLEAN"] == "1"
        for kind in ("solution", "ias simplified solution"):
            pts = r.paths[kind]
            d = LineString(pts).distance(obstacles)
            # the FCL world's obstacles are shrunk by GRID_EPS cells (1 m cells here): a path
            # its checks accept may come that much closer (seen: 8.6e-6 m, about 1 run in 15)
            assert d >= radius - GRID_EPS, (r.unit.planner, kind, d)
            assert r.properties[f"{kind} exact valid BOOLEAN"] == "1"
            assert float(r.properties[f"{kind} min clearance REAL"]) == pytest.approx(
                d - radius, abs=1e-4
            )  # FCL tolerance
            checked += 1
    assert checked == 8


def test_approximate_solutions_do_not_count_as_solved(tmp_path):
    """A walled-off goal: RRTstar reports approximate paths; they are not solutions anywhere."""
    from ompl_improved_astar.tools.benchmark.plots import read_runs

    m = tmp_path / "walled.map"
    rows = ["." * 10] * 4 + ["@" * 10] + ["." * 10] * 3
    m.write_text("type octile\nheight 8\nwidth 10\nmap\n" + "\n".join(rows) + "\n")
    res = run_campaign(
        [str(m)],
        "ImprovedAStar,RRTstar",
        runs=2,
        time=0.2,
        out=tmp_path / "out",
        start=(1.5, 1.5),
        goal=(8.5, 6.5),
        plots=False,
        progress=False,
    )
    for r in res.records:
        assert r.properties["solved BOOLEAN"] == "0"
        if r.unit.planner == "RRTstar":  # the premise: OMPL recorded an approximate path
            assert r.properties["approximate solution BOOLEAN"] == "1"
            assert "solution length REAL" in r.properties
    rows = {row["planner"]: row for row in res.summary}
    assert rows["RRTstar"]["solved"] == 0 and rows["RRTstar"]["length"] is None
    assert rows["ImprovedAStar"]["solved"] == 0
    runs = read_runs(res.database)["walled"]
    assert runs["RRTstar"]["solution_length"] == [] and len(runs["RRTstar"]["time"]) == 2


def test_cli_prints_the_summary_table(tmp_path, capsys):
    from ompl_improved_astar.cli import build_parser

    m = write_map(tmp_path / "tiny.map")
    out = tmp_path / "out"
    args = build_parser().parse_args(
        ["benchmark", str(m), "--planners", "AStar,PRM", "--runs", "1", "--time", "0.2",
         "--out", str(out), "--start", "1.5", "1.5", "--goal", "14.5", "14.5", "--no-progress"]
    )  # fmt: skip
    assert args.run(args) == 0
    printed = capsys.readouterr().out
    assert printed == (out / "summary.md").read_text()
    assert [ln.split("|")[2].strip() for ln in printed.splitlines()[2:]] == ["AStar", "PRM"]
    assert {p.name for p in out.iterdir()} >= {
        "tiny.log", "benchmark.db", "summary.md", "paths.json", "tiny_boxplots.png", "tiny_paths.png"
    }  # fmt: skip


def test_any_angle_shortest_runs_in_a_campaign_beside_our_other_planners(tmp_path):
    """Issue 13.2: `benchmark --planners AnyAngleShortest,...`; its solution is the exact optimum."""
    from ompl_improved_astar.shortest import shortest_path

    m = write_map(tmp_path / "tiny.map")
    res = run_campaign([str(m)], "AnyAngleShortest,ImprovedAStar,AStar", runs=1, time=2.0,
                       out=tmp_path / "out", start=START, goal=GOAL, progress=False)
    rows = {p: r[0] for p, r in runs_by_planner(sqlite3.connect(res.database)).items()}
    assert set(rows) == {"geometric_AnyAngleShortest", "geometric_ImprovedAStar", "geometric_AStar"}
    assert all(r["solved"] == 1 for r in rows.values())
    best = shortest_path(OccupancyGrid(occupancy()), START, GOAL).length
    assert rows["geometric_AnyAngleShortest"]["solution_length"] == pytest.approx(best, abs=1e-4)  # the log rounds
    assert rows["geometric_AnyAngleShortest"]["solution_exact_valid"] == 1
    for other in ("geometric_ImprovedAStar", "geometric_AStar"):
        assert rows["geometric_AnyAngleShortest"]["solution_length"] <= rows[other]["solution_length"] + 1e-4
