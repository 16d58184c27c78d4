"""
shortest_path(method="mesh") on staircase streets: the city-map case, where the mesh is mostly rectangles
one row high stacked along digital lines (the search's strip step crosses them, src/cpp/polyanya.cpp),
whose wall corners are often collinear (lattice lines of small slope: many turns of equal g, of which
the search expands one). Against the independent visibility reference.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_mesh_equals_visibility

from ompl_improved_astar import OccupancyGrid, _core

TOL = 1e-6


def streets(rng, rows, cols, n):
    """A blocked map cut by n straight streets of random direction and width (digital lines)."""
    occ = np.ones((rows, cols), bool)
    yy, xx = np.mgrid[0:rows, 0:cols] + 0.5
    for _ in range(n):
        x0, y0 = rng.uniform(0, cols), rng.uniform(0, rows)
        if rng.random() < 0.5:  # a rational slope: exactly periodic steps, collinear corners
            a = float(rng.choice([0.0, 1.0, 2.0, 0.5, 1 / 3, 3.0])) * float(rng.choice([-1.0, 1.0]))
            ang = np.arctan(a)
        else:
            ang = rng.uniform(0, np.pi)
        dx, dy = np.cos(ang), np.sin(ang)
        half = rng.uniform(0.6, 3.0)
        occ &= np.abs((xx - x0) * dy - (yy - y0) * dx) > half
    if rng.random() < 0.5:  # a few blocks in the streets
        occ |= rng.random((rows, cols)) < 0.02
    return occ


@pytest.mark.parametrize("seed", range(40))
def test_staircase_streets_equal_the_visibility_reference(seed):
    rng = np.random.default_rng(9100 + seed)
    rows, cols = (int(v) for v in rng.integers(20, 48, 2))
    occ = streets(rng, rows, cols, int(rng.integers(3, 7)))
    grid = OccupancyGrid(occ)
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    for _ in range(8):
        (r1, c1), (r2, c2) = free[rng.integers(len(free), size=2)]
        s, g = (int(c1), int(r1)), (int(c2), int(r2))
        assert_mesh_equals_visibility(grid, s, g, cells=True, tol=TOL, context=(seed,))


@pytest.mark.parametrize("seed", range(10))
def test_rectangles_have_neighbours_above_and_below_only(seed):
    # the premise of the strip step: a rectangle's left and right sides face blocked cells or the border
    rng = np.random.default_rng(9300 + seed)
    occ = streets(rng, 40, 40, 5)
    rect = _core.NavMesh(OccupancyGrid(occ).occupied_u8, landmarks=0).rectangles()
    assert len(rect) > 0
    for x0, y0, x1, y1 in rect:
        assert not occ[y0:y1, x0:x1].any()  # free cells
        if x0 > 0:
            assert occ[y0:y1, x0 - 1].all()
        if x1 < 40:
            assert occ[y0:y1, x1].all()


def plazas(rng, rows, cols, n):
    """Open areas with ragged borders (discs of random radius, some joined by streets): many strips one row
    high that a cone crosses strictly inside their far side's one portal (the strip step's pass-through)."""
    occ = np.ones((rows, cols), bool)
    yy, xx = np.mgrid[0:rows, 0:cols] + 0.5
    centres = []
    for _ in range(n):
        cx, cy, rad = rng.uniform(0, cols), rng.uniform(0, rows), rng.uniform(4, 14)
        occ &= (xx - cx) ** 2 + (yy - cy) ** 2 > rad**2
        centres.append((cx, cy))
    for (ax, ay), (bx, by) in zip(centres, centres[1:]):
        dx, dy = bx - ax, by - ay
        d = float(np.hypot(dx, dy)) or 1.0
        occ &= ~((np.abs((xx - ax) * dy - (yy - ay) * dx) / d <= 1.2)
                 & ((xx - ax) * dx + (yy - ay) * dy >= 0) & ((xx - bx) * dx + (yy - by) * dy <= 0))
    occ |= rng.random((rows, cols)) < 0.01
    return occ


@pytest.mark.parametrize("seed", range(30))
def test_pass_through_expands_the_same_nodes(seed):
    # the pass-through claims the plain strip step's nodes, exactly: same path, length and node counts
    # (a cone inside the portal by less than the tolerance must still go to the full step, which turns the
    # portal's end corner into a turn node)
    rng = np.random.default_rng(9400 + seed)
    rows, cols = (int(v) for v in rng.integers(30, 64, 2))
    occ = plazas(rng, rows, cols, 4) if seed % 2 else streets(rng, rows, cols, int(rng.integers(3, 7)))
    u8 = OccupancyGrid(occ).occupied_u8
    fast, plain = _core.NavMesh(u8), _core.NavMesh(u8, pass_through=False)
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    for k in range(24):
        (r1, c1), (r2, c2) = free[rng.integers(len(free), size=2)]
        off = rng.uniform(0.05, 0.95, 4) if k % 2 else np.full(4, 0.5)  # cell centres and interior points
        ends = (c1 + off[0], r1 + off[1], c2 + off[2], r2 + off[3])
        a, b = fast.shortest_path(*ends), plain.shortest_path(*ends)
        assert (a[0] is None) == (b[0] is None), (seed, ends)
        assert a[1:] == b[1:], (seed, ends, a[1:], b[1:])
        if a[0] is not None:
            assert np.array_equal(a[0], b[0]), (seed, ends)
