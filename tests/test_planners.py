"""Tests of planners.py: ImprovedAStar / AStar as OMPL planners (SimpleSetup, Benchmark)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot
from ompl import util as ou
from reference import reference_segment_free, reference_world

from ompl_improved_astar import GridSegmentChecker, InputError, OccupancyGrid
from ompl_improved_astar.geometric.paths import headings, path_to_array
from ompl_improved_astar.geometric.planners import AnyAngleShortest, AStar, ImprovedAStar
from ompl_improved_astar.geometric.planners import budget as budget_mod

ou.setLogLevel(ou.LOG_ERROR)

ROOT = Path(__file__).resolve().parents[1]
ARENA = ROOT.parent / "shared" / "data" / "movingai" / "arena.map"
PAPER40 = ROOT / "maps" / "paper40.map"
PS = ob.PlannerStatus


def bundled_map() -> OccupancyGrid:
    """The bundled 40x40 map when present, else the shared Moving AI arena."""
    return OccupancyGrid.from_movingai(PAPER40 if PAPER40.exists() else ARENA)


def far_free_cells(grid: OccupancyGrid):
    """A free cell near the lower-left and one near the upper-right corner (both reachable)."""
    from ompl_improved_astar import astar

    free = np.argwhere(~grid.occupied)  # (row, col)
    a = free[np.argmin(free.sum(axis=1))]
    order = np.argsort(-(free.sum(axis=1)))
    for cand in free[order]:
        r = astar(grid, (a[1], a[0]), (cand[1], cand[0]), cells=True)
        if r.found:
            return grid.cell_to_world((a[1], a[0])), grid.cell_to_world((cand[1], cand[0]))
    raise AssertionError("map has no two connected free cells")


def setup_for(grid: OccupancyGrid, start, goal, se2=False, start_yaw=0.0, goal_yaw=0.0):
    space = ob.SE2StateSpace() if se2 else ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    b.low = [float(v) for v in grid.bounds[0]]
    b.high = [float(v) for v in grid.bounds[1]]
    space.setBounds(b)
    ss = og.SimpleSetup(space)
    chk = GridSegmentChecker(grid)
    if se2:
        ss.setStateValidityChecker(lambda s: chk.point_free((s.getX(), s.getY())))
    else:
        ss.setStateValidityChecker(lambda s: chk.point_free((s[0], s[1])))
    s, g = space.allocState(), space.allocState()
    if se2:
        s.setXY(*map(float, start))
        s.setYaw(start_yaw)
        g.setXY(*map(float, goal))
        g.setYaw(goal_yaw)
    else:
        s[0], s[1] = map(float, start)
        g[0], g[1] = map(float, goal)
    ss.setStartAndGoalStates(s, g)
    return ss


#: the project's snap tolerance: coordinates within 1e-9 cells of a grid line count as on it
#: (search.GridSegmentChecker); a B-spline forced through an obstacle corner grazes it by ~1e-15
SNAP_CELLS = 1e-9


def exact_free(grid: OccupancyGrid, pts) -> bool:
    """
    Independent (shapely, tests/reference.py) check of every segment of a world polyline,
    with the project's 1e-9-cell snap tolerance: a segment the reference rejects is still
    free if it overlaps the obstacles by at most 1e-9 cells and passes no pinch corner.
    """
    from shapely.geometry import LineString, Point

    world = reference_world(grid.occupied)
    u = grid.world_to_grid_units(np.asarray(pts)[:, :2])
    inner = None
    for a, b in zip(u[:-1], u[1:], strict=True):
        if reference_segment_free(grid.occupied, a, b):
            continue
        # rejected: accept only a graze within the snap tolerance, never a pinch corner
        inner = world.union.buffer(-SNAP_CELLS) if inner is None else inner
        line = LineString([a, b]) if not np.array_equal(a, b) else Point(a)
        if line.intersects(inner) or any(
            line.distance(Point(c)) <= SNAP_CELLS for c in world.pinch
        ):
            return False
    return True


@pytest.fixture(scope="module")
def arena():
    grid = bundled_map()
    start, goal = far_free_cells(grid)
    return grid, start, goal


# -- solving in SimpleSetup --------------------------------------------------------------------


@pytest.mark.parametrize("explicit_grid", [True, False], ids=["grid", "rasterised"])
def test_simplesetup_solves_valid_and_shorter_than_astar(arena, explicit_grid):
    grid, start, goal = arena
    lengths = {}
    for cls in (AStar, ImprovedAStar):
        ss = setup_for(grid, start, goal)
        si = ss.getSpaceInformation()
        planner = cls(si, grid=grid) if explicit_grid else cls(si)
        ss.setPlanner(planner)
        status = ss.solve(10.0)
        assert status.getStatus() == PS.EXACT_SOLUTION, f"{cls.__name__}: {status}"
        path = ss.getSolutionPath()
        assert path.check(), f"{cls.__name__} path fails PathGeometric.check()"
        pts = path_to_array(path)
        assert np.allclose(pts[0], start) and np.allclose(pts[-1], goal)
        if explicit_grid:
            assert exact_free(grid, pts), f"{cls.__name__} path collides (exact reference check)"
        lengths[cls.__name__] = path.length()
        assert planner.last_run_metrics["status"] == "EXACT_SOLUTION"
        assert planner.last_run_metrics["final_length"] == pytest.approx(path.length())
    assert lengths["ImprovedAStar"] < lengths["AStar"]


def test_improved_stages_never_longer(arena):
    grid, start, goal = arena
    ss = setup_for(grid, start, goal)
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    ss.setPlanner(planner)
    assert ss.solve(10.0)
    m = planner.last_run_metrics
    assert m["pruned_length"] <= m["astar_length"] + 1e-9
    assert m["final_inflection_points"] <= m["astar_inflection_points"]
    for stage, pts in planner.last_stages.items():
        assert exact_free(grid, pts), f"stage {stage} collides"


def test_stage_metrics_are_the_metrics_of_the_stages(arena):
    """The reported stage figures are exactly metrics.path_length / inflection_points of last_stages."""
    from ompl_improved_astar import metrics

    grid, start, goal = arena
    ss = setup_for(grid, start, goal)
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    ss.setPlanner(planner)
    assert ss.solve(10.0)
    m, st = planner.last_run_metrics, planner.last_stages
    assert m["final_stage"] == "smoothed"
    assert m["pruned_length"] == metrics.path_length(st["improved"])
    assert m["pruned_inflection_points"] == metrics.inflection_points(st["improved"])
    assert m["smoothed_length"] == metrics.path_length(st["smoothed"])
    assert m["smoothed_inflection_points"] == metrics.inflection_points(st["smoothed"], curve=True)
    assert m["final_length"] == m["smoothed_length"]
    assert m["final_inflection_points"] == m["smoothed_inflection_points"]
    assert m["astar_length"] == metrics.path_length(st["astar"])

def test_se2_headings_follow_path_and_keep_start_goal_yaw(arena):
    grid, start, goal = arena
    ss = setup_for(grid, start, goal, se2=True, start_yaw=1.0, goal_yaw=-2.0)
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    planner.setSmoothing(False)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == PS.EXACT_SOLUTION
    path = ss.getSolutionPath()
    assert path.check()
    a = path_to_array(path)
    assert a.shape[1] == 3
    assert a[0, 2] == pytest.approx(1.0) and a[-1, 2] == pytest.approx(-2.0)
    d = np.diff(a[:, :2], axis=0)
    want = np.arctan2(d[:, 1], d[:, 0])
    got = a[1:-1, 2]
    assert np.allclose(np.angle(np.exp(1j * (got - want[1:]))), 0.0, atol=1e-9)
    assert exact_free(grid, a)


def test_repeated_solve_after_clear(arena):
    grid, start, goal = arena
    ss = setup_for(grid, start, goal)
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    ss.setPlanner(planner)
    first = ss.solve(5.0)
    len1 = ss.getSolutionPath().length()
    ss.clear()
    second = ss.solve(5.0)
    assert first.getStatus() == second.getStatus() == PS.EXACT_SOLUTION
    assert ss.getSolutionPath().length() == pytest.approx(len1)


def _counting_room_setup():
    """A 10 m room with a wall, a validity checker that counts its calls, and a query."""
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    calls = {"n": 0}

    def valid(s):
        calls["n"] += 1
        return not (4.0 < s[0] < 6.0 and s[1] < 8.0)

    ss.setStateValidityChecker(valid)
    s, g = space.allocState(), space.allocState()
    s[0], s[1], g[0], g[1] = 1.0, 1.0, 9.0, 1.0
    ss.setStartAndGoalStates(s, g)
    return ss, space, calls


@pytest.mark.parametrize("cls", [ImprovedAStar, AStar, AnyAngleShortest])
def test_clear_drops_the_raster_and_clear_query_keeps_it(cls):
    """OMPL's contract: clear() drops all data structures, clearQuery() only the query."""
    ss, space, calls = _counting_room_setup()
    planner = cls(ss.getSpaceInformation())
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    raster = planner.getGrid()
    assert raster is not None and planner.last_stages
    cells = raster.rows * raster.cols

    # clearQuery: the raster is kept; a new query is solved without sampling it again
    planner.clearQuery()
    assert planner.getGrid() is raster and planner.last_stages == {}
    ss.getProblemDefinition().clearSolutionPaths()
    s, g = space.allocState(), space.allocState()
    s[0], s[1], g[0], g[1] = 1.0, 9.0, 9.0, 9.0  # above the wall: straight across
    ss.setStartAndGoalStates(s, g)
    calls["n"] = 0
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    assert calls["n"] < cells  # validation only, no raster
    assert planner.getGrid() is raster
    assert planner.last_run_metrics["final_length"] == pytest.approx(8.0, abs=0.05)

    # clear: the raster and the stages are gone; the next solve rasterises again
    ss.clear()
    assert planner.getGrid() is None and planner.last_stages == {}
    calls["n"] = 0
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    assert calls["n"] >= cells
    assert planner.getGrid() is not raster and planner.getGrid().shape == raster.shape


