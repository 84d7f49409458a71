"""scipy's ``solve_ivp``, imported on its first call.

The reference paths (the scipy solver of ``simulation.solver = "reference"``, the prescribed-motion
integrations of the models' checks) call it; a run on the compiled engine never does, and
importing ``scipy.integrate`` (with ``scipy.special``, ``scipy.optimize`` and ``scipy.sparse``)
costs a large part of a run's start-up (docs/engine.md, "Start-up"), so it is not imported before
it is needed.
"""
from __future__ import annotations


def solve_ivp(fun, t_span, y0, **options):
    """:func:`scipy.integrate.solve_ivp` (same arguments, same result)."""
    from scipy.integrate import solve_ivp as _solve_ivp

    return _solve_ivp(fun, t_span, y0, **options)
