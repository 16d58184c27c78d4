"""
_lazy.py
--------

Lazy exports (PEP 562) for the package and its subpackages: a name is
imported from its module on first access, so that importing a package does
not load the heavy libraries (ompl, python-fcl, trimesh) behind some of its
names. One definition, used by every ``__init__.py`` that needs it.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, MutableMapping
from typing import Any


def lazy_exports(
    package: str, names: Mapping[str, str], namespace: MutableMapping[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """
    ``__getattr__`` and ``__dir__`` for a package whose ``names`` map an
    exported name to the module (relative to ``package``, e.g. ``".fcl"``)
    that defines it. A loaded value is cached in ``namespace`` (the package's
    ``globals()``), so each name is imported once.
    """

    def __getattr__(name: str) -> Any:
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module, package), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__


__all__ = ["lazy_exports"]
