"""``simulate``: run a scenario on the compiled engine or the scipy reference path."""
from __future__ import annotations

import time

import numpy as np
import sympy as sp

from ..errors import ConfigError, DivergenceError, RunawayError, SolverError
from ..interrupt import compiled_section
from ..scenarios.loader import Scenario, Setup, compile_scenario, scenario as load_scenario
from ..system.assemble import System, setup_system
from ..system.initial import state_names
from ..system.slots import W_F, W_U, W_VM, W_XM
from . import budget
from .budget import forcing
from .ffi import outputs_once, rhs_once
from .reference import simulate_reference
from .result import Result, make_result, run_metrics
from .run import kernels, run_kernel
from .steppers import stats

_PLAIN_SIM_KEYS = {"integrator", "jac_every", "solver", "rtol", "atol", "method", "h", "step", "loop", "Ts", "t_end",
                   "dt_out", "hmax", "max_steps", "metric_window", "verdict_error_ratio",
                   "verdict_growth", "verdict_saturation"}
_COMPILE_TIME = {}


def simulate(sc, solver: str | None = None, rtol: float | None = None, atol: float | None = None,
             controller=None, *, force: bool = False, announce=None, **overrides) -> Result:
    """Simulate a scenario.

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
    if not isinstance(force, (bool, np.bool_)):
        raise ConfigError(f"force must be True or False, got {force!r}")
    if announce is not None and not callable(announce):
        raise ConfigError(f"announce must be a function of one string, got {type(announce).__name__}")
    with forcing(bool(force)):
        return _simulate(sc, solver, rtol, atol, controller, bool(force), announce, overrides)


def _simulate(sc, solver, rtol, atol, controller, force, announce, overrides) -> Result:
    sc = load_scenario(sc) if not isinstance(sc, Scenario) else sc
    ov = {}
    for k, v in overrides.items():
        if "." in k:
            ov[k] = v
        elif k in _PLAIN_SIM_KEYS:
            ov[f"simulation.{k}"] = v
        else:
            raise ConfigError(f"unknown simulate() option {k!r} (use dotted keys such as 'controller.c1')")
    for k, v in (("solver", solver), ("rtol", rtol), ("atol", atol)):
        if v is not None:
            ov[f"simulation.{k}"] = v
    if ov:
        sc = sc.with_overrides(ov, controller=controller)
    setup = compile_scenario(sc, controller=controller)
    budget.check(setup, force, announce)
    if setup.sim["solver"] == "reference":
        return simulate_reference(setup)
    return _simulate_engine(setup)


def _uses_sgn(d) -> bool:
    return any(e.has(sp.sign) for e in (sp.sympify(d.output), *map(sp.sympify, d.derivs)))


def runaway_error(setup, st, t, wall, ylast) -> RunawayError:
    """The :class:`~frictionlab.errors.RunawayError` of a run the driver stopped with
    ``stats.RUNAWAY`` (:func:`~frictionlab.sim.steppers.driver.on_course`): the time reached, the
    mean step of the last window, the state's largest component, the projected steps and their
    wall time at the run's measured pace, and how to go on."""
    state = {nm: float(v) for nm, v in zip(state_names(setup), ylast)}
    steps = int(st[stats.ST_ACCEPTED])
    proj, k, dt = float(st[stats.ST_PROJECTED]), st[stats.ST_WINDOW_STEPS], st[stats.ST_WINDOW_DT]
    h = dt / k if k > 0 else 0.0
    per = wall / max(1, steps)
    secs = proj * per
    big = max(state, key=lambda nm: abs(state[nm])) if state else "state"
    if st[stats.ST_WINDOW_EVENTS] >= 0.5 * k:
        why = f"a mode switch at nearly every step (mean step {h:.2g} s): the loop chatters"
    else:
        why = f"the mean step fell to {h:.2g} s: the solution stiffens or diverges"
    reason = (f"its steps projected to t_end = {st[stats.ST_T_END]:g} s are {proj:.3g} (≈ {budget.human_time(secs)} "
              f"at {per * 1e6:.2g} µs/step), above its allowance of {st[stats.ST_ALLOWANCE]:.3g}")
    hint = (f"{why}; largest state {big} = {state.get(big, float('nan')):.4g}; lower the gain driving it, "
            f"loosen rtol/atol, or --force (scenario {setup.name})")
    return RunawayError(t, steps, reason, hint, projected_steps=proj, projected_seconds=secs, step_size=h,
                        state=state)