def test_clear_keeps_the_given_grid_and_drops_its_inflation():
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    planner.setRobotRadius(0.2)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    inflated = planner.getGrid()
    assert inflated is not grid
    planner.clearQuery()
    assert planner.getGrid() is inflated
    planner.clear()
    assert planner.getGrid() is None
    assert planner.getRobotRadius() == 0.2  # parameters are configuration
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    assert planner.getGrid() is not inflated
    assert np.array_equal(planner.getGrid().occupied, inflated.occupied)


@pytest.mark.parametrize("cls", [ImprovedAStar, AStar, AnyAngleShortest])
def test_raising_validity_checker_does_not_make_simplesetup_solve_raise(cls):
    """Issue 11.4: ss.solve() calls setup(), which rasterises the user's checker; it raised."""
    ss, space, calls = _counting_room_setup()

    def broken(state):
        raise RuntimeError("user checker broke")

    ss.setStateValidityChecker(broken)
    planner = cls(ss.getSpaceInformation())
    ss.setPlanner(planner)
    status = ss.solve(1.0)  # must not raise
    assert status.getStatus() == PS.CRASH
    assert planner.last_run_metrics["status"] == "CRASH"
    assert not ss.haveExactSolutionPath()


@pytest.mark.parametrize("explicit_grid", [True, False], ids=["grid", "rasterised"])
def test_any_angle_shortest_is_the_exact_optimum_and_never_longer(arena, explicit_grid):
    """Issue 13: AnyAngleShortest wraps shortest.shortest_path as an OMPL planner."""
    from ompl_improved_astar.shortest import shortest_path

    grid, start, goal = arena
    ss = setup_for(grid, start, goal)
    si = ss.getSpaceInformation()
    planner = AnyAngleShortest(si, grid=grid) if explicit_grid else AnyAngleShortest(si)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == PS.EXACT_SOLUTION
    path = ss.getSolutionPath()
    assert path.check()
    m = planner.last_run_metrics
    assert m["final_stage"] == "shortest"
    assert exact_free(grid, path_to_array(path))
    if explicit_grid:
        assert path.length() == pytest.approx(shortest_path(grid, start, goal).length, abs=1e-6)
    ss2 = setup_for(grid, start, goal)
    ss2.setPlanner(ImprovedAStar(ss2.getSpaceInformation(), grid=grid))
    assert ss2.solve(10.0)
    assert path.length() <= ss2.getSolutionPath().length() + 1e-6
    planner.clear()
    assert planner.solve(0).getStatus() == PS.TIMEOUT


MOVINGAI = ROOT.parent / "shared" / "data" / "movingai"


def _longest_movingai_query(name: str):
    grid = OccupancyGrid.from_movingai(MOVINGAI / f"{name}.map")
    last = (MOVINGAI / f"{name}.map.scen").read_text().splitlines()[-1].split("\t")
    sx, sy, gx, gy = map(int, last[4:8])
    return grid, grid.cell_to_world((sx, sy)), grid.cell_to_world((gx, gy))


