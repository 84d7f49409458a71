"""The resource estimate made before a simulation starts: steps × states, output-grid memory,
the size of the generated loop — and a refusal (or an announcement) when it is too much.

Nothing here runs a simulation: the numbers come from the validated settings alone.

* **Steps.** Fixed steps: ``t_end / h``; the sampled loop: ``t_end / Ts`` samples, each
  ``⌈Ts / h⌉`` plant steps (fixed) or at least one (adaptive); the adaptive continuous loop:
  a lower bound: ``t_end / hmax`` (``hmax`` set, or the output grid for ROS34PW2) and
  :data:`STEPS_PER_PERIOD` steps per period of a periodic desired trajectory.  More steps
  than ``simulation.max_steps`` can never finish and are refused outright.
* **Time.** ``steps × (SECONDS_PER_STEP + SECONDS_PER_STEP_STATE × states)`` — measured on
  the fixed-step ROS34PW2 loop (pd: 2.1 µs/step, lugre-1: 4.5 µs, nn-lip with 104 states: 11–14 µs).
* **Memory.** The output grid: ``points × (2 × states + 16) × 8`` bytes (the engine's arrays,
  the result's channels and the derived ones).
* **Structure.** An RBF network (``controller.grid``/``centers_x``×``centers_v``, ``friction``
  ``n1 × n2``) gives one state or weight per centre; generating and compiling the loop costs
  about :data:`SECONDS_PER_CENTRE` per centre the first time.  Any definition (a user's plugin
  with hundreds of coupled states): :func:`build_estimate` from the Jacobian's pattern, checked
  before a loop is generated (:func:`check_build`).

Above :data:`REFUSE_SECONDS` or :data:`REFUSE_BYTES` the run is refused with the estimate and
the key to change, unless forced (``force=True``, ``--force``); above :data:`ANNOUNCE_SECONDS`
the estimate is announced before the work starts.
"""
from __future__ import annotations

import contextlib
import contextvars
import inspect
import math
import os
from dataclasses import dataclass

from ..errors import ConfigError, SolverError
from ..trajectories import KINDS

SECONDS_PER_STEP = 2.0e-6
SECONDS_PER_STEP_STATE = 0.15e-6
SECONDS_PER_CENTRE = 0.12
#: generating and compiling a loop (symbolic Jacobian, common sub-expressions, printing, numba) per
#: structural non-zero of its Jacobian (docs/engine.md, "Runaway work": densely coupled plugin
#: controllers of 100–800 states, CPU)
SECONDS_PER_JACOBIAN_ENTRY = 2.3e-4
#: lower bound of adaptive steps per period of a periodic desired trajectory
STEPS_PER_PERIOD = 8.0
#: typical adaptive (Radau, rtol 1e-5 … 1e-8) steps per period: 300–500 on the built-in 1 Hz
#: scenarios over 10 s (transient included), about 250 on lugre-1 over 2e5 s
TYPICAL_STEPS_PER_PERIOD = 200.0
#: refuse (unless forced) above these
REFUSE_SECONDS = 1800.0
REFUSE_BYTES = 4.0e9
#: announce the estimate above this
ANNOUNCE_SECONDS = 60.0

_FORCE = contextvars.ContextVar("frictionlab_force", default=False)


@contextlib.contextmanager
def forcing(force: bool = True):
    """Within this block the budget checks only announce (``--force``)."""
    token = _FORCE.set(bool(force) or _FORCE.get())
    try:
        yield
    finally:
        _FORCE.reset(token)


def forced() -> bool:
    return _FORCE.get()


def human_time(s: float) -> str:
    if not math.isfinite(s):
        return "forever"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 3 * 86400:
        return f"{s / 3600:.1f} h"
    if s < 3 * 365 * 86400:
        return f"{s / 86400:.0f} days"
    return f"{s / (365 * 86400):.2g} years"


def human_bytes(b: float) -> str:
    for unit, f in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= f:
            return f"{b / f:.3g} {unit}"
    return f"{b:.0f} B"


