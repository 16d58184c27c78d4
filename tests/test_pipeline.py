"""Tests of pipeline.py: A* -> improved -> smoothed on random maps, the JSON contract."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import reference_astar_cost
from test_simplify import free_by_reference, random_grid

from ompl_improved_astar import InputError, OccupancyGrid, QueryError
from ompl_improved_astar.metrics import path_length
from ompl_improved_astar.pipeline import plan, plan_cells

STAGE_KEYS = {
    "path",
    "length",
    "inflection_points",
    "time_s",
    "turning_angle",
    "smoothness",
    "max_curvature",
    "min_clearance",
}


def assert_free(grid, points):
    units = grid.world_to_grid_units(points)
    for p, q in zip(units[:-1], units[1:]):
        assert free_by_reference(grid.occupied, p, q), (p, q)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    seed=st.integers(0, 100_000),
    connectivity=st.sampled_from([4, 8]),
    corner_cutting=st.booleans(),
    pruning=st.sampled_from(["paper", "repeat"]),
    k=st.integers(1, 3),
    resolution=st.sampled_from([1.0, 0.5, 0.05]),
)
def test_every_stage_is_free_and_improved_is_never_longer(
    seed, connectivity, corner_cutting, pruning, k, resolution
):
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(5, 24, 2))
    occ = random_grid(rng, rows, cols, rng.uniform(0.05, 0.4), int(rng.integers(1, 4)))
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    (sr, sc), (gr, gc) = free[rng.choice(len(free), 2, replace=False)]
    origin = (-3.0, 7.25)
    grid = OccupancyGrid(occ, resolution, origin)
    # arbitrary points inside the chosen free cells (not only centres)
    start = grid.grid_units_to_world([sc + rng.uniform(0.01, 0.99), sr + rng.uniform(0.01, 0.99)])
    goal = grid.grid_units_to_world([gc + rng.uniform(0.01, 0.99), gr + rng.uniform(0.01, 0.99)])
    opts = dict(
        connectivity=connectivity,
        corner_cutting=corner_cutting,
        pruning=pruning,
        bisection_factor=k,
    )
    r = plan(grid, start, goal, **opts)
    ref = reference_astar_cost(occ, (sc, sr), (gc, gr), connectivity, corner_cutting)
    assert r.found == math.isfinite(ref)
    d = r.to_dict()
    json.dumps(d, allow_nan=False)
    if not r.found:
        assert list(r.stages) == ["astar"]
        assert d["astar"]["path"] == [] and d["astar"]["length"] is None
        assert "improved" not in d and "smoothed" not in d
        return
    assert list(r.stages) == ["astar", "improved", "smoothed"]
    for name, stage in r.stages.items():
        P = stage.points
        assert np.array_equal(P[0], start) and np.array_equal(P[-1], goal), name
        assert_free(grid, P)
        assert stage.extras["collision_free"]
        assert STAGE_KEYS <= set(d[name])
    a, i, s = (r.stages[n].metrics for n in ("astar", "improved", "smoothed"))
    assert i["length"] <= a["length"] + 1e-9
    assert s["length"] <= i["length"] + 1e-9 or r.stages["smoothed"].extras["fallback"]
    assert not r.stages["smoothed"].extras["fallback"]
    # deterministic
    again = plan(grid, start, goal, **opts).to_dict()
    for name in ("astar", "improved", "smoothed"):
        assert again[name]["path"] == d[name]["path"]


def test_json_contract_and_reduction():
    occ = np.zeros((12, 12), bool)
    occ[2:9, 4:7] = True
    grid = OccupancyGrid(occ, name="block")
    # the paper's A* (its staircase path is what the smoothness ordering below is about)
    r = plan(grid, (1.5, 1.5), (10.5, 10.5), algorithm="astar")
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert d["found"] is True and d["map"] == "block"
    assert d["astar"]["algorithm"] == d["options"]["algorithm"] == "astar"
    assert d["start"] == [1.5, 1.5] and d["goal"] == [10.5, 10.5]
    assert {"expansions"} <= set(d["astar"])
    assert d["improved"]["rounds"] == 1
    assert isinstance(d["smoothed"]["fallback"], bool)
    la, li = d["astar"]["length"], d["improved"]["length"]
    assert d["reduction"]["length_pct"] == pytest.approx(100 * (la - li) / la)
    na, ni = d["astar"]["inflection_points"], d["improved"]["inflection_points"]
    assert d["reduction"]["inflection_points_pct"] == pytest.approx(100 * (na - ni) / na)
    assert d["astar"]["length"] == pytest.approx(path_length(d["astar"]["path"]))
    assert d["reduction"]["length_pct"] > 0 and d["reduction"]["inflection_points_pct"] > 0
    assert d["smoothed"]["smoothness"] < d["improved"]["smoothness"] < d["astar"]["smoothness"]


def test_no_path():
    occ = np.zeros((5, 5), bool)
    occ[:, 2] = True
    r = plan(OccupancyGrid(occ), (0.5, 0.5), (4.5, 4.5))
    assert not r.found
    d = r.to_dict()
    assert d["found"] is False and set(d) >= {"astar", "start", "goal"}
    assert d["astar"]["path"] == [] and d["astar"]["length"] is None
    assert d["astar"]["expansions"] > 0 and d["astar"]["time_s"] >= 0


def test_cells_and_plan_cells():
    grid = OccupancyGrid(np.zeros((6, 6), bool), 0.5, (1.0, 2.0))
    r = plan_cells(grid, (0, 0), (5, 3), smoothing=False)
    assert list(r.stages) == ["astar", "improved"]
    np.testing.assert_allclose(r.stages["improved"].points, [[1.25, 2.25], [3.75, 3.75]])


def test_repeat_never_longer_than_paper_and_options():
    rng = np.random.default_rng(7)
    occ = random_grid(rng, 30, 30, 0.3, 2)
    occ[0, 0] = occ[29, 29] = False
    grid = OccupancyGrid(occ)
    p = plan(grid, (0.5, 0.5), (29.5, 29.5), pruning="paper")
    q = plan(grid, (0.5, 0.5), (29.5, 29.5), pruning="repeat")
    if p.found:
        assert (
            q.stages["improved"].metrics["length"] <= p.stages["improved"].metrics["length"] + 1e-9
        )
        assert q.stages["improved"].extras["rounds"] >= 1
        assert q.to_dict()["options"]["pruning"] == "repeat"


def test_default_spacing_is_a_quarter_cell():
    grid = OccupancyGrid(np.zeros((8, 8), bool), 0.2)
    r = plan(grid, (0.1, 0.1), (1.5, 0.1))
    assert r.options["spacing"] == pytest.approx(0.05)
    gaps = np.linalg.norm(np.diff(r.stages["smoothed"].points, axis=0), axis=1)
    assert gaps.max() <= 0.05 * 1.001


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(pruning="both"), r"`pruning`.*'both'"),
        (dict(spacing=0), r"`spacing`.*0"),
        (dict(spacing=-0.5), r"`spacing`.*-0\.5"),
        (dict(bisection_factor=0), r"`k`.*0"),
        (dict(bisection_factor=2.5), r"`k`.*2\.5"),
        (dict(connectivity=6), r"`connectivity`.*6"),
    ],
)
def test_bad_options(kwargs, match):
    grid = OccupancyGrid(np.zeros((4, 4), bool))
    with pytest.raises(InputError, match=match):
        plan(grid, (0.5, 0.5), (3.5, 3.5), **kwargs)


def test_bad_query():
    occ = np.zeros((4, 4), bool)
    occ[3, 3] = True
    grid = OccupancyGrid(occ)
    with pytest.raises(QueryError, match="goal"):
        plan(grid, (0.5, 0.5), (3.5, 3.5))
    with pytest.raises(QueryError, match="start"):
        plan(grid, (np.nan, 0.5), (1.5, 1.5))


@pytest.fixture(scope="module")
def arena():
    from conftest import movingai

    grid = OccupancyGrid.from_movingai(movingai("arena.map"))
    rows = [
        ln.split("\t")
        for ln in movingai("arena.map.scen").read_text().splitlines()[1:]
        if ln.strip()
    ]
    return grid, rows


def test_movingai_arena_every_20th_problem(arena):
    grid, rows = arena
    for f in rows[::20]:
        s, g = (int(f[4]), int(f[5])), (int(f[6]), int(f[7]))
        r = plan_cells(grid, s, g)
        assert r.found
        assert r.stages["astar"].extras["cost"] == pytest.approx(float(f[8]), abs=1e-6)
        for stage in r.stages.values():
            assert_free(grid, stage.points)
        assert r.stages["improved"].metrics["length"] <= r.stages["astar"].metrics["length"] + 1e-9


@settings(max_examples=40, deadline=None, derandomize=True)
@given(seed=st.integers(0, 100_000))
def test_stricter_checker_than_the_search_grid(seed):
    # A* plans on the raw grid, but pruning and smoothing use a checker on an inflated
    # grid: the A* path may collide under that checker. Nothing may crash, pruning must
    # not add collisions, and a smoothed curve that is not a fallback must be free.
    rng = np.random.default_rng(seed)
    occ = random_grid(rng, 16, 16, 0.15, 2)
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    (sr, sc), (gr, gc) = free[rng.choice(len(free), 2, replace=False)]
    grid = OccupancyGrid(occ)
    strict = OccupancyGrid(occ).inflate(0.6)
    from ompl_improved_astar import GridSegmentChecker

    r = plan_cells(grid, (sc, sr), (gc, gr), checker=GridSegmentChecker(strict))
    if not r.found:
        return

    def bad_segments(points):
        return sum(
            not free_by_reference(strict.occupied, p, q) for p, q in zip(points[:-1], points[1:])
        )

    a, i, s = (r.stages[n] for n in ("astar", "improved", "smoothed"))
    assert i.metrics["length"] <= a.metrics["length"] + 1e-9
    assert bad_segments(i.points) <= bad_segments(bisect_all(a.points))
    assert a.extras["collision_free"] == (bad_segments(a.points) == 0)
    if not s.extras["fallback"]:
        assert bad_segments(s.points) == 0
    else:
        np.testing.assert_array_equal(s.points, i.points)


def bisect_all(points):
    from ompl_improved_astar.simplify import bisect

    return bisect(points, 4)


#: per-stage keys README.md documents for ``plan --json`` (beyond STAGE_KEYS)
README_STAGE_KEYS = STAGE_KEYS | {"collision_free"}
README_EXTRA = {"astar": {"expansions", "cost"}, "improved": {"rounds"}, "smoothed": {"fallback"}}


def test_documented_keys_on_found_and_no_path_results():
    occ = np.zeros((5, 5), bool)
    found = plan(OccupancyGrid(occ), (0.5, 0.5), (4.5, 4.5)).to_dict()
    for name, extra in README_EXTRA.items():
        assert README_STAGE_KEYS | extra <= set(found[name]), name
    occ[:, 2] = True
    none = json.loads(
        json.dumps(plan(OccupancyGrid(occ), (0.5, 0.5), (4.5, 4.5)).to_dict(), allow_nan=False)
    )
    # the no-path A* stage used to lack collision_free (and points)
    assert README_STAGE_KEYS | README_EXTRA["astar"] <= set(none["astar"])
    assert none["astar"]["collision_free"] is None and none["astar"]["points"] == 0


def test_json_has_no_infinite_values_on_an_obstacle_free_map():
    # no obstacle: the clearance is unbounded, reported as null (not a made-up cap, not Infinity)
    d = plan(
        OccupancyGrid(np.zeros((1, 6), bool), 0.2, (-7.0, 3.0)), (0, 0), (5, 0), cells=True
    ).to_dict()
    text = json.dumps(d, allow_nan=False)
    assert "Infinity" not in text
    assert all(d[name]["min_clearance"] is None for name in ("astar", "improved", "smoothed"))


@pytest.mark.parametrize(
    "shape, res, origin, start, goal",
    [
        ((1, 7), 1.0, (0.0, 0.0), (0.0, 0.5), (7.0, 0.5)),  # 1xN, both ends on the map border
        ((1, 7), 0.1, (-3.0, 5.0), (-2.95, 5.0), (-2.35, 5.1)),  # on the lower and upper borders
        ((9, 1), 0.25, (2.0, -1.0), (2.125, -1.0), (2.125, 1.25)),  # Nx1
        (
            (6, 6),
            2.5,
            (100.0, -40.0),
            (102.5, -37.5),
            (112.5, -27.5),
        ),  # on cell corners, far origin
        ((4, 4), 0.5, (1.0, 1.0), (1.7, 1.3), (1.7, 1.3)),  # start == goal, off centre
    ],
)
def test_edge_case_queries_keep_their_end_points_and_stay_free(shape, res, origin, start, goal):
    grid = OccupancyGrid(np.zeros(shape, bool), res, origin)
    r = plan(grid, start, goal)
    assert r.found
    for name, st_ in r.stages.items():
        pts = st_.points
        assert len(pts) >= 2, name
        np.testing.assert_array_equal(pts[0], start)
        np.testing.assert_array_equal(pts[-1], goal)
        assert_free(grid, pts)
        assert st_.metrics["length"] >= math.dist(start, goal) - 1e-12
        if name != "astar":  # (A* detours through cell centres)
            assert st_.metrics["inflection_points"] == 0, name  # an empty map: straight on
    assert r.stages["improved"].metrics["length"] == pytest.approx(
        math.dist(start, goal), abs=1e-12
    )


def test_start_on_the_edge_of_an_obstacle_plans():
    occ = np.zeros((4, 6), bool)
    occ[0:3, 2] = True  # a wall at x in [2, 3] (cell units), rows 0..2
    grid = OccupancyGrid(occ, 0.5, (10.0, 20.0))
    start = grid.grid_units_to_world(
        (2.0, 0.5)
    )  # on the wall's left face: the floor cell is the wall
    r = plan(grid, start, grid.cell_to_world((5, 0)))
    assert r.found
    for st_ in r.stages.values():
        np.testing.assert_array_equal(st_.points[0], start)
        assert_free(grid, st_.points)


def test_clearance_with_a_radius_is_measured_on_the_raw_map():
    from ompl_improved_astar.checkers import GridSegmentChecker

    occ = np.zeros((20, 20), bool)
    occ[5:15, 8:12] = True
    raw = OccupancyGrid(occ, 0.1)
    grid = raw.inflate(0.25)
    r = plan(grid, (0.05, 0.05), (1.95, 1.95), clearance_checker=GridSegmentChecker(raw), radius=0.25)
    for stage in r.stages.values():
        m = stage.metrics
        assert m["min_clearance"] == pytest.approx(GridSegmentChecker(raw).min_clearance(stage.points))
        assert m["min_clearance"] >= 0.25 - 1e-9
        assert m["clearance_margin"] == pytest.approx(m["min_clearance"] - 0.25)
    assert "clearance_margin" not in plan(grid, (0.05, 0.05), (1.95, 1.95)).stages["astar"].metrics
    with pytest.raises(InputError, match="radius"):
        plan(grid, (0.05, 0.05), (1.95, 1.95), radius=-1)


def test_huge_bisection_factor_is_refused_quickly():
    import time

    grid = OccupancyGrid(np.pad(np.ones((2, 38), bool), ((19, 19), (0, 2))))
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="smaller bisection factor"):
        plan(grid, (0.5, 0.5), (0.5, 39.5), bisection_factor=10**6)
    assert time.perf_counter() - t0 < 2.0


def test_default_search_is_jps_where_it_applies_and_is_recorded():
    occ = np.zeros((12, 12), bool)
    occ[2:9, 4:7] = True
    grid = OccupancyGrid(occ, name="block")
    for kw, algo in (({}, "jps"), ({"connectivity": 4}, "astar"), ({"corner_cutting": True}, "astar"),
                     ({"algorithm": "astar"}, "astar")):
        r = plan(grid, (1.5, 1.5), (10.5, 10.5), **kw)
        d = r.to_dict()
        assert d["options"]["algorithm"] == d["astar"]["algorithm"] == algo, kw
    jps = plan(grid, (1.5, 1.5), (10.5, 10.5))
    ref = plan(grid, (1.5, 1.5), (10.5, 10.5), algorithm="astar")
    assert jps.stages["astar"].extras["cost"] == pytest.approx(ref.stages["astar"].extras["cost"], abs=1e-9)
    with pytest.raises(InputError):
        plan(grid, (1.5, 1.5), (10.5, 10.5), algorithm="jps", connectivity=4)


# -- the "shortest" stage (issue 13.2) ----------------------------------------------------------


@pytest.mark.parametrize("seed", range(12))
def test_shortest_stage_is_the_exact_optimum_and_below_every_other_stage(seed):
    """plan(shortest=True) adds the brute-force reference's optimum as the last stage."""
    from test_shortest import brute_force_reference

    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(6, 12, 2))
    occ = random_grid(rng, rows, cols, rng.uniform(0.15, 0.35), int(rng.integers(1, 3)))
    free = np.argwhere(~occ)
    s, g = free[rng.choice(len(free), 2, replace=False)]
    grid = OccupancyGrid(occ, name="rand")
    r = plan(grid, (s[1], s[0]), (g[1], g[0]), cells=True, shortest=True)
    if not r.found:
        assert "shortest" not in r.stages
        return
    assert list(r.stages) == ["astar", "improved", "smoothed", "shortest"]
    st_ = r.stages["shortest"]
    want = brute_force_reference(grid, grid.cell_to_world((s[1], s[0])), grid.cell_to_world((g[1], g[0])))
    assert st_.metrics["length"] == pytest.approx(want, abs=1e-6)
    for other in ("astar", "improved", "smoothed"):
        assert st_.metrics["length"] <= r.stages[other].metrics["length"] + 1e-9
    np.testing.assert_array_equal(st_.points[[0, -1]], r.stages["astar"].points[[0, -1]])
    assert_free(grid, st_.points)
    assert st_.extras["collision_free"] is True and st_.time_s > 0
    assert r.options["shortest"] is True
    np.testing.assert_array_equal(r.path, r.stages["smoothed"].points)  # the final path is unchanged


