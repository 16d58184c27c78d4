"""
The grid planners' final validation on plain floats (validation.xy_checks): when si's
validity checker and motion validator are the project's FCL classes, a stage is checked
through their float queries instead of OMPL's per-state / per-motion callbacks. The
verdicts must be the space information's own, state by state and motion by motion.
"""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob

from ompl_improved_astar.base.grid_motion_validator import GridMotionValidator
from ompl_improved_astar.base.motion_validators import FclMotionValidator
from ompl_improved_astar.base.validity import FclStateValidityChecker
from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.fcl import FclWorld
from ompl_improved_astar.geometric.paths import array_to_path
from ompl_improved_astar.geometric.planners.validation import StageCheck, xy_checks
from ompl_improved_astar.grid import OccupancyGrid

SQUARE = [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]]


def _grid() -> OccupancyGrid:
    rng = np.random.default_rng(7)
    occ = rng.random((20, 24)) < 0.12
    occ[0, 0] = False
    return OccupancyGrid(occ, 0.5, name="random20x24")


def _si(world: FclWorld, kind: str, footprint):
    space = ob.RealVectorStateSpace(2) if kind == "r2" else ob.SE2StateSpace()
    b = ob.RealVectorBounds(2)
    (x0, y0), (x1, y1) = world.bounds
    b.low, b.high = [float(x0), float(y0)], [float(x1), float(y1)]
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    svc = FclStateValidityChecker(si, world, footprint)
    mv = FclMotionValidator(si, world, footprint)
    si.setStateValidityChecker(svc)
    si.setMotionValidator(mv)
    si.setup()
    return si, svc, mv


def _paths(grid: OccupancyGrid, rng: np.random.Generator, n: int, points: tuple[int, int] = (2, 6)):
    """Random short walks between corners of free cells: touches, near-misses, crossings."""
    free = np.argwhere(~grid.occupied)[:, ::-1]  # (col, row)
    r = grid.resolution
    hi = np.array([grid.cols, grid.rows]) * r
    for _ in range(n):
        k = int(rng.integers(*points))
        corner = free[rng.integers(0, len(free))] + rng.integers(0, 2, size=2)
        steps = rng.integers(-1, 2, size=(k - 1, 2))
        cells = np.vstack([corner, corner + np.cumsum(steps, axis=0)])
        nudge = rng.choice([0.0, 0.0, 1e-9, -1e-9, 1e-6, -1e-6, 0.05, -0.05], size=(k, 2))
        pts = np.clip((cells + nudge) * r, 1e-3, hi - 1e-3)
        yield pts


@pytest.mark.parametrize(
    "kind, footprint", [("r2", 0.0), ("r2", 0.3), ("r2", SQUARE), ("se2", 0.0), ("se2", 0.3)]
)
def test_xy_verdicts_are_the_space_informations(kind, footprint):
    grid = _grid()
    world = FclWorld.from_grid(grid)
    si, svc, mv = _si(world, kind, footprint)
    assert xy_checks(si) is not None
    valid, motion = xy_checks(si)
    rng = np.random.default_rng(3)
    verdicts = {True: 0, False: 0}
    for pts in _paths(grid, rng, 150):
        path = array_to_path(si, pts)
        states = [path.getState(i) for i in range(path.getStateCount())]
        # each state and motion: the float query is si's verdict
        for (x, y), s in zip(pts.tolist(), states):
            assert valid(x, y) == si.isValid(s), (x, y)
        for (a, b), s0, s1 in zip(zip(pts[:-1].tolist(), pts[1:].tolist()), states[:-1], states[1:]):
            assert motion(*a, *b) == si.checkMotion(s0, s1), (a, b)
        # the whole stage check: the same verdict, motions and counts as through si, batched
        # (StageCheck.batch) or one float check at a time
        runs = []
        for how in ("batch", "floats", "si"):
            chk = StageCheck(si, "x", pts, None, None)
            if how != "batch":
                chk.batch = None
            if how == "si":
                chk.xy = None
            before = (svc.valid_count, svc.invalid_count, mv.valid_count, mv.invalid_count)
            v = chk.run()
            after = (svc.valid_count, svc.invalid_count, mv.valid_count, mv.invalid_count)
            runs.append((v, chk.motions, chk._i, tuple(b - a for a, b in zip(before, after))))
        assert runs[0] == runs[1], pts.tolist()
        assert runs[0][:2] == runs[2][:2], pts.tolist()  # (OMPL counts its own calls too)
        verdicts[bool(runs[0][0])] += 1
    assert verdicts[True] >= 10 and verdicts[False] >= 10, verdicts  # both kinds were tested


