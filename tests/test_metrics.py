"""Tests of metrics.py: definitions on paths whose answers are known analytically."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import MAPS, movingai, random_occupancy
from hypothesis import given, settings
from hypothesis import strategies as st

from ompl_improved_astar import GridSegmentChecker, InputError, OccupancyGrid
from ompl_improved_astar.metrics import (
    inflection_points,
    max_curvature,
    min_clearance,
    path_length,
    path_metrics,
    smoothness,
    turning_angle,
)
from ompl_improved_astar.pipeline import plan
from ompl_improved_astar.simplify import bisect


def arc(radius, angle, n, phase=0.0, centre=(0.0, 0.0)):
    th = phase + np.linspace(0.0, angle, n)
    return np.c_[centre[0] + radius * np.cos(th), centre[1] + radius * np.sin(th)]


def test_length_of_known_polylines():
    assert path_length([[0, 0], [3, 4]]) == pytest.approx(5.0)
    assert path_length([[0, 0], [3, 4], [3, 4], [0, 0]]) == pytest.approx(10.0)
    assert path_length([[1, 1]]) == 0.0


def test_inflection_points_ignore_collinear_and_duplicates():
    staircase = [[0, 0], [1, 0], [1, 1], [2, 1], [2, 2]]
    assert inflection_points(staircase) == 3
    padded = [[0, 0], [0.5, 0], [1, 0], [1, 0], [1, 0.25], [1, 1], [2, 1], [2, 2], [2, 2]]
    assert inflection_points(padded) == 3
    assert inflection_points([[0, 0], [1, 1], [2, 2], [5, 5]]) == 0
    assert inflection_points([[0, 0], [1, 0]]) == 0


def test_inflection_tolerance():
    # 0.5 degree kink: counts with the default tolerance, not with a 1 degree one
    a = math.radians(0.5)
    p = [[0, 0], [1, 0], [1 + math.cos(a), math.sin(a)]]
    assert inflection_points(p) == 1
    assert inflection_points(p, tol_deg=1.0) == 0


def test_slow_turn_is_not_lost_by_the_tolerance():
    # 200 samples of a quarter circle turn 0.45 degree each: below a 1 degree tolerance per
    # vertex, but the heading is measured from the last kept vertex, so the turn survives
    p = arc(10.0, math.pi / 2, 201)
    # (the reduced end chords can lose up to one tolerance of turn at each end)
    assert turning_angle(p, tol_deg=1.0) == pytest.approx(math.pi / 2, abs=2 * math.radians(1.0))
    assert turning_angle(p, tol_deg=1.0) > math.radians(80.0)


def test_turning_angle_known():
    assert turning_angle([[0, 0], [1, 0], [1, 1]]) == pytest.approx(math.pi / 2)
    assert turning_angle([[0, 0], [1, 0], [1, 1], [2, 1]]) == pytest.approx(math.pi)
    assert turning_angle([[0, 0], [1, 0], [0, 0]]) == pytest.approx(math.pi)
    assert turning_angle([[0, 0], [2, 0]]) == 0.0


@pytest.mark.parametrize("radius", [0.5, 2.0, 10.0])
def test_smoothness_of_arc_is_integral_of_curvature_squared(radius):
    # semicircle: kappa = 1/R over length pi R -> integral kappa^2 ds = pi / R
    for n in (200, 2000):
        assert smoothness(arc(radius, math.pi, n)) == pytest.approx(math.pi / radius, rel=2e-2)
        assert max_curvature(arc(radius, math.pi, n)) == pytest.approx(1.0 / radius, rel=2e-2)


def test_smoothness_does_not_depend_on_sampling_density_or_evenness():
    rng = np.random.default_rng(3)
    even = arc(3.0, 2.0, 400)
    th = np.sort(np.concatenate([[0.0, 2.0], rng.uniform(0.0, 2.0, 1500)]))
    uneven = np.c_[3.0 * np.cos(th), 3.0 * np.sin(th)]
    a, b = smoothness(even), smoothness(uneven)
    assert a == pytest.approx(2.0 / 3.0, rel=2e-2)
    assert b == pytest.approx(a, rel=3e-2)
    # resampling a fine curve at a coarser-than-sampling spacing changes nothing
    assert smoothness(even, spacing=0.5) == pytest.approx(a, rel=1e-9)


def test_polyline_smoothness_penalises_corners():
    h = 0.25
    one = [[0, 0], [5, 0], [5, 5]]
    two = [[0, 0], [5, 0], [5, 2.5], [7.5, 2.5]]
    straight = [[0, 0], [5, 5]]
    assert smoothness(straight, spacing=h) == 0.0
    assert smoothness(one, spacing=h) == pytest.approx((math.pi / 2) ** 2 / h, rel=1e-9)
    assert smoothness(two, spacing=h) > smoothness(one, spacing=h)
    # a finer resampling makes a corner look sharper (its true curvature is infinite)
    assert smoothness(one, spacing=h / 2) == pytest.approx(2 * smoothness(one, spacing=h))
    assert max_curvature(one, spacing=h) == pytest.approx((math.pi / 2) / h)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    st.lists(st.tuples(st.integers(-20, 20), st.integers(-20, 20)), min_size=2, max_size=12),
    st.integers(1, 5),
)
def test_bisection_changes_no_metric(pts, k):
    p = np.array(pts, dtype=np.float64)
    q = bisect(p, k)
    m1 = path_metrics(p, spacing=0.1)
    m2 = path_metrics(q, spacing=0.1)
    assert m2["inflection_points"] == m1["inflection_points"]
    assert m2["length"] == pytest.approx(m1["length"], rel=1e-9, abs=1e-9)
    assert m2["turning_angle"] == pytest.approx(m1["turning_angle"], rel=1e-6, abs=1e-9)
    assert m2["smoothness"] == pytest.approx(m1["smoothness"], rel=1e-6, abs=1e-9)


def test_curve_turns_are_counted_per_turn_not_per_sample():
    for n in (50, 500):
        one = arc(2.0, math.pi / 2, n)
        assert inflection_points(one, curve=True) == 1
        # S-curve: left arc then right arc
        left = arc(2.0, math.pi / 2, n, phase=-math.pi / 2, centre=(0.0, 2.0))
        right = arc(2.0, -math.pi / 2, n, phase=math.pi / 2, centre=(4.0, 2.0))
        s = np.vstack([left, right[1:]])
        assert inflection_points(s, curve=True) == 2
        # two left turns separated by a straight stretch
        straight = np.c_[np.linspace(0.0, -4.0, 20), np.full(20, 2.0)]
        turn2 = arc(2.0, math.pi / 2, n, phase=math.pi / 2, centre=(-4.0, 0.0))
        u = np.vstack([one, straight[1:], turn2[1:]])
        assert inflection_points(u, curve=True) == 2
    # as a polyline every sample of the arc would count
    assert inflection_points(arc(2.0, math.pi / 2, 50)) == 48


def test_curve_turn_count_is_density_independent_for_gentle_curves():
    # radius 800 m: 1.25e-3 1/m, above the 1e-3 threshold; per-sample heading changes range
    # from 6e-6 rad (5 mm samples) to 2.5e-3 rad (2 m samples): any angle threshold would
    # flip somewhere in between, the curvature threshold does not
    for step in (0.005, 0.1, 2.0):
        n = int(round(200.0 / step)) + 1
        assert inflection_points(arc(800.0, 200.0 / 800.0, n), curve=True) == 1
    # a 2 km radius (5e-4 1/m) is straight on
    assert inflection_points(arc(2000.0, 0.1, 2001), curve=True) == 0


def test_curve_turn_count_survives_a_far_origin_and_tiny_scale():
    # a grid at 0.1 mm cells with its origin 100 km away: a straight run of curve samples wobbles
    # by rounding noise (~1e-11 m over 2.5e-5 m chords), which used to count as dozens of turns
    from ompl_improved_astar.smoothing import smooth

    far = np.array([1e5, -1e5])
    line = smooth(far + [[0.5e-4, 0.5e-4], [9.5e-4, 9.5e-4]], lambda p, q: True, 2.5e-5).points
    assert len(line) > 40
    assert inflection_points(line, curve=True) == 0
    # real turns are still counted, at any scale
    left = arc(2.0, math.pi / 2, 200, phase=-math.pi / 2, centre=(0.0, 2.0))
    right = arc(2.0, -math.pi / 2, 200, phase=math.pi / 2, centre=(4.0, 2.0))
    s = np.vstack([left, right[1:]])
    assert inflection_points(far + 1e-4 * s, curve=True, min_curvature=1e-3) == 2


def test_near_duplicate_points_do_not_create_turns():
    p = arc(2.0, np.pi / 2, 100)
    q = np.insert(p, 50, p[50] + [1e-13, -1e-13], axis=0)
    assert inflection_points(q, curve=True) == inflection_points(p, curve=True) == 1
    assert turning_angle(q) == pytest.approx(turning_angle(p), abs=1e-9)
    assert smoothness(q) == pytest.approx(smoothness(p), rel=1e-6)


def test_min_clearance_exact_and_optional():
    occ = np.zeros((10, 10), bool)
    occ[5, 5] = True  # square [5, 6] x [5, 6]
    grid = OccupancyGrid(occ)
    ch = GridSegmentChecker(grid)
    assert min_clearance([[0.5, 5.5], [3.0, 5.5]], ch) == pytest.approx(2.0)
    assert min_clearance([[3.0, 3.0], [3.0, 9.0], [9.0, 9.0]], ch) == pytest.approx(2.0)
    assert min_clearance([[2.0, 2.0], [9.0, 9.0]], ch) == pytest.approx(0.0)
    assert min_clearance([[0.5, 0.5], [1.5, 0.5]], lambda p, q: True) is None
    # far from every obstacle: the growing cap still gives the exact value
    big = np.zeros((200, 200), bool)
    big[199, 199] = True
    d = min_clearance([[0.5, 0.5], [100.0, 0.5]], GridSegmentChecker(OccupancyGrid(big)))
    assert d == pytest.approx(math.hypot(199 - 100.0, 199 - 0.5))


def test_min_clearance_without_obstacles_is_unbounded_not_a_cap():
    # no obstacle cell: the clearance is unbounded (it used to report the search cap, e.g. 16 m)
    for shape, res in (((1, 5), 1.0), ((5, 1), 0.05), ((4, 4), 1e4)):
        grid = OccupancyGrid(np.zeros(shape, bool), resolution=res)
        mid = grid.cell_to_world((0, 0))
        assert min_clearance([mid, mid], GridSegmentChecker(grid)) is None
        assert path_metrics([mid, mid], GridSegmentChecker(grid))["min_clearance"] is None

    class Unbounded:  # e.g. an FCL world without obstacles reports inf
        def __call__(self, p, q):
            return True

        def clearance(self, points):
            return np.full(max(len(points) - 1, 1), math.inf)

    m = path_metrics([[0.0, 0.0], [1.0, 0.0]], Unbounded())
    assert m["min_clearance"] is None
    json.dumps(m, allow_nan=False)


def test_path_metrics_keys_and_json():
    p = [[0, 0], [2, 0], [2, 2]]
    m = path_metrics(p)
    assert set(m) == {"length", "inflection_points", "turning_angle", "smoothness", "max_curvature"}
    grid = OccupancyGrid(np.zeros((4, 4), bool))
    m = path_metrics(np.array(p) + 0.5, GridSegmentChecker(grid))
    assert "min_clearance" in m
    json.dumps(m, allow_nan=False)
    assert isinstance(m["inflection_points"], int)


@pytest.mark.parametrize(
    "bad, match",
    [
        ([[0, 0], [np.nan, 1]], r"`points`.*index 1"),
        ([[0, 0], [np.inf, 1]], r"`points`.*index 1"),
        ([[0, 0, 0]], r"`points`.*shape \(1, 3\)"),
        ("abc", r"`points`"),
    ],
)
def test_bad_points(bad, match):
    with pytest.raises(InputError, match=match):
        path_length(bad)


def test_bad_parameters():
    with pytest.raises(InputError, match=r"`tol_deg`.*-1"):
        inflection_points([[0, 0], [1, 0]], tol_deg=-1)
    with pytest.raises(InputError, match=r"`spacing`.*0"):
        smoothness([[0, 0], [1, 0], [1, 1]], spacing=0)
    with pytest.raises(InputError, match=r"`spacing`.*nan"):
        path_metrics([[0, 0], [1, 0], [1, 1]], spacing=float("nan"))


# -- the compiled vertex reduction against the Python definition --------------------------------
#
# metrics._dedup / metrics._reduce run in the compiled core (_core.dedup_indices /
# _core.reduce_indices). These are the Python loops they replaced, kept as the definition the
# compiled rule must match exactly (same libm atan2 / remainder; hypot: the NumPy fast path's).


def _dedup_reference(p):
    if len(p) < 2:
        return p
    eps = 1e-9 * max(1.0, float(np.max(np.ptp(p, axis=0))))
    step = np.hypot(*np.diff(p, axis=0).T)
    if np.all(step > eps):
        return p
    kept = [0]
    for i in range(1, len(p)):
        if math.hypot(*(p[i] - p[kept[-1]])) > eps:
            kept.append(i)
    if kept[-1] != len(p) - 1:
        if len(kept) > 1:
            kept[-1] = len(p) - 1
        else:
            kept.append(len(p) - 1)
    return p[kept]


def _reduce_reference(p, tol_rad, shortcut=True):
    p = _dedup_reference(p)
    if len(p) < 3:
        return p
    if shortcut:  # the old NumPy shortcut: every vertex turns (wrapped by angle(exp(1j x)))
        seg = np.diff(p, axis=0)
        heading = np.arctan2(seg[:, 1], seg[:, 0])
        dtheta = np.angle(np.exp(1j * np.diff(heading)))
        if np.all(np.abs(dtheta) > tol_rad):
            return p
    kept = [p[0]]
    for i in range(1, len(p) - 1):
        a, b, c = kept[-1], p[i], p[i + 1]
        h1 = math.atan2(b[1] - a[1], b[0] - a[0])
        h2 = math.atan2(c[1] - b[1], c[0] - b[0])
        if abs(math.remainder(h2 - h1, 2.0 * math.pi)) > tol_rad:
            kept.append(b)
    kept.append(p[-1])
    return np.array(kept)


#: tolerances the compiled reduction is compared at (rad): 0, below and at the default, coarse
REDUCE_TOLS = (0.0, 1e-12, math.radians(1e-3), math.radians(0.5), math.radians(5.0))


def _assert_reduction_matches(p, tols=REDUCE_TOLS):
    from ompl_improved_astar.metrics import _dedup, _reduce, as_path

    p = as_path(p, min_points=1)
    want = _dedup_reference(p)
    assert np.array_equal(_dedup(p), want), "dedup differs from the Python definition"
    for tol in tols:
        got = _reduce(p, tol)
        # the loop; and with the old NumPy shortcut too, except at tol 0: its wrap leaves rounding noise
        # (a heading flip from -pi to pi turns by ~2e-16 there, by exactly 0 in the loop)
        for shortcut in (False, True) if tol > 0.0 else (False,):
            want = _reduce_reference(p, tol, shortcut)
            assert got.shape == want.shape, (f"tol {tol}: {len(got)} vertices kept, "
                                             f"the definition keeps {len(want)}")
            assert np.array_equal(got, want), f"tol {tol}: other vertices kept than the definition's"


def _random_path(rng, n):
    """Random walk mixing the cases of the rules: near-duplicates, collinear runs, slow turns."""
    pts = [rng.uniform(-50.0, 50.0, 2)]
    while len(pts) < n:
        kind = rng.integers(6)
        last = pts[-1]
        if kind == 0:  # exact and near duplicates (around the 1e-9 relative eps of a ~100 m extent)
            for _ in range(rng.integers(1, 4)):
                pts.append(last + rng.choice([0.0, 1e-8, 5e-8, 2e-7, 1e-6]) * rng.normal(size=2))
        elif kind == 1:  # a collinear run, axis-aligned or diagonal (exact zero turns) or any direction
            d = rng.choice([np.array([1.0, 0.0]), np.array([0.0, -1.0]), np.array([1.0, 1.0]),
                            rng.normal(size=2)])
            for t in np.cumsum(rng.uniform(0.01, 1.0, rng.integers(2, 8))):
                pts.append(last + t * d)
        elif kind == 2:  # a slow turn: each vertex below the tolerance, the sum above it
            step, h0 = rng.uniform(0.01, 0.5), rng.uniform(-math.pi, math.pi)
            dh = rng.choice([1e-7, 5e-6, 1.5e-5, 1e-4, 5e-3]) * rng.choice([-1, 1])
            for j in range(rng.integers(3, 40)):
                h = h0 + j * dh
                pts.append(pts[-1] + step * np.array([math.cos(h), math.sin(h)]))
        elif kind == 3:  # grid moves (cell centres: 0, 45, 90, 135, 180 degree turns)
            for _ in range(rng.integers(1, 6)):
                pts.append(pts[-1] + rng.integers(-1, 2, 2).astype(float))
        elif kind == 4:  # a reversal (turn of pi) and a return onto an earlier point
            pts.append(pts[-2] if len(pts) > 1 else last + 1.0)
        else:
            pts.append(last + rng.normal(scale=rng.choice([0.001, 1.0, 10.0]), size=2))
    return np.array(pts[:n])


def test_compiled_reduction_matches_the_python_definition_on_random_paths():
    rng = np.random.default_rng(20261224)
    for n in [1, 2, 3, 4, 5, 8, 20] * 20 + [200, 1000, 5000]:
        _assert_reduction_matches(_random_path(rng, n))


def test_compiled_reduction_matches_on_edge_cases():
    eps_pt = [0.0, 1e-9]  # exactly eps from the origin with an extent < 1 m: a duplicate
    cases = [
        [[0.0, 0.0]],
        [[0.0, 0.0], [0.0, 0.0]],
        [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]],
        [[0.0, 0.0], eps_pt, [0.5, 0.0]],
        [[0.0, 0.0], [0.5, 0.0], [0.5, 1e-10]],  # the end within eps of its predecessor
        [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]],  # exactly collinear: 0 turns
        [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [1.0, 0.0]],  # back and forth
        [[-1.0, 0.0], [0.0, 0.0], [-1.0, -0.0], [-2.0, 1e-300]],  # headings near +-pi, signed zeros
        [[1e5, -1e5], [1e5 + 1e-4, -1e5], [1e5 + 2e-4, -1e5 + 1e-16]],  # far origin, tiny steps
    ]
    for c in cases:
        _assert_reduction_matches(np.array(c, dtype=np.float64))
    # arcs turning less than the tolerance per vertex: the turn accumulates from the last kept one
    for n in (10, 101, 2001):
        _assert_reduction_matches(arc(10.0, math.pi / 2, n))
        _assert_reduction_matches(arc(1e3, 1e-2, n, centre=(-3e4, 7e4)))


def _near_tolerance_paths(rng, tol, count):
    """Paths whose vertices turn by tol (from the last kept one) give or take a few ulps up to a
    relative 1e-9: the turn tests the compiled reduction decides from cross / dot products
    (away from tol) and the ones it leaves to atan2 (at tol), at every heading and scale."""
    paths = []
    offsets = np.concatenate([[0.0], np.geomspace(1e-17, 1e-9, 40)])
    for _ in range(count):
        scale = float(rng.choice([1e-3, 1.0, 300.0]))
        origin = rng.uniform(-1e3, 1e3, 2) * float(rng.choice([0.0, 1.0, 1e3]))
        h = rng.uniform(-math.pi, math.pi)
        pts = [origin]
        for _ in range(int(rng.integers(2, 30))):
            step = scale * rng.uniform(0.1, 2.0)
            pts.append(pts[-1] + step * np.array([math.cos(h), math.sin(h)]))
            rel = float(rng.choice(offsets)) * float(rng.choice([-1.0, 1.0]))
            absolute = float(rng.choice([0.0, 1e-13, 2e-13, 1e-12])) * float(rng.choice([-1.0, 1.0]))
            h += float(rng.choice([-1.0, 1.0])) * (tol * (1.0 + rel) + absolute)
        pts.append(pts[-1] + scale * np.array([math.cos(h), math.sin(h)]))
        paths.append(np.array(pts))
    return paths


def test_compiled_reduction_matches_near_the_tolerance():
    # the compiled reduction decides most turns from the chords' cross and dot products and
    # asks atan2 only within a margin of tol: the same vertices as the atan2 loop everywhere
    rng = np.random.default_rng(20261225)
    for tol in (1e-12, math.radians(1e-3), math.radians(0.5), 0.3, 0.99, 1.2, 3.0):
        for p in _near_tolerance_paths(rng, tol, 120):
            _assert_reduction_matches(p, tols=(tol,))


@pytest.mark.parametrize("pruning", ["paper", "repeat", "taut"])
def test_compiled_reduction_matches_on_pipeline_outputs(pruning):
    from ompl_improved_astar.metrics import _densify
    from ompl_improved_astar.pipeline import plan

    grid = OccupancyGrid.load(MAPS / "paper40.map")
    rng = np.random.default_rng(7)
    free = np.argwhere(~grid.occupied)
    queries = [((1.5, 1.5), (38.5, 38.5), False)]
    queries += [(tuple(free[i][::-1]), tuple(free[j][::-1]), True) for i, j in rng.integers(len(free), size=(6, 2))]
    seen = 0
    for s, g, cells in queries:
        r = plan(grid, s, g, cells=cells, pruning=pruning, shortest=True)
        for stage in r.stages.values():
            if len(stage.points):
                seen += 1
                _assert_reduction_matches(stage.points)
                if len(stage.points) >= 3:
                    _assert_reduction_matches(_densify(np.asarray(stage.points), 0.25 * grid.resolution))
    assert seen >= 4 * len(queries) - 8  # a query between disconnected cells has one empty stage


@pytest.mark.parametrize("name", ["64room_005", "Paris_1_256"])
def test_compiled_reduction_matches_on_movingai_outputs(name):
    from ompl_improved_astar.io.scenarios import read_scenarios
    from ompl_improved_astar.metrics import _densify
    from ompl_improved_astar.pipeline import plan

    grid = OccupancyGrid.from_movingai(movingai(f"{name}.map"))
    longest = sorted(read_scenarios(movingai(f"{name}.map.scen")), key=lambda s: (s.optimal_length, s.index))[-3:]
    for sc in longest:
        r = plan(grid, sc.start, sc.goal, cells=True)
        assert set(r.stages) == {"astar", "improved", "smoothed"}
        for stage in r.stages.values():
            _assert_reduction_matches(stage.points)
            _assert_reduction_matches(_densify(np.asarray(stage.points), 0.25 * grid.resolution))
        curve = r.stages["smoothed"].points
        assert inflection_points(curve, curve=True) == _curve_turns_reference(np.asarray(curve), 1e-3)


def test_min_clearance_coarse_to_fine_equals_the_plain_pass():
    # GridSegmentChecker.min_clearance bounds the search with a first pass over spread segments;
    # the value must be the plain pass's (and the minimum of the per-segment clearances)
    from ompl_improved_astar import _core

    rng = np.random.default_rng(99)
    checked = 0
    for density in (0.0005, 0.01, 0.2):
        occ = random_occupancy(rng, 120, 150, density=density, block=int(rng.integers(1, 4)))
        occ[0, 0] = True  # at least one obstacle
        u8 = np.ascontiguousarray(occ, dtype=np.uint8)
        los = _core.LineOfSight(u8)
        for n in (1, 2, 3, 128, 129, 130, 700, 3000):
            if rng.random() < 0.5:  # a smooth curve through (mostly) open space
                t = np.linspace(0.0, 1.0, n)
                c = rng.uniform([10, 10], [140, 110])
                pts = np.c_[c[0] + 60 * t * np.cos(7 * t), c[1] + 40 * np.sin(5 * t + rng.uniform(0, 6))]
            else:
                pts = np.cumsum(rng.normal(scale=rng.choice([0.05, 1.0]), size=(n, 2)), axis=0) + [75, 60]
            pts = np.ascontiguousarray(pts)
            for border in (False, True):
                for cap in (300.0, 3.0):
                    want = _core.polyline_min_clearance(u8, pts, cap, border)
                    got = _core.path_min_clearance(u8, pts, cap, border)
                    assert got == want, (density, n, border, cap)
                    assert _core.path_min_clearance_los(los, pts, cap, border) == want, (density, n, border, cap)
                    per_segment = np.asarray(_core.polyline_clearance(u8, pts, cap, border))
                    assert got == np.min(per_segment)
                    checked += 1
    assert checked == 3 * 8 * 4


def _point_square_reference(x, y, c, r):
    """Distance from the points (x, y) to the squares [c, c+1] x [r, r+1]."""
    ddx = np.maximum(np.maximum(c - x, 0.0), x - (c + 1.0))
    ddy = np.maximum(np.maximum(r - y, 0.0), y - (r + 1.0))
    return np.sqrt(ddx * ddx + ddy * ddy)


def _point_segment_reference(px, py, x0, y0, dx, dy, l2):
    """Distance from the points (px, py) to the segments (x0, y0) + t (dx, dy), t in [0, 1]."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(l2 > 0, ((px - x0) * dx + (py - y0) * dy) / l2, 0.0)
    t = np.clip(t, 0.0, 1.0)
    ex, ey = x0 + t * dx - px, y0 + t * dy - py
    return np.sqrt(ex * ex + ey * ey)


