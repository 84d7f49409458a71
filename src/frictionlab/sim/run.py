"""Running a scenario's compiled loop: its kernels, its arrays, and one typed :class:`RunOutput`.

The layer between the closed loop (:mod:`frictionlab.system`) and the result
(:mod:`frictionlab.sim.simulate`): :func:`run_kernel` takes a compiled scenario (a ``Setup``)
and its ``System``, runs the continuous loop on the steppers' driver
(:mod:`frictionlab.sim.steppers.driver`) or the sampled loop (:mod:`frictionlab.sim.sampled`),
and returns the arrays a result is made of:

>>> ro = run_kernel(setup, sysm, setup.sim["t_end"])                # doctest: +SKIP
>>> ro.status == OK, ro.t, ro.Y, ro.output("u"), ro.stats[ST_ACCEPTED]
"""
from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from ..system.compiled import System
from ..system.initial import initial_arrays, initial_mode
from ..system.slots import O_F, O_U, W_MNOM
from .budget import step_allowance
from .sampled import EXTRA_NAMES, INIT_DIRECTION, INIT_NONE, INIT_STICK, N_X, make_config, run_sampled
from .steppers import driver, rosw
from .steppers.stats import make_stats

#: the closed-loop outputs recorded on the output grid, by name: their slots in the kernels' out
OUTPUTS = {"u": O_U, "F": O_F}
_N_KEEP = max(OUTPUTS.values()) + 1


class RunOutput(NamedTuple):
    """What one compiled run returns (SI units)."""

    status: int            #: OK or a failure code of :mod:`frictionlab.sim.steppers.stats`
    bad: int               #: index of the state that failed (−1 when none did)
    t_fail: float          #: time reached, s (the failure's time)
    n_rec: int             #: output rows written; on a failure row n_rec holds the failed state
    t: np.ndarray          #: output times, s
    Y: np.ndarray          #: states on the output grid (len(t) × n)
    OUT: np.ndarray        #: recorded outputs on the grid (len(t) × k), columns by :data:`OUTPUTS`
    stats: np.ndarray      #: the run's ``st`` array (slots ST_* of the stats module)
    h: float               #: the step the run started with (the fixed step, if fixed), s
    wall: float            #: time in the compiled loop, s
    extra: dict | None = None  #: further channels by name (the sampled loop's x_meas, v_est, u_cmd, d)

    def output(self, name: str) -> np.ndarray:
        """The recorded output ``name`` (a key of :data:`OUTPUTS`) on the grid (a contiguous copy:
        numpy's sums over a strided column are blocked differently, so the metrics would move
        at the rounding level)."""
        return np.ascontiguousarray(self.OUT[:, OUTPUTS[name]])


def kernels(sysm: System, loop: str) -> np.ndarray:
    """Addresses [rhs, jac, events, jump(, law, deriv, diag, law_sv, pre, friction)] of a loop (compiled here)."""
    if loop == "continuous":
        return np.array([sysm.address("cl_rhs"), sysm.address("cl_jac"), sysm.address("cl_events"),
                         sysm.address("cl_jump")], dtype=np.int64)
    return np.array([sysm.address("pl_rhs"), sysm.address("pl_jac"), sysm.address("pl_events"), sysm.address("pl_jump"),
                     sysm.address("ctrl_law"), sysm.address("ctrl_deriv"), sysm.address("ctrl_diag"),
                     sysm.address("ctrl_law_sv"), sysm.address("ctrl_pre"), sysm.address("fr_eval")], dtype=np.int64)


def run_kernel(setup, sysm: System, t_end: float) -> RunOutput:
    """Run the compiled loop of ``setup`` (``simulation.loop``) up to ``t_end`` (s)."""
    s = setup.sim
    y0, scale, bound, p, w = initial_arrays(setup, sysm)
    st = make_stats(s["max_steps"], s["jac_every"], 0.0, t_end, step_allowance(setup))
    fns = kernels(sysm, s["loop"])
    run = _continuous if s["loop"] == "continuous" else _sampled
    t0 = time.perf_counter()
    status, bad, t_fail, nrec, t_out, Y, OUT, h, extra = run(setup, sysm, t_end, fns, y0, scale, bound, p, w, st)
    wall = time.perf_counter() - t0
    return RunOutput(status, bad, t_fail, nrec, t_out, Y, OUT, st, h, wall, extra)


