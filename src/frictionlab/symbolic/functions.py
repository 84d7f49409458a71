"""Mathematical functions for definitions (sympy; compiled and exported to C alike).

``sgn(0) = 0`` (sympy's ``sign``), as the chapter's (2.2) leaves sgn(0) open and numpy uses 0.
"""
from __future__ import annotations

import sympy as sp

sgn = sp.sign
tanh = sp.tanh
exp = sp.exp
sqrt = sp.sqrt
log = sp.log
sin = sp.sin
cos = sp.cos
absolute = sp.Abs
Piecewise = sp.Piecewise
pi = sp.pi


def where(cond, a, b):
    """a if cond else b."""
    return sp.Piecewise((a, cond), (b, True))


class Max(sp.Max):
    """max(a, b, …) as sympy's ``Max``, without its search for arguments that dominate others.

    sympy compares every pair of symbolic arguments (``a >= b`` under the assumptions, then
    ``factor_terms(a - b)``) each time an expression holding a Max is rebuilt — by a
    substitution, a derivative, the phase form, common sub-expressions; for a law's arguments
    it almost never decides anything, and for the GMS model's clipped elements it was most of
    the time of generating a loop (docs/engine.md, "Start-up").  Numbers and identical
    arguments are still merged; the value is the same either way."""

    @classmethod
    def _is_connected(cls, x, y):
        if x == y:
            return True
        return super()._is_connected(x, y) if (x.is_number and y.is_number) else False


class Min(sp.Min):
    """min(a, b, …) as sympy's ``Min``, without its pairwise search (see :class:`Max`)."""

    @classmethod
    def _is_connected(cls, x, y):
        if x == y:
            return True
        return super()._is_connected(x, y) if (x.is_number and y.is_number) else False


def clip(a, lo, hi):
    """min(max(a, lo), hi)."""
    return Min(Max(a, lo), hi)


__all__ = ["sgn", "tanh", "exp", "sqrt", "log", "sin", "cos", "absolute", "Piecewise", "pi", "where", "clip",
           "Max", "Min"]
