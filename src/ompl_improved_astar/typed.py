"""
typed.py
--------

The package's types: array aliases, the vocabulary of named choices (pruning
modes, state-space kinds, stage names) and the **segment-checker protocol**,
the seam between the path algorithms (pruning, smoothing, metrics, shortest
paths) and the collision backends (grid line of sight, FCL swept disc, a
user's OMPL ``SpaceInformation``).

A segment checker is anything callable as ``checker(p, q) -> bool`` on two
``(2,)`` world points (True = the straight segment is free). Backends that can
do more say so by implementing the optional protocols below; algorithms test
for them with ``isinstance`` (the protocols are ``runtime_checkable``) instead
of probing attributes ad hoc. Every checker must be safe to call from several
threads at once.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol, TypeVar, Union, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:  # pragma: no cover
    from .grid import OccupancyGrid

Integer = Union[int, np.integer]
Floating = Union[float, np.floating]
Number = Union[Integer, Floating]
#: an ``(n, 2)`` float64 polyline in world metres
Path2 = NDArray[np.float64]
#: one point: a sequence of numbers (``(x, y)``) or a 1-D NumPy array; unlike ``ArrayLike`` it is indexable
PointLike = Union[Sequence[float], NDArray[Any]]

_C = TypeVar("_C", bound="_Choice")


class _Choice(str, enum.Enum):
    """A named choice that compares equal to its string value (``PruningMode.PAPER == "paper"``)."""

    def __str__(self) -> str:  # "paper", not "PruningMode.PAPER"
        return str(self.value)

    @classmethod
    def values(cls) -> tuple[str, ...]:
        return tuple(m.value for m in cls)

    @classmethod
    def parse(cls: type[_C], value: object, what: str | None = None) -> _C:
        """The member named by ``value`` (a member, its value, or an alias); InputError otherwise."""
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            key = value.strip().lower()
            key = cls._aliases().get(key, key)
            for m in cls:
                if m.value.lower() == key:
                    return m
        from .errors import InputError

        name = what or cls.__name__
        raise InputError(f"`{name}` must be one of {', '.join(cls.values())}, got {value!r}")

    @classmethod
    def _aliases(cls) -> dict[str, str]:
        return {}


class PruningMode(_Choice):
    """How the A\\* path is shortened after bisection.

    ``paper``: the paper's bisect -> prune start->goal -> bisect -> prune goal->start, once
    (``two_way`` is accepted as an alias, the planners' historical name);
    ``repeat``: rounds of that while the length improves; ``none``: no pruning;
    ``taut``: the path pulled tight (the shortest path homotopic to the A* path, bending
    only at obstacle corners; never longer than ``paper``; see :mod:`.taut`).
    """

    PAPER = "paper"
    REPEAT = "repeat"
    NONE = "none"
    TAUT = "taut"

    @classmethod
    def _aliases(cls) -> dict[str, str]:
        return {"two_way": "paper", "two-way": "paper"}


class ShortestMethod(_Choice):
    """How :func:`~ompl_improved_astar.shortest.shortest_path` finds the exact optimum.

    ``mesh``: an interval search over a navigation mesh of the free space (Polyanya
    style, compiled; fast); ``visibility``: A* over the lazily checked visibility graph
    of the obstacle corners (NumPy; slow, kept as the independent reference).
    """

    MESH = "mesh"
    VISIBILITY = "visibility"


class SpaceKind(_Choice):
    """The 2-D OMPL state spaces the library plans in."""

    R2 = "R2"
    SE2 = "SE2"


class StageName(_Choice):
    """Names of the pipeline's stages, in order (JSON keys of ``plan --json``)."""

    ASTAR = "astar"
    IMPROVED = "improved"
    SMOOTHED = "smoothed"
    #: the exact any-angle optimum (AnyAngleShortest)
    SHORTEST = "shortest"


@runtime_checkable
class SegmentChecker(Protocol):
    """``checker(p, q) -> bool``: True iff the straight segment p -> q is collision-free."""

    def __call__(self, p: PointLike, q: PointLike, /) -> bool: ...


@runtime_checkable
class BatchSegmentChecker(SegmentChecker, Protocol):
    """A checker that also tests many segments at once: ``many(P, Q) -> (m,) bool``."""

    def many(self, p: ArrayLike, q: ArrayLike, /) -> NDArray[np.bool_]: ...


@runtime_checkable
class PointChecker(Protocol):
    """A checker that can test single points: ``point_free(p) -> bool``."""

    def point_free(self, p: PointLike, /) -> bool: ...


@runtime_checkable
class ClearanceChecker(Protocol):
    """A checker that measures distance to obstacles along a polyline: ``clearance(points)``
    -> per-segment distances (metres)."""

    def clearance(self, points: ArrayLike, /) -> NDArray[np.float64]: ...


@runtime_checkable
class MinClearanceChecker(ClearanceChecker, Protocol):
    """A clearance checker that also finds the smallest distance in one pass: ``min_clearance(points)``."""

    def min_clearance(self, points: ArrayLike, /) -> float: ...


@runtime_checkable
class GridBackedChecker(Protocol):
    """A checker over an occupancy grid (exact grid line of sight); pruning runs compiled on it."""

    @property
    def grid(self) -> OccupancyGrid: ...

    def prune(self, points: ArrayLike, /) -> NDArray[np.int64]: ...


@runtime_checkable
class CountingChecker(Protocol):
    """A checker that counts the segment checks it has answered (``checks``)."""

    @property
    def checks(self) -> int: ...


def checks_answered(checker: object) -> int:
    """The checks ``checker`` has answered if it is a :class:`CountingChecker`, else 0 (the same test
    as ``isinstance(checker, CountingChecker)``, a ``checks`` attribute, without typing's runtime
    protocol machinery: microseconds per call on the pipeline's hot path)."""
    n = getattr(checker, "checks", None)
    return 0 if n is None else int(n)


__all__ = [
    "ArrayLike",
    "NDArray",
    "Integer",
    "Floating",
    "Number",
    "Path2",
    "PointLike",
    "PruningMode",
    "ShortestMethod",
    "SpaceKind",
    "StageName",
    "SegmentChecker",
    "BatchSegmentChecker",
    "PointChecker",
    "ClearanceChecker",
    "MinClearanceChecker",
    "GridBackedChecker",
    "CountingChecker",
    "checks_answered",
]
