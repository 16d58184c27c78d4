"""
``time_limit`` of the B-spline smoothing: without a stop the result is
unchanged; a stop returns the input polyline with ``stopped=True`` (never an
unchecked curve) and logs no warning.
"""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest
from conftest import movingai
from reference import PlainGridChecker

from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.errors import InputError
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios
from ompl_improved_astar.search import astar
from ompl_improved_astar.simplify import prune_two_way
from ompl_improved_astar.smoothing import segments_free, smooth


@pytest.fixture(scope="module")
def maze():
    grid = OccupancyGrid.from_movingai(movingai("maze512-1-0.map"))
    s = max(read_scenarios(movingai("maze512-1-0.map.scen")), key=lambda s: s.optimal_length)
    path = astar(grid, s.start, s.goal, cells=True, algorithm="jps", heuristic="octile").path
    return grid, prune_two_way(path, GridSegmentChecker(grid), grid_optimal=True)[0]


def same(a, b):
    return (a.ok, a.repairs, a.points.tobytes(), a.control_points.tobytes()) == (
        b.ok, b.repairs, b.points.tobytes(), b.control_points.tobytes())


def test_no_limit_is_the_same(maze):
    grid, imp = maze
    want = smooth(imp, GridSegmentChecker(grid), 0.25)
    assert want.ok and not want.stopped
    assert same(smooth(imp, GridSegmentChecker(grid), 0.25, time_limit=math.inf), want)
    assert same(smooth(imp, GridSegmentChecker(grid), 0.25, time_limit=60.0), want)


@pytest.mark.parametrize("checker", [GridSegmentChecker, PlainGridChecker])
def test_expired_returns_the_polyline(maze, checker, caplog):
    grid, imp = maze
    with caplog.at_level(logging.WARNING):
        r = smooth(imp, checker(grid), 0.25, time_limit=0.0)
    assert r.stopped and r.fallback and not r.ok and "time limit" in r.message
    assert r.points.tobytes() == imp.tobytes()
    assert not caplog.records


def test_stop_midway_never_returns_an_unchecked_curve(maze):
    grid, imp = maze
    want = smooth(imp, GridSegmentChecker(grid), 0.25)
    stops = 0
    for limit in (1e-5, 1e-4, 5e-4, 1e-3, 3e-3):
        r = smooth(imp, GridSegmentChecker(grid), 0.25, time_limit=limit)
        if r.stopped:
            stops += 1
            assert r.points.tobytes() == imp.tobytes()
        else:
            assert same(r, want)
        assert segments_free(r.points, PlainGridChecker(grid)).all()
    assert stops >= 1


def test_bad_limit():
    grid = OccupancyGrid(np.zeros((3, 3), bool))
    with pytest.raises(InputError, match="time_limit"):
        smooth([[0.5, 0.5], [2.5, 0.5]], GridSegmentChecker(grid), 0.25, time_limit=float("nan"))