@dataclass(frozen=True)
class Estimate:
    """Up-front cost of one simulation.

    Attributes
    ----------
    steps : float
        Integration steps: the count for fixed steps; for adaptive ones a typical count
        (:data:`TYPICAL_STEPS_PER_PERIOD` per period of a periodic trajectory).
    exact : bool
        Whether ``steps`` is the count (fixed steps) or an estimate.
    steps_min : float
        A lower bound of the steps (= ``steps`` when exact).
    states : int
    points : int
        Output-grid points.
    seconds : float
        Estimated wall time of the stepping (s).
    memory_bytes : float
        Output-grid memory.
    step_key : str
        The setting that fixes the step count (``simulation.h`` …).
    """

    steps: float
    exact: bool
    steps_min: float
    states: int
    points: int
    seconds: float
    memory_bytes: float
    step_key: str
    why_min: str = ""
    fix_min: str = ""

    def describe(self) -> str:
        q = "" if self.exact else "about "
        return (f"{q}{self.steps:.3g} steps × {self.states} states ≈ {human_time(self.seconds)}, "
                f"output grid {self.points:.3g} points ≈ {human_bytes(self.memory_bytes)}")


def estimate(setup) -> Estimate:
    """The :class:`Estimate` of a compiled scenario (:class:`~frictionlab.scenarios.loader.Setup`)."""
    s = setup.sim
    n = 2 + len(setup.friction.states) + len(setup.controller.states)
    t_end, dt_out = s["t_end"], s["dt_out"]
    points = t_end / dt_out + 1
    adaptive = s["step"] == "adaptive"
    if s["loop"] == "sampled":
        samples = t_end / s["Ts"]
        per = 1.0 if adaptive else max(1.0, math.ceil(s["Ts"] / s["h"] - 1e-9))
        steps, exact, key = samples * per, not adaptive, ("simulation.Ts" if per == 1 else "simulation.h")
        steps_min = steps
        why = (f"simulation.Ts = {s['Ts']:g} s over simulation.t_end = {t_end:g} s is {samples:.3g} samples"
               + (f" of {per:.0f} steps at simulation.h = {s['h']:g} s" if per > 1 else ", at least one step each") + ",")
        fix = f"use a larger {key} or a shorter t_end"
        points = samples / max(1.0, round(dt_out / s["Ts"])) + 1
    elif not adaptive:
        steps, exact, key = t_end / min(s["h"], dt_out), True, "simulation.h"
        why = f"simulation.h = {s['h']:g} s over simulation.t_end = {t_end:g} s needs"
        fix = "use a larger simulation.h or a shorter t_end"
    else:
        hmax = s["hmax"] or (dt_out if s["integrator"] == "rosw" or s["solver"] == "reference" else t_end)
        steps, exact, key = max(1.0, t_end / hmax), False, ("simulation.hmax" if s["hmax"] else "simulation.t_end")
        # an error-controlled stepper needs several steps per period of the desired trajectory
        f = _trajectory_frequency(setup)
        steps_min = max(steps, STEPS_PER_PERIOD * f * t_end)
        why = f"simulation.t_end = {t_end:g} s at simulation.hmax = {hmax:g} s needs"
        if f > 0 and STEPS_PER_PERIOD * f * t_end > steps:
            key = "simulation.t_end"
            why = (f"simulation.t_end = {t_end:g} s needs at least {STEPS_PER_PERIOD:g} adaptive steps per period of "
                   f"the {f:g} Hz trajectory, i.e.")
        fix = "use a shorter t_end (or raise max_steps)"
        steps = max(steps_min, TYPICAL_STEPS_PER_PERIOD * f * t_end)
    if exact:
        steps_min = steps
    per_step = seconds_per_step(setup)
    return Estimate(float(steps), exact, float(steps_min), n, int(points), float(steps * per_step),
                    float(points * (2 * n + 16) * 8), key, why, fix)


