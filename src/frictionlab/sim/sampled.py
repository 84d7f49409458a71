"""The digital servo: a sampled-data loop with sensor, controller, actuator and plant.

Every sample k (t_k = k T_s) runs, in this order (SI units)::

    sensor      x_m,k = res · round((x(t_k) + n_k)/res)          encoder counts (res > 0), noise n_k
                                                                   ~ N(0, noise_std²), seeded
                v̂_k  = ẋ(t_k)                                    "exact"
                     = (x_m,k − x_m,k−1)/T_s                       "difference" (backward)
                     = v̂_k−1 + a (diff_k − v̂_k−1), a = 1 − e^{−ω_c T_s}
                                                                   "filtered": first-order low-pass
                                                                   of the difference (exact for a
                                                                   ZOH input), ω_c = 2π f_c
                     tracking observer                             "observer": x̂⁻ = x̂ + T_s v̂,
                                                                   e = x_m − x̂⁻, x̂ = x̂⁻ + L1 e,
                                                                   v̂ += L2 e; both error poles at
                                                                   z = q = e^{−ω_o T_s}:
                                                                   L1 = 1 − q², L2 = (1 − q)²/T_s
    controller  u_cmd,k = law(t_k, x_m,k, v̂_k, c_k)               (the generated law; optionally its
                                                                   set-valued sgn form)
                c_k+1 from the state derivatives at (x_m,k, v̂_k, u_cmd,k), held over T_s, by the
                chosen discretization (below)
    actuator    u_lim,k = clip(u_cmd,k, u_lim,k−1 ± rate_max T_s)  the drive's slew-rate limit,
                u_lim,k = clip(u_lim,k, ±u_max)                     then its current (force) limit
                u_k     = u_lim,k−D                                 D = delay_samples (0 before t_D)
                The controller's state derivatives see u_lim,k: a drive knows its own limiter
                (a DOB or an observer driven by u must use the force actually commanded).
    plant       m ẍ + F = u_k + d(t) on [t_k, t_k+1), u_k held (zero-order hold), integrated by
                the W-method with stick/slip events (m, F, d: :mod:`frictionlab.system`)

Discretizations of the controller states (``controller.discretization``):

* ``implicit`` (default): linearly-implicit Euler on the stiff states (observers),
  c += (I − T_s J_ss)⁻¹ T_s ċ on them and explicit Euler on the rest — a stiff observer
  (α|ẋ| T_s ≫ 1) stays stable;
* ``euler``: explicit Euler, c += T_s ċ (what a naive DSP loop does);
* ``exact``: exponential Euler per state: ċ_i = a_i c_i + b_i with a_i, b_i frozen over the
  period gives c_i += T_s φ1(a_i T_s) ċ_i, φ1(z) = (e^z − 1)/z — exact for the bristle-type
  observers ż̂ = ẋ − α|ẋ| ẑ − … at held inputs (as MuJoCo's dcmotor updates its bristle
  state), Euler for the states that do not feed back on themselves (adaptation laws).  a_i is
  taken along the controller's own loop (the law substituted for u): a DOB's Q-filter state
  a, ȧ = ω_q(u − a), sees u = … + a move with it, so a_i = 0 and its update is Euler —
  treating u as held would decay a at −ω_q and measured twice the error of Euler;
* ``set-valued``: ``implicit`` states, and the sliding-mode term −G sgn(r) of the law
  replaced by its implicit (set-valued) Euler discretization,
  ζ_k = proj_[−1,1]((G_k−1 ζ_k−1 + m_n (2 r_k − r_k−1)/T_s)/G_k) (Acary & Brogliato 2010, with the
  perturbation estimated from the last step; see :func:`~frictionlab.system.expressions.set_valued_law`),
  m_n = ``controller.m_nominal`` (default: the plant's mass).

Recorded channels besides the states: ``x_meas``, ``v_est``, ``u_cmd`` (the law's output,
before the limiter), ``u`` (applied), ``F``, ``d`` (disturbance).

One sample is a sequence of small functions, one per stage: :func:`_sense`, :func:`_velocity`,
:func:`_control`, :func:`_actuate`, :func:`_record`, :func:`_update_controller` (one per
discretization), then the plant over the period by
:func:`frictionlab.sim.steppers.driver.integrate_grid`.  The chain's settings travel in one
:class:`Config` (:func:`make_config`)::

    cfg = make_config(Ts, nsamp, rec_every, n_plant, velocity="difference", u_max=20.0)
    status, bad, t, n_rec = run_sampled(fns, y0, scale, bound, p, w, cfg, rosw.make_work(n_plant, n_plant),
                                        st, Y, OUT, X)
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..system.slots import NOUT, O_F, O_U, W_DIR, W_F, W_SV_GZ, W_SV_R, W_TS, W_U, W_VM, W_XM
from .ffi import F_EVENTS, F_RHS, call
from .steppers.driver import check_state, integrate_grid, jump
from .steppers.linalg import lu_factor, lu_solve
from .steppers.stats import OK, ST_TV

VELOCITY = {"exact": 0, "difference": 1, "filtered": 2, "observer": 3}
DISCRETIZATION = {"implicit": 0, "euler": 1, "exact": 2, "set-valued": 3}
V_EXACT, V_DIFFERENCE, V_FILTERED, V_OBSERVER = range(4)
D_IMPLICIT, D_EULER, D_EXACT, D_SET_VALUED = range(4)
#: how the plant's initial mode is set when it starts at rest: nothing, stick/slip by the
#: break-away forces (the jump kernel), the direction of the initial acceleration (a phase form)
INIT_NONE, INIT_STICK, INIT_DIRECTION = range(3)
# ---- the kernels of ``fns``: the plant's [rhs, jac, events, jump], the controller's, the friction force
K_LAW, K_DERIV, K_DIAG, K_LAW_SV, K_PRE, K_FRICTION = range(4, 10)
# ---- extra recorded channels (columns of ``X``) ---------------------------------------------
X_MEAS, X_VEST, X_UCMD, X_D, N_X = range(5)
EXTRA_NAMES = ("x_meas", "v_est", "u_cmd", "d")

#: the settings of one run: sampling (Ts s, nsamp periods, a record every rec_every samples),
#: the plant's share of y (n_plant), the sensor (resolution m, noise_std m and the n_k sequence
#: ``noise`` of nsamp + 1 standard normals, velocity mode and its filter/observer gains), the
#: drive (u_max N, rate_step = rate_max·Ts N per sample, delay samples), the discretization and
#: the controller's stiff states Sc, the plant's initial mode rule, and the plant's stepping
#: (adaptive, h, hmax s, rtol, atol)
Config = namedtuple("Config", "Ts nsamp rec_every n_plant res noise_std noise vmode vel_a obs_l1 obs_l2 u_max "
                              "rate_step delay disc Sc init_mode adaptive h hmax rtol atol")


def make_config(Ts: float, nsamp: int, rec_every: int, n_plant: int, *, resolution=0.0, noise_std=0.0, noise=None,
                velocity="exact", cutoff_hz=200.0, observer_hz=100.0, u_max=math.inf, rate_max=math.inf, delay=0,
                discretization="implicit", stiff=(), init_mode=INIT_NONE, adaptive=False, h=None, hmax=None,
                rtol=1e-6, atol=1e-8) -> Config:
    """The :class:`Config` of :func:`run_sampled` from the chain's settings (SI units).

    ``noise``: the n_k sequence (nsamp + 1 values; default zeros); ``stiff``: the controller's
    stiff states (indices into its states) for the ``implicit`` update; ``h``/``hmax``: the
    plant's step (default and limit: Ts)."""
    q = math.exp(-2.0 * math.pi * observer_hz * Ts)
    return Config(float(Ts), int(nsamp), int(rec_every), int(n_plant), float(resolution), float(noise_std),
                  np.zeros(nsamp + 1) if noise is None else np.asarray(noise, dtype=np.float64),
                  VELOCITY[velocity], -math.expm1(-2.0 * math.pi * cutoff_hz * Ts), 1.0 - q * q, (1.0 - q) ** 2 / Ts,
                  float(u_max), float(rate_max) * float(Ts), int(delay), DISCRETIZATION[discretization],
                  np.asarray(stiff, dtype=np.int64), int(init_mode), bool(adaptive),
                  float(Ts if h is None else h), float(Ts if hmax is None else hmax), float(rtol), float(atol))


