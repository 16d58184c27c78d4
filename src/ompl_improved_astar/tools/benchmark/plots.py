"""
plots.py
--------

Figures of a benchmark campaign (matplotlib, Agg canvas; no pyplot state):
per problem, box plots of time, solution length and inflection points per
planner, read from the ``benchmark.db`` that ``ompl_benchmark_statistics``
builds (so any such database can be re-plotted), and the paths of every
planner drawn over the map.
"""

from __future__ import annotations

import json
import logging
import math
import sqlite3
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...grid import OccupancyGrid
from ...io import load_map
from .problems import file_stem

log = logging.getLogger(__name__)

__all__ = ["BOX_METRICS", "read_runs", "plot_boxplots", "plot_paths", "plot_campaign"]

#: (database column of the runs table, axis label) of the box plots
BOX_METRICS = (
    ("time", "time (s)"),
    ("solution_length", "solution length (m)"),
    ("solution_inflection_points", "inflection points"),
)
_BOX_COLUMNS = tuple(c for c, _ in BOX_METRICS)


def _figure(width: float, height: float):
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: TID251
        from matplotlib.figure import Figure  # noqa: TID251
    except ImportError as exc:  # pragma: no cover - matplotlib is a dependency
        raise ImportError("plots need matplotlib: pip install matplotlib") from exc
    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _planner_label(name: str) -> str:
    return name[len("geometric_") :] if name.startswith("geometric_") else name


def read_runs(database, columns: Sequence[str] = _BOX_COLUMNS) -> dict:
    """
    Per experiment and planner, the values of some ``runs`` columns.

    ``time`` is kept for every run; every other column only for the runs that
    found an exact solution (``solved = 1``): OMPL also records the length of
    *approximate* solutions, which would otherwise look like short paths.

    Returns
    -------
    dict
      ``{experiment name: {planner name: {column: [values...]}}}``; missing
      columns and NULL values are left out; planner names without OMPL's
      ``geometric_`` prefix, in database order.
    """
    con = sqlite3.connect(str(database))
    try:
        have = {row[1] for row in con.execute("PRAGMA table_info(runs)")}
        cols = [c for c in columns if c in have]
        sel = "".join(f", r.{c}" for c in cols)
        rows = con.execute(
            f"SELECT e.name, p.name, r.solved{sel} FROM runs r "
            "JOIN experiments e ON r.experimentid = e.id "
            "JOIN plannerConfigs p ON r.plannerid = p.id ORDER BY e.id, r.id"
        ).fetchall()
    finally:
        con.close()
    out: dict = {}
    for row in rows:
        exp, planner, solved, values = row[0], _planner_label(row[1]), row[2], row[3:]
        d = out.setdefault(exp, {}).setdefault(planner, {c: [] for c in cols})
        for c, v in zip(cols, values, strict=True):
            if c != "time" and solved != 1:
                continue
            if v is not None and not (isinstance(v, float) and math.isnan(v)):
                d[c].append(float(v))
    return out


def plot_boxplots(runs_by_planner: dict, path, title: str = "") -> Path:
    """
    One row of box plots (time, length, inflection points) per planner.

    Parameters
    ----------
    runs_by_planner : dict
      ``{planner: {column: [values]}}`` (one experiment of :func:`read_runs`).
    path : path
      PNG file to write.
    """
    planners = list(runs_by_planner)
    fig = _figure(4.2 * len(BOX_METRICS), 3.6)
    for k, (col, label) in enumerate(BOX_METRICS):
        ax = fig.add_subplot(1, len(BOX_METRICS), k + 1)
        data = [runs_by_planner[p].get(col, []) for p in planners]
        positions = [i + 1 for i, d in enumerate(data) if d]
        if positions:
            ax.boxplot([d for d in data if d], positions=positions, widths=0.6)
        ax.set_xticks(range(1, len(planners) + 1))
        ax.set_xticklabels(planners, rotation=30, ha="right", fontsize=8)
        ax.set_xlim(0.4, len(planners) + 0.6)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
        for i, d in enumerate(data):
            if not d:
                ax.text(
                    i + 1,
                    0.5,
                    "no exact solution",
                    transform=ax.get_xaxis_transform(),
                    ha="center",
                    va="center",
                    fontsize=7,
                    rotation=90,
                    color="0.4",
                )
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(str(path))
    return path