def _clearance_reference(occ, pts, border):
    """
    The clearance (cells, uncapped) of every segment of the polyline pts (one point: that
    point's), by brute force over every obstacle square, evaluated as the definition: 0 where
    the closed segment meets the closed square (Liang-Barsky), else the smallest of the
    endpoints' distances to the square and the square's corners' distances to the segment,
    each its own root. With border, the outside cells count: a pad of them as wide as half
    the grid's shorter side (plus a margin): a point within 2 cells of the grid is nearer
    than that to an outside cell. No swath, no bound, no ring search.
    """
    rows, cols = occ.shape
    r, c = np.nonzero(occ)
    if border:
        pad = min(rows, cols) // 2 + 4
        rr, cc = np.mgrid[-pad:rows + pad, -pad:cols + pad]
        outside = (rr < 0) | (rr >= rows) | (cc < 0) | (cc >= cols)
        r, c = np.r_[r, rr[outside]], np.r_[c, cc[outside]]
    if len(r) == 0:
        return np.full(max(len(pts) - 1, 1), np.inf)
    c, r = c.astype(np.float64)[None, :], r.astype(np.float64)[None, :]
    a = pts[:-1] if len(pts) > 1 else pts
    b = pts[1:] if len(pts) > 1 else pts
    out = []
    for k in range(0, len(a), 64):  # segments x squares, in chunks
        x0, y0 = a[k:k + 64, :1], a[k:k + 64, 1:]
        x1, y1 = b[k:k + 64, :1], b[k:k + 64, 1:]
        dx, dy = x1 - x0, y1 - y0
        l2 = dx * dx + dy * dy
        t0, t1 = np.zeros(c.shape), np.ones(c.shape)
        meets = np.ones((len(x0), c.shape[1]), bool)
        for pi, qi in ((-dx, x0 - c), (dx, c + 1.0 - x0), (-dy, y0 - r), (dy, r + 1.0 - y0)):
            with np.errstate(divide="ignore", invalid="ignore"):
                t = qi / pi
            t0 = np.where(pi < 0.0, np.maximum(t0, t), t0)
            t1 = np.where(pi > 0.0, np.minimum(t1, t), t1)
            meets &= np.where(pi == 0.0, qi >= 0.0, t0 <= t1)
        d = np.minimum(_point_square_reference(x0, y0, c, r), _point_square_reference(x1, y1, c, r))
        for px, py in ((c, r), (c + 1.0, r), (c, r + 1.0), (c + 1.0, r + 1.0)):
            d = np.minimum(d, _point_segment_reference(px, py, x0, y0, dx, dy, l2))
        out.append(np.min(np.where(meets, 0.0, d), axis=1))
    return np.concatenate(out)


