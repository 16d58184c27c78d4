"""FCL collision worlds: extrusion, meshes, exact swept-disc queries, agreement with the grid."""

from __future__ import annotations

import importlib.util
import threading

import numpy as np
import pytest
import trimesh
from conftest import movingai, random_occupancy
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import _on_segment, reference_world
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

from ompl_improved_astar import GridSegmentChecker, InputError, OccupancyGrid, astar
from ompl_improved_astar.collision import make_segment_checker
from ompl_improved_astar.errors import MapFileNotFoundError, MapFormatError, MissingDependencyError
from ompl_improved_astar.fcl import FclSegmentChecker, FclWorld, grid_outline, grid_rectangles

NEAR = 1e-4  # cells: segments passing closer than this to an obstacle boundary are "touching" cases


# -- helpers ---------------------------------------------------------------------------------


def _random_points(rng, n, cols, rows):
    """Query points of mixed kinds: lattice points, edge midpoints, cell centres, random floats."""
    kind = rng.integers(0, 4, size=n)
    pts = rng.uniform(0, 1, size=(n, 2)) * [cols, rows]
    grid_pts = rng.integers(0, 2 * np.array([cols, rows]) + 1, size=(n, 2)) / 2.0
    pts[kind < 3] = grid_pts[kind < 3]
    return pts


def _ambiguous(ref, shrunk, p, q, ref_free):
    """
    Independent test (shapely) of whether the segment only grazes an obstacle's boundary
    within NEAR: a free segment passing within NEAR without touching, or a blocked one
    whose only contact with the inside is within NEAR of the boundary (not a pinch corner).
    """
    line = LineString([tuple(p), tuple(q)]) if np.any(p != q) else Point(tuple(p))
    if ref_free:
        d = line.distance(ref.union)
        return 0.0 < d < NEAR
    if any(_on_segment(cx, cy, tuple(p), tuple(q)) for cx, cy in ref.pinch):
        return False
    return not line.intersects(shrunk)


# -- extrusion ---------------------------------------------------------------------------------


def test_rectangles_cover_obstacle_cells_exactly(rng):
    for _ in range(20):
        occ = random_occupancy(rng, int(rng.integers(1, 25)), int(rng.integers(1, 25)), 0.35)
        rects = grid_rectangles(occ, border=False)
        rows, cols = occ.shape
        cy, cx = np.mgrid[0:rows, 0:cols] + 0.5
        covered = np.zeros(occ.shape, dtype=int)
        for x0, y0, x1, y1 in rects:
            covered += (cx > x0) & (cx < x1) & (cy > y0) & (cy < y1)
        assert np.array_equal(covered > 0, occ)  # every obstacle cell centre covered, no free one
        assert covered.max(initial=0) <= 1  # rectangles are disjoint


def test_triangle_count_grows_with_outline_not_area():
    counts = []
    for n in (8, 32, 128):
        occ = np.zeros((n + 4, n + 4), dtype=bool)
        occ[2 : n + 2, 2 : n + 2] = True
        counts.append(FclWorld.from_grid(OccupancyGrid(occ), cache=False).triangles)
    assert counts[0] == counts[1] == counts[2]

    # a comb: outline ~ number of teeth, so triangles grow with teeth, not with their length
    def comb(teeth, length):
        occ = np.zeros((length + 2, 2 * teeth + 1), dtype=bool)
        occ[1 : length + 1, 1::2] = True
        return FclWorld.from_grid(OccupancyGrid(occ), cache=False).triangles

    assert comb(10, 5) == comb(10, 200)
    assert comb(40, 5) > comb(10, 5)


def test_large_map_has_far_fewer_triangles_than_cells():
    g = OccupancyGrid.from_movingai(movingai("64room_005.map"))
    walls = FclWorld.from_grid(g, cache=False)
    boxes = FclWorld.from_grid(g, walls=False, cache=False)
    assert walls.triangles < 12 * g.occupied.sum() / 20
    assert boxes.triangles == 12 * len(boxes.rectangles) < 12 * g.occupied.sum() / 20
    assert walls.triangles < boxes.triangles


