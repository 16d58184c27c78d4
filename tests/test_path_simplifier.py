"""Tests of path_simplifier.py (PathSimplifier on RRT*/PRM paths) and ompl_util.py."""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from test_planners import bundled_map, exact_free, far_free_cells, setup_for

from ompl_improved_astar import GridSegmentChecker, InputError
from ompl_improved_astar.geometric.path_simplifier import PathSimplifier
from ompl_improved_astar.geometric.paths import array_to_path, path_to_array

ou.setLogLevel(ou.LOG_ERROR)
ou.RNG.setSeed(20240521)  # fixed seed for the sampling planners (first use in this process)

SOLVE_TIME = 0.25


def polyline_length(pts) -> float:
    p = np.asarray(pts)[:, :2]
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))


@pytest.fixture(scope="module")
def world():
    grid = bundled_map()
    start, goal = far_free_cells(grid)
    return grid, start, goal


def sampled_paths(world, planner_cls, runs):
    """(ss, path) pairs: a fresh SimpleSetup per run, so each path lives on with its setup."""
    grid, start, goal = world
    out = []
    for _ in range(runs):
        ss = setup_for(grid, start, goal)
        ss.setPlanner(planner_cls(ss.getSpaceInformation()))
        status = ss.solve(SOLVE_TIME)
        if ss.haveExactSolutionPath():
            out.append((ss, ss.getSolutionPath()))
        else:  # pragma: no cover - a 0.25 s budget is ample on these maps
            raise AssertionError(f"{planner_cls.__name__} found no path: {status}")
    return out


@pytest.fixture(scope="module")
def rrt_paths(world):
    return sampled_paths(world, og.RRTstar, 5)


@pytest.fixture(scope="module")
def prm_paths(world):
    return sampled_paths(world, og.PRM, 2)


# -- with the space information's own motion validator -----------------------------------------


@pytest.mark.parametrize("which", ["rrt", "prm"])
def test_simplify_with_si_never_longer_always_valid(world, rrt_paths, prm_paths, which):
    for ss, path in rrt_paths if which == "rrt" else prm_paths:
        before = path.length()
        start = path_to_array(path)[0]
        goal = path_to_array(path)[-1]
        ps = PathSimplifier(ss.getSpaceInformation())
        assert ps.simplify(path) is True
        after = ss.getSolutionPath()  # the problem definition's path was changed in place
        assert after.length() <= before + 1e-9
        assert after.check()
        a = path_to_array(after)
        assert np.allclose(a[0], start) and np.allclose(a[-1], goal)


# -- with the exact grid checker: output exactly collision-free -----------------------------------


def test_simplify_with_exact_checker_is_exactly_valid(world, rrt_paths, prm_paths):
    grid = world[0]
    for ss, path in rrt_paths + prm_paths:
        pts0 = path_to_array(path)
        input_exact = exact_free(grid, pts0)
        ps = PathSimplifier(ss.getSpaceInformation(), grid)
        assert ps.simplify(path) is True
        pts = path_to_array(path)
        assert exact_free(grid, pts), "simplified path collides (exact reference)"
        assert path.check()
        if input_exact:
            assert polyline_length(pts) <= polyline_length(pts0) + 1e-9


def test_ours_after_ompl_simplifier_is_exactly_valid(world, rrt_paths):
    """OMPL's simplifier keeps whatever its discrete validator allows; ours is exact."""
    grid = world[0]
    for ss, path in rrt_paths:
        copy = og.PathGeometric(path)
        og.PathSimplifier(ss.getSpaceInformation()).simplifyMax(copy)
        assert copy.check()  # valid for OMPL's DiscreteMotionValidator...
        PathSimplifier(ss.getSpaceInformation(), GridSegmentChecker(grid)).simplify(copy)
        assert exact_free(grid, path_to_array(copy))  # ...and exactly valid after ours


# -- each operation ----------------------------------------------------------------------