@njit(cache=True)
def _phi1(z):
    """(e^z − 1)/z, accurate near 0."""
    if abs(z) < 1e-5:
        return 1.0 + z * (0.5 + z / 6.0)
    return np.expm1(z) / z


@njit(cache=True)
def run_sampled(fns, y0, scale, bound, p, w, cfg, wk, st, Y, OUT, X):
    """Sampled-data loop (module docstring).

    ``fns``: the plant's kernels [rhs, jac, events, jump], then the controller's law, deriv,
    diag, law_sv and pre (``pre`` fills the per-sample values w[NW:] that the others read) and
    the friction force (slots K_*).  y0 = [plant (cfg.n_plant entries), controller states];
    ``wk``: ROS34PW2 work for the plant.  Records every cfg.rec_every samples into Y, OUT
    (out[O_U] = u applied, out[O_F] = F) and X (x_meas, v_est, u_cmd, d).
    Returns (status, bad index, t, record count); the plant's steps count in ``st`` over the whole
    run, so its step budget and the projection of its steps to the horizon (``stats.RUNAWAY``,
    :func:`~frictionlab.sim.steppers.driver.on_course`) are the run's.
    """
    n = y0.shape[0]
    np_ = cfg.n_plant
    nc = n - np_
    Ts = cfg.Ts
    y = y0.copy()
    yp = y[:np_].copy()
    c = y[np_:].copy()
    Sp = np.arange(np_)
    fns_pl = fns[:4]
    out = np.zeros(NOUT)
    dyp = np.zeros(np_)
    ns = cfg.Sc.shape[0]
    cw = _ControllerWork(np.zeros(nc), np.zeros(nc), np.zeros(nc), np.zeros(nc), np.zeros((max(1, ns), max(1, ns))),
                         np.zeros(max(1, ns), dtype=np.int64), np.zeros(max(1, ns)))
    sf = np.zeros(max(1, np_ - 2))
    dsf = np.zeros(max(1, np_ - 2))
    ubuf = np.zeros(cfg.delay + 1)
    law_addr = fns[K_LAW_SV] if cfg.disc == D_SET_VALUED else fns[K_LAW]
    w[W_TS] = Ts
    h = cfg.h
    krec = 0
    u_prev = 0.0
    ulim_prev = 0.0
    xm_prev = 0.0
    vhat = 0.0
    xhat = 0.0
    has_ev = fns_pl[F_EVENTS] != 0
    for k in range(cfg.nsamp + 1):
        t = k * Ts
        xm = _sense(yp[0], k, cfg)
        if k == 0:
            xm_prev = xm
            xhat = xm
        vhat, xhat = _velocity(xm, xm_prev, yp[1], vhat, xhat, k, cfg)
        xm_prev = xm
        w[W_XM] = xm
        w[W_VM] = vhat
        ucmd = _control(fns, t, k, yp, c, sf, dsf, cw.dc, p, w, out, law_addr, cfg)
        ulim, u = _actuate(ucmd, ulim_prev, ubuf, k, cfg)
        ulim_prev = ulim
        if k > 0:
            st[ST_TV] += abs(u - u_prev)
        u_prev = u
        if k == 0 and has_ev and yp[1] == 0.0:
            _initial_mode(fns_pl, t, yp, p, w, dyp, out, u, cfg.init_mode)
        w[W_U] = u
        if k % cfg.rec_every == 0:
            _record(fns_pl, t, yp, c, p, w, dyp, out, Y, OUT, X, krec, u, xm, vhat, ucmd)
            krec += 1
        if k == cfg.nsamp:
            break
        if nc > 0:     # an observer driven by u sees the limited command (not the delay)
            w[W_U] = ulim
            _update_controller(fns, t, c, p, w, out, cw, scale, cfg)
            w[W_U] = u
        code, bad, tr, h = integrate_grid(fns_pl, t, t + Ts, yp, np_, Sp, scale, bound, p, w, cfg.adaptive, h,
                                          cfg.hmax, cfg.rtol, cfg.atol, wk, st, out, False)
        for i in range(np_):
            y[i] = yp[i]
        for i in range(nc):
            y[np_ + i] = c[i]
        if code == OK:
            code, bad = check_state(y, n, bound)
        if code != OK:
            for i in range(n):
                Y[krec, i] = y[i]
            return code, bad, tr, krec
    return OK, -1, cfg.nsamp * Ts, krec