def test_outline_length_matches_shapely_boundary(rng):
    for _ in range(10):
        occ = random_occupancy(rng, int(rng.integers(2, 20)), int(rng.integers(2, 20)), 0.4)
        edges = grid_outline(occ, border=False)
        length = np.sum(np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1))
        cells = [box(c, r, c + 1, r + 1) for r, c in np.argwhere(occ)]
        want = unary_union(cells).boundary.length if cells else 0.0
        assert length == pytest.approx(want, abs=1e-3)
        # merged: no two edges of the same line touch end to end
        assert len(edges) == len({tuple(np.round(e.ravel(), 9)) for e in edges})


def test_walls_and_boxes_give_the_same_verdicts(rng):
    occ = random_occupancy(rng, 30, 30, 0.3, block=2)
    g = OccupancyGrid(occ, 0.2, (1.0, 1.0))
    walls = FclWorld.from_grid(g, cache=False)
    boxes = FclWorld.from_grid(g, walls=False, cache=False)
    P = g.grid_units_to_world(_random_points(rng, 400, 30, 30))
    Q = g.grid_units_to_world(_random_points(rng, 400, 30, 30))
    for r in (0.0, 0.1, 0.5):
        assert np.array_equal(walls.segments_free(P, Q, r), boxes.segments_free(P, Q, r))
    want = [boxes.clearance(p) for p in P[:50]]
    assert [walls.clearance(p) for p in P[:50]] == pytest.approx(want, abs=1e-6)


def test_world_is_cached_per_grid_and_height():
    g = OccupancyGrid(np.eye(5, dtype=bool))
    assert FclWorld.from_grid(g) is FclWorld.from_grid(g)
    assert FclWorld.from_grid(g, height=2.0) is not FclWorld.from_grid(g)
    assert FclWorld.from_grid(g, walls=False) is not FclWorld.from_grid(g)
    assert FclWorld.from_grid(OccupancyGrid(np.eye(5, dtype=bool))) is not FclWorld.from_grid(g)


def test_exported_mesh_spans_bounds_and_height():
    g = OccupancyGrid(np.eye(6, dtype=bool), resolution=0.5, origin=(1.0, -2.0))
    w = FclWorld.from_grid(g, height=2.5, cache=False)
    m = w.mesh
    assert np.allclose(w.bounds, g.bounds)
    assert m.bounds[0, 2] == pytest.approx(0.0) and m.bounds[1, 2] == pytest.approx(2.5)
    # the frame lies just outside the grid bounds
    assert np.all(m.bounds[0, :2] < g.bounds[0]) and np.all(m.bounds[1, :2] > g.bounds[1])


# -- agreement with the exact grid line of sight --------------------------------------------------


@pytest.mark.parametrize("resolution, origin", [(1.0, (0.0, 0.0)), (0.05, (-3.0, 7.5))])
def test_fcl_agrees_with_grid_line_of_sight_on_random_maps(rng, resolution, origin):
    total = ambiguous = 0
    for _trial in range(12):
        rows, cols = int(rng.integers(4, 24)), int(rng.integers(4, 24))
        density, block = float(rng.uniform(0.1, 0.45)), int(rng.integers(1, 3))
        occ = random_occupancy(rng, rows, cols, density, block=block)
        g = OccupancyGrid(occ, resolution, origin)
        fcl_check = FclSegmentChecker(FclWorld.from_grid(g, cache=False))
        grid_check = GridSegmentChecker(g)
        ref = reference_world(occ)
        shrunk = ref.union.buffer(-NEAR, join_style="mitre")
        P = _random_points(rng, 250, cols, rows)
        Q = np.where(
            rng.random((250, 1)) < 0.5,
            P + rng.integers(-4, 5, size=(250, 2)) / 2.0,
            _random_points(rng, 250, cols, rows),
        )
        Pw, Qw = g.grid_units_to_world(P), g.grid_units_to_world(Q)
        got = fcl_check.many(Pw, Qw)
        want = grid_check.many(Pw, Qw)
        for p, q, a, b in zip(P, Q, got, want):
            total += 1
            inside = np.all((p >= 0) & (p <= [cols, rows]) & (q >= 0) & (q <= [cols, rows]))
            if inside and _ambiguous(ref, shrunk, p, q, bool(b)):
                ambiguous += 1
                continue
            assert a == b, (occ.astype(int).tolist(), p.tolist(), q.tolist(), bool(a), bool(b))
        assert fcl_check.checks == 250
    assert ambiguous <= 0.01 * total


