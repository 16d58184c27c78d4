"""
errors.py
---------

Exception types. Every error this library raises for bad input is an
:class:`ImprovedAStarError`, and also a standard exception (``ValueError`` or
``FileNotFoundError``) so callers can catch either.
"""


class ImprovedAStarError(Exception):
    """Base class of every error raised by ompl_improved_astar."""


class InputError(ImprovedAStarError, ValueError):
    """A parameter or argument has a bad value (the message names it)."""


class MapFormatError(InputError):
    """A map, image, scenario or mesh file is malformed (the message names the file)."""


class MapFileNotFoundError(ImprovedAStarError, FileNotFoundError):
    """A map, image, scenario or mesh file does not exist."""


class QueryError(InputError):
    """A start or goal is outside the map, inside an obstacle, or not finite."""


class MissingDependencyError(ImprovedAStarError, ImportError):
    """An optional package needed for a feature or file format is not installed (the message names it)."""


__all__ = [
    "ImprovedAStarError",
    "InputError",
    "MapFormatError",
    "MapFileNotFoundError",
    "QueryError",
    "MissingDependencyError",
]