def _raise_failure(setup, status, bad, t, steps, ylast):
    names = state_names(setup)
    if status in stats.SOLVER_FAILURES:
        s = setup.sim
        reason = stats.STATUS_TEXT[status]
        if status == stats.MAX_STEPS:
            hint = (f"simulation.max_steps = {s['max_steps']} reached; raise it"
                    + (" or use a larger simulation.h" if s["step"] == "fixed" else " or loosen rtol/atol"))
        elif _uses_sgn(setup.controller) and s["step"] == "adaptive":
            hint = ("the controller switches discontinuously (sgn): the error-controlled stepper cannot follow "
                    "a sliding mode; use simulation.switching = \"filippov\" (sliding modes as events) or "
                    "simulation.step = \"fixed\" (with simulation.h)")
        else:
            hint = "the solution has a discontinuity or is too stiff for the tolerance: loosen rtol/atol or use simulation.step = \"fixed\""
        err = SolverError(t, steps, reason, f"{hint} (scenario {setup.name})")
        raise err
    ch = names[bad] if 0 <= bad < len(names) else "state"
    state = {nm: float(val) for nm, val in zip(names, ylast)}
    err = DivergenceError(t, steps, ch, float(ylast[bad]) if bad >= 0 else float("nan"), state)
    extra = ""
    if setup.sim["loop"] == "sampled":
        extra = f"; sampled loop at Ts = {setup.sim['Ts']:g} s — a smaller simulation.Ts may keep it stable"
    err.args = (f"{err.args[0]} — {stats.STATUS_TEXT.get(status, 'failure')} (scenario {setup.name}){extra}",)
    raise err


def _integrator(s):
    if s["loop"] != "continuous" or s["step"] != "adaptive":
        return "rosw"
    return s["integrator"]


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
    ro = _run_engine(setup)[0]
    st = ro.stats
    metrics, status, why = run_metrics(setup, ro.t, ro.Y, ro.output("u"), ro.output("F"), tv_u=st[stats.ST_TV],
                                       extra=ro.extra)
    metrics.update(wall_time_s=ro.wall, steps=int(st[stats.ST_ACCEPTED]), rejected_steps=int(st[stats.ST_REJECTED]))
    return metrics, status, why


def _run_engine(setup: Setup):
    """Compile (first time in the process: warm up) and run the engine; a failed run raises.
    Returns ``(RunOutput, System, compile_s, gen_s)``."""
    s = setup.sim
    t0 = time.perf_counter()
    sysm = setup_system(setup)
    kernels(sysm, s["loop"])
    gen_s = time.perf_counter() - t0
    key = (s["loop"], _integrator(s))
    compile_s = 0.0
    if key not in _COMPILE_TIME:
        # first call of this loop/stepper in the process: compile (or load the numba cache) on
        # a two-point horizon so that wall_time_s below measures simulation only
        short = 2.0 * (s["Ts"] if s["loop"] == "sampled" else min(s["dt_out"], s["t_end"] / 2))
        t1 = time.perf_counter()
        try:
            with compiled_section():
                run_kernel(setup, sysm, min(short, s["t_end"]))
        finally:
            _COMPILE_TIME[key] = compile_s = time.perf_counter() - t1
    with compiled_section():  # Ctrl-C inside the compiled loop: one line, exit 130 (CLI)
        ro = run_kernel(setup, sysm, s["t_end"])
    st = ro.stats
    if ro.status == stats.RUNAWAY:
        raise runaway_error(setup, st, ro.t_fail, ro.wall, ro.Y[min(ro.n_rec, len(ro.Y) - 1)])
    if ro.status != stats.OK:
        _raise_failure(setup, ro.status, ro.bad, ro.t_fail, int(st[stats.ST_ACCEPTED]),
                       ro.Y[min(ro.n_rec, len(ro.Y) - 1)])
    return ro, sysm, compile_s, gen_s


def _simulate_engine(setup: Setup) -> Result:
    s = setup.sim
    ro, sysm, compile_s, gen_s = _run_engine(setup)
    key = (s["loop"], _integrator(s))
    st = ro.stats
    res = make_result(setup, ro.t, ro.Y, ro.output("u"), ro.output("F"), tv_u=st[stats.ST_TV], extra=ro.extra)
    res.metrics.update(wall_time_s=ro.wall, steps=int(st[stats.ST_ACCEPTED]), rejected_steps=int(st[stats.ST_REJECTED]))
    if st[stats.ST_NEWTON_RHS] > 0:
        res.info.update(newton_rhs_evals=int(st[stats.ST_NEWTON_RHS]), jacobians=int(st[stats.ST_JACOBIANS]),
                        lu_factorizations=int(st[stats.ST_LU]), newton_failures=int(st[stats.ST_NEWTON_FAILURES]))
    if s["integrator"] == "auto" and key[1] == "auto":
        res.info.update(explicit_steps=int(st[stats.ST_EXPLICIT]), explicit_rhs_evals=int(st[stats.ST_EXPLICIT_RHS]),
                        method_switches=int(st[stats.ST_SWITCHES]))
    if sysm.stick:
        res.info["stick_slip_events"] = int(st[stats.ST_EVENTS])
    elif sysm.phase_cl or sysm.phase_pl:
        res.info["reversal_events"] = int(st[stats.ST_EVENTS])
    res.info.update(solver="engine", loop=s["loop"], step=s["step"], h=ro.h, integrator=key[1],
                    rtol=s["rtol"], atol=s["atol"], compile_time_s=compile_s + gen_s)
    return res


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