def seconds_per_step(setup) -> float:
    """Estimated wall time (s) of one integration step of ``setup``'s loop."""
    s = setup.sim
    n = 2 + len(setup.friction.states) + len(setup.controller.states)
    per_step = SECONDS_PER_STEP + SECONDS_PER_STEP_STATE * n
    if s["step"] == "adaptive" and s["loop"] == "continuous" and s["integrator"] == "radau":
        per_step *= 2.0  # a Radau step (3 stages, Newton) costs about two ROS34PW2 steps
    if s["solver"] == "reference":
        per_step *= 20.0  # solve_ivp: Python per step
    return per_step


def step_allowance(setup, force: bool | None = None) -> float:
    """The most steps a run of ``setup`` may be projected to need while it runs: ``simulation.max_steps``
    (more can never finish) or the steps of :data:`REFUSE_SECONDS` at :func:`seconds_per_step`,
    whichever is smaller; 0 (no limit) when forced.

    The compiled driver projects the steps to the horizon from its last windows of steps
    (:func:`frictionlab.sim.steppers.driver.on_course`) and stops a run projected beyond this
    allowance — the run the up-front :func:`estimate` could not foresee (an adaptation gain that
    drives the loop into a mode switch at every step)."""
    force = forced() if force is None else (force or forced())
    if force:
        return 0.0
    return float(min(float(setup.sim["max_steps"]), REFUSE_SECONDS / seconds_per_step(setup)))


def _trajectory_frequency(setup) -> float:
    """Highest frequency (Hz) of a periodic desired trajectory (0 for constant and ramp)."""

    tp = setup.traj_params
    if setup.traj_kind == KINDS["sine"]:
        return abs(float(tp[2])) if tp[1] != 0 else 0.0
    if setup.traj_kind == KINDS["multisine"]:
        return max(abs(float(tp[2])) if tp[1] != 0 else 0.0, abs(float(tp[5])) if tp[4] != 0 else 0.0)
    return 0.0


def check(setup, force: bool | None = None, announce=None) -> Estimate:
    """Refuse (ConfigError) or announce the run of ``setup`` from its :func:`estimate`.

    Refused always, as the :class:`~frictionlab.errors.SolverError` it would end in: more steps than
    ``simulation.max_steps`` (it could never finish).  Refused
    unless forced: more than :data:`REFUSE_SECONDS` or :data:`REFUSE_BYTES`.  ``announce(text)``
    is called when the estimate exceeds :data:`ANNOUNCE_SECONDS` (or when forced past a limit).
    """
    force = forced() if force is None else (force or forced())
    est = estimate(setup)
    s = setup.sim
    if est.steps_min > s["max_steps"]:  # can never finish: refused even when forced
        msg = (f"step budget too small: {est.why_min} {est.steps_min:.3g} steps, more than simulation.max_steps = "
               f"{s['max_steps']:.3g}: {est.fix_min} (scenario {setup.name})")
        err = SolverError(0.0, 0, "step budget exhausted", est.fix_min)
        err.args = (msg,)  # known before the start: the same failure as running out of steps, said up front
        raise err
    over = []
    if est.seconds > REFUSE_SECONDS:
        keys = " or ".join(dict.fromkeys((est.step_key, "simulation.t_end")))
        over.append(f"would take {human_time(est.seconds)} (limit {human_time(REFUSE_SECONDS)}; change {keys})")
    if est.memory_bytes > REFUSE_BYTES:
        over.append(f"its output grid needs {human_bytes(est.memory_bytes)} (limit {human_bytes(REFUSE_BYTES)}; "
                    f"use a larger simulation.dt_out)")
    if over and not force:
        raise ConfigError(f"scenario {setup.name}: {est.describe()} — {'; '.join(over)}; --force (force=True) "
                          f"runs it anyway")
    if announce is not None and (over or est.seconds > ANNOUNCE_SECONDS):
        announce(f"scenario {setup.name}: {est.describe()}" + (" (forced)" if over else ""))
    return est


# ------------------------------------------------------------------------------ structure
def _n(values, default):
    try:
        return max(1, len(values)) if isinstance(values, (list, tuple)) else default
    except TypeError:  # pragma: no cover
        return default


