"""
Tests of shortest.py: the exact Euclidean shortest path on a grid.

Independent checks: hand geometry on tiny maps, a brute-force visibility graph
over *all* lattice points (no corner classification, no tangent pruning) with
the shapely reference of tests/reference.py, and the ordering against every
path the library produces (grid A*, improved A*, smoothed curve).
"""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import reference_point_free, reference_segment_free

from ompl_improved_astar import GridSegmentChecker, OccupancyGrid, QueryError
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.search import astar
from ompl_improved_astar.shortest import convex_corners, shortest_path

TOL = 1e-9


def grid_of(rows_top_first: list[str]) -> OccupancyGrid:
    """A grid from text rows, first string = top row (largest y); '#' = obstacle."""
    a = np.array([[ch == "#" for ch in row] for row in rows_top_first], dtype=bool)
    return OccupancyGrid(a[::-1].copy())


def random_map(rng, rows, cols, density):
    occ = rng.random((rows, cols)) < density
    return OccupancyGrid(occ)


def random_free_point(rng, grid, kind):
    """A free query point: a cell centre, a random interior point, or a point on grid lines."""
    free = np.argwhere(~grid.occupied)
    for _ in range(100):
        r, c = free[rng.integers(len(free))]
        if kind == "centre":
            p = np.array([c + 0.5, r + 0.5])
        elif kind == "interior":
            p = np.array([c, r]) + rng.uniform(0.01, 0.99, 2)
        else:  # on a cell edge or a lattice point
            p = np.array([c, r]) + rng.choice([0.0, 0.5, 1.0], 2)
        p = np.minimum(p, [grid.cols - 1e-6, grid.rows - 1e-6]) if kind != "lattice" else p
        try:
            grid.check_point(p)
        except QueryError:
            continue
        if reference_point_free(grid.occupied, p):
            return p
    return np.array([c + 0.5, r + 0.5])


def dijkstra(nodes, free_fn, s, t):
    """Plain Dijkstra over the complete visibility graph on ``nodes`` (edges by free_fn)."""
    n = len(nodes)
    dist = [math.inf] * n
    dist[s] = 0.0
    heap = [(0.0, s)]
    done = [False] * n
    while heap:
        d, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == t:
            return d
        for v in range(n):
            if done[v]:
                continue
            nd = d + math.dist(nodes[u], nodes[v])
            if nd < dist[v] - 1e-12 and free_fn(u, v):
                dist[v] = nd
                heapq.heappush(heap, (nd, v))
    return math.inf


def lattice_nodes(grid, s, g):
    xs, ys = np.meshgrid(np.arange(grid.cols + 1), np.arange(grid.rows + 1))
    lat = np.stack([xs.ravel(), ys.ravel()], axis=1).astype(float)
    return np.vstack([np.asarray(s, float), np.asarray(g, float), lat])


def brute_force_reference(grid, s, g):
    """Shortest length over ALL lattice points + s + g, edges by the shapely reference."""
    nodes = lattice_nodes(grid, s, g)
    occ = grid.occupied
    return dijkstra(
        [tuple(p) for p in nodes],
        lambda u, v: reference_segment_free(occ, nodes[u], nodes[v]),
        0,
        1,
    )


def brute_force_core(grid, s, g):
    """Shortest length over ALL lattice points + s + g, edges by the compiled checker (all pairs)."""
    nodes = lattice_nodes(grid, s, g)
    n = len(nodes)
    iu, ju = np.triu_indices(n, 1)
    ok = GridSegmentChecker(grid).many(nodes[iu], nodes[ju])
    vis = np.zeros((n, n), bool)
    vis[iu, ju] = ok
    vis |= vis.T
    return dijkstra([tuple(p) for p in nodes], lambda u, v: vis[u, v], 0, 1)


def assert_valid_path(grid, res, s, g):
    assert res.found
    P = grid.world_to_grid_units(res.path)
    assert np.allclose(res.path[0], s) and np.allclose(res.path[-1], g)
    for p, q in zip(P[:-1], P[1:]):
        assert reference_segment_free(grid.occupied, p, q), (p, q)
    assert res.length == pytest.approx(
        float(np.sum(np.linalg.norm(np.diff(res.path, axis=0), axis=1))), abs=1e-9
    )


