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
from ..typed import NDArray
from .images import FREE_THRESH, OCCUPIED_THRESH, check_resolution, read_grey_image, trinary

__all__ = ["load_ros_yaml", "image_path", "ROS_MODES", "MAX_YAML_BYTES"]

#: map_server interpretation modes of the image's pixel values
ROS_MODES = ("trinary", "scale", "raw")


#: map_server YAML files are a few lines; refuse anything larger than this (bytes) unread
MAX_YAML_BYTES = 1 << 20
_SCALARS = (str, int, float)


def _scalar(meta: dict, key: str, path: Path, default: object = None) -> object:
    """``meta[key]`` if it is a YAML scalar; a MapFormatError that never prints a nested value otherwise."""
    value = meta.get(key, default)
    if value is not None and (isinstance(value, bool) or not isinstance(value, _SCALARS)):
        if isinstance(value, bool) and key == "negate":
            return int(value)
        raise MapFormatError(f"{path}: {key} must be a single value, got a YAML {type(value).__name__}")
    return value


def _number(meta: dict, key: str, path: Path, default: object = None) -> float:
    value = _scalar(meta, key, path, default)
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise MapFormatError(f"{path}: {key} {_short(value)} is not a number") from None


def _short(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def _read_meta(path: Path) -> dict:
    """The YAML mapping of a map_server file, with the keys every map needs and a file-name ``image``."""
    import yaml

    if not path.is_file():
        raise MapFileNotFoundError(f"map file {str(path)!r} does not exist")
    size = path.stat().st_size
    if size > MAX_YAML_BYTES:
        raise MapFormatError(f"{path}: {size} bytes is too large for a map_server YAML file (limit {MAX_YAML_BYTES})")
    try:
        meta = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError, RecursionError) as exc:
        raise MapFormatError(f"{path}: not valid YAML ({_short(str(exc), 200)})") from None
    if not isinstance(meta, dict):
        raise MapFormatError(f"{path}: expected a YAML mapping of map_server keys")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapFormatError(f"{path}: missing required key {key!r}")
    image = _scalar(meta, "image", path)
    if not isinstance(image, str) or not image:
        raise MapFormatError(f"{path}: image must be a file name, got {_short(image)}")
    return meta


def _image_path(path: Path, image: str) -> Path:
    p = Path(image)
    return p if p.is_absolute() else path.parent / p


def image_path(path: str | os.PathLike) -> Path:
    """The image file a map_server YAML names (relative names are relative to the YAML's folder)."""
    path = Path(path)
    return _image_path(path, _read_meta(path)["image"])


def load_ros_yaml(path: str | os.PathLike, *, unknown_is_occupied: bool = True) -> OccupancyGrid:
    """
    A grid from a ROS ``map_server`` YAML file and its PGM/PNG image.

    Reads ``image`` (relative to the YAML file), ``resolution``, ``origin``
    ``[x, y, yaw]`` (yaw must be 0), ``negate``, ``occupied_thresh``,
    ``free_thresh`` and ``mode`` (``trinary`` default, ``scale`` or
    ``raw``). Cells that are neither free nor occupied (unknown) are
    obstacles unless ``unknown_is_occupied=False`` (the rule of
    :func:`~ompl_improved_astar.io.images.trinary`, shared with plain images).
    """
    path = Path(path)
    meta = _read_meta(path)
    image = meta["image"]
    resolution = _number(meta, "resolution", path)
    check_resolution(resolution, path)
    origin = meta["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3):
        shown = _short(origin) if isinstance(origin, _SCALARS) else f"a YAML {type(origin).__name__}"
        raise MapFormatError(f"{path}: origin must be [x, y, yaw], got {shown}")
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin):
        raise MapFormatError(f"{path}: origin must be [x, y, yaw] numbers, got {_short(origin)}")
    origin = [float(v) for v in origin]
    if not all(math.isfinite(v) for v in origin):
        raise MapFormatError(f"{path}: origin {origin!r} is not finite")
    if len(origin) == 3 and origin[2] != 0.0:
        raise MapFormatError(f"{path}: rotated maps are not supported (origin yaw {origin[2]!r} != 0)")
    mode = str(_scalar(meta, "mode", path, "trinary"))
    if mode not in ROS_MODES:
        raise MapFormatError(f"{path}: mode {_short(mode)} is not one of {', '.join(ROS_MODES)}")
    negate_value = _scalar(meta, "negate", path, 0)
    try:
        negate = int(negate_value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise MapFormatError(f"{path}: negate must be 0 or 1, got {_short(negate_value)}") from None
    occ_t = _number(meta, "occupied_thresh", path, OCCUPIED_THRESH)
    free_t = _number(meta, "free_thresh", path, FREE_THRESH)
    if negate not in (0, 1):
        raise MapFormatError(f"{path}: negate must be 0 or 1, got {_short(negate_value)}")
    if not (0.0 <= free_t <= occ_t <= 1.0):
        raise MapFormatError(
            f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1, got {free_t!r}, {occ_t!r}"
        )
    pixels = read_grey_image(_image_path(path, image))
    if mode == "raw":

        def rule(v: NDArray[np.float64]) -> NDArray[np.bool_]:
            return np.where(v > 100.0, unknown_is_occupied, v >= occ_t * 100.0)

        occupied = pixels.classify(rule)
    else:
        occupied = pixels.classify(trinary(bool(negate), occ_t, free_t, unknown_is_occupied))
    return OccupancyGrid.from_array(occupied, resolution, origin[:2], name=path.name, image_rows=True, copy=False)
