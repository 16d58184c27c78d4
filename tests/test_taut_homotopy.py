"""Taut mode: the homotopy class (run-search corridors, flips), the straight shortcut, threads,
and the smoothing on taut paths."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from conftest import movingai, scenario_queries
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


@pytest.mark.parametrize(
    "name, scen, stride",
    [("random-32-32-20.map", "random-32-32-20-random-1.scen", 3),
     ("random-64-64-20.map", "random-64-64-20-random-1.scen", 10)],
)
def test_random_maps_mean_within_0_2_percent_of_the_optimum(name, scen, stride):
    # A* passes clusters of small islands on the side its octile metric prefers; pulled taut
    # that gave 1.0034 / 1.0022 x the optimum on these maps. The run-search corridors fix most.
    grid, queries = scenario_queries(name, scen, stride)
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
    grid, queries = scenario_queries("random-64-64-20.map", "random-64-64-20-random-1.scen", 25)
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
    grid, queries = scenario_queries(name, scen, stride)
    occ = grid.occupied
    for s, g in queries:
        r = plan(grid, s, g, pruning="taut", smoothing=True)
        sm = r.stages["smoothed"]
        assert sm.extras["collision_free"]
        u = grid.world_to_grid_units(sm.points)
        for p, q in zip(u[:-1], u[1:]):
            assert free_by_reference(occ, p, q)
        assert np.array_equal(sm.points[0], s) and np.array_equal(sm.points[-1], g)


# -- homotopy words (the skip of the paper path's pull) ------------------------------------------


def _detour_paths(grid, rng, s, g, count):
    """Free polylines s -> g through random free way points (A* to it and on): many classes."""
    free = np.argwhere(~grid.occupied)[:, ::-1] + 0.5  # cell centres (x = col, y = row)
    out = []
    for _ in range(count):
        w = free[rng.integers(len(free))]
        a, b = astar(grid, s, w), astar(grid, w, g)
        if a.found and b.found:
            out.append(np.vstack([a.path, b.path[1:]]))
    return out


@pytest.mark.parametrize("name, seed", [("random-32-32-20.map", 1), ("random-64-64-20.map", 2),
                                        ("Paris_1_256.map", 3)])
def test_homotopy_words_tell_classes_apart(name, seed):
    # Equal words must mean the same class, else the stage would skip the pull of a paper path in
    # another class (and could miss a shorter path). A class has one taut path, so distinct taut
    # paths between the same points are in distinct classes and must have distinct words: the
    # pulls of detours through random way points (many classes), compared pairwise.
    from ompl_improved_astar.taut import _taut_map, pull_taut

    grid = OccupancyGrid.from_movingai(movingai(name))
    tm = _taut_map(grid)
    rng = np.random.default_rng(seed)
    free = np.argwhere(~grid.occupied)[:, ::-1] + 0.5
    pairs = 0
    for _ in range(8):
        s, g = free[rng.integers(len(free), size=2)]
        pulls = []
        for p in _detour_paths(grid, rng, s, g, 8):
            q = pull_taut(grid, p)
            if not any(q.shape == o.shape and np.array_equal(q, o) for o in pulls):
                pulls.append(q)
        words = [tm.word(np.ascontiguousarray(grid.world_to_grid_units(q))) for q in pulls]
        for i in range(len(pulls)):
            assert words[i] is not None
            for j in range(i):
                assert not np.array_equal(words[i], words[j]), (s, g, pulls[i], pulls[j])
                pairs += 1
    assert pairs > 50


@pytest.mark.parametrize("name, scen, stride", [("random-32-32-20.map", "random-32-32-20-random-1.scen", 7),
                                                ("Paris_1_256.map", "Paris_1_256.map.scen", 30)])
def test_homotopy_words_of_homotopic_paths_are_equal(name, scen, stride):
    # the other way (what makes the skip pay): an A* path, its paper pruning and their pulls
    from ompl_improved_astar.taut import _taut_map, pull_taut

    grid, queries = scenario_queries(name, scen, stride)
    tm = _taut_map(grid)
    checker = GridSegmentChecker(grid)

    def word(p):
        return tm.word(np.ascontiguousarray(grid.world_to_grid_units(p)))

    for s, g in queries:
        a = astar(grid, s, g).path
        paper, _ = prune_two_way(a, checker, k=2, mode="paper")
        for p in (a, paper):
            w = word(p)
            assert w is not None and np.array_equal(w, word(pull_taut(grid, p)))


def test_stage_paper_candidate_is_the_pulled_paper_path():
    # The stage reports the paper path pulled taut; where it skips the pull (same word as the
    # A* path) that must still be the independent pull of the paper path. Problems where the
    # paper's shortcuts change the class (paper pull shorter than the A* pull) must be among them.
    from ompl_improved_astar.taut import pull_taut

    grid = OccupancyGrid.from_movingai(movingai("random-64-64-20.map"))
    checker = GridSegmentChecker(grid)
    other_class = 0
    for sc in read_scenarios(movingai("random-64-64-20-random-1.scen"))[::4]:
        s, g = grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal)
        if np.array_equal(s, g):
            continue
        res = astar(grid, s, g)
        r = taut_prune(res.path, checker, search_path=True)
        if "paper" not in r.candidates:
            continue
        paper, _ = prune_two_way(res.path, checker, k=2, mode="paper")
        assert r.candidates["paper"] == pytest.approx(path_length(pull_taut(grid, paper)), abs=TOL)
        other_class += r.candidates["paper"] < r.candidates["astar"] - TOL
    assert other_class >= 3


def test_pipeline_stage_path_is_taut_prune():
    # the pipeline's shortcut (taut_stage_path) gives taut_prune's path and checks, also for
    # inputs it hands over (a list, a non-contiguous array)
    from ompl_improved_astar.taut import taut_stage_path

    grid = OccupancyGrid.from_movingai(movingai("random-32-32-20.map"))
    for sc in read_scenarios(movingai("random-32-32-20-random-1.scen"))[::40]:
        res = astar(grid, grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal))
        full = taut_prune(res.path, GridSegmentChecker(grid), search_path=True)
        for pts in (res.path, res.path.tolist(), np.asfortranarray(res.path)):
            checker = GridSegmentChecker(grid)
            path, checks = taut_stage_path(pts, checker, search_path=True)
            assert np.array_equal(path, full.path)
            assert checks == full.checks == checker.checks
