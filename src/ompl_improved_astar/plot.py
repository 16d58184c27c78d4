"""
plot.py
-------

Figures of maps and planned paths (PNG). The only module that imports
matplotlib; it draws on ``matplotlib.figure.Figure`` objects with the Agg
canvas and never touches pyplot's global state, so it works headless and
whatever backend the caller has chosen.

* :func:`plot_plan` draws a map and the stages of a
  :class:`~ompl_improved_astar.pipeline.PlanResult`.
* :func:`plot_paper_figures` writes the figures of the paper's experiment:
  fig. 4 (the A* path), fig. 5 (the improved path over the A* path) and
  fig. 6 (the smoothed path).
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import InputError
from .grid import OccupancyGrid

if TYPE_CHECKING:  # pragma: no cover
    from .pipeline import PlanResult

__all__ = ["plot_plan", "plot_paper_figures", "STAGE_STYLE"]

log = logging.getLogger(__name__)

#: how each stage is drawn: colour, line style, width, marker, label
STAGE_STYLE: dict[str, dict[str, Any]] = {
    "astar": dict(color="#e8710a", ls="--", lw=1.6, marker="o", ms=3.0, label="A*"),
    "improved": dict(color="#1967d2", ls="-", lw=2.2, marker="s", ms=5.0, label="improved A*"),
    "smoothed": dict(color="#188038", ls="-", lw=2.4, marker=None, ms=0.0, label="B-spline smoothed"),
    "shortest": dict(color="#a142f4", ls=":", lw=2.0, marker="D", ms=4.0, label="exact shortest"),
}
OBSTACLE = "#202124"
FREE = "#f8f9fa"
INFLATED = "#9aa0a6"  # cells blocked only by the robot-radius inflation
#: figures of tall maps are at most this high (inches); their width shrinks instead
_MAX_HEIGHT_IN = 10.0


def _mpl():
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.colors import ListedColormap
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "plotting needs matplotlib (a dependency of ompl-improved-astar): pip install matplotlib"
        ) from exc
    return Figure, FigureCanvasAgg, ListedColormap


def _new_axes(grid: OccupancyGrid, size_in: float = 6.5, raw: OccupancyGrid | None = None) -> tuple[Any, Any]:
    Figure, FigureCanvasAgg, ListedColormap = _mpl()
    (x0, y0), (x1, y1) = grid.bounds
    aspect = (y1 - y0) / max(x1 - x0, 1e-12)
    width, height = size_in, max(2.5, size_in * aspect) + 0.6
    if height > _MAX_HEIGHT_IN:  # a tall map: keep the page height, narrow the map instead
        width, height = max(2.0, (_MAX_HEIGHT_IN - 0.6) / aspect), _MAX_HEIGHT_IN
    fig = Figure(figsize=(width, height), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    # 0 free, 1 obstacle, 2 free in the raw map but blocked by the inflation
    shade = grid.occupied.astype(np.uint8)
    if raw is not None and raw.shape == grid.shape:
        shade = np.where(raw.occupied, 1, np.where(grid.occupied, 2, 0)).astype(np.uint8)
    cmap = ListedColormap([FREE, OBSTACLE, INFLATED])
    ax.imshow(shade, origin="lower", extent=(x0, x1, y0, y1), cmap=cmap,
              vmin=0, vmax=2, interpolation="nearest")
    if max(grid.shape) <= 64:  # cell lines on small maps, like the paper's figures
        res = grid.resolution
        ax.set_xticks(np.arange(x0, x1 + 0.5 * res, res), minor=True)
        ax.set_yticks(np.arange(y0, y1 + 0.5 * res, res), minor=True)
        ax.grid(which="minor", color="#dadce0", lw=0.4)
        ax.tick_params(which="minor", length=0)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig, ax


def _label(name: str, metrics: dict, extras: dict) -> str:
    base = str(STAGE_STYLE.get(name, {}).get("label", name))
    if metrics.get("length") is None:
        return base
    txt = f"{base}: {metrics['length']:.2f} m"
    if name != "smoothed":
        n = metrics["inflection_points"]
        txt += f", {n} turn{'' if n == 1 else 's'}"
    elif extras.get("fallback"):
        txt += " (fell back to the polyline)"
    return txt


def _draw_stage(ax, stage, zorder):
    style = dict(STAGE_STYLE.get(stage.name, dict(color="k", ls="-", lw=1.5, marker=None, ms=0, label=stage.name)))
    style.pop("label")
    pts = np.asarray(stage.points)
    if len(pts) == 0:
        return
    marker = style.pop("marker")
    ms = style.pop("ms")
    dense = len(pts) > 400
    ax.plot(pts[:, 0], pts[:, 1], marker=None if dense else marker, markersize=ms, zorder=zorder,
            label=_label(stage.name, stage.metrics, stage.extras), solid_capstyle="round", **style)


def _draw_ends(ax, start, goal):
    ax.plot(*start, marker="o", ms=10, mfc="#34a853", mec="white", mew=1.5, ls="none", zorder=10, label="start")
    ax.plot(*goal, marker="*", ms=15, mfc="#ea4335", mec="white", mew=1.0, ls="none", zorder=10, label="goal")


def _save(fig: Any, path: str | os.PathLike[str]) -> Path:
    """Write the figure through a temporary file in the same folder: never a half-written PNG."""
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        if path.parent and not path.parent.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
        fig.tight_layout()
        # "tight": the saved area grows to hold everything drawn, the legend outside the axes included
        fig.savefig(os.fspath(tmp), bbox_inches="tight", pad_inches=0.15)
        os.replace(tmp, path)
    except OSError as exc:
        if tmp.parent.is_dir():
            tmp.unlink(missing_ok=True)
        raise InputError(f"cannot write figure {str(path)!r}: {exc.strerror or exc}") from None
    log.info("wrote %s", path)
    return path


def plot_plan(
    grid: OccupancyGrid, plan_result: PlanResult, path_png: str | os.PathLike, title: str | None = None,
    stages: Sequence[str] | None = None, raw: OccupancyGrid | None = None,
) -> Path:
    """
    Draw a map and the paths of a plan.

    Parameters
    ----------
    grid : OccupancyGrid
    plan_result : PlanResult
      From :func:`ompl_improved_astar.pipeline.plan`.
    path_png : str or path-like
      Output file (PNG); parent folders are created. Written atomically.
    title : str, optional
    stages : sequence of str, optional
      Stage names to draw (default: all of the result's stages).
    raw : OccupancyGrid, optional
      The map before inflation: its obstacles are drawn dark and the cells
      blocked only by the robot-radius inflation light grey.

    Returns
    -------
    pathlib.Path
      The file written.

    Raises
    ------
    InputError
      The file cannot be written (folder not writable, a folder of that name...).
    """
    fig, ax = _new_axes(grid, raw=raw)
    names = list(plan_result.stages) if stages is None else list(stages)
    for z, name in enumerate(names):
        if name in plan_result.stages:
            _draw_stage(ax, plan_result.stages[name], 3 + z)
    _draw_ends(ax, plan_result.start, plan_result.goal)
    if raw is not None:
        ax.fill([], [], color=INFLATED, label="robot-radius margin")
    if title is None:
        title = grid.name or "plan"
        if not plan_result.found:
            title += " (no path)"
    ax.set_title(title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.set_figwidth(fig.get_figwidth() + 2.6)
    return _save(fig, path_png)


def plot_paper_figures(
    grid: OccupancyGrid, plan_result: PlanResult, out_dir: str | os.PathLike, prefix: str = ""
) -> dict[str, Path]:
    """
    The figures of the paper's experiment, as PNG files in ``out_dir``.

    ``fig4_astar.png``: the A* path; ``fig5_improved.png``: the improved path
    over the A* path; ``fig6_smoothed.png``: the B-spline over the improved
    path. Returns ``{"fig4": Path, "fig5": Path, "fig6": Path}`` (only the
    figures whose stages exist).
    """
    out = Path(out_dir)
    name = grid.name or "map"
    figs = {
        "fig4": (f"{prefix}fig4_astar.png", ["astar"], f"Fig. 4 (style): A* path on {name}"),
        "fig5": (f"{prefix}fig5_improved.png", ["astar", "improved"], f"Fig. 5 (style): improved A* over A* on {name}"),
        "fig6": (f"{prefix}fig6_smoothed.png", ["improved", "smoothed"], f"Fig. 6 (style): B-spline smoothed path on {name}"),
    }
    written = {}
    for key, (fname, stages, title) in figs.items():
        if all(s in plan_result.stages for s in stages):
            written[key] = plot_plan(grid, plan_result, out / fname, title=title, stages=stages)
    return written
