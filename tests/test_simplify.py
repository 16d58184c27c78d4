"""Tests of simplify.py: bisection, the paper's one-way pruning, two-way pruning."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import PlainGridChecker, reference_segment_free, reference_world
from shapely.geometry import LineString, Point

from ompl_improved_astar import GridSegmentChecker, InputError, OccupancyGrid, astar
from ompl_improved_astar.metrics import path_length
from ompl_improved_astar.simplify import bisect, prune, prune_indices, prune_two_way

# The core counts coordinates within 1e-9 cells of a grid line as on it; because it snaps each
# coordinate separately, segments grazing a lattice point can dip up to a few 1e-9 cells into a
# cell. Penetrations below TOL cells are accepted here (physically nothing).
TOL = 1e-8


def free_by_reference(occ, p, q) -> bool:
    """Independent exact check (shapely, tests/reference.py), up to the core's documented 1e-9 snap."""
    if reference_segment_free(occ, p, q):
        return True
    w = reference_world(occ)
    geom = Point(p) if np.array_equal(p, q) else LineString([p, q])
    if any(geom.distance(Point(c)) <= TOL for c in w.pinch):
        return False
    inside = geom.intersection(w.union)
    parts = getattr(inside, "geoms", [inside])
    for part in parts:
        if part.is_empty:
            continue
        if part.geom_type == "Point":
            pts = [part]
        else:
            pts = [part.interpolate(t, normalized=True) for t in np.linspace(0, 1, 65)]
        if max(w.union.boundary.distance(x) for x in pts) > TOL:
            return False
    return True


def random_grid(rng, rows, cols, density, block):
    coarse = rng.random(((rows + block - 1) // block, (cols + block - 1) // block)) < density
    return np.kron(coarse, np.ones((block, block), dtype=bool))[:rows, :cols]


def random_problem(seed, connectivity=8):
    """A random block map and an A* path on it (None if no path)."""
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(6, 22, 2))
    occ = random_grid(rng, rows, cols, rng.uniform(0.1, 0.4), int(rng.integers(1, 4)))
    free = np.argwhere(~occ)
    if len(free) < 2:
        return None
    s, g = free[rng.choice(len(free), 2, replace=False)]
    grid = OccupancyGrid(occ)
    res = astar(grid, (s[1], s[0]), (g[1], g[0]), cells=True, connectivity=connectivity)
    if not res.found:
        return None
    return occ, grid, res.path


class Table:
    """A segment checker from a visibility table (index pairs), for pure semantics tests."""

    def __init__(self, points, visible):
        self.points = np.asarray(points, dtype=np.float64)
        self.visible = {frozenset(v) for v in visible} | {
            frozenset((i, i + 1)) for i in range(len(points) - 1)
        }
        self.calls = []

    def index(self, p):
        return int(np.argmin(np.linalg.norm(self.points - p, axis=1)))

    def __call__(self, p, q):
        i, j = self.index(p), self.index(q)
        self.calls.append((i, j))
        return frozenset((i, j)) in self.visible


# -- bisection -------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=2, max_size=15),
    st.integers(1, 7),
)
def test_bisect_count_and_positions(pts, k):
    p = np.array(pts)
    q = bisect(p, k)
    assert len(q) == (len(p) - 1) * k + 1
    np.testing.assert_array_equal(q[::k], p)  # original nodes kept, in place
    # every new point lies on its segment at j/k
    for i in range(len(p) - 1):
        for j in range(1, k):
            np.testing.assert_allclose(q[i * k + j], p[i] + j / k * (p[i + 1] - p[i]), atol=1e-9)
    assert path_length(q) == pytest.approx(path_length(p), rel=1e-9, abs=1e-9)


def test_bisect_k1_is_a_copy():
    p = np.array([[0.0, 0.0], [1.0, 2.0]])
    q = bisect(p, 1)
    np.testing.assert_array_equal(q, p)
    q[0, 0] = 5.0
    assert p[0, 0] == 0.0


@pytest.mark.parametrize("k", [0, -1, 1.5, 2.0, "2", None, True])
def test_bisect_bad_k_names_k_and_value(k):
    with pytest.raises(InputError, match=r"`k`.*" + repr(k).replace(".", r"\.")):
        bisect([[0, 0], [1, 1]], k)


@pytest.mark.parametrize(
    "pts, match",
    [
        ([[0, 0]], r"`points`.*at least 2.*got 1"),
        ([], r"`points`.*got 0"),
        ([[0, 0], [float("nan"), 1]], r"`points`.*index 1.*nan"),
        ([[0, 1, 2], [3, 4, 5]], r"`points`.*shape \(2, 3\)"),
    ],
)
def test_bad_points_everywhere(pts, match):
    with pytest.raises(InputError, match=match):
        bisect(pts)
    with pytest.raises(InputError, match=match):
        prune(pts, lambda p, q: True)
    with pytest.raises(InputError, match=match):
        prune_two_way(pts, lambda p, q: True)


