"""
The collision flags plan() takes from a stage instead of asking the checker again
(pipeline._smoothed_verdict): where it answers, the answer is the checker's own verdict on
every chord; where the reason for trusting the smoothing does not hold (a subclass of the
grid checker, a user's checker, a fallback polyline, start == goal) it defers.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_occupancy

from ompl_improved_astar import OccupancyGrid
from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.pipeline import _smoothed_verdict, plan
from ompl_improved_astar.smoothing import SmoothResult, smooth


def chordwise(checker, points) -> bool:
    """The checker's verdict asked chord by chord through its scalar call (not .many)."""
    return all(bool(checker(a, b)) for a, b in zip(points[:-1], points[1:]))


def random_query(seed):
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(8, 40, 2))
    occ = random_occupancy(rng, rows, cols, rng.uniform(0.05, 0.35), int(rng.integers(1, 4)))
    free = np.argwhere(~occ)
    if len(free) < 2:
        return None
    (sr, sc), (gr, gc) = free[rng.choice(len(free), 2, replace=False)]
    grid = OccupancyGrid(occ, float(rng.choice([1.0, 0.5, 0.05])), (-3.0, 7.25))
    start = grid.grid_units_to_world([sc + rng.uniform(0.01, 0.99), sr + rng.uniform(0.01, 0.99)])
    goal = grid.grid_units_to_world([gc + rng.uniform(0.01, 0.99), gr + rng.uniform(0.01, 0.99)])
    return grid, start, goal, rng


class Stricter(GridSegmentChecker):
    """The grid's line of sight, and also no segment with an end inside a forbidden disc: a
    subclass whose verdicts the compiled smoothing (which asks the grid) does not see."""

    def __init__(self, grid, centre, r):
        super().__init__(grid)
        self.centre, self.r = np.asarray(centre, dtype=np.float64), float(r)

    def _ok(self, p):
        return np.hypot(*(np.atleast_2d(p) - self.centre).T) > self.r

    def __call__(self, p, q):
        return bool(super().__call__(p, q) and self._ok(p)[0] and self._ok(q)[0])

    def many(self, p, q):
        return super().many(p, q) & self._ok(p) & self._ok(q)


class Wrapped:
    """A user's checker (not the library's class): the grid's verdicts through a plain callable."""

    def __init__(self, grid):
        self.inner = GridSegmentChecker(grid)

    def __call__(self, p, q):
        return self.inner(p, q)


def test_every_flag_is_the_checkers_verdict_on_random_maps():
    answered = 0
    for seed in range(120):
        q = random_query(seed)
        if q is None:
            continue
        grid, start, goal, rng = q
        opts = dict(corner_cutting=bool(rng.integers(2)), pruning=str(rng.choice(["paper", "repeat", "taut"])))
        r = plan(grid, start, goal, **opts)
        if not r.found:
            continue
        independent = GridSegmentChecker(grid)
        for name, st_ in r.stages.items():
            assert st_.extras["collision_free"] == chordwise(independent, st_.points), (seed, name)
        answered += 1
    assert answered > 60