def test_bisect_counts_and_flags(world, rrt_paths):
    ss, path = rrt_paths[0]
    p = og.PathGeometric(path)
    n = p.getStateCount()
    ps = PathSimplifier(ss.getSpaceInformation())
    assert ps.bisect(p, k=1) is False
    assert p.getStateCount() == n
    assert ps.bisect(p, k=3) is True
    assert p.getStateCount() == (n - 1) * 3 + 1
    assert p.length() == pytest.approx(path.length())
    with pytest.raises(InputError, match="bisection factor"):
        ps.bisect(p, k=0)


def test_prune_two_way_then_nothing_left_to_prune(world, rrt_paths):
    ss, path = rrt_paths[1]
    p = og.PathGeometric(path)
    ps = PathSimplifier(ss.getSpaceInformation(), world[0])
    ps.pruneTwoWay(p)
    n = p.getStateCount()
    assert ps.prune(p) is False  # every vertex left is needed
    assert p.getStateCount() == n
    with pytest.raises(InputError, match="mode"):
        ps.pruneTwoWay(p, mode="sideways")


def test_over_permissive_checker_is_anded_with_si(world, rrt_paths):
    """A checker that calls everything free would prune through walls; si still vetoes."""
    ss, path = rrt_paths[2]
    si = ss.getSpaceInformation()
    p = og.PathGeometric(path)
    before = path_to_array(p)

    def everything_free(a, b):
        return True

    ps = PathSimplifier(si, everything_free)
    ps.pruneTwoWay(p)
    ps.smoothBSpline(p)
    assert p.check()
    # and if nothing valid was found the path is exactly the old one
    if ps.stats["kept"] == 0:
        assert np.array_equal(path_to_array(p), before)


def test_rejecting_checker_leaves_path_unchanged(world, rrt_paths):
    ss, path = rrt_paths[3]
    p = og.PathGeometric(path)
    before = path_to_array(p)
    ps = PathSimplifier(ss.getSpaceInformation(), lambda a, b: False)
    assert ps.pruneTwoWay(p) is False
    assert ps.smoothBSpline(p, spacing=2.0) is False
    assert np.array_equal(path_to_array(p), before)
    assert (
        ps.simplify(p, spacing=2.0) is False
    )  # the input fails the (absurd) checker: reported invalid
    assert np.array_equal(path_to_array(p), before)


def test_repair_fixes_corner_clipping_segments(world):
    """A two-state path straight through obstacles is replaced by a valid grid path."""
    grid, start, goal = world
    ss = setup_for(grid, start, goal)
    si = ss.getSpaceInformation()
    p = array_to_path(si, np.array([start, goal]))
    assert not exact_free(grid, path_to_array(p))
    ps = PathSimplifier(si, grid)
    assert ps.repair(p) is True
    assert exact_free(grid, path_to_array(p))
    assert p.check()


def test_se2_simplify_keeps_end_yaws(world):
    grid, start, goal = world
    ss = setup_for(grid, start, goal, se2=True, start_yaw=0.5, goal_yaw=2.0)
    # RRTConnect stops at its first exact path; a time-limited RRT* on a loaded machine can end
    # with an approximate one, whose last state is not the goal (nor its yaw)
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    ss.solve(10.0)
    assert ss.haveExactSolutionPath()
    path = ss.getSolutionPath()
    assert path_to_array(path)[-1, 2] == pytest.approx(2.0)  # the premise: the input ends at the goal's yaw
    ps = PathSimplifier(ss.getSpaceInformation(), grid)
    assert ps.simplify(path)
    a = path_to_array(path)
    assert a.shape[1] == 3
    assert a[0, 2] == pytest.approx(0.5) and a[-1, 2] == pytest.approx(2.0)
    assert exact_free(grid, a)
    assert path.check()


# -- ompl_util ----------------------------------------------------------------------


