"""``frictionlab.simulate``: a scenario run before is read back and run without sympy; any other
takes the full path of :mod:`frictionlab.sim.simulate`."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import warm
from .budget import forcing
from .result import Result
from .warm import dotted_overrides


def simulate(sc, solver: str | None = None, rtol: float | None = None, atol: float | None = None,
             controller=None, *, force: bool = False, announce=None, **overrides) -> Result:
    """Simulate a scenario.

    A scenario given by name or path that was validated and run before is read back from the
    cache and run without sympy (:mod:`frictionlab.sim.warm`, the same numbers bit for bit);
    otherwise, or with a ``controller`` object, the full path
    (:func:`frictionlab.sim.simulate.simulate`).

    Parameters
    ----------
    sc : Scenario or str
        A scenario object, a built-in name (``"paper/lugre-1"``) or a TOML path.
    solver : {"engine", "reference"}, optional
        ``engine`` (compiled stepping: Radau IIA(5) with error control by default, ROS34PW2 for
        fixed steps) or ``reference`` (scipy ``solve_ivp``, Radau by default — ``method="LSODA"``
        selectable — through the same generated right-hand side).
    rtol, atol : float, optional
        Tolerances of the error test |err_i| <= atol + rtol |y_i| on every state (both paths).
    controller : Controller class or instance, optional
        Use this controller instead of ``[controller] type`` (the section's other keys are its
        parameters).
    force : bool
        Run even when the up-front estimate (:mod:`frictionlab.sim.budget`: steps × states,
        output-grid memory, RBF network size) is above its limit.
    announce : callable, optional
        ``announce(text)`` receives the estimate of a long run before it starts.
    **overrides
        Dotted-key overrides (``**{"controller.c1": 80}``); simulation options may be given
        plainly (``h=1e-5``, ``loop="sampled"``, ``method="LSODA"``).

    Returns
    -------
    Result
        Named channels, metrics and run information.

    Raises
    ------
    ConfigError
        Unknown key or bad value; or a run the estimate refuses (more steps than
        ``simulation.max_steps``; hours of stepping or GBs of output without ``force``).
    DivergenceError
        Non-finite or exploding state, with the time, step and channel.
    SolverError
        Step-size underflow or an exhausted step budget (the method failed, not the solution).
    """
    if controller is None and isinstance(sc, (str, Path)) and isinstance(force, (bool, np.bool_)) \
            and (announce is None or callable(announce)):
        with forcing(bool(force)):
            res = warm.simulate(sc, dotted_overrides(overrides, solver, rtol, atol), bool(force), announce)
        if res is not None:
            return res
    from .simulate import simulate as full_path

    return full_path(sc, solver, rtol, atol, controller, force=force, announce=announce, **overrides)
