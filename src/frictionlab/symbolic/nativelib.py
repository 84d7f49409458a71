"""Loading the kernels the system's C compiler built (:mod:`frictionlab.symbolic.native`), without sympy.

A run whose loop was generated before needs only this side: the library ``flnat_<hash>.so`` in
the cache folder, opened with ctypes, the pointers to the trajectory and disturbance helpers it
calls set, and its kernels' addresses read by name.  A library still being compiled (the build
started it beside the rest of the generation) is waited for here.
"""
from __future__ import annotations

import atexit
import ctypes
import os
import shutil
import subprocess
import threading
from pathlib import Path

from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import carray, cfunc, types

from ..disturbances import disturbance
from ..trajectories import desired
from .cache import cache_dir

__all__ = ["enabled", "load", "NativeLibrary"]


def enabled() -> bool:
    """Native kernels unless ``FRICTIONLAB_KERNELS=numba``."""
    return os.environ.get("FRICTIONLAB_KERNELS", "auto").strip().lower() != "numba"


# ---- the helpers the library calls through its pointers (compiled once per machine by numba)
_P = types.CPointer(types.float64)


def _desired_c(kind, tp, n, t, r):
    """r[0:3] = (x_d m, ẋ_d m/s, ẍ_d m/s²) of :func:`~frictionlab.trajectories.desired` at t (s)."""
    out = carray(r, (3,))
    out[0], out[1], out[2] = desired(kind, carray(tp, (n,)), t)


def _disturbance_c(kind, dp, n, t):
    """d(t) in N of :func:`~frictionlab.disturbances.disturbance`."""
    return disturbance(kind, carray(dp, (n,)), t)


_HELPERS: dict = {}
LOCK = threading.Lock()
_LIBS: dict = {}


def helper_addresses() -> tuple:
    """Addresses of the numba C-callables a library calls: the desired trajectory and the
    disturbance (compiled once per machine, then loaded from numba's cache)."""
    if not _HELPERS:
        _HELPERS["desired"] = cfunc(types.void(types.int64, _P, types.int64, types.float64, _P),
                                    cache=True)(_desired_c).address
        _HELPERS["disturbance"] = cfunc(types.float64(types.int64, _P, types.int64, types.float64),
                                        cache=True)(_disturbance_c).address
    return _HELPERS["desired"], _HELPERS["disturbance"]


class NativeLibrary:
    """A loaded ``flnat_*.so``: :meth:`address` of a kernel by name."""

    def __init__(self, name: str, path: Path):
        self.name = name
        self._lib = ctypes.CDLL(str(path))
        d, s = helper_addresses()
        ctypes.c_void_p.in_dll(self._lib, "fl_desired_fp").value = d
        ctypes.c_void_p.in_dll(self._lib, "fl_disturbance_fp").value = s

    def address(self, kernel: str) -> int:
        return ctypes.cast(getattr(self._lib, kernel), ctypes.c_void_p).value


def lib_path(name: str) -> Path:
    return cache_dir() / f"{name}.so"


def load(name: str | None) -> NativeLibrary | None:
    """The library ``name`` (waiting for its compiler if it is being built), or None (no name,
    gone, rejected by the compiler, or cannot be loaded)."""
    if not name:
        return None
    with LOCK:
        if name in PENDING:
            _finish(name)
        lib = _LIBS.get(name)
        if lib is None:
            path = lib_path(name)
            if not path.is_file():
                return None
            try:
                lib = _LIBS[name] = NativeLibrary(name, path)
            except OSError:
                return None
        return lib


#: libraries being compiled: name → (compiler process, its temporary folder, the output there)
PENDING: dict = {}


def _finish(name: str) -> None:
    """Wait for the compiler of ``name``; move its library into the cache if it succeeded."""
    proc, tmp, so = PENDING.pop(name)
    try:
        ok = proc.wait(timeout=600) == 0
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        ok = False
    try:
        if ok and so.is_file():
            os.replace(so, lib_path(name))
    except OSError:
        pass
    shutil.rmtree(tmp, ignore_errors=True)


@atexit.register
def _finish_all() -> None:
    """At exit, the libraries still being compiled are waited for and kept (the next run loads them)."""
    with LOCK:
        for name in list(PENDING):
            _finish(name)
