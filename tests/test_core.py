"""The compiled core (_core): argument guards, bound enums, the pruning flag, the stub."""

from __future__ import annotations

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from ompl_improved_astar import _core


def run_isolated(code: str) -> subprocess.CompletedProcess:
    """Run code in a fresh interpreter, so a segfault is a test failure, not a crash."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize(
    "call",
    [
        "s.search(10**8, 5, 0, 0)",
        "s.search(0, 0, 3, 0)",
        "s.search(0, 0, 0, -1)",
        "s.search_jps(-1, 0, 2, 2)",
        "s.begin(0, 0, 2, 10**9, 8, 0, False, 1.0, 0)",
    ],
)
def test_search_rejects_cells_outside_the_grid(call):
    proc = run_isolated(f"""
        import numpy as np
        from ompl_improved_astar import _core
        s = _core.AStarSearch(np.zeros((3, 3), np.uint8))
        try:
            {call}
        except IndexError as exc:
            print("IndexError:", exc)
        # the workspace is still usable afterwards
        cells, expansions, cost = s.search(0, 0, 2, 2)
        assert cells.tolist() == [[0, 0], [1, 1], [2, 2]]
    """)
    assert proc.returncode == 0, proc.stderr
    assert "IndexError: " in proc.stdout and "outside the 3 x 3" in proc.stdout


def test_search_rejects_grids_too_large_to_index():
    # np.zeros maps the pages lazily: the guard fires before anything touches them
    proc = run_isolated("""
        import numpy as np
        from ompl_improved_astar import _core
        rows, cols = 2**16, 2**15 + 1
        assert rows * cols > _core.MAX_SEARCH_CELLS
        try:
            _core.AStarSearch(np.zeros((rows, cols), np.uint8))
        except ValueError as exc:
            print("ValueError:", exc)
    """)
    assert proc.returncode == 0, proc.stderr
    assert "too large for the compiled search" in proc.stdout


def test_states_and_codes_are_bound_enums():
    assert _core.SearchState.RUNNING == 1 and _core.SearchState.FOUND == 2
    assert _core.SearchState.NO_PATH == 3 and _core.SearchState.IDLE == 0
    assert [h.name.lower() for h in _core.Heuristic] == list(_core.HEURISTICS)
    assert _core.Algorithm.JPS == 1
    s = _core.AStarSearch(np.zeros((4, 5), np.uint8))
    assert s.state is _core.SearchState.IDLE
    s.begin(0, 0, 4, 3, 8, _core.Heuristic.OCTILE, False, 1.0, _core.Algorithm.ASTAR)
    assert s.step(1) is _core.SearchState.RUNNING
    assert s.step(0) is _core.SearchState.FOUND
    cells, expansions, cost = s.result()
    assert cells[0].tolist() == [0, 0] and cells[-1].tolist() == [4, 3]
    assert cost == pytest.approx(1 + 3 * np.sqrt(2))
    # plain integers still select the codes (the Python layer passes indices)
    s.begin(0, 0, 4, 3, 8, 1, False, 1.0, 1)
    assert s.step(0) == 2
    blocked = np.zeros((3, 3), np.uint8)
    blocked[:, 1] = 1
    s = _core.AStarSearch(blocked)
    cells, expansions, cost = s.search(0, 0, 2, 0)
    assert cells is None and cost == np.inf and s.state is _core.SearchState.NO_PATH


def test_prune_reports_a_stuck_path_with_a_flag():
    occ = np.zeros((3, 3), np.uint8)
    occ[1, 1] = 1
    around = np.array([[0.5, 0.5], [2.5, 0.5], [2.5, 2.5]])
    assert _core.prune(occ, around) == ([0, 1, 2], 3, True)
    # 0 -> 1 crosses the obstacle cell and point 2 lies in it: nothing free leaves point 0
    stuck = np.array([[0.5, 0.5], [2.5, 2.5], [1.5, 1.5]])
    kept, checks, complete = _core.prune(occ, stuck)
    assert (kept, complete) == ([0], False) and checks == 2


def test_empty_outputs_are_valid_arrays():
    occ = np.zeros((2, 2), np.uint8)
    assert _core.segments_free(occ, np.zeros((0, 4))).shape == (0,)
    assert _core.polyline_clearance(occ, np.zeros((0, 2)), 1.0, False).shape == (0,)
    assert _core.inflate(np.zeros((0, 3), np.uint8), np.zeros((0, 2), np.int32)).shape == (0, 3)
    with pytest.raises(ValueError, match=r"shape \(m, 4\)"):
        _core.segments_free(occ, np.zeros((1, 3)))


def _stub_names(tree: ast.Module) -> tuple[set[str], dict[str, set[str]]]:
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        elif isinstance(node, ast.Assign):
            top.update(t.id for t in node.targets if isinstance(t, ast.Name))
        if isinstance(node, ast.ClassDef):
            names = set()
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    names.add(item.name)
                elif isinstance(item, ast.Assign):
                    names.update(t.id for t in item.targets if isinstance(t, ast.Name))
            members[node.name] = names
    return top, members


def test_stub_lists_every_bound_name():
    stub = Path(_core.__file__).with_name("_core.pyi")
    if not stub.exists():  # an installed wheel without the stub next to the module
        stub = Path(__file__).parents[1] / "src" / "ompl_improved_astar" / "_core.pyi"
    top, members = _stub_names(ast.parse(stub.read_text()))
    bound = {n for n in vars(_core) if not n.startswith("_")}
    assert bound == top, (
        "regenerate: python -m nanobind.stubgen -m ompl_improved_astar._core -o src/ompl_improved_astar/_core.pyi"
    )
    for name in top:
        obj = getattr(_core, name)
        if not isinstance(obj, type):
            continue
        if issubclass(obj, int):  # enums: their values
            assert {e.name for e in obj} == members[name]
        else:
            public = {n for n in vars(obj) if not n.startswith("_")}
            assert public == members[name] - {"__init__"}


@pytest.mark.parametrize("origin, resolution", [((0.0, 0.0), 1.0), ((2.0, -1.0), 0.5)])
def test_batch_segment_check_equals_the_single_calls(origin, resolution):
    # GridSegmentChecker.many (the collision flags of every plan() stage) builds the segment rows
    # itself (and skips the unit conversion on a grid at the origin with 1 m cells)
    from ompl_improved_astar import GridSegmentChecker, OccupancyGrid

    rng = np.random.default_rng(5)
    grid = OccupancyGrid(rng.random((20, 30)) < 0.1, resolution=resolution, origin=origin)
    checker = GridSegmentChecker(grid)
    a = rng.uniform(-1.0, [31.0, 21.0], size=(400, 2))
    b = a + rng.normal(scale=1.5, size=(400, 2))
    P, Q = grid.grid_units_to_world(a), grid.grid_units_to_world(b)
    got = checker.many(P, Q)
    assert got.dtype == bool and got.shape == (400,)
    assert got.tolist() == [checker(p, q) for p, q in zip(P, Q)]
    assert 40 < np.count_nonzero(got) < 360  # both verdicts met
    assert checker.many(P[0], Q[0]).tolist() == [checker(P[0], Q[0])]
    with pytest.raises(ValueError):
        checker.many(P[:3], Q[:1])  # rows that do not pair up
