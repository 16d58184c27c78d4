"""
io/images.py
------------

Plain images (PNG, PGM, PPM, BMP) as occupancy grids, and the pixel reader
the ROS map_server loader (:mod:`.ros`) shares.

Pixels are read as small integer *codes* (the 8-bit grey value, the sum of
the three colour channels, or the 16-bit value) with a lookup table of their
grey values 0..255; classifying a map is one table lookup per pixel, so a
large 8-bit map costs one byte per cell while it is read and one byte per
cell as a grid (never a float image). Raw (``P5``) 8-bit PGM files are read
directly with NumPy; everything else goes through Pillow.

Limits (each a clean :class:`~ompl_improved_astar.errors.MapFormatError`):
at most :data:`MAX_MAP_CELLS` pixels, and at most :data:`MAX_PIXELS_PER_BYTE`
pixels per byte of the file (no format read here compresses more, so a file
claiming more is corrupt or a decompression bomb).
"""

from __future__ import annotations

import math
import os
import re
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, MapFileNotFoundError, MapFormatError
from ..grid import OccupancyGrid
from ..typed import ArrayLike, NDArray, Number

__all__ = [
    "IMAGE_SUFFIXES",
    "MAX_MAP_CELLS",
    "MAX_PIXELS_PER_BYTE",
    "FREE_THRESH",
    "OCCUPIED_THRESH",
    "GreyImage",
    "load_image",
    "read_grey",
    "read_grey_image",
    "trinary",
    "check_resolution",
]

#: file suffixes read as plain images by :func:`~ompl_improved_astar.io.load_map`
IMAGE_SUFFIXES = (".png", ".pgm", ".ppm", ".bmp")
#: the most cells a map may have: 2**30 (32768 x 32768), one GiB at one byte per cell
MAX_MAP_CELLS = 2**30
#: pixels per file byte above which an image is refused (deflate, PNG's coding, tops out near 1032)
MAX_PIXELS_PER_BYTE = 1100
#: map_server's default thresholds on the occupancy probability p = (255 - v) / 255
OCCUPIED_THRESH = 0.65
FREE_THRESH = 0.196

_PIL_LOCK = threading.Lock()
_PNM_HEADER = re.compile(rb"P5(?:\s|#[^\n]*\n)+(\d+)(?:\s|#[^\n]*\n)+(\d+)(?:\s|#[^\n]*\n)+(\d+)\s")


@dataclass
class GreyImage:
    """
    An image's pixels as integer codes and the grey value of each code.

    Attributes
    ----------
    codes : (rows, cols) integer array, or float64 for float images
      Row 0 is the top row of the image.
    values : (k,) float64 or None
      ``values[code]`` is the grey value 0..255 of a code (None: ``codes``
      are grey values already).
    """

    codes: NDArray
    values: NDArray[np.float64] | None

    @property
    def shape(self) -> tuple[int, int]:
        return self.codes.shape  # type: ignore[return-value]

    def grey(self) -> NDArray[np.float64]:
        """The grey values 0..255 as a float64 array (8 bytes per pixel: for small images)."""
        return np.asarray(self.codes, dtype=np.float64) if self.values is None else self.values[self.codes]

    def classify(self, rule: Callable[[NDArray[np.float64]], NDArray[np.bool_]]) -> NDArray[np.bool_]:
        """
        ``rule(grey values) -> bool`` applied to every pixel, as a C-contiguous
        (rows, cols) bool array in **grid order** (row 0 = the image's bottom row).
        """
        flipped = self.codes[::-1]
        if self.values is None:
            return np.ascontiguousarray(rule(flipped))
        table = np.asarray(rule(self.values), dtype=np.bool_)
        return table[flipped]  # fancy indexing: a new C-contiguous array, one byte per cell


def check_resolution(resolution: object, source: object) -> float:
    """``resolution`` as a float > 0; InputError naming ``source`` (a file) otherwise."""
    try:
        r = float(resolution)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{source}: resolution {resolution!r} is not a number") from None
    if not math.isfinite(r) or r <= 0.0:
        raise InputError(f"{source}: resolution must be > 0, got {resolution!r}")
    return r


def trinary(
    negate: bool = False,
    occupied_thresh: float = OCCUPIED_THRESH,
    free_thresh: float = FREE_THRESH,
    unknown_is_occupied: bool = True,
) -> Callable[[NDArray[np.float64]], NDArray[np.bool_]]:
    """
    map_server's trinary rule on grey values v: occupancy probability
    ``p = (255 - v) / 255`` (``v / 255`` with ``negate``); ``p > occupied_thresh``
    is an obstacle, ``p < free_thresh`` free, anything between unknown (an
    obstacle unless ``unknown_is_occupied=False``). The one rule for plain
    images and ROS maps.
    """

    def rule(v: NDArray[np.float64]) -> NDArray[np.bool_]:
        p = v / 255.0 if negate else (255.0 - v) / 255.0
        occupied = p > occupied_thresh
        if unknown_is_occupied:
            occupied = occupied | ~(p < free_thresh)
        return occupied

    return rule