@pytest.mark.parametrize("se2", [False, True])
def test_array_path_round_trip(se2):
    space = ob.SE2StateSpace() if se2 else ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    b.setLow(0.0)
    b.setHigh(10.0)
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    pts = np.array([[1.0, 1.0, 0.3], [2.0, 5.0, -1.0], [7.5, 2.25, 3.0]])
    given = pts if se2 else pts[:, :2]
    path = array_to_path(si, given)
    assert path.getStateCount() == 3
    assert np.allclose(path_to_array(path), given)
    if se2:
        auto = path_to_array(array_to_path(si, pts[:, :2], start_yaw=0.3, goal_yaw=3.0))
        assert auto[0, 2] == pytest.approx(0.3) and auto[-1, 2] == pytest.approx(3.0)
        d = pts[2, :2] - pts[1, :2]
        assert auto[1, 2] == pytest.approx(np.arctan2(d[1], d[0]))
    with pytest.raises(InputError, match="points"):
        array_to_path(si, np.zeros((3, 4)))


def test_fcl_world_checker_with_grid_repairs_for_a_disc_robot(world):
    from ompl_improved_astar.fcl import FclWorld

    grid, start, goal = world
    ss = setup_for(grid, start, goal)
    si = ss.getSpaceInformation()
    fcl_world = FclWorld.from_grid(grid)
    p = array_to_path(si, np.array([start, goal]))  # straight through the obstacles
    ps = PathSimplifier(si, fcl_world, radius=0.3, grid=grid)
    assert ps.simplify(p) is True
    pts = path_to_array(p)
    # independent of FCL: the exact grid clearance of every segment
    assert GridSegmentChecker(grid).clearance(pts, border=True).min() >= 0.3 - 1e-9
    assert np.allclose(pts[0], start) and np.allclose(pts[-1], goal)


def test_se2_simplified_path_heading_west_stays_in_so2_bounds():
    """New states face along the path; facing west must be -pi (OMPL rejects +pi)."""
    space = ob.SE2StateSpace()
    b = ob.RealVectorBounds(2)
    b.setLow(0.0)
    b.setHigh(10.0)
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: True)
    si.setup()
    path = array_to_path(si, np.array([[9.0, 1.0, 0.0], [1.0, 1.0, 0.0]]))  # due west
    ps = PathSimplifier(si)
    assert ps.bisect(path, 4)  # was rejected: the new middle states had yaw +pi
    assert path.getStateCount() == 5
    assert all(si.satisfiesBounds(path.getState(i)) for i in range(path.getStateCount()))
    a = path_to_array(path)
    assert np.all(a[1:-1, 2] == -np.pi) and a[0, 2] == 0.0 and a[-1, 2] == 0.0
    assert ps.simplify(path) and path.check()
    assert polyline_length(path_to_array(path)) == pytest.approx(8.0)


def test_wrap_yaw_is_ompls_so2_range():
    from ompl_improved_astar.base.spaces import wrap_yaw

    space = ob.SE2StateSpace()
    b = ob.RealVectorBounds(2)
    b.setLow(0.0)
    b.setHigh(1.0)
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    s = si.allocState()
    s.setXY(0.5, 0.5)
    for yaw in (np.pi, -np.pi, 3 * np.pi, -3 * np.pi, 0.0, 1.0, -2.0, 7.0, np.nextafter(np.pi, 0)):
        w = wrap_yaw(yaw)
        s.setYaw(w)
        assert si.satisfiesBounds(s), (yaw, w)
        assert np.isclose(np.cos(w), np.cos(yaw)) and np.isclose(np.sin(w), np.sin(yaw))
    for yaw in (-np.pi, 0.0, 1.0, -2.0, np.nextafter(np.pi, 0)):
        assert wrap_yaw(yaw) == yaw  # in range: unchanged, bit for bit


