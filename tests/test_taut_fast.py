"""Taut mode: the stage's fast ways give exactly the plain ways' results.

The fast ways (``TautMap.stage(..., reference=False)``, what the pipeline runs): the pulls look
their runs up in the TautMap (run ids, stamped chain positions) instead of scanning rows and
hashing; the flips' hull bound merges the two path points into the island's presorted hull
instead of sorting; the run-search candidate whose corridor is the A* path's own is not pulled
a second time, nor (when the funnels are exact: ends on halves, a grid below 2^16 cells a side)
the second search's corridor when it is the A* path's or the first search's, reversed; the run
searches' queue scans up to 64 unordered items instead of keeping a binary heap; whether an island
lies within the path's box is one look-up in a summed-area table of the island boxes instead of a
scan of the boxes. The reference
ways (``reference=True``) are the plain ones. Everything the stage returns (path, source,
candidate lengths, flips, checks) must be bit-identical.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import scenario_queries

from ompl_improved_astar import GridSegmentChecker, OccupancyGrid, astar, taut
from ompl_improved_astar.errors import InputError, QueryError
from ompl_improved_astar.taut import taut_prune, taut_stage_path


@pytest.mark.parametrize(
    "name, scen, stride, with_flips",
    [("random-32-32-20.map", "random-32-32-20-random-1.scen", 1, True),
     ("random-64-64-20.map", "random-64-64-20-random-1.scen", 4, True),
     ("arena.map", "arena.map.scen", 1, False),
     ("Paris_1_256.map", "Paris_1_256.map.scen", 10, True)],
)
def test_fast_stage_is_the_reference_stage(name, scen, stride, with_flips):
    grid, queries = scenario_queries(name, scen, stride)
    tm = taut._taut_map(grid)
    ox, oy, res = float(grid.origin[0]), float(grid.origin[1]), float(grid.resolution)
    flips = runs_like_astar = 0
    for s, g in queries:
        for algorithm in ("astar", "jps"):
            p = np.ascontiguousarray(astar(grid, s, g, algorithm=algorithm).path)
            fast = tm.stage(p, ox, oy, res, 2, True, taut.MAX_FLIPS)
            ref = tm.stage(p, ox, oy, res, 2, True, taut.MAX_FLIPS, reference=True)
            assert (fast[0] is None) == (ref[0] is None)
            if ref[0] is not None:
                assert np.array_equal(fast[0], ref[0]), (s, g, algorithm)
            assert fast[1:] == ref[1:], (s, g, algorithm)
            flips += ref[8] > 0
            runs_like_astar += ref[7] == ref[4] >= 0.0
    # the comparisons cover the fast ways: flips happen (pulls and hull bounds of the flips), and
    # run candidates as long as the A* pull (among them those in the A* path's own corridor)
    assert runs_like_astar > 0 and (flips > 0) == with_flips


def test_stage_path_converts_like_taut_prune_and_names_bad_input():
    occ = np.zeros((10, 10), bool)
    occ[3:7, 3:7] = True
    grid = OccupancyGrid(occ)
    checker = GridSegmentChecker(grid)
    p = astar(grid, (1.5, 5.0), (8.5, 5.0)).path
    want = taut_prune(p, GridSegmentChecker(grid)).path
    # another dtype, Fortran order, a strided view: the same values, the same path
    wide = np.zeros((len(p), 4))
    wide[:, 0], wide[:, 2] = p[:, 0], p[:, 1]
    for q in (p, p.astype(np.float32), np.asfortranarray(p), wide[:, ::2]):
        path, _ = taut_stage_path(q, checker)
        assert np.array_equal(path, want)
    for bad, what in ((wide, "shape"), (p.ravel(), "shape"), (np.full((3, 2), np.nan), "non-finite")):
        with pytest.raises(InputError, match=f"`points`.*{what}"):
            taut_stage_path(bad, checker)


@pytest.mark.parametrize("resolution", [0.1, 0.25, 2.0])
def test_fast_stage_is_the_reference_stage_off_the_unit_lattice(resolution):
    # resolution 0.1 and an origin off the lattice: the points in cell units are not the exact
    # half-integers of a unit grid, so a pull from the other end need not give the same bits
    # (also for cells of a power of two, whose quotients are exact)
    rng = np.random.default_rng(13)
    occ = rng.random((40, 40)) < 0.2
    grid = OccupancyGrid(occ, resolution=resolution, origin=(0.3, -0.7))
    tm = taut._taut_map(grid)
    free = np.argwhere(~occ)[:, ::-1]  # (col, row)
    compared = 0
    for _ in range(300):
        a, b = free[rng.integers(len(free), size=2)]
        res = astar(grid, grid.cell_to_world(a), grid.cell_to_world(b))
        if not res.found or len(res.path) < 3:
            continue
        p = np.ascontiguousarray(res.path)
        fast = tm.stage(p, 0.3, -0.7, resolution, 2, True, taut.MAX_FLIPS)
        ref = tm.stage(p, 0.3, -0.7, resolution, 2, True, taut.MAX_FLIPS, reference=True)
        assert np.array_equal(fast[0], ref[0]) and fast[1:] == ref[1:]
        compared += 1
    assert compared > 200


def test_stage_path_array_is_the_stage_path():
    # stage_path builds its array itself (numpy.empty, filled in place): the same values and shape as
    # stage()'s path, a writable float64 (k, 2) array of its own (no view of a shared buffer)
    grid, queries = scenario_queries("random-32-32-20.map", "random-32-32-20-random-1.scen", 4)
    tm = taut._taut_map(grid)
    ox, oy, res = float(grid.origin[0]), float(grid.origin[1]), float(grid.resolution)
    seen = []
    for s, g in queries:
        p = np.ascontiguousarray(astar(grid, s, g).path)
        path, checks = tm.stage_path(p, ox, oy, res, 2, True, taut.MAX_FLIPS)
        full = tm.stage(p, ox, oy, res, 2, True, taut.MAX_FLIPS)
        assert type(path) is np.ndarray and path.dtype == np.float64 and path.shape == full[0].shape
        assert path.flags.c_contiguous and path.flags.writeable and path.flags.owndata
        assert path.tobytes() == full[0].tobytes() and checks == full[9]
        seen.append(path)
    assert len(seen) > 50 and not any(np.shares_memory(a, b) for a, b in zip(seen, seen[1:]))
    # a stage without a path gives None
    assert tm.stage_path(np.array([[1.5, 1.5]]), ox, oy, res, 2, True, taut.MAX_FLIPS)[0] is None


def test_fast_stage_is_the_reference_stage_from_half_points():
    # ends on halves (lattice points, grid lines, cell centres): the funnels are exact, and the fast
    # stage does not pull a second run search's corridor again when it is the A* path's or the first
    # search's reversed; it must still give the reference stage's bits (the run candidates' length too)
    rng = np.random.default_rng(29)
    compared = same_runs = 0
    for _ in range(6):
        rows, cols = (int(v) for v in rng.integers(16, 40, size=2))
        occ = rng.random((rows, cols)) < 0.25
        grid = OccupancyGrid(occ)
        tm = taut._taut_map(grid)
        for _ in range(60):
            s, g = (rng.integers(0, 2 * np.array([cols, rows]) + 1) / 2.0 for _ in range(2))
            try:
                res = astar(grid, s, g)
            except QueryError:  # an end in an obstacle
                continue
            if not res.found or len(res.path) < 3:
                continue
            p = np.ascontiguousarray(res.path)
            fast = tm.stage(p, 0.0, 0.0, 1.0, 2, True, taut.MAX_FLIPS)
            ref = tm.stage(p, 0.0, 0.0, 1.0, 2, True, taut.MAX_FLIPS, reference=True)
            assert np.array_equal(fast[0], ref[0]) and fast[1:] == ref[1:], (s, g)
            compared += 1
            same_runs += ref[7] == ref[4] >= 0.0
    assert compared > 100 and same_runs > 10


def test_stage_path_reads_float64_arrays_in_place_and_converts_the_rest():
    # stage_path reads a native float64 C-contiguous (n, 2) numpy array in place (numpy's array
    # fields, checked against the buffer protocol at import: _core.taut_array_fields), keeps the
    # thread's result buffers between calls and makes its path with numpy's PyArray_New (an array
    # of its own, as numpy.empty's); other arrays are converted. Long and short paths in
    # turn (a reused buffer), read-only, Fortran-order, row-strided and column-sliced inputs:
    # always the reference stage's path.
    from ompl_improved_astar import _core

    assert _core.taut_array_fields  # (numpy's fields as the binding reads them)
    assert _core.taut_array_new  # (the path arrays made by numpy's PyArray_New)
    grid, queries = scenario_queries("random-32-32-20.map", "random-32-32-20-random-1.scen", 3)
    tm = taut._taut_map(grid)
    ox, oy, res = float(grid.origin[0]), float(grid.origin[1]), float(grid.resolution)
    paths = [np.ascontiguousarray(astar(grid, s, g).path) for s, g in queries]
    paths = [q for pair in zip(paths, paths[::-1]) for q in pair]
    converted = 0
    for i, p in enumerate(paths):
        ref = tm.stage(p, ox, oy, res, 2, True, taut.MAX_FLIPS, reference=True)
        q = p
        if i % 5 == 1:
            q = p.copy()
            q.flags.writeable = False
        elif i % 5 == 2:
            q = np.asfortranarray(p)  # the same values, not C-contiguous: converted
        elif i % 5 == 3:
            q = np.repeat(p, 2, axis=0)[::2]  # every second row: strides (32, 8)
        elif i % 5 == 4:
            q = np.hstack([p, p[:, :1]])[:, :2]  # a column slice: strides (24, 8)
        converted += i % 5 >= 2 and len(p) > 1 and not q.flags.c_contiguous
        path, checks = tm.stage_path(q, ox, oy, res, 2, True, taut.MAX_FLIPS)
        assert (path is None) == (ref[0] is None)
        if ref[0] is not None:
            assert path.dtype == np.float64 and path.flags.c_contiguous and path.shape == ref[0].shape
            assert path.flags.writeable and path.flags.owndata and path.base is None
            assert np.array_equal(path, ref[0]), i
        assert checks == ref[9], i
    assert converted > 10
    # not a float64 (n, 2) array nanobind converts (as the typed argument did): TypeError
    for bad in (paths[0].ravel(), paths[0].astype(">f8"), "not an array"):
        with pytest.raises(TypeError):
            tm.stage_path(bad, ox, oy, res, 2, True, taut.MAX_FLIPS)
    # a float32 array is converted (the same values as float64 ones: exact halves)
    path, _ = tm.stage_path(paths[0].astype(np.float32), ox, oy, res, 2, True, taut.MAX_FLIPS)
    assert np.array_equal(path, tm.stage(paths[0], ox, oy, res, 2, True, taut.MAX_FLIPS, reference=True)[0])