def _check_clearance_against_reference(occ, pts, border, caps, label):
    """polyline_clearance per segment, polyline_min_clearance and path_min_clearance (the
    metric) equal the brute-force reference capped at each cap, exactly. Returns the
    uncapped reference."""
    from ompl_improved_astar import _core

    u8 = np.ascontiguousarray(occ, dtype=np.uint8)
    pts = np.ascontiguousarray(pts, dtype=np.float64)
    ref = _clearance_reference(occ, pts, border)
    for cap in caps:
        want = np.minimum(ref, cap)
        got = np.asarray(_core.polyline_clearance(u8, pts, cap, border))
        bad = np.flatnonzero(got != want)
        assert len(bad) == 0, (label, border, cap, bad[:5], got[bad[:5]], want[bad[:5]])
        assert _core.polyline_min_clearance(u8, pts, cap, border) == np.min(want), (label, border, cap)
        assert _core.path_min_clearance(u8, pts, cap, border) == np.min(want), (label, border, cap)
        # with the summed-area table (the line of sight's): the boxes it skips hold no nearer square
        los = _core.LineOfSight(u8)
        assert _core.path_min_clearance_los(los, pts, cap, border) == np.min(want), (label, border, cap)
    return ref


def _clearance_test_paths(rng, rows, cols):
    """(label, points in cell units) of the shapes the metric meets: short-step walks (smoothed
    curves), long segments (pruned paths), cell-centre 8-connected steps (search paths),
    vertices on grid lines and corners, curves grazing a grid line from either side by 0 or
    1e-13, and single points, all within 2 cells of the grid."""
    lo, hi = np.array([-2.0, -2.0]), np.array([cols + 2.0, rows + 2.0])
    yield "walk", np.clip(np.cumsum(rng.normal(scale=rng.choice([0.05, 0.3]), size=(200, 2)), axis=0)
                          + rng.uniform([0, 0], [cols, rows]), lo, hi)
    yield "long", rng.uniform(lo, hi, size=(int(rng.integers(2, 12)), 2))
    steps = rng.integers(-1, 2, size=(200, 2))
    cells = np.clip(np.cumsum(steps, axis=0) + rng.integers([0, 0], [cols, rows]), [0, 0], [cols - 1, rows - 1])
    yield "cells", cells + 0.5
    yield "lattice", rng.integers([-2, -2], [cols + 3, rows + 3], size=(60, 2)) * rng.choice([1.0, 0.5])
    t = np.linspace(0.0, 1.0, 250)
    for off in (0.0, 1e-13, -1e-13):
        y = float(rng.integers(1, rows)) + off
        x = 1.0 + (cols - 2.0) * t
        # touches y at the samples where the cosine is 1 (and, with off, just above/below)
        yield f"graze{off:+g}", np.c_[x, y + rng.choice([0.5, 2.0]) * (1.0 - np.cos(2 * np.pi * 5 * t))]
        yield f"graze-under{off:+g}", np.c_[x, y - 0.7 * (1.0 - np.cos(2 * np.pi * 3 * t))]
    yield "point", rng.uniform(lo, hi, size=(1, 2))
    yield "corner point", np.array([[float(rng.integers(0, cols)), float(rng.integers(0, rows))]])


