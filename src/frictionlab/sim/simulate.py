"""``simulate``: run a scenario on the compiled engine or the scipy reference path."""
from __future__ import annotations

import time

import numpy as np

from ..errors import ConfigError
from ..scenarios.loader import Scenario, Setup, compile_scenario, scenario as load_scenario
from ..system.assemble import setup_system
from ..system.compiled import System
from ..system.slots import W_F, W_U, W_VM, W_XM
from . import budget, warm
from .warm import dotted_overrides
from .budget import forcing
from .engine import run_engine, simulate_engine
from .ffi import outputs_once, rhs_once
from .reference import simulate_reference
from .result import Result, run_metrics
from .run import kernels
from .steppers import stats


def simulate(sc, solver: str | None = None, rtol: float | None = None, atol: float | None = None,
             controller=None, *, force: bool = False, announce=None, **overrides) -> Result:
    """:func:`frictionlab.simulate` on the full path: the scenario validated (its definitions
    built), its loop generated or loaded, run on the engine or the reference path; the same
    parameters, result and errors (documented there)."""
    if not isinstance(force, (bool, np.bool_)):
        raise ConfigError(f"force must be True or False, got {force!r}")
    if announce is not None and not callable(announce):
        raise ConfigError(f"announce must be a function of one string, got {type(announce).__name__}")
    with forcing(bool(force)):
        return _simulate(sc, solver, rtol, atol, controller, bool(force), announce, overrides)


def _simulate(sc, solver, rtol, atol, controller, force, announce, overrides) -> Result:
    sc = load_scenario(sc) if not isinstance(sc, Scenario) else sc
    ov = dotted_overrides(overrides, solver, rtol, atol)
    if ov:
        sc = sc.with_overrides(ov, controller=controller)
    setup = compile_scenario(sc, controller=controller)
    budget.check(setup, force, announce)
    if setup.sim["solver"] == "reference":
        return simulate_reference(setup)
    sysm, gen_s = _system(setup)
    res = simulate_engine(setup, sysm, gen_s)
    if controller is None:
        warm.remember(sc, setup, sysm, setup.controller_obj.stored_channels())   # the next run needs no sympy
    return res


def _system(setup: Setup) -> tuple[System, float]:
    """The generated loop of ``setup`` with its kernels at hand, and the seconds it took (s)."""
    t0 = time.perf_counter()
    sysm = setup_system(setup)
    kernels(sysm, setup.sim["loop"])
    return sysm, time.perf_counter() - t0


def simulate_metrics(sc: Scenario) -> tuple[dict, str, str]:
    """``(metrics, status, status_message)`` of ``simulate(sc)`` without building its Result (no
    channels): what a sweep keeps of a run, the same numbers bit for bit
    (:func:`~frictionlab.sim.result.run_metrics`).  Raises as :func:`simulate` does; the budget
    check follows the caller's :func:`~frictionlab.sim.budget.forcing`."""
    return setup_metrics(compile_scenario(sc))


def setup_metrics(setup: Setup) -> tuple[dict, str, str]:
    """:func:`simulate_metrics` of a validated scenario (a ``Setup``, e.g. one a sweep made from
    its base by :mod:`frictionlab.sweep.values`)."""
    budget.check(setup, False, None)
    if setup.sim["solver"] == "reference":
        res = simulate_reference(setup)
        return res.metrics, res.status, res.info.get("status_message", "")
    ro = run_engine(setup, _system(setup)[0])[0]
    st = ro.stats
    metrics, status, why = run_metrics(setup, ro.t, ro.Y, ro.output("u"), ro.output("F"), tv_u=st[stats.ST_TV],
                                       extra=ro.extra)
    metrics.update(wall_time_s=ro.wall, steps=int(st[stats.ST_ACCEPTED]), rejected_steps=int(st[stats.ST_REJECTED]))
    return metrics, status, why


def evaluate_controller(setup: Setup, x: float, v: float, states=None, t: float = 0.0, F_true: float = 0.0,
                        u: float | None = None):
    """The compiled control law and state derivatives of ``setup``'s controller at one point.

    Parameters
    ----------
    setup : Setup
        From :func:`~frictionlab.scenarios.loader.compile_scenario` (its trajectory gives
        x_d, ẋ_d, ẍ_d at ``t``; a ``ramp`` trajectory sets them freely at t = 0).
    x, v : float
        Measured position (m) and velocity (m/s).
    states : dict or array, optional
        Controller states by name (missing ones: their initial values) or in state order.
    F_true : float
        The oracle friction force (N), for laws that read it.
    u : float, optional
        The control the derivatives see (default: the law's own u).

    Returns
    -------
    u : float
    derivatives : dict
        State name → time derivative.
    """
    ct = setup.controller
    sysm = setup_system(setup)
    p = sysm.params(setup.friction, ct, setup.m, setup.traj_kind, setup.traj_params, *setup.dist)
    c = ct.x0.copy()
    if isinstance(states, dict):
        unknown = set(states) - set(ct.state_names)
        if unknown:
            raise ConfigError(f"unknown controller state {sorted(unknown)[0]!r}; states: {', '.join(ct.state_names)}")
        for i, name in enumerate(ct.state_names):
            if name in states:
                c[i] = float(states[name])
    elif states is not None:
        c = np.asarray(states, dtype=np.float64).copy()
    w = np.zeros(sysm.nw)
    w[W_XM], w[W_VM], w[W_F] = x, v, F_true
    outputs_once(sysm.address("ctrl_pre"), t, c, p, w)     # the per-sample values into w[NW:]
    uu = float(outputs_once(sysm.address("ctrl_law"), t, c, p, w)[0])
    w[W_U] = uu if u is None else float(u)
    dc = _derivs(sysm.address("ctrl_deriv"), t, c, p, w)
    return uu, dict(zip(ct.state_names, map(float, dc)))


def _derivs(addr, t, y, p, w):
    return rhs_once(addr, t, y, p, w) if y.size else np.zeros(0)
