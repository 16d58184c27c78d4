"""
defaults.py
-----------

Every tunable default of the library, in one documented place (OMPL keeps its
magic numbers in ``tools/config/MagicConstants.h`` the same way). Modules
import these names; none restates a value.
"""

from __future__ import annotations

#: the paper's bisection factor k: each segment is divided into k equal parts
BISECTION_FACTOR = 2
#: pruning mode of the pipeline, the planners and the simplifier (see typed.PruningMode)
PRUNING = "paper"
#: at most this many bisect + two-way-prune rounds in "repeat" mode
MAX_ROUNDS = 20
#: "repeat" stops when a round shortens the path by less than this fraction
REPEAT_REL_TOL = 1e-9
#: B-spline sample spacing as a fraction of the grid resolution (cells)
SPACING_CELLS = 0.25
#: grid connectivity of the search
CONNECTIVITY = 8
#: heuristic of the search (the paper's)
HEURISTIC = "euclidean"
#: search algorithm of the pipeline and the planners
ALGORITHM = "astar"
#: method of shortest.shortest_path (see typed.ShortestMethod)
SHORTEST_METHOD = "mesh"
#: B-spline smoothing on by default
SMOOTHING = True
#: turning-point tolerance of the metrics, degrees
TOL_DEG = 1e-3
#: curvature below this (1/m) counts as straight in the metrics
MIN_CURVATURE = 1e-3
#: the planners poll OMPL's termination condition every this many expansions
PTC_POLL_EXPANSIONS = 50_000

__all__ = [
    "BISECTION_FACTOR",
    "PRUNING",
    "MAX_ROUNDS",
    "REPEAT_REL_TOL",
    "SPACING_CELLS",
    "CONNECTIVITY",
    "HEURISTIC",
    "ALGORITHM",
    "SHORTEST_METHOD",
    "SMOOTHING",
    "TOL_DEG",
    "MIN_CURVATURE",
    "PTC_POLL_EXPANSIONS",
]
