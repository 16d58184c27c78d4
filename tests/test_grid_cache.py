"""The one per-grid cache of derived read-only data (line of sight, islands, FCL worlds)."""

from __future__ import annotations

import gc
import threading

import numpy as np

from ompl_improved_astar import OccupancyGrid
from ompl_improved_astar._grid_cache import _CACHE, derived


def test_built_once_per_grid_and_key():
    g = OccupancyGrid(np.zeros((4, 4), bool))
    calls = []
    a = derived(g, ("k",), lambda: calls.append(1) or object())
    assert derived(g, ("k",), lambda: calls.append(1) or object()) is a
    assert derived(g, ("other",), lambda: calls.append(1) or object()) is not a
    assert len(calls) == 2
    # an equal but distinct grid gets its own value
    h = OccupancyGrid(np.zeros((4, 4), bool))
    assert derived(h, ("k",), object) is not a


def test_dropped_with_the_grid():
    g = OccupancyGrid(np.zeros((4, 4), bool))
    derived(g, ("dropped",), object)
    key = (id(g), "dropped")
    assert key in _CACHE
    del g
    gc.collect()
    assert key not in _CACHE


def test_threads_asking_at_once_get_one_value():
    g = OccupancyGrid(np.zeros((4, 4), bool))
    barrier = threading.Barrier(8)
    got = []

    def ask():
        barrier.wait()
        got.append(derived(g, ("race",), object))

    threads = [threading.Thread(target=ask) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(got) == 8 and all(v is got[0] for v in got)
