"""The arrays a run starts from: initial state, scales, divergence bounds, p and w of a validated
scenario on its System, and the initial discrete mode (stick or slip, direction of motion,
reaching or sliding)."""
from __future__ import annotations

import numpy as np

from ..errors import ConfigError

from ..sim.ffi import apply_jump, outputs_once, rhs_once
from .compiled import System
from .slots import W_DIR, W_SIGMA, W_SLIDE

#: divergence bounds of the plant's x (m) and ẋ (m/s); the friction and controller states have their own
PLANT_BOUNDS = (1e3, 1e5)


def state_names(setup) -> tuple:
    """Names of the full state y = [x, v, friction states…, controller states…]."""
    return ("x", "v", *setup.friction.state_names, *setup.controller.state_names)


def initial_arrays(setup, sysm: System):
    """(y0, scale, bound, p, w) of ``setup`` on ``sysm``: the initial state, per-state scales and
    divergence bounds (1e3 m, 1e5 m/s, the friction states' own — LuGre: 10/α_min — and the
    controller's), the parameter vector and the w array."""
    fr, ct = setup.friction, setup.controller
    y0 = np.concatenate([setup.y0_plant, ct.x0]).astype(np.float64)
    scale = np.concatenate([[1.0, 1.0], fr.scale, ct.scale]).astype(np.float64)
    bound = np.concatenate([PLANT_BOUNDS, fr.bounds, ct.bounds])
    _check_start(setup, y0, bound)
    p = sysm.params(fr, ct, setup.m, setup.traj_kind, setup.traj_params, *setup.dist)
    w = np.zeros(sysm.nw)
    w[W_DIR] = float(np.sign(y0[1]))
    return y0, scale, bound, p, w


def _check_start(setup, y0, bound) -> None:
    """A ConfigError naming the input when the run cannot start: an initial state beyond its
    divergence bound, or a force/noise input whose size alone puts x or ẋ beyond theirs within
    the first output interval (else the stepper fails at t = 0 with a misleading step-size
    underflow)."""
    names = state_names(setup)
    n_plant = 2 + len(setup.friction.states)
    units = {"x": "m", "v": "m/s", **{st.name: st.unit for st in (*setup.friction.states, *setup.controller.states)}}
    for i, (val, lim) in enumerate(zip(y0, bound)):
        if not abs(val) <= lim:
            where = f"initial.{names[i]}" if i < n_plant else f"the initial value of controller state {names[i]!r}"
            raise ConfigError(f"{where} = {val:g} {units.get(names[i], '')} is beyond the divergence bound "
                              f"{lim:g} of that state: the run cannot start")
    dt = min(float(setup.sim.get("dt_out", 1e-3)), float(setup.sim["t_end"]))
    kind, dp = setup.dist
    force = abs(float(dp[0])) if kind in (1, 2, 3) else (float(np.max(np.abs(dp[2:]))) if kind == 4 else 0.0)
    if force * dt / setup.m > PLANT_BOUNDS[1]:
        raise ConfigError(f"disturbance.amplitude = {float(dp[0]) if kind in (1, 2, 3) else force:g} N is out of "
                          f"range: on the {setup.m:g} kg mass it drives the velocity beyond its divergence bound "
                          f"({PLANT_BOUNDS[1]:g} m/s) within one output interval ({dt:g} s)")
    noise = float(setup.chain.get("noise_std", 0.0) or 0.0) if setup.sim.get("loop") == "sampled" else 0.0
    if noise > PLANT_BOUNDS[0]:
        raise ConfigError(f"sensor.noise_std = {noise:g} m is out of range: beyond the divergence bound of the "
                          f"position ({PLANT_BOUNDS[0]:g} m), the controller would act on noise alone")


def initial_mode(sysm: System, prefix: str, t: float, y, p, w) -> None:
    """Set the initial mode in ``w`` (and ``y``): at rest with stiction, stick or slip by the
    break-away forces; in a phase form at rest, the direction of the initial acceleration
    (evaluated with dir = 0, i.e. sgn 0 = 0, |0| = 0 — the right-hand side's own value at ẋ = 0);
    a Filippov loop reaching with σ = sgn r(0), or sliding if r(0) = 0.  ``prefix``: ``"cl"``
    (closed loop) or ``"pl"`` (plant alone)."""
    rhs, events, jump = (sysm.address(f"{prefix}_{k}") for k in ("rhs", "events", "jump"))
    scratch = np.zeros(max(4, y.size))
    if prefix == "cl" and sysm.sliding:
        w[W_SLIDE], w[W_SIGMA] = 0.0, 1.0
        r0 = outputs_once(events, t, y, p, w)[2]
        if r0 != 0.0:
            w[W_SIGMA] = 1.0 if r0 > 0 else -1.0
        else:
            apply_jump(jump, t, y, p, w, 2, scratch)
    if y[1] != 0.0:
        return
    if sysm.stick:
        apply_jump(jump, t, y, p, w, 0, scratch)
    elif (sysm.phase_cl if prefix == "cl" else sysm.phase_pl):
        w[W_DIR] = 0.0
        a0 = rhs_once(rhs, t, y, p, w)[1]
        w[W_DIR] = 1.0 if a0 >= 0.0 else -1.0