@pytest.mark.parametrize("border", [False, True])
def test_clearance_equals_the_brute_force_reference_exactly(border):
    # the compiled search (swath, lower-bound skips, endpoint rings shared and skipped under a
    # bound) must give the value of the definition over every obstacle square, bit for bit
    rng = np.random.default_rng(2024 + border)
    shapes, values = 0, []
    for density, block in ((0.0, 1), (0.003, 1), (0.05, 1), (0.15, 2), (0.3, 1), (0.45, 3)):
        rows, cols = int(rng.integers(14, 24)), int(rng.integers(16, 30))
        occ = random_occupancy(rng, rows, cols, density=density, block=block)
        for label, pts in _clearance_test_paths(rng, rows, cols):
            cap = float(2 * max(rows, cols))  # GridSegmentChecker's cap when max_dist is inf
            values.append(_check_clearance_against_reference(occ, pts, border, (cap, 3.0, 1.0, 0.5, 0.3), label))
            shapes += 1
    assert shapes == 6 * 12
    v = np.concatenate(values)
    # the cases were met: touching (0), below the smallest cap, between caps, beyond the largest
    # finite search (or no obstacle at all without border)
    assert np.count_nonzero(v == 0.0) > 100
    for lo, hi in ((0.0, 0.3), (0.3, 0.5), (0.5, 1.0), (1.0, 3.0), (3.0, np.inf)):
        assert np.count_nonzero((v > lo) & (v < hi)) > 50, (lo, hi)


