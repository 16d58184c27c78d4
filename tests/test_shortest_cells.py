"""
shortest_path(..., cells=True) with the mesh method: plain int cells take a short path (no NumPy
validation) and unit grids return the core's array; both must give what the general path gives.
"""

from __future__ import annotations

import numpy as np
import pytest

from ompl_improved_astar import OccupancyGrid, QueryError
from ompl_improved_astar.shortest import shortest_path


def grid_and_cells(resolution=1.0, origin=(0.0, 0.0)):
    occ = np.zeros((12, 15), bool)
    occ[3:9, 5] = True
    occ[2, 2:10] = True
    occ[9, 8:14] = True
    return OccupancyGrid(occ, resolution=resolution, origin=origin), occ


@pytest.mark.parametrize("resolution, origin", [(1.0, (0.0, 0.0)), (0.5, (3.0, -2.0)), (1.0, (0.0, 1.5))])
def test_every_cell_spelling_gives_the_same_path(resolution, origin):
    grid, occ = grid_and_cells(resolution, origin)
    free = np.argwhere(~occ)
    rng = np.random.default_rng(3)
    for _ in range(20):
        (r1, c1), (r2, c2) = free[rng.integers(len(free), size=2)]
        ref = shortest_path(grid, np.array([c1, r1]), np.array([c2, r2]), cells=True)  # NumPy ints: checked
        for s, g in (((int(c1), int(r1)), (int(c2), int(r2))), ([int(c1), int(r1)], [int(c2), int(r2)])):
            res = shortest_path(grid, s, g, cells=True)
            assert res.found == ref.found
            assert np.array_equal(res.path, ref.path) and res.length == ref.length
        if ref.found:  # the ends are the cell centres in metres, exactly
            assert np.array_equal(ref.path[0], grid.cell_to_world([c1, r1]))
            assert np.array_equal(ref.path[-1], grid.cell_to_world([c2, r2]))
            # the same query through world points
            world = shortest_path(grid, grid.cell_to_world([c1, r1]), grid.cell_to_world([c2, r2]))
            assert world.length == pytest.approx(ref.length, abs=1e-9)


@pytest.mark.parametrize("cell", [(5, 4), (-1, 0), (0, 12), (15, 0), (1.5, 0), (1, 2, 3), "ab", (None, 0)])
def test_bad_cells_raise_as_before(cell):
    grid, _ = grid_and_cells()
    for args in ((cell, (0, 0)), ((0, 0), cell)):
        with pytest.raises(QueryError):
            shortest_path(grid, *args, cells=True)


def test_integral_floats_numpy_ints_and_bools_still_accepted():
    # as OccupancyGrid.check_cell reads them (a tuple of a bool and an int is the int array [1, 0])
    grid, _ = grid_and_cells()
    a = shortest_path(grid, (0, 0), (14, 11), cells=True)
    b = shortest_path(grid, (0.0, np.int64(0)), (np.int32(14), 11.0), cells=True)
    assert a.found and np.array_equal(a.path, b.path)
    c = shortest_path(grid, (True, 0), (14, 11), cells=True)
    d = shortest_path(grid, (1, 0), (14, 11), cells=True)
    assert np.array_equal(c.path, d.path)
