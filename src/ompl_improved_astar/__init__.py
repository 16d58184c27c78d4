"""
ompl_improved_astar
-------------------

The improved A* of "Mobile Robot Path Planning Algorithm Based on Improved A
Star" (J. Phys.: Conf. Ser. 1848 (2021) 012013) on occupancy grids, as OMPL
planners, with exact FCL collision checking.
"""

try:
    from . import _core  # noqa: F401
except ImportError as exc:  # pragma: no cover - only on a broken install
    raise ImportError(
        "ompl_improved_astar's compiled core (_core) failed to import; reinstall with "
        "`pip install --force-reinstall .` from the project root"
    ) from exc

from .errors import (
    ImprovedAStarError,
    InputError,
    MapFileNotFoundError,
    MapFormatError,
    QueryError,
)
from .grid import OccupancyGrid, load_map
from .search import GridSegmentChecker, SearchResult, astar

__version__ = "0.1.0"

__all__ = [
    "ImprovedAStarError",
    "InputError",
    "MapFileNotFoundError",
    "MapFormatError",
    "QueryError",
    "OccupancyGrid",
    "load_map",
    "GridSegmentChecker",
    "SearchResult",
    "astar",
]
