"""
The compiled B-spline loop (used with the exact grid checker) returns bit for bit
what the NumPy loop returns with any other checker of the same answers, and the
NumPy loop reusing the verdicts of unchanged pieces what it returns re-checking
every chord every round.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import movingai
from reference import PlainGridChecker

from ompl_improved_astar import smoothing
from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios
from ompl_improved_astar.search import astar
from ompl_improved_astar.simplify import prune_two_way
from ompl_improved_astar.smoothing import smooth


def check_same(grid, path, spacing, **kw):
    smoothing.REUSE_VERDICTS = False  # the plain loop: every chord checked every round
    try:
        want = smooth(path, PlainGridChecker(grid), spacing, **kw)
    finally:
        smoothing.REUSE_VERDICTS = True
    reusing = smooth(path, PlainGridChecker(grid), spacing, **kw)
    got = smooth(path, GridSegmentChecker(grid), spacing, **kw)
    for other in (reusing, got):
        assert other.points.tobytes() == want.points.tobytes()
        assert (other.repairs, other.message) == (want.repairs, want.message)
    assert (got.ok, got.fallback, got.repairs, got.sharp_corners, got.message) == (
        want.ok, want.fallback, want.repairs, want.sharp_corners, want.message)
    assert got.points.tobytes() == want.points.tobytes()
    assert got.control_points.tobytes() == want.control_points.tobytes()
    if got.ok:
        assert np.array_equal(got.points[0], path[0]) and np.array_equal(got.points[-1], path[-1])


def search_paths(grid, occ, rng, tries, min_points):
    """Search paths (A*, cell centres) between random free cells of occ, those of at least min_points points."""
    free = np.argwhere(~occ)
    for _ in range(tries):
        (sr, sc), (gr, gc) = free[rng.integers(len(free), size=2)]
        res = astar(grid, (sc, sr), (gc, gr), cells=True)
        if res.found and len(res.path) >= min_points:
            yield res.path


@pytest.mark.parametrize("seed", range(10))
def test_random_maps(seed):
    rng = np.random.default_rng(seed)
    occ = rng.random((40, 40)) < rng.uniform(0.05, 0.3)
    grid = OccupancyGrid(occ, resolution=float(rng.choice([1.0, 0.1])), origin=tuple(rng.uniform(-3, 3, 2)))
    for path in search_paths(grid, occ, rng, 5, 2):
        imp, _ = prune_two_way(path, GridSegmentChecker(grid))
        spacing = float(rng.choice([0.25, 0.1, 0.5])) * grid.resolution
        check_same(grid, imp, spacing)
        check_same(grid, imp, spacing, max_repairs=1)  # the give-up path too
        check_same(grid, path, spacing)  # unpruned: many collinear control points


def test_colliding_polygon_falls_back_the_same_way():
    occ = np.zeros((10, 10), bool)
    occ[3:7, 3:7] = True
    grid = OccupancyGrid(occ)
    check_same(grid, np.array([[0.5, 0.5], [9.5, 9.5]]), 0.25)


@pytest.mark.parametrize("name", ["arena", "Paris_1_256", "64room_005"])
def test_movingai_paths(name):
    grid = OccupancyGrid.from_movingai(movingai(f"{name}.map"))
    problems = sorted(read_scenarios(movingai(f"{name}.map.scen")), key=lambda s: s.optimal_length)
    for s in problems[-2:]:
        res = astar(grid, s.start, s.goal, cells=True, algorithm="jps", heuristic="octile")
        imp, _ = prune_two_way(res.path, GridSegmentChecker(grid), grid_optimal=True)
        check_same(grid, imp, 0.25)


@pytest.mark.parametrize("seed", range(6))
def test_sparse_maps_large_free_hulls(seed):
    # few, scattered obstacles (single cells and short walls): most pieces' hull boxes are large
    # and free (the compiled loop proves them free by the grid's blocked-cell counts, no chord
    # checks), a few just miss or just meet an obstacle cell; the verdicts must be the chords'
    rng = np.random.default_rng(100 + seed)
    occ = rng.random((90, 70)) < 0.004
    for _ in range(12):
        r, c = rng.integers(0, 90), rng.integers(0, 70)
        if rng.random() < 0.5:
            occ[r, c:c + rng.integers(2, 12)] = True
        else:
            occ[r:r + rng.integers(2, 12), c] = True
    grid = OccupancyGrid(occ, resolution=float(rng.choice([1.0, 0.5])), origin=tuple(rng.uniform(-5, 5, 2)))
    done = 0
    for path in search_paths(grid, occ, rng, 40, 8):
        imp, _ = prune_two_way(path, GridSegmentChecker(grid))
        check_same(grid, imp, 0.25 * grid.resolution)
        check_same(grid, path, 0.5 * grid.resolution)  # unpruned: long runs of collinear control points
        done += 1
    assert done >= 10


@pytest.mark.parametrize("seed", range(8))
def test_coarse_spacing_curve_inside_obstacles_between_free_chords(seed):
    # spacings of a cell or more: the curve often dips into an obstacle between two samples
    # whose chord stays free (the piece is then free: its chords are what is checked), and
    # often cuts deep; a shortcut that judged a piece by curve points instead of its chords
    # would repair other pieces than the NumPy loop does
    rng = np.random.default_rng(200 + seed)
    occ = rng.random((36, 36)) < rng.uniform(0.1, 0.3)
    grid = OccupancyGrid(occ)
    done = 0
    for path in search_paths(grid, occ, rng, 30, 6):
        imp, _ = prune_two_way(path, GridSegmentChecker(grid))
        check_same(grid, imp, float(rng.choice([1.0, 1.5, 2.5])))
        done += 1
    assert done >= 5


@pytest.mark.parametrize("spacing", [1.0, 1.1])
def test_curve_through_an_obstacle_between_free_chords_needs_no_repair(spacing):
    # a hairpin whose curve crosses the blocked cell between two samples while every chord
    # misses it: the sampled curve is free (chords are what is checked), no repair; a
    # shortcut that judged the piece by a curve point in the cell would repair it
    occ = np.zeros((20, 20), bool)
    occ[14, 16] = True
    grid = OccupancyGrid(occ)
    path = np.array([[3.0, 3.0], [15.0, 15.0], [18.0, 15.0], [6.0, 3.0]])
    r = smooth(path, PlainGridChecker(grid), spacing)
    assert r.ok and r.repairs == 0
    fine, _ = smoothing.bspline_points(r.control_points, 0.01)
    assert np.any((fine[:, 0] > 16) & (fine[:, 0] < 17) & (fine[:, 1] > 14) & (fine[:, 1] < 15))
    check_same(grid, path, spacing)