def rbf_centres(data: dict) -> list[tuple[str, int]]:
    """``(key, number of centres)`` of every RBF network a scenario's data asks for.

    Read from the raw values before any definition is built (building a network of 10⁶ centres
    would itself take hours): ``controller.grid = [nx, nv]`` or ``centers_x`` × ``centers_v``
    (nn-lip, lugre-2, lugre-3), and the RBF friction model's ``n1 × n2``.
    """
    out = []
    ct = data.get("controller") or {}
    if isinstance(ct, dict):
        g = ct.get("grid")
        if isinstance(g, (list, tuple)) and len(g) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                                and math.isfinite(x) for x in g):
            out.append(("controller.grid", int(abs(g[0])) * int(abs(g[1]))))
        elif "centers_x" in ct or "centers_v" in ct:
            out.append(("controller.centers_x × centers_v", _n(ct.get("centers_x"), 10) * _n(ct.get("centers_v"), 10)))
    fr = data.get("friction") or {}
    if isinstance(fr, dict) and fr.get("model") == "rbf":
        n1, n2 = fr.get("n1", 1), fr.get("n2", 1)
        if all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in (n1, n2)):
            out.append(("friction.n1 × n2", int(abs(n1)) * int(abs(n2))))
    return out


def check_structure(data: dict, force: bool | None = None) -> None:
    """Refuse an RBF network whose generated loop would take too long to build (unless forced)."""
    force = forced() if force is None else (force or forced())
    for key, n in rbf_centres(data):
        secs = SECONDS_PER_CENTRE * n
        if secs > REFUSE_SECONDS and not force:
            raise ConfigError(f"{key} gives {n:,} RBF centres (one state or weight each): generating and compiling "
                              f"that loop would take about {human_time(secs)}; use fewer centres, or --force "
                              f"(force=True) to go ahead")


# ------------------------------------------------------------------------------ a definition's build
@dataclass(frozen=True)
class BuildEstimate:
    """Up-front cost of generating a loop from its definitions (:func:`build_estimate`).

    Attributes
    ----------
    states : int
        States of the definitions (plus x, ẋ of the plant).
    entries : int
        Structural non-zeros of the Jacobian: per derivative (and the control law, which drives
        ẍ), the states and x, ẋ it depends on.
    seconds : float
        ``SECONDS_PER_JACOBIAN_ENTRY × entries``.
    """

    states: int
    entries: int
    seconds: float


def build_estimate(*definitions) -> BuildEstimate:
    """The :class:`BuildEstimate` of the loop of ``definitions`` (friction model, controller;
    None skipped), read from their expressions' free symbols before any differentiation."""
    defs = [d for d in definitions if d is not None]
    cols = {st.symbol for d in defs for st in d.states}
    for d in defs:
        cols |= {s for nm, s in d.inputs.symbols().items() if nm in ("x", "v")}
    rows = [e for d in defs for e in (*d.derivs, d.output)]      # sympy expressions, or plain numbers
    entries = sum(len(getattr(e, "free_symbols", frozenset()) & cols) for e in rows)
    n = 2 + sum(len(d.states) for d in defs)
    return BuildEstimate(n, entries, SECONDS_PER_JACOBIAN_ENTRY * entries)


def check_build(friction, controller, force: bool | None = None) -> BuildEstimate:
    """Refuse (ConfigError) generating a loop whose :func:`build_estimate` is above
    :data:`REFUSE_SECONDS`, unless forced; called before a loop that is not cached is generated."""
    force = forced() if force is None else (force or forced())
    est = build_estimate(friction, controller)
    if est.seconds > REFUSE_SECONDS and not force:
        big = max((d for d in (controller, friction) if d is not None), key=lambda d: len(d.states))
        src = getattr(inspect.getmodule(big.cls), "__file__", None) if big.cls is not None else None
        who = f"{big.kind} {big.type}" + (f" ({os.path.basename(src)})" if src else "")
        raise ConfigError(f"{who}: {est.states:,} states with {est.entries:,} Jacobian entries — generating and "
                          f"compiling its loop would take about "
                          f"{human_time(est.seconds)} (limit {human_time(REFUSE_SECONDS)}); use fewer or less coupled "
                          f"states, or --force (force=True) to go ahead")
    return est
