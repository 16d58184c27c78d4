"""
The compiled two-way pruning (with and without the exact early rejection for
optimal grid paths) returns bit for bit the points of the plain Python loop.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from conftest import movingai
from reference import PlainGridChecker

from ompl_improved_astar import _core
from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios
from ompl_improved_astar.search import astar
from ompl_improved_astar.simplify import bisect, prune_loop, prune_two_way


def reference_round(path, checker, k=2):
    """bisect -> prune forward -> bisect -> prune backward with the plain loop."""
    b = bisect(path, k)
    p = b[prune_loop(b, checker)]
    b = bisect(p, k)[::-1].copy()
    idx = np.asarray(prune_loop(b, checker))
    return b[idx][::-1]


#: the compiled round sets up the bounds of an optimal path only from this many forward points (BOUNDS_MIN in
#: prune.cpp); a shorter one runs the plain loop
BOUNDS_MIN = 129


def check_same(grid, path, grid_optimal, k=2):
    want = reference_round(path, PlainGridChecker(grid), k)
    for flag in ({False, grid_optimal}):
        got, rounds = prune_two_way(path, GridSegmentChecker(grid), k=k, grid_optimal=flag)
        assert rounds == 1
        assert got.shape == want.shape and got.tobytes() == want.tobytes(), flag
    n = len(path)
    if grid_optimal and (n - 1) * k + 1 < BOUNDS_MIN:
        # the same path bisected finer, so that the forward pass has the bounds and their rejections
        kb = -(-(BOUNDS_MIN - 1) // (n - 1))
        want = reference_round(path, PlainGridChecker(grid), kb)
        got, _ = prune_two_way(path, GridSegmentChecker(grid), k=kb, grid_optimal=True)
        assert got.tobytes() == want.tobytes(), kb


@pytest.mark.parametrize("seed", range(12))
def test_random_grids_and_paths(seed):
    rng = np.random.default_rng(seed)
    rows, cols = rng.integers(8, 48, 2)
    occ = rng.random((rows, cols)) < rng.uniform(0.05, 0.35)
    grid = OccupancyGrid(occ, resolution=float(rng.choice([1.0, 0.05, 0.3])),
                         origin=tuple(rng.uniform(-5, 5, 2)))
    free = np.argwhere(~occ)
    for _ in range(6):
        (sr, sc), (gr, gc) = free[rng.integers(len(free), size=2)]
        kw = dict(cells=True, connectivity=int(rng.choice([4, 8])))
        if kw["connectivity"] == 8 and rng.random() < 0.3:
            kw["algorithm"] = "jps"
        if kw["connectivity"] == 8 and "algorithm" not in kw and rng.random() < 0.3:
            kw["corner_cutting"] = True
        res = astar(grid, (sc, sr), (gc, gr), **kw)
        if not res.found or len(res.path) < 3:
            continue
        check_same(grid, res.path, True, k=int(rng.choice([2, 2, 3])))
        # a world-point query (off-centre start and goal)
        s = grid.cell_to_world([sc, sr]) + rng.uniform(-0.45, 0.45, 2) * grid.resolution
        g = grid.cell_to_world([gc, gr]) + rng.uniform(-0.45, 0.45, 2) * grid.resolution
        res = astar(grid, s, g, connectivity=8)
        if res.found and len(res.path) >= 3:
            check_same(grid, res.path, True)


def test_non_grid_paths_without_the_hint():
    rng = np.random.default_rng(7)
    occ = rng.random((40, 40)) < 0.15
    grid = OccupancyGrid(occ)
    ch = GridSegmentChecker(grid)
    done = 0
    while done < 10:
        pts = rng.uniform(0, 40, (int(rng.integers(3, 12)), 2))
        if not ch.many(pts[:-1], pts[1:]).all():
            continue
        check_same(grid, pts, False)
        done += 1


@pytest.mark.parametrize("name,count,max_len", [
    ("arena", 6, None), ("Paris_1_256", 4, None), ("random-32-32-20", 6, None),
    ("maze512-1-0", 3, 400.0), ("64room_005", 3, 300.0),
])
def test_movingai_paths(name, count, max_len):
    grid = OccupancyGrid.from_movingai(movingai(f"{name}.map"))
    scen = movingai(f"{name}-random-1.scen" if name.startswith("random") else f"{name}.map.scen")
    problems = sorted(read_scenarios(scen), key=lambda s: s.optimal_length)
    if max_len is not None:
        problems = [s for s in problems if s.optimal_length <= max_len]
    for s in problems[-count:]:
        for algorithm, heuristic in (("astar", "euclidean"), ("jps", "octile")):
            res = astar(grid, s.start, s.goal, cells=True, algorithm=algorithm, heuristic=heuristic)
            check_same(grid, res.path, True)


def walled_grid(rng, size=48, walls=9):
    """Long one-cell walls with one-cell gaps: the blocking runs of the compiled loop meet their ends and gaps."""
    occ = np.zeros((size, size), bool)
    for _ in range(walls):
        at, a, b = int(rng.integers(size)), *sorted(int(v) for v in rng.integers(0, size, 2))
        if rng.random() < 0.5:
            occ[at, a:b + 1] = True
        else:
            occ[a:b + 1, at] = True
        for _ in range(int(rng.integers(0, 3))):  # doors
            occ[rng.integers(size), rng.integers(size)] = False
    return occ


def free_walk(rng, checker, occ, count, step):
    """A random polyline of `count` points whose segments are free (cell units, resolution 1)."""
    free = np.argwhere(~occ)
    r, c = free[rng.integers(len(free))]
    pts = [np.array([c + 0.5, r + 0.5])]
    while len(pts) < count:
        q = pts[-1] + rng.normal(0.0, step, 2)
        if rng.random() < 0.3:  # lattice points and cell edges: segments that graze obstacle edges and corners
            q = np.round(q * 2.0) / 2.0
        if np.all((q >= 0) & (q <= occ.shape[::-1])) and checker.point_free(q) and checker(pts[-1], q):
            pts.append(q)
    return np.array(pts)


@pytest.mark.parametrize("seed", range(10))
def test_walled_grids(seed):
    """Long walls, doors and wall ends: the runs and the skipped blocks of candidates keep the plain loop's points."""
    rng = np.random.default_rng(100 + seed)
    occ = walled_grid(rng)
    grid = OccupancyGrid(occ)
    ch = GridSegmentChecker(grid)
    for _ in range(4):
        check_same(grid, free_walk(rng, ch, occ, int(rng.integers(20, 90)), float(rng.choice([1.5, 4.0, 9.0]))), False)
    free = np.argwhere(~occ)
    for _ in range(6):
        (sr, sc), (gr, gc) = free[rng.integers(len(free), size=2)]
        res = astar(grid, (sc, sr), (gc, gr), cells=True, connectivity=int(rng.choice([4, 8])))
        if res.found and len(res.path) >= 3:
            check_same(grid, res.path, True)


