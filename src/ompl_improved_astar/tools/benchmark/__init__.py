"""
tools.benchmark
---------------

Planner benchmarks with OMPL's own tools: every planner (ours and any OMPL
geometric planner) is run by ``ompl.tools.Benchmark`` against the same world,
the OMPL log files are written by ``Benchmark.saveResultsToFile`` and turned
into the SQLite database of ``ompl_benchmark_statistics`` (Planner Arena
loads it), with our path metrics as extra run properties.

A campaign is a list of :class:`WorkUnit` (one map problem x one planner x
one run), each a plain picklable description that :func:`run_unit` executes
in any process (in-process or a ``ProcessPoolExecutor``). :func:`run_unit` runs a one-run ``ompl.tools.Benchmark``
and returns a :class:`RunRecord` of plain data (OMPL's run properties and
ours, the planner's common parameters, progress data, the paths). The
records of one problem are merged into one OMPL experiment: a fresh
``Benchmark`` whose recorded experiment data (a reference in OMPL 2.0.1,
checked at run time) receives the planners and runs, then
``saveResultsToFile`` writes the log and ``readBenchmarkLog`` /
``computeViews`` (the code behind the ``ompl_benchmark_statistics`` script)
build ``benchmark.db``.

Why not the post-run callback: in OMPL 2.0.1 the properties a Python post-run
event writes are lost (the event gets a copy), and when the callback runs the
solution has already been simplified in place. So the one-run Benchmark runs
with ``Request.simplify = False``; the post-run event records the raw
solution, runs OMPL's simplifier on a copy exactly as ``Benchmark.cpp`` does
(``simplifyMax`` of the setup's path simplifier, same column names:
``simplified solution length REAL`` etc.) and our
:class:`~ompl_improved_astar.geometric.path_simplifier.PathSimplifier`, and appends
everything to a Python list that is merged into the run afterwards.

Modules: :mod:`.records` (the plain data and the property names),
:mod:`.inputs` (checks, :class:`BenchmarkError`), :mod:`.problems` (map specs
to problems and units), :mod:`.world` (the per-process world cache),
:mod:`.setup` (checkers on a ``SimpleSetup``), :mod:`.run` (one unit),
:mod:`.log` (OMPL logs, ``benchmark.db``), :mod:`.summary` (``summary.md``,
``paths.json``), :mod:`.campaign` (:func:`run_campaign`), :mod:`.plots`
(figures).

Extra run properties (``name TYPE``; the database column is the name with
spaces replaced by ``_``), for ``P`` in ``solution`` (the planner's path),
``simplified solution`` (after OMPL's simplifier) and ``ias simplified
solution`` (after our PathSimplifier):

* ``P inflection points INTEGER`` (turning vertices of a polyline; for a
  B-spline output -- ImprovedAStar's smoothed stage -- the number of turns,
  :func:`metrics.inflection_points` with ``curve=True``), ``P turns INTEGER``
  (the curve count for every path: runs of same-direction turning, does not
  grow with sampling density), ``P turning angle REAL`` (rad),
  ``P bending energy REAL`` (1/m, our sampling-independent smoothness, see
  :mod:`ompl_improved_astar.metrics`), ``P max curvature REAL`` (1/m),
  ``P min clearance REAL`` (m, exact distance of the centre line to the raw
  obstacles, outside the map included, minus the robot radius),
  ``P exact valid BOOLEAN`` (every segment free by the exact check of the
  world's collision backend);
* ``ias simplified solution length REAL``, ``... segments INTEGER``,
  ``ias simplification time REAL`` (s);
* ``astar expansions INTEGER`` (our planners), ``state checks INTEGER``
  (state validity calls during the run), ``motion checks INTEGER`` (calls of
  the exact motion validator; only with ``motion_validator="exact"``, as
  OMPL's DiscreteMotionValidator is C++), ``collision checks INTEGER`` (their
  sum plus the segment checks our planners' improvement stages do
  internally).
"""

from __future__ import annotations

from .campaign import CampaignInterrupted, rebuild, run_campaign
from .inputs import (
    COLLISION_BACKENDS,
    MOTION_VALIDATORS,
    OUR_PLANNERS,
    BenchmarkError,
    available_planners,
    check_planners,
)
from .log import write_database, write_log
from .problems import default_query, make_units, parse_map_spec
from .records import EXTRA_PROPERTIES, PATH_PREFIXES, CampaignResult, Problem, RunRecord, WorkUnit
from .run import run_unit
from .summary import save_paths, summarize, summary_markdown

__all__ = [
    "BenchmarkError",
    "Problem",
    "WorkUnit",
    "RunRecord",
    "CampaignResult",
    "OUR_PLANNERS",
    "available_planners",
    "check_planners",
    "parse_map_spec",
    "make_units",
    "run_unit",
    "write_log",
    "write_database",
    "summarize",
    "summary_markdown",
    "run_campaign",
    "rebuild",
    "CampaignInterrupted",
    "default_query",
    "save_paths",
    "EXTRA_PROPERTIES",
    "PATH_PREFIXES",
    "MOTION_VALIDATORS",
    "COLLISION_BACKENDS",
]