# -- the paper's one-way pruning: semantics -----------------------------------------------------


def test_prune_keeps_the_farthest_visible_node():
    pts = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0]], dtype=float)
    # 0 sees 1 and 3 (not 2, 4, 5): the paper keeps 3, the farthest visible, not the nearer 1
    table = Table(pts, [(0, 3), (3, 5)])
    assert prune_indices(pts, table).tolist() == [0, 3, 5]
    # the test order from s: last, last-1, ... (stop at the first free one)
    assert table.calls[:3] == [(0, 5), (0, 4), (0, 3)]
    assert table.calls[3:] == [(3, 5)]


def test_prune_reverse_runs_from_the_goal():
    pts = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]], dtype=float)
    # forward: 0 -> 2 (farthest seen from 0) -> 4 ; backward: 4 -> 1 (farthest seen from 4) -> 0
    table = Table(pts, [(0, 2), (2, 4), (1, 4)])
    assert prune_indices(pts, table).tolist() == [0, 2, 4]
    table.calls.clear()
    assert prune_indices(pts, table, reverse=True).tolist() == [0, 1, 4]
    assert table.calls[0] == (4, 0)
    np.testing.assert_array_equal(prune(pts, table, reverse=True), pts[[0, 1, 4]])


def test_prune_handcrafted_grid_corner():
    # an L around a block: the pruned path goes from start to the block's corner to the goal
    occ = np.zeros((6, 6), bool)
    occ[0:4, 2:4] = True  # block cols 2-3, rows 0-3
    grid = OccupancyGrid(occ)
    path = np.array([[0.5, 0.5], [0.5, 4.5], [4.5, 4.5], [4.5, 0.5]])
    dense = bisect(path, 4)
    out = prune(dense, GridSegmentChecker(grid))
    # from (0.5, 0.5) the farthest visible node of the dense L; the result is free and shorter
    assert np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1])
    assert path_length(out) < path_length(path)
    for p, q in zip(out[:-1], out[1:]):
        assert free_by_reference(occ, p, q)
    # the first kept node after the start is the farthest one the start can see
    ch = GridSegmentChecker(grid)
    i1 = int(np.nonzero((dense == out[1]).all(axis=1))[0][0])
    assert ch(dense[0], dense[i1])
    assert not any(ch(dense[0], dense[j]) for j in range(i1 + 1, len(dense)))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.booleans())
def test_compiled_prune_equals_the_paper_loop_with_the_reference_check(seed, reverse):
    prob = random_problem(seed)
    if prob is None:
        return
    occ, grid, path = prob
    dense = bisect(path, 2)
    fast = prune_indices(dense, GridSegmentChecker(grid), reverse=reverse)
    slow = prune_indices(dense, lambda p, q: free_by_reference(occ, p, q), reverse=reverse)
    np.testing.assert_array_equal(fast, slow)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.booleans())
def test_batched_python_prune_equals_compiled(seed, reverse):
    prob = random_problem(seed)
    if prob is None:
        return
    occ, grid, path = prob
    dense = bisect(path, 3)
    fast = prune_indices(dense, GridSegmentChecker(grid), reverse=reverse)
    batched = prune_indices(dense, PlainGridChecker(grid), reverse=reverse)
    np.testing.assert_array_equal(fast, batched)


# -- properties on random maps ----------------------------------------------------------------


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    st.integers(0, 10_000),
    st.sampled_from([4, 8]),
    st.integers(1, 4),
    st.sampled_from(["paper", "repeat"]),
)
def test_two_way_pruning_properties(seed, connectivity, k, mode):
    prob = random_problem(seed, connectivity)
    if prob is None:
        return
    occ, grid, path = prob
    ch = GridSegmentChecker(grid)
    out, rounds = prune_two_way(path, ch, k=k, mode=mode)
    # endpoints, free, never longer, and never longer than one-way pruning of the input
    assert np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1])
    for p, q in zip(out[:-1], out[1:]):
        assert free_by_reference(occ, p, q)
    assert path_length(out) <= path_length(path) + 1e-9
    one = prune(path, ch)
    assert path_length(one) <= path_length(path) + 1e-9
    if mode == "paper":
        assert rounds == 1
        manual = prune(bisect(prune(bisect(path, k), ch), k), ch, reverse=True)
        np.testing.assert_array_equal(out, manual)
    else:
        paper, _ = prune_two_way(path, ch, k=k, mode="paper")
        assert path_length(out) <= path_length(paper) + 1e-9
        assert 1 <= rounds <= 20
    # deterministic
    again, r2 = prune_two_way(path, GridSegmentChecker(grid), k=k, mode=mode)
    np.testing.assert_array_equal(out, again)
    assert r2 == rounds


