"""
io
--

Reading maps and scenarios into :class:`~ompl_improved_astar.grid.OccupancyGrid`:
ROS map_server YAML + PGM/PNG (:mod:`.ros`), Moving AI ``.map`` (:mod:`.movingai`)
and ``.scen`` (:mod:`.scenarios`), plain images (:mod:`.images`), and the bundled
maps with the one default query rule (:mod:`.bundled`). :func:`load_map` picks
the reader by the file's suffix.
"""

from __future__ import annotations

import os

from ..errors import MapFormatError
from ..grid import OccupancyGrid
from ..typed import Number
from .bundled import (
    BUNDLED_MAP,
    PAPER_QUERY,
    bundled_map_path,
    default_query,
    is_paper_map,
    resolve_map_path,
)
from .files import check_input_file
from .images import (
    IMAGE_SUFFIXES,
    MAX_MAP_CELLS,
    GreyImage,
    load_image,
    read_grey,
    read_grey_image,
    trinary,
)
from .movingai import load_movingai, parse_movingai
from .ros import image_path, load_ros_yaml
from .scenarios import Scenario, read_scenarios, scenario_map_path

__all__ = [
    "load_map",
    "load_image",
    "load_movingai",
    "load_ros_yaml",
    "read_grey",
    "read_grey_image",
    "GreyImage",
    "trinary",
    "image_path",
    "MAX_MAP_CELLS",
    "parse_movingai",
    "IMAGE_SUFFIXES",
    "Scenario",
    "read_scenarios",
    "scenario_map_path",
    "BUNDLED_MAP",
    "PAPER_QUERY",
    "bundled_map_path",
    "resolve_map_path",
    "default_query",
    "is_paper_map",
    "check_input_file",
]


def load_map(path: str | os.PathLike, resolution: Number | None = None) -> OccupancyGrid:
    """
    Load a map by its suffix.

    ``.yaml``/``.yml``: ROS map_server; ``.map``: Moving AI; ``.png``/``.pgm``/
    ``.ppm``/``.bmp``: plain image with ``resolution`` (default 1 m/cell),
    dark = obstacle.
    """
    p = check_input_file(path)
    suffix = p.suffix.lower()
    if suffix in (".yaml", ".yml"):
        return load_ros_yaml(p)
    if suffix == ".map":
        return load_movingai(p)
    if suffix in IMAGE_SUFFIXES:
        return load_image(p, 1.0 if resolution is None else resolution)
    raise MapFormatError(f"{p}: unknown map format {suffix!r} (expected .yaml, .map, .png or .pgm)")