def test_grid_checker_with_radius_keeps_off_the_inflated_cells():
    """`radius` used to be ignored for an OccupancyGrid checker: paths hugged the obstacle."""
    from reference import reference_segment_free

    from ompl_improved_astar import OccupancyGrid

    occ = np.zeros((10, 10), dtype=bool)
    occ[5, 5] = True  # one obstacle cell, [5, 6] x [5, 6]
    grid = OccupancyGrid(occ)
    chk = GridSegmentChecker(grid)
    ss = setup_for(grid, (0.5, 4.5), (9.5, 4.5))
    si = ss.getSpaceInformation()
    detour = np.array([[0.5, 4.5], [0.5, 2.5], [9.5, 2.5], [9.5, 4.5]])  # 13 m, clear of it
    plain = array_to_path(si, detour)
    assert PathSimplifier(si, grid).simplify(plain)
    assert polyline_length(path_to_array(plain)) == pytest.approx(9.0)  # straight, 0.5 m off
    assert all(chk(p, q) for p, q in zip(detour[:-1], detour[1:], strict=True))

    padded = array_to_path(si, detour)
    assert PathSimplifier(si, grid, radius=0.6).simplify(padded)
    pts = path_to_array(padded)
    inflated = grid.inflate(0.6)
    assert inflated.cell_is_occupied((5, 4))  # the premise: the straight line is now blocked
    u = inflated.world_to_grid_units(pts)
    assert all(
        reference_segment_free(inflated.occupied, a, b) for a, b in zip(u[:-1], u[1:], strict=True)
    )
    assert 9.0 < polyline_length(pts) <= 13.0
    with pytest.raises(InputError, match="radius"):
        PathSimplifier(si, grid, radius=-0.1)


# -- issue 11: hardening --------------------------------------------------------------------


def _wall_si(setup: bool):
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: not (4 < s[0] < 6 and s[1] < 8))
    if setup:
        si.setup()
    return si


def _densely_free(pts, step=1e-3, wall_top=8.0) -> bool:
    """Every point along the polyline, every `step` metres, is outside the wall (below `wall_top`)."""
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(2, int(np.ceil(np.hypot(*(b - a)) / step)) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        q = a + t * (b - a)
        if np.any((q[:, 0] > 4) & (q[:, 0] < 6) & (q[:, 1] < wall_top)):
            return False
    return True


def test_simplifier_sets_up_an_unset_space_information():
    """Issue 11.3: before si.setup() OMPL's motion check accepts everything: a wall was cut."""
    si = _wall_si(setup=False)
    path = array_to_path(si, [[1, 1], [1, 9], [9, 9], [9, 1]])
    assert PathSimplifier(si).simplify(path) is True
    assert si.isSetup()
    assert path.check()
    assert path.length() > 14.0  # still round the wall, not through it
    # as valid as si is: OMPL's discrete motion check samples every 0.01 x extent, so a
    # corner may be clipped by less than that step, but the wall is never crossed
    step = si.getStateValidityCheckingResolution() * si.getMaximumExtent()
    pts = path_to_array(path)
    assert _densely_free(pts, wall_top=8.0 - step)



def perfect_maze(n: int = 8, cell: int = 40, wall: int = 10, seed: int = 3) -> np.ndarray:
    """A perfect maze image (True = free), like OMPL's maze demo: n x n rooms of `cell` px."""
    rng = np.random.default_rng(seed)
    free = np.zeros((n * cell, n * cell), dtype=bool)
    for i in range(n):
        for j in range(n):
            free[i * cell + wall : (i + 1) * cell, j * cell + wall : (j + 1) * cell] = True
    seen = np.zeros((n, n), dtype=bool)
    seen[0, 0] = True
    stack = [(0, 0)]
    while stack:
        i, j = stack[-1]
        nb = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
              if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di, j + dj]]  # fmt: skip
        if not nb:
            stack.pop()
            continue
        a, b = nb[rng.integers(len(nb))]
        if a != i:  # knock the wall between the rooms down
            r = max(i, a) * cell
            free[r : r + wall, j * cell + wall : (j + 1) * cell] = True
        else:
            c = max(j, b) * cell
            free[i * cell + wall : (i + 1) * cell, c : c + wall] = True
        seen[a, b] = True
        stack.append((a, b))
    return free


def _pixel_setup(free: np.ndarray):
    """A SimpleSetup whose only collision checking is the user's pixel lookup (OMPL's maze demo)."""
    h, w = free.shape
    space = ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    b.low, b.high = [0.0, 0.0], [float(w), float(h)]
    space.setBounds(b)
    ss = og.SimpleSetup(space)

    def valid(s):
        x, y = int(s[0]), int(s[1])
        return 0 <= x < w and 0 <= y < h and bool(free[y, x])

    ss.setStateValidityChecker(valid)
    s, g = space.allocState(), space.allocState()
    s[0], s[1] = 25.0, 25.0
    g[0], g[1] = w - 15.0, h - 15.0
    ss.setStartAndGoalStates(s, g)
    return ss