def zigzag_grid(rng, length=60, copies=3):
    """
    Two-row corridors that switch sides of their middle grid line: runs of free cells above it, then below,
    with one column free on both sides at each switch (no pinch corner). A segment along the middle line is
    free, but the grid distance between its ends is up to 1.5 times its length (the search climbs at every
    switch): the interval bound does not hold there, so the compiled loop must not apply it on one grid line.
    Several corridors, vertical (transposed) ones too, joined at their ends.
    """
    rows = 4 * copies + 1
    occ = np.ones((rows, length + 2), bool)
    for i in range(copies):
        top = 4 * i + 1  # rows top, top + 1 around the grid line y = top + 1
        side = int(rng.integers(2))
        c = 1
        while c <= length:
            run = int(rng.integers(1, 5))
            occ[top + side, c:min(c + run, length + 1)] = False
            c += run
            if c <= length:
                occ[top:top + 2, c] = False  # the switch column
                side = 1 - side
                c += 1
        occ[top:top + 4, length if i % 2 == 0 else 1] = False  # join to the next corridor
    return occ[:rows - 2] if rng.random() < 0.5 else occ[:rows - 2].T.copy()


@pytest.mark.parametrize("seed", range(8))
def test_grid_line_segments(seed):
    """Segments along a grid line whose ends are farther apart on the grid than the interval bound allows."""
    rng = np.random.default_rng(300 + seed)
    occ = zigzag_grid(rng)
    grid = OccupancyGrid(occ)
    free = np.argwhere(~occ)
    for _ in range(6):
        (sr, sc), (gr, gc) = free[rng.integers(len(free), size=2)]
        for connectivity in (4, 8):
            res = astar(grid, (sc, sr), (gc, gr), cells=True, connectivity=connectivity)
            if res.found and len(res.path) >= 3:
                check_same(grid, res.path, True)


def serpentine_grid(corridor, width=10, turns=8):
    """A straight corridor into a room whose walls make the path snake: a long arc in a small box, seen from the corridor."""
    rows, cols = 2 * turns + 3, corridor + width + 3
    occ = np.ones((rows, cols), bool)
    occ[1, 1:corridor + 1] = False
    room = slice(corridor + 1, corridor + 1 + width)
    occ[1:2 * turns + 2, room] = False
    for t in range(turns):  # a wall under every other row, open at alternating ends
        r = 2 * t + 2
        if t % 2 == 0:
            occ[r, corridor + 1:corridor + width] = True
        else:
            occ[r, corridor + 2:corridor + 1 + width] = True
    return occ


