"""
Tests of shortest_path(method="mesh"): the compiled navigation-mesh search
(src/cpp/polyanya.h) against the independent visibility-graph reference
(method="visibility"), the shapely blocked set of tests/reference.py, the
Moving AI optima, the taut mode, and several threads sharing one grid.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from conftest import movingai, random_occupancy
from reference import reference_point_free, reference_world

from ompl_improved_astar import (
    GridSegmentChecker,
    InputError,
    OccupancyGrid,
    QueryError,
    _core,
    astar,
)
from ompl_improved_astar.metrics import path_length
from ompl_improved_astar.scenarios import read_scenarios
from ompl_improved_astar.shortest import navmesh, shortest_path
from ompl_improved_astar.taut import obstacle_islands, taut_prune
from ompl_improved_astar.typed import ShortestMethod

TOL = 1e-6  # the exactness bound (lengths in cells/metres)


def free_point(rng, grid, kind):
    """A free query point (cell units = metres here): centre, interior, on an edge, or a lattice point."""
    free = np.argwhere(~grid.occupied)
    for _ in range(200):
        r, c = free[rng.integers(len(free))]
        if kind == "centre":
            p = np.array([c + 0.5, r + 0.5])
        elif kind == "interior":
            p = np.array([c, r]) + rng.uniform(0.01, 0.99, 2)
        elif kind == "edge":
            p = np.array([c, r]) + np.array([rng.choice([0.0, 1.0]), rng.uniform(0.05, 0.95)])[rng.permutation(2)]
        else:  # lattice
            p = np.array([c, r]) + rng.choice([0.0, 1.0], 2)
        try:
            grid.check_point(p)
        except QueryError:  # e.g. a corner of the map, an edge between two obstacle cells
            continue
        if reference_point_free(grid.occupied, p):
            return p
    return np.array([c + 0.5, r + 0.5])


def assert_free_path(grid, res, s, g, shapely=True):
    """The path joins s to g, its length is its own, and every segment is free (compiled and shapely)."""
    assert res.found
    assert np.allclose(res.path[0], s) and np.allclose(res.path[-1], g)
    assert res.length == pytest.approx(path_length(res.path), abs=1e-9)
    assert GridSegmentChecker(grid).many(res.path[:-1], res.path[1:]).all()
    if not shapely:
        return
    world = reference_world(grid.occupied)
    units = grid.world_to_grid_units(res.path)
    for p, q in zip(units[:-1], units[1:]):
        assert world.segment_free(p, q), f"segment {p} -> {q} is blocked"


def compare(grid, s, g, **kw):
    """Mesh vs visibility on one query; returns the mesh result (shapely checks up to 256 x 256 cells)."""
    mesh = shortest_path(grid, s, g, **kw)
    ref = shortest_path(grid, s, g, method="visibility", **kw)
    assert mesh.method == "mesh" and ref.method == "visibility"
    assert mesh.found == ref.found, (s, g)
    if ref.found:
        assert mesh.length == pytest.approx(ref.length, abs=TOL), (s, g, mesh.path, ref.path)
        assert_free_path(grid, mesh, mesh.path[0], mesh.path[-1], shapely=grid.occupied.size <= 256 * 256)
    else:
        assert mesh.length == math.inf and mesh.path.shape == (0, 2)
    return mesh


# ---------------------------------------------------------------- the mesh itself


@pytest.mark.parametrize("seed", range(20))
def test_mesh_rectangles_tile_the_free_cells(seed):
    rng = np.random.default_rng(seed)
    occ = random_occupancy(rng, int(rng.integers(1, 30)), int(rng.integers(1, 30)), rng.uniform(0, 0.6))
    mesh = navmesh(OccupancyGrid(occ))
    cover = np.zeros(occ.shape, int)
    for x0, y0, x1, y1 in mesh.rectangles():
        assert x0 < x1 and y0 < y1
        cover[y0:y1, x0:x1] += 1
    np.testing.assert_array_equal(cover, (~occ).astype(int))
    assert mesh.polygons == len(mesh.rectangles())
    corners = sum(
        1
        for y in range(occ.shape[0] + 1)
        for x in range(occ.shape[1] + 1)
        if sum(
            not (0 <= cx < occ.shape[1] and 0 <= cy < occ.shape[0]) or occ[cy, cx]
            for cx in (x - 1, x)
            for cy in (y - 1, y)
        ) == 1
    )
    assert mesh.corners == corners  # every convex corner is a mesh vertex


def test_mesh_is_built_once_per_grid():
    # the first use: the plain mesh; the second builds the landmark mesh, which serves from then on
    occ = np.zeros((9, 9), bool)
    occ[3:6, 3:6] = True
    grid = OccupancyGrid(occ)
    first = navmesh(grid)
    assert first.landmarks == 0
    second = navmesh(grid)
    assert second is not first and second.landmarks == _core.NavMesh(grid.occupied_u8).landmarks > 0
    assert navmesh(grid) is second
    assert navmesh(OccupancyGrid(occ)) is not second


def test_first_and_later_queries_of_a_grid_give_the_same_paths():
    # the plain mesh (first query) and the landmark mesh (later ones) are both exact
    rng = np.random.default_rng(7)
    for _ in range(20):
        occ = rng.random((24, 24)) < 0.25
        free = np.argwhere(~occ)
        a, b = free[rng.choice(len(free), 2, replace=False)]
        grid = OccupancyGrid(occ)
        first = shortest_path(grid, a[::-1], b[::-1], cells=True)
        assert navmesh(grid).landmarks > 0 or not free.size
        later = shortest_path(grid, a[::-1], b[::-1], cells=True)
        ref = shortest_path(grid, a[::-1], b[::-1], cells=True, method="visibility")
        assert first.found == later.found == ref.found
        if ref.found:
            assert first.length == pytest.approx(ref.length, abs=TOL)
            assert later.length == pytest.approx(ref.length, abs=TOL)


def test_concurrent_first_queries_share_one_mesh_per_kind():
    import threading

    occ = np.zeros((40, 40), bool)
    occ[10:30, 19:21] = True
    grid = OccupancyGrid(occ)
    seen, barrier = [], threading.Barrier(6)

    def use():
        barrier.wait()
        for _ in range(5):
            seen.append(navmesh(grid))

    threads = [threading.Thread(target=use) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len({id(m) for m in seen}) == 2  # one plain, one with landmarks: each built once
    assert sum(m.landmarks == 0 for m in seen) == 1


# ---------------------------------------------------------------- random small grids


@pytest.mark.parametrize("seed", range(60))
def test_equals_the_visibility_reference_on_random_grids(seed):
    rng = np.random.default_rng(7000 + seed)
    rows, cols = (int(v) for v in rng.integers(3, 26, 2))
    block = 1 if seed % 4 else 2
    grid = OccupancyGrid(random_occupancy(rng, rows, cols, rng.uniform(0.1, 0.45), block))
    if (~grid.occupied).sum() < 1:
        return
    kinds = ["centre", "interior", "edge", "lattice"]
    for i in range(6):
        s = free_point(rng, grid, kinds[(seed + i) % 4])
        g = free_point(rng, grid, kinds[(seed // 4 + 2 * i) % 4])
        compare(grid, s, g)


@pytest.mark.parametrize("seed", range(30))
def test_pinch_corners_are_never_crossed(seed):
    # dense diagonal pairs: every 2x2 block a checkerboard with probability 1/2
    rng = np.random.default_rng(500 + seed)
    rows, cols = (int(v) for v in rng.integers(4, 16, 2))
    occ = rng.random((rows, cols)) < 0.2
    for r in range(0, rows - 1, 2):
        for c in range(0, cols - 1, 2):
            if rng.random() < 0.5:
                flip = bool(rng.integers(2))
                occ[r:r + 2, c:c + 2] = [[flip, not flip], [not flip, flip]]
    grid = OccupancyGrid(occ)
    if (~occ).sum() < 1:
        return
    for i in range(6):
        compare(grid, free_point(rng, grid, "centre"), free_point(rng, grid, ["centre", "edge", "lattice"][i % 3]))


def test_pinch_corner_hand_case():
    occ = np.zeros((4, 4), bool)
    occ[1, 1] = occ[2, 2] = True  # cells (1, 1) and (2, 2) touch at the lattice point (2, 2)
    grid = OccupancyGrid(occ)
    r = compare(grid, (1.5, 2.5), (2.5, 1.5))
    assert r.length == pytest.approx(2 * math.hypot(0.5, 0.5) + 2.0, abs=1e-12)
    assert all(tuple(p) != (2.0, 2.0) for p in r.path)
    # only a pinch joins two halves: unreachable
    occ = np.array([[0, 1], [1, 0]], bool)
    r = compare(OccupancyGrid(occ), (0.5, 0.5), (1.5, 1.5))
    assert not r.found


def test_unreachable_start_equals_goal_and_line_of_sight():
    grid = OccupancyGrid(np.array([[0, 0, 1, 0, 0]] * 3, bool))
    r = compare(grid, (0.5, 0.5), (4.5, 2.5))
    assert not r.found and r.expansions == 0 and r.edges == 0  # two point look-ups, no search
    r = compare(grid, (1.25, 1.75), (1.25, 1.75))
    assert r.found and r.length == 0.0 and len(r.path) == 2
    r = compare(grid, (2.0, 0.5), (2.0, 2.5))  # along the wall's face
    assert r.length == pytest.approx(2.0)
    assert len(r.path) == 2


def test_straight_lines_through_corners_keep_two_points():
    rng = np.random.default_rng(3)
    n = 0
    for _ in range(300):
        grid = OccupancyGrid(random_occupancy(rng, 12, 12, 0.25))
        if (~grid.occupied).sum() < 2:
            continue
        s, g = free_point(rng, grid, "lattice"), free_point(rng, grid, "lattice")
        if not np.array_equal(s, g) and GridSegmentChecker(grid)(s, g):
            r = shortest_path(grid, s, g)
            assert r.length == pytest.approx(math.dist(s, g), abs=1e-12) and len(r.path) == 2
            n += 1
    assert n > 50


def test_never_longer_than_taut_nor_the_grid_search():
    rng = np.random.default_rng(2027)
    n = 0
    for _ in range(120):
        rows, cols = (int(v) for v in rng.integers(5, 30, 2))
        grid = OccupancyGrid(random_occupancy(rng, rows, cols, rng.uniform(0.1, 0.35)))
        if (~grid.occupied).sum() < 2:
            continue
        s, g = free_point(rng, grid, "interior"), free_point(rng, grid, "centre")
        a = astar(grid, s, g)
        r = shortest_path(grid, s, g)
        assert r.found == a.found
        if not a.found:
            continue
        t = taut_prune(a.path, GridSegmentChecker(grid))
        assert r.length <= t.length + 1e-9 <= a.length + 2e-9
        if len(obstacle_islands(grid)) == 0:  # one homotopy class: taut is the optimum
            assert r.length == pytest.approx(t.length, abs=TOL)
        n += 1
    assert n > 80


def test_inflated_grid_robot_radius():
    grid = OccupancyGrid.from_movingai(movingai("Paris_1_256.map"))
    fat = grid.inflate(1.2)
    assert fat.occupied.sum() > grid.occupied.sum()
    rng = np.random.default_rng(11)
    found = 0
    for _ in range(8):
        s, g = free_point(rng, fat, "centre"), free_point(rng, fat, "interior")
        found += compare(fat, s, g).found
    assert found >= 3


def test_resolution_and_origin():
    rng = np.random.default_rng(5)
    occ = random_occupancy(rng, 15, 18, 0.3)
    unit, scaled = OccupancyGrid(occ), OccupancyGrid(occ, resolution=0.25, origin=(-3.0, 2.0))
    for _ in range(10):
        s, g = free_point(rng, unit, "interior"), free_point(rng, unit, "edge")
        a = shortest_path(unit, s, g)
        b = compare(scaled, scaled.grid_units_to_world(s), scaled.grid_units_to_world(g))
        assert a.found == b.found
        if a.found:
            assert b.length == pytest.approx(0.25 * a.length, rel=1e-12)


# ---------------------------------------------------------------- the API


def test_method_is_validated_and_query_errors_are_the_same():
    grid = OccupancyGrid(np.array([[0, 0, 1], [0, 1, 0], [0, 0, 0]], bool))
    with pytest.raises(InputError, match="method"):
        shortest_path(grid, (0.5, 0.5), (2.5, 2.5), method="polyanya")
    with pytest.raises(InputError, match="method"):
        shortest_path(grid, (0.5, 0.5), (2.5, 2.5), method=None)  # type: ignore[arg-type]
    assert shortest_path(grid, (0.5, 0.5), (2.5, 2.5), method=ShortestMethod.VISIBILITY).method == "visibility"
    assert shortest_path(grid, (0.5, 0.5), (2.5, 2.5), method="MESH").method == "mesh"
    for method in ("mesh", "visibility"):
        with pytest.raises(QueryError, match="start"):
            shortest_path(grid, (2.5, 0.5), (0.5, 0.5), method=method)
        with pytest.raises(QueryError, match="goal"):
            shortest_path(grid, (0.5, 0.5), (math.nan, 0.5), method=method)
        with pytest.raises(QueryError, match="goal"):
            shortest_path(grid, (0.5, 0.5), (2.0, 1.0), method=method)  # cells (2, 0) and (1, 1) touch there
        with pytest.raises(QueryError, match="start"):
            shortest_path(grid, (9.0, 9.0), (0.5, 0.5), method=method)


def test_a_stricter_checker_rejecting_the_path_gives_no_path():
    grid = OccupancyGrid(np.zeros((4, 4), bool))
    calls = []

    def never(p, q):
        calls.append(1)
        return False

    r = shortest_path(grid, (0.5, 0.5), (3.5, 3.5), checker=never)
    assert not r.found and r.checks == len(calls) == 1


# ---------------------------------------------------------------- Moving AI maps

MAPS = [
    ("arena.map", "arena.map.scen", 16),
    ("random-32-32-20.map", "random-32-32-20-random-1.scen", 40),
    ("random-64-64-20.map", "random-64-64-20-random-1.scen", 60),
    ("64room_005.map", "64room_005.map.scen", 400),
    ("Paris_1_256.map", "Paris_1_256.map.scen", 150),
    ("Paris_1_1024.map", "Paris_1_1024.map.scen", 120),
]


@pytest.mark.parametrize("name, scen, stride", MAPS)
def test_equals_the_reference_on_moving_ai_maps(name, scen, stride):
    grid = OccupancyGrid.from_movingai(movingai(name))
    problems = read_scenarios(movingai(scen))
    if name.startswith("Paris_1_1024"):  # the reference takes seconds on long ones
        problems = [p for p in problems if p.optimal_length < 300]
    for sc in problems[::stride]:
        r = compare(grid, sc.start, sc.goal, cells=True)
        s, g = grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal)
        assert math.dist(s, g) - 1e-9 <= r.length <= sc.optimal_length + TOL


def test_maze_short_problems_equal_the_reference():
    grid = OccupancyGrid.from_movingai(movingai("maze512-1-0.map"))
    scen = [s for s in read_scenarios(movingai("maze512-1-0.map.scen")) if 5 <= s.optimal_length <= 30]
    for sc in scen[:: max(1, len(scen) // 8)][:8]:
        compare(grid, sc.start, sc.goal, cells=True)


def test_maze_longest_problems_equal_taut_and_beat_the_grid_optimum():
    grid = OccupancyGrid.from_movingai(movingai("maze512-1-0.map"))
    assert len(obstacle_islands(grid)) == 0  # one homotopy class: the taut path is the optimum
    longest = sorted(read_scenarios(movingai("maze512-1-0.map.scen")), key=lambda s: s.optimal_length)[-5:]
    checker = GridSegmentChecker(grid)
    for sc in longest:
        r = shortest_path(grid, sc.start, sc.goal, cells=True)
        a = astar(grid, sc.start, sc.goal, cells=True)
        t = taut_prune(a.path, checker)
        assert r.length == pytest.approx(t.length, abs=TOL)
        assert r.length <= sc.optimal_length + TOL
        assert checker.many(r.path[:-1], r.path[1:]).all()


# ---------------------------------------------------------------- landmarks


def mesh_length(mesh, s, g):
    units, length, *_ = mesh.shortest_path(float(s[0]), float(s[1]), float(g[0]), float(g[1]))
    return length if units is not None else math.inf


@pytest.mark.parametrize("seed", range(40))
def test_every_landmark_count_keeps_the_optimum(seed):
    # dense single-cell obstacles: many pinch corners, several components (a landmark's distances are
    # inf there), goals on edges and lattice points (their polygon's vertices bound the landmark distances)
    rng = np.random.default_rng(9100 + seed)
    rows, cols = (int(v) for v in rng.integers(4, 28, 2))
    occ = random_occupancy(rng, rows, cols, rng.uniform(0.25, 0.5), 1)
    grid = OccupancyGrid(occ)
    if (~occ).sum() < 2:
        return
    meshes = [_core.NavMesh(grid.occupied_u8, landmarks=k) for k in (0, 1, 3, 8)]
    kinds = ["centre", "interior", "edge", "lattice"]
    for i in range(8):
        s = free_point(rng, grid, kinds[i % 4])
        g = free_point(rng, grid, kinds[(i + 1 + seed) % 4])
        ref = shortest_path(grid, s, g, method="visibility")
        for mesh in meshes:
            assert mesh_length(mesh, s, g) == pytest.approx(ref.length, abs=TOL), (mesh.landmarks, s, g)


def test_landmarks_argument_and_count():
    occ = np.zeros((6, 9), np.uint8)
    assert _core.NavMesh(occ).landmarks == 4  # the default
    assert _core.NavMesh(occ, landmarks=0).landmarks == 0
    assert _core.NavMesh(occ, landmarks=8).landmarks == 8
    assert _core.NavMesh(np.ones((3, 3), np.uint8), landmarks=2).landmarks == 0  # no free space: none
    for bad in (-1, 9):
        with pytest.raises(ValueError, match="landmarks"):
            _core.NavMesh(occ, landmarks=bad)


def test_landmarks_cut_the_search_around_a_long_wall():
    # a wall with one gap at its far end amid a lattice of posts: the straight-line bound is 10 cells,
    # the path over 100
    occ = np.zeros((60, 60), bool)
    occ[2::4, 2::4] = True
    occ[:57, 30] = True
    grid = OccupancyGrid(occ)
    s, g = (25.5, 5.5), (35.5, 5.5)
    ref = shortest_path(grid, s, g, method="visibility")
    plain = _core.NavMesh(grid.occupied_u8, landmarks=0).shortest_path(*s, *g)
    marked = _core.NavMesh(grid.occupied_u8, landmarks=4).shortest_path(*s, *g)
    assert plain[1] == pytest.approx(ref.length, abs=TOL) and marked[1] == pytest.approx(ref.length, abs=TOL)
    assert ref.length > 100
    assert 2 * marked[2] < plain[2]  # expanded nodes: the landmark bound keeps the search near the path


# ---------------------------------------------------------------- threads


def test_threads_sharing_one_grid_get_the_single_threaded_answers():
    grid = OccupancyGrid.from_movingai(movingai("Paris_1_256.map"))
    problems = read_scenarios(movingai("Paris_1_256.map.scen"))[::25]
    queries = [(grid.cell_to_world(p.start), grid.cell_to_world(p.goal)) for p in problems]
    rng = np.random.default_rng(1)
    queries += [(free_point(rng, grid, "interior"), free_point(rng, grid, "edge")) for _ in range(40)]
    fresh = OccupancyGrid(grid.occupied)  # single-threaded answers on another grid object (its own mesh)
    want = [shortest_path(fresh, s, g) for s, g in queries]
    with ThreadPoolExecutor(max_workers=4) as pool:
        got = list(pool.map(lambda q: shortest_path(grid, *q), queries * 3))
    for w, r in zip(want * 3, got):
        assert r.found == w.found
        if w.found:
            assert r.length == w.length and np.array_equal(r.path, w.path)
