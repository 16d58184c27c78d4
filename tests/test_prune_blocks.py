"""
The block rules of the compiled pruning: a block of candidates is skipped when the
minimum over its points of the bound rule's left side, taken from four quadrant
forms (min of lo - 1.5 (sx x + sy y) per sign pair), clears the threshold. That
minimum is exact, so a skipped block holds only points the per-point rule
rejects (sound), and a block whose points all clear the threshold with a little
room is skipped (the forms are not looser than the points). Values are drawn
around the threshold (within a few cells of it) so that a bound off by a cell
either way, or a quadrant missing, fails here.
"""

from __future__ import annotations

import numpy as np
import pytest

from ompl_improved_astar import _core


def centre_offset(p):
    f = p - np.floor(p)
    return np.abs(f[:, 0] - 0.5) + np.abs(f[:, 1] - 0.5)


def block(rng, n):
    """n points in a box somewhere around the anchor, on cell centres, edges, lattice points or anywhere."""
    centre = rng.uniform(-30, 30, 2)
    pts = centre + rng.uniform(-6, 6, (n, 2))
    snap = rng.integers(0, 3)
    if snap == 1:
        pts = np.round(pts * 2.0) / 2.0
    elif snap == 2:
        pts = np.floor(pts) + 0.5
    return np.ascontiguousarray(pts + 200.0)


@pytest.mark.parametrize("seed", range(6))
def test_coarse_rule_is_the_points_minimum(seed):
    rng = np.random.default_rng(seed)
    sound = tight = 0
    for _ in range(3000):
        n = int(rng.integers(1, 40))
        pts = block(rng, n)
        s = np.array([200.0, 200.0]) + rng.uniform(-8, 8, 2)
        if rng.random() < 0.3:
            s = np.round(s * 2.0) / 2.0
        hi_s, margin = float(rng.uniform(0, 500)), 8.0 + 1e-7 * 600
        m = np.abs(pts - s).sum(axis=1)
        # lo_x - hi_s - 1.5 M(s, x) = margin + offset: offsets a few cells either side of the threshold
        offsets = rng.uniform(-3.0, 3.0, n) if rng.random() < 0.5 else rng.uniform(-0.2, 4.0, n)
        lo = np.ascontiguousarray(hi_s + 1.5 * m + margin + offsets)
        nan = np.full(n, np.nan)
        coarse, interval = _core._prune_block_rules(pts, lo, nan, nan, *map(float, s), hi_s, margin, 0.0, 0.0)
        assert not interval  # no point has an interval
        point = lo - hi_s - 1.5 * m > margin
        if coarse:
            sound += 1
            assert point.all(), (offsets.min(), offsets)
        if (lo - hi_s - 1.5 * m > margin + 1e-6).all():
            tight += 1
            assert coarse
    assert sound > 300 and tight > 300


@pytest.mark.parametrize("seed", range(6))
def test_interval_rule_is_the_points_minimum(seed):
    rng = np.random.default_rng(50 + seed)
    sound = tight = 0
    for _ in range(3000):
        n = int(rng.integers(1, 40))
        pts = block(rng, n)
        s = np.array([200.0, 200.0]) + rng.uniform(-8, 8, 2)
        if rng.random() < 0.5:
            s = np.floor(s) + 0.5
        ihi_s, eoff_s = float(rng.uniform(0, 500)), float(centre_offset(s[None])[0])
        m, e = np.abs(pts - s).sum(axis=1), centre_offset(pts)
        ihi = ihi_s + rng.uniform(0, 50, n)
        tol = 1e-7 * (1.0 + np.abs(ihi).max() + abs(ihi_s))
        offsets = rng.uniform(-3.0, 3.0, n) if rng.random() < 0.5 else rng.uniform(-0.2, 4.0, n)
        ilo = ihi_s + m + eoff_s + e + 1.0 + tol + offsets
        if rng.random() < 0.1:
            ilo[rng.integers(n)] = np.nan  # a point without an interval: the block keeps its points
        lo = np.full(n, -1e9)  # the coarse rule never holds
        coarse, interval = _core._prune_block_rules(pts, lo, np.ascontiguousarray(ilo), np.ascontiguousarray(ihi),
                                                    *map(float, s), 0.0, 8.0, ihi_s, eoff_s)
        assert not coarse
        with np.errstate(invalid="ignore"):
            point = ilo - ihi_s - (m + eoff_s + e + 1.0) > tol
        if interval:
            sound += 1
            assert point.all(), offsets
        if np.isfinite(ilo).all() and (ilo - ihi_s - (m + eoff_s + e + 1.0) > tol + 1e-6).all():
            tight += 1
            assert interval
    assert sound > 300 and tight > 300
