"""OccupancyGrid: conventions, loaders (ROS YAML, Moving AI, images, arrays), inflation, bad input."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from conftest import MOVINGAI, movingai
from PIL import Image

from ompl_improved_astar import (
    ImprovedAStarError,
    InputError,
    MapFileNotFoundError,
    MapFormatError,
    OccupancyGrid,
    QueryError,
    load_map,
)

# -- conventions --------------------------------------------------------------------------


def test_world_cell_round_trip():
    g = OccupancyGrid(np.zeros((4, 6), bool), resolution=0.5, origin=(-1.0, 2.0))
    np.testing.assert_allclose(g.bounds, [[-1.0, 2.0], [2.0, 4.0]])
    np.testing.assert_allclose(g.cell_to_world((0, 0)), (-0.75, 2.25))
    np.testing.assert_array_equal(g.world_to_cell((-0.75, 2.25)), (0, 0))
    np.testing.assert_array_equal(g.world_to_cell((1.99, 3.99)), (5, 3))
    # the upper/right border belongs to the last cell
    np.testing.assert_array_equal(g.world_to_cell((2.0, 4.0)), (5, 3))
    cells = np.array([[c, r] for c in range(6) for r in range(4)])
    np.testing.assert_array_equal(g.world_to_cell(g.cell_to_world(cells)), cells)


def test_row_increases_with_y():
    occ = np.zeros((3, 3), bool)
    occ[2, 0] = True  # top-left in world (largest y)
    g = OccupancyGrid(occ)
    assert g.cell_is_occupied((0, 2))
    with pytest.raises(QueryError, match="occupied"):
        g.check_point((0.5, 2.5))
    g.check_point((0.5, 0.5))


def test_grid_is_immutable():
    g = OccupancyGrid(np.zeros((2, 2), bool))
    with pytest.raises(ValueError):
        g.occupied[0, 0] = True


# -- Moving AI ----------------------------------------------------------------------------


def test_movingai_arena_matches_file(tmp_path):
    path = movingai("arena.map")
    g = OccupancyGrid.from_movingai(path)
    rows = path.read_text().splitlines()[4:]
    assert g.shape == (49, 49)
    for r in (0, 10, 48):
        for c in (0, 7, 30, 48):
            assert g.occupied[r, c] == (rows[r][c] in "@OTW")
    # world x = column, y = row: the centre of cell (c, r) is (c + .5, r + .5)
    np.testing.assert_allclose(g.cell_to_world((3, 7)), (3.5, 7.5))


def test_movingai_crlf_and_all_terrain(tmp_path):
    p = tmp_path / "t.map"
    p.write_bytes(b"type octile\r\nheight 2\r\nwidth 4\r\nmap\r\n.GS@\r\nOTW.\r\n")
    g = OccupancyGrid.from_movingai(p)
    np.testing.assert_array_equal(g.occupied, [[0, 0, 0, 1], [1, 1, 1, 0]])


def test_movingai_crlf_shared_paris():
    g = OccupancyGrid.from_movingai(movingai("Paris_1_256.map"))
    assert g.shape == (256, 256)


@pytest.mark.parametrize(
    "text, match",
    [
        ("type grid\nheight 1\nwidth 1\nmap\n.\n", "type 'grid'"),
        ("type octile\nheight x\nwidth 1\nmap\n.\n", "height 'x' is not an integer"),
        ("type octile\nheight 2\nwidth 2\nmap\n..\n", "height 2 but the map has 1 rows"),
        ("type octile\nheight 1\nwidth 3\nmap\n..\n", "row 0 has 2 characters"),
        ("type octile\nheight 1\nwidth 2\nmap\n.X\n", "unknown terrain character 'X'"),
        ("type octile\nwidth 2\nheight 1\nmap\n..\n", "should start with 'height'"),
        ("type octile\n", "too short"),
    ],
)
def test_movingai_malformed(tmp_path, text, match):
    p = tmp_path / "bad.map"
    p.write_text(text)
    with pytest.raises(MapFormatError, match=match) as info:
        OccupancyGrid.from_movingai(p)
    assert "bad.map" in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, ImprovedAStarError)


def test_missing_file(tmp_path):
    with pytest.raises(MapFileNotFoundError, match="nope.map"):
        load_map(tmp_path / "nope.map")
    with pytest.raises(FileNotFoundError):
        OccupancyGrid.from_movingai(tmp_path / "nope.map")


# -- ROS map_server -----------------------------------------------------------------------


def _ros_map(tmp_path, pixels, suffix=".pgm", **meta):
    img = tmp_path / f"m{suffix}"
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(img)
    fields = dict(
        image=img.name,
        resolution=0.05,
        origin=[-1.0, -2.0, 0.0],
        negate=0,
        occupied_thresh=0.65,
        free_thresh=0.196,
    )
    fields.update(meta)
    y = tmp_path / "m.yaml"
    y.write_text("\n".join(f"{k}: {v}" for k, v in fields.items()) + "\n")
    return y


@pytest.mark.parametrize("suffix", [".pgm", ".png"])
def test_ros_yaml_trinary(tmp_path, suffix):
    # image row 0 is the top (largest y): black = occupied, white = free, grey = unknown
    pixels = [[0, 254, 254], [254, 205, 254]]
    y = _ros_map(tmp_path, pixels, suffix)
    g = load_map(y)
    assert g.resolution == 0.05
    np.testing.assert_allclose(g.origin, (-1.0, -2.0))
    # array row 0 = bottom = image row 1; unknown (205) counts as occupied
    np.testing.assert_array_equal(g.occupied, [[0, 1, 0], [1, 0, 0]])
    g2 = OccupancyGrid.from_ros_yaml(y, unknown_is_occupied=False)
    np.testing.assert_array_equal(g2.occupied, [[0, 0, 0], [1, 0, 0]])
    # the top-left image pixel is the cell at the smallest x, largest y
    assert g.cell_is_occupied(g.world_to_cell((-1.0 + 0.025, -2.0 + 0.075)))


def test_ros_yaml_negate(tmp_path):
    y = _ros_map(tmp_path, [[0, 255]], negate=1)
    np.testing.assert_array_equal(load_map(y).occupied, [[0, 1]])


def test_ros_yaml_raw_mode(tmp_path):
    y = _ros_map(tmp_path, [[0, 100, 50, 255]], mode="raw")
    np.testing.assert_array_equal(
        OccupancyGrid.from_ros_yaml(y, unknown_is_occupied=False).occupied, [[0, 1, 0, 0]]
    )


@pytest.mark.parametrize(
    "meta, match",
    [
        (dict(resolution=0), "resolution must be > 0"),
        (dict(resolution=-1), "resolution must be > 0"),
        (dict(resolution="abc"), "resolution 'abc' is not a number"),
        (dict(origin=[0, 0, 0.5]), "yaw 0.5"),
        (dict(origin="[1, 2, 3, 4]"), "origin must be"),
        (dict(mode="fancy"), "mode 'fancy'"),
        (dict(negate=3), "negate must be 0 or 1"),
        (dict(occupied_thresh=0.1), "free_thresh <= occupied_thresh"),
        (dict(image="missing.pgm"), "missing.pgm"),
    ],
)
def test_ros_yaml_bad(tmp_path, meta, match):
    y = _ros_map(tmp_path, [[0, 255]], **meta)
    with pytest.raises(ImprovedAStarError, match=match):
        load_map(y)


def test_ros_yaml_malformed(tmp_path):
    y = tmp_path / "m.yaml"
    y.write_text("image: [unclosed\n")
    with pytest.raises(MapFormatError, match="not valid YAML"):
        load_map(y)
    y.write_text("image: m.pgm\nresolution: 0.1\n")
    with pytest.raises(MapFormatError, match="missing required key 'origin'"):
        load_map(y)


def test_unreadable_image(tmp_path):
    p = tmp_path / "broken.png"
    p.write_bytes(b"not a png at all")
    with pytest.raises(MapFormatError, match="broken.png: cannot read image"):
        load_map(p)


def test_plain_image_and_array(tmp_path):
    p = tmp_path / "img.png"
    Image.fromarray(np.array([[0, 255], [255, 255]], np.uint8)).save(p)
    g = OccupancyGrid.from_image(p, resolution=2.0)
    np.testing.assert_array_equal(g.occupied, [[0, 0], [1, 0]])
    a = OccupancyGrid.from_array([[1, 0], [0, 0]], 2.0, top_row_first=True)
    assert a == g
    with pytest.raises(InputError, match="resolution must be > 0"):
        OccupancyGrid.from_image(p, resolution=0)
    with pytest.raises(InputError, match="2-D"):
        OccupancyGrid.from_array(np.zeros(3))
    with pytest.raises(InputError, match="resolution"):
        OccupancyGrid(np.zeros((2, 2)), resolution=math.nan)
    with pytest.raises(MapFormatError, match="unknown map format"):
        p2 = tmp_path / "x.txt"
        p2.write_text("hi")
        load_map(p2)


# -- queries --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "point, match",
    [
        ((math.nan, 1.0), "not finite"),
        ((-0.1, 1.0), "outside the map"),
        ((1.5, 99), "outside the map"),
        ((1.5, 1.5), "occupied cell \\(col 1, row 1\\)"),
        ((1, 2, 3), "two numbers"),
    ],
)
def test_check_point_errors(point, match):
    occ = np.zeros((3, 3), bool)
    occ[1, 1] = True
    with pytest.raises(QueryError, match=match):
        OccupancyGrid(occ).check_point(point, "start")


# -- inflation ------------------------------------------------------------------------------


def _brute_inflate(occ, radius_cells):
    rows, cols = occ.shape
    out = occ.copy()
    obs = np.argwhere(occ)
    for r in range(rows):
        for c in range(cols):
            if occ[r, c]:
                continue
            cx, cy = c + 0.5, r + 0.5
            for orow, ocol in obs:
                dx = max(ocol - cx, 0.0, cx - (ocol + 1))
                dy = max(orow - cy, 0.0, cy - (orow + 1))
                if math.hypot(dx, dy) <= radius_cells + 1e-12:
                    out[r, c] = True
                    break
    return out


@pytest.mark.parametrize("radius", [0.0, 0.3, 0.5, 0.75, 1.2, 2.6])
@pytest.mark.parametrize("res", [1.0, 0.25])
def test_inflation_exact_euclidean(rng, radius, res):
    occ = rng.random((17, 13)) < 0.08
    g = OccupancyGrid(occ, resolution=res).inflate(radius * res)
    np.testing.assert_array_equal(g.occupied, _brute_inflate(occ, radius))
    assert g.resolution == res


def test_inflation_bad_radius():
    g = OccupancyGrid(np.zeros((2, 2), bool))
    for bad in (-0.1, math.nan, math.inf):
        with pytest.raises(InputError, match="radius"):
            g.inflate(bad)


def test_shared_maps_parse():
    for p in sorted(MOVINGAI.glob("*.map")):
        g = OccupancyGrid.from_movingai(p)
        header = p.read_text().splitlines()[:3]
        assert g.rows == int(header[1].split()[1]) and g.cols == int(header[2].split()[1])


@pytest.mark.parametrize("point", [(1.0, 0.5), (2.0, 0.5), (1.5, 1.0), (1.0, 1.0)])
def test_points_touching_an_obstacle_edge_are_free_from_either_side(point):
    # obstacle cell (1, 0) = [1, 2] x [0, 1]: its left, right and top edges (and its top-left corner,
    # shared with no other obstacle) only touch it; the old check rejected the left edge and the
    # corner (the floor cell is the obstacle) but accepted the top edge
    occ = np.zeros((3, 4), bool)
    occ[0, 1] = True
    grid = OccupancyGrid(occ, resolution=0.5, origin=(-3.0, 7.0))
    world = grid.grid_units_to_world(point)
    np.testing.assert_array_equal(grid.check_point(world, "start"), world)
    cell = grid.query_cell(world)
    assert not grid.cell_is_occupied(cell)
    lo = grid.grid_units_to_world(cell)  # the cell's closed square contains the point
    assert np.all(world >= lo - 1e-12) and np.all(world <= lo + grid.resolution + 1e-12)
    from reference import reference_segment_free

    from ompl_improved_astar import astar

    r = astar(grid, world, grid.cell_to_world((3, 2)))
    assert r.found
    np.testing.assert_array_equal(r.path[0], world)
    units = grid.world_to_grid_units(r.path)
    assert all(reference_segment_free(occ, p, q) for p, q in zip(units[:-1], units[1:]))


def test_points_inside_or_between_obstacles_stay_rejected():
    occ = np.zeros((3, 4), bool)
    occ[0, 1] = occ[0, 2] = True  # two obstacle cells side by side
    grid = OccupancyGrid(occ)
    for p in [(1.5, 0.5), (2.0, 0.5)]:  # inside; on the edge shared by two obstacles
        with pytest.raises(QueryError):
            grid.check_point(p, "goal")


def test_inflation_by_a_radius_beyond_the_map():
    occ = np.zeros((3, 5), bool)
    occ[1, 2] = True
    g = OccupancyGrid(occ, resolution=0.1)
    for radius in (
        1.0,
        1e6,
        1e300,
    ):  # 1e300 used to fail with numpy's "Maximum allowed size exceeded"
        assert g.inflate(radius).occupied.all()
    just_below = math.hypot(3, 5) - 1e-2  # cells: the ordinary structuring element still applies
    np.testing.assert_array_equal(
        g.inflate(0.1 * just_below).occupied, _brute_inflate(occ, just_below)
    )
    free = OccupancyGrid(np.zeros((3, 5), bool))
    assert not free.inflate(1e300).occupied.any()


def test_ros_yaml_16_bit_image_keeps_its_grey_levels(tmp_path):
    # a partly explored 16-bit map: black 0 occupied, greys 30000 and 50000 unknown (p = 0.54 and
    # 0.24, between free_thresh and occupied_thresh), no white pixel. Scaling by the brightest pixel
    # instead of the 16-bit range turned the 50000 cell into free space.
    a = np.full((3, 4), 30000, np.uint16)
    a[0, 0] = 0
    a[2, 3] = 50000
    Image.fromarray(a).save(tmp_path / "m16.png")
    assert Image.open(tmp_path / "m16.png").mode.startswith("I")
    (tmp_path / "m16.yaml").write_text("image: m16.png\nresolution: 0.5\norigin: [0, 0, 0]\n")
    assert OccupancyGrid.from_ros_yaml(tmp_path / "m16.yaml").occupied.all()  # unknown -> obstacle
    known = OccupancyGrid.from_ros_yaml(tmp_path / "m16.yaml", unknown_is_occupied=False)
    want = np.zeros((3, 4), bool)
    want[2, 0] = True  # the black pixel; image row 0 is the top row
    np.testing.assert_array_equal(known.occupied, want)


# -- hardening (issue 11) -----------------------------------------------------------------


@pytest.mark.parametrize(
    "content, match",
    [
        (b"P5\n4 4\n0\n", "cannot read image"),  # maxval 0
        (b"P5\n4 4\n255\n\x00\x00", "truncated"),
        (b"P5\n99999999999 99999999999\n255\n", "more than a map may have"),
        (b"\x89PNG\r\n\x1a\n" + b"\x00" * 40, "cannot read image"),
    ],
)
def test_broken_images_are_format_errors(tmp_path, content, match):
    p = tmp_path / "m.pgm"
    p.write_bytes(content)
    with pytest.raises(MapFormatError, match=match):
        load_map(p)


def test_image_over_pillows_bomb_limit_loads(tmp_path, monkeypatch):
    # Pillow refuses images over 2 x MAX_IMAGE_PIXELS (179 Mpx by default) with DecompressionBombError:
    # a legitimate 16384^2 map could not be loaded; the loader applies its own limits instead
    from PIL import Image as PILImage

    p = tmp_path / "big.png"
    PILImage.fromarray(np.full((300, 200), 255, np.uint8)).save(p)
    monkeypatch.setattr(PILImage, "MAX_IMAGE_PIXELS", 1000)
    g = load_map(p)
    assert g.shape == (300, 200) and not g.occupied.any()
    assert PILImage.MAX_IMAGE_PIXELS == 1000  # restored


def test_png_claiming_more_pixels_than_its_bytes_allow_is_refused(tmp_path):
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", 30000, 30000, 8, 0, 0, 0, 0)  # 900 Mpx from a few bytes
    p = tmp_path / "bomb.png"
    p.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00" * 100))
                  + chunk(b"IEND", b""))
    with pytest.raises(MapFormatError, match="decompression bomb"):
        load_map(p)


@pytest.mark.parametrize("width", ["1000000000000", "100000000000000000000000", "-5", "1e3"])
def test_movingai_absurd_width_is_a_format_error(tmp_path, width):
    p = tmp_path / "m.map"
    p.write_text(f"type octile\nheight 1\nwidth {width}\nmap\n..\n")
    with pytest.raises(MapFormatError, match="width"):
        load_map(p)


def test_yaml_alias_bomb_is_refused_quickly(tmp_path):
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    for key in ("resolution", "origin", "image", "mode", "negate"):
        base = {"image": "m.pgm", "resolution": "0.1", "origin": "[0, 0, 0]"}
        base[key] = "*a8"
        y = tmp_path / f"{key}.yaml"
        y.write_text("\n".join(lines + [f"{k}: {v}" for k, v in base.items()]) + "\n")
        t0 = time.perf_counter()
        with pytest.raises(MapFormatError, match=key):
            load_map(y)
        assert time.perf_counter() - t0 < 2.0


def test_pgm_loads_as_bytes_not_float_images(tmp_path):
    import tracemalloc

    rows, cols = 1024, 2048
    img = np.full((rows, cols), 254, np.uint8)
    img[::7, ::5] = 0
    p = tmp_path / "m.pgm"
    p.write_bytes(b"P5\n%d %d\n255\n" % (cols, rows) + img.tobytes())
    tracemalloc.start()
    try:
        g = load_map(p, 0.05)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak <= 3 * rows * cols, f"{peak / (rows * cols):.1f} bytes per cell"  # was 24+ (RGB float64)
    np.testing.assert_array_equal(g.occupied, (img == 0)[::-1])


def test_plain_image_and_ros_yaml_share_the_unknown_rule(tmp_path):
    # map_server grey (205, "unknown") was free in a plain image but an obstacle from the YAML
    y = _ros_map(tmp_path, [[0, 205, 254]])
    from_yaml = load_map(y)
    from_image = load_map(tmp_path / "m.pgm", 1.0)
    np.testing.assert_array_equal(from_image.occupied, from_yaml.occupied)
    np.testing.assert_array_equal(from_image.occupied, [[1, 1, 0]])


def test_messages_name_image_rows(tmp_path):
    img = np.full((10, 4), 254, np.uint8)
    img[2, 1] = 0  # image row 2 from the top = grid row 7
    p = tmp_path / "m.pgm"
    Image.fromarray(img).save(p)
    g = load_map(p)
    with pytest.raises(QueryError, match=r"col 1, row 7; image row 2 from the top"):
        g.check_point((1.5, 7.5))
    with pytest.raises(QueryError, match=r"image row 2"):
        g.check_cell((1, 7))
    assert "image row" not in OccupancyGrid(np.ones((2, 2))).cell_label(0, 0)


@pytest.mark.parametrize("resolution", [1e-320, 5e-324])
def test_subnormal_resolution_is_refused(resolution):
    with pytest.raises(InputError, match="resolution"):
        OccupancyGrid(np.zeros((10, 10)), resolution)


def test_huge_cell_index_is_reported_exactly():
    g = OccupancyGrid(np.zeros((4, 4)))
    with pytest.raises(QueryError, match="col 9223372036854775808, row 0"):
        g.check_cell((2**63, 0))