@pytest.mark.parametrize("kind, footprint", [("r2", 0.0), ("r2", 0.3), ("r2", SQUARE)])
def test_batched_stage_checks_resume_like_the_float_checks(kind, footprint, monkeypatch):
    """Batches of 3 motions on long walks, stopped by ptc every other poll and resumed."""
    import ompl_improved_astar.geometric.planners.validation as validation

    monkeypatch.setattr(validation, "BATCH", 3)
    grid = _grid()
    world = FclWorld.from_grid(grid)
    si, svc, mv = _si(world, kind, footprint)
    rng = np.random.default_rng(11)
    verdicts = {True: 0, False: 0}
    for _ in range(60):
        pts = next(_paths(grid, rng, 1, points=(8, 16)))
        results = []
        for batch in (True, False):
            chk = StageCheck(si, "x", pts, None, None)
            if not batch:
                chk.batch = None
            polls = [0]

            def ptc(polls=polls):
                polls[0] += 1
                return polls[0] % 2 == 1

            before = (svc.valid_count, svc.invalid_count, mv.valid_count, mv.invalid_count)
            v = None
            while v is None:
                v = chk.run(ptc)
            after = (svc.valid_count, svc.invalid_count, mv.valid_count, mv.invalid_count)
            results.append((v, chk.motions, tuple(b - a for a, b in zip(before, after))))
        assert results[0] == results[1], pts.tolist()
        verdicts[results[0][0]] += 1
    assert verdicts[True] >= 5 and verdicts[False] >= 5, verdicts


def test_xy_checks_only_for_the_projects_fcl_classes():
    grid = _grid()
    world = FclWorld.from_grid(grid)
    # a user's callback: asked through si
    si, _, _ = _si(world, "r2", 0.0)
    si.setStateValidityChecker(lambda s: True)
    assert xy_checks(si) is None
    # another motion validator (here the grid line of sight)
    si, _, _ = _si(world, "r2", 0.0)
    si.setMotionValidator(GridMotionValidator(si, GridSegmentChecker(grid)))
    assert xy_checks(si) is None
    # SE2 with a polygon: the verdict depends on the yaw
    si, svc, mv = _si(world, "se2", SQUARE)
    assert not svc.xy_only and not mv.xy_only
    assert xy_checks(si) is None


def test_xy_checks_count_like_the_callbacks():
    grid = _grid()
    world = FclWorld.from_grid(grid)
    si, svc, mv = _si(world, "r2", 0.0)
    free = np.argwhere(~grid.occupied)[:3][:, ::-1] * grid.resolution + 0.5 * grid.resolution
    pts = np.array([free[0], free[0] + [1e-3, 0.0]])
    chk = StageCheck(si, "x", pts, None, None)
    assert chk.run() is True
    assert svc.valid_count == 2 and mv.valid_count == 1


# -- OMPL's DiscreteMotionValidator asks the end state itself (paths.end_state_asked) ----------


def _reference_valid(si, path) -> bool:
    """The strict check asking every state and every motion (what path_valid was)."""
    prev = None
    for i in range(path.getStateCount()):
        s = path.getState(i)
        if not (si.satisfiesBounds(s) and si.isValid(s)):
            return False
        if prev is not None and not si.checkMotion(prev, s):
            return False
        prev = s
    return True


def _grid_point_si(grid: OccupancyGrid, margin: float = 0.0):
    """OMPL's default motion validator over a grid point check (a Python callback); the
    bounds reach ``margin`` metres beyond the grid (out-of-bounds states to test)."""
    space = ob.RealVectorStateSpace(2)
    b = ob.RealVectorBounds(2)
    (x0, y0), (x1, y1) = grid.bounds
    b.low, b.high = [float(x0) + margin, float(y0) + margin], [float(x1) - margin, float(y1) - margin]
    space.setBounds(b)
    si = ob.SpaceInformation(space)
    chk = GridSegmentChecker(grid)
    si.setStateValidityChecker(lambda s: chk.point_free((s[0], s[1])))
    si.setStateValidityCheckingResolution(0.02)
    si.setup()
    return si


def test_default_motion_validator_verdicts_are_the_strict_ones():
    from ompl_improved_astar.geometric.paths import end_state_asked, path_valid

    grid = _grid()
    si = _grid_point_si(grid, margin=0.3)  # some walk points lie outside the bounds
    assert end_state_asked(si)
    rng = np.random.default_rng(5)
    verdicts = {True: 0, False: 0}
    for pts in _paths(grid, rng, 300):
        path = array_to_path(si, pts)
        want = _reference_valid(si, path)
        assert path_valid(si, path)[0] == want
        assert path_valid(si, path, pts)[0] == want
        chk = StageCheck(si, "x", pts, None, None)
        assert chk.xy is None
        assert chk.run() == want
        verdicts[want] += 1
    assert verdicts[True] >= 20 and verdicts[False] >= 20, verdicts


class _LenientAtTheEnd(ob.MotionValidator):
    """A Python motion validator that never looks at the end state (accepts every motion)."""

    def checkMotion(self, s1, s2):  # noqa: N802 - OMPL API
        return True


def test_python_motion_validators_do_not_skip_the_end_state():
    from ompl_improved_astar.geometric.paths import end_state_asked, path_valid

    grid = _grid()
    si = _grid_point_si(grid)
    mv = _LenientAtTheEnd(si)
    si.setMotionValidator(mv)
    assert not end_state_asked(si)
    blocked = np.argwhere(grid.occupied)[0][::-1] * grid.resolution + 0.5 * grid.resolution
    free = np.argwhere(~grid.occupied)[0][::-1] * grid.resolution + 0.5 * grid.resolution
    pts = np.array([free, blocked])
    path = array_to_path(si, pts)
    assert path_valid(si, path)[0] is False  # the end state is asked, although the motion passes
    assert StageCheck(si, "x", pts, None, None).run() is False
    # the project's FCL validator is a Python class too
    world = FclWorld.from_grid(grid)
    si2, _, _ = _si(world, "r2", 0.0)
    assert not end_state_asked(si2)