def test_time_budget_is_kept_inside_the_stages(monkeypatch):
    """
    Issue 10.4: ptc is checked inside the B-spline stage. 64room_005's longest query with the
    swept-disc FCL checks (every chord check asks FCL through the budget checker); a termination
    condition that fires once the B-spline stage has started stops the planner inside that stage
    (the old code ran the stage to its end), and it returns the best valid stage reached (an exact
    solution). Deterministic: the condition fires on an event, not on a clock.
    """
    import threading

    from ompl_improved_astar import pipeline as pipeline_mod
    from ompl_improved_astar.fcl import FclWorld

    grid, start, goal = _longest_movingai_query("64room_005")
    ss = setup_for(grid, start, goal)
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid, world=FclWorld.from_grid(grid))
    planner.setRobotRadius(0.3)
    ss.setPlanner(planner)
    status = ss.solve(60.0)  # the whole chain runs when nothing stops it
    assert status.getStatus() == PS.EXACT_SOLUTION
    assert planner.last_run_metrics["final_stage"] == "smoothed"

    started, finished = threading.Event(), threading.Event()
    real_smooth = pipeline_mod.smooth

    def smooth(*args, **kwargs):
        started.set()
        try:
            return real_smooth(*args, **kwargs)
        finally:
            finished.set()

    monkeypatch.setattr(pipeline_mod, "smooth", smooth)
    ss.clear()
    ss.getProblemDefinition().clearSolutionPaths()
    status = ss.solve(ob.PlannerTerminationCondition(started.is_set))
    assert started.is_set()
    assert status.getStatus() == PS.EXACT_SOLUTION
    assert planner.last_stopped_stage == "smoothed"
    assert planner.last_run_metrics["final_stage"] == "improved"
    assert ss.getSolutionPath().check()


def _pixel_maze512(calls: list[int]):
    """maze512-1-0's longest query with only a pixel lookup as si's checker, rasterised at 1 px.

    The improvement stages then check every segment through si (OMPL's
    DiscreteMotionValidator over the Python lookup): the full pipeline takes ~18 s.
    """
    grid, start, goal = _longest_movingai_query("maze512-1-0")
    free = ~grid.occupied
    h, w = free.shape
    space = ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    b.low, b.high = [0.0, 0.0], [float(w), float(h)]
    space.setBounds(b)
    ss = og.SimpleSetup(space)

    def valid(s):
        calls[0] += 1
        x, y = int(s[0]), int(s[1])
        return 0 <= x < w and 0 <= y < h and bool(free[y, x])

    ss.setStateValidityChecker(valid)
    s, g = space.allocState(), space.allocState()
    (s[0], s[1]), (g[0], g[1]) = start, goal
    ss.setStartAndGoalStates(s, g)
    planner = ImprovedAStar(ss.getSpaceInformation())
    planner.setResolution(1.0)
    ss.setPlanner(planner)
    ss.setup()  # the raster, outside the solve
    return grid, ss, planner


def test_solve_point_one_second_where_the_pipeline_needs_seconds_returns_an_exact_solution():
    """
    Issue 10.4: solve(0.1) on a map where the whole pipeline needs ~18 s (a 512² maze
    whose segments are all checked through si) returns the best valid stage reached, an
    exact solution, and records the stage it stopped in. (Its wall time is measured by
    benchmarks/budget.py, not asserted here.)
    """
    calls = [0]
    grid, ss, planner = _pixel_maze512(calls)
    status = ss.solve(0.1)
    m = planner.last_run_metrics
    assert status.getStatus() == PS.EXACT_SOLUTION, m
    assert planner.last_stopped_stage == "improved", m  # the pruning alone needs seconds
    assert m["final_stage"] in ("astar", "improved")
    path = ss.getSolutionPath()
    assert path.check()
    pts = path_to_array(path)
    assert GridSegmentChecker(grid).many(pts[:-1], pts[1:]).all()


def test_a_stop_inside_a_stage_returns_a_stage_validated_before_it(monkeypatch):
    """
    Issue 10.4: when the termination condition fires inside a stage, the planner returns a
    stage it had validated before (the A* path, validated while there was time), so that
    almost no si checks follow the stop (the old code validated the A* path after it:
    thousands of validity checks past the deadline). A deterministic stop: ptc fires at its
    5000th poll (the checks through si poll it once each: inside the pruning).
    """
    # batches through si in fixed chunks of 8 (not sized by time): a deterministic bound below
    monkeypatch.setattr(budget_mod, "POLL_CHUNK_SLOW_MAX", budget_mod.POLL_CHUNK_SLOW)
    calls = [0]
    _, ss, planner = _pixel_maze512(calls)
    at_fire: list[int] = []
    polls = [0]

    def ptc():
        polls[0] += 1
        if not at_fire and polls[0] >= 5_000:
            at_fire.append(calls[0])
        return bool(at_fire)

    status = planner.solve(ptc)
    after = calls[0] - at_fire[0]
    m = planner.last_run_metrics
    assert status.getStatus() == PS.EXACT_SOLUTION, m
    stopped = planner.last_stopped_stage
    assert stopped in ("improved", "smoothed"), m
    assert m["final_stage"] == {"improved": "astar", "smoothed": "improved"}[stopped]
    # at most one chunk of segment checks (ob.DiscreteMotionValidator: <= 102 samples each)
    assert after <= budget_mod.POLL_CHUNK_SLOW * 102, after


# -- Benchmark beside RRTstar and PRM --------------------------------------------------------


def test_benchmark_beside_rrtstar_and_prm(arena, tmp_path):
    grid, start, goal = arena
    ss = setup_for(grid, start, goal)
    si = ss.getSpaceInformation()
    bench = ot.Benchmark(ss, "planners")
    for p in (ImprovedAStar(si, grid=grid), AStar(si, grid=grid), AnyAngleShortest(si, grid=grid),
              og.RRTstar(si), og.PRM(si)):
        bench.addPlanner(p)
    runs = []

    def post(planner, run):
        m = getattr(planner, "last_run_metrics", None)
        runs.append((planner.getName(), dict(m) if m else None))

    bench.setPostRunEvent(post)
    req = ot.Request()
    req.maxTime = 0.3
    req.runCount = 1
    req.displayProgress = False
    req.saveConsoleOutput = False  # else Benchmark writes <host>_<date>.console into the cwd
    bench.benchmark(req)
    log = tmp_path / "bench.log"
    bench.saveResultsToFile(str(log))
    text = log.read_text()
    for name in (
        "geometric_ImprovedAStar",
        "geometric_AStar",
        "geometric_AnyAngleShortest",
        "geometric_RRTstar",
        "geometric_PRM",
    ):
        assert name in text
    ours = dict((n, m) for n, m in runs if m is not None)
    assert ours["ImprovedAStar"]["status"] == "EXACT_SOLUTION"
    assert ours["AStar"]["status"] == "EXACT_SOLUTION"
    assert ours["ImprovedAStar"]["final_length"] < ours["AStar"]["final_length"]
    assert ours["AnyAngleShortest"]["status"] == "EXACT_SOLUTION"
    assert ours["AnyAngleShortest"]["final_stage"] == "shortest"
    assert ours["AnyAngleShortest"]["final_length"] <= ours["ImprovedAStar"]["final_length"] + 1e-9