def test_single_calls_match_many_and_point_free(rng):
    occ = random_occupancy(rng, 15, 15, 0.3)
    g = OccupancyGrid(occ)
    c = FclSegmentChecker(FclWorld.from_grid(g, cache=False))
    gc = GridSegmentChecker(g)
    P, Q = _random_points(rng, 200, 15, 15), _random_points(rng, 200, 15, 15)
    assert np.array_equal(c.many(P, Q), [c(p, q) for p, q in zip(P, Q)])
    assert c.checks == 400
    assert [c.point_free(p) for p in P] == [gc.point_free(p) for p in P]
    # a zero-length segment is its point
    assert [c(p, p) for p in P] == [c.point_free(p) for p in P]


def test_outside_bounds_is_blocked():
    g = OccupancyGrid(np.zeros((5, 5), dtype=bool))
    w = FclWorld.from_grid(g, cache=False)
    assert w.segment_free([0.5, 0.5], [4.5, 4.5])
    assert w.segment_free([0.0, 0.5], [0.0, 4.5])  # along the closed bounds
    assert not w.point_free([0.0, 0.0])  # a grid corner: outside cells touch diagonally there
    assert GridSegmentChecker(g).point_free([0.0, 0.0]) is False
    assert not w.segment_free([0.5, 0.5], [5.5, 0.5])
    assert not w.point_free([-0.1, 2.0])
    assert not w.segment_free([0.5, 0.5], [float("nan"), 0.5])
    # a disc may not overhang the bounds
    assert w.point_free([0.5, 0.5], radius=0.49)
    assert not w.point_free([0.5, 0.5], radius=0.51)


def test_improved_astar_pruning_agrees_between_backends(rng):
    from ompl_improved_astar.simplify import prune_indices

    done = 0
    for _trial in range(30):
        occ = random_occupancy(rng, 30, 30, 0.3)
        free = np.argwhere(~occ)
        if len(free) < 2:
            continue
        s, t = free[rng.integers(len(free), size=2)]
        g = OccupancyGrid(occ)
        r = astar(g, s[::-1], t[::-1], cells=True)
        if not r.found or len(r.path) < 3:
            continue
        a = prune_indices(r.path, GridSegmentChecker(g))
        b = prune_indices(r.path, make_segment_checker(g, "fcl"))
        assert np.array_equal(a, b)
        done += 1
    assert done >= 10


# -- discs of radius r > 0 -----------------------------------------------------------------------


def test_disc_queries_match_shapely_distances(rng):
    for _trial in range(6):
        occ = random_occupancy(rng, 16, 16, 0.2)
        g = OccupancyGrid(occ, 0.5, (1.0, 2.0))
        w = FclWorld.from_grid(g, cache=False)
        ref = reference_world(occ)  # cell units, includes the frame outside the grid
        for _ in range(120):
            r = float(rng.choice([0.05, 0.3, 1.0, 2.2]))  # cells
            p, q = rng.uniform(0, 16, size=(2, 2))
            if rng.random() < 0.3:
                q = p.copy()
            line = LineString([tuple(p), tuple(q)]) if np.any(p != q) else Point(tuple(p))
            d = line.distance(ref.union)
            start_inside = ref.union.contains(Point(tuple(p)))
            if abs(d - r) < NEAR:
                continue
            want = (d > r) and not start_inside
            pw, qw = g.grid_units_to_world([p, q])
            assert w.segment_free(pw, qw, radius=r * 0.5) == want, (p, q, r, d)
            assert w.point_free(pw, radius=r * 0.5) == (
                ref.union.distance(Point(tuple(p))) > r and not start_inside
            )


