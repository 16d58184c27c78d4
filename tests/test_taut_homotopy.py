"""Taut mode: the homotopy class (run-search corridors, flips), the straight shortcut, threads,
and the smoothing on taut paths."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from conftest import movingai
from hypothesis import given, settings
from hypothesis import strategies as st
from test_simplify import free_by_reference, random_problem

from ompl_improved_astar import GridSegmentChecker, OccupancyGrid, astar
from ompl_improved_astar.metrics import path_length
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.scenarios import read_scenarios
from ompl_improved_astar.shortest import shortest_path
from ompl_improved_astar.simplify import prune_two_way
from ompl_improved_astar.smoothing import smooth
from ompl_improved_astar.taut import taut_prune

TOL = 1e-9


def _queries(name, scen, stride):
    grid = OccupancyGrid.from_movingai(movingai(name))
    out = []
    for sc in read_scenarios(movingai(scen))[::stride]:
        s, g = grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal)
        if not np.array_equal(s, g):
            out.append((s, g))
    return grid, out


@pytest.mark.parametrize(
    "name, scen, stride",
    [("random-32-32-20.map", "random-32-32-20-random-1.scen", 3),
     ("random-64-64-20.map", "random-64-64-20-random-1.scen", 10)],
)
def test_random_maps_mean_within_0_2_percent_of_the_optimum(name, scen, stride):
    # A* passes clusters of small islands on the side its octile metric prefers; pulled taut
    # that gave 1.0034 / 1.0022 x the optimum on these maps. The run-search corridors fix most.
    grid, queries = _queries(name, scen, stride)
    ratios = []
    for s, g in queries:
        res = astar(grid, s, g)
        checker = GridSegmentChecker(grid)
        r = taut_prune(res.path, checker, search_path=True)
        paper, _ = prune_two_way(res.path, checker, k=2, mode="paper")
        ref = shortest_path(grid, s, g)
        assert ref.length - TOL <= r.length <= path_length(paper) + TOL
        assert checker.many(r.path[:-1], r.path[1:]).all()
        assert np.array_equal(r.path[0], s) and np.array_equal(r.path[-1], g)
        ratios.append(r.length / ref.length)
    assert len(ratios) > 90
    assert np.mean(ratios) <= 1.002


def test_a_wrong_class_of_the_search_is_left():
    # random-32-32-20 (26, 28) -> (23, 15): A* passes a column of islands on its left, 6.4 %
    # longer than the optimum on its right; a run-search corridor takes the right side
    grid = OccupancyGrid.from_movingai(movingai("random-32-32-20.map"))
    s, g = grid.cell_to_world((26, 28)), grid.cell_to_world((23, 15))
    res = astar(grid, s, g)
    r = taut_prune(res.path, GridSegmentChecker(grid))
    ref = shortest_path(grid, s, g)
    assert r.candidates["astar"] > 1.06 * ref.length
    assert r.length == pytest.approx(ref.length, rel=1e-9)
    assert r.source == "runs"


def test_a_free_straight_segment_is_the_answer():
    occ = np.zeros((12, 12), dtype=bool)
    occ[5:7, 5:7] = True  # an island
    grid = OccupancyGrid(occ)
    s, g = np.array([1.5, 1.5]), np.array([10.5, 3.7])
    res = astar(grid, s, g)
    assert len(res.path) > 2
    r = taut_prune(res.path, GridSegmentChecker(grid))
    assert r.source == "straight"
    assert r.path.shape == (2, 2)
    assert np.array_equal(r.path[0], s) and np.array_equal(r.path[-1], g)
    assert r.length == pytest.approx(float(np.hypot(*(g - s))), rel=1e-15)


def test_one_grid_shared_by_threads_gives_the_serial_results():
    grid, queries = _queries("random-64-64-20.map", "random-64-64-20-random-1.scen", 25)
    paths = [astar(grid, s, g).path for s, g in queries]

    def run(p):
        return taut_prune(p, GridSegmentChecker(grid), search_path=True).path

    serial = [run(p) for p in paths]
    with ThreadPoolExecutor(4) as pool:
        for _ in range(3):
            for a, b in zip(serial, pool.map(run, paths)):
                np.testing.assert_array_equal(a, b)


@settings(max_examples=120, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.sampled_from([4, 8]), st.sampled_from([0.1, 0.25, 0.6]))
def test_smoothing_a_taut_path_never_collides(seed, connectivity, spacing):
    # every bend of a taut path touches an obstacle corner: the hardest input for the repairs
    prob = random_problem(seed, connectivity)
    if prob is None:
        return
    occ, grid, path = prob
    ch = GridSegmentChecker(grid)
    taut = taut_prune(path, ch).path
    r = smooth(taut, ch, spacing)
    assert np.array_equal(r.points[0], path[0]) and np.array_equal(r.points[-1], path[-1])
    for p, q in zip(r.points[:-1], r.points[1:]):
        assert free_by_reference(occ, p, q)
    assert not r.fallback


@pytest.mark.parametrize(
    "name, scen, stride",
    [("arena.map", "arena.map.scen", 9), ("random-32-32-20.map", "random-32-32-20-random-1.scen", 20),
     ("random-64-64-20.map", "random-64-64-20-random-1.scen", 50)],
)
def test_smoothed_taut_plans_are_collision_free_on_moving_ai_maps(name, scen, stride):
    grid, queries = _queries(name, scen, stride)
    occ = grid.occupied
    for s, g in queries:
        r = plan(grid, s, g, pruning="taut", smoothing=True)
        sm = r.stages["smoothed"]
        assert sm.extras["collision_free"]
        u = grid.world_to_grid_units(sm.points)
        for p, q in zip(u[:-1], u[1:]):
            assert free_by_reference(occ, p, q)
        assert np.array_equal(sm.points[0], s) and np.array_equal(sm.points[-1], g)