def test_clearance_at_large_coordinates_equals_the_reference_exactly():
    # the lower-bound skips allow for rounding relative to the coordinates' magnitude: a long,
    # thin grid puts the paths at x ~ 1e3, where an ulp is ~1e-13 cells
    rng = np.random.default_rng(7)
    for density in (0.02, 0.1):
        occ = random_occupancy(rng, 5, 6000, density=density)
        for label, pts in _clearance_test_paths(rng, 5, 6000):
            pts = pts.copy()
            if label not in ("long", "lattice") and not label.startswith("graze"):
                pts[:, 0] = pts[:, 0] - pts[:, 0].min() + rng.uniform(1000, 5000)  # one spot, far along
            _check_clearance_against_reference(occ, pts, False, (12000.0, 2.0, 0.5), label)


def test_clearance_of_maze_paths_equals_the_reference_exactly():
    # a crop of the 1-cell-corridor maze: the search path's clearance is 0.5 on every segment
    # (ties between both walls), the pruned and smoothed paths touch the corners
    grid = OccupancyGrid.from_movingai(movingai("maze512-1-0.map"))
    occ = grid.occupied[:72, :72].copy()
    crop = OccupancyGrid(occ)
    from scipy import ndimage

    labels, _ = ndimage.label(~occ)  # 4-connected: reachable by the 8-connected search too
    largest = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    free = np.argwhere(labels == largest)
    (r0, c0), (r1, c1) = free[0], free[-1]
    r = plan(crop, (int(c0), int(r0)), (int(c1), int(r1)), cells=True)
    assert r.found
    for name, stage in r.stages.items():
        pts = crop.world_to_grid_units(stage.points)
        assert len(pts) > 20, name
        ref = _check_clearance_against_reference(occ, pts, False, (144.0, 0.5, 0.25), name)
        # the checker on a grid at the origin with 1 m cells passes the points through unconverted
        assert GridSegmentChecker(crop).min_clearance(stage.points) == np.min(ref)
        assert np.array_equal(GridSegmentChecker(crop).clearance(stage.points), ref)
        if name == "astar":
            assert np.all(ref == 0.5)
        else:
            assert np.min(ref) < 0.5


def _curve_turn_values(p):
    """The definition's heading changes (wrapped by angle(exp(1j x))) and mean chords of a
    deduplicated curve (for inflection_points(curve=True))."""
    seg = np.diff(p, axis=0)
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    d = np.angle(np.exp(1j * np.diff(heading)))
    lens = np.hypot(seg[:, 0], seg[:, 1])
    return d, 0.5 * (lens[:-1] + lens[1:])


_NOISE_COEF_REFERENCE = 64.0 * np.finfo(np.float64).eps  # the definition's 64 ulps


def _curve_turns_reference(p, kmin, noise_coef=_NOISE_COEF_REFERENCE):
    """inflection_points(curve=True) as defined (the noise scale noise_coef * max |x|)."""
    p = _dedup_reference(p)
    if len(p) < 3:
        return 0
    d, lbar = _curve_turn_values(p)
    kappa = d / lbar
    noise = noise_coef * float(np.max(np.abs(p))) / lbar
    kappa = np.where(np.abs(d) > noise, kappa, 0.0)
    sign = np.where(kappa > kmin, 1, np.where(kappa < -kmin, -1, 0))
    starts = (sign != 0) & np.concatenate([[True], sign[1:] != sign[:-1]])
    return int(np.count_nonzero(starts))


def _wiggly_curve(rng, n):
    """Samples of a curve mixing arcs, straight runs, S-bends, reversals and heading wiggles
    across the +-pi cut (moving towards -x)."""
    kind = rng.integers(5)
    t = np.linspace(0.0, 1.0, n)
    if kind == 0:  # heading ~pi with tiny wiggles: the changes wrap across the cut
        return np.c_[-t * 10.0, rng.choice([1e-9, 1e-6, 1e-3]) * np.sin(rng.uniform(5, 200) * t)]
    if kind == 1:  # arcs of random radii and directions, with straight runs between
        h = np.cumsum(rng.choice([0.0, 1e-4, -1e-4, 0.05, -0.05], size=n) * (rng.random(n) < 0.3))
        return np.cumsum(np.c_[np.cos(h), np.sin(h)] * 0.25, axis=0)
    if kind == 2:  # reversals (turns of pi) and returns
        pts = np.cumsum(rng.normal(size=(n, 2)), axis=0)
        pts[1::7] = pts[0::7][: len(pts[1::7])]
        return pts
    if kind == 3:  # a gentle random walk at a large offset (rounding noise near the threshold)
        h = np.cumsum(rng.normal(scale=1e-3, size=n))
        return 1e4 + np.cumsum(np.c_[np.cos(h), np.sin(h)] * 0.01, axis=0)
    return np.cumsum(rng.normal(scale=rng.choice([1e-3, 1.0]), size=(n, 2)), axis=0)


def test_curve_turn_count_matches_the_definition():
    # _curve_turns wraps the heading changes cheaply and falls back to the definition's wrap
    # where that could decide a test: the count must be the definition's on every curve
    from ompl_improved_astar.metrics import _curve_turns, as_path

    rng = np.random.default_rng(4242)
    for _ in range(300):
        p = as_path(_wiggly_curve(rng, int(rng.integers(3, 400))))
        for kmin in (0.0, 1e-3, 0.05, 1.0):
            assert _curve_turns(p, kmin) == _curve_turns_reference(p, kmin), kmin
    grid = OccupancyGrid.load(MAPS / "paper40.map")
    for pruning in ("paper", "taut"):
        from ompl_improved_astar.pipeline import plan

        p = plan(grid, (1.5, 1.5), (38.5, 38.5), pruning=pruning).stages["smoothed"].points
        for kmin in (1e-3, 0.1):
            assert inflection_points(p, curve=True, min_curvature=kmin) == _curve_turns_reference(p, kmin)


def _near_threshold_curve(rng, n, kmin):
    """A polyline of chords of length ~1 whose heading changes sit at a threshold to the last
    bits: kmin * lbar (curvature kmin), the noise floor, +-pi (reversals), exactly 0 (straight
    runs) or a zigzag, each run a few samples long, at a random offset and orientation."""
    length = rng.choice([0.01, 0.25, 1.0, 7.0])
    dh = np.empty(n - 2)
    i = 0
    while i < len(dh):
        k = min(int(rng.integers(1, 8)), len(dh) - i)
        kind = rng.integers(6)
        rel = rng.choice([0.0, 1e-16, -1e-16, 1e-15, -1e-15, 1e-13, -1e-13, 1e-9], size=k)
        sgn = rng.choice([-1.0, 1.0])
        if kind == 0:  # curvature kmin to the last bits
            dh[i:i + k] = sgn * kmin * length * (1.0 + rel)
        elif kind == 1:  # reversals: turns of ~pi either way
            dh[i:i + k] = rng.choice([-1.0, 1.0], size=k) * (np.pi - np.abs(rel) * rng.choice([0.0, 1.0, 1e6]))
        elif kind == 2:  # straight
            dh[i:i + k] = 0.0
        elif kind == 3:  # zigzag of alternating turns
            dh[i:i + k] = sgn * rng.uniform(1e-3, 1.0) * (-1.0) ** np.arange(k)
        elif kind == 4:  # at the noise floor (64 ulps of ~|x| per chord)
            dh[i:i + k] = sgn * 64.0 * np.finfo(np.float64).eps * 1e3 / length * (1.0 + rel * 1e3)
        else:  # a plain turn
            dh[i:i + k] = sgn * rng.uniform(0.0, 3.0)
        i += k
    h = rng.uniform(-np.pi, np.pi) + np.concatenate([[0.0], np.cumsum(dh)])
    steps = length * np.c_[np.cos(h), np.sin(h)]
    return rng.choice([0.0, 1e3]) + np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])


