"""
The block (bit-parallel) jump scanner against the byte scanner it replaced.

Both are in the core: ``AStarSearch.search_jps`` scans 64 cells at a time on
bit rows (and on the transposed grid for vertical scans);
``AStarSearch._search_jps_reference`` scans cell by cell. The whole search
must be the same, not only its cost: the same cells, cost and expansions, on
random grids (widths around multiples of 64, 1-cell corridors, goals on the
border) and on the shared Moving AI maps, where the cost is also the
scenario file's optimal length.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import MOVINGAI, movingai, random_occupancy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ompl_improved_astar import OccupancyGrid, _core
from ompl_improved_astar.io.scenarios import read_scenarios

HEURISTICS = (_core.Heuristic.EUCLIDEAN, _core.Heuristic.OCTILE)


def same_search(occ, pairs):
    """Assert both scanners give the same result for every (start, goal) cell pair; returns the results."""
    s = _core.AStarSearch(np.ascontiguousarray(occ, dtype=np.uint8))
    out = []
    for (sc, sr), (gc, gr) in pairs:
        for h in HEURISTICS:
            ref = s._search_jps_reference(sc, sr, gc, gr, h)
            new = s.search_jps(sc, sr, gc, gr, h)
            assert (ref[0] is None) == (new[0] is None), ((sc, sr), (gc, gr), h)
            if ref[0] is not None:
                np.testing.assert_array_equal(new[0], ref[0], err_msg=f"{(sc, sr)} -> {(gc, gr)} {h}")
            assert new[1:] == ref[1:], ((sc, sr), (gc, gr), h)
            out.append(new)
    return out


def free_pairs(rng, occ, n, border=False):
    free = np.argwhere(~occ)  # (row, col)
    if border:
        rows, cols = occ.shape
        edge = free[(free[:, 0] == 0) | (free[:, 1] == 0) | (free[:, 0] == rows - 1) | (free[:, 1] == cols - 1)]
        if len(edge):
            free = edge
    if len(free) == 0:
        return []
    pick = free[rng.integers(0, len(free), size=(n, 2))]
    return [((int(a[1]), int(a[0])), (int(b[1]), int(b[0]))) for a, b in pick]


def maze(rng, rows, cols):
    """A perfect maze of 1-cell corridors and 1-cell walls (depth-first carving), cropped to rows x cols."""
    h, w = (rows + 1) // 2, (cols + 1) // 2
    occ = np.ones((2 * h + 1, 2 * w + 1), dtype=bool)
    seen = np.zeros((h, w), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    occ[1, 1] = False
    while stack:
        r, c = stack[-1]
        nxt = [(r + dr, c + dc) for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0))
               if 0 <= r + dr < h and 0 <= c + dc < w and not seen[r + dr, c + dc]]
        if not nxt:
            stack.pop()
            continue
        nr, nc = nxt[rng.integers(len(nxt))]
        seen[nr, nc] = True
        occ[2 * nr + 1, 2 * nc + 1] = False
        occ[r + nr + 1, c + nc + 1] = False
        stack.append((nr, nc))
    return occ[1:rows + 1, 1:cols + 1]


@pytest.mark.parametrize("cols", [1, 2, 5, 62, 63, 64, 65, 66, 127, 128, 129, 191, 200])
def test_random_grids_same_search(rng, cols):
    for rows, density, block in ((cols, 0.25, 1), (70, 0.35, 1), (3, 0.2, 1), (130, 0.3, 3)):
        occ = random_occupancy(rng, rows, cols, density=density, block=block)
        same_search(occ, free_pairs(rng, occ, 12) + free_pairs(rng, occ, 6, border=True))


@pytest.mark.parametrize("shape", [(63, 63), (64, 64), (65, 129), (129, 65), (200, 131), (31, 257)])
def test_mazes_same_search(rng, shape):
    occ = maze(rng, *shape)
    same_search(occ, free_pairs(rng, occ, 15) + free_pairs(rng, occ, 8, border=True))
    # open rooms carved into the maze: long scans next to 1-cell corridors
    occ = occ.copy()
    occ[5:20, 3:shape[1] - 3] = False
    same_search(occ, free_pairs(rng, occ, 15))


def test_open_grid_and_goal_on_every_border():
    occ = np.zeros((70, 130), dtype=bool)
    occ[30, 10:120] = True  # one wall: forced neighbours at both its ends
    rows, cols = occ.shape
    corners = [(0, 0), (cols - 1, 0), (0, rows - 1), (cols - 1, rows - 1), (cols // 2, 0), (0, rows // 2),
               (cols - 1, rows // 2), (cols // 2, rows - 1), (64, 0), (63, rows - 1)]
    same_search(occ, [(a, b) for a in corners for b in corners if a != b])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rows=st.integers(1, 90), cols=st.integers(1, 150), density=st.floats(0.0, 0.6), seed=st.integers(0, 2**32 - 1))
def test_hypothesis_same_search(rows, cols, density, seed):
    rng = np.random.default_rng(seed)
    occ = random_occupancy(rng, rows, cols, density=density)
    same_search(occ, free_pairs(rng, occ, 6) + free_pairs(rng, occ, 3, border=True))


@pytest.mark.parametrize("name", ["maze512-1-0", "Paris_1_1024", "64room_005", "arena", "random-64-64-20"])
def test_shared_maps_same_search_and_optimal(name):
    grid = OccupancyGrid.from_movingai(movingai(f"{name}.map"))
    scen = movingai(f"{name}.map.scen" if (MOVINGAI / f"{name}.map.scen").exists() else f"{name}-random-1.scen")
    problems = read_scenarios(scen)
    chosen = problems[::max(1, len(problems) // 60)] + problems[-5:]  # every bucket, and the longest
    results = same_search(grid.occupied, [(p.start, p.goal) for p in chosen])
    for p, (euclid, octile) in zip(chosen, zip(results[::2], results[1::2])):
        assert euclid[2] == pytest.approx(p.optimal_length, abs=1e-6)
        assert octile[2] == pytest.approx(p.optimal_length, abs=1e-6)


def test_prepare_jps_is_idempotent_and_optional():
    occ = np.zeros((10, 70), dtype=np.uint8)
    occ[4, 1:69] = 1
    s = _core.AStarSearch(occ)
    first = s.search_jps(0, 0, 69, 9)
    s.prepare_jps()
    s.prepare_jps()
    again = s.search_jps(0, 0, 69, 9)
    np.testing.assert_array_equal(first[0], again[0])
    assert first[1:] == again[1:]