def test_repeat_mode_reports_rounds_and_respects_max_rounds():
    # a zig-zag in free space: the paper round already gives the straight line, so
    # "repeat" runs exactly one more round that finds nothing
    grid = OccupancyGrid(np.zeros((10, 10), bool))
    ch = GridSegmentChecker(grid)
    zig = np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 0.5], [3.5, 1.5], [9.5, 9.5]])
    out, rounds = prune_two_way(zig, ch, mode="repeat")
    assert rounds == 2
    np.testing.assert_array_equal(out, zig[[0, -1]])
    _, rounds = prune_two_way(zig, ch, mode="repeat", max_rounds=1)
    assert rounds == 1


def test_colliding_input_segments_are_kept_not_crossed_out():
    occ = np.zeros((5, 5), bool)
    occ[2, 2] = True
    grid = OccupancyGrid(occ)
    ch = GridSegmentChecker(grid)
    # the middle segment cuts through the obstacle; pruning must not get stuck or
    # invent new colliding segments, and it keeps the colliding segment as it is
    path = np.array([[0.5, 0.5], [0.5, 2.5], [1.5, 2.5], [3.5, 2.5], [4.5, 2.5], [4.5, 4.5]])
    out, _ = prune_two_way(path, ch, mode="repeat")
    bad = [i for i in range(len(out) - 1) if not ch(out[i], out[i + 1])]
    assert len(bad) == 1
    np.testing.assert_array_equal(out[bad[0] : bad[0] + 2], path[2:4])
    # the one-way loop (no fast path) keeps the input's own segment where nothing is free
    idx = prune_indices(path, lambda p, q: bool(ch(p, q)))
    assert idx[0] == 0 and idx[-1] == len(path) - 1


def test_bad_options():
    pts = [[0.5, 0.5], [1.5, 1.5]]
    ch = lambda p, q: True  # noqa: E731
    with pytest.raises(InputError, match=r"`mode`.*'fast'"):
        prune_two_way(pts, ch, mode="fast")
    with pytest.raises(InputError, match=r"`max_rounds`.*0"):
        prune_two_way(pts, ch, mode="repeat", max_rounds=0)
    with pytest.raises(InputError, match=r"`k`.*0"):
        prune_two_way(pts, ch, k=0)
    with pytest.raises(InputError, match=r"`segment_free`"):
        prune(pts, "not a checker")


def test_pruning_on_movingai_arena_is_free_and_shorter():
    from conftest import movingai

    grid = OccupancyGrid.from_movingai(movingai("arena.map"))
    ch = GridSegmentChecker(grid)
    lines = movingai("arena.map.scen").read_text().splitlines()[1::13]
    for line in lines:
        f = line.split("\t")
        s, g = (int(f[4]), int(f[5])), (int(f[6]), int(f[7]))
        res = astar(grid, s, g, cells=True)
        assert res.found
        out, _ = prune_two_way(res.path, ch)
        assert path_length(out) <= res.length + 1e-9
        # against the Moving AI optimum: A* is optimal, pruning can only be as short or shorter
        assert res.cost == pytest.approx(float(f[8]), abs=1e-6)
        for p, q in zip(out[:-1], out[1:]):
            assert free_by_reference(grid.occupied, p, q)
        assert math.isfinite(path_length(out))


@pytest.mark.parametrize("sides", [(True, True), (True, False), (False, False)])
def test_input_check_of_diagonal_moves_through_corners(sides):
    """
    The compiled round tests the input's segments itself (moves between cell centres without a
    walk when no corner can block them): a diagonal move between two obstacles that touch at
    its corner collides (it is kept as it is), one past a single obstacle corner is free. Same
    points as with the plain checker's NumPy round.
    """
    from reference import PlainGridChecker

    occ = np.zeros((6, 6), bool)
    occ[2, 3], occ[3, 2] = sides  # the side cells of the move (2, 2) -> (3, 3)
    grid = OccupancyGrid(occ)
    # through that corner and back: a free shortcut (4.5, y) passes the move, pruning would drop it
    path = np.array([[4.5, 0.5], [4.5, 1.5], [3.5, 1.5], [2.5, 2.5], [3.5, 3.5], [4.5, 3.5], [5.5, 3.5], [5.5, 5.5]])
    got, _ = prune_two_way(path, GridSegmentChecker(grid))
    want, _ = prune_two_way(path, PlainGridChecker(grid))
    assert got.tobytes() == want.tobytes()
    assert GridSegmentChecker(grid)(path[3], path[4]) == (not all(sides))