def test_compiled_curve_turn_count_is_the_definitions():
    # _core.curve_turns counts with libm's atan2 / hypot and a +-2 pi wrap (NumPy's arctan2
    # differs in the last bit): it must give the definition's count wherever it decides, and
    # say undecided (-1) wherever those bits could matter; _curve_turns then counts in NumPy.
    # The thresholds are put on the definition's own values (kmin = |d| / lbar of a sample,
    # the noise floor at |d| of another, nudged by a few ulps), so the last bits do decide.
    from ompl_improved_astar import _core
    from ompl_improved_astar.metrics import _NOISE_COEF, _curve_turns, _curve_turns_numpy, as_path

    rng = np.random.default_rng(20261224)
    decided = undecided = 0
    for trial in range(1500):
        n = int(rng.integers(3, 300))
        kmin = float(rng.choice([0.0, 1e-3, 0.05, 1.0]))
        raw = _near_threshold_curve(rng, n, kmin if kmin > 0 else 1e-3) if trial % 3 else _wiggly_curve(rng, n)
        p = as_path(raw)
        coef = _NOISE_COEF
        q = _dedup_reference(p)
        if len(q) >= 3 and trial % 2:
            d, lbar = _curve_turn_values(q)
            rel = rng.choice([0.0, 2e-16, -2e-16, 1e-15, -1e-15, 1e-14, -1e-14], size=2)
            j, k = rng.integers(len(d), size=2)
            kmin = float(abs(d[j]) / lbar[j] * (1.0 + rel[0]))
            if trial % 4 == 1:
                coef = float(abs(d[k]) * lbar[k] / np.max(np.abs(q)) * (1.0 + rel[1]))
        ref = _curve_turns_reference(p, kmin, coef)
        got = _core.curve_turns(p, coef, kmin)
        if got >= 0:
            decided += 1
            assert got == ref, (trial, kmin, coef)
        else:
            undecided += 1
        if coef == _NOISE_COEF:
            assert _curve_turns(p, kmin) == _curve_turns_numpy(p, kmin) == ref, (trial, kmin)
    # both paths run: many curves are decided by the core, the near-threshold ones are not
    assert decided > 200 and undecided > 300, (decided, undecided)

    from ompl_improved_astar.pipeline import plan

    grid = OccupancyGrid.load(MAPS / "paper40.map")
    curves = [plan(grid, (1.5, 1.5), (38.5, 38.5), pruning=pr).stages["smoothed"].points for pr in ("paper", "taut")]
    big = OccupancyGrid.from_movingai(movingai("64room_005.map"))
    from ompl_improved_astar.io.scenarios import read_scenarios

    for sc in sorted(read_scenarios(movingai("64room_005.map.scen")), key=lambda s: (s.optimal_length, s.index))[-3:]:
        curves.append(plan(big, sc.start, sc.goal, cells=True).stages["smoothed"].points)
    for c in curves:
        p = as_path(c)
        for kmin in (1e-3, 0.1):
            # the pipeline's curves are decided by the core (no NumPy fallback on the hot path)
            assert _core.curve_turns(p, _NOISE_COEF, kmin) == _curve_turns_reference(p, kmin) >= 0


def _densify_reference(p, spacing):
    """metrics._densify as it was written in NumPy (the definition the compiled one matches)."""
    seg = np.diff(p, axis=0)
    lens = np.hypot(seg[:, 0], seg[:, 1])
    parts = np.maximum(1, np.ceil(lens / spacing - 1e-6).astype(np.int64))
    if np.all(parts == 1):
        return p
    idx = np.repeat(np.arange(len(seg)), parts)
    frac = np.arange(len(idx)) - np.repeat(np.cumsum(parts) - parts, parts)
    t = (frac / np.repeat(parts, parts))[:, None]
    return np.vstack([p[idx] + t * seg[idx], p[-1:]])


def test_compiled_densify_is_bit_identical_to_the_numpy_expression():
    from ompl_improved_astar.metrics import _densify, as_path

    rng = np.random.default_rng(31)
    grid = OccupancyGrid.load(MAPS / "paper40.map")
    paths = [_random_path(rng, int(n)) for n in rng.integers(2, 300, 40)]
    paths += [arc(3.0, 2.0, 50), np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 2.0]])]
    r = plan(grid, (1.5, 1.5), (38.5, 38.5))
    paths += [st.points for st in r.stages.values()]
    for p in paths:
        p = as_path(p)
        for spacing in (0.01, 0.25, 0.3333, 1.0, 7.0, 1e3):
            want = _densify_reference(p, spacing)
            got = _densify(p, spacing)
            assert got.shape == want.shape
            assert np.array_equal(got, want), spacing
            if want is p:
                assert got is p  # nothing split: the same array (path_metrics reuses its turns then)


def test_densify_refuses_too_many_points():
    with pytest.raises(InputError, match=r"`spacing` 1e-09 m is too small for a path of 10 m"):
        smoothness([[0.0, 0.0], [10.0, 0.0], [10.0, 1e-3]], spacing=1e-9)


def _path_metrics_reference(p, spacing):
    """The float metrics as defined: every turn set from the full angle(exp(1j x)) wrap."""
    def turns(q):
        if len(q) < 3:
            return np.zeros(0), np.zeros(0)
        seg = np.diff(q, axis=0)
        d = np.angle(np.exp(1j * np.diff(np.arctan2(seg[:, 1], seg[:, 0]))))
        lens = np.hypot(seg[:, 0], seg[:, 1])
        return d, 0.5 * (lens[:-1] + lens[1:])

    q = _reduce_reference(p, math.radians(1e-3))
    d, _ = turns(q)
    b, lbar = turns(_densify_reference(q, spacing) if len(q) >= 3 else q)
    return {
        "length": float(np.sum(np.hypot(*np.diff(p, axis=0).T))),
        "inflection_points": len(d),
        "turning_angle": float(np.sum(np.abs(d))),
        "smoothness": float(np.sum(b * b / lbar)) if len(b) else 0.0,
        "max_curvature": float(np.max(np.abs(b) / lbar)) if len(b) else 0.0,
    }


def test_path_metrics_equal_the_definition_bit_for_bit():
    # the compiled reduction / resampling and the wrap of non-zero changes only give the same floats
    rng = np.random.default_rng(5)
    grid = OccupancyGrid.load(MAPS / "paper40.map")
    paths = [_random_path(rng, int(n)) for n in rng.integers(3, 200, 30)]
    for pruning in ("paper", "taut"):
        paths += [st.points for st in plan(grid, (1.5, 1.5), (38.5, 38.5), pruning=pruning).stages.values()]
    for p in paths:
        p = np.ascontiguousarray(p, dtype=np.float64)
        for spacing in (0.1, 0.25):
            got = path_metrics(p, spacing=spacing)
            assert got == _path_metrics_reference(p, spacing)