# -- status codes ------------------------------------------------------------------------------


def _room():
    """10x10 free room with a closed 3x3 box (free inside) at cols 5..7, rows 5..7."""
    occ = np.zeros((10, 10), dtype=bool)
    occ[5:8, 5] = occ[5:8, 7] = True
    occ[5, 5:8] = occ[7, 5:8] = True
    occ[2, 1:4] = True  # a wall segment
    return OccupancyGrid(occ)


@pytest.mark.parametrize("cls", [ImprovedAStar, AStar, AnyAngleShortest])
@pytest.mark.parametrize("explicit_grid", [True, False], ids=["grid", "rasterised"])
@pytest.mark.parametrize(
    "start, goal, expected",
    [
        ((2.5, 2.5), (9.5, 9.5), PS.INVALID_START),  # start inside the wall
        ((0.5, 0.5), (10.5, 9.5), PS.INVALID_GOAL),  # goal outside the bounds
        ((0.5, 0.5), (6.5, 6.5), PS.INFEASIBLE),  # goal inside the closed box
        ((0.5, 0.5), (9.5, 9.5), PS.EXACT_SOLUTION),
    ],
)
def test_status_codes(cls, explicit_grid, start, goal, expected):
    grid = _room()
    ss = setup_for(grid, start, goal)
    si = ss.getSpaceInformation()
    ss.setPlanner(cls(si, grid=grid) if explicit_grid else cls(si))
    status = ss.solve(5.0)
    assert status.getStatus() == expected, f"{status}"
    assert ss.haveExactSolutionPath() == (expected == PS.EXACT_SOLUTION)


@pytest.mark.parametrize("cls", [ImprovedAStar, AStar, AnyAngleShortest])
@pytest.mark.parametrize("setup_first", [True, False])
def test_timeout_when_ptc_fires_immediately(cls, setup_first):
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    si = ss.getSpaceInformation()
    planner = cls(si)  # rasterised: without setup() the raster is built inside solve()
    ss.setPlanner(planner)
    if setup_first:
        ss.setup()
    status = ss.solve(ob.PlannerTerminationCondition(lambda: True))
    assert status.getStatus() == PS.TIMEOUT
    assert not ss.haveSolutionPath()


def test_timeout_mid_rasterisation():
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    planner = ImprovedAStar(ss.getSpaceInformation())
    planner.setProblemDefinition(ss.getProblemDefinition())
    calls = {"n": 0}

    def fires_after_a_few_rows():
        calls["n"] += 1
        return calls["n"] > 5

    status = planner.solve(ob.PlannerTerminationCondition(fires_after_a_few_rows))
    assert status.getStatus() == PS.TIMEOUT
    assert calls["n"] > 2  # it was polled during the raster, not only once


def test_start_in_inflated_zone_is_invalid_start():
    grid = _room()
    ss = setup_for(grid, (0.5, 2.5 - 1.0), (9.5, 9.5))  # 0.5 m below the wall row
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    planner.setRobotRadius(0.8)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == PS.INVALID_START


# -- goals ---------------------------------------------------------------------------------------


class DiscGoal(ob.GoalRegion):
    def __init__(self, si, centre, radius):
        super().__init__(si)
        self.centre = centre
        self.setThreshold(radius)

    def distanceGoal(self, state):
        return math.hypot(state[0] - self.centre[0], state[1] - self.centre[1])


@pytest.mark.parametrize("explicit_grid", [True, False], ids=["grid", "rasterised"])
def test_goal_region_tested_at_cell_centres(explicit_grid):
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    si = ss.getSpaceInformation()
    goal = DiscGoal(si, (9.0, 1.0), 1.2)
    ss.setGoal(goal)
    ss.setPlanner(ImprovedAStar(si, grid=grid) if explicit_grid else ImprovedAStar(si))
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    path = ss.getSolutionPath()
    last = path.getState(path.getStateCount() - 1)
    assert goal.isSatisfied(last)
    assert path.check()


def test_goal_states_picks_a_reachable_one():
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    si = ss.getSpaceInformation()
    goals = ob.GoalStates(si)
    for xy in ((6.5, 6.5), (9.5, 0.5)):  # the first is inside the closed box
        s = si.allocState()
        s[0], s[1] = xy
        goals.addState(s)
    ss.setGoal(goals)
    ss.setPlanner(ImprovedAStar(si, grid=grid))
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    a = path_to_array(ss.getSolutionPath())
    assert np.allclose(a[-1], (9.5, 0.5))


# -- drop-in rasterisation: a thin wall the raster misses ----------------------------------------


# 0.05 was the default before the default followed si's checking resolution (0.0141 m here,
# fine enough to see the wall: see test_default_resolution_follows_the_motion_checking_resolution)
@pytest.mark.parametrize("resolution", [0.5, 0.05], ids=["coarse", "bounds_over_200"])
def test_rasterised_path_passes_motion_validator_despite_thin_wall(resolution):
    """A wall thinner than a raster cell between cell centres; the si check must catch it."""
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)

    def valid(s):  # a 0.02 m wall at x = 5.01 from y = 0 to 9 (gap above)
        return not (5.0 < s[0] < 5.02 and s[1] < 9.0)

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.001)
    s, g = space.allocState(), space.allocState()
    s[0], s[1], g[0], g[1] = 1.0, 1.0, 9.0, 1.0
    ss.setStartAndGoalStates(s, g)
    planner = ImprovedAStar(si)
    planner.setResolution(resolution)  # 0.5: centres at x = 4.75, 5.25; 0.05: 5.025 > 5.02
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == PS.EXACT_SOLUTION
    path = ss.getSolutionPath()
    assert path.check()
    a = path_to_array(path)
    # independent: dense sampling of every segment never crosses the wall. si's motion
    # validator samples every `step` m, so a segment may clip the wall's tip by less than
    # that (OMPL's contract, not ours to tighten): no sample deeper than one step below it
    step = si.getStateValidityCheckingResolution() * si.getMaximumExtent()
    for p, q in zip(a[:-1], a[1:], strict=True):
        t = np.linspace(0.0, 1.0, 4000)[:, None]
        pts = p + t * (q - p)
        inside = (pts[:, 0] > 5.0) & (pts[:, 0] < 5.02) & (pts[:, 1] < 9.0 - step)
        assert not inside.any(), (p, q)
    assert planner.last_run_metrics["repairs"] >= 1