# ---------------------------------------------------------------- hand geometry


def test_around_one_square_block():
    occ = np.zeros((10, 10), bool)
    occ[3:7, 3:7] = True  # block [3, 7] x [3, 7]
    grid = OccupancyGrid(occ)
    res = shortest_path(grid, (1.5, 5.0), (8.5, 5.0))
    # over one long side: start -> (3, 7) -> (7, 7) -> goal, or the mirror image below
    expected = math.hypot(3 - 1.5, 7 - 5) + (7 - 3) + math.hypot(8.5 - 7, 7 - 5)
    assert res.length == pytest.approx(expected, abs=1e-9)
    assert len(res.path) == 4
    corners = {tuple(p) for p in res.path[1:-1]}
    assert corners in ({(3.0, 7.0), (7.0, 7.0)}, {(3.0, 3.0), (7.0, 3.0)})
    assert_valid_path(grid, res, (1.5, 5.0), (8.5, 5.0))


def test_around_a_wall_end_not_through_the_border():
    # wall along row 2 from the left border to x = 4: the gap at x = 0 is the border (blocked)
    occ = np.zeros((5, 6), bool)
    occ[2, 0:4] = True  # cells x in [0, 4], y in [2, 3]
    grid = OccupancyGrid(occ)
    s, g = (0.5, 0.5), (0.5, 4.5)
    expected = math.hypot(4 - 0.5, 2 - 0.5) + 1.0 + math.hypot(4 - 0.5, 4.5 - 3)
    res = shortest_path(grid, s, g)
    assert res.length == pytest.approx(expected, abs=1e-9)
    assert {tuple(p) for p in res.path[1:-1]} == {(4.0, 2.0), (4.0, 3.0)}
    assert_valid_path(grid, res, s, g)


def test_pinch_corner_is_blocked_and_never_a_vertex():
    # cells (1, 1) and (2, 2) touch diagonally at the lattice point (2, 2): a pinch
    occ = np.zeros((4, 4), bool)
    occ[1, 1] = occ[2, 2] = True
    grid = OccupancyGrid(occ)
    s, g = (1.5, 2.5), (2.5, 1.5)  # the straight line runs through the pinch
    assert not GridSegmentChecker(grid)(s, g)
    res = shortest_path(grid, s, g)
    # around either cell: two half-diagonals and two unit edges, e.g. s -> (1,2) -> (1,1) -> (2,1) -> g
    assert res.length == pytest.approx(2 * math.hypot(0.5, 0.5) + 2.0, abs=1e-9)
    assert all(tuple(p) != (2.0, 2.0) for p in res.path)
    assert_valid_path(grid, res, s, g)
    corners, _ = convex_corners(occ)
    assert (2, 2) not in {tuple(c) for c in corners}
    with pytest.raises(QueryError, match="start"):
        shortest_path(grid, (2.0, 2.0), g)


def test_touching_a_wall_is_free():
    grid = grid_of(
        [
            ".....",
            ".....",
            ".###.",
            ".....",
            ".....",
        ]
    )
    # along the bottom edge of the wall, y = 2
    res = shortest_path(grid, (0.5, 2.0), (4.5, 2.0))
    assert res.length == pytest.approx(4.0, abs=1e-12)
    assert len(res.path) == 2


def test_corridor_one_cell_high():
    grid = OccupancyGrid(np.zeros((1, 9), bool))
    res = shortest_path(grid, (0, 0), (8, 0), cells=True)
    assert res.length == pytest.approx(8.0)
    assert np.allclose(res.path, [[0.5, 0.5], [8.5, 0.5]])