@pytest.mark.parametrize("width", [6, 16, 24])
def test_long_arc_in_a_small_box(width):
    """Candidates far along the path but close in space: every level of the skipped blocks must bound its points."""
    for corridor in range(2, 40, 3):
        occ = serpentine_grid(corridor, width=width, turns=8)
        grid = OccupancyGrid(occ)
        for connectivity in (4, 8):
            res = astar(grid, (1.5, 1.5), (corridor + width / 2 + 1.0, 17.5), cells=False, connectivity=connectivity)
            assert res.found
            check_same(grid, res.path, True)


def test_threads_and_alternating_lengths():
    """The compiled loops keep their arrays in per-thread buffers reused from call to call: long (maze) and short
    (random map) paths alternating, serially and on four threads at once (the GIL released), give the plain
    loop's points."""
    problems = []
    for name, scen, keep in (("maze512-1-0", "maze512-1-0.map.scen", 4), ("random-64-64-20", "random-64-64-20-random-1.scen", 12)):
        grid = OccupancyGrid.from_movingai(movingai(f"{name}.map"))
        scenarios = [s for s in read_scenarios(movingai(scen)) if 40.0 <= s.optimal_length <= 400.0]
        scenarios = sorted(scenarios, key=lambda s: s.optimal_length)[-keep:]
        problems.append([(grid, astar(grid, s.start, s.goal, cells=True).path) for s in scenarios])
    long, short = problems
    jobs = [job for i, job in enumerate(short) for job in ([long[i % len(long)]] if i % 3 == 0 else []) + [job]]
    want = [reference_round(p, PlainGridChecker(grid)).tobytes() for grid, p in jobs]

    def run(job):
        grid, p = job
        return prune_two_way(p, GridSegmentChecker(grid), grid_optimal=True)[0].tobytes()

    assert [run(job) for job in jobs] == want
    with ThreadPoolExecutor(4) as pool:
        for _ in range(6):
            assert list(pool.map(run, jobs)) == want


def test_both_sides_of_the_forms_threshold():
    """prune_one_way builds its blocks' quadrant forms (the bound rules on whole blocks) only for 129 points or
    more (FORMS_MIN in prune.cpp), and prune_two_way sets up the bounds at all only from 129 forward points
    (BOUNDS_MIN); shorter passes run the plain loop. Optimal paths whose bisected forward
    pass has from 97 to 161 points, on both sides of that size, give the plain loop's points."""
    rng = np.random.default_rng(13)
    occ = rng.random((64, 64)) < 0.2
    grid = OccupancyGrid(occ)
    free = np.argwhere(~occ)
    sizes = set()
    tries = 0
    while len(sizes) < 16 and tries < 3000:
        tries += 1
        (sr, sc), (gr, gc) = free[rng.integers(len(free), size=2)]
        res = astar(grid, (sc, sr), (gc, gr), cells=True, connectivity=int(rng.choice([4, 8])))
        n1 = 2 * len(res.path) - 1 if res.found else 0
        if not 97 <= n1 <= 161 or n1 in sizes:
            continue
        sizes.add(n1)
        want = reference_round(res.path, PlainGridChecker(grid))
        # the compiled round itself (the library falls back to the plain loop when it gets stuck)
        got, _, complete = _core.prune_two_way(grid.occupied_u8, np.ascontiguousarray(res.path, dtype=np.float64),
                                               0.0, 0.0, 1.0, 2, True)
        assert complete and got.tobytes() == want.tobytes(), n1
        check_same(grid, res.path, True)
    assert min(sizes) < 129 <= max(sizes), sizes


def test_end_point_states_do_not_leak_between_calls():
    """The compiled loop keeps each point's end test in a per-thread buffer, valid for one call only (a stamp per
    call, no clearing). Point 2 is free in path A and a blocked pinch corner in path B (its segment from point 0 runs
    through free cells, so only the end test rejects it): B, run right after A, must see point 2 blocked."""
    occ = np.zeros((6, 6), bool)
    occ[3, 2] = occ[2, 3] = True  # the lattice point (3, 3) between two diagonal obstacles: blocked
    grid = OccupancyGrid(occ)
    plain = PlainGridChecker(grid)
    a = np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 2.5]])
    b = np.array([[0.5, 0.5], [1.5, 1.5], [3.0, 3.0]])
    assert plain(a[0], a[2]) and not plain(b[0], b[2]) and plain(b[0], b[1])
    for _ in range(3):
        kept_a, _, complete_a = _core.prune(grid.occupied_u8, a)
        kept_b, _, complete_b = _core.prune(grid.occupied_u8, b)
        assert (kept_a, complete_a) == ([0, 2], True)
        assert kept_b == [0, 1] and not complete_b  # stuck at point 1: its only successor is blocked