def test_robot_radius_with_fcl_world_keeps_clearance():
    from ompl_improved_astar.fcl import FclWorld

    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid, world=FclWorld.from_grid(grid))
    planner.setRobotRadius(0.4)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    a = path_to_array(ss.getSolutionPath())
    clearance = GridSegmentChecker(grid).clearance(a, border=False)
    assert clearance.min() >= 0.4 - 1e-6


# -- parameters ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "setter, value, name",
    [
        ("setBisectionFactor", 0, "bisection_factor"),
        ("setBisectionFactor", 2.5, "bisection_factor"),
        ("setPruning", "three_way", "pruning"),
        ("setSmoothing", "maybe", "smoothing"),
        ("setSpacing", -1.0, "spacing"),
        ("setConnectivity", 6, "connectivity"),
        ("setHeuristic", "chebyshev", "heuristic"),
        ("setResolution", -0.1, "resolution"),
        ("setRobotRadius", float("nan"), "robot_radius"),
    ],
)
def test_setters_validate_and_name_the_parameter(setter, value, name):
    ss = setup_for(_room(), (0.5, 0.5), (9.5, 9.5))
    planner = ImprovedAStar(ss.getSpaceInformation())
    with pytest.raises(InputError, match=name):
        getattr(planner, setter)(value)
    with pytest.raises(InputError, match=name):
        planner.set_params({name: value})


def test_param_registry_round_trip_and_effect():
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    params = planner.get_params()
    assert set(params) == {
        "bisection_factor",
        "pruning",
        "smoothing",
        "spacing",
        "connectivity",
        "heuristic",
        "algorithm",
        "resolution",
        "robot_radius",
    }
    assert all(isinstance(v, str) for v in params.values())
    planner.set_params(
        {"bisection_factor": "3", "pruning": "repeat", "smoothing": "0", "connectivity": "4"}
    )
    assert planner.getBisectionFactor() == 3 and planner.getPruning() == "repeat"
    assert planner.getSmoothing() is False and planner.getConnectivity() == 4
    planner2 = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    planner2.set_params(planner.get_params())
    assert planner2.get_params() == planner.get_params()
    with pytest.raises(InputError, match="unknown parameter"):
        planner.set_params({"goal_bias": "0.05"})
    ss.setPlanner(planner)
    assert ss.solve(5.0)
    assert planner.last_run_metrics["final_stage"] != "smoothed"
    assert "smoothed" not in planner.last_stages


def test_astar_has_only_grid_params():
    ss = setup_for(_room(), (0.5, 0.5), (9.5, 9.5))
    assert set(AStar(ss.getSpaceInformation()).get_params()) == {
        "connectivity",
        "heuristic",
        "algorithm",
        "resolution",
        "robot_radius",
    }


def test_planners_search_with_jps_by_default_and_astar_on_request():
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    si = ss.getSpaceInformation()
    lengths = {}
    for cls in (AStar, ImprovedAStar):
        for algo in (None, "astar"):
            planner = cls(si, grid=grid)
            if algo is not None:
                planner.setAlgorithm(algo)
            assert planner.getAlgorithm() == (algo or "jps")
            ss.setPlanner(planner)
            assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
            assert planner.last_run_metrics["algorithm"] == (algo or "jps")
            lengths[cls.__name__, algo] = planner.last_run_metrics["astar_length"]
    # the same optimal grid cost (the cells may differ among equally short paths)
    assert lengths["AStar", None] == pytest.approx(lengths["AStar", "astar"], abs=1e-9)
    four = AStar(si, grid=grid)
    four.setConnectivity(4)
    assert four.getAlgorithm() == "astar"  # jump point search is 8-connected only
    with pytest.raises(InputError, match="connectivity 8"):
        four.setAlgorithm("jps")
    jps = AStar(si, grid=grid)
    jps.setAlgorithm("jps")
    with pytest.raises(InputError, match="jps"):
        jps.setConnectivity(4)
    with pytest.raises(InputError, match="algorithm"):
        jps.setAlgorithm("dijkstra")


def test_default_resolution_from_bounds():
    ss = setup_for(_room(), (0.5, 0.5), (9.5, 9.5))  # 10 m x 10 m
    planner = ImprovedAStar(ss.getSpaceInformation())
    assert planner.getResolution() == pytest.approx(10.0 / 200)
    planner.setResolution(0.25)
    ss.setPlanner(planner)
    assert ss.solve(5.0)
    assert planner.getGrid().shape == (40, 40)


def _gap_wall_setup(checking_resolution=None):
    """A 10 m room cut by a 0.5 m wall with a 0.035 m gap at x in [5.03, 5.065]."""
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(
        lambda s: not (4.75 < s[1] < 5.25 and not (5.03 < s[0] < 5.065))
    )
    if checking_resolution is not None:
        ss.getSpaceInformation().setStateValidityCheckingResolution(checking_resolution)
    st, g = space.allocState(), space.allocState()
    st[0], st[1], g[0], g[1] = 5.0, 1.0, 5.0, 9.0
    ss.setStartAndGoalStates(st, g)
    return ss


def test_default_resolution_follows_the_motion_checking_resolution():
    """Issue 11.14: the raster resolves what si resolves, not a fixed 200 cells."""
    ss = _gap_wall_setup(checking_resolution=0.002)
    si = ss.getSpaceInformation()
    planner = ImprovedAStar(si)
    step = 0.002 * si.getMaximumExtent()  # 0.0283 m between DiscreteMotionValidator samples
    assert planner.getResolution() == pytest.approx(step)
    ss.setPlanner(planner)
    # a 0.035 m gap holds no cell centre of a 0.05 m raster, but one of a 0.028 m raster
    assert ss.solve(10.0).getStatus() == PS.EXACT_SOLUTION
    assert ss.getSolutionPath().check()
    # the default checking resolution (0.01 x 14.1 m) is coarser than bounds / 200: 0.05 m
    coarse = ImprovedAStar(_gap_wall_setup().getSpaceInformation())
    assert coarse.getResolution() == pytest.approx(10.0 / 200)


def test_wrong_world_type_rejected_at_construction():
    """A non-FclWorld `world` was ignored at radius 0 and failed only in setup() otherwise."""
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    si = ss.getSpaceInformation()
    with pytest.raises(InputError, match="`world` must be a collision.FclWorld"):
        ImprovedAStar(si, grid=grid, world=grid)
    planner = AStar(si, grid=grid)
    with pytest.raises(InputError, match="`world`"):
        planner.setGrid(grid, world=GridSegmentChecker(grid))
    with pytest.raises(InputError, match="`grid`"):
        planner.setGrid(grid.occupied)


def test_unsupported_space_rejected():
    space = ob.RealVectorStateSpace(3)
    space.setBounds(0.0, 1.0)
    si = ob.SpaceInformation(space)
    with pytest.raises(InputError, match="RealVectorStateSpace"):
        ImprovedAStar(si)