def test_capsule_and_thin_box_agree_at_tiny_radius(rng):
    occ = random_occupancy(rng, 20, 20, 0.3)
    w = FclWorld.from_grid(OccupancyGrid(occ), cache=False)
    P, Q = rng.uniform(0, 20, size=(2, 400, 2))
    assert np.array_equal(w.segments_free(P, Q, 0.0), w.segments_free(P, Q, 1e-9))


def test_clearance_matches_grid_clearance(rng):
    occ = random_occupancy(rng, 20, 20, 0.15)
    g = OccupancyGrid(occ, 0.25, (0.0, 0.0))
    c = FclSegmentChecker(FclWorld.from_grid(g, cache=False))
    gc = GridSegmentChecker(g)
    free = np.argwhere(~occ)[:, ::-1]
    pts = g.cell_to_world(free[rng.integers(len(free), size=30)])
    for border in (False, True):
        for p in pts:
            want = gc.clearance([p], border=border)[0]
            assert c.clearance([p], border=border)[0] == pytest.approx(want, abs=1e-4)
        path = pts[:6]
        want = gc.clearance(path, border=border)
        got = c.clearance(path, border=border)
        assert got.shape == want.shape
        assert np.allclose(got, want, atol=1e-4)
    inside = g.cell_to_world(np.argwhere(occ)[0, ::-1])
    assert c.world.clearance(inside) == 0.0


def test_world_is_thread_safe(rng):
    occ = random_occupancy(rng, 40, 40, 0.3)
    w = FclWorld.from_grid(OccupancyGrid(occ), cache=False)
    P, Q = rng.uniform(0, 40, size=(2, 600, 2))
    radii = rng.choice([0.0, 0.4], size=600)
    want = [w.segment_free(p, q, r) for p, q, r in zip(P, Q, radii)]
    results = {}

    def work(k):
        results[k] = [w.segment_free(p, q, r) for p, q, r in zip(P, Q, radii)]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(results[k] == want for k in range(3))


# -- bad input -----------------------------------------------------------------------------------


def test_bad_parameters_raise_naming_the_value():
    g = OccupancyGrid(np.zeros((3, 3), dtype=bool))
    w = FclWorld.from_grid(g, cache=False)
    with pytest.raises(InputError, match=r"radius.*-0\.5"):
        w.segment_free([0.5, 0.5], [1.5, 1.5], radius=-0.5)
    with pytest.raises(InputError, match="radius.*nan"):
        w.point_free([0.5, 0.5], radius=float("nan"))
    with pytest.raises(InputError, match="radius"):
        FclSegmentChecker(w, radius=-1)
    with pytest.raises(InputError, match=r"grid, fcl.*'ray'"):
        make_segment_checker(g, backend="ray")
    with pytest.raises(InputError, match="height"):
        FclWorld.from_grid(g, height=0.0)
    with pytest.raises(InputError, match="OccupancyGrid"):
        FclWorld.from_grid(np.zeros((3, 3)))
    with pytest.raises(InputError, match="world"):
        FclSegmentChecker(g)


def test_make_segment_checker_backends():
    occ = np.zeros((10, 10), dtype=bool)
    occ[5, 5] = True
    g = OccupancyGrid(occ)
    grid_c = make_segment_checker(g, "grid")
    assert isinstance(grid_c, GridSegmentChecker)
    fcl_c = make_segment_checker(g, "fcl", radius=0.7)
    assert isinstance(fcl_c, FclSegmentChecker) and fcl_c.radius == 0.7
    assert fcl_c.world is FclWorld.from_grid(g)
    # a radius inflates the grid backend's map, and sweeps the FCL disc
    inflated = make_segment_checker(g, "grid", radius=0.7)
    for c in (inflated, fcl_c):
        assert not c([4.5, 3.5], [4.5, 7.5])  # passes 0.5 m from the obstacle's side
        assert c([2.5, 3.5], [2.5, 7.5])


# -- mesh worlds ---------------------------------------------------------------------------------


