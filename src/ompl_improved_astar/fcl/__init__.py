"""
ompl_improved_astar.fcl
-----------------------

Exact collision checking with FCL (python-fcl) for a planar robot: obstacle
worlds built from occupancy grids or mesh files (:class:`FclWorld`), the
swept-disc segment checker (:class:`FclSegmentChecker`), and the planar
geometry they are built from.

Modules: :mod:`.geometry` (polygon geometry, NumPy only), :mod:`.meshes`
(mesh files, sections, extrusion; trimesh), :mod:`.world` (:class:`FclWorld`),
:mod:`.checker` (:class:`FclSegmentChecker`), :mod:`.broad` (the planar broad
phase of batched queries). Inside this package ``import fcl``
is python-fcl (absolute imports).
"""

from __future__ import annotations

from .checker import FclSegmentChecker
from .geometry import (
    GRID_EPS,
    EvenOdd,
    convex_hull,
    convex_pieces,
    frame_rectangles,
    grid_outline,
    grid_rectangles,
    grown_hull,
)
from .meshes import MESH_SUFFIXES, extrude_edges, extrude_rectangles, load_mesh, section_edges
from .world import BOUNDS_TOL, FclWorld, check_radius

__all__ = [
    "FclWorld",
    "FclSegmentChecker",
    "check_radius",
    "GRID_EPS",
    "BOUNDS_TOL",
    "MESH_SUFFIXES",
    "grid_rectangles",
    "grid_outline",
    "frame_rectangles",
    "EvenOdd",
    "convex_hull",
    "grown_hull",
    "convex_pieces",
    "load_mesh",
    "section_edges",
    "extrude_edges",
    "extrude_rectangles",
]