def test_headings_helper():
    yaw = headings(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    assert np.allclose(yaw, [0.0, 0.0, math.pi / 2, math.pi / 2])


@pytest.mark.parametrize(
    "start, expected", [((4.05, 5.5), PS.EXACT_SOLUTION), ((4.5, 5.5), PS.INVALID_START)]
)
def test_start_in_inflated_cell_but_clear_of_the_radius_is_usable(start, expected):
    occ = np.zeros((10, 10), dtype=bool)
    occ[5, 5] = True
    grid = OccupancyGrid(occ)
    assert grid.inflate(0.6).cell_is_occupied(
        (4, 5)
    )  # the start's cell is blocked by the inflation
    ss = setup_for(grid, start, (9.5, 9.5))
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    planner.setRobotRadius(0.6)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == expected
    if expected == PS.EXACT_SOLUTION:
        a = path_to_array(ss.getSolutionPath())
        assert np.allclose(a[0], start)
        assert exact_free(grid, a)


def test_timeout_mid_search_on_a_large_map():
    """The compiled A* is stepped in chunks and polls ptc between them."""
    rng = np.random.default_rng(3)
    occ = rng.random((600, 600)) < 0.2
    occ[:2, :2] = occ[-2:, -2:] = False
    grid = OccupancyGrid(occ)
    ss = setup_for(grid, (0.5, 0.5), (599.5, 599.5))
    planner = AStar(ss.getSpaceInformation(), grid=grid)
    planner.setProblemDefinition(ss.getProblemDefinition())
    planner.setup()
    polls = {"n": 0}

    def fires_in_the_search():
        polls["n"] += 1
        return polls["n"] > 3  # a few polls: setup checks pass, then it fires inside A*

    status = planner.solve(ob.PlannerTerminationCondition(fires_in_the_search))
    assert status.getStatus() == PS.TIMEOUT
    assert 0 < planner.last_run_metrics["expansions"] < 600 * 600 * 0.8 / 2


# -- OMPL API shapes ---------------------------------------------------------------------------


@pytest.mark.parametrize("cls", [ImprovedAStar, AStar, AnyAngleShortest])
def test_solve_accepts_seconds_like_omplss_planner_solve_double(cls):
    """OMPL's Planner::solve(double) overload: our Python override must not turn it into CRASH."""
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    planner = cls(ss.getSpaceInformation(), grid=grid)
    planner.setProblemDefinition(ss.getProblemDefinition())
    planner.setup()
    status = planner.solve(5.0)
    assert status.getStatus() == PS.EXACT_SOLUTION
    assert planner.last_run_metrics["status"] == "EXACT_SOLUTION"
    assert ss.getProblemDefinition().hasExactSolution()
    planner.clear()
    assert planner.solve(0).getStatus() == PS.TIMEOUT  # a zero budget fires at once


def test_raster_follows_a_replaced_validity_checker():
    """setup() caches the raster; a new validity checker (or bounds) must be rasterised again."""
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: not (4.0 < s[0] < 6.0 and s[1] < 8.0))
    s, g = space.allocState(), space.allocState()
    s[0], s[1], g[0], g[1] = 1.0, 1.0, 9.0, 1.0
    ss.setStartAndGoalStates(s, g)
    planner = ImprovedAStar(ss.getSpaceInformation())
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    assert ss.getSolutionPath().length() > 14.0  # round the wall
    ss.setStateValidityChecker(lambda s: True)  # the wall is gone
    ss.clear()
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    assert ss.getSolutionPath().length() == pytest.approx(8.0)  # straight across
    ss.setStateValidityChecker(lambda s: not (4.0 < s[0] < 6.0))  # a wall from bottom to top
    ss.clear()
    assert ss.solve(5.0).getStatus() == PS.INFEASIBLE
    b = ob.RealVectorBounds(2)
    b.setLow(0.0)
    b.setHigh(5.0)
    space.setBounds(b)  # smaller bounds: the goal (9, 1) is now outside
    ss.clear()
    ss.setStateValidityChecker(lambda s: True)
    assert ss.solve(5.0).getStatus() == PS.INVALID_GOAL
    assert planner.getGrid().shape == (200, 200)  # 5 m / 200 cells


def test_a_huge_raster_is_refused_before_allocating_it():
    """setResolution(1e-5) on a 10 m room: 1e12 cells; setup() must say so, not exhaust memory."""
    ss = setup_for(_room(), (0.5, 0.5), (9.5, 9.5))
    planner = ImprovedAStar(ss.getSpaceInformation())
    planner.setResolution(1e-5)
    ss.setPlanner(planner)
    with pytest.raises(InputError, match="`resolution` 1e-05 m gives a 1000000 x 1000000 raster"):
        planner.setup()
    planner.setResolution(0.1)  # a sane value plans as usual
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION


@pytest.mark.parametrize("cls", [ImprovedAStar, AStar])
@pytest.mark.parametrize("explicit_grid", [True, False], ids=["grid", "rasterised"])
def test_se2_path_heading_west_is_within_so2_bounds(cls, explicit_grid):
    """atan2(0, -1) = +pi, which OMPL's SO2 bounds [-pi, pi) reject: an empty room gave ABORT."""
    grid = OccupancyGrid(np.zeros((10, 10), dtype=bool))
    ss = setup_for(grid, (9.5, 1.5), (0.5, 1.5), se2=True)  # due west, start and goal yaw 0
    si = ss.getSpaceInformation()
    planner = cls(si, grid=grid) if explicit_grid else cls(si)
    if cls is ImprovedAStar:  # keep the (bisected) grid path: pruning would leave 2 states
        planner.set_params({"pruning": "none", "smoothing": "0"})
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    path = ss.getSolutionPath()
    assert path.check()
    assert all(si.satisfiesBounds(path.getState(i)) for i in range(path.getStateCount()))
    a = path_to_array(path)
    assert a[0, 2] == 0.0 and a[-1, 2] == 0.0
    assert np.all(np.cos(a[1:-1, 2]) < -0.5)  # facing west (a raster may start diagonally) ...
    assert np.any(a[1:-1, 2] == -math.pi)  # ... as -pi, OMPL's end of the range