def _boxes_mesh(rects, z0=-1.0, z1=1.0):
    boxes = [trimesh.creation.box(bounds=[[a, b, z0], [c, d, z1]]) for a, b, c, d in rects]
    return trimesh.util.concatenate(boxes)


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply"])
def test_mesh_world_matches_grid_world_of_the_same_obstacles(tmp_path, rng, suffix):
    occ = random_occupancy(rng, 12, 12, 0.5)
    # isolated boxes (separate shells) so the mesh is watertight
    rects = [(c, r, c + 1, r + 1) for r, c in np.argwhere(occ) if c % 2 == 0 and r % 2 == 0]
    occ = np.zeros((12, 12), dtype=bool)
    for c, r, _, _ in rects:
        occ[r, c] = True
    path = tmp_path / f"obstacles{suffix}"
    _boxes_mesh(rects).export(path)
    mw = FclWorld.from_mesh(path, z=0.0, bounds=[[0, 0], [12, 12]])
    gw = FclWorld.from_grid(OccupancyGrid(occ), cache=False)
    ref = reference_world(occ)
    shrunk = ref.union.buffer(-NEAR, join_style="mitre")
    P, Q = rng.uniform(0, 12, size=(2, 300, 2))
    agree = 0
    for p, q in zip(P, Q):
        want = gw.segment_free(p, q)
        if _ambiguous(ref, shrunk, p, q, want):
            continue
        assert mw.segment_free(p, q) == want, (p, q)
        assert mw.point_free(p) == gw.point_free(p)
        assert (
            mw.segment_free(p, q, 0.3) == gw.segment_free(p, q, 0.3)
            or abs(LineString([tuple(p), tuple(q)]).distance(ref.union) - 0.3) < NEAR
        )
        agree += 1
    assert agree > 290


def test_mesh_world_with_hole_and_default_bounds(tmp_path):
    ring = trimesh.creation.annulus(r_min=2.0, r_max=3.0, height=2.0, sections=64)
    path = tmp_path / "ring.stl"
    ring.export(path)
    w = FclWorld.from_mesh(path, z=0.0)
    assert np.allclose(w.bounds, [[-3, -3], [3, 3]], atol=1e-6)
    assert w.point_free([0.0, 0.0])  # the hole
    assert not w.point_free([2.5, 0.0])  # the ring
    assert w.point_free([0.0, 0.0], radius=1.9)
    assert not w.point_free([0.0, 0.0], radius=2.1)
    assert not w.segment_free([0.0, 0.0], [2.95, 2.95])  # from the hole out through the ring
    assert w.segment_free([-1.0, -1.0], [1.0, 1.0])
    assert w.clearance([0.0, 0.0], border=False) == pytest.approx(2.0, abs=0.01)  # 64-gon
    d = w.segment_clearance([-1.0, 0.0], [1.0, 0.0], border=False)
    assert d == pytest.approx(1.0, abs=0.01)


def test_mesh_world_bad_input(tmp_path):
    ok = trimesh.creation.box(bounds=[[0, 0, 0], [1, 1, 1]])
    good = tmp_path / "box.stl"
    ok.export(good)
    with pytest.raises(MapFileNotFoundError, match="missing.stl"):
        FclWorld.from_mesh(tmp_path / "missing.stl")
    with pytest.raises(MapFormatError, match=r"box.stl.*does not cross the plane z = 2"):
        FclWorld.from_mesh(good, z=2.0)
    with pytest.raises(MapFormatError, match=r"does not cross the plane z = 0 "):
        FclWorld.from_mesh(good, z=0.0)  # only touches the plane with its bottom face
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\n")
    with pytest.raises(MapFormatError, match="empty.obj"):
        FclWorld.from_mesh(empty, z=0.5)
    open_box = trimesh.Trimesh(ok.vertices, ok.faces[:-2], process=False)
    path = tmp_path / "open.ply"
    open_box.export(path)
    with pytest.raises(MapFormatError, match="open.ply.*not watertight"):
        FclWorld.from_mesh(path, z=0.5)
    nan = tmp_path / "nan.obj"
    nan.write_text("v 0 0 0\nv 1 0 0\nv nan 1 1\nf 1 2 3\n")
    with pytest.raises(MapFormatError, match="nan.obj.*not finite"):
        FclWorld.from_mesh(nan, z=0.5)
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"\x00\x01garbage")
    with pytest.raises(MapFormatError, match="junk.stl"):
        FclWorld.from_mesh(junk, z=0.5)
    with pytest.raises(MapFormatError, match=r"'\.3ds'"):
        FclWorld.from_mesh(tmp_path / "x.3ds")
    with pytest.raises(InputError, match="bounds"):
        FclWorld.from_mesh(good, z=0.5, bounds=[[0, 0], [-1, 1]])
    with pytest.raises(InputError, match="z"):
        FclWorld.from_mesh(good, z=float("inf"))


