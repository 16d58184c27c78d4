"""
Lattice segments (both ends on the 1/16 lattice, line_of_sight.h): the compiled walk tests each piece by
the cell before the next grid lines instead of by its snapped midpoint, and the two-way pruning takes the
forward pass's free walks, reversed, as the backward pass's. Both rest on the walk deciding every test as
exact arithmetic does, the same in both directions: checked here against the shapely reference, on the
segments where that is hardest (along grid lines, through lattice points, ends on edges and corners).
"""

from __future__ import annotations

import numpy as np
import pytest
from reference import PlainGridChecker, reference_segment_free
from test_prune_exact import reference_round

from ompl_improved_astar import _core
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.search import astar


def lattice_segments(rng, rows, cols, count):
    """Segments with ends on the 1/1, 1/2, 1/4 and 1/16 lattices, many along grid lines or diagonals."""
    out = []
    for _ in range(count):
        den = int(rng.choice([1, 2, 4, 16]))
        p = rng.integers(0, [cols * den + 1, rows * den + 1]) / den
        kind = rng.random()
        if kind < 0.25:  # along a grid line or a half line
            q = p.copy()
            q[int(rng.integers(2))] = rng.integers(0, [cols * den + 1, rows * den + 1])[0] / den
        elif kind < 0.5:  # a diagonal (through lattice points when p is on one)
            t = int(rng.integers(-rows * den, rows * den + 1)) / den
            q = p + np.array([t, t * rng.choice([-1, 1])])
        else:
            q = rng.integers(0, [cols * den + 1, rows * den + 1]) / den
        q = np.clip(q, 0, [cols, rows])
        out.append((float(p[0]), float(p[1]), float(q[0]), float(q[1])))
    return out


@pytest.mark.parametrize("seed", range(8))
def test_lattice_walks_match_the_reference_both_ways(seed):
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(5, 14, 2))
    occ = rng.random((rows, cols)) < rng.uniform(0.15, 0.4)
    occ8 = occ.astype(np.uint8)
    los = _core.LineOfSight(occ8)  # with the free radii (jumps over free blocks)
    free = 0
    for x0, y0, x1, y1 in lattice_segments(rng, rows, cols, 400):
        want = reference_segment_free(occ, (x0, y0), (x1, y1))
        free += want
        for s in ((x0, y0, x1, y1), (x1, y1, x0, y0)):
            assert _core.segment_free(occ8, *s) == want, s
            assert los.segment_free(*s) == want, s
    assert free > 20  # the free answers are tested too


@pytest.mark.parametrize("seed", range(6))
def test_two_way_on_lattice_paths_matches_the_plain_loop(seed):
    # resolution 1, integer origins: the cell units of the search paths and of their bisections are on the
    # lattice, so the backward pass takes the forward pass's free walks (and the walks test cells)
    rng = np.random.default_rng(100 + seed)
    rows, cols = (int(v) for v in rng.integers(12, 40, 2))
    occ = rng.random((rows, cols)) < rng.uniform(0.1, 0.3)
    grid = OccupancyGrid(occ, resolution=1.0, origin=(float(rng.integers(-3, 4)), float(rng.integers(-3, 4))))
    los = _core.LineOfSight(occ.astype(np.uint8))
    free = np.argwhere(~occ)
    done = 0
    for _ in range(40):
        (sr, sc), (gr, gc) = free[rng.integers(len(free), size=2)]
        res = astar(grid, (sc, sr), (gc, gr), cells=True)
        if not res.found or len(res.path) < 3:
            continue
        want = reference_round(res.path, PlainGridChecker(grid))
        for optimal in (True, False):
            got, _, complete, stopped = los.prune_two_way(res.path, grid.origin[0], grid.origin[1], 1.0, 2, optimal)
            assert complete and not stopped
            assert got.tobytes() == want.tobytes()
        done += 1
    assert done >= 10