def _continuous(setup, sysm, t_end, fns, y0, scale, bound, p, w, st):
    """The continuous loop on the output grid, by ``simulation.integrator`` (fixed steps: ROS34PW2
    at the largest step ≤ h dividing dt_out)."""
    s = setup.sim
    dt_out = min(s["dt_out"], t_end)
    adaptive = s["step"] == "adaptive"
    h = s["h"]
    hmax = s["hmax"] or (dt_out if adaptive else h)
    initial_mode(sysm, "cl", 0.0, y0, p, w)
    n_out = int(round(t_end / dt_out))
    t_out = np.linspace(0.0, n_out * dt_out, n_out + 1)
    if not adaptive:
        nsub = max(1, int(round(dt_out / h)))
        h = hmax = dt_out / nsub
    method = s["integrator"]
    if adaptive and method in ("radau", "auto"):
        hmax = s["hmax"] or t_end  # dense output: the output grid does not limit the step
    status, bad, t_fail, nrec, Y, OUT = driver.run(fns, method, y0, t_out, sysm.S_cl, scale, bound, p, w, h, hmax,
                                                   s["rtol"], s["atol"], st, n_keep=_N_KEEP, adaptive=adaptive)
    return status, bad, t_fail, nrec, t_out, Y, OUT, h, None


def _sampled(setup, sysm, t_end, fns, y0, scale, bound, p, w, st):
    """The sampled loop (the plant on ROS34PW2 between samples: fixed steps ≤ h dividing Ts)."""
    s, ch = setup.sim, setup.chain
    dt_out = min(s["dt_out"], t_end)
    adaptive = s["step"] == "adaptive"
    h = s["h"]
    Ts = s["Ts"]
    nsamp = max(1, int(round(t_end / Ts)))
    rec_every = max(1, int(round(dt_out / Ts)))
    nrec_max = nsamp // rec_every + 1
    t_out = np.arange(nrec_max) * rec_every * Ts
    if not adaptive:
        nsub = max(1, int(math.ceil(Ts / h - 1e-9)))
        h = hmax = Ts / nsub
    else:
        hmax = s["hmax"] or Ts
    n_plant = sysm.layout.n_plant
    noise = (np.random.default_rng(ch["seed"]).standard_normal(nsamp + 1) if ch["noise_std"] > 0
             else np.zeros(nsamp + 1))
    cfg = make_config(Ts, nsamp, rec_every, n_plant, resolution=ch["resolution"], noise_std=ch["noise_std"],
                      noise=noise, velocity=ch["velocity"], cutoff_hz=ch["cutoff_hz"], observer_hz=ch["observer_hz"],
                      u_max=ch["u_max"], rate_max=ch["rate_max"], delay=ch["delay"],
                      discretization=ch["discretization"], stiff=setup.controller.stiff,
                      init_mode=INIT_STICK if sysm.stick else (INIT_DIRECTION if sysm.phase_pl else INIT_NONE),
                      adaptive=adaptive, h=h, hmax=hmax, rtol=s["rtol"], atol=s["atol"])
    w[W_MNOM] = ch["m_nominal"]
    Y = np.zeros((nrec_max, y0.shape[0]))
    OUT = np.zeros((nrec_max, _N_KEEP))
    X = np.zeros((nrec_max, N_X))
    status, bad, t_fail, nrec = run_sampled(fns, y0, scale, bound, p, w, cfg, rosw.make_work(n_plant, n_plant), st,
                                            Y, OUT, X)
    return status, bad, t_fail, nrec, t_out, Y, OUT, h, dict(zip(EXTRA_NAMES, X.T))