def test_collada_needs_pycollada(tmp_path):
    dae = tmp_path / "scene.dae"
    dae.write_text("<COLLADA/>")
    if importlib.util.find_spec("collada") is None:
        with pytest.raises(MissingDependencyError, match="pycollada"):
            FclWorld.from_mesh(dae, z=0.0)
        with pytest.raises(ImportError):
            FclWorld.from_mesh(dae, z=0.0)
    else:  # installed: a malformed file is a format error, not a missing package
        with pytest.raises(MapFormatError, match="scene.dae"):
            FclWorld.from_mesh(dae, z=0.0)


def test_touching_shells_are_rejected_as_non_manifold(tmp_path):
    # two boxes sharing one vertical edge: that edge has four triangles, so no well-defined inside
    path = tmp_path / "touching.stl"
    _boxes_mesh([(0, 0, 1, 1), (1, 1, 2, 2)]).export(path)
    with pytest.raises(MapFormatError, match="touching.stl.*not watertight"):
        FclWorld.from_mesh(path, z=0.0)


# -- properties ------------------------------------------------------------------------------------

_PROPERTY_WORLD = {}


def _property_world():
    if not _PROPERTY_WORLD:
        occ = random_occupancy(np.random.default_rng(2024), 24, 24, 0.3, block=2)
        _PROPERTY_WORLD["w"] = FclWorld.from_grid(OccupancyGrid(occ, 0.5, (-1.0, 2.0)), cache=False)
    return _PROPERTY_WORLD["w"]


coord_x = st.floats(-1.0, 11.0, allow_nan=False)
coord_y = st.floats(2.0, 14.0, allow_nan=False)
radii = st.floats(0.0, 1.5, allow_nan=False)


@settings(max_examples=300, derandomize=True, deadline=None)
@given(coord_x, coord_y, coord_x, coord_y, radii, radii)
def test_segment_verdict_properties(x0, y0, x1, y1, r1, r2):
    w = _property_world()
    p, q = (x0, y0), (x1, y1)
    lo, hi = min(r1, r2), max(r1, r2)
    free_hi = w.segment_free(p, q, hi)
    # direction does not matter; a smaller disc fits wherever a larger one does
    assert w.segment_free(q, p, hi) == free_hi
    if free_hi:
        assert w.segment_free(p, q, lo)
        # the motion is free iff both halves are
        m = ((x0 + x1) / 2, (y0 + y1) / 2)
        assert w.segment_free(p, m, hi) and w.segment_free(m, q, hi)
        assert w.point_free(p, hi) and w.point_free(q, hi)


# -- batch queries (segments_free_xy / points_free_xy): the per-motion verdicts -----------------


