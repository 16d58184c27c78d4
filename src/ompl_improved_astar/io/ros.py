"""
io/ros.py
---------

ROS ``map_server`` maps: a YAML file of metadata and the PGM/PNG image it
names (http://wiki.ros.org/map_server#YAML_format).
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..errors import MapFileNotFoundError, MapFormatError
from ..grid import OccupancyGrid
from .images import check_resolution, read_grey

__all__ = ["load_ros_yaml", "ROS_MODES"]

#: map_server interpretation modes of the image's pixel values
ROS_MODES = ("trinary", "scale", "raw")


def load_ros_yaml(path: str | os.PathLike, *, unknown_is_occupied: bool = True) -> OccupancyGrid:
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
        raise MapFormatError(f"{path}: not valid YAML ({exc})") from None
    if not isinstance(meta, dict):
        raise MapFormatError(f"{path}: expected a YAML mapping of map_server keys")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapFormatError(f"{path}: missing required key {key!r}")
    try:
        resolution = float(meta["resolution"])
    except (TypeError, ValueError):
        raise MapFormatError(f"{path}: resolution {meta['resolution']!r} is not a number") from None
    check_resolution(resolution, path)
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
    if mode not in ROS_MODES:
        raise MapFormatError(f"{path}: mode {mode!r} is not one of {', '.join(ROS_MODES)}")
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
    values = read_grey(image_path)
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
    return OccupancyGrid(occupied[::-1], resolution, origin[:2], path.name)
