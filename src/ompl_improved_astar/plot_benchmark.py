"""
plot_benchmark.py
-----------------

Deprecated: moved to ompl_improved_astar.tools.benchmark.plots; this alias goes in 0.3.
"""

from .tools.benchmark.plots import *  # noqa: F401,F403
from .tools.benchmark.plots import __all__  # noqa: F401