def _grazing_motions(rng, world, n, radius):
    """
    Motions near the world's walls (the BVH triangles' planar footprints): from points at
    distance radius + t of a wall, t of mixed sizes around 0 (touching, grazing at 1e-9 ..
    the broad-phase margin and beyond, crossing), in every direction, plus lattice ends.
    """
    from ompl_improved_astar.fcl.broad import BroadPhase

    seg = BroadPhase(world._vertices, world._faces).segments  # internal units
    s, off = world.scale, np.asarray(world._offset, dtype=np.float64)
    k = rng.integers(0, len(seg), size=n)
    a, b = seg[k, :2], seg[k, 2:]
    t = rng.uniform(0, 1, size=(n, 1))
    foot = a + t * (b - a)
    d = b - a
    nrm = np.column_stack([-d[:, 1], d[:, 0]])
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
    side = rng.choice([-1.0, 1.0], size=(n, 1))
    gap = rng.choice([0.0, 1e-12, 1e-9, 1e-6, 1e-5, 3e-4, 1e-3, 2e-3, 5e-3, 0.02, -1e-9, -1e-6, -1e-3, -0.02],
                     size=(n, 1))
    p = foot + side * (radius / s + gap) * nrm  # internal units
    # along the wall (parallel), away from it, or across at random
    u = d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-300)
    kind = rng.integers(0, 3, size=(n, 1))
    length = rng.choice([0.0, 0.05, 0.3, 1.0, 2.5], size=(n, 1))
    ang = rng.uniform(0, 2 * np.pi, size=(n, 1))
    rand = np.hstack([np.cos(ang), np.sin(ang)])
    step = np.where(kind == 0, u * rng.choice([-1.0, 1.0], size=(n, 1)), np.where(kind == 1, side * nrm, rand))
    q = p + length * step
    lattice = rng.random(n) < 0.15
    q[lattice] = np.round(q[lattice])
    return p * s + off, q * s + off


def _batch_worlds(rng, tmp_path):
    occ = random_occupancy(rng, 24, 30, 0.3)
    occ[5, 5:9] = occ[6, 9] = True  # a diagonal pinch corner
    grid = OccupancyGrid(occ, 0.5, origin=(-3.0, 2.0))
    rects = [(c, r, c + 1, r + 1) for r, c in np.argwhere(random_occupancy(rng, 12, 12, 0.5))
             if c % 2 == 0 and r % 2 == 0]
    path = tmp_path / "boxes.stl"
    _boxes_mesh(rects).export(path)
    return {
        "walls": FclWorld.from_grid(grid, cache=False),
        "boxes": FclWorld.from_grid(grid, walls=False, cache=False),
        "mesh": FclWorld.from_mesh(path, z=0.0, bounds=[[0, 0], [12, 12]]),
    }


def _batch_mismatches(world, rng, radius, n=1500):
    P, Q = _grazing_motions(rng, world, n, radius)
    got = world.segments_free_xy(P, Q, radius)
    want = np.array([world.segment_free_xy(*p, *q, radius) for p, q in zip(P.tolist(), Q.tolist())])
    gp = world.points_free_xy(P, radius)
    wp = np.array([world.point_free_xy(*p, radius) for p in P.tolist()])
    bad = int(np.sum(got != want)) + int(np.sum(gp != wp))
    # the same motions as one polyline (and the jumps between them)
    line = np.empty((2 * len(P), 2))
    line[0::2], line[1::2] = P, Q
    inb = [world.contains(p) for p in line]
    for part in (line, line[np.flatnonzero(inb)]):  # (all in bounds: the shared broad phase)
        st, mo = world.polyline_free_xy(part, radius)
        pl = part.tolist()
        bad += sum(st[i] != world.point_free_xy(*pl[i], radius) for i in range(len(pl)))
        bad += sum(mo[i] != world.segment_free_xy(*pl[i], *pl[i + 1], radius) for i in range(len(pl) - 1))
    return bad, want


@pytest.mark.parametrize("units", [0.0, 0.07, 0.3, 0.8])
def test_batch_queries_give_the_per_motion_verdicts(rng, tmp_path, units):
    for name, world in _batch_worlds(rng, tmp_path).items():
        radius = units * world.scale  # robot radius in cells for the grid worlds
        bad, want = _batch_mismatches(world, rng, radius)
        assert bad == 0, (name, radius)
        assert want.sum() >= 20 and (~want).sum() >= 20, (name, want.sum())  # both kinds asked
        # random motions too (far from and across obstacles, outside the bounds, NaN)
        (x0, y0), (x1, y1) = world.bounds
        P = rng.uniform([x0 - 1, y0 - 1], [x1 + 1, y1 + 1], size=(800, 2))
        Q = P + rng.normal(0, 1.5, size=P.shape)
        P[0, 0] = np.nan
        got = world.segments_free_xy(P, Q, radius)
        ref = [world.segment_free_xy(*p, *q, radius) for p, q in zip(P.tolist(), Q.tolist())]
        assert got.tolist() == ref, name
        assert world.segments_free(P, Q, radius).tolist() == ref