#: the controller update's arrays: state derivatives dc (and at a perturbed state dcp), the
#: exponential update's rates diag, scratch cp, the implicit update's matrix Jc, pivots, rhs
_ControllerWork = namedtuple("_ControllerWork", "dc dcp diag cp Jc piv rs")


@njit(cache=True, inline="always")
def _sense(x, k, cfg):
    """The encoder's reading x_m,k of the position x (m): noise, then quantization."""
    xm = x + cfg.noise_std * cfg.noise[k]
    if cfg.res > 0.0:
        xm = cfg.res * np.round(xm / cfg.res)
    return xm


@njit(cache=True, inline="always")
def _velocity(xm, xm_prev, v, vhat, xhat, k, cfg):
    """The velocity estimate v̂_k (m/s) by the chosen mode; returns (v̂_k, the observer's x̂_k)."""
    if cfg.vmode == V_EXACT:
        vhat = v
    elif cfg.vmode == V_DIFFERENCE:
        vhat = (xm - xm_prev) / cfg.Ts
    elif cfg.vmode == V_FILTERED:
        vhat += cfg.vel_a * ((xm - xm_prev) / cfg.Ts - vhat)
    else:
        if k > 0:
            xpred = xhat + cfg.Ts * vhat
            e = xm - xpred
            xhat = xpred + cfg.obs_l1 * e
            vhat += cfg.obs_l2 * e
    return vhat, xhat


