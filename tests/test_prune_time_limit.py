"""
``time_limit`` of the two-way pruning: without a stop the output is unchanged;
a stop returns promptly with a valid path (as free as the input, never longer,
same ends) and says so.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import movingai
from reference import PlainGridChecker

from ompl_improved_astar.checkers import GridSegmentChecker
from ompl_improved_astar.errors import InputError
from ompl_improved_astar.grid import OccupancyGrid
from ompl_improved_astar.io.scenarios import read_scenarios
from ompl_improved_astar.metrics import path_length
from ompl_improved_astar.search import astar
from ompl_improved_astar.simplify import prune_two_way, prune_two_way_timed
from ompl_improved_astar.smoothing import segments_free


@pytest.fixture(scope="module")
def maze():
    grid = OccupancyGrid.from_movingai(movingai("maze512-1-0.map"))
    s = max(read_scenarios(movingai("maze512-1-0.map.scen")), key=lambda s: s.optimal_length)
    return grid, astar(grid, s.start, s.goal, cells=True, algorithm="jps", heuristic="octile").path


def check_valid(grid, path, out):
    assert np.array_equal(out[0], path[0]) and np.array_equal(out[-1], path[-1])
    assert segments_free(out, PlainGridChecker(grid)).all()
    assert path_length(out) <= path_length(path) * (1 + 1e-12)


def test_no_limit_is_the_same(maze):
    grid, path = maze
    want, _ = prune_two_way(path, GridSegmentChecker(grid), grid_optimal=True)
    got = prune_two_way_timed(path, GridSegmentChecker(grid), grid_optimal=True, time_limit=math.inf)
    assert not got.stopped and got.rounds == 1 and got.points.tobytes() == want.tobytes()
    got = prune_two_way_timed(path, GridSegmentChecker(grid), grid_optimal=True, time_limit=60.0)
    assert not got.stopped and got.points.tobytes() == want.tobytes()


@pytest.mark.parametrize("checker", [GridSegmentChecker, PlainGridChecker])
def test_expired_returns_the_input(maze, checker):
    grid, path = maze
    for limit in (0.0, -1.0):
        got = prune_two_way_timed(path, checker(grid), time_limit=limit)
        assert got.stopped and got.rounds == 0
        assert got.points.tobytes() == np.asarray(path, dtype=np.float64).tobytes()


@pytest.mark.parametrize("mode", ["paper", "repeat"])
def test_stop_inside_a_round_gives_a_valid_path(maze, mode):
    grid, path = maze
    stops = 0
    for limit in (2e-5, 1e-4, 5e-4, 2e-3, 4e-3, 6e-3):
        got = prune_two_way_timed(path, GridSegmentChecker(grid), mode=mode, grid_optimal=True, time_limit=limit)
        check_valid(grid, path, got.points)
        stops += got.stopped
    assert stops >= 2  # the full round takes several ms


def test_numpy_round_stops_too(maze):
    grid, path = maze
    got = prune_two_way_timed(path[:600], PlainGridChecker(grid), time_limit=1e-3)
    assert got.stopped
    check_valid(grid, path[:600], got.points)


def test_bad_limit():
    with pytest.raises(InputError, match="time_limit"):
        prune_two_way_timed([[0.5, 0.5], [1.5, 0.5]], GridSegmentChecker(OccupancyGrid(np.zeros((3, 3), bool))),
                            time_limit=float("nan"))
