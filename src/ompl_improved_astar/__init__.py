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
    MissingDependencyError,
    QueryError,
)
from .grid import OccupancyGrid, load_map
from .search import GridSegmentChecker, SearchResult, astar

__version__ = "0.1.0"

#: names loaded on first use, so that `import ompl_improved_astar` stays light
#: (OMPL, FCL and trimesh load only when their layer is used)
_LAZY = {
    "plan": "pipeline",
    "PlanResult": "pipeline",
    "FclWorld": "collision",
    "FclSegmentChecker": "collision",
    "make_segment_checker": "collision",
    "FclStateValidityChecker": "validity",
    "FclMotionValidator": "validity",
    "Footprint": "validity",
    "ImprovedAStar": "planners",
    "AStar": "planners",
    "PathSimplifier": "path_simplifier",
    "path_to_array": "ompl_util",
    "shortest_path": "shortest",
    "array_to_path": "ompl_util",
}


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "ImprovedAStarError",
    "InputError",
    "MapFileNotFoundError",
    "MapFormatError",
    "MissingDependencyError",
    "QueryError",
    "OccupancyGrid",
    "load_map",
    "GridSegmentChecker",
    "SearchResult",
    "astar",
    *_LAZY,
]
