"""Names of a package imported on first use (PEP 562 module ``__getattr__``).

A package that a light path imports (a Dask worker unpickling its task, a warm run reading its
stored loop) exports its heavy names this way, so that importing the package imports none of them.
"""
from __future__ import annotations

import importlib
import sys


def lazy_names(package: str, names: dict, submodules=()):
    """The ``__getattr__`` of ``package``: ``names`` maps a public name to the submodule that
    defines it (bound in the package once imported); a name in ``submodules`` is that submodule."""

    def __getattr__(name):
        if name in submodules:
            return importlib.import_module(f"{package}.{name}")
        mod = names.get(name)
        if mod is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{mod}"), name)
        setattr(sys.modules[package], name, value)
        return value

    return __getattr__
