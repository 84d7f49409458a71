"""Helpers the generated modules import (compiled into every generated function)."""
from __future__ import annotations

from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import carray, njit

from ..disturbances import disturbance
from ..trajectories import desired

__all__ = ["sgn", "desired", "disturbance", "carray"]


@njit(cache=True, inline="always")
def sgn(a):
    """sgn(a) with sgn(0) = 0 (sympy's ``sign``)."""
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return 0.0
