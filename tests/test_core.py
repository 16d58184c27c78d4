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


# -- line of sight: the compiled walk against the independent shapely reference ------------------

#: offsets from a grid line: 0 and < SNAP (the walk snaps onto the line), and clearly beyond SNAP
_LINE_OFFSETS = np.array(
    [0.0, 1e-12, -1e-12, 4e-10, -4e-10, 3e-9, -3e-9, 1e-6, -1e-6, 0.25, 0.5, 0.75]
)


def _hard_coords(rng, n, size):
    """n coordinates: lattice values, cell centres, near-line, dyadic and any."""
    base = rng.integers(-1, size + 2, n).astype(float)
    kind = rng.integers(0, 4, n)
    off = np.where(kind == 0, _LINE_OFFSETS[rng.integers(0, len(_LINE_OFFSETS), n)], 0.5)
    off = np.where(kind == 2, rng.integers(0, 8, n) / 8.0, off)
    return np.where(kind == 3, rng.uniform(-1.0, size + 1.0, n), base + off)


def _hard_segments(rng, n, rows, cols):
    """(n, 4) segments [x0, y0, x1, y1] of the kinds a grid walk gets wrong first: lattice points and
    cell centres, segments along or beside grid lines (grazing an obstacle edge), through lattice
    points (corner touches, pinch points), 45-degree diagonals, tiny and long ones."""
    x0, y0 = _hard_coords(rng, n, cols), _hard_coords(rng, n, rows)
    x1, y1 = _hard_coords(rng, n, cols), _hard_coords(rng, n, rows)
    mode = rng.integers(0, 7, n)
    x1 = np.where(mode == 1, x0, x1)  # vertical: along a line x = k, or beside it, or in a column
    y1 = np.where(mode == 2, y0, y1)  # horizontal
    length = 10.0 ** rng.uniform(-12, -1, n)  # tiny
    ang = rng.uniform(0, 2 * np.pi, n)
    x1 = np.where(mode == 3, x0 + length * np.cos(ang), x1)
    y1 = np.where(mode == 3, y0 + length * np.sin(ang), y1)
    # through (or ending at) a lattice point P: P - a d .. P + b d
    px, py = rng.integers(0, cols + 1, n), rng.integers(0, rows + 1, n)
    d = rng.integers(-3, 4, (n, 2))
    d[(d == 0).all(axis=1)] = (1, 1)
    a, b = rng.choice([0.0, 0.5, 1.0, 1.5, 2.0], n), rng.choice([0.0, 0.5, 1.0, 2.5], n)
    through = mode == 4
    x0 = np.where(through, px - a * d[:, 0], x0)
    y0 = np.where(through, py - a * d[:, 1], y0)
    x1 = np.where(through, px + b * d[:, 0], x1)
    y1 = np.where(through, py + b * d[:, 1], y1)
    k = rng.integers(1, max(rows, cols), n) * rng.choice([-1, 1], n)  # 45 degrees, long ones too
    x1 = np.where(mode == 5, x0 + k, x1)
    y1 = np.where(mode == 5, y0 + k * rng.choice([-1, 1], n), y1)
    # inside the reference's one-cell obstacle frame (beyond it the reference has no obstacles)
    lo, hi = -0.5, np.array([cols, rows, cols, rows]) + 0.5
    return np.ascontiguousarray(np.clip(np.stack([x0, y0, x1, y1], axis=1), lo, hi))


def _pinch_grid(rng, rows, cols):
    """Obstacles touching diagonally everywhere (a random subset of a checkerboard) on random cells."""
    r, c = np.indices((rows, cols))
    return (((r + c) % 2 == 0) & (rng.random((rows, cols)) < 0.4)) | (
        rng.random((rows, cols)) < 0.05
    )


@pytest.mark.parametrize("kind", ["random", "pinch", "open"])
def test_line_of_sight_matches_the_reference_on_hard_segments(rng, kind):
    # every entry point of the walk: the module function, the batch, the grid copy with free radii
    # (jumps over open space), and the point test at both ends and at the midpoint
    from reference import reference_world

    seen = {True: 0, False: 0}
    for trial in range(4):
        rows, cols = int(rng.integers(4, 15)), int(rng.integers(4, 15))
        if kind == "random":
            occ = rng.random((rows, cols)) < 0.3
        elif kind == "pinch":
            occ = _pinch_grid(rng, rows, cols)
        else:  # big free blocks: the free-radius jumps
            occ = np.zeros((rows + 12, cols + 12), bool)
            occ[rng.integers(0, rows + 12, 3), rng.integers(0, cols + 12, 3)] = True
            rows, cols = occ.shape
        occ8 = occ.astype(np.uint8)
        world = reference_world(occ)
        los = _core.LineOfSight(occ8)
        segs = _hard_segments(rng, 250, rows, cols)
        batch = _core.segments_free(occ8, segs)
        for s, got in zip(segs, batch):
            p, q = s[:2], s[2:]
            expected = world.segment_free(p, q)
            assert got == expected, (kind, trial, s.tolist(), occ.astype(int).tolist())
            assert _core.segment_free(occ8, *s) == expected
            assert los.segment_free(*s) == expected, (
                kind,
                trial,
                s.tolist(),
                occ.astype(int).tolist(),
            )
            m = 0.5 * (p + q)
            for pt in (p, q, m):
                assert _core.point_free(occ8, *pt) == world.point_free(pt), (
                    pt.tolist(),
                    occ.astype(int).tolist(),
                )
            seen[bool(expected)] += 1
    assert min(seen.values()) > 0.1 * sum(seen.values())  # both verdicts are exercised


def test_points_far_outside_the_grid_are_blocked():
    # coordinates too large for a cell index (or not finite) are outside every grid; the walk and the
    # point test used to cast them to int64 (a crash for some, e.g. (1e300, 3.5))
    proc = run_isolated("""
        import numpy as np
        from ompl_improved_astar import _core
        occ = np.zeros((6, 6), np.uint8)
        far = [1e15, -1e15, 4.6e15, 2.0**63, 1e300, -1e300, float("inf"), float("-inf"), float("nan")]
        for v in far:
            for w in far + [3.5, 3.0]:
                assert not _core.point_free(occ, v, w) and not _core.point_free(occ, w, v), (v, w)
                assert not _core.segment_free(occ, v, w, 3.5, 3.5) and not _core.segment_free(occ, 3.5, 3.5, w, v)
        assert _core.point_free(occ, 3.5, 3.0) and _core.point_free(occ, 9.99e-1, 6.0)
        print("ok")
    """)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "ok"
