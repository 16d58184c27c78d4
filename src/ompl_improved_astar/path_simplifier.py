"""
path_simplifier.py
------------------

Deprecated: moved to ompl_improved_astar.geometric.path_simplifier; this alias goes in 0.3.
"""

from __future__ import annotations

from .geometric.path_simplifier import PathSimplifier

__all__ = ["PathSimplifier"]