@njit(cache=True, inline="always")
def _control(fns, t, k, yp, c, sf, dsf, dc, p, w, out, law_addr, cfg):
    """u_cmd,k (N) from the law at the measurements w[W_XM], w[W_VM]: first the oracle friction
    force F (designs that read it, at the true x, ẋ) and the per-sample values, then the law;
    the set-valued law also carries its memory to the next sample."""
    for i in range(yp.shape[0] - 2):     # the friction states of y = [x, ẋ, friction states…]
        sf[i] = yp[2 + i]
    wx, wv = w[W_XM], w[W_VM]
    w[W_XM] = yp[0]
    w[W_VM] = yp[1]
    call(fns[K_FRICTION], t, sf, p, w, dsf, out)
    w[W_F] = out[0]
    w[W_XM] = wx
    w[W_VM] = wv
    call(fns[K_PRE], t, c, p, w, dc, out)   # the sample's per-sample values into w[NW:]
    sv = cfg.disc == D_SET_VALUED
    if k == 0 and sv:      # set-valued memory: no drift estimate at the first sample
        call(law_addr, t, c, p, w, dc, out)
        w[W_SV_R] = out[2]
        w[W_SV_GZ] = 0.0
    call(law_addr, t, c, p, w, dc, out)
    ucmd = out[0]
    if sv:
        w[W_SV_GZ] = out[1]
        w[W_SV_R] = out[2]
    return ucmd


@njit(cache=True, inline="always")
def _actuate(ucmd, ulim_prev, ubuf, k, cfg):
    """The drive: slew-rate limit, then force limit, then the delay line.  Returns (u_lim,k,
    u_k = u_lim,k−D)."""
    ulim = ucmd
    if k > 0 and cfg.rate_step < np.inf:
        if ulim > ulim_prev + cfg.rate_step:
            ulim = ulim_prev + cfg.rate_step
        elif ulim < ulim_prev - cfg.rate_step:
            ulim = ulim_prev - cfg.rate_step
    if ulim > cfg.u_max:
        ulim = cfg.u_max
    elif ulim < -cfg.u_max:
        ulim = -cfg.u_max
    for i in range(cfg.delay, 0, -1):
        ubuf[i] = ubuf[i - 1]
    ubuf[0] = ulim
    return ulim, ubuf[cfg.delay]


