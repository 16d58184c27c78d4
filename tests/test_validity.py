"""OMPL adapters over FCL worlds: validity, motions (R^2 and SE2), clearance, real planners."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from reference import reference_world
from shapely import affinity
from shapely.geometry import LineString, Point, Polygon

from ompl_improved_astar import InputError, OccupancyGrid
from ompl_improved_astar.base.motion_validators import FclMotionValidator
from ompl_improved_astar.base.validity import FclStateValidityChecker, Footprint
from ompl_improved_astar.collision import FclWorld

ou.setLogLevel(ou.LOG_WARN)

BAR = [[-1.0, -0.1], [1.0, -0.1], [1.0, 0.1], [-1.0, 0.1]]
ELL = [[-0.4, -0.4], [0.6, -0.4], [0.6, -0.1], [-0.1, -0.1], [-0.1, 0.6], [-0.4, 0.6]]  # non-convex


def _space(kind, lo, hi):
    space = ob.SE2StateSpace() if kind == "se2" else ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    b.setLow(0, lo[0])
    b.setLow(1, lo[1])
    b.setHigh(0, hi[0])
    b.setHigh(1, hi[1])
    space.setBounds(b)
    return space


def _state(space, x, y, yaw=0.0):
    s = space.allocState()
    if isinstance(space, ob.SE2StateSpace):
        s.setX(x)
        s.setY(y)
        s.setYaw(yaw)
    else:
        s[0], s[1] = x, y
    return s


def _maze_grid():
    """Two walls with offset gaps (cells), 0.5 m cells."""
    occ = np.zeros((30, 30), dtype=bool)
    occ[0:22, 9:11] = True
    occ[8:30, 19:21] = True
    return OccupancyGrid(occ, 0.5, (0.0, 0.0))


def _obstacles_m(grid):
    """Shapely obstacles (incl. the frame outside the grid) in metres."""
    ref = reference_world(grid.occupied)
    r, (x0, y0) = grid.resolution, grid.origin
    return affinity.affine_transform(ref.union, [r, 0, 0, r, x0, y0])


def _pose_polygon(vertices, x, y, yaw):
    turned = affinity.rotate(Polygon(vertices), yaw, origin=(0, 0), use_radians=True)
    return affinity.translate(turned, x, y)


def _angle_diff(a, b):
    d = b - a
    if abs(d) <= math.pi:
        return d
    return d - 2 * math.pi if d > 0 else d + 2 * math.pi


# -- real planners ---------------------------------------------------------------------------------


def test_rrtstar_plans_through_fcl_world_disc_r2():
    grid = _maze_grid()
    world = FclWorld.from_grid(grid)
    radius = 0.3
    space = _space("r2", *grid.bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    svc = FclStateValidityChecker(si, world, radius)
    mv = FclMotionValidator(si, world, radius)
    ss.setStateValidityChecker(svc)
    si.setMotionValidator(mv)
    si.setup()
    ss.setStartAndGoalStates(_state(space, 1.0, 1.0), _state(space, 14.0, 1.0))
    ou.RNG.setSeed(7)
    ss.setPlanner(og.RRTstar(si))
    status = ss.solve(2.0)
    assert status == ob.PlannerStatus.EXACT_SOLUTION
    pts = np.array([[s[0], s[1]] for s in ss.getSolutionPath().getStates()])
    assert np.allclose(pts[0], [1, 1]) and np.linalg.norm(pts[-1] - [14, 1]) < 1.0
    # independent exact check: every segment keeps the disc off the obstacles (shapely distance)
    obstacles = _obstacles_m(grid)
    for a, b in zip(pts[:-1], pts[1:]):
        assert LineString([tuple(a), tuple(b)]).distance(obstacles) > radius - 1e-9
    # it had to go around the walls: many motions were rejected on the way
    assert mv.valid_count > 0 and mv.invalid_count > 0
    assert 0.0 < mv.valid_fraction() < 1.0


def test_checkers_held_only_by_ompl_survive_garbage_collection():
    """
    ``ss.setStateValidityChecker(FclStateValidityChecker(si, world))`` with no Python
    reference: OMPL's shared_ptr must keep the Python object (and its world) alive, and
    planning must keep calling it, across gc passes, until OMPL lets go of it.
    """
    import gc
    import weakref

    from ompl_improved_astar.geometric.planners import ImprovedAStar

    grid = _maze_grid()
    world = FclWorld.from_grid(grid)
    refs = {}

    def build():
        space = _space("r2", *grid.bounds)
        ss = og.SimpleSetup(space)
        si = ss.getSpaceInformation()
        svc, mv = FclStateValidityChecker(si, world, 0.2), FclMotionValidator(si, world, 0.2)
        planner = ImprovedAStar(si, grid=grid, world=world)
        planner.setRobotRadius(0.2)
        refs.update(svc=weakref.ref(svc), mv=weakref.ref(mv), planner=weakref.ref(planner))
        ss.setStateValidityChecker(svc)
        si.setMotionValidator(mv)
        ss.setStartAndGoalStates(_state(space, 1.0, 1.0), _state(space, 14.0, 1.0))
        ss.setPlanner(planner)
        return ss  # the only path to the checkers now runs through OMPL

    ss = build()
    gc.collect()
    assert all(r() is not None for r in refs.values())
    for _ in range(2):
        ss.clear()
        assert ss.solve(5.0) == ob.PlannerStatus.EXACT_SOLUTION
        gc.collect()
    assert refs["svc"]().valid_count > 0 and refs["mv"]().valid_count > 0
    pts = np.array([[s[0], s[1]] for s in ss.getSolutionPath().getStates()])
    obstacles = _obstacles_m(grid)
    assert LineString(pts).distance(obstacles) > 0.2 - 1e-9
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    gc.collect()
    assert refs["planner"]() is None  # OMPL let go of it: freed, no leak of our planner


def test_prm_plans_se2_polygon_footprint():
    grid = _maze_grid()
    world = FclWorld.from_grid(grid)
    space = _space("se2", *grid.bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    fp = Footprint.polygon([[-0.5, -0.2], [0.5, -0.2], [0.5, 0.2], [-0.5, 0.2]])
    ss.setStateValidityChecker(FclStateValidityChecker(si, world, fp))
    mv = FclMotionValidator(si, world, fp)
    si.setMotionValidator(mv)
    si.setup()
    ss.setStartAndGoalStates(_state(space, 2.0, 2.0, 0.0), _state(space, 13.0, 2.0, math.pi / 2))
    ou.RNG.setSeed(3)
    ss.setPlanner(og.PRM(si))
    assert ss.solve(3.0) == ob.PlannerStatus.EXACT_SOLUTION
    poses = [(s.getX(), s.getY(), s.getYaw()) for s in ss.getSolutionPath().getStates()]
    assert len(poses) >= 3  # around two walls
    # independent check: dense poses along each motion (OMPL's SE2 interpolation) stay off obstacles
    obstacles = _obstacles_m(grid)
    verts = fp.vertices
    for (x0, y0, t0), (x1, y1, t1) in zip(poses[:-1], poses[1:]):
        d = _angle_diff(t0, t1)
        for t in np.linspace(0, 1, 60):
            poly = _pose_polygon(verts, x0 + t * (x1 - x0), y0 + t * (y1 - y0), t0 + t * d)
            assert poly.intersection(obstacles).area < 1e-12


# -- motions ---------------------------------------------------------------------------------------


def _wall_world(y_wall, res=0.01):
    """A 4 m x 4 m world whose obstacles are the half-plane y >= y_wall (0.01 m cells)."""
    n = int(round(4 / res))
    occ = np.zeros((n, n), dtype=bool)
    occ[int(round(y_wall / res)) :, :] = True
    return FclWorld.from_grid(OccupancyGrid(occ, res, (0.0, 0.0)), cache=False)


@pytest.mark.parametrize(
    "gap, expect",
    [(-0.003, False), (0.02, True), (0.3, True)],
)
def test_in_place_rotation_against_analytic_sweep(gap, expect):
    # a 2 x 0.2 bar turning a quarter turn about its centre reaches sqrt(1 + 0.1^2) above it
    reach = math.sqrt(1.0 + 0.01)
    world = _wall_world(2.0 + reach + gap)
    space = _space("se2", *world.bounds)
    si = ob.SpaceInformation(space)
    mv = FclMotionValidator(si, world, BAR)  # default tolerance: 1% of the reach
    a, b = _state(space, 2.0, 2.0, 0.0), _state(space, 2.0, 2.0, math.pi / 2)
    assert mv.checkMotion(a, b) is expect


@pytest.mark.parametrize("delta, expect", [(2e-4, True), (-2e-4, False)])
def test_polygon_translation_is_exact(delta, expect):
    world = _wall_world(2.0)
    space = _space("se2", *world.bounds)
    si = ob.SpaceInformation(space)
    for fp in (BAR, ELL):
        top = max(v[1] for v in fp)
        mv = FclMotionValidator(si, world, fp)
        y = 2.0 - top - delta if delta < 0 else 2.0 - top - delta
        a, b = _state(space, 1.2, y, 0.0), _state(space, 2.8, y, 0.0)
        assert mv.checkMotion(a, b) is expect


def test_rotation_goes_the_short_way():
    # obstacles just above and below the bar's centre: it may turn near horizontal, not vertical
    occ = np.zeros((400, 400), dtype=bool)
    occ[250:, 195:205] = True
    occ[:150, 195:205] = True
    world = FclWorld.from_grid(OccupancyGrid(occ, 0.01), cache=False)
    space = _space("se2", *world.bounds)
    si = ob.SpaceInformation(space)
    mv = FclMotionValidator(si, world, BAR)
    assert mv.checkMotion(_state(space, 2.0, 2.0, -3.0), _state(space, 2.0, 2.0, 3.0))
    assert not mv.checkMotion(_state(space, 2.0, 2.0, 0.2), _state(space, 2.0, 2.0, 2.9))


def test_thin_wall_blocks_motion_between_free_states(rng):
    occ = np.zeros((20, 20), dtype=bool)
    occ[:, 10] = True
    world = FclWorld.from_grid(OccupancyGrid(occ), cache=False)
    for kind, fp in (("r2", 0.0), ("r2", 0.4), ("se2", BAR), ("se2", ELL)):
        space = _space(kind, *world.bounds)
        si = ob.SpaceInformation(space)
        svc, mv = FclStateValidityChecker(si, world, fp), FclMotionValidator(si, world, fp)
        a, b = _state(space, 5.0, 10.0), _state(space, 15.0, 10.0)
        assert svc.isValid(a) and svc.isValid(b)
        assert not mv.checkMotion(a, b)
        assert mv.checkMotion(a, _state(space, 5.0, 15.0))
        assert (mv.valid_count, mv.invalid_count) == (1, 1)


def test_disc_motion_in_se2_ignores_rotation_and_matches_world(rng):
    occ = rng.random((25, 25)) < 0.25
    world = FclWorld.from_grid(OccupancyGrid(occ), cache=False)
    space = _space("se2", *world.bounds)
    si = ob.SpaceInformation(space)
    mv = FclMotionValidator(si, world, Footprint.disc(0.35))
    for _ in range(200):
        x0, y0, x1, y1 = rng.uniform(0, 25, size=4)
        t0, t1 = rng.uniform(-math.pi, math.pi, size=2)
        got = mv.checkMotion(_state(space, x0, y0, t0), _state(space, x1, y1, t1))
        assert got == world.segment_free([x0, y0], [x1, y1], 0.35)


# -- states and clearance -------------------------------------------------------------------


def test_state_validity_matches_shapely_and_counts(rng):
    occ = rng.random((20, 20)) < 0.3
    grid = OccupancyGrid(occ, 0.5, (1.0, 1.0))
    world = FclWorld.from_grid(grid, cache=False)
    obstacles = _obstacles_m(grid)
    space = _space("se2", *grid.bounds)
    si = ob.SpaceInformation(space)
    svc = FclStateValidityChecker(si, world, ELL)
    n_true = n = 0
    for _ in range(300):
        x, y = rng.uniform(1, 11, size=2)
        yaw = rng.uniform(-math.pi, math.pi)
        poly = _pose_polygon(ELL, x, y, yaw)
        d = poly.distance(obstacles)
        inter = poly.intersection(obstacles).area
        if d < 1e-4 and inter < 1e-8:
            continue  # grazing: not decided by the test
        want = d > 0
        got = svc.isValid(_state(space, x, y, yaw))
        assert got == want, (x, y, yaw)
        n += 1
        n_true += got
    assert (svc.valid_count, svc.invalid_count) == (n_true, n - n_true)
    assert 0 < n_true < n


def test_clearance_matches_shapely(rng):
    grid = _maze_grid()
    world = FclWorld.from_grid(grid)
    obstacles = _obstacles_m(grid)
    for kind, fp in (("r2", 0.25), ("se2", BAR)):
        space = _space(kind, *grid.bounds)
        si = ob.SpaceInformation(space)
        svc = FclStateValidityChecker(si, world, fp)
        for _ in range(40):
            x, y = rng.uniform(0, 15, size=2)
            yaw = rng.uniform(-math.pi, math.pi) if kind == "se2" else 0.0
            s = _state(space, x, y, yaw)
            shape = Point(x, y).buffer(fp, 256) if kind == "r2" else _pose_polygon(BAR, x, y, yaw)
            inter = shape.intersection(obstacles).area
            want = 0.0 if inter > 0 else shape.exterior.distance(obstacles)
            if kind == "r2" and inter == 0:
                want = max(0.0, Point(x, y).distance(obstacles) - fp)
            assert svc.clearance(s) == pytest.approx(want, abs=2e-3)
            assert (svc.clearance(s) > 0) == svc.isValid(s) or want < 2e-3


def test_checkers_are_thread_safe(rng):
    grid = _maze_grid()
    world = FclWorld.from_grid(grid)
    space = _space("se2", *grid.bounds)
    si = ob.SpaceInformation(space)
    mv = FclMotionValidator(si, world, ELL)
    pairs = [(*rng.uniform(0, 15, size=4), *rng.uniform(-3, 3, size=2)) for _ in range(60)]
    want = [mv.motion_free((a, b, t), (c, d, u)) for a, b, c, d, t, u in pairs]
    out = {}

    def work(k):
        out[k] = [
            mv.checkMotion(_state(space, a, b, t), _state(space, c, d, u))
            for a, b, c, d, t, u in pairs
        ]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(out[k] == want for k in range(3))
    assert mv.valid_count + mv.invalid_count == 3 * len(pairs)
    assert mv.valid_count == 3 * sum(want)


# -- bad input -------------------------------------------------------------------------------------


def test_bad_input():
    world = FclWorld.from_grid(_maze_grid())
    si3 = ob.SpaceInformation(ob.RealVectorStateSpace(3))
    with pytest.raises(InputError, match="RealVectorStateSpace\\(2\\) or SE2StateSpace"):
        FclStateValidityChecker(si3, world)
    si = ob.SpaceInformation(_space("r2", (0, 0), (15, 15)))
    with pytest.raises(InputError, match="FclWorld"):
        FclMotionValidator(si, "not a world")
    with pytest.raises(InputError, match="radius.*-0.1"):
        FclStateValidityChecker(si, world, -0.1)
    with pytest.raises(InputError, match="vertices"):
        Footprint.polygon([[0, 0], [1, 0]])
    with pytest.raises(InputError, match="tolerance"):
        FclMotionValidator(si, world, BAR, tolerance=0.0)
    dubins = ob.SpaceInformation(ob.DubinsStateSpace(1.0))
    FclStateValidityChecker(dubins, world, BAR)  # states are fine
    with pytest.raises(InputError, match="curves"):
        FclMotionValidator(dubins, world, BAR)
    with pytest.raises(InputError, match="not simple|zero area"):
        Footprint.polygon([[0, 0], [1, 1], [1, 0], [0, 1], [0.5, 2.0]])