def test_shortest_stage_json_has_the_fields_of_the_other_stages():
    occ = np.zeros((12, 12), bool)
    occ[2:9, 4:7] = True
    r = plan(OccupancyGrid(occ, name="block"), (1.5, 1.5), (10.5, 10.5), shortest=True)
    d = json.loads(json.dumps(r.to_dict(), allow_nan=False))
    assert STAGE_KEYS <= set(d["shortest"])
    assert {"expansions", "checks", "points", "collision_free"} <= set(d["shortest"])
    assert d["shortest"]["length"] == pytest.approx(path_length(d["shortest"]["path"]))
    assert d["shortest"]["length"] < d["improved"]["length"]
    assert "shortest" not in plan(OccupancyGrid(occ), (1.5, 1.5), (10.5, 10.5)).to_dict()
    assert "shortest" not in plan(OccupancyGrid(occ), (1.5, 1.5), (10.5, 10.5)).options


def test_no_shortest_stage_when_the_goal_is_unreachable():
    occ = np.zeros((5, 5), bool)
    occ[:, 2] = True
    r = plan(OccupancyGrid(occ), (0.5, 0.5), (4.5, 4.5), shortest=True)
    assert not r.found and list(r.stages) == ["astar"]
    assert "shortest" not in r.to_dict()


def test_shortest_stage_with_a_radius_is_on_the_inflated_grid():
    """The optimum among the inflated grid's cells: never inside the radius, equal to shortest_path there."""
    from ompl_improved_astar.checkers import GridSegmentChecker
    from ompl_improved_astar.shortest import shortest_path

    occ = np.zeros((20, 20), bool)
    occ[5:15, 8:12] = True
    raw = OccupancyGrid(occ, 0.1)
    grid = raw.inflate(0.25)
    r = plan(grid, (0.05, 0.05), (1.95, 1.95), clearance_checker=GridSegmentChecker(raw), radius=0.25,
             shortest=True)
    st_ = r.stages["shortest"]
    assert st_.metrics["length"] == pytest.approx(shortest_path(grid, (0.05, 0.05), (1.95, 1.95)).length, abs=1e-12)
    assert st_.metrics["length"] > shortest_path(raw, (0.05, 0.05), (1.95, 1.95)).length + 0.1
    assert st_.metrics["min_clearance"] >= 0.25 - 1e-9
    assert st_.metrics["clearance_margin"] == pytest.approx(st_.metrics["min_clearance"] - 0.25)
    assert_free(grid, st_.points)
