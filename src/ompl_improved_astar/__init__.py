"""
ompl_improved_astar
-------------------

The improved A* of "Mobile Robot Path Planning Algorithm Based on Improved A
Star" (J. Phys.: Conf. Ser. 1848 (2021) 012013) on occupancy grids, as OMPL
planners, with exact FCL collision checking.
"""

from typing import TYPE_CHECKING

try:
    from . import _core  # noqa: F401
except ImportError as exc:  # pragma: no cover - only on a broken install
    raise ImportError(
        "ompl_improved_astar's compiled core (_core) failed to import; reinstall with "
        "`pip install --force-reinstall .` from the project root"
    ) from exc

from ._lazy import lazy_exports
from .checkers import GridSegmentChecker
from .errors import (
    ImprovedAStarError,
    InputError,
    MapFileNotFoundError,
    MapFormatError,
    MissingDependencyError,
    QueryError,
)
from .grid import OccupancyGrid
from .io import load_map
from .search import SearchResult, astar
from .typed import PruningMode, SegmentChecker, SpaceKind, StageName

__version__ = "0.2.0"

#: names loaded on first use, so that `import ompl_improved_astar` stays light
#: (OMPL, FCL and trimesh load only when their layer is used); name -> module
_LAZY = {
    "plan": ".pipeline",
    "PlanResult": ".pipeline",
    "improve_path": ".pipeline",
    "shortest_path": ".shortest",
    "make_segment_checker": ".checkers",
    "FclWorld": ".fcl",
    "FclSegmentChecker": ".fcl",
    "FclStateValidityChecker": ".base.validity",
    "Footprint": ".base.validity",
    "FclMotionValidator": ".base.motion_validators",
    "ImprovedAStar": ".geometric.planners",
    "AStar": ".geometric.planners",
    "AnyAngleShortest": ".geometric.planners",
    "PathSimplifier": ".geometric.path_simplifier",
    "path_to_array": ".geometric.paths",
    "array_to_path": ".geometric.paths",
    "run_campaign": ".tools.benchmark",
}

if TYPE_CHECKING:  # what IDEs and mypy see; at run time these load through __getattr__
    from .base.motion_validators import FclMotionValidator as FclMotionValidator
    from .base.validity import FclStateValidityChecker as FclStateValidityChecker
    from .base.validity import Footprint as Footprint
    from .checkers import make_segment_checker as make_segment_checker
    from .fcl import FclSegmentChecker as FclSegmentChecker
    from .fcl import FclWorld as FclWorld
    from .geometric.path_simplifier import PathSimplifier as PathSimplifier
    from .geometric.paths import array_to_path as array_to_path
    from .geometric.paths import path_to_array as path_to_array
    from .geometric.planners import AnyAngleShortest as AnyAngleShortest
    from .geometric.planners import AStar as AStar
    from .geometric.planners import ImprovedAStar as ImprovedAStar
    from .pipeline import PlanResult as PlanResult
    from .pipeline import improve_path as improve_path
    from .pipeline import plan as plan
    from .shortest import shortest_path as shortest_path
    from .tools.benchmark import run_campaign as run_campaign


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())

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
    "PruningMode",
    "SegmentChecker",
    "SpaceKind",
    "StageName",
    "__version__",
    *_LAZY,
]
