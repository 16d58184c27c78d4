"""The taut pruning mode: shortest homotopic paths (funnel over the corridor of free runs)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import movingai, random_occupancy
from reference import reference_world

from ompl_improved_astar import GridSegmentChecker, InputError, OccupancyGrid, astar
from ompl_improved_astar.metrics import path_length
from ompl_improved_astar.scenarios import read_scenarios
from ompl_improved_astar.shortest import shortest_path
from ompl_improved_astar.simplify import prune_two_way
from ompl_improved_astar.taut import obstacle_islands, pull_taut, taut_prune

TOL = 1e-9


def _free_points(rng, occ, n, off_centre=True):
    free = np.argwhere(~occ)[:, ::-1].astype(float)  # (col, row)
    pts = free[rng.integers(len(free), size=n)] + 0.5
    if off_centre:
        # anywhere in the cell, edges and corners included
        pts += rng.choice([-0.5, 0.0, 0.5, 0.25, -0.3], size=(n, 2))
    return pts


def _assert_exactly_free(occ, path):
    world = reference_world(occ)
    for p, q in zip(path[:-1], path[1:]):
        assert world.segment_free(p, q), f"segment {p} -> {q} collides"


def _check_one(occ, s, g, rng_ok=True):
    """A* -> taut on one query; returns (taut, paper, optimum) lengths, or None if unreachable."""
    grid = OccupancyGrid(occ)
    res = astar(grid, s, g)
    if not res.found:
        return None
    checker = GridSegmentChecker(grid)
    r = taut_prune(res.path, checker)
    paper, _ = prune_two_way(res.path, checker, k=2, mode="paper")
    ref = shortest_path(grid, s, g)
    assert np.array_equal(r.path[0], res.path[0]) and np.array_equal(r.path[-1], res.path[-1])
    _assert_exactly_free(occ, r.path)
    assert r.length == pytest.approx(path_length(r.path), abs=1e-12)
    assert r.length <= path_length(paper) + TOL, "taut longer than the paper's pruning"
    assert r.length >= ref.length - TOL, "taut shorter than the exact optimum"
    assert r.length <= path_length(res.path) + TOL
    return r.length, path_length(paper), ref.length


def test_taut_on_random_maps_between_optimum_and_paper():
    rng = np.random.default_rng(2026)
    n = 0
    for _ in range(150):
        rows, cols = (int(v) for v in rng.integers(4, 28, size=2))
        occ = random_occupancy(rng, rows, cols, density=float(rng.uniform(0.05, 0.45)),
                               block=int(rng.integers(1, 3)))
        if (~occ).sum() < 2:
            continue
        s, g = _free_points(rng, occ, 2, off_centre=bool(rng.random() < 0.6))
        grid = OccupancyGrid(occ)
        if not (GridSegmentChecker(grid).point_free(s) and GridSegmentChecker(grid).point_free(g)):
            continue
        try:
            out = _check_one(occ, s, g)
        except Exception as exc:  # a start on a blocked edge etc.: not this test's subject
            if "start" in str(exc) or "goal" in str(exc):
                continue
            raise
        n += out is not None
    assert n > 80


def test_taut_is_the_optimum_without_islands():
    # a comb: every obstacle touches the border, so every path is homotopic
    occ = np.zeros((20, 30), dtype=bool)
    occ[0:15, 5] = occ[5:20, 10] = occ[0:15, 15] = occ[5:20, 20] = True
    grid = OccupancyGrid(occ)
    assert len(obstacle_islands(grid)) == 0
    s, g = (1.5, 1.5), (28.5, 18.5)
    res = astar(grid, s, g)
    r = taut_prune(res.path, GridSegmentChecker(grid))
    ref = shortest_path(grid, s, g)
    assert r.length == pytest.approx(ref.length, abs=1e-9)
    assert r.source == "astar"  # the paper candidate is skipped: it cannot change the class
    _assert_exactly_free(occ, r.path)


def test_pull_taut_bends_only_at_obstacle_corners():
    occ = np.zeros((10, 10), dtype=bool)
    occ[3:7, 3:7] = True
    grid = OccupancyGrid(occ)
    path = astar(grid, (1.5, 5.0), (8.5, 5.0)).path
    out = pull_taut(grid, path)
    assert path_length(out) == pytest.approx(2 * math.hypot(1.5, 2) + 4)
    for v in out[1:-1]:  # interior vertices are convex corners of the block
        assert tuple(v) in {(3.0, 3.0), (7.0, 3.0), (3.0, 7.0), (7.0, 7.0)}


def test_pull_taut_touching_and_pinch_rules():
    # a diagonal pinch (two obstacle cells touching at a corner) blocks; touching an edge is free
    occ = np.zeros((6, 6), dtype=bool)
    occ[2, 2] = occ[3, 3] = True
    grid = OccupancyGrid(occ)
    path = astar(grid, (0.5, 5.5), (5.5, 0.5)).path
    out = pull_taut(grid, path)
    _assert_exactly_free(occ, out)
    assert not np.any(np.all(out == [3.0, 3.0], axis=1)), "passed through the pinch point"
    # a path along an obstacle's edge stays on it
    occ = np.zeros((5, 5), dtype=bool)
    occ[2, 1:4] = True
    grid = OccupancyGrid(occ)
    along = np.array([[0.5, 2.0], [4.5, 2.0]])
    assert np.allclose(pull_taut(grid, along), along)


def test_pull_taut_rejects_bad_paths():
    occ = np.zeros((5, 5), dtype=bool)
    occ[2, 2] = True
    grid = OccupancyGrid(occ)
    with pytest.raises(InputError, match="not collision-free"):
        pull_taut(grid, [[0.5, 2.5], [4.5, 2.5]])
    with pytest.raises(InputError, match="path"):
        pull_taut(grid, [[0.5, 0.5]])
    with pytest.raises(InputError, match="path"):
        pull_taut(grid, [[0.5, 0.5], [np.nan, 1.0]])
    with pytest.raises(InputError, match="grid"):
        pull_taut(occ, [[0.5, 0.5], [1.5, 1.5]])


def test_taut_without_a_grid_falls_back_to_the_paper_pruning():
    occ = np.zeros((8, 8), dtype=bool)
    occ[2:6, 2:6] = True
    grid = OccupancyGrid(occ)
    path = astar(grid, (0.5, 0.5), (7.5, 7.5)).path
    los = GridSegmentChecker(grid)

    def checker(p, q):  # a plain callable: no grid to pull on
        return los(p, q)

    r = taut_prune(path, checker)
    assert r.source == "pruned"
    assert r.length == pytest.approx(path_length(prune_two_way(path, los)[0]))
    # given the grid explicitly, it pulls
    assert taut_prune(path, checker, grid=grid).source != "pruned"


@pytest.mark.parametrize(
    "name, scen, stride",
    [
        ("arena.map", "arena.map.scen", 4),
        ("random-64-64-20.map", "random-64-64-20-random-1.scen", 20),
        ("Paris_1_256.map", "Paris_1_256.map.scen", 60),
    ],
)
def test_taut_on_moving_ai_problems(name, scen, stride):
    grid = OccupancyGrid.from_movingai(movingai(name))
    ratios = []
    for sc in read_scenarios(movingai(scen))[::stride]:
        s, g = grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal)
        if np.array_equal(s, g):
            continue
        res = astar(grid, s, g)
        checker = GridSegmentChecker(grid)
        r = taut_prune(res.path, checker)
        paper, _ = prune_two_way(res.path, checker, k=2, mode="paper")
        ref = shortest_path(grid, s, g, checker=checker)
        assert ref.length - TOL <= r.length <= path_length(paper) + TOL
        assert GridSegmentChecker(grid).many(r.path[:-1], r.path[1:]).all()
        ratios.append(r.length / ref.length)
    assert np.mean(ratios) < 1.01


def test_taut_on_the_maze_is_the_optimum():
    grid = OccupancyGrid.from_movingai(movingai("maze512-1-0.map"))
    assert len(obstacle_islands(grid)) == 0
    scen = [s for s in read_scenarios(movingai("maze512-1-0.map.scen")) if 10 <= s.optimal_length <= 40]
    for sc in scen[:: max(1, len(scen) // 2)][:2]:
        s, g = grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal)
        res = astar(grid, s, g)
        r = taut_prune(res.path, GridSegmentChecker(grid))
        ref = shortest_path(grid, s, g)
        assert r.length == pytest.approx(ref.length, rel=1e-9)
        assert r.length <= 1.001 * ref.length
        _assert_exactly_free(grid.occupied, r.path)


def test_pipeline_taut_mode_and_cli():
    import contextlib
    import io
    import json

    from ompl_improved_astar.cli import main
    from ompl_improved_astar.pipeline import plan

    grid = OccupancyGrid.from_movingai(movingai("arena.map"))
    s, g = grid.cell_to_world([3, 3]), grid.cell_to_world([45, 40])
    paper = plan(grid, s, g, pruning="paper")
    taut = plan(grid, s, g, pruning="taut")
    assert taut.options["pruning"] == "taut"
    assert taut.stages["improved"].metrics["length"] <= paper.stages["improved"].metrics["length"] + TOL
    assert taut.stages["smoothed"].extras["collision_free"]
    assert taut.stages["improved"].extras["collision_free"]
    args = ["plan", str(movingai("arena.map")), "--start", *map(str, s), "--goal", *map(str, g),
            "--pruning", "taut", "--json"]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(args) == 0
    d = json.loads(buf.getvalue())
    assert d["improved"]["length"] == pytest.approx(taut.stages["improved"].metrics["length"])


def test_improved_astar_planner_taut_mode():
    from ompl import base as ob
    from ompl import geometric as og

    from ompl_improved_astar.geometric.paths import path_to_array
    from ompl_improved_astar.geometric.planners import ImprovedAStar

    grid = OccupancyGrid.from_movingai(movingai("arena.map"))
    start, goal = grid.cell_to_world([3, 3]), grid.cell_to_world([45, 40])
    lengths = {}
    for mode in ("paper", "taut"):
        space = ob.RealVectorStateSpace(2)
        b = ob.RealVectorBounds(2)
        b.low = [float(v) for v in grid.bounds[0]]
        b.high = [float(v) for v in grid.bounds[1]]
        space.setBounds(b)
        ss = og.SimpleSetup(space)
        chk = GridSegmentChecker(grid)
        ss.setStateValidityChecker(lambda s, chk=chk: chk.point_free((s[0], s[1])))
        s, g = space.allocState(), space.allocState()
        s[0], s[1] = map(float, start)
        g[0], g[1] = map(float, goal)
        ss.setStartAndGoalStates(s, g)
        planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
        planner.setPruning(mode)
        ss.setPlanner(planner)
        assert ss.solve(10.0)
        pts = path_to_array(ss.getSolutionPath())
        _assert_exactly_free(grid.occupied, pts)
        lengths[mode] = ss.getSolutionPath().length()
    assert lengths["taut"] <= lengths["paper"] + TOL


@pytest.mark.parametrize("connectivity, corner_cutting", [(8, False), (4, False), (8, True)])
def test_search_path_shortcut_gives_the_same_result(connectivity, corner_cutting):
    # the forward pruning's skip of provably blocked checks (optimal search paths) changes nothing
    # (the checks in total: which blocked candidates get walked decides which obstacle runs the pruning
    # remembers, so one path can need a walk more with the skip)
    grid = OccupancyGrid.from_movingai(movingai("64room_005.map"))
    fast_checks = plain_checks = 0
    for sc in read_scenarios(movingai("64room_005.map.scen"))[::150]:
        res = astar(grid, grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal),
                    connectivity=connectivity, corner_cutting=corner_cutting)
        checker = GridSegmentChecker(grid)
        fast = taut_prune(res.path, checker, search_path=True)
        plain = taut_prune(res.path, checker)
        assert fast.candidates == plain.candidates
        assert np.array_equal(fast.path, plain.path)
        fast_checks += fast.checks
        plain_checks += plain.checks
    assert fast_checks <= plain_checks


def test_the_stage_keeps_no_data_of_a_dropped_grid():
    # the stage's arguments are kept for the last grid (one look-up instead of the cache's); like
    # the cache's entries they must go with the grid (its TautMap can be tens of MB)
    import gc
    import weakref

    from ompl_improved_astar import taut

    occ = np.zeros((10, 10), bool)
    occ[3:7, 3:7] = True
    grid = OccupancyGrid(occ)
    checker = GridSegmentChecker(grid)
    path, _ = taut.taut_stage_path(astar(grid, (1.5, 5.0), (8.5, 5.0)).path, checker)
    assert path.tolist() == [[1.5, 5.0], [3.0, 7.0], [7.0, 7.0], [8.5, 5.0]]
    assert taut._LAST_STAGE[0]() is grid
    ref = weakref.ref(grid)
    del grid, checker
    gc.collect()
    assert ref() is None
    assert taut._LAST_STAGE[3] is None
