"""mypy passes on the package (pyproject's [tool.mypy]) and sees the real types of the public names."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# a user's typed script: the lazily exported names must have their real types (not Any)
SNIPPET = """\
import numpy as np
import ompl_improved_astar as ia

g: ia.OccupancyGrid = ia.load_map("paper40.map")
r = ia.plan(g, (1.5, 1.5), (38.5, 38.5), pruning=ia.PruningMode.REPEAT)
found: bool = r.found
path = r.stages[ia.StageName.IMPROVED].points
checker: ia.SegmentChecker = ia.GridSegmentChecker(g)
free: bool = checker((1.5, 1.5), np.array([2.5, 2.5]))
world = ia.FclWorld.from_grid(g)
clear: float = world.clearance((1.5, 1.5))
ia.plan(g, (1.5, 1.5))  # type: ignore[call-arg]  # unused (an error) if ia.plan were Any
reveal_type(ia.plan)
reveal_type(r)
reveal_type(ia.ImprovedAStar)
reveal_type(ia.AStar)
reveal_type(ia.PathSimplifier)
reveal_type(ia.FclWorld)
reveal_type(world)
reveal_type(ia.AnyAngleShortest)
"""

EXPECTED = {
    13: "-> ompl_improved_astar.pipeline.PlanResult",
    14: "ompl_improved_astar.pipeline.PlanResult",
    15: "-> ompl_improved_astar.geometric.planners.improved_astar.ImprovedAStar",
    16: "-> ompl_improved_astar.geometric.planners.astar.AStar",
    17: "-> ompl_improved_astar.geometric.path_simplifier.PathSimplifier",
    18: "-> ompl_improved_astar.fcl.world.FclWorld",
    19: "ompl_improved_astar.fcl.world.FclWorld",
    20: "-> ompl_improved_astar.geometric.planners.any_angle.AnyAngleShortest",
}


def test_mypy_passes_and_sees_public_types(tmp_path: Path) -> None:
    snippet = tmp_path / "typed_usage.py"
    snippet.write_text(SNIPPET)
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "src/ompl_improved_astar", str(snippet)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    revealed = {
        int(m.group(1)): m.group(2)
        for m in re.finditer(r"typed_usage\.py:(\d+): note: Revealed type is \"(.*)\"", out)
    }
    for line, want in EXPECTED.items():
        assert line in revealed, f"no reveal_type on line {line}:\n{out}"
        assert want in revealed[line], f"line {line}: {revealed[line]!r} lacks {want!r}"
        assert revealed[line] != "Any"


# -- bugs the type check found --------------------------------------------------------------


def test_disc_footprint_has_no_polygon_pieces() -> None:
    from ompl_improved_astar.base.validity import Footprint
    from ompl_improved_astar.errors import InputError

    with pytest.raises(InputError, match="no polygon pieces"):  # was TypeError: 'NoneType' ...
        Footprint.disc(0.5).placed(0.0, 0.0, 0.0)
    square = Footprint.polygon([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    assert len(square.placed(2.0, 3.0, 0.0)) >= 1
    assert Footprint.disc(0.5).reach == 0.5
