"""
grid.py
-------

Occupancy grids that know their world frame, their loaders (ROS map_server
YAML + PGM/PNG, Moving AI ``.map``, plain images, numpy arrays) and obstacle
inflation.

Convention (the only place it is implemented):

* ``occupied`` is a ``(rows, cols)`` bool array indexed ``[row, col]``; **row
  increases with world y** (row 0 is the bottom row, the smallest y).
* A cell is named ``(col, row)``; cell ``(c, r)`` is the square
  ``[x0 + c*res, x0 + (c+1)*res] x [y0 + r*res, y0 + (r+1)*res]`` and its
  centre is ``(x0 + (c+0.5)*res, y0 + (r+0.5)*res)``.
* World points are ``(x, y)`` in metres; *grid units* are the continuous
  coordinates ``((x - x0)/res, (y - y0)/res)`` used by the compiled core.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .errors import InputError, MapFileNotFoundError, MapFormatError, QueryError
from .typed import ArrayLike, NDArray, Number

__all__ = ["OccupancyGrid", "load_map"]

#: Moving AI terrain characters: passable and blocked.
MOVINGAI_PASSABLE = frozenset(".GS")
MOVINGAI_BLOCKED = frozenset("@OTW")


class OccupancyGrid:
    """
    A boolean obstacle grid with a resolution (metres per cell) and an origin.

    Parameters
    ----------
    occupied : (rows, cols) bool
      True where a cell is an obstacle, indexed ``[row, col]``, row 0 at the
      smallest y.
    resolution : float
      Cell side in metres, > 0.
    origin : (2,) float
      World coordinates (metres) of the lower-left corner of cell (0, 0).
    name : str or None
      A label for messages and plots (e.g. the file name).

    Grids are immutable: every operation returns a new grid.
    """

    def __init__(
        self,
        occupied: ArrayLike,
        resolution: Number = 1.0,
        origin: ArrayLike = (0.0, 0.0),
        name: str | None = None,
    ):
        occ = np.asarray(occupied)
        if occ.ndim != 2:
            raise InputError(f"`occupied` must be a 2-D array, got shape {occ.shape}")
        if occ.shape[0] < 1 or occ.shape[1] < 1:
            raise InputError(f"`occupied` must not be empty, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            if not np.issubdtype(occ.dtype, np.number):
                raise InputError(f"`occupied` must be boolean or numeric, got dtype {occ.dtype}")
            occ = occ != 0
        resolution = float(resolution)
        if not math.isfinite(resolution) or resolution <= 0.0:
            raise InputError(f"`resolution` must be a finite number > 0, got {resolution!r}")
        origin = np.asarray(origin, dtype=np.float64)
        if origin.shape != (2,) or not np.all(np.isfinite(origin)):
            raise InputError(f"`origin` must be two finite numbers (x, y), got {origin.tolist()!r}")
        self._occupied = np.array(occ, dtype=np.bool_, order="C", copy=True)  # never freeze the caller's array
        self._occupied.setflags(write=False)
        self._u8 = self._occupied.view(np.uint8)
        self.resolution = resolution
        self.origin = origin
        self.origin.setflags(write=False)
        self.name = name
        self._search = None  # lazily built compiled A* workspace (search.py)

    # -- basic properties ---------------------------------------------------------------

    @property
    def occupied(self) -> NDArray[np.bool_]:
        """(rows, cols) bool, read-only, indexed [row, col]."""
        return self._occupied

    @property
    def occupied_u8(self) -> NDArray[np.uint8]:
        """The same array as C-contiguous uint8 (what the compiled core takes)."""
        return self._u8

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols)."""
        return self._occupied.shape

    @property
    def rows(self) -> int:
        return self._occupied.shape[0]

    @property
    def cols(self) -> int:
        return self._occupied.shape[1]

    @property
    def bounds(self) -> NDArray[np.float64]:
        """(2, 2) float, metres: [[xmin, ymin], [xmax, ymax]]."""
        lo = self.origin
        hi = lo + self.resolution * np.array([self.cols, self.rows], dtype=np.float64)
        return np.array([lo, hi])

    @property
    def free_fraction(self) -> float:
        return float(1.0 - self._occupied.mean())

    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return (
            f"<OccupancyGrid{label} {self.cols}x{self.rows} cells, resolution {self.resolution:g} m, "
            f"origin ({self.origin[0]:g}, {self.origin[1]:g})>"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, OccupancyGrid):
            return NotImplemented
        return (
            self.shape == other.shape
            and self.resolution == other.resolution
            and bool(np.all(self.origin == other.origin))
            and bool(np.array_equal(self._occupied, other._occupied))
        )

    __hash__ = None  # mutable-looking container semantics; compare by value

    # -- conversions (the one place the convention lives) -------------------------------

    def world_to_grid_units(self, points: ArrayLike) -> NDArray[np.float64]:
        """(..., 2) metres -> (..., 2) continuous cell units ((x - x0)/res, (y - y0)/res)."""
        p = np.asarray(points, dtype=np.float64)
        return (p - self.origin) / self.resolution

    def grid_units_to_world(self, units: ArrayLike) -> NDArray[np.float64]:
        """(..., 2) cell units -> (..., 2) metres."""
        u = np.asarray(units, dtype=np.float64)
        return u * self.resolution + self.origin

    def world_to_cell(self, points: ArrayLike) -> NDArray[np.int64]:
        """
        (..., 2) metres -> (..., 2) int (col, row) of the containing cell.

        A point on the grid's upper or right border belongs to the last cell.
        Points outside the grid give indices outside ``[0, cols) x [0, rows)``.
        """
        u = np.floor(self.world_to_grid_units(points)).astype(np.int64)
        hi = self.bounds[1]
        p = np.asarray(points, dtype=np.float64)
        u[..., 0] = np.where(p[..., 0] == hi[0], self.cols - 1, u[..., 0])
        u[..., 1] = np.where(p[..., 1] == hi[1], self.rows - 1, u[..., 1])
        return u

    def cell_to_world(self, cells: ArrayLike) -> NDArray[np.float64]:
        """(..., 2) int (col, row) -> (..., 2) metres of the cell centres."""
        c = np.asarray(cells, dtype=np.float64)
        return (c + 0.5) * self.resolution + self.origin

    def query_cell(self, point: ArrayLike) -> NDArray[np.int64]:
        """
        (2,) metres -> (2,) int (col, row): the cell a query point plans from.

        Like :meth:`world_to_cell`, except that a point on a grid line (within
        1e-9 cells, the line-of-sight tolerance) between an obstacle cell and a
        free cell gets the free cell: touching an obstacle edge from outside is
        free (the collision rule), whichever side of the line the obstacle is.
        """
        p = np.asarray(point, dtype=np.float64)
        cell = self.world_to_cell(p)
        if not self.cell_is_occupied(cell):
            return cell
        u = self.world_to_grid_units(p)
        options = []
        for axis in (0, 1):
            line = round(float(u[axis]))
            if abs(float(u[axis]) - line) <= 1e-9:
                options.append((line, line - 1))
            else:
                options.append((int(cell[axis]),))
        for c in options[0]:
            for r in options[1]:
                if not self.cell_is_occupied((c, r)):
                    return np.array([c, r], dtype=np.int64)
        return cell

    def contains(self, point: ArrayLike) -> bool:
        """True iff the world point (x, y) lies in the grid's closed bounds."""
        p = np.asarray(point, dtype=np.float64)
        lo, hi = self.bounds
        return bool(np.all(np.isfinite(p)) and np.all(p >= lo) and np.all(p <= hi))

    def cell_is_occupied(self, cell: ArrayLike) -> bool:
        """True iff cell (col, row) is an obstacle or outside the grid."""
        c, r = (int(v) for v in cell)
        if not (0 <= c < self.cols and 0 <= r < self.rows):
            return True
        return bool(self._occupied[r, c])

    def check_point(self, point: ArrayLike, what: str = "point") -> NDArray[np.float64]:
        """
        Validate a world query point and return it as a (2,) float array.

        Raises
        ------
        QueryError
          If the point is not two finite numbers, lies outside the grid, or
          lies in an occupied cell. The message names ``what``.
        """
        try:
            p = np.asarray(point, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise QueryError(f"{what} {point!r} is not two numbers") from exc
        if p.shape != (2,):
            raise QueryError(f"{what} must be two numbers (x, y), got {np.asarray(point).tolist()!r}")
        if not np.all(np.isfinite(p)):
            raise QueryError(f"{what} ({p[0]}, {p[1]}) is not finite")
        if not self.contains(p):
            (x0, y0), (x1, y1) = self.bounds
            raise QueryError(
                f"{what} ({p[0]:g}, {p[1]:g}) lies outside the map bounds "
                f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}]"
            )
        from . import _core

        u = self.world_to_grid_units(p)
        free = _core.point_free(self._u8, float(u[0]), float(u[1]))
        cell = self.world_to_cell(p)
        # on the edge of an obstacle cell, touching it from a free cell is fine (query_cell)
        if self.cell_is_occupied(cell) and (not free or self.cell_is_occupied(self.query_cell(p))):
            raise QueryError(
                f"{what} ({p[0]:g}, {p[1]:g}) lies in occupied cell (col {cell[0]}, row {cell[1]})"
            )
        if not free:
            raise QueryError(
                f"{what} ({p[0]:g}, {p[1]:g}) touches obstacles on two sides (a corner or edge shared "
                "by obstacle cells, or a corner of the map)"
            )
        return p

    def check_cell(self, cell: ArrayLike, what: str = "cell") -> NDArray[np.int64]:
        """
        Validate a query cell (col, row) and return it as a (2,) int array.

        Raises
        ------
        QueryError
          If it is not two integers, lies outside the grid or is occupied.
        """
        try:
            c = np.asarray(cell, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise QueryError(f"{what} cell {cell!r} is not two integers (col, row)") from exc
        if c.shape != (2,) or not np.all(np.isfinite(c)) or not np.all(c == np.round(c)):
            raise QueryError(f"{what} cell must be two integers (col, row), got {np.asarray(cell).tolist()!r}")
        ci = c.astype(np.int64)
        if not (0 <= ci[0] < self.cols and 0 <= ci[1] < self.rows):
            raise QueryError(
                f"{what} cell (col {ci[0]}, row {ci[1]}) lies outside the {self.cols}x{self.rows} grid"
            )
        if self._occupied[ci[1], ci[0]]:
            raise QueryError(f"{what} cell (col {ci[0]}, row {ci[1]}) is occupied")
        return ci

    # -- derived grids --------------------------------------------------------------------

    def inflate(self, radius: Number) -> OccupancyGrid:
        """
        Grow obstacles by a robot radius.

        A free cell becomes occupied when its centre lies within ``radius``
        metres (inclusive) of an obstacle cell's square (exact Euclidean
        distance, the configuration-space obstacle of a disc robot sampled at
        cell centres).

        Parameters
        ----------
        radius : float
          Robot radius in metres, >= 0. 0 returns an equal grid.
        """
        radius = float(radius)
        if not math.isfinite(radius) or radius < 0.0:
            raise InputError(f"`radius` must be a finite number >= 0, got {radius!r}")
        if radius == 0.0:
            return OccupancyGrid(self._occupied, self.resolution, self.origin, self.name)
        from . import _core

        r = radius / self.resolution
        if r >= math.hypot(self.rows, self.cols):
            # every cell centre is within the grid's diagonal of every obstacle (and a huge
            # radius would ask for a structuring element of astronomical size)
            full = np.full(self.shape, bool(self._occupied.any()))
            return OccupancyGrid(full | self._occupied, self.resolution, self.origin, self.name)
        k = int(math.ceil(r + 0.5))
        d = np.arange(-k, k + 1)
        dc, dr = np.meshgrid(d, d, indexing="xy")
        # distance from a cell centre to the square of a cell offset by (dc, dr)
        gx = np.maximum(np.abs(dc) - 0.5, 0.0)
        gy = np.maximum(np.abs(dr) - 0.5, 0.0)
        inside = gx * gx + gy * gy <= r * r * (1.0 + 1e-12)
        offsets = np.ascontiguousarray(np.stack([dc[inside], dr[inside]], axis=1), dtype=np.int32)
        out = _core.inflate(self._u8, offsets)
        return OccupancyGrid(out.astype(bool), self.resolution, self.origin, self.name)

    # -- constructors -------------------------------------------------------------------

    @classmethod
    def from_array(
        cls,
        occupied: ArrayLike,
        resolution: Number = 1.0,
        origin: ArrayLike = (0.0, 0.0),
        *,
        top_row_first: bool = False,
        name: str | None = None,
    ) -> OccupancyGrid:
        """
        A grid from a 2-D array (nonzero = obstacle).

        ``top_row_first=True`` reads the array like an image (row 0 = largest y).
        """
        occ = np.asarray(occupied)
        if occ.ndim != 2:
            raise InputError(f"`occupied` must be a 2-D array, got shape {occ.shape}")
        if top_row_first:
            occ = occ[::-1]
        return cls(occ, resolution, origin, name)

    @classmethod
    def from_image(
        cls,
        path: str | os.PathLike,
        resolution: Number = 1.0,
        origin: ArrayLike = (0.0, 0.0),
        *,
        occupied_thresh: float = 0.65,
        negate: bool = False,
    ) -> OccupancyGrid:
        """
        A grid from a PNG/PGM image: dark pixels are obstacles.

        Pixel value v (0..255, colour averaged; 16-bit images are scaled from
        0..65535) gives occupancy probability
        ``p = (255 - v) / 255`` (``v / 255`` with ``negate``); cells with
        ``p > occupied_thresh`` are obstacles. Image row 0 is the top.
        """
        _check_resolution(resolution, path)
        values = _read_image(Path(path))
        p = values / 255.0 if negate else (255.0 - values) / 255.0
        return cls(p[::-1] > occupied_thresh, resolution, origin, Path(path).name)

    @classmethod
    def from_ros_yaml(cls, path: str | os.PathLike, *, unknown_is_occupied: bool = True) -> OccupancyGrid:
        """
        A grid from a ROS ``map_server`` YAML file and its PGM/PNG image.

        Reads ``image`` (relative to the YAML file), ``resolution``, ``origin``
        ``[x, y, yaw]`` (yaw must be 0), ``negate``, ``occupied_thresh``,
        ``free_thresh`` and ``mode`` (``trinary`` default, ``scale`` or
        ``raw``). Cells that are neither free nor occupied (unknown) are
        obstacles unless ``unknown_is_occupied=False``.
        """
        import yaml

        path = Path(path)
        if not path.is_file():
            raise MapFileNotFoundError(f"map file {str(path)!r} does not exist")
        try:
            meta = yaml.safe_load(path.read_text())
        except (yaml.YAMLError, UnicodeDecodeError) as exc:
            raise MapFormatError(f"{path}: not valid YAML ({exc})") from exc
        if not isinstance(meta, dict):
            raise MapFormatError(f"{path}: expected a YAML mapping of map_server keys")
        for key in ("image", "resolution", "origin"):
            if key not in meta:
                raise MapFormatError(f"{path}: missing required key {key!r}")
        try:
            resolution = float(meta["resolution"])
        except (TypeError, ValueError):
            raise MapFormatError(f"{path}: resolution {meta['resolution']!r} is not a number") from None
        _check_resolution(resolution, path)
        origin = meta["origin"]
        if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3):
            raise MapFormatError(f"{path}: origin must be [x, y, yaw], got {origin!r}")
        try:
            origin = [float(v) for v in origin]
        except (TypeError, ValueError):
            raise MapFormatError(f"{path}: origin {meta['origin']!r} is not numbers") from None
        if not all(math.isfinite(v) for v in origin):
            raise MapFormatError(f"{path}: origin {origin!r} is not finite")
        if len(origin) == 3 and origin[2] != 0.0:
            raise MapFormatError(f"{path}: rotated maps are not supported (origin yaw {origin[2]!r} != 0)")
        mode = str(meta.get("mode", "trinary"))
        if mode not in ("trinary", "scale", "raw"):
            raise MapFormatError(f"{path}: mode {mode!r} is not one of trinary, scale, raw")
        try:
            negate = int(meta.get("negate", 0))
            occ_t = float(meta.get("occupied_thresh", 0.65))
            free_t = float(meta.get("free_thresh", 0.196))
        except (TypeError, ValueError) as exc:
            raise MapFormatError(f"{path}: bad negate/occupied_thresh/free_thresh ({exc})") from None
        if negate not in (0, 1):
            raise MapFormatError(f"{path}: negate must be 0 or 1, got {meta.get('negate')!r}")
        if not (0.0 <= free_t <= occ_t <= 1.0):
            raise MapFormatError(
                f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1, got {free_t!r}, {occ_t!r}"
            )
        image_path = Path(str(meta["image"]))
        if not image_path.is_absolute():
            image_path = path.parent / image_path
        values = _read_image(image_path)
        if mode == "raw":
            occupied = values >= occ_t * 100.0
            unknown = values > 100.0
            occupied = np.where(unknown, unknown_is_occupied, occupied)
        else:
            p = values / 255.0 if negate else (255.0 - values) / 255.0
            occupied = p > occ_t
            unknown = ~occupied & ~(p < free_t)
            if unknown_is_occupied:
                occupied = occupied | unknown
        return cls(occupied[::-1], resolution, origin[:2], path.name)

    @classmethod
    def from_movingai(cls, path: str | os.PathLike) -> OccupancyGrid:
        """
        A grid from a Moving AI ``.map`` file (``type octile``; ``.GS``
        passable, ``@OTW`` blocked; CRLF tolerated).

        World x = column, y = row of the file, resolution 1, origin (0, 0):
        array row r is file row r.
        """
        path = Path(path)
        if not path.is_file():
            raise MapFileNotFoundError(f"map file {str(path)!r} does not exist")
        try:
            lines = path.read_text(encoding="ascii").splitlines()
        except UnicodeDecodeError as exc:
            raise MapFormatError(f"{path}: not an ASCII Moving AI map ({exc})") from None
        return cls(_parse_movingai(lines, str(path)), 1.0, (0.0, 0.0), path.name)

    @classmethod
    def load(cls, path: str | os.PathLike, resolution: Number | None = None) -> OccupancyGrid:
        """Load a map by its suffix: ``.yaml/.yml`` (ROS), ``.map`` (Moving AI), ``.png/.pgm``."""
        return load_map(path, resolution)