def test_a_subclass_of_the_grid_checker_is_asked_itself():
    # The compiled smoothing runs for every GridSegmentChecker instance and asks the grid, so
    # a stricter subclass may get a curve through its forbidden disc: the flag must be False
    # there (a reused "the smoothing made it free" would say True).
    caught = 0
    for seed in range(60):
        q = random_query(seed)
        if q is None:
            continue
        grid, start, goal, _ = q
        base = plan(grid, start, goal)
        if not base.found or len(base.stages["smoothed"].points) < 8:
            continue
        pts = base.stages["smoothed"].points
        centre = pts[len(pts) // 2]
        ch = Stricter(grid, centre, 0.02 * grid.resolution)
        if not ch.point_free(start) or np.hypot(*(start - centre)) <= ch.r or np.hypot(*(goal - centre)) <= ch.r:
            continue
        r = plan(grid, start, goal, checker=ch)
        for name, st_ in r.stages.items():
            verdict = chordwise(ch, st_.points)
            assert st_.extras["collision_free"] == verdict, (seed, name)
            caught += name == "smoothed" and not verdict
    assert caught > 0  # the case the subclass rule is for did occur


def test_smoothed_verdict_defers_or_agrees():
    """_smoothed_verdict over smoothing results of every kind: None, or the checker's verdict."""
    occ = np.zeros((12, 12), bool)
    occ[3:9, 5:7] = True
    grid = OccupancyGrid(occ)
    ch = GridSegmentChecker(grid)
    free_path = np.array([[1.5, 1.5], [4.5, 10.5], [10.5, 10.5], [10.5, 1.5]])
    through = np.array([[1.5, 5.5], [10.5, 5.5]])  # straight through the block: the polygon collides
    cases = [
        (ch, smooth(free_path, ch, 0.25)),  # the compiled loop's curve
        (ch, smooth(through, ch, 0.25)),  # its fallback: the colliding polyline
        (ch, smooth(np.array([[1.5, 1.5], [1.5, 1.5]]), ch, 0.25)),  # start == goal
        (Wrapped(grid), smooth(free_path, Wrapped(grid), 0.25)),  # the NumPy loop, a user's checker
        (Stricter(grid, (4.0, 7.0), 0.6), smooth(free_path, Stricter(grid, (4.0, 7.0), 0.6), 0.25)),
        # a hand-made "ok" result whose points collide: only the compiled loop's word counts
        (Wrapped(grid), SmoothResult(through, True, False, 0, "claimed")),
    ]
    kinds = {"fallback": 0, "deferred": 0, "answered": 0}
    for checker, sm in cases:
        v = _smoothed_verdict(checker, sm)
        if v is None:
            kinds["deferred"] += 1
        else:
            assert v == chordwise(checker, sm.points)
            kinds["answered"] += 1
        kinds["fallback"] += sm.fallback
    assert kinds["fallback"] >= 1 and kinds["answered"] >= 1 and kinds["deferred"] >= 4
    # the fallback's polyline collides and its flag says so
    r = cases[1][1]
    assert r.fallback and not chordwise(ch, r.points) and _smoothed_verdict(ch, r) is None


@pytest.mark.parametrize("pruning", ["paper", "taut"])
def test_fallback_stage_flag_is_asked(pruning):
    # a map where the smoothing has to fall back is rare; a wrapped checker forces the NumPy
    # loop and the flag path that asks the checker: both stages' flags are the verdicts
    occ = np.zeros((16, 16), bool)
    occ[4:12, 6:9] = True
    grid = OccupancyGrid(occ)
    ch = Wrapped(grid)
    r = plan(grid, (1.5, 8.5), (14.5, 8.5), checker=ch, pruning=pruning)
    for name, st_ in r.stages.items():
        assert st_.extras["collision_free"] == chordwise(GridSegmentChecker(grid), st_.points), name


def _pinch_grid():
    """Two obstacle cells touching at one corner (a pinch at (3, 3) in cell units) and a wall."""
    occ = np.zeros((8, 9), bool)
    occ[2, 2] = occ[3, 3] = True  # (row, col): cells (2, 2) and (3, 3) share the corner (3, 3)
    occ[6, 1:8] = True
    return OccupancyGrid(occ)


def test_all_free_is_the_checkers_verdict_near_snapping_pinches_and_edges():
    # pipeline._all_free answers the exact grid checker from the summed-area table where a
    # chord's grown box is free: chords within the snapping band of a pinch corner, along and
    # just off obstacle edges and the border, must get the chord-by-chord verdict
    from ompl_improved_astar.pipeline import _all_free

    rng = np.random.default_rng(3)
    grid = _pinch_grid()
    ch = GridSegmentChecker(grid)
    offs = [0.0, 5e-10, -5e-10, 1e-9, -1e-9, 1.5e-9, -1.5e-9, 3e-9, -3e-9, 1e-7, -1e-7]
    paths = []
    for dx in offs:
        for dy in offs:
            # ends at (or within the band of) the pinch corner, from the free cells beside it
            paths.append(np.array([[2.5, 3.5], [3.0 + dx, 3.0 + dy]]))
            paths.append(np.array([[3.5, 2.5], [3.0 + dx, 3.0 + dy]]))
            paths.append(np.array([[2.5, 3.5], [3.0 + dx, 3.0 + dy], [3.5, 2.5]]))
            # along the wall's top edge and the grid's border
            paths.append(np.array([[0.5, 6.0 + dy], [8.5, 6.0 + dx]]))
            paths.append(np.array([[0.0 + dx, 0.5], [0.0 + dy, 5.5]]))
            paths.append(np.array([[0.5, 8.0 + dy], [8.5, 8.0 + dx]]))
    for _ in range(400):  # short random chords around the obstacles
        a = rng.uniform([0.0, 0.0], [9.0, 8.0])
        paths.append(np.array([a, a + rng.normal(scale=rng.choice([0.05, 0.5, 2.0]), size=2)]))
    verdicts = []
    for p in paths:
        want = chordwise(GridSegmentChecker(grid), p)
        assert _all_free(p, ch) == want, p.tolist()
        verdicts.append(want)
    assert 50 < sum(verdicts) < len(verdicts) - 50  # both verdicts were met


def test_all_free_on_random_plans_and_shifted_paths():
    from ompl_improved_astar.pipeline import _all_free

    for seed in range(80):
        q = random_query(seed)
        if q is None:
            continue
        grid, start, goal, rng = q
        r = plan(grid, start, goal, corner_cutting=bool(rng.integers(2)))
        ch = GridSegmentChecker(grid)
        for st_ in r.stages.values():
            p = np.asarray(st_.points)
            if len(p) < 2:
                continue
            for shift in (0.0, 0.3 * grid.resolution, 1e-9 * grid.resolution):
                moved = p + shift
                assert _all_free(moved, ch) == chordwise(ch, moved), (seed, shift)


def test_the_checkers_counter_counts_every_flagged_chord():
    # the flags taken without asking (the smoothed stage's verdict, the box-free chords) count
    # their chords as asking them did: plan() leaves the exact grid checker's counter at the
    # pruning's and smoothing's checks plus one per chord of every stage
    occ = np.zeros((20, 20), bool)
    occ[5:15, 8:12] = True
    grid = OccupancyGrid(occ)
    ch = GridSegmentChecker(grid)
    r = plan(grid, (1.5, 10.5), (18.5, 10.5), checker=ch)
    flagged = sum(len(st_.points) - 1 for st_ in r.stages.values())
    ch2 = GridSegmentChecker(grid)
    from ompl_improved_astar.pipeline import improve_path

    imp = improve_path(r.stages["astar"].points, ch2, spacing=r.options["spacing"],
                       grid_optimal=True, smoothing=True)
    assert np.array_equal(imp.stages["smoothed"], r.stages["smoothed"].points)
    assert ch.checks == ch2.checks + flagged