def test_resolution_and_origin_scale_the_answer():
    rng = np.random.default_rng(7)
    for _ in range(10):
        occ = rng.random((12, 15)) < 0.3
        occ[0, 0] = occ[-1, -1] = False
        unit = OccupancyGrid(occ)
        scaled = OccupancyGrid(occ, resolution=0.25, origin=(-3.0, 2.0))
        a = shortest_path(unit, (0, 0), (14, 11), cells=True)
        b = shortest_path(scaled, (0, 0), (14, 11), cells=True)
        assert a.found == b.found
        if a.found:
            assert b.length == pytest.approx(0.25 * a.length, rel=1e-12)
            assert np.allclose(b.path, scaled.grid_units_to_world(unit.world_to_grid_units(a.path)))


def test_no_path_and_bad_queries():
    grid = grid_of(
        [
            "..#..",
            "..#..",
            "..#..",
        ]
    )
    res = shortest_path(grid, (0.5, 0.5), (4.5, 0.5))
    assert not res.found and res.length == math.inf and res.path.shape == (0, 2)
    with pytest.raises(QueryError, match="start"):
        shortest_path(grid, (2.5, 0.5), (4.5, 0.5))
    with pytest.raises(QueryError, match="goal"):
        shortest_path(grid, (0.5, 0.5), (9.0, 0.5))
    with pytest.raises(QueryError, match="goal"):
        shortest_path(grid, (0.5, 0.5), (math.nan, 0.5))
    with pytest.raises(QueryError, match="start"):
        shortest_path(grid, (2, 0), (4, 0), cells=True)
    with pytest.raises(QueryError, match="goal"):
        shortest_path(grid, (0, 0), (0.5, 0), cells=True)


def test_convex_corners_match_a_direct_count():
    rng = np.random.default_rng(3)
    occ = rng.random((9, 11)) < 0.35
    corners, quad = convex_corners(occ)

    def blocked(c, r):
        return not (0 <= c < occ.shape[1] and 0 <= r < occ.shape[0]) or occ[r, c]

    want = {}
    for y in range(occ.shape[0] + 1):
        for x in range(occ.shape[1] + 1):
            around = {
                (dx, dy): blocked(x + min(dx, 0), y + min(dy, 0))
                for dx in (-1, 1)
                for dy in (-1, 1)
            }
            hits = [k for k, b in around.items() if b]
            if len(hits) == 1:
                want[(x, y)] = hits[0]
    assert {tuple(c): tuple(q) for c, q in zip(corners, quad)} == want


# ---------------------------------------------------------------- brute force


@pytest.mark.parametrize("seed", range(80))
def test_equals_brute_force_over_all_lattice_points_reference(seed):
    """Tiny maps: every lattice point is a vertex, edges from the shapely reference."""
    rng = np.random.default_rng(1000 + seed)
    rows, cols = (int(v) for v in rng.integers(3, 8, 2))
    grid = random_map(rng, rows, cols, rng.uniform(0.15, 0.4))
    if (~grid.occupied).sum() < 2:
        return
    kinds = ["centre", "interior", "lattice"]
    # the farthest of a few candidate pairs, so that most queries bend
    ss = [random_free_point(rng, grid, kinds[seed % 3]) for _ in range(4)]
    gs = [random_free_point(rng, grid, kinds[(seed // 3) % 3]) for _ in range(4)]
    s, g = max(((a, b) for a in ss for b in gs), key=lambda ab: math.dist(*ab))
    want = brute_force_reference(grid, s, g)
    res = shortest_path(grid, s, g)
    if math.isinf(want):
        assert not res.found
    else:
        assert res.length == pytest.approx(want, abs=1e-9)
        assert_valid_path(grid, res, s, g)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10**6), kind=st.sampled_from(["centre", "interior", "lattice"]))
def test_equals_brute_force_over_all_lattice_points_core(seed, kind):
    """Small maps: all lattice points, all pairs checked by the compiled checker (no pruning)."""
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(4, 17, 2))
    grid = random_map(rng, rows, cols, rng.uniform(0.1, 0.45))
    if (~grid.occupied).sum() < 2:
        return
    s = random_free_point(rng, grid, kind)
    g = random_free_point(rng, grid, "centre")
    want = brute_force_core(grid, s, g)
    res = shortest_path(grid, s, g)
    assert res.found == math.isfinite(want)
    if res.found:
        assert res.length == pytest.approx(want, abs=1e-9)


# ---------------------------------------------------------------- ordering against our paths


@settings(max_examples=100, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10**6), kind=st.sampled_from(["centre", "interior"]))
def test_no_longer_than_any_path_we_produce(seed, kind):
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(6, 25, 2))
    grid = random_map(rng, rows, cols, rng.uniform(0.05, 0.35))
    s = random_free_point(rng, grid, kind)
    g = random_free_point(rng, grid, kind)
    res = shortest_path(grid, s, g)
    a8 = astar(grid, s, g, connectivity=8)
    assert res.found == a8.found
    if not res.found:
        return
    assert_valid_path(grid, res, s, g)
    straight = math.dist(s, g)
    assert res.length >= straight - TOL
    if reference_segment_free(grid.occupied, s, g):
        assert res.length == pytest.approx(straight, abs=1e-12)
        assert len(res.path) == 2
    else:
        assert res.length > straight + 1e-12
    assert res.length <= a8.length + TOL
    assert res.length <= astar(grid, s, g, connectivity=4).length + TOL
    for pruning in ("paper", "repeat"):
        pr = plan(grid, s, g, pruning=pruning)
        assert res.length <= pr.stages["improved"].metrics["length"] + TOL
        sm = pr.stages["smoothed"]
        if sm.extras["collision_free"]:
            assert res.length <= sm.metrics["length"] + TOL
    back = shortest_path(grid, g, s)
    assert back.length == pytest.approx(res.length, abs=1e-9)


