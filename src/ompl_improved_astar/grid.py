"""
grid.py
-------

Occupancy grids that know their world frame, and obstacle inflation. The
file readers live in :mod:`ompl_improved_astar.io` (the ``from_*`` class
methods here call them).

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

import numpy as np

from ._checks import non_negative, positive
from .errors import InputError, QueryError
from .typed import ArrayLike, NDArray, Number, PointLike

__all__ = ["OccupancyGrid"]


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
        *,
        image_rows: bool = False,
        copy: bool = True,
    ) -> None:
        occ = np.asarray(occupied)
        if occ.ndim != 2:
            raise InputError(f"`occupied` must be a 2-D array, got shape {occ.shape}")
        if occ.shape[0] < 1 or occ.shape[1] < 1:
            raise InputError(f"`occupied` must not be empty, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            if not np.issubdtype(occ.dtype, np.number):
                raise InputError(f"`occupied` must be boolean or numeric, got dtype {occ.dtype}")
            occ = occ != 0
            copy = False  # a new array already
        resolution = positive(resolution, "resolution")
        origin = np.asarray(origin, dtype=np.float64)
        if origin.shape != (2,) or not np.all(np.isfinite(origin)):
            raise InputError(f"`origin` must be two finite numbers (x, y), got {origin.tolist()!r}")
        _check_frame(resolution, origin, occ.shape)
        if copy or not occ.flags.c_contiguous:
            occ = np.array(occ, dtype=np.bool_, order="C", copy=True)  # never freeze the caller's array
        self._occupied = occ
        self._occupied.setflags(write=False)
        self._u8 = self._occupied.view(np.uint8)
        self.resolution = resolution
        self.origin = origin
        self.origin.setflags(write=False)
        self.name = name
        #: True when the grid came from an image (file row 0 = the top row): messages also
        #: name the image row a user sees in an image viewer
        self.image_rows = bool(image_rows)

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
        """Number of rows (cells along y)."""
        return self._occupied.shape[0]

    @property
    def cols(self) -> int:
        """Number of columns (cells along x)."""
        return self._occupied.shape[1]

    @property
    def bounds(self) -> NDArray[np.float64]:
        """(2, 2) float, metres: [[xmin, ymin], [xmax, ymax]]."""
        lo = self.origin
        hi = lo + self.resolution * np.array([self.cols, self.rows], dtype=np.float64)
        return np.array([lo, hi])

    @property
    def free_fraction(self) -> float:
        """Fraction of free cells."""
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

    __hash__ = None  # type: ignore[assignment]  # unhashable (mutable-looking container); compare by value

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
        options: list[tuple[int, ...]] = []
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

    def cell_label(self, col: int, row: int) -> str:
        """``"col c, row r"`` as messages name a cell (plus the image row, counted from the top, for images)."""
        label = f"col {col}, row {row}"
        if self.image_rows and 0 <= row < self.rows:
            label += f"; image row {self.rows - 1 - row} from the top"
        return label

    def cell_is_occupied(self, cell: PointLike) -> bool:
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
                f"{what} ({p[0]:g}, {p[1]:g}) lies in occupied cell ({self.cell_label(int(cell[0]), int(cell[1]))})"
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
        c, r = _cell_ints(cell, what)
        if not (0 <= c < self.cols and 0 <= r < self.rows):
            raise QueryError(f"{what} cell (col {c}, row {r}) lies outside the {self.cols}x{self.rows} grid")
        if self._occupied[r, c]:
            raise QueryError(f"{what} cell ({self.cell_label(c, r)}) is occupied")
        return np.array([c, r], dtype=np.int64)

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
        radius = non_negative(radius, "radius")
        if radius == 0.0:
            return OccupancyGrid(self._occupied, self.resolution, self.origin, self.name,
                                 image_rows=self.image_rows)
        from . import _core

        r = radius / self.resolution
        if r >= math.hypot(self.rows, self.cols):
            # every cell centre is within the grid's diagonal of every obstacle (and a huge
            # radius would ask for a structuring element of astronomical size)
            full = np.full(self.shape, bool(self._occupied.any()))
            return OccupancyGrid(full | self._occupied, self.resolution, self.origin, self.name,
                                 image_rows=self.image_rows, copy=False)
        k = int(math.ceil(r + 0.5))
        d = np.arange(-k, k + 1)
        dc, dr = np.meshgrid(d, d, indexing="xy")
        # distance from a cell centre to the square of a cell offset by (dc, dr)
        gx = np.maximum(np.abs(dc) - 0.5, 0.0)
        gy = np.maximum(np.abs(dr) - 0.5, 0.0)
        inside = gx * gx + gy * gy <= r * r * (1.0 + 1e-12)
        offsets = np.ascontiguousarray(np.stack([dc[inside], dr[inside]], axis=1), dtype=np.int32)
        out = _core.inflate(self._u8, offsets)
        return OccupancyGrid(np.asarray(out).astype(np.bool_), self.resolution, self.origin, self.name,
                             image_rows=self.image_rows, copy=False)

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
        image_rows: bool | None = None,
        copy: bool = True,
    ) -> OccupancyGrid:
        """
        A grid from a 2-D array (nonzero = obstacle).

        ``top_row_first=True`` reads the array like an image (row 0 = largest y;
        messages then also name image rows, unless ``image_rows=False``).
        ``copy=False`` adopts a C-contiguous bool array without copying it (it
        becomes read-only): for loaders of large maps.
        """
        occ = np.asarray(occupied)
        if occ.ndim != 2:
            raise InputError(f"`occupied` must be a 2-D array, got shape {occ.shape}")
        if top_row_first:
            occ = occ[::-1]
        rows_named = top_row_first if image_rows is None else image_rows
        return cls(occ, resolution, origin, name, image_rows=rows_named, copy=copy)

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
        """A grid from a PNG/PGM image: dark pixels are obstacles (see :func:`~ompl_improved_astar.io.load_image`)."""
        from .io.images import load_image

        return load_image(path, resolution, origin, occupied_thresh=occupied_thresh, negate=negate)

    @classmethod
    def from_ros_yaml(cls, path: str | os.PathLike, *, unknown_is_occupied: bool = True) -> OccupancyGrid:
        """A grid from a ROS ``map_server`` YAML file (see :func:`~ompl_improved_astar.io.load_ros_yaml`)."""
        from .io.ros import load_ros_yaml

        return load_ros_yaml(path, unknown_is_occupied=unknown_is_occupied)

    @classmethod
    def from_movingai(cls, path: str | os.PathLike) -> OccupancyGrid:
        """A grid from a Moving AI ``.map`` file (see :func:`~ompl_improved_astar.io.load_movingai`)."""
        from .io.movingai import load_movingai

        return load_movingai(path)

    @classmethod
    def load(cls, path: str | os.PathLike, resolution: Number | None = None) -> OccupancyGrid:
        """Load a map by its suffix (see :func:`~ompl_improved_astar.io.load_map`)."""
        from .io import load_map

        return load_map(path, resolution)


#: a cell must span at least this many floating-point steps of the map's coordinates
_MIN_STEPS_PER_CELL = 2.0**20


def _check_frame(resolution: float, origin: NDArray[np.float64], shape: tuple[int, ...]) -> None:
    """Refuse a resolution/origin whose cells the float64 coordinates cannot tell apart."""
    rows, cols = shape[0], shape[1]
    with np.errstate(over="ignore"):
        far = origin + resolution * np.array([cols, rows], dtype=np.float64)
    if not np.all(np.isfinite(far)):
        raise InputError(
            f"`resolution` {resolution!r} m x {cols}x{rows} cells from origin {origin.tolist()!r} "
            "overflows the float range"
        )
    extent = float(max(np.max(np.abs(origin)), np.max(np.abs(far))))
    smallest = float(np.spacing(extent)) * _MIN_STEPS_PER_CELL
    if resolution < smallest:
        raise InputError(
            f"`resolution` {resolution!r} m is too small for a map reaching {extent:g} m from (0, 0): "
            f"a cell must be at least {smallest:.3g} m (2**20 floating-point steps) to be told apart"
        )


def _cell_ints(cell: ArrayLike, what: str) -> tuple[int, int]:
    """(col, row) as exact Python ints (any size: the range check comes after), or QueryError."""
    try:
        a = np.asarray(cell)
        if a.dtype == object:
            vals = [v for v in a.reshape(-1)]
        else:
            vals = list(a.reshape(-1))
    except (TypeError, ValueError):
        raise QueryError(f"{what} cell {cell!r} is not two integers (col, row)") from None
    out = []
    for v in vals:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer, float, np.floating)):
            out = None
            break
        if isinstance(v, (float, np.floating)):
            if not math.isfinite(v) or v != math.floor(v):
                out = None
                break
        out.append(int(v))
    if out is None or len(out) != 2:
        shown = a.tolist() if isinstance(a, np.ndarray) else cell
        raise QueryError(f"{what} cell must be two integers (col, row), got {shown!r}")
    return out[0], out[1]


#: names that moved to :mod:`ompl_improved_astar.io` (still importable from here for one release)
_MOVED = {"load_map": "load_map", "MOVINGAI_PASSABLE": "movingai", "MOVINGAI_BLOCKED": "movingai"}


def __getattr__(name: str) -> object:
    if name in _MOVED:
        from . import io

        return getattr(io if name == "load_map" else io.movingai, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