def load_map(path: str | os.PathLike, resolution: Number | None = None) -> OccupancyGrid:
    """
    Load a map by its suffix.

    ``.yaml``/``.yml``: ROS map_server; ``.map``: Moving AI; ``.png``/``.pgm``/
    ``.ppm``/``.bmp``: plain image with ``resolution`` (default 1 m/cell),
    dark = obstacle.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if not p.exists():
        raise MapFileNotFoundError(f"map file {str(p)!r} does not exist")
    if suffix in (".yaml", ".yml"):
        return OccupancyGrid.from_ros_yaml(p)
    if suffix == ".map":
        return OccupancyGrid.from_movingai(p)
    if suffix in (".png", ".pgm", ".ppm", ".bmp"):
        return OccupancyGrid.from_image(p, 1.0 if resolution is None else resolution)
    raise MapFormatError(f"{p}: unknown map format {suffix!r} (expected .yaml, .map, .png or .pgm)")


def _check_resolution(resolution, source) -> None:
    try:
        r = float(resolution)
    except (TypeError, ValueError):
        raise InputError(f"{source}: resolution {resolution!r} is not a number") from None
    if not math.isfinite(r) or r <= 0.0:
        raise InputError(f"{source}: resolution must be > 0, got {resolution!r}")


def _read_image(path: Path) -> NDArray[np.float64]:
    """Grey values 0..255 of an image, (rows, cols) float, row 0 = top of the image."""
    from PIL import Image, UnidentifiedImageError

    if not path.is_file():
        raise MapFileNotFoundError(f"image file {str(path)!r} does not exist")
    try:
        with Image.open(path) as im:
            im.load()
            if im.mode in ("I", "I;16", "I;16B", "I;16L", "F"):
                a = np.asarray(im, dtype=np.float64)
                if a.size and a.max() > 255:
                    # 16-bit images: scale their full range (65535 = white), not their brightest pixel
                    # (which would turn a mid-grey "unknown" map into free space)
                    top = 65535.0 if im.mode.startswith("I;16") or a.max() <= 65535 else a.max()
                    a = a * (255.0 / top)
            else:
                a = np.asarray(im.convert("RGBA" if "A" in im.getbands() else "RGB"), dtype=np.float64)
                a = a[..., :3].mean(axis=2)
    except (UnidentifiedImageError, OSError, SyntaxError) as exc:
        raise MapFormatError(f"{path}: cannot read image ({exc})") from None
    if a.ndim != 2 or a.size == 0:
        raise MapFormatError(f"{path}: image has no pixels")
    return a


def _parse_movingai(lines: list[str], source: str) -> NDArray[np.bool_]:
    """Parse the lines of a Moving AI map; rows in file order (row 0 = first map line)."""
    lines = [ln.rstrip("\r") for ln in lines]
    if len(lines) < 4:
        raise MapFormatError(f"{source}: too short for a Moving AI map header (4 lines)")

    def header(i: int, key: str) -> str:
        parts = lines[i].split()
        if len(parts) < 1 or parts[0].lower() != key:
            raise MapFormatError(f"{source}: line {i + 1} should start with {key!r}, got {lines[i]!r}")
        return " ".join(parts[1:])

    kind = header(0, "type")
    if kind != "octile":
        raise MapFormatError(f"{source}: map type {kind!r} is not supported (expected 'octile')")
    dims = {}
    for i, key in ((1, "height"), (2, "width")):
        val = header(i, key)
        try:
            dims[key] = int(val)
        except ValueError:
            raise MapFormatError(f"{source}: line {i + 1}: {key} {val!r} is not an integer") from None
        if dims[key] < 1:
            raise MapFormatError(f"{source}: line {i + 1}: {key} must be >= 1, got {dims[key]}")
    if lines[3].strip().lower() != "map":
        raise MapFormatError(f"{source}: line 4 should be 'map', got {lines[3]!r}")
    height, width = dims["height"], dims["width"]
    body = lines[4:]
    while body and body[-1] == "":
        body.pop()
    if len(body) != height:
        raise MapFormatError(f"{source}: header says height {height} but the map has {len(body)} rows")
    allowed = MOVINGAI_PASSABLE | MOVINGAI_BLOCKED
    occ = np.empty((height, width), dtype=np.bool_)
    for r, row in enumerate(body):
        if len(row) != width:
            raise MapFormatError(
                f"{source}: line {r + 5}: row {r} has {len(row)} characters, header says width {width}"
            )
        bad = set(row) - allowed
        if bad:
            ch = sorted(bad)[0]
            raise MapFormatError(
                f"{source}: line {r + 5}, column {row.index(ch)}: unknown terrain character {ch!r}"
            )
        occ[r] = [ch in MOVINGAI_BLOCKED for ch in row]
    return occ