def test_timeout_while_testing_a_goal_region_at_cell_centres():
    """A region tested at 360 000 free cell centres polls ptc, and firing there is TIMEOUT."""
    grid = OccupancyGrid(np.zeros((600, 600), dtype=bool))
    ss = setup_for(grid, (0.5, 0.5), (599.5, 599.5))
    si = ss.getSpaceInformation()
    calls = {"goal": 0, "ptc": 0}

    class Nowhere(ob.GoalRegion):  # no state satisfies it: every centre is tested
        def distanceGoal(self, state):
            calls["goal"] += 1
            return 1.0

    goal = Nowhere(si)
    goal.setThreshold(0.5)
    ss.setGoal(goal)
    planner = ImprovedAStar(si, grid=grid)
    planner.setProblemDefinition(ss.getProblemDefinition())
    planner.setup()

    def fires_after_a_few_polls():
        calls["ptc"] += 1
        return calls["ptc"] > 5

    status = planner.solve(ob.PlannerTerminationCondition(fires_after_a_few_polls))
    assert status.getStatus() == PS.TIMEOUT  # not INVALID_GOAL: the scan was cut short
    assert 0 < calls["goal"] < 600 * 600 // 2
    # without a deadline the same region is reported as unreachable
    calls["ptc"] = -(10**9)
    assert planner.solve(ob.PlannerTerminationCondition(fires_after_a_few_polls)).getStatus() == (
        PS.INVALID_GOAL
    )


def test_start_touching_an_obstacle_edge_from_the_left_is_valid():
    """A point on the left/bottom edge of an obstacle touches it from outside: free, as in astar()."""
    occ = np.zeros((6, 6), bool)
    occ[2:4, 3] = True  # obstacle cells (col 3, rows 2-3): left edge at x = 3
    grid = OccupancyGrid(occ)
    ss = setup_for(grid, (3.0, 2.5), (5.5, 5.5))
    ss.setPlanner(ImprovedAStar(ss.getSpaceInformation(), grid=grid))
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    pts = path_to_array(ss.getSolutionPath())[:, :2]
    np.testing.assert_allclose(pts[0], (3.0, 2.5))
    for p, q in zip(pts[:-1], pts[1:]):
        assert reference_segment_free(occ, p, q)


def test_smoothing_fallback_is_a_result_field_not_a_warning(caplog):
    """Issue 10.4: the B-spline keeping the pruned polyline is normal operation: no warning."""
    import logging

    from test_path_simplifier import _pixel_setup, perfect_maze

    ss = _pixel_setup(perfect_maze(n=8, seed=3))  # a maze where the B-spline falls back
    planner = ImprovedAStar(ss.getSpaceInformation())
    ss.setPlanner(planner)
    with caplog.at_level(logging.INFO, logger="ompl_improved_astar"):
        assert ss.solve(10.0).getStatus() == PS.EXACT_SOLUTION
    m = planner.last_run_metrics
    assert m["smoothing_fallback"] is True and "pruned polyline" in m["smoothing_message"]
    assert m["final_stage"] == "improved"
    loud = [r for r in caplog.records if r.levelno >= logging.INFO and "smooth" in r.getMessage()]
    assert not loud, [r.getMessage() for r in loud]


def test_taut_pruning_parameter_is_never_longer_than_paper(arena):
    """Issue 13: the planners' pruning parameter accepts "taut" (PruningMode.TAUT)."""
    grid, start, goal = arena
    lengths = {}
    for mode in ("paper", "taut"):
        ss = setup_for(grid, start, goal)
        planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
        planner.set_params({"pruning": mode, "smoothing": "0"})
        ss.setPlanner(planner)
        assert ss.solve(10.0).getStatus() == PS.EXACT_SOLUTION
        assert planner.getPruning() == mode
        path = ss.getSolutionPath()
        assert path.check() and exact_free(grid, path_to_array(path))
        lengths[mode] = path.length()
    assert lengths["taut"] <= lengths["paper"] + 1e-9


# -- AnyAngleShortest: the forms, budgets and results of the other grid planners (issue 13.2) -------


@pytest.mark.parametrize("cls", [ImprovedAStar, AStar, AnyAngleShortest])
@pytest.mark.parametrize("form", ["si", "grid", "grid+world"])
def test_constructor_forms_of_every_grid_planner(cls, form):
    """(si), (si, grid) and (si, grid, world) with a robot radius: a valid path clear of the radius."""
    from ompl_improved_astar.fcl import FclWorld

    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    si = ss.getSpaceInformation()
    if form == "si":
        planner = cls(si)
    elif form == "grid":
        planner = cls(si, grid=grid)
    else:
        planner = cls(si, grid, FclWorld.from_grid(grid))
        planner.setRobotRadius(0.4)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == PS.EXACT_SOLUTION
    path = ss.getSolutionPath()
    assert path.check()
    a = path_to_array(path)
    assert exact_free(grid, a)
    if form == "grid+world":
        assert GridSegmentChecker(grid).clearance(a, border=False).min() >= 0.4 - 1e-6
    if cls is AnyAngleShortest and form != "grid+world":
        m = planner.last_run_metrics
        assert m["final_stage"] == "shortest" and m["final_length"] == pytest.approx(m["shortest_length"])
        if form == "grid":
            from ompl_improved_astar.shortest import shortest_path

            want = shortest_path(grid, (0.5, 0.5), (9.5, 9.5)).length
            assert path.length() == pytest.approx(want, abs=1e-6)


def _slow_shortest(monkeypatch, seconds):
    """Make the planner's shortest-path search take ``seconds`` longer (as a long compiled search)."""
    import time

    from ompl_improved_astar.geometric.planners import any_angle

    real = any_angle.shortest_path

    def slow(*args, **kwargs):
        time.sleep(seconds)  # sleeping releases the GIL, as the compiled core does
        return real(*args, **kwargs)

    monkeypatch.setattr(any_angle, "shortest_path", slow)


def test_any_angle_budget_expiring_in_the_search_returns_the_astar_path_in_time(monkeypatch):
    """
    The search is not interrupted midway; solve() polls ptc while it runs in a worker thread and,
    when the budget runs out, returns at once with the A* path (EXACT_SOLUTION, stopped in
    "shortest"). With the whole budget it returns the shortest path.
    """
    import time

    _slow_shortest(monkeypatch, 2.0)
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    planner = AnyAngleShortest(ss.getSpaceInformation(), grid=grid)
    ss.setPlanner(planner)
    ss.setup()
    t0 = time.perf_counter()
    status = ss.solve(0.3)
    elapsed = time.perf_counter() - t0
    assert status.getStatus() == PS.EXACT_SOLUTION
    assert elapsed < 1.2, elapsed  # not the 2 s of the search (generous: a loaded machine)
    m = planner.last_run_metrics
    assert planner.last_stopped_stage == "shortest" and m["final_stage"] == "astar"
    assert "shortest_length" not in m and "shortest" not in planner.last_stages
    assert ss.getSolutionPath().check()
    assert ss.getSolutionPath().length() == pytest.approx(m["astar_length"])

    ss.getProblemDefinition().clearSolutionPaths()
    assert ss.solve(10.0).getStatus() == PS.EXACT_SOLUTION
    assert planner.last_stopped_stage is None and planner.last_run_metrics["final_stage"] == "shortest"


