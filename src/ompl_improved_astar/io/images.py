"""
io/images.py
------------

Plain images (PNG, PGM, PPM, BMP) as occupancy grids: dark pixels are
obstacles. Also the pixel reader the ROS map_server loader (:mod:`.ros`) uses.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..errors import InputError, MapFileNotFoundError, MapFormatError
from ..grid import OccupancyGrid
from ..typed import ArrayLike, NDArray, Number

__all__ = ["IMAGE_SUFFIXES", "load_image", "read_grey", "check_resolution"]

#: file suffixes read as plain images by :func:`~ompl_improved_astar.io.load_map`
IMAGE_SUFFIXES = (".png", ".pgm", ".ppm", ".bmp")


def check_resolution(resolution: object, source: object) -> float:
    """``resolution`` as a float > 0; InputError naming ``source`` (a file) otherwise."""
    try:
        r = float(resolution)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{source}: resolution {resolution!r} is not a number") from None
    if not math.isfinite(r) or r <= 0.0:
        raise InputError(f"{source}: resolution must be > 0, got {resolution!r}")
    return r


def load_image(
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
    0..65535) gives occupancy probability ``p = (255 - v) / 255``
    (``v / 255`` with ``negate``); cells with ``p > occupied_thresh`` are
    obstacles. Image row 0 is the top (the largest y).
    """
    check_resolution(resolution, path)
    values = read_grey(Path(path))
    p = values / 255.0 if negate else (255.0 - values) / 255.0
    return OccupancyGrid(p[::-1] > occupied_thresh, resolution, origin, Path(path).name)


def read_grey(path: Path) -> NDArray[np.float64]:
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