def load_image(
    path: str | os.PathLike,
    resolution: Number = 1.0,
    origin: ArrayLike = (0.0, 0.0),
    *,
    occupied_thresh: float = OCCUPIED_THRESH,
    free_thresh: float = FREE_THRESH,
    negate: bool = False,
    unknown_is_occupied: bool = True,
) -> OccupancyGrid:
    """
    A grid from a PNG/PGM image: dark pixels are obstacles.

    Pixel value v (0..255, colour averaged; 16-bit images are scaled from
    0..65535) is classified by map_server's trinary rule (:func:`trinary`):
    occupancy probability ``p = (255 - v) / 255`` (``v / 255`` with
    ``negate``); ``p > occupied_thresh`` is an obstacle, ``p < free_thresh``
    free, and grey values between (map_server's "unknown") are obstacles
    unless ``unknown_is_occupied=False`` -- the same rule as the map's YAML
    would give. Image row 0 is the top (the largest y).
    """
    check_resolution(resolution, path)
    image = read_grey_image(Path(path))
    occupied = image.classify(trinary(negate, occupied_thresh, free_thresh, unknown_is_occupied))
    return OccupancyGrid.from_array(occupied, resolution, origin, name=Path(path).name, image_rows=True,
                                    copy=False)


def read_grey(path: Path) -> NDArray[np.float64]:
    """Grey values 0..255 of an image, (rows, cols) float, row 0 = top (8 bytes per pixel)."""
    return read_grey_image(Path(path)).grey()


def read_grey_image(path: Path) -> GreyImage:
    """
    The pixels of an image file as a :class:`GreyImage`.

    Raises
    ------
    MapFileNotFoundError
      ``path`` is not an existing file.
    MapFormatError
      Not a readable image, more than :data:`MAX_MAP_CELLS` pixels, more
      pixels than the file's size can encode, or truncated.
    """
    path = Path(path)
    if not path.is_file():
        raise MapFileNotFoundError(f"image file {str(path)!r} does not exist")
    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(512)
    m = _PNM_HEADER.match(head)
    if m is not None and int(m.group(3)) == 255:
        return _read_p5(path, m, size)
    return _read_with_pillow(path, size)


def _check_pixels(path: Path, width: int, height: int, size: int) -> None:
    if width < 1 or height < 1:
        raise MapFormatError(f"{path}: image has no pixels ({width} x {height})")
    n = width * height
    if n > MAX_MAP_CELLS:
        raise MapFormatError(
            f"{path}: image is {width} x {height} = {n} pixels, more than a map may have ({MAX_MAP_CELLS} cells)"
        )
    if n > MAX_PIXELS_PER_BYTE * max(size, 1):
        raise MapFormatError(
            f"{path}: image claims {width} x {height} pixels but the file has only {size} bytes "
            "(corrupt, or a decompression bomb)"
        )


def _read_p5(path: Path, m: re.Match, size: int) -> GreyImage:
    """A raw 8-bit PGM (maxval 255), read straight into a uint8 array."""
    width, height = int(m.group(1)), int(m.group(2))
    _check_pixels(path, width, height, size)
    offset = m.end()
    if size - offset < width * height:
        raise MapFormatError(
            f"{path}: truncated PGM: {width} x {height} pixels need {width * height} bytes, "
            f"the file has {size - offset} after its header"
        )
    codes = np.fromfile(path, dtype=np.uint8, count=width * height, offset=offset).reshape(height, width)
    return GreyImage(codes, np.arange(256, dtype=np.float64))


def _open_unbounded(path: Path):  # noqa: ANN202 - a PIL image
    """``Image.open`` without Pillow's own pixel limit (this module applies its own, above)."""
    from PIL import Image

    with _PIL_LOCK:
        limit = Image.MAX_IMAGE_PIXELS
        Image.MAX_IMAGE_PIXELS = None
        try:
            return Image.open(path)
        finally:
            Image.MAX_IMAGE_PIXELS = limit


def _read_with_pillow(path: Path, size: int) -> GreyImage:
    try:
        with _open_unbounded(path) as im:
            _check_pixels(path, im.size[0], im.size[1], size)
            im.load()
            return _codes(im)
    except MapFormatError:
        raise
    except Exception as exc:  # noqa: BLE001 - Pillow raises many types on corrupt input
        raise MapFormatError(f"{path}: cannot read image ({type(exc).__name__}: {exc})") from None


def _codes(im) -> GreyImage:  # noqa: ANN001 - a PIL image
    mode = im.mode
    if mode == "L":
        return GreyImage(np.asarray(im, dtype=np.uint8), np.arange(256, dtype=np.float64))
    if mode in ("1", "LA", "La"):
        return GreyImage(np.asarray(im.convert("L"), dtype=np.uint8), np.arange(256, dtype=np.float64))
    if mode.startswith("I;16"):
        codes = np.asarray(im).astype(np.uint16, copy=False)
        scale = 255.0 / 65535.0 if codes.size and int(codes.max()) > 255 else 1.0
        return GreyImage(codes, np.arange(65536, dtype=np.float64) * scale if scale != 1.0
                         else np.arange(65536, dtype=np.float64))
    if mode in ("I", "F"):
        a = np.asarray(im, dtype=np.float64)
        if a.size and a.max() > 255:
            top = 65535.0 if a.max() <= 65535 else float(a.max())
            a = a * (255.0 / top)
        return GreyImage(a, None)
    rgb = np.asarray(im.convert("RGBA" if "A" in im.getbands() else "RGB"), dtype=np.uint8)
    codes = rgb[..., 0].astype(np.uint16)
    codes += rgb[..., 1]
    codes += rgb[..., 2]
    return GreyImage(codes, np.arange(766, dtype=np.float64) / 3.0)