def test_any_angle_budget_spent_before_the_search_skips_it():
    """ptc fires between the grid search and the shortest-path stage: the A* path, no search."""
    grid = _room()
    ss = setup_for(grid, (0.5, 0.5), (9.5, 9.5))
    planner = AnyAngleShortest(ss.getSpaceInformation(), grid=grid)
    planner.setProblemDefinition(ss.getProblemDefinition())
    planner.setup()
    state = {"searched": False}
    repair = planner._repair

    def repaired(*args):
        out = repair(*args)
        state["searched"] = True  # the grid search is over: from now on the budget is spent
        return out

    planner._repair = repaired
    status = planner.solve(ob.PlannerTerminationCondition(lambda: state["searched"]))
    assert status.getStatus() == PS.EXACT_SOLUTION
    m = planner.last_run_metrics
    assert m["stopped_stage"] == "shortest" and m["final_stage"] == "astar"
    assert "shortest_time_s" not in m


def test_any_angle_budget_on_maze512_returns_in_time():
    """A real long search (maze512-1-0's longest query): solve(0.3) returns in time with a valid path."""
    import time

    grid, start, goal = _longest_movingai_query("maze512-1-0")
    ss = setup_for(grid, start, goal)
    planner = AnyAngleShortest(ss.getSpaceInformation(), grid=grid)
    ss.setPlanner(planner)
    ss.setup()
    t0 = time.perf_counter()
    status = ss.solve(0.3)
    elapsed = time.perf_counter() - t0
    assert status.getStatus() == PS.EXACT_SOLUTION, planner.last_run_metrics
    assert elapsed < 1.0, planner.last_run_metrics
    m = planner.last_run_metrics
    # either the search finished in the budget or it was abandoned and the A* path returned
    assert m["final_stage"] == "shortest" or planner.last_stopped_stage in ("shortest", "validation")
    pts = path_to_array(ss.getSolutionPath())
    assert GridSegmentChecker(grid).many(pts[:-1], pts[1:]).all()


def test_any_angle_with_a_world_keeps_the_disc_clear_and_is_not_longer_than_improved():
    """With a world and a radius the visibility checks test the swept disc: shortest, yet clear."""
    from ompl_improved_astar.fcl import FclWorld

    grid = OccupancyGrid(np.kron(_room().occupied, np.ones((10, 10), dtype=bool)), 0.1)
    lengths = {}
    for cls in (ImprovedAStar, AnyAngleShortest):
        ss = setup_for(grid, (0.55, 0.55), (9.45, 9.45))
        planner = cls(ss.getSpaceInformation(), grid, FclWorld.from_grid(grid))
        planner.setRobotRadius(0.2)
        ss.setPlanner(planner)
        assert ss.solve(20.0).getStatus() == PS.EXACT_SOLUTION
        a = path_to_array(ss.getSolutionPath())
        assert GridSegmentChecker(grid).clearance(a, border=False).min() >= 0.2 - 1e-6
        lengths[cls] = ss.getSolutionPath().length()
    assert planner.last_run_metrics["final_stage"] == "shortest"
    assert lengths[AnyAngleShortest] <= lengths[ImprovedAStar] + 1e-9


def test_stage_check_through_si_matches_state_by_state_reference():
    """
    A fresh stage check with OMPL's DiscreteMotionValidator (one PathGeometric.check() for up
    to BATCH motions): the verdict, the motions counted and the resume index are those of an
    independent state-by-state walk (isValid of the first state, then checkMotion of each
    motion until the first failure), for valid and colliding random walks.
    """
    from ompl_improved_astar.geometric.paths import array_to_path
    from ompl_improved_astar.geometric.planners.validation import StageCheck

    rng = np.random.default_rng(5)
    occ = rng.random((16, 16)) < 0.15
    grid = OccupancyGrid(occ, 0.5)
    chk_grid = GridSegmentChecker(grid)
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 8.0)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: chk_grid.point_free((s[0], s[1])))
    si.setup()
    free = np.argwhere(~occ)[:, ::-1]
    verdicts = {True: 0, False: 0}
    for _ in range(200):
        k = int(rng.integers(2, 9))
        start = free[rng.integers(0, len(free))]
        cells = np.vstack([start, start + np.cumsum(rng.integers(-1, 2, size=(k - 1, 2)), axis=0)])
        pts = np.clip((cells + 0.5) * 0.5, 0.01, 7.99)
        path = array_to_path(si, pts)
        states = [path.getState(i) for i in range(path.getStateCount())]
        motions, expected = 0, si.isValid(states[0])
        for s0, s1 in zip(states[:-1], states[1:]):
            if not expected:
                break
            motions += 1
            expected = si.checkMotion(s0, s1)
        chk = StageCheck(si, "x", pts, None, None)
        assert chk.xy is None  # checked through si
        assert chk.run() is bool(expected), pts.tolist()
        assert chk.motions == motions, pts.tolist()
        if expected:
            assert chk._i == len(pts)
        verdicts[bool(expected)] += 1
    assert verdicts[True] >= 20 and verdicts[False] >= 20, verdicts


@pytest.mark.parametrize("straight", [False, True])
def test_stages_and_checks_are_those_of_the_two_stage_calls(arena, straight):
    """
    The stages and ``collision_checks`` of a solve are those of improve_path called for the
    pruning, then (unless the pruned path is a straight line) for the smoothing, on a fresh
    checker of the planner's grid: also when the planner runs both in one call.
    """
    from ompl_improved_astar.pipeline import improve_path

    grid, start, goal = arena
    if straight:  # an open room: the pruned path is one segment, no B-spline stage
        grid = OccupancyGrid(np.zeros((20, 20), dtype=bool), 1.0)
        start, goal = (0.5, 0.5), (19.5, 12.5)
    ss = setup_for(grid, start, goal)
    planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid)
    ss.setPlanner(planner)
    assert ss.solve(10.0)
    m, st = planner.last_run_metrics, planner.last_stages
    checker = GridSegmentChecker(planner.getGrid())
    spacing = 0.25 * grid.resolution
    r1 = improve_path(st["astar"], checker, bisection_factor=2, pruning="paper", smoothing=False,
                      spacing=spacing, grid_optimal=True)  # fmt: skip
    improved = r1.stages["improved"]
    assert np.array_equal(st["improved"], improved)
    assert (len(improved) == 2) is straight
    if not straight:
        r2 = improve_path(improved, checker, bisection_factor=1, pruning="none", smoothing=True,
                          spacing=spacing)  # fmt: skip
        assert np.array_equal(st["smoothed"], r2.stages["smoothed"])
    else:
        assert "smoothed" not in st and "smoothing_fallback" not in m
    assert m["collision_checks"] == checker.checks