def plot_paths(
    grid: OccupancyGrid, paths: dict, path, start=None, goal=None, title: str = ""
) -> Path:
    """
    The paths of each planner over the map, one panel per planner.

    Parameters
    ----------
    grid : OccupancyGrid
    paths : dict
      ``{planner: {"solution": [(n, 2) arrays, one per run], "ias simplified
      solution": [...]}}``; solutions are drawn in colour (all runs), the
      first run after our PathSimplifier as a dashed black line. (The
      campaign passes exact solutions only.)
    path : path
      PNG file to write.
    start, goal : (2,) float, metres, optional
    """
    planners = list(paths) or ["(none)"]
    n = len(planners)
    ncols = min(n, 3)
    nrows = int(math.ceil(n / ncols))
    (x0, y0), (x1, y1) = grid.bounds
    aspect = (y1 - y0) / max(x1 - x0, 1e-9)
    fig = _figure(4.0 * ncols, 4.0 * nrows * min(max(aspect, 0.4), 2.5) + 0.4)
    colours = [
        "tab:blue",
        "tab:orange",
        "tab:green",
        "tab:red",
        "tab:purple",
        "tab:brown",
        "tab:pink",
    ]
    for i, planner in enumerate(planners):
        ax = fig.add_subplot(nrows, ncols, i + 1)
        ax.imshow(
            grid.occupied,
            origin="lower",
            extent=(x0, x1, y0, y1),
            cmap="Greys",
            vmin=0,
            vmax=1.4,
            interpolation="nearest",
        )
        kinds = paths.get(planner, {})
        c = colours[i % len(colours)]
        sols = kinds.get("solution", [])
        for j, pts in enumerate(sols):
            pts = np.asarray(pts)
            ax.plot(
                pts[:, 0],
                pts[:, 1],
                "-",
                color=c,
                lw=1.2,
                alpha=0.8 if j == 0 else 0.35,
                label="solution" if j == 0 else None,
            )
        ours = kinds.get("ias simplified solution", [])
        if ours:
            pts = np.asarray(ours[0])
            ax.plot(pts[:, 0], pts[:, 1], "--", color="k", lw=1.0, label="our PathSimplifier")
        if start is not None:
            ax.plot(*start, "o", color="tab:green", ms=5)
        if goal is not None:
            ax.plot(*goal, "*", color="tab:red", ms=8)
        ax.set_title(f"{planner} ({len(sols)} solved)", fontsize=9)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
        if sols or ours:
            ax.legend(fontsize=6, loc="best")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(str(path))
    return path


def _paths_from_records(records) -> dict:
    out: dict = {}
    for r in sorted(records, key=lambda r: r.unit.run):
        prob = r.unit.problem
        entry = out.setdefault(
            prob.name,
            {
                "map": prob.map_path,
                "start": prob.start,
                "goal": prob.goal,
                "planners": {},
            },
        )
        kinds = entry["planners"].setdefault(r.unit.planner, {})
        if r.properties.get("solved BOOLEAN") != "1":
            continue  # approximate solutions are not drawn
        for kind, pts in r.paths.items():
            kinds.setdefault(kind, []).append(np.asarray(pts))
    return out


def _paths_from_json(path) -> dict:
    out: dict = {}
    for item in json.loads(Path(path).read_text()):
        entry = out.setdefault(
            item["problem"],
            {
                "map": item["map"],
                "start": item.get("start"),
                "goal": item.get("goal"),
                "planners": {},
            },
        )
        kinds = entry["planners"].setdefault(item["planner"], {})
        if not item.get("solved", True):
            continue
        kinds.setdefault(item["kind"], []).append(np.asarray(item["points"]))
    return out


def plot_campaign(database, records=None, out=None) -> list[Path]:
    """
    All figures of a campaign: ``<problem>_boxplots.png`` and
    ``<problem>_paths.png`` per problem, beside the database (or in ``out``).

    Parameters
    ----------
    database : path
      The ``benchmark.db`` of the campaign.
    records : sequence of RunRecord, optional
      The campaign's records (for the paths); default: ``paths.json`` beside
      the database.
    out : path, optional
      Output folder (default: the database's folder).

    Returns
    -------
    list of Path
      The PNG files written.
    """
    database = Path(database)
    out = Path(out) if out is not None else database.parent
    figures = []
    runs = read_runs(database)
    for exp, by_planner in runs.items():
        figures.append(plot_boxplots(by_planner, out / f"{file_stem(exp)}_boxplots.png", title=exp))
    if records is not None:
        paths = _paths_from_records(records)
    elif (database.parent / "paths.json").exists():
        paths = _paths_from_json(database.parent / "paths.json")
    else:
        paths = {}
    grids: dict = {}
    for exp, entry in paths.items():
        if entry["map"] not in grids:
            grids[entry["map"]] = load_map(entry["map"])  # the raw map (not inflated)
        figures.append(
            plot_paths(
                grids[entry["map"]],
                entry["planners"],
                out / f"{file_stem(exp)}_paths.png",
                entry["start"],
                entry["goal"],
                title=exp,
            )
        )
    log.info("benchmark plots: wrote %d figures to %s", len(figures), out)
    return figures
