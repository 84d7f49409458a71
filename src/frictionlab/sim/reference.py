"""Reference path: the same closed loop through ``scipy.integrate.solve_ivp``.

It calls the very same generated right-hand side as the engine (``cl_rhs`` of
:mod:`frictionlab.system`), so a difference between the two measures integration error
only.  Radau by default; LSODA and BDF selectable (``simulation.method``).  A compiled
finite-difference Jacobian is supplied.  Stick/slip switches are located by solve_ivp's own
event finder (terminal events, then the same jump kernel, then a restart).
"""
from __future__ import annotations

import time

import numpy as np
from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit
from ..reference_ode import solve_ivp

from ..errors import DivergenceError
from ..system.assemble import setup_system
from ..system.initial import initial_arrays, initial_mode, state_names
from ..system.slots import N_EVENTS
from .ffi import apply_jump, outputs_once as _outputs, rhs_once as _f
from .result import make_result


@njit(cache=True)
def _jac(addr, t, y, p, w, scale):
    n = y.shape[0]
    f0 = _f(addr, t, y, p, w)
    J = np.empty((n, n))
    yy = y.copy()
    for j in range(n):
        eps = 1.4901161193847656e-08 * max(abs(y[j]), scale[j])
        yy[j] = y[j] + eps
        f1 = _f(addr, t, yy, p, w)
        yy[j] = y[j]
        for i in range(n):
            J[i, j] = (f1[i] - f0[i]) / eps
    return J


def simulate_reference(setup):
    """Run the validated scenario ``setup`` on scipy's ``solve_ivp`` (``simulation.method``,
    ``rtol``, ``atol``) through the engine's own generated right-hand side; the Result as
    :func:`frictionlab.simulate` returns it."""
    s = setup.sim
    sysm = setup_system(setup)
    y0, scale, bound, p, w = initial_arrays(setup, sysm)
    addr = sysm.address("cl_rhs")
    initial_mode(sysm, "cl", 0.0, y0, p, w)
    n_out = int(round(s["t_end"] / s["dt_out"]))
    t_out = np.linspace(0.0, n_out * s["dt_out"], n_out + 1)
    events = []
    names = state_names(setup)

    # divergence, as the engine detects it: a state beyond its bound (or non-finite) ends the
    # integration at once — it used to run to t_end and report whatever came out
    def diverging(t, yy):
        a = np.abs(yy)
        return float(np.min(bound - a)) if np.all(np.isfinite(a)) else -1.0
    diverging.terminal, diverging.direction = True, -1
    if sysm.stick or sysm.phase_cl or sysm.sliding:
        ev_addr, jump_addr = sysm.address("cl_events"), sysm.address("cl_jump")
        for i in range(N_EVENTS):
            def g(t, y, i=i):
                return _outputs(ev_addr, t, y, p, w)[i]
            g.terminal, g.direction = True, -1
            events.append(g)
    t0 = time.perf_counter()
    ts, ys, ufs, nfev, t_start, y = [], [], [], 0, 0.0, y0.copy()
    while True:
        grid = t_out[(t_out > t_start) & (t_out <= t_out[-1])]
        if t_start == 0.0:
            grid = t_out
        if grid.size == 0:      # an event after the last output instant: nothing left to record
            break
        with np.errstate(all="ignore"):
            sol = solve_ivp(lambda t, yy: _f(addr, t, yy, p, w), (t_start, t_out[-1]), y, method=s["method"],
                            t_eval=grid, rtol=s["rtol"], atol=s["atol"], events=[*events, diverging],
                            jac=lambda t, yy: _jac(addr, t, yy, p, w, scale))
        nfev += sol.nfev
        sol.y = np.asarray(sol.y, dtype=float).reshape(y.size, -1)
        sol.t = np.asarray(sol.t, dtype=float)
        hit = sol.status == 1 and sol.t_events[-1].size > 0
        finite = np.all(np.isfinite(sol.y)) and (sol.y.size == 0 or np.all(np.abs(sol.y.T) <= bound))
        if hit or sol.status < 0 or not finite:
            if hit:
                bad_t, last = float(sol.t_events[-1][0]), sol.y_events[-1][0]
                why = "state exceeded its bound"
            else:
                rows = ~np.all(np.isfinite(sol.y.T) & (np.abs(sol.y.T) <= bound), axis=1) if sol.y.size else []
                k = int(np.argmax(rows)) if np.any(rows) else -1
                bad_t = float(sol.t[k]) if sol.t.size else t_start
                last = sol.y[:, k] if sol.y.size else y
                why = "non-finite or unbounded state" if np.any(rows) else f"solve_ivp stopped: {sol.message}"
            over = ~np.isfinite(last) | (np.abs(last) >= bound * (1 - 1e-9))
            bad = int(np.argmax(over)) if np.any(over) else int(np.argmax(np.abs(last) / bound))
            state = {nm: float(v) for nm, v in zip(names, last)}
            err = DivergenceError(bad_t, sum(len(tt) for tt in ts) + sol.t.size, names[bad], float(last[bad]), state)
            err.args = (f"{err.args[0]} — {why} (scenario {setup.name}, reference solver {s['method']})",)
            raise err
        ts.append(sol.t)
        ys.append(sol.y)
        ufs.append(np.array([_outputs(addr, float(tt), sol.y[:, i].copy(), p, w)[:2] for i, tt in enumerate(sol.t)])
                   .reshape(-1, 2))
        if sol.status != 1:
            break
        # a stick/slip event: the jump kernel switches the mode, then restart
        k = next(i for i, te in enumerate(sol.t_events[:-1]) if te.size)
        t_start, y = float(sol.t_events[k][0]), sol.y_events[k][0].copy()
        apply_jump(jump_addr, t_start, y, p, w, k, np.zeros(max(4, y.size)))
    wall = time.perf_counter() - t0
    T = np.concatenate(ts)
    Y = np.concatenate(ys, axis=1).T
    if T.size != t_out.size:
        raise DivergenceError(float(T[-1]) if T.size else 0.0, T.size, "solve_ivp", float("nan"))
    UF = np.concatenate(ufs)
    res = make_result(setup, t_out, Y, UF[:, 0], UF[:, 1])
    res.metrics.update(wall_time_s=wall, steps=int(T.size), nfev=int(nfev))
    res.info.update(solver="reference", method=s["method"], rtol=s["rtol"], atol=s["atol"], loop="continuous")
    return res
