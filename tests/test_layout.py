"""
The architecture's rules, checked on the source tree (docs/ARCHITECTURE.md):

* only ``base/``, ``geometric/`` and ``tools/`` import ``ompl``;
* only ``fcl/`` (and the OMPL side that adapts it) imports python-fcl and trimesh;
* only the plot modules import matplotlib;
* ``import ompl_improved_astar`` loads none of ompl, fcl, trimesh, matplotlib;
* every lazily exported name resolves, and the package ships its type information.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

import ompl_improved_astar as ia

SRC = Path(__file__).resolve().parents[1] / "src" / "ompl_improved_astar"
PKG = Path(ia.__file__).resolve().parent

#: top-level module -> the package folders / files allowed to import it
ALLOWED = {
    "ompl": ("base/", "geometric/", "tools/"),
    "fcl": ("fcl/", "base/", "tools/"),
    "trimesh": ("fcl/",),
    "matplotlib": ("plot.py", "tools/benchmark/plots.py"),
}


def _imports(path: Path) -> set[str]:
    """Top-level names of every module ``path`` imports (absolute imports only)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def _sources() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def test_source_tree_found():
    files = {p.relative_to(SRC).as_posix() for p in _sources()}
    for required in (
        "base/__init__.py",
        "geometric/__init__.py",
        "tools/__init__.py",
        "fcl/__init__.py",
        "io/__init__.py",
        "typed.py",
        "defaults.py",
        "_checks.py",
    ):
        assert required in files, f"{required} missing from {SRC}"


@pytest.mark.parametrize("module", sorted(ALLOWED))
def test_heavy_imports_stay_in_their_layer(module):
    offenders = []
    for path in _sources():
        rel = path.relative_to(SRC).as_posix()
        if module in _imports(path) and not rel.startswith(ALLOWED[module]):
            offenders.append(rel)
    assert not offenders, f"{module} imported outside {ALLOWED[module]}: {offenders}"


def test_import_is_light():
    code = (
        "import sys, ompl_improved_astar as ia\n"
        "ia.OccupancyGrid, ia.astar, ia.load_map, ia.GridSegmentChecker\n"
        "heavy = [m for m in ('ompl', 'fcl', 'trimesh', 'matplotlib') if m in sys.modules]\n"
        "print(','.join(heavy))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"`import ompl_improved_astar` loaded {out.stdout.strip()}"


def test_numpy_layer_imports_no_ompl_side():
    """The NumPy layer never imports the OMPL side (arrows point from OMPL to NumPy only)."""
    ompl_side = ("base", "geometric", "tools", "cli")
    offenders = []
    for path in _sources():
        rel = path.relative_to(SRC)
        if (
            rel.parts[0] in ompl_side
            or len(rel.parts) == 1
            and rel.name in _SHIMS | {"__main__.py", "__init__.py"}
        ):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level > 0 and node.module:
                if node.module.split(".")[0] in ompl_side:
                    offenders.append(f"{rel.as_posix()} -> {node.module}")
    assert not offenders, offenders


#: one-release aliases of the old flat layout (each re-exports from its new home)
_SHIMS = {
    "benchmark.py",
    "plot_benchmark.py",
    "planners.py",
    "path_simplifier.py",
    "validity.py",
    "ompl_util.py",
    "collision.py",
    "scenarios.py",
}


def test_lazy_exports_resolve():
    for name in ia.__all__:
        assert getattr(ia, name) is not None, name
    assert set(ia.__all__) <= set(dir(ia))


def test_type_information_shipped():
    assert (PKG / "py.typed").is_file()
    assert (PKG / "_core.pyi").is_file()


def test_version_matches_the_installed_metadata():
    from importlib.metadata import version

    assert ia.__version__ == version("ompl-improved-astar")


def test_lint_clean():
    """ruff enforces the import rule (banned ompl/matplotlib) and the style on the whole project."""
    root = SRC.parents[1]
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "src", "tests", "benchmarks", "examples"],
                         cwd=root, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
