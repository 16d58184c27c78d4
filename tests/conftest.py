"""Shared test fixtures: project paths, the shared Moving AI data, small grids."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
MOVINGAI = SHARED / "movingai"
MAPS = ROOT / "maps"

sys.path.insert(0, str(Path(__file__).resolve().parent))  # tests/reference.py


def movingai(name: str) -> Path:
    """Path of a shared Moving AI file; fails (not skips) when the shared data is missing."""
    p = MOVINGAI / name
    if not p.exists():
        raise FileNotFoundError(
            f"shared test data {p} is missing (expected ../shared/data beside the project)"
        )
    return p


def scenario_queries(name: str, scen: str, stride: int):
    """(grid, [(start, goal)]): the world points (cell centres) of every stride-th problem of a shared
    Moving AI scenario file on its map, problems whose start is their goal left out."""
    from ompl_improved_astar import OccupancyGrid
    from ompl_improved_astar.scenarios import read_scenarios

    grid = OccupancyGrid.from_movingai(movingai(name))
    out = []
    for sc in read_scenarios(movingai(scen))[::stride]:
        s, g = grid.cell_to_world(sc.start), grid.cell_to_world(sc.goal)
        if not np.array_equal(s, g):
            out.append((s, g))
    return grid, out


def assert_mesh_equals_visibility(grid, s, g, *, cells=False, tol=1e-6, context=()):
    """shortest_path's mesh search (its first query's plain mesh, then the landmark mesh of the second) against the
    independent visibility-graph reference: found alike, lengths equal to ``tol``."""
    from ompl_improved_astar.shortest import shortest_path

    for _ in range(2):
        mesh = shortest_path(grid, s, g, cells=cells)
    ref = shortest_path(grid, s, g, cells=cells, method="visibility")
    assert mesh.found == ref.found, (*context, s, g)
    if ref.found:
        assert mesh.length == pytest.approx(ref.length, abs=tol), (*context, s, g, mesh.path, ref.path)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_occupancy(rng, rows, cols, density=0.25, block=1):
    """Random obstacle field of block x block squares."""
    coarse = rng.random(((rows + block - 1) // block, (cols + block - 1) // block)) < density
    occ = np.kron(coarse, np.ones((block, block), dtype=bool))[:rows, :cols]
    return occ
