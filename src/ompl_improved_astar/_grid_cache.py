"""
_grid_cache.py
--------------

Read-only data derived from an :class:`~ompl_improved_astar.grid.OccupancyGrid`
(the compiled line of sight, the obstacle islands, an FCL world), built once
per grid object and dropped when the grid is. One definition for every such
cache. The grid itself holds no derived state; values must be safe to share
between threads (they are only read).
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

T = TypeVar("T")

#: ``(id(grid), *key) -> (weakref(grid), value)``
_CACHE: dict[tuple[Hashable, ...], tuple[weakref.ref[Any], Any]] = {}
_LOCK = threading.Lock()


def derived(grid: object, key: tuple[Hashable, ...], build: Callable[[], T]) -> T:
    """
    The value ``build()`` made for ``grid`` under ``key``, built on first use.

    Two threads asking at once may both build; the first one stored is
    returned to both (values are deterministic, so either is right).
    """
    full = (id(grid), *key)
    hit = _CACHE.get(full)
    if hit is not None and hit[0]() is grid:
        return hit[1]
    value = build()
    with _LOCK:
        hit = _CACHE.get(full)
        if hit is not None and hit[0]() is grid:
            return hit[1]
        _CACHE[full] = (weakref.ref(grid), value)
    # no lock in the finalizer: it may run inside a garbage collection on any thread
    weakref.finalize(grid, _CACHE.pop, full, None)
    return value


__all__ = ["derived"]
