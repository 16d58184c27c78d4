"""
params.py
---------

The planners' parameter registry, in the shape of OMPL's
``Planner::declareParam`` / ``ParamSet`` (unusable from Python in 2.0.1:
``planner.params()`` raises ``TypeError``): each parameter is a snake_case
name, a ``setX`` / ``getX`` pair, an OMPL range string and a value kind that
says how string values are parsed.

Unlike OMPL, values are validated: the parsers raise
:class:`~ompl_improved_astar.errors.InputError` naming the parameter.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..._checks import finite
from ...errors import InputError

__all__ = [
    "Param",
    "ParamRegistry",
    "parse_bool",
    "parse_int",
    "parse_float",
    "parse_str",
    "format_value",
    "KINDS",
]


def parse_bool(name: str, value: Any) -> bool:
    """A bool from a bool, 0/1, or "0"/"1"/"true"/"false" (any case)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in ("0", "1", "true", "false"):
        return value.strip().lower() in ("1", "true")
    raise InputError(f"`{name}` must be a boolean (0/1, true/false), got {value!r}")


def parse_int(name: str, value: Any) -> int:
    """An int from an int, an integral float, or a decimal string."""
    if isinstance(value, (bool, np.bool_)):
        raise InputError(f"`{name}` must be an integer, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, str):
        try:
            return int(value.strip())
        except ValueError:
            pass
    raise InputError(f"`{name}` must be an integer, got {value!r}")


def parse_float(name: str, value: Any) -> float:
    """A finite float from a number or a numeric string."""
    return finite(value.strip() if isinstance(value, str) else value, name)


def parse_str(name: str, value: Any) -> str:
    """A stripped, lower-case string."""
    if not isinstance(value, str):
        raise InputError(f"`{name}` must be a string, got {value!r}")
    return value.strip().lower()


def format_value(value: Any) -> str:
    """A value as OMPL prints it: bools "0"/"1", floats by ``repr``."""
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, np.integer):
        return str(int(value))
    return str(value)


#: value kind -> (string parser, ompl.tools.Benchmark column type)
KINDS: dict[str, tuple[Callable[[str, Any], Any], str]] = {
    "bool": (parse_bool, "BOOLEAN"),
    "int": (parse_int, "INTEGER"),
    "float": (parse_float, "REAL"),
    "str": (parse_str, "TEXT"),
}


@dataclass(frozen=True)
class Param:
    """One declared parameter."""

    name: str
    setter: Callable[[Any], None]
    getter: Callable[[], Any]
    range: str
    kind: str  # a key of KINDS


class ParamRegistry:
    """
    The declared parameters of one planner, in declaration order.

    Parameters
    ----------
    owner : str
      The planner's name, for messages.
    """

    def __init__(self, owner: str):
        self.owner = owner
        self._params: dict[str, Param] = {}

    def declare(
        self,
        name: str,
        setter: Callable[[Any], None],
        getter: Callable[[], Any],
        range_suggestion: str,
        kind: str,
    ) -> None:
        """
        Register a parameter like OMPL's ``Planner::declareParam``.

        Parameters
        ----------
        name : str
          snake_case name (``"bisection_factor"``).
        setter, getter : callable
          The ``setX`` / ``getX`` pair.
        range_suggestion : str
          OMPL range string: ``"0,1"`` for bools, ``"first:step:last"`` for numbers,
          ``"a,b,c"`` for choices.
        kind : {"bool", "int", "float", "str"}
          How string values are parsed in :meth:`set`.
        """
        if kind not in KINDS:
            raise InputError(f"`kind` must be one of {', '.join(KINDS)}, got {kind!r}")
        self._params[name] = Param(name, setter, getter, range_suggestion, kind)

    def __contains__(self, name: object) -> bool:
        return name in self._params

    def names(self) -> list[str]:
        return list(self._params)

    def values(self) -> dict[str, str]:
        """``{name: value string}`` (bools as "0"/"1", like OMPL)."""
        return {n: format_value(p.getter()) for n, p in self._params.items()}

    def ranges(self) -> dict[str, str]:
        """``{name: OMPL range suggestion}``."""
        return {n: p.range for n, p in self._params.items()}

    def types(self) -> dict[str, str]:
        """``{name: "BOOLEAN" | "INTEGER" | "REAL" | "TEXT"}`` (Benchmark column types)."""
        return {n: KINDS[p.kind][1] for n, p in self._params.items()}

    def set(self, mapping: Mapping[str, Any]) -> None:
        """
        Set several parameters from ``{name: value}`` (values may be strings), in order.

        Raises
        ------
        InputError
          Unknown name, or a value its setter rejects (nothing after it is set).
        """
        for name, value in dict(mapping).items():
            p = self._params.get(name)
            if p is None:
                raise InputError(
                    f"unknown parameter {name!r} for {self.owner}; known: {', '.join(self._params)}"
                )
            p.setter(KINDS[p.kind][0](name, value))