def test_movingai_arena_never_longer_than_the_published_optimum():
    """The Moving AI optimum is an 8-connected grid length: the true shortest is never longer."""
    from conftest import movingai

    from ompl_improved_astar.io.scenarios import read_scenarios

    grid = OccupancyGrid.from_movingai(movingai("arena.map"))
    scen = read_scenarios(movingai("arena.map.scen"))
    for sc in scen[::8]:
        res = shortest_path(grid, sc.start, sc.goal, cells=True)
        s, g = grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal)
        assert res.found
        assert math.dist(s, g) - TOL <= res.length <= sc.optimal_length + 1e-6


def test_plain_callable_checker_gives_the_same_answer():
    rng = np.random.default_rng(11)
    for _ in range(5):
        grid = random_map(rng, 14, 14, 0.3)
        s = random_free_point(rng, grid, "centre")
        g = random_free_point(rng, grid, "interior")
        core = GridSegmentChecker(grid)
        calls = []

        def plain(p, q, calls=calls, core=core):
            calls.append(1)
            return core(p, q)

        a = shortest_path(grid, s, g)
        b = shortest_path(grid, s, g, checker=plain)
        assert a.found == b.found and len(calls) == b.checks
        if a.found:
            assert b.length == pytest.approx(a.length, abs=1e-12)


@pytest.mark.parametrize("offset", [(-2e-15, -4e-16), (2e-15, 0.0), (0.0, 3e-12), (-5e-10, 5e-10)])
def test_ends_a_hair_off_a_wall_face_or_lattice_point(offset):
    # a non-unit resolution or origin puts an end point "on" a wall face 1e-15 cells off it; the
    # checker (1e-9 snap) sees it on the face, but the exact tangent test did not and pruned the
    # only way round: "visibility search found no path although grid A* did"
    grid = grid_of(
        [
            "..#......",
            ".........",
            ".......#.",
            ".......#.",
            ".........",
        ]
    )
    s = np.array([8.0, 2.0]) + offset  # beside the two-cell wall x in [7, 8], y in [1, 3]
    g = np.array([5.605047791643717, 1.7537738651090538])
    want = brute_force_reference(grid, np.array([8.0, 2.0]), g)
    res = shortest_path(grid, s, g)
    assert res.found and res.length == pytest.approx(want, abs=1e-8)
    assert_valid_path(grid, res, s, g)
    far = OccupancyGrid(grid.occupied, 3.7, (76.97201269294976, -59.275029801357725))
    res = shortest_path(far, far.grid_units_to_world(s), far.grid_units_to_world(g))
    assert res.found and res.length == pytest.approx(3.7 * want, abs=1e-7)