@pytest.fixture(scope="module")
def maze_rrt_paths():
    ss = _pixel_setup(perfect_maze())
    paths = []
    for _ in range(10):
        ss.clear()
        ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
        if ss.solve(3.0) and ss.haveExactSolutionPath():
            paths.append(og.PathGeometric(ss.getSolutionPath()))
    if len(paths) < 5:
        pytest.skip("RRTConnect found too few maze paths on this machine")
    return ss, paths


def test_si_only_simplifier_beats_simplifymax_on_maze_rrt_paths(maze_rrt_paths):
    """
    Issue 11.13: with only the user's validity checker, at least as short as OMPL's
    simplifyMax (it was left unchanged, or 15 % longer), never invalid, time within a
    small factor (benchmarks/planners.py measures it; the bound here is generous).
    """
    import time

    ss, paths = maze_rrt_paths
    si = ss.getSpaceInformation()
    ours, theirs, t_ours, t_theirs = [], [], 0.0, 0.0
    for raw in paths:
        a = og.PathGeometric(raw)
        t0 = time.perf_counter()
        og.PathSimplifier(si).simplifyMax(a)
        t_theirs += time.perf_counter() - t0
        b = og.PathGeometric(raw)
        t0 = time.perf_counter()
        assert PathSimplifier(si).simplify(b) is True
        t_ours += time.perf_counter() - t0
        assert b.check()
        assert b.length() <= raw.length() + 1e-9
        if a.check():  # OMPL 2.0.1's simplifyMax can return an invalid path: not a fair target
            ours.append(b.length())
            theirs.append(a.length())
    assert ours
    assert np.median(ours) <= np.median(theirs) + 1e-9, (ours, theirs)
    assert t_ours <= 10.0 * t_theirs + 0.5, (t_ours, t_theirs)


def test_simplifier_messages_name_the_users_states(maze_rrt_paths, caplog):
    """
    Issue 11.13: no warning about indices into internal (bisected) point lists; an invalid
    input is reported with the index of the user's failing state / motion.
    """
    import logging

    ss, paths = maze_rrt_paths
    si = ss.getSpaceInformation()
    with caplog.at_level(logging.INFO, logger="ompl_improved_astar"):
        for raw in paths:
            PathSimplifier(si).simplify(og.PathGeometric(raw))
    internal = [r.getMessage() for r in caplog.records
                if r.levelno >= logging.WARNING and "leaves point" in r.getMessage()]  # fmt: skip
    assert not internal, internal
    caplog.clear()
    pts = path_to_array(paths[0])
    pts[2] = (5.0, 5.0)  # inside the outer wall: state 2 is invalid
    bad = array_to_path(si, pts)
    with caplog.at_level(logging.WARNING, logger="ompl_improved_astar"):
        PathSimplifier(si).simplify(bad)
    assert any("state 2 of the input path" in r.getMessage() for r in caplog.records)


def test_taut_mode_pulls_an_rrt_path_tight_on_the_grid(world, rrt_paths):
    """Issue 13: PathSimplifier's pruning="taut" pulls the (repaired) path taut on the grid."""
    grid = world[0]
    for ss, path in rrt_paths[:3]:
        si = ss.getSpaceInformation()
        base = og.PathGeometric(path)
        PathSimplifier(si, grid).repair(base)  # RRT* clips corners under the exact check
        paper, taut = og.PathGeometric(base), og.PathGeometric(base)
        PathSimplifier(si, grid).pruneTwoWay(paper, mode="paper")
        assert PathSimplifier(si, grid).pruneTwoWay(taut, mode="taut") in (True, False)
        assert taut.check() and exact_free(grid, path_to_array(taut))
        assert taut.length() <= paper.length() + 1e-9
        full = og.PathGeometric(base)
        assert PathSimplifier(si, grid).simplify(full, mode="taut") is True
        assert exact_free(grid, path_to_array(full))
