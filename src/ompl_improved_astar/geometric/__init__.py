"""
geometric
---------

The ``ompl.geometric`` side of the library: paths as arrays
(:mod:`.paths`), the grid planners (:mod:`.planners`: ``ImprovedAStar``,
``AStar``) and the post-processing of any planner's path
(:mod:`.path_simplifier`, imported on first use since it loads python-fcl).
"""

from __future__ import annotations

import importlib
from typing import Any

from .paths import array_to_path, headings, path_to_array, path_valid
from .planners import AnyAngleShortest, AStar, GridPlanner, ImprovedAStar, rasterize

#: names loaded on first access (they import fcl / trimesh)
_LAZY = {"PathSimplifier": ".path_simplifier"}

__all__ = [
    "path_to_array",
    "array_to_path",
    "headings",
    "path_valid",
    "AStar",
    "ImprovedAStar",
    "AnyAngleShortest",
    "GridPlanner",
    "rasterize",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