@njit(cache=True, inline="always")
def _initial_mode(fns_pl, t, yp, p, w, dyp, out, u, init_mode):
    """The plant's mode at rest at t = 0 under u (INIT_STICK: stick or slip by the break-away
    forces; INIT_DIRECTION: the sign of the initial acceleration, evaluated with dir = 0)."""
    w[W_U] = u
    if init_mode == INIT_STICK:
        jump(fns_pl, t, yp, p, w, 0, dyp)
    elif init_mode == INIT_DIRECTION:
        w[W_DIR] = 0.0
        call(fns_pl[F_RHS], t, yp, p, w, dyp, out)
        w[W_DIR] = 1.0 if dyp[1] >= 0.0 else -1.0


@njit(cache=True, inline="always")
def _record(fns_pl, t, yp, c, p, w, dyp, out, Y, OUT, X, krec, u, xm, vhat, ucmd):
    """Row krec: plant and controller states, u applied and F (the plant's out[O_F]), x_m, v̂,
    u_cmd and the disturbance d (the generated plant writes d(t) into out[2])."""
    call(fns_pl[F_RHS], t, yp, p, w, dyp, out)
    np_ = yp.shape[0]
    for i in range(np_):
        Y[krec, i] = yp[i]
    for i in range(c.shape[0]):
        Y[krec, np_ + i] = c[i]
    OUT[krec, O_U] = u
    OUT[krec, O_F] = out[O_F]
    X[krec, X_MEAS] = xm
    X[krec, X_VEST] = vhat
    X[krec, X_UCMD] = ucmd
    X[krec, X_D] = out[2]


@njit(cache=True, inline="always")
def _update_controller(fns, t, c, p, w, out, cw, scale, cfg):
    """c_k+1 from c_k over [t, t + Ts], the derivatives at the held inputs, by cfg.disc."""
    call(fns[K_DERIV], t, c, p, w, cw.dc, out)
    if cfg.disc == D_EULER:
        for i in range(c.shape[0]):
            c[i] += cfg.Ts * cw.dc[i]
    elif cfg.disc == D_EXACT:
        _exponential_euler(fns, t, c, p, w, out, cw, cfg.Ts)
    else:
        _linearly_implicit(fns, t, c, p, w, out, cw, scale, cfg)


@njit(cache=True, inline="always")
def _exponential_euler(fns, t, c, p, w, out, cw, Ts):
    """c_i += T_s φ1(a_i T_s) ċ_i with the rates a_i of ``diag`` (Euler where a_i = 0)."""
    call(fns[K_DIAG], t, c, p, w, cw.diag, out)
    a_prev, ph = np.nan, 0.0
    for i in range(c.shape[0]):
        if cw.diag[i] != a_prev:   # states sharing a rate (σ-modified weights) share φ1
            a_prev = cw.diag[i]
            ph = _phi1(a_prev * Ts)
        c[i] += Ts * ph * cw.dc[i]


@njit(cache=True, inline="always")
def _linearly_implicit(fns, t, c, p, w, out, cw, scale, cfg):
    """c += (I − T_s J_ss)⁻¹ T_s ċ on the stiff states Sc (J_ss by forward differences,
    increments √ε·max(|c_b|, scale_b)), explicit Euler on the rest."""
    Sc, Ts, Jc, dc = cfg.Sc, cfg.Ts, cw.Jc, cw.dc
    ns = Sc.shape[0]
    nc = c.shape[0]
    np_ = cfg.n_plant
    for jj in range(ns):
        b = Sc[jj]
        for i in range(nc):
            cw.cp[i] = c[i]
        eps = 1.4901161193847656e-08 * max(abs(c[b]), scale[np_ + b])
        cw.cp[b] += eps
        call(fns[K_DERIV], t, cw.cp, p, w, cw.dcp, out)
        for ii in range(ns):
            Jc[ii, jj] = -Ts * (cw.dcp[Sc[ii]] - dc[Sc[ii]]) / eps
    for ii in range(ns):
        Jc[ii, ii] += 1.0
    if ns > 0:
        lu_factor(Jc, ns, cw.piv, False)
        for ii in range(ns):
            cw.rs[ii] = Ts * dc[Sc[ii]]
        lu_solve(Jc, ns, cw.piv, cw.rs, False)
    for i in range(nc):
        c[i] += Ts * dc[i]
    for ii in range(ns):
        c[Sc[ii]] += cw.rs[ii] - Ts * dc[Sc[ii]]
