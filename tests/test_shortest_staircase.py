"""
shortest_path(method="mesh") and the staircase-corner rule (src/cpp/polyanya.h, "Staircase corners"): a
convex corner inside a regular staircase wall is no turn unless an end of the query lies in the box of its
two staircase neighbours. Hand geometry where the path must bend at such corners because its ends lie in
the pockets beside them, and random maps of convex obstacles with staircase sides (queries from the
pockets along their walls), against the independent visibility reference and against the mesh without
the rule (``NavMesh(chords=False)``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import assert_mesh_equals_visibility

from ompl_improved_astar import OccupancyGrid, _core

TOL = 1e-6


def diagonal_wall(n=14):
    """Cells (c, r) with c >= r + 1 blocked: a 45-degree staircase wall, convex corners (i, i)."""
    r, c = np.mgrid[0:n, 0:n]
    return c >= r + 1


def test_a_staircase_wall_has_staircase_corners():
    # the premise of the tests below: the rule applies to the corners of a regular staircase (outside the
    # map counts as blocked: the two end corners' pockets are closed by the border), not to a corner whose
    # pocket is open, nor to any corner of a maze of single blocks
    occ = diagonal_wall(14)
    mesh = _core.NavMesh(OccupancyGrid(occ).occupied_u8)
    assert mesh.corners == 13  # (1, 1) .. (13, 13): (0, 0) is the map's corner
    assert mesh.chord_corners == 13
    opened = occ.copy()
    opened[5, 7] = False  # a free cell behind the wall: the pocket beside (6, 6) is open towards it
    assert _core.NavMesh(OccupancyGrid(opened).occupied_u8).chord_corners < 13
    assert _core.NavMesh(OccupancyGrid(occ).occupied_u8, chords=False).chord_corners == 0
    blocks = np.zeros((15, 15), bool)
    blocks[1::2, 1::2] = True
    assert _core.NavMesh(OccupancyGrid(blocks).occupied_u8).chord_corners == 0


@pytest.mark.parametrize("chords", [True, False])
def test_path_from_pocket_to_pocket_bends_at_their_corners(chords):
    # start in the pocket below corner (3, 3), goal in the pocket below (8, 8): the only shortest path runs
    # start -> (3, 3) -> (8, 8) -> goal along the wall (both corners lie inside the staircase)
    grid = OccupancyGrid(diagonal_wall(14))
    mesh = _core.NavMesh(grid.occupied_u8, chords=chords)
    s, g = (2.9, 2.1), (8.9, 8.1)
    want = math.hypot(0.1, 0.9) + 5 * math.sqrt(2) + math.hypot(0.9, 0.1)
    path, length, *_ = mesh.shortest_path(*s, *g)
    assert length == pytest.approx(want, abs=1e-9)
    assert np.allclose(path, [s, (3, 3), (8, 8), g])


def test_path_from_pocket_to_open_side_bends_at_the_pocket_corner():
    # from the pocket beside (5, 5) to a point up the wall's open side: around (6, 6), the pocket's corner
    grid = OccupancyGrid(diagonal_wall(14))
    mesh = _core.NavMesh(grid.occupied_u8)
    s, g = (5.95, 5.05), (6.5, 12.5)
    path, length, *_ = mesh.shortest_path(*s, *g)
    assert length == pytest.approx(math.hypot(0.05, 0.95) + math.hypot(0.5, 6.5), abs=1e-9)
    assert np.allclose(path, [s, (6, 6), g])


def staircase_obstacles(rng, rows, cols, n):
    """n convex obstacles whose sides are lattice lines of slope (k, 1) or (1, k): a cell is blocked iff its
    four corners lie in every closed half-plane of one obstacle (regular staircases along the sides)."""
    occ = np.zeros((rows, cols), bool)
    yy, xx = np.mgrid[0:rows, 0:cols]
    corners = [(xx, yy), (xx + 1, yy), (xx, yy + 1), (xx + 1, yy + 1)]
    for _ in range(n):
        cx, cy = int(rng.integers(0, cols)), int(rng.integers(0, rows))
        inside = np.ones((rows, cols), bool)
        for _ in range(int(rng.integers(3, 6))):
            step = int(rng.integers(1, 4))
            p, q = (step, 1) if rng.random() < 0.5 else (1, step)
            sx, sy = rng.choice([-1, 1], 2)
            a, b = int(sy * q), int(-sx * p)  # normal of the direction (sx p, sy q)
            reach = int(rng.integers(2, 7))
            c = a * cx + b * cy + reach * max(abs(a), abs(b))  # a lattice line: a x + b y <= c inside
            for x, y in corners:
                inside &= a * x + b * y <= c
        occ |= inside
    return occ


def pocket_point(rng, occ):
    """A random point of a free cell next to a blocked one (often inside a staircase's pocket)."""
    pad = np.pad(occ, 1, constant_values=False)
    near = np.zeros_like(occ)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            near |= pad[1 + dr:1 + dr + occ.shape[0], 1 + dc:1 + dc + occ.shape[1]]
    cand = np.argwhere(~occ & near)
    if len(cand) == 0:
        cand = np.argwhere(~occ)
    r, c = cand[rng.integers(len(cand))]
    return float(c) + rng.uniform(0.02, 0.98), float(r) + rng.uniform(0.02, 0.98)


@pytest.mark.parametrize("seed", range(30))
def test_staircase_obstacles_equal_the_visibility_reference(seed):
    rng = np.random.default_rng(9600 + seed)
    rows, cols = (int(v) for v in rng.integers(20, 40, 2))
    occ = staircase_obstacles(rng, rows, cols, int(rng.integers(3, 8)))
    if (~occ).sum() < 2:
        return
    grid = OccupancyGrid(occ)
    for _ in range(6):
        s, g = pocket_point(rng, occ), pocket_point(rng, occ)
        assert_mesh_equals_visibility(grid, s, g, tol=TOL, context=(seed,))


@pytest.mark.parametrize("seed", range(30))
def test_staircase_rule_keeps_the_lengths_and_drops_turns(seed):
    rng = np.random.default_rng(9700 + seed)
    rows, cols = (int(v) for v in rng.integers(30, 64, 2))
    occ = staircase_obstacles(rng, rows, cols, int(rng.integers(4, 12)))
    u8 = OccupancyGrid(occ).occupied_u8
    rule, plain = _core.NavMesh(u8), _core.NavMesh(u8, chords=False)
    if (~occ).sum() < 2:
        return
    turns_rule = turns_plain = 0
    for k in range(30):
        s = pocket_point(rng, occ) if k % 3 else (float(rng.integers(cols)) + 0.5, float(rng.integers(rows)) + 0.5)
        g = pocket_point(rng, occ)
        if occ[int(s[1]), int(s[0])]:
            continue
        a, b = rule.shortest_path(*s, *g), plain.shortest_path(*s, *g)
        assert (a[0] is None) == (b[0] is None), (seed, s, g)
        assert a[1] == pytest.approx(b[1], abs=1e-9), (seed, s, g, a[0], b[0])
        assert a[5], (seed, s, g)  # every segment free by the grid's exact check
        turns_rule += a[4]
        turns_plain += b[4]
    assert turns_rule <= turns_plain