def test_batch_test_detects_an_unsafe_broad_phase(rng, tmp_path, monkeypatch):
    """The motions above are sensitive: a broad phase that clears a little too much fails them."""
    import ompl_improved_astar.fcl.world as world_module

    worlds = _batch_worlds(rng, tmp_path)
    monkeypatch.setattr(world_module, "BROAD_MARGIN", -0.01)  # grown boxes shrunk by 1/100 unit
    for name, world in worlds.items():
        for radius in (0.0, 0.3):
            bad, _ = _batch_mismatches(world, rng, radius)
            assert bad > 0, (name, radius)


def test_batch_queries_on_planner_outputs(rng):
    """Every stage of ImprovedAStar's solution (grid and smoothed curve, hugging corners)."""
    from ompl import base as ob
    from ompl import geometric as og

    from ompl_improved_astar.geometric.planners import ImprovedAStar

    checked = 0
    for seed in range(6):
        r = np.random.default_rng(seed)
        occ = random_occupancy(r, 30, 30, 0.25, block=2)
        occ[:2, :2] = occ[-2:, -2:] = False
        grid = OccupancyGrid(occ)
        world = FclWorld.from_grid(grid, cache=False)
        space = ob.RealVectorStateSpace(2)
        b = ob.RealVectorBounds(2)
        b.low, b.high = [0.0, 0.0], [30.0, 30.0]
        space.setBounds(b)
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(lambda s, w=world: w.point_free((s[0], s[1])))
        s, g = space.allocState(), space.allocState()
        s[0], s[1], g[0], g[1] = 0.5, 0.5, 29.5, 29.5
        ss.setStartAndGoalStates(s, g)
        planner = ImprovedAStar(ss.getSpaceInformation(), grid=grid, world=world)
        ss.setPlanner(planner)
        if not ss.solve(2.0):
            continue
        for pts in planner.last_stages.values():
            for radius in (0.0, 0.2):
                P, Q = pts[:-1], pts[1:]
                want = [world.segment_free_xy(*p, *q, radius) for p, q in zip(P.tolist(), Q.tolist())]
                assert world.segments_free_xy(P, Q, radius).tolist() == want
                st, mo = world.polyline_free_xy(pts, radius)
                assert mo.tolist() == want
                assert st.tolist() == [world.point_free_xy(*p, radius) for p in pts.tolist()]
                checked += len(want)
    assert checked > 1000


def test_batch_queries_are_thread_safe(rng):
    occ = random_occupancy(rng, 40, 40, 0.3)
    w = FclWorld.from_grid(OccupancyGrid(occ), cache=False)  # its broad phase built under threads
    P, Q = rng.uniform(0, 40, size=(2, 400, 2))
    want = {r: [w.segment_free_xy(*p, *q, r) for p, q in zip(P.tolist(), Q.tolist())] for r in (0.0, 0.4)}
    mesh = FclWorld.from_trimesh(_boxes_mesh([(2, 2, 5, 4), (8, 1, 9, 9)]), bounds=[[0, 0], [10, 10]])
    Pm, Qm = rng.uniform(0, 10, size=(2, 300, 2))
    want_m = [mesh.segment_free_xy(*p, *q, 0.3) for p, q in zip(Pm.tolist(), Qm.tolist())]
    results = {}

    def work(k):
        results[k] = ([w.segments_free_xy(P, Q, r).tolist() for r in (0.0, 0.4)],
                      mesh.segments_free_xy(Pm, Qm, 0.3).tolist())

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(results[k] == ([want[0.0], want[0.4]], want_m) for k in range(4))
