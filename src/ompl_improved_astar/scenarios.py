"""
scenarios.py
------------

Deprecated: moved to ompl_improved_astar.io.scenarios; this alias goes in 0.3.
"""

from .io.scenarios import *  # noqa: F401,F403
from .io.scenarios import __all__  # noqa: F401
