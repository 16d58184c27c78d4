"""
benchmark.py
------------

Deprecated: moved to ompl_improved_astar.tools.benchmark; this alias goes in 0.3.
"""

from .tools.benchmark import *  # noqa: F401,F403
from .tools.benchmark import __all__  # noqa: F401
