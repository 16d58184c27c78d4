"""
Dask worker preload for tests/test_benchmark_cluster.py: the unit named in
``IAS_TEST_CRASH_UNIT`` ("<problem>/<planner>/<run>") kills the worker process
running it (as a segfault in a planner would), every time it is tried.
"""

import os

from ompl_improved_astar.tools.benchmark import engine
from ompl_improved_astar.tools.benchmark.journal import unit_key

_execute = engine.execute


def execute(unit, *args, **kwargs):
    if unit_key(unit) == os.environ.get("IAS_TEST_CRASH_UNIT"):
        os._exit(11)
    return _execute(unit, *args, **kwargs)


engine.execute = execute
