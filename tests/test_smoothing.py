"""Tests of smoothing.py: the paper's B-spline, exact end points, spacing, collision repair."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_simplify import free_by_reference, random_problem

from ompl_improved_astar import GridSegmentChecker, InputError, OccupancyGrid
from ompl_improved_astar.metrics import path_length
from ompl_improved_astar.simplify import prune_two_way
from ompl_improved_astar.smoothing import BSPLINE_BASIS, bspline_points, smooth


def always_free(p, q):
    return True


def test_basis_is_the_papers_eq8():
    paper = np.array([[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 0, 3, 0], [1, 4, 1, 0]]) / 6.0
    np.testing.assert_array_equal(BSPLINE_BASIS, paper)
    # uniform B-spline facts that follow from it: partition of unity at every t
    for t in np.linspace(0, 1, 11):
        assert np.dot([t**3, t**2, t, 1], BSPLINE_BASIS).sum() == pytest.approx(1.0)


def test_curve_starts_and_ends_exactly_and_follows_eq8():
    ctrl = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [8.0, 4.0]])
    r = smooth(ctrl, always_free, 0.05)
    assert r.ok and not r.fallback and r.repairs == 0
    assert np.array_equal(r.points[0], ctrl[0]) and np.array_equal(r.points[-1], ctrl[-1])
    # tripled ends: Q = P0 P0 P0 P1 P2 P3 P3 P3; the joint between pieces 2 and 3 is
    # (Q2 + 4 Q3 + Q4) / 6 by eq. (8) at t = 0
    joint = (ctrl[0] + 4 * ctrl[1] + ctrl[2]) / 6.0
    assert np.min(np.linalg.norm(r.points - joint, axis=1)) <= 0.05
    # convex hull property: the curve stays in the control polygon's bounding box
    assert np.all(r.points >= ctrl.min(axis=0) - 1e-12) and np.all(
        r.points <= ctrl.max(axis=0) + 1e-12
    )
    # it leaves the start along the first leg (the first piece is straight)
    first = r.points[1] - r.points[0]
    assert abs(first[1]) < 1e-12 and first[0] > 0
    # the smoothed curve is shorter than its control polygon (it cuts corners)
    assert path_length(r.points) < path_length(ctrl)


@pytest.mark.parametrize("spacing", [0.01, 0.1, 0.5])
def test_samples_are_evenly_spaced_within_each_piece(spacing):
    # each piece is sampled on its own (so a repair re-samples only the pieces it changes):
    # ceil(L_j / spacing) equal gaps in arc length per piece, none longer than the spacing
    ctrl = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0], [0.0, 6.0]])
    r = smooth(ctrl, always_free, spacing)
    gaps = np.linalg.norm(np.diff(r.points, axis=0), axis=1)
    assert np.all(gaps <= spacing * 1.001)
    pts, u = bspline_points(r.control_points, spacing)
    np.testing.assert_array_equal(pts[1:-1], r.points[1:-1])
    piece = np.floor(u[:-1]).astype(np.int64)
    pieces = len(r.control_points) - 3
    assert set(piece.tolist()) == set(range(pieces)) and np.all(np.isin(np.arange(pieces), u))
    for j in range(pieces):
        g = gaps[piece == j]
        assert g.max() <= g.min() * 1.05 + 1e-12, j
    # at most one sample per piece more than an even spacing of the whole curve
    even = path_length(r.points) / spacing + 1
    assert even - 1 <= len(r.points) <= even + pieces


def test_straight_path_stays_straight():
    r = smooth([[1.0, 1.0], [7.0, 4.0]], always_free, 0.25)
    d = r.points - [1.0, 1.0]
    assert np.allclose(d[:, 0] * 3.0 - d[:, 1] * 6.0, 0.0, atol=1e-12)
    assert path_length(r.points) == pytest.approx(np.hypot(6, 3))


def test_repair_makes_the_curve_free_around_a_corner():
    # the control polygon turns tightly around an obstacle corner: the plain
    # B-spline cuts through the block, so it must be repaired
    occ = np.zeros((10, 10), bool)
    occ[0:6, 3:7] = True  # block cols 3-6, rows 0-5
    grid = OccupancyGrid(occ)
    ch = GridSegmentChecker(grid)
    poly = np.array([[1.5, 0.5], [2.5, 6.5], [7.5, 6.5], [8.5, 0.5]])
    assert all(ch(p, q) for p, q in zip(poly[:-1], poly[1:]))
    plain, _ = bspline_points(np.vstack([poly[:1], poly[:1], poly, poly[-1:], poly[-1:]]), 0.1)
    assert not all(free_by_reference(occ, p, q) for p, q in zip(plain[:-1], plain[1:]))
    r = smooth(poly, ch, 0.1)
    assert r.ok and r.repairs > 0
    for p, q in zip(r.points[:-1], r.points[1:]):
        assert free_by_reference(occ, p, q)
    assert np.array_equal(r.points[0], poly[0]) and np.array_equal(r.points[-1], poly[-1])


def test_corners_made_sharp_when_nothing_else_works():
    # a checker that accepts only segments lying on one leg of the polygon: every
    # corner must become sharp (tripled), and the curve is then the polyline itself
    poly = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [9.0, 3.0]])

    def on_one_leg(p, q):
        for a, b in zip(poly[:-1], poly[1:]):
            d = b - a
            ok = True
            for x in (p, q):
                cross = d[0] * (x[1] - a[1]) - d[1] * (x[0] - a[0])
                t = np.dot(x - a, d) / np.dot(d, d)
                ok &= abs(cross) < 1e-9 and -1e-9 <= t <= 1 + 1e-9
            if ok:
                return True
        return False

    r = smooth(poly, on_one_leg, 0.2)
    assert r.ok and not r.fallback and r.sharp_corners == 2
    assert all(on_one_leg(p, q) for p, q in zip(r.points[:-1], r.points[1:]))
    assert path_length(r.points) == pytest.approx(path_length(poly))


def test_fallback_returns_the_polyline_and_says_so():
    poly = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]])
    r = smooth(poly, lambda p, q: False, 0.2)
    assert r.fallback and not r.ok
    np.testing.assert_array_equal(r.points, poly)
    assert "polyline" in r.message and "NOT collision-free" in r.message


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.sampled_from([4, 8]), st.sampled_from([0.1, 0.25, 0.6]))
def test_smoothed_curve_is_free_by_the_reference_on_random_maps(seed, connectivity, spacing):
    prob = random_problem(seed, connectivity)
    if prob is None:
        return
    occ, grid, path = prob
    ch = GridSegmentChecker(grid)
    pruned, _ = prune_two_way(path, ch)
    r = smooth(pruned, ch, spacing)
    assert np.array_equal(r.points[0], path[0]) and np.array_equal(r.points[-1], path[-1])
    for p, q in zip(r.points[:-1], r.points[1:]):
        assert free_by_reference(occ, p, q)
    assert not r.fallback  # a free control polygon can always be repaired
    again = smooth(pruned, GridSegmentChecker(grid), spacing)
    np.testing.assert_array_equal(r.points, again.points)


@pytest.mark.parametrize("spacing", [0, -1.0, float("nan"), float("inf"), "x", None])
def test_bad_spacing_names_spacing_and_value(spacing):
    with pytest.raises(InputError, match=r"`spacing`.*" + repr(spacing).replace("(", r"\(")):
        smooth([[0, 0], [1, 1]], always_free, spacing)


def test_bad_points():
    with pytest.raises(InputError, match=r"`points`.*got 1"):
        smooth([[0, 0]], always_free, 0.1)
    with pytest.raises(InputError, match=r"`points`.*index 0"):
        smooth([[np.nan, 0], [1, 1]], always_free, 0.1)


def test_sub_piece_hull_points_are_the_bezier_points_of_the_sub_curve():
    # the compiled loop skips the chord checks of a run of samples whose sub-curve's hull box is
    # free: the curve between the run's ends must be the Bezier curve of those four points (so it
    # lies in their convex hull), also where it turns back and leaves the box of its ends
    from ompl_improved_astar import _core

    rng = np.random.default_rng(5)
    s = np.linspace(0.0, 1.0, 33)[:, None]
    bern = np.hstack([(1 - s) ** 3, 3 * s * (1 - s) ** 2, 3 * s**2 * (1 - s), s**3])
    left_box = 0
    for _ in range(300):
        E = rng.uniform(-20, 20, (6, 2))
        if rng.random() < 0.3:  # a hairpin: the sub-curve turns back inside the run
            E[3] = E[2] + rng.uniform(-0.5, 0.5, 2)
        j = int(rng.integers(0, 3))
        a, b = np.sort(rng.uniform(0, 1, 2))
        hull = _core._bspline_hull(np.ascontiguousarray(E), j, float(a), float(b))
        t = a + (b - a) * s[:, 0]
        T = np.stack([t**3, t**2, t, np.ones_like(t)], axis=1)
        curve = T @ BSPLINE_BASIS @ E[j:j + 4]
        np.testing.assert_allclose(bern @ hull, curve, rtol=0, atol=1e-9)
        ends = np.array([curve[0], curve[-1]])
        left_box += bool(np.any(curve < ends.min(axis=0) - 1e-6) or np.any(curve > ends.max(axis=0) + 1e-6))
    assert left_box > 50  # the hull is needed, the box of the run's ends would not do


@pytest.mark.parametrize("time_limit", [float("inf"), 0.0])
def test_start_equal_goal_is_answered_alike_by_both_loops(time_limit):
    grid = OccupancyGrid(np.zeros((5, 5), bool))
    p = np.array([[1.5, 2.5], [1.5, 2.5], [1.5, 2.5]])
    for checker in (GridSegmentChecker(grid), always_free):
        r = smooth(p, checker, 0.25, time_limit=time_limit)
        assert (r.ok, r.fallback, r.stopped, r.repairs, r.message) == (True, False, False, 0,
                                                                       "start and goal coincide")
        np.testing.assert_array_equal(r.points, p[[0, -1]])
