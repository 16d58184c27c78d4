"""
cli/reproduce.py
----------------

``ompl-improved-astar reproduce``: the paper's experiment (its Table 1 and
figures 4-6) on the bundled 40x40 map, or on any map you give it.

It plans with the paper's 8-connected and 4-connected A* (Euclidean
heuristic; the other commands default to jump point search), improves both paths
(bisection + two-way pruning) and smooths them (cubic B-spline), prints a
Table-1-style comparison beside the paper's numbers, and writes
``fig4_astar.png``, ``fig5_improved.png`` and ``fig6_smoothed.png`` (8-connected
run) and the same with a ``4conn_`` prefix into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from typing import Any

import numpy as np

from .. import defaults
from ..io import load_map
from ..io.bundled import BUNDLED_MAP, PAPER_QUERY, bundled_map_path, default_query, resolve_map_path
from ..pipeline import PlanResult, plan
from ..simplify import PRUNING_MODES
from ._options import check_output_dir, make_output_dir

log = logging.getLogger(__name__)

#: the paper's Table 1 (J. Phys.: Conf. Ser. 1848 (2021) 012013), as printed
PAPER = {
    "astar": {"length": 63.038, "inflection_points": 9},
    "improved": {"length": 53.616, "inflection_points": 3},
    "reduction": {"length_pct": 15.8, "inflection_points_pct": 66.7},
}
#: the query of the paper's experiment on the bundled map (io.bundled.PAPER_QUERY; old name)
BUNDLED_QUERY = PAPER_QUERY

__all__ = ["PAPER", "BUNDLED_MAP", "BUNDLED_QUERY", "bundled_map_path", "table", "add_parser", "run"]


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's Table 1 and figures 4-6",
        description="Run A* (8- and 4-connected) -> improved A* -> B-spline on the paper-style map, "
        "print a Table-1-style comparison with the paper's numbers and write fig4/fig5/fig6 PNGs.",
    )
    p.add_argument("--map", default=None,
                   help=f"map file (.map, .yaml, .png); default: the bundled maps/{BUNDLED_MAP}")
    p.add_argument("--start", nargs=2, type=float, metavar=("X", "Y"),
                   help="start point in metres (default: bundled map (1.5, 1.5); other maps: the free "
                   "cell nearest the lower-left corner, io.bundled.default_query)")
    p.add_argument("--goal", nargs=2, type=float, metavar=("X", "Y"),
                   help="goal point in metres (default: bundled map (38.5, 38.5); other maps: the free "
                   "cell nearest the upper-right corner)")
    p.add_argument("--out", default="reproduce_out", help="folder for the PNG figures (created; default %(default)s)")
    p.add_argument("--pruning", choices=PRUNING_MODES, default=defaults.PRUNING,
                   help="two-way pruning: the paper's single round (default) or repeat until no gain")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=run)
    return p


def _fmt(v: float | None, spec: str = ".3f", suffix: str = "") -> str:
    return "-" if v is None else f"{v:{spec}}{suffix}"


def table(runs: dict[int, PlanResult], grid_name: str, start: np.ndarray, goal: np.ndarray) -> str:
    """The Table-1-style text (runs: connectivity -> PlanResult)."""
    head = ("algorithm", "path length (m)", "inflection points", "length reduction", "inflection reduction",
            "smoothness (1/m)", "max curvature (1/m)")
    rows: list[tuple[str, ...]] = [
        ("paper: A*", _fmt(PAPER["astar"]["length"]), str(PAPER["astar"]["inflection_points"]), "", "", "", ""),
        ("paper: improved A*", _fmt(PAPER["improved"]["length"]), str(PAPER["improved"]["inflection_points"]),
         _fmt(PAPER["reduction"]["length_pct"], ".1f", " %"), _fmt(PAPER["reduction"]["inflection_points_pct"], ".1f", " %"),
         "", ""),
    ]

    def curv(m: dict[str, Any]) -> tuple[str, str]:
        return _fmt(m["smoothness"], ".2f"), _fmt(m["max_curvature"], ".2f")

    for conn, r in runs.items():
        if not r.found:
            rows.append((f"A*, {conn}-connected", "no path", "", "", "", "", ""))
            continue
        a, i = r.stages["astar"].metrics, r.stages["improved"].metrics
        rows.append((f"A*, {conn}-connected", _fmt(a["length"]), str(a["inflection_points"]), "", "", *curv(a)))
        rows.append((f"improved A* (from {conn}-conn.)", _fmt(i["length"]), str(i["inflection_points"]),
                     _fmt(r.reduction["length_pct"], ".1f", " %"), _fmt(r.reduction["inflection_points_pct"], ".1f", " %"),
                     *curv(i)))
        if "smoothed" in r.stages:
            s = r.stages["smoothed"]
            label = f"B-spline smoothed ({conn}-conn.)" + (" [polyline fallback]" if s.extras["fallback"] else "")
            rows.append((label, _fmt(s.metrics["length"]), str(s.metrics["inflection_points"]),
                         _fmt(r.reduction.get("smoothed_length_pct"), ".1f", " %"), "", *curv(s.metrics)))
    widths = [max(len(h), *(len(row[c]) for row in rows)) for c, h in enumerate(head)]
    lines = [
        f"Table 1 reproduced on {grid_name}: start ({start[0]:g}, {start[1]:g}) -> goal ({goal[0]:g}, {goal[1]:g})",
        "",
        "  ".join(h.ljust(widths[0]) if c == 0 else h.rjust(widths[c]) for c, h in enumerate(head)),
        "  ".join("-" * w for w in widths),
    ]
    for row in rows:
        lines.append("  ".join(v.ljust(widths[0]) if c == 0 else v.rjust(widths[c]) for c, v in enumerate(row)))
    pa, pi = PAPER["astar"]["length"], PAPER["improved"]["length"]
    lines += [
        "",
        "Reduction = (A* - improved) / A*. Smoothness = discrete integral of curvature^2 over arc length and",
        "max curvature, both on the path resampled at the B-spline spacing (a polyline's corners count as",
        "their turn spread over one spacing); B-spline turns = runs of same-direction curvature.",
        "The paper's map is not published; ours is a 40x40 map in the spirit of its figures.",
        f"The paper prints 15.8 %; its two lengths give {100 * (pa - pi) / pa:.1f} %.",
        "Against an optimal 8-connected A* the possible length gain is small (an octile path is at most",
        "8.2 % longer than the straight line); against a 4-connected A* it is large.",
    ]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    """Run the ``reproduce`` subcommand; the exit code (1: no 8-connected path)."""
    out = None if args.no_figures else check_output_dir(args.out, "--out")
    path = bundled_map_path() if args.map is None else resolve_map_path(args.map)
    grid = load_map(path)
    if args.start is None or args.goal is None:
        d_start, d_goal = default_query(grid)
    start = np.array(args.start if args.start is not None else d_start, dtype=float)
    goal = np.array(args.goal if args.goal is not None else d_goal, dtype=float)
    runs = {}
    for conn in (8, 4):
        # the paper's search: plain A*, Euclidean heuristic (not the default jump point search)
        runs[conn] = plan(grid, start, goal, connectivity=conn, algorithm="astar", pruning=args.pruning)
    figures = {}
    if out is not None and runs[8].found:  # out is None iff --no-figures
        from ..plot import plot_paper_figures

        assert out is not None  # checked above unless --no-figures
        make_output_dir(out, "--out")
        figures.update({k: str(v) for k, v in plot_paper_figures(grid, runs[8], out).items()})
        if runs[4].found:
            figures.update({f"4conn_{k}": str(v) for k, v in plot_paper_figures(grid, runs[4], out, prefix="4conn_").items()})
    if args.json:
        doc = {
            "map": str(path),
            "start": start.tolist(),
            "goal": goal.tolist(),
            "paper": PAPER,
            "runs": {f"{c}-connected": r.to_dict() for c, r in runs.items()},
            "figures": figures,
        }
        sys.stdout.write(json.dumps(doc, allow_nan=False) + "\n")
    else:
        sys.stdout.write(table(runs, grid.name or str(path), start, goal))
        for v in figures.values():
            sys.stdout.write(f"wrote {v}\n")
    return 0 if runs[8].found else 1