def test_tiny_heading_changes_are_their_own_wrap():
    # metrics._TINY: below it angle(exp(1j x)) is x itself (exp(1j x) == 1 + 1j x exactly, then
    # arctan2(x, 1) == x), which path_metrics uses instead of the complex exponential
    from ompl_improved_astar.metrics import _TINY, _wrapped

    rng = np.random.default_rng(8)
    mags = np.concatenate([np.exp2(rng.uniform(-1074.0, math.log2(_TINY), 400_000)),
                           np.nextafter(_TINY, 0.0) * (1.0 - rng.uniform(0.0, 1e-6, 1000)),
                           [5e-324, np.nextafter(_TINY, 0.0)]])
    x = mags * rng.choice([-1.0, 1.0], len(mags))
    assert np.all(np.abs(x) < _TINY)
    z = np.exp(1j * x)
    assert np.array_equal(z.real, np.ones_like(x)) and np.array_equal(z.imag, x)
    assert np.array_equal(np.angle(z), x)
    # and _wrapped, which evaluates only the others, gives the full expression's values
    mixed = np.concatenate([x[:2000], rng.uniform(-6.2, 6.2, 2000), np.zeros(50), -np.zeros(50)])
    rng.shuffle(mixed)
    assert np.array_equal(_wrapped(mixed), np.angle(np.exp(1j * mixed)))


def _tiny_turn_paths(rng, count):
    """Polylines whose vertices turn by amounts around metrics._TINY (and by 0), resampled finely:
    the turn changes on both sides of the threshold where path_metrics stops wrapping."""
    from ompl_improved_astar.metrics import _TINY

    paths = []
    for _ in range(count):
        h = rng.uniform(-math.pi, math.pi)
        pts = [rng.uniform(-100.0, 100.0, 2)]
        for _ in range(int(rng.integers(3, 40))):
            pts.append(pts[-1] + rng.uniform(0.05, 3.0) * np.array([math.cos(h), math.sin(h)]))
            h += float(rng.choice([0.0, 0.5, 0.99, 1.0, 1.01, 2.0, 1e3])) * _TINY * float(rng.choice([-1.0, 1.0]))
        paths.append(np.array(pts))
    return paths


def test_path_metrics_equal_the_definition_on_pipeline_outputs_and_tiny_turns():
    # path_metrics' compiled pass (MetricPass: metric_parts, turn_values): the wraps it takes from a tiny
    # change itself or from the reduced path's equal change at the same vertex give the floats of
    # the definition (every turn set wrapped in full)
    rng = np.random.default_rng(12)
    paths = _tiny_turn_paths(rng, 40)
    for name in ("64room_005", "Paris_1_256"):
        from ompl_improved_astar.io.scenarios import read_scenarios

        grid = OccupancyGrid.from_movingai(movingai(f"{name}.map"))
        longest = sorted(read_scenarios(movingai(f"{name}.map.scen")), key=lambda s: (s.optimal_length, s.index))
        for sc in longest[-2:]:
            for pruning in ("paper", "taut"):
                r = plan(grid, sc.start, sc.goal, cells=True, pruning=pruning)
                paths += [st_.points for st_ in r.stages.values()]
    for p in paths:
        p = np.ascontiguousarray(p, dtype=np.float64)
        for spacing in (0.05, 0.25, 1.0):
            assert path_metrics(p, spacing=spacing) == _path_metrics_reference(p, spacing)
        got = path_metrics(p)  # no resampling: the reduced path's turns
        want = _path_metrics_reference(p, 1e9)
        assert got == want


def test_hypot_of_an_axis_aligned_chord_is_its_length():
    # the core's metric_parts skips hypot for a chord with a zero component: |dx| or |dy| is the value
    rng = np.random.default_rng(9)
    x = np.exp2(rng.uniform(-1074.0, 1023.0, 200_000)) * rng.choice([-1.0, 1.0], 200_000)
    x = np.concatenate([x, [0.0, -0.0, 5e-324, np.finfo(np.float64).max]])
    for zero in (0.0, -0.0):
        assert np.array_equal(np.hypot(x, zero), np.abs(x))
        assert np.array_equal(np.hypot(zero, x), np.abs(x))


def test_arctan2_of_contiguous_rows_equals_that_of_columns():
    # path_metrics takes the headings of chords stored as (2, k) rows (contiguous), the definition
    # of (k, 2) columns (strided): NumPy's arctan2 must give the same value per element either way
    rng = np.random.default_rng(10)
    for k in list(range(1, 40)) + [127, 128, 129, 1000, 20_001]:
        a = rng.normal(size=(k, 2)) * np.exp2(rng.uniform(-30.0, 30.0, (k, 1)))
        a[rng.random(k) < 0.2, int(rng.integers(2))] = 0.0
        rows = np.ascontiguousarray(a.T)
        assert np.array_equal(np.arctan2(rows[1], rows[0]), np.arctan2(a[:, 1], a[:, 0])), k


def _metric_test_paths():
    rng = np.random.default_rng(14)
    grid = OccupancyGrid.load(MAPS / "paper40.map")
    paths = [_random_path(rng, int(n)) for n in rng.integers(3, 3000, 12)]
    for pruning in ("paper", "taut"):
        paths += [st_.points for st_ in plan(grid, (1.5, 1.5), (38.5, 38.5), pruning=pruning).stages.values()]
    return [np.ascontiguousarray(p, dtype=np.float64) for p in paths], GridSegmentChecker(grid)


def test_path_metrics_from_threads_and_nested_calls_equal_the_sequential_ones():
    # path_metrics keeps per-thread work arrays (metrics._Scratch) and the core's buffers per
    # thread: concurrent calls (the core releases the GIL) and a nested call on a thread whose
    # arrays are in use (it takes fresh ones) give the sequential values
    from concurrent.futures import ThreadPoolExecutor

    from ompl_improved_astar import metrics as M

    paths, ch = _metric_test_paths()
    jobs = [(p, curve, spacing) for p in paths for curve in (False, True) for spacing in (None, 0.05, 0.25)]
    want = [path_metrics(p, ch, curve=curve, spacing=spacing) for p, curve, spacing in jobs]
    for p, _, spacing in jobs[::7]:
        assert path_metrics(p, spacing=spacing) == _path_metrics_reference(p, 1e9 if spacing is None else spacing)
    with ThreadPoolExecutor(4) as pool:
        for _ in range(3):
            got = list(pool.map(lambda j: path_metrics(j[0], ch, curve=j[1], spacing=j[2]), jobs[::-1]))
            assert got[::-1] == want
    M._scratch.busy = True  # as if a call on this thread were under way
    try:
        assert [path_metrics(p, ch, curve=curve, spacing=spacing) for p, curve, spacing in jobs] == want
    finally:
        M._scratch.busy = False


def test_path_metrics_beyond_the_scratch_cap_equal_the_sequential_ones(monkeypatch):
    # arrays longer than metrics._SCRATCH_CAP are not kept: fresh ones, the same values
    from ompl_improved_astar import metrics as M

    paths, ch = _metric_test_paths()
    want = [path_metrics(p, ch, curve=True, spacing=0.05) for p in paths]
    monkeypatch.setattr(M, "_SCRATCH_CAP", 16)
    monkeypatch.setattr(M, "_scratch", M._Scratch())
    assert [path_metrics(p, ch, curve=True, spacing=0.05) for p in paths] == want
    assert all(len(a) <= 16 for a in M._scratch.arrays.values())


def test_compiled_pairwise_sum_is_numpys():
    # the metric sums are taken in the core by NumPy's pairwise summation: the same float as np.sum
    from ompl_improved_astar import _core

    rng = np.random.default_rng(15)
    for n in list(range(0, 300)) + [511, 1000, 8191, 8192, 8193, 20_001, 100_003]:
        a = rng.normal(size=n) * np.exp2(rng.uniform(-30.0, 30.0, n))
        assert _core.numpy_sum(a) == np.sum(a), n
        b = np.abs(a)
        assert _core.numpy_sum(b) == np.sum(b), n


