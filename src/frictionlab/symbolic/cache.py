"""The on-disk cache of generated code, read without sympy: its folder and the generated modules.

A run whose loop was generated before (:mod:`frictionlab.system.stored`) only needs these:
the folder (``$FRICTIONLAB_CACHE``, default ``~/.cache/frictionlab``) and the import of a
generated numba module by name.  The generators (:mod:`frictionlab.symbolic.codegen`,
:mod:`frictionlab.symbolic.native`) write into the same folder.
"""
from __future__ import annotations

import importlib
import os
import sys
import threading
from pathlib import Path

#: bump when the generated text changes meaning (invalidates the cache by name)
GENERATOR_VERSION = "1"

LOCK = threading.Lock()
#: generated modules imported in this process, by name
MODULES: dict = {}


def cache_dir() -> Path:
    """Directory of generated modules (``$FRICTIONLAB_CACHE`` or ``~/.cache/frictionlab``)/gen."""
    root = os.environ.get("FRICTIONLAB_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "frictionlab")
    d = Path(root) / f"gen-py{sys.version_info[0]}{sys.version_info[1]}"
    d.mkdir(parents=True, exist_ok=True)
    return d


def import_generated(d: Path, name: str):
    """Import the generated module ``name`` from folder ``d`` (the caller holds :data:`LOCK`)."""
    if str(d) not in sys.path:
        sys.path.append(str(d))
    importlib.invalidate_caches()
    mod = importlib.import_module(name)
    MODULES[name] = mod
    return mod


def module_available(name: str) -> bool:
    """Whether the generated module ``name`` is imported in this process or still in the cache
    folder."""
    return name in MODULES or (cache_dir() / f"{name}.py").is_file()


def load_module(name: str):
    """The generated module ``name`` (``flgen_<hash>``) from the on-disk cache, or None when its
    file is gone (then the caller generates it again)."""
    with LOCK:
        mod = MODULES.get(name)
        if mod is not None:
            return mod
        d = cache_dir()
        if not (d / f"{name}.py").is_file():
            return None
        return import_generated(d, name)
