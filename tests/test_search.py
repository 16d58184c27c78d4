"""Compiled A* and exact line of sight against Moving AI optima and independent references."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import movingai, random_occupancy
from reference import reference_astar_cost, reference_world

from ompl_improved_astar import GridSegmentChecker, InputError, OccupancyGrid, QueryError, astar
from ompl_improved_astar.io.scenarios import read_scenarios, scenario_map_path

SMALL = ["arena.map.scen", "random-32-32-20-random-1.scen", "random-64-64-20-random-1.scen"]
LARGE = [
    ("Paris_1_256.map.scen", 23),
    ("64room_005.map.scen", 97),
    ("maze512-1-0.map.scen", 607),
    ("Paris_1_1024.map.scen", 251),
]


def _check_scenarios(scen_name, step):
    scen = movingai(scen_name)
    problems = read_scenarios(scen)
    grid = OccupancyGrid.from_movingai(scenario_map_path(scen, problems[0]))
    chosen = problems[::step]
    if step > 1:
        chosen.append(problems[-1])  # the longest problem of the file
    for s in chosen:
        for h in ("euclidean", "octile"):
            r = astar(grid, s.start, s.goal, cells=True, heuristic=h)
            assert r.found, (scen_name, s.index)
            assert abs(r.cost - s.optimal_length) <= 1e-6, (
                scen_name,
                s.index,
                h,
                r.cost,
                s.optimal_length,
            )
            # the returned cells are a valid 8-connected walk of that cost, no corner cutting
            steps = np.diff(r.cells, axis=0)
            assert np.all(np.abs(steps).max(axis=1) == 1)
            assert not grid.occupied[r.cells[:, 1], r.cells[:, 0]].any()
            diag = np.all(steps != 0, axis=1)
            for (c, rr), (dc, dr) in zip(r.cells[:-1][diag], steps[diag]):
                assert not grid.occupied[rr, c + dc] and not grid.occupied[rr + dr, c]
            walk = np.count_nonzero(~diag) + math.sqrt(2) * np.count_nonzero(diag)
            assert abs(walk - r.cost) < 1e-9
    return len(chosen)


@pytest.mark.parametrize("scen_name", SMALL)
def test_astar_matches_movingai_optimum_all_problems(scen_name):
    assert _check_scenarios(scen_name, 1) > 100


@pytest.mark.parametrize("scen_name, step", LARGE)
def test_astar_matches_movingai_optimum_spread(scen_name, step):
    assert _check_scenarios(scen_name, step) >= 10


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("corner_cutting", [False, True])
def test_astar_cost_matches_reference_dijkstra(rng, connectivity, corner_cutting):
    heuristics = (
        ("euclidean", "octile", "manhattan") if connectivity == 4 else ("euclidean", "octile")
    )
    for trial in range(25):
        occ = random_occupancy(rng, int(rng.integers(1, 20)), int(rng.integers(1, 20)), 0.3)
        free = np.argwhere(~occ)
        if len(free) < 2:
            continue
        grid = OccupancyGrid(occ)
        (r0, c0), (r1, c1) = free[rng.choice(len(free), 2, replace=False)]
        expected = reference_astar_cost(occ, (c0, r0), (c1, r1), connectivity, corner_cutting)
        for h in heuristics:
            res = astar(
                grid,
                (c0, r0),
                (c1, r1),
                cells=True,
                connectivity=connectivity,
                heuristic=h,
                corner_cutting=corner_cutting,
            )
            if math.isinf(expected):
                assert not res.found and math.isinf(res.cost) and len(res.path) == 0
            else:
                assert res.found and abs(res.cost - expected) < 1e-9, (trial, h)
                if connectivity == 4:
                    assert np.all(np.abs(np.diff(res.cells, axis=0)).sum(axis=1) == 1)


def test_forward_equals_reverse_and_deterministic(rng):
    occ = random_occupancy(rng, 60, 60, 0.25, block=2)
    grid = OccupancyGrid(occ)
    free = np.argwhere(~occ)
    for _ in range(20):
        (r0, c0), (r1, c1) = free[rng.choice(len(free), 2, replace=False)]
        a = astar(grid, (c0, r0), (c1, r1), cells=True)
        b = astar(grid, (c1, r1), (c0, r0), cells=True)
        assert a.found == b.found
        if a.found:
            assert abs(a.cost - b.cost) < 1e-9
            again = astar(OccupancyGrid(occ), (c0, r0), (c1, r1), cells=True)
            np.testing.assert_array_equal(a.cells, again.cells)
            assert a.expansions == again.expansions


def test_wall_means_no_path():
    occ = np.zeros((5, 9), bool)
    occ[:, 4] = True
    r = astar(OccupancyGrid(occ), (0.5, 0.5), (8.5, 4.5))
    assert not r.found and r.expansions == 20  # the whole left side, nothing more
    assert math.isinf(r.length)


def test_diagonal_gap_is_closed_without_corner_cutting():
    # two obstacles touching at a corner: the diagonal squeeze is forbidden in both modes
    occ = np.array([[0, 1], [1, 0]], bool)
    g = OccupancyGrid(occ)
    assert not astar(g, (0, 0), (1, 1), cells=True).found
    assert not astar(g, (0, 0), (1, 1), cells=True, corner_cutting=True).found


@pytest.mark.parametrize("shape", [(1, 7), (7, 1), (1, 1)])
def test_narrow_grids(shape):
    g = OccupancyGrid(np.zeros(shape, bool))
    goal = (shape[1] - 1, shape[0] - 1)
    r = astar(g, (0, 0), goal, cells=True)
    assert r.found and r.cost == max(shape) - 1
    assert np.allclose(r.path[0], g.cell_to_world((0, 0))) and np.allclose(
        r.path[-1], g.cell_to_world(goal)
    )


def test_world_points_and_path_endpoints():
    g = OccupancyGrid(np.zeros((10, 10), bool), resolution=0.5, origin=(1.0, 1.0))
    r = astar(g, (1.1, 1.2), (5.9, 5.3))
    assert r.found
    np.testing.assert_allclose(r.path[0], (1.1, 1.2))
    np.testing.assert_allclose(r.path[-1], (5.9, 5.3))
    np.testing.assert_allclose(r.path[1:-1], g.cell_to_world(r.cells[1:-1]))
    same_cell = astar(g, (1.1, 1.1), (1.2, 1.2))
    assert same_cell.found and len(same_cell.path) == 2


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(start=(-1, 0)), "start .* outside"),
        (dict(goal=(0, math.nan)), "goal .* not finite"),
        (dict(goal=(2.5, 2.5)), "goal .* occupied"),
        (dict(connectivity=6), "connectivity"),
        (dict(heuristic="chebyshev"), "heuristic"),
    ],
)
def test_bad_queries(kwargs, match):
    occ = np.zeros((5, 5), bool)
    occ[2, 2] = True
    args = dict(start=(0.5, 0.5), goal=(4.5, 4.5))
    args.update(kwargs)
    with pytest.raises(InputError, match=match):
        astar(OccupancyGrid(occ), args.pop("start"), args.pop("goal"), **args)
    with pytest.raises(QueryError, match="cell .* outside"):
        astar(OccupancyGrid(occ), (0, 0), (5, 0), cells=True)
    with pytest.raises(QueryError, match="integers"):
        astar(OccupancyGrid(occ), (0.5, 0), (4, 0), cells=True)


# -- line of sight -------------------------------------------------------------------------


def _lattice_points(rng, n, cols, rows, denom):
    return np.stack(
        [
            rng.integers(0, cols * denom + 1, n) / denom,
            rng.integers(0, rows * denom + 1, n) / denom,
        ],
        1,
    )


@pytest.mark.parametrize("denom", [1, 2, 4])
def test_line_of_sight_matches_reference_on_lattice_segments(rng, denom):
    """Endpoints on a fine lattice hit edges and corners exactly: the hard cases."""
    checked = blocked = 0
    for trial in range(12):
        rows, cols = int(rng.integers(3, 14)), int(rng.integers(3, 14))
        occ = random_occupancy(rng, rows, cols, 0.3)
        world = reference_world(occ)
        checker = GridSegmentChecker(OccupancyGrid(occ))
        P = _lattice_points(rng, 150, cols, rows, denom)
        Q = _lattice_points(rng, 150, cols, rows, denom)
        got = checker.many(P, Q)
        for p, q, g in zip(P, Q, got):
            expected = world.segment_free(p, q)
            assert g == expected, (trial, p.tolist(), q.tolist(), occ.astype(int).tolist())
            assert checker(p, q) == expected
            checked += 1
            blocked += not expected
    assert 0.2 * checked < blocked < 0.9 * checked  # both verdicts are exercised


def test_line_of_sight_matches_reference_on_random_segments(rng):
    for _trial in range(6):
        occ = random_occupancy(rng, 20, 20, 0.2)
        world = reference_world(occ)
        grid = OccupancyGrid(occ, resolution=0.3, origin=(-2.0, 1.0))
        checker = GridSegmentChecker(grid)
        U = rng.random((200, 4)) * 20
        got = checker.many(grid.grid_units_to_world(U[:, :2]), grid.grid_units_to_world(U[:, 2:]))
        for u, g in zip(U, got):
            assert g == world.segment_free(u[:2], u[2:])


def test_line_of_sight_edge_cases():
    occ = np.zeros((3, 3), bool)
    occ[1, 1] = True
    c = GridSegmentChecker(OccupancyGrid(occ))
    assert c((0.5, 1.0), (2.5, 1.0))  # along the obstacle's bottom edge: touching
    assert c((1.0, 0.0), (1.0, 3.0))  # along its left edge
    assert not c((0.5, 1.5), (2.5, 1.5))  # through it
    assert c((0.5, 0.5), (1.0, 1.0))  # ends at its corner
    assert not c((0.0, 3.0), (3.0, 0.0))  # the anti-diagonal crosses the obstacle's interior
    pinch = np.array([[0, 1], [1, 0]], bool)
    cp = GridSegmentChecker(OccupancyGrid(pinch))
    assert not cp((0.5, 0.5), (1.5, 1.5))  # through the pinch corner of two diagonal obstacles
    assert not cp((1.0, 1.0), (0.5, 0.5))  # ends at the pinch corner
    two = np.array([[1, 1], [0, 0]], bool)
    ct = GridSegmentChecker(OccupancyGrid(two))
    assert ct((0.5, 1.0), (1.5, 1.0))  # along the outside of a wall's edge
    assert not ct((0.0, 1.0), (1.5, 1.0))  # (0, 1): the wall and the outside touch diagonally there
    wall = np.array([[1, 0], [1, 0]], bool)
    cw = GridSegmentChecker(OccupancyGrid(np.hstack([wall[:, ::-1], wall])))
    assert not cw((2.0, 0.2), (2.0, 1.8))  # the seam between two adjacent obstacle cells
    assert c((0.5, 0.5), (0.5, 0.5))
    assert not c((-0.5, 0.5), (0.5, 0.5))  # outside the grid counts as an obstacle


@pytest.mark.parametrize("border", [False, True])
def test_clearance_matches_shapely(rng, border):
    from shapely.geometry import LineString, box
    from shapely.ops import unary_union

    for trial in range(8):
        occ = random_occupancy(rng, 18, 23, 0.08)
        grid = OccupancyGrid(occ, resolution=0.5, origin=(1.0, -2.0))
        cells = [box(c, r, c + 1, r + 1) for r, c in zip(*np.nonzero(occ))]
        if border:
            cells += [
                box(-50, -50, 0, 73),
                box(23, -50, 73, 73),
                box(-50, -50, 73, 0),
                box(-50, 18, 73, 73),
            ]
        obstacles = unary_union(cells)
        checker = GridSegmentChecker(grid)
        pts_u = rng.random((6, 2)) * (23, 18)
        got = checker.clearance(grid.grid_units_to_world(pts_u), border=border)
        for i, d in enumerate(got):
            seg = LineString([tuple(pts_u[i]), tuple(pts_u[i + 1])])
            assert abs(d - 0.5 * seg.distance(obstacles)) < 1e-9, (trial, i)
        capped = checker.clearance(grid.grid_units_to_world(pts_u), max_dist=0.25, border=border)
        np.testing.assert_allclose(capped, np.minimum(got, 0.25), atol=1e-12)
        one = checker.clearance(grid.grid_units_to_world(pts_u[:1]), border=border)
        from shapely.geometry import Point

        assert abs(one[0] - 0.5 * Point(pts_u[0]).distance(obstacles)) < 1e-9


@pytest.mark.parametrize("algorithm", ["astar", "jps"])
def test_stepped_search_stops_and_resumes_identically(rng, algorithm):
    occ = random_occupancy(rng, 120, 120, 0.25, block=2)
    occ[:2, :2] = occ[-2:, -2:] = False
    grid = OccupancyGrid(occ)
    whole = astar(grid, (0, 0), (119, 119), cells=True, algorithm=algorithm)
    polls = []
    stopped = astar(
        grid,
        (0, 0),
        (119, 119),
        cells=True,
        algorithm=algorithm,
        chunk=7,
        should_stop=lambda: polls.append(1) or len(polls) >= 2,
    )
    assert stopped.stopped and not stopped.found and stopped.expansions == 14
    never = astar(
        grid,
        (0, 0),
        (119, 119),
        cells=True,
        algorithm=algorithm,
        chunk=5,
        should_stop=lambda: False,
    )
    assert not never.stopped and never.found == whole.found
    if whole.found:
        np.testing.assert_array_equal(never.cells, whole.cells)
        assert never.expansions == whole.expansions
    with pytest.raises(InputError, match="chunk"):
        astar(grid, (0, 0), (119, 119), cells=True, chunk=0, should_stop=lambda: False)


def test_corner_cutting_path_never_clips_from_off_centre_points():
    occ = np.zeros((3, 3), bool)
    occ[1, 0] = True  # blocked side cell of the diagonal (0,0) -> (1,1)
    grid = OccupancyGrid(occ)
    checker = GridSegmentChecker(grid)
    r = astar(grid, (0.1, 0.9), (1.5, 1.5), corner_cutting=True)
    assert r.found
    for p, q in zip(r.path[:-1], r.path[1:]):
        assert checker(p, q), (p, q)
    np.testing.assert_allclose(r.path[0], (0.1, 0.9))


def test_grid_does_not_freeze_the_callers_array_and_rejects_map_corners():
    occ = np.zeros((4, 4), bool)
    grid = OccupancyGrid(occ)
    occ[0, 0] = True  # still writable, and the grid kept its own copy
    assert not grid.occupied[0, 0]
    with pytest.raises(QueryError, match="corner"):
        grid.check_point((0.0, 0.0), "start")
    grid.check_point((0.0, 2.0), "start")  # on the map border beside a free cell: touching only


@pytest.mark.parametrize("border", [False, True])
def test_min_clearance_is_the_smallest_segment_clearance(rng, border):
    for _trial in range(10):
        occ = random_occupancy(rng, 30, 25, 0.05)
        grid = OccupancyGrid(occ, resolution=0.2, origin=(-1.0, 3.0))
        checker = GridSegmentChecker(grid)
        pts = grid.grid_units_to_world(rng.random((int(rng.integers(1, 12)), 2)) * (25, 30))
        expected = float(np.min(checker.clearance(pts, border=border)))
        assert checker.min_clearance(pts, border=border) == pytest.approx(expected, abs=1e-12)
        cap = 0.5 * expected
        assert checker.min_clearance(pts, max_dist=cap, border=border) == pytest.approx(
            min(expected, cap), abs=1e-12
        )


# -- threads ------------------------------------------------------------------------------


def _threaded_answers(fn, queries, threads=4, rounds=4, timeout=120.0):
    """Run ``fn(query)`` for every query, ``rounds`` times, in each of ``threads`` threads at once."""
    import threading

    barrier = threading.Barrier(threads)
    out: dict[int, list] = {}
    errors: list[BaseException] = []

    def work(k):
        try:
            barrier.wait()
            answers = []
            for r in range(rounds):
                order = queries if (k + r) % 2 == 0 else queries[::-1]  # overlap different queries
                got = {q: fn(q) for q in order}
                answers.append([got[q] for q in queries])
            out[k] = answers
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    pool = [threading.Thread(target=work, args=(k,), daemon=True) for k in range(threads)]
    for t in pool:
        t.start()
    for t in pool:
        t.join(timeout)
    assert not any(t.is_alive() for t in pool), "a thread hung (shared search workspace)"
    assert not errors, errors
    return out


@pytest.mark.parametrize("algorithm", ["astar", "jps"])
def test_threads_sharing_one_grid_get_the_serial_answers(algorithm):
    # the compiled search releases the GIL; a workspace shared by threads made them hang,
    # return inf or raise bad_alloc (issue 11, item 1)
    grid = OccupancyGrid.from_movingai(movingai("Paris_1_256.map"))
    problems = read_scenarios(movingai("Paris_1_256.map.scen"))[-40::5]
    queries = tuple((s.start, s.goal) for s in problems)

    def cost(q):
        return astar(grid, q[0], q[1], cells=True, algorithm=algorithm).cost

    serial = [cost(q) for q in queries]
    assert all(math.isfinite(c) for c in serial)
    for answers in _threaded_answers(cost, queries).values():
        for got in answers:
            assert got == serial


def test_threads_sharing_one_grid_plan_the_serial_paths():
    from ompl_improved_astar.pipeline import plan

    grid = OccupancyGrid.from_movingai(movingai("Paris_1_256.map"))
    problems = read_scenarios(movingai("Paris_1_256.map.scen"))[-24::6]
    queries = tuple((s.start, s.goal) for s in problems)

    def length(q):
        return (
            plan(grid, q[0], q[1], cells=True, smoothing=False).stages["improved"].metrics["length"]
        )

    serial = [length(q) for q in queries]
    for answers in _threaded_answers(length, queries, rounds=3).values():
        for got in answers:
            assert got == serial


@pytest.mark.parametrize("connectivity", [8.0, "8", True, None])
def test_non_integer_connectivity_is_an_input_error(connectivity):
    # 8.0 passed the `in (4, 8)` test and reached the compiled core (nanobind TypeError)
    grid = OccupancyGrid(np.zeros((4, 4), bool))
    with pytest.raises(InputError, match="connectivity"):
        astar(grid, (0.5, 0.5), (3.5, 3.5), connectivity=connectivity)


def test_huge_cells_are_query_errors():
    grid = OccupancyGrid(np.zeros((4, 4), bool))
    with pytest.raises(QueryError, match="col 9223372036854775808, row 0"):
        astar(grid, (2**63, 0), (1, 1), cells=True)


@pytest.mark.parametrize("pruning", ["paper", "taut"])
def test_threads_building_a_grids_caches_at_once_plan_the_serial_paths(pruning):
    # Every per-grid structure (search workspace and JPS bits, line of sight, TautMap,
    # navigation mesh) is first built while four threads plan on the same fresh grid at once;
    # the whole pipeline (default JPS search, pruning, B-spline, exact stage) must give the
    # answers of a serial run on another copy of the grid.
    from ompl_improved_astar.pipeline import plan

    occ = OccupancyGrid.from_movingai(movingai("Paris_1_256.map")).occupied
    problems = read_scenarios(movingai("Paris_1_256.map.scen"))[-30::6]
    queries = tuple((s.start, s.goal) for s in problems)

    def answers(grid):
        def one(q):
            r = plan(grid, q[0], q[1], cells=True, pruning=pruning, shortest=True)
            return tuple(
                (name, r.stages[name].metrics["length"], r.stages[name].points.tobytes())
                for name in ("astar", "improved", "smoothed", "shortest")
            )

        return one

    serial = [answers(OccupancyGrid(occ.copy()))(q) for q in queries]
    shared = OccupancyGrid(occ.copy())
    for got in _threaded_answers(answers(shared), queries, rounds=2).values():
        for run in got:
            assert run == serial