@pytest.mark.parametrize("name", ["64room_005", "Paris_1_256", "maze512-1-0"])
def test_curve_min_clearance_with_the_table_is_the_checkers(name):
    # path_metrics(curve=True) takes the exact grid checker's min_clearance with the grid's
    # summed-area table (metrics._grid_min_clearance): the checker's own value, and the minimum
    # of its per-segment clearances
    from ompl_improved_astar.io.scenarios import read_scenarios

    grid = OccupancyGrid.from_movingai(movingai(f"{name}.map"))
    ch = GridSegmentChecker(grid)
    longest = sorted(read_scenarios(movingai(f"{name}.map.scen")), key=lambda s: (s.optimal_length, s.index))
    for sc in longest[-3:] + longest[:: max(1, len(longest) // 5)]:
        r = plan(grid, sc.start, sc.goal, cells=True)
        for st_ in r.stages.values():
            p = np.asarray(st_.points)
            got = path_metrics(p, ch, curve=True)["min_clearance"]
            assert got == ch.min_clearance(p) == float(np.min(ch.clearance(p)))


def _cell_walk(rng, occ, n, corner_cutting=False):
    """Cell centres (col + 0.5, row + 0.5) of a random walk of n - 1 moves (8 neighbours, or a
    stay) through free cells; a diagonal move needs both side cells free unless corner_cutting
    (then one free side cell). None when the start is boxed in."""
    rows, cols = occ.shape
    free = np.argwhere(~occ)
    r, c = free[rng.integers(len(free))]
    out = [(c, r)]
    moves = [(dc, dr) for dc in (-1, 0, 1) for dr in (-1, 0, 1)]
    for _ in range(n - 1):
        ok = []
        for dc, dr in moves:
            c2, r2 = c + dc, r + dr
            if not (0 <= c2 < cols and 0 <= r2 < rows) or occ[r2, c2]:
                continue
            if dc and dr:
                sides = int(occ[r, c2]) + int(occ[r2, c])
                if sides > (1 if corner_cutting else 0):
                    continue
            ok.append((dc, dr))
        dc, dr = ok[rng.integers(len(ok))]
        c, r = c + dc, r + dr
        out.append((c, r))
    return np.asarray(out, dtype=np.float64) + 0.5


def test_clearance_of_cell_centre_chains_in_closed_form_equals_the_reference():
    # the table search (metrics._grid_min_clearance) answers a chain of free cell centres
    # linked by 8-neighbour moves without passing an obstacle's corner, one of whose cells has
    # an obstacle (or, with border, the outside) as a 4-neighbour, by 0.5 in closed form
    # (metrics.cpp, cell_chain_clearance): the value of the definition. Chains off the rule
    # (a diagonal past a corner, a point off its centre or inside an obstacle, a jump, open
    # space) must still get the definition's value.
    from ompl_improved_astar import _core

    rng = np.random.default_rng(510)
    counts = {"0.5": 0, "above": 0, "below": 0}
    for trial in range(60):
        rows, cols = int(rng.integers(6, 20)), int(rng.integers(6, 20))
        density = float(rng.choice([0.0, 0.02, 0.1, 0.25, 0.4]))
        occ = random_occupancy(rng, rows, cols, density=density)
        if occ.all():
            continue
        u8 = np.ascontiguousarray(occ, dtype=np.uint8)
        los = _core.LineOfSight(u8)
        n = int(rng.choice([2, 3, 40, 120]))
        walks = [_cell_walk(rng, occ, n), _cell_walk(rng, occ, n, corner_cutting=True)]
        bad = walks[0].copy()
        k = int(rng.integers(len(bad)))
        kind = trial % 4
        if kind == 0:
            bad[k] += rng.choice([1e-9, -1e-9, 0.5])  # off its centre
        elif kind == 1 and occ.any():
            bad[k] = np.argwhere(occ)[0][::-1] + 0.5  # a blocked cell's centre (and a jump)
        elif kind == 2:
            # a step into a blocked 4-neighbour's centre and back
            for j in rng.permutation(len(bad)):
                c, r = (bad[j] - 0.5).astype(int)
                nb = [(c + dc, r + dr) for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1))
                      if 0 <= c + dc < cols and 0 <= r + dr < rows and occ[r + dr, c + dc]]
                if nb:
                    bad = np.insert(bad, j + 1, [np.add(nb[0], 0.5), bad[j]], axis=0)
                    break
        else:
            bad[k] = bad[k] + 2.0  # a jump of two cells (maybe off the grid)
        walks.append(bad)
        for pts in walks:
            pts = np.ascontiguousarray(pts)
            for border in (False, True):
                ref = float(np.min(_clearance_reference(occ, pts, border)))
                for cap in (float(2 * max(rows, cols)), 0.5, 0.3):
                    got = _core.path_min_clearance_los(los, pts, cap, border)
                    assert got == min(ref, cap), (trial, border, cap, got, ref)
                counts["0.5" if ref == 0.5 else "above" if ref > 0.5 else "below"] += 1
    # the closed form's case, chains beyond it and chains nearer than 0.5 (corners) were all met
    assert min(counts.values()) > 20, counts


def _part_runs(q, spacing):
    """(chords of q split into parts all equal bit for bit, split chords whose parts differ) of
    the definition's resampling of q."""
    rs = _densify_reference(q, spacing)
    seg = np.diff(q, axis=0)
    parts = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / spacing - 1e-6).astype(np.int64))
    if np.all(parts == 1):
        return 0, 0
    bits = np.diff(rs, axis=0).view(np.int64)
    ends = np.cumsum(parts)
    equal = differ = 0
    for k, e in zip(parts, ends):
        if k > 1:
            run = bits[e - k:e]
            if np.all(run == run[0]):
                equal += 1
            elif np.all(run[:, 0] == run[0, 0]) or np.all(run[:, 1] == run[0, 1]):
                differ += 1  # (one component equal: the parts differ in the other only)
    return equal, differ


def test_equal_resampled_parts_share_one_heading():
    # the compiled pass asks NumPy's arctan2 once for a chord whose parts are equal bit for bit
    # (their changes +0); parts that differ in any bit (a coordinate's last, a zero's sign, where
    # the heading is +-pi) get their own headings: the definition's floats either way
    rng = np.random.default_rng(31)
    moves = np.array([(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1)], dtype=np.float64)
    equal = differ = 0
    for trial in range(80):
        runs = rng.integers(0, 8, size=int(rng.integers(2, 12)))
        steps = np.repeat(moves[runs], rng.integers(1, 7, size=len(runs)), axis=0)
        scale = float(rng.choice([1.0, 0.5, 0.1, 3.0]))
        origin = rng.choice([0.5, 0.0, 1e6 + 0.1, -37.3]) + rng.choice([0.0, 0.25]) * np.array([1.0, 1.0])
        p = origin + scale * np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
        if trial % 4 == 0:  # a walk along y = -0 towards -x (headings of +-pi)
            p = np.c_[-scale * np.arange(len(p), dtype=np.float64), np.full(len(p), -0.0)]
            p[rng.integers(1, len(p)), 1] = 0.0
            # then down (or up): the part point that starts the next chord is -0 + 0 * (-s) = -0 (or
            # +0), so this chord's last part differs from the others in its zero's sign only
            p = np.vstack([p, p[-1] + [0.0, scale * rng.choice([-1.0, 1.0])]])
        elif trial % 4 == 1:  # chords of 1, 2 or 4 in x and any slope: exact x parts, rounded y parts
            k = len(p)
            p = np.c_[np.cumsum(rng.choice([1.0, 2.0, 4.0], k) * rng.choice([-1.0, 1.0], k)),
                      np.cumsum(rng.uniform(-0.3, 0.3, k))]
            if trial % 8 == 1:
                p = p[:, ::-1].copy()  # exact y parts, rounded x parts
        p = np.ascontiguousarray(p)
        for spacing in (0.25, 0.3, 0.07, 0.5):
            assert path_metrics(p, spacing=spacing) == _path_metrics_reference(p, spacing), (trial, spacing)
            q = _reduce_reference(p, math.radians(1e-3))
            if len(q) >= 3:
                e, d = _part_runs(q, spacing)
                equal, differ = equal + e, differ + d
    assert equal > 50 and differ > 20, (equal, differ)
