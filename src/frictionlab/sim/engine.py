"""Running a validated scenario on its generated loop: the run, its failures, its Result.

The part of :func:`frictionlab.sim.simulate.simulate` after the loop is at hand: given a
validated scenario (a ``Setup``, or its stored record, :mod:`frictionlab.sim.warm`) and its
:class:`~frictionlab.system.compiled.System`, :func:`simulate_engine` runs it and builds the
Result; a run that fails raises the typed error naming the time, the state and what to change.
Nothing here imports sympy.
"""
from __future__ import annotations

import time

from ..errors import DivergenceError, RunawayError, SolverError
from ..interrupt import compiled_section
from ..system.compiled import System
from ..system.initial import state_names
from . import budget
from .result import Result, make_result
from .run import RunOutput, run_kernel
from .steppers import stats

#: compile (or cache-load) time of each (loop, stepper) pair's first run in this process, s
_COMPILE_TIME: dict = {}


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


def raise_failure(setup, status, bad, t, steps, ylast):
    names = state_names(setup)
    if status in stats.SOLVER_FAILURES:
        s = setup.sim
        reason = stats.STATUS_TEXT[status]
        if status == stats.MAX_STEPS:
            hint = (f"simulation.max_steps = {s['max_steps']} reached; raise it"
                    + (" or use a larger simulation.h" if s["step"] == "fixed" else " or loosen rtol/atol"))
        elif setup.controller.uses_sgn and s["step"] == "adaptive":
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


def integrator(s) -> str:
    """The stepper a run of settings ``s`` uses: ``simulation.integrator`` in the adaptive continuous
    loop, ROS34PW2 (``rosw``) otherwise."""
    if s["loop"] != "continuous" or s["step"] != "adaptive":
        return "rosw"
    return s["integrator"]


def run_engine(setup, sysm: System) -> tuple[RunOutput, float]:
    """Run ``setup`` on its loop ``sysm`` (the first run of a stepper in the process is preceded by
    a two-point run that compiles or loads it); a failed run raises.  Returns ``(RunOutput,
    compile_s)``."""
    s = setup.sim
    key = (s["loop"], integrator(s))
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
        raise_failure(setup, ro.status, ro.bad, ro.t_fail, int(st[stats.ST_ACCEPTED]),
                       ro.Y[min(ro.n_rec, len(ro.Y) - 1)])
    return ro, compile_s


def simulate_engine(setup, sysm: System, gen_s: float = 0.0) -> Result:
    """The :class:`~frictionlab.sim.result.Result` of ``setup`` run on its loop ``sysm``
    (``gen_s``: the seconds spent getting ``sysm``, reported with the compile time)."""
    s = setup.sim
    ro, compile_s = run_engine(setup, sysm)
    key = (s["loop"], integrator(s))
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
