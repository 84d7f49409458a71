"""A friction model in motion outside the closed loop, through its generated kernels.

The physics is the model's definition, compiled once by :mod:`frictionlab.system` — the
very kernels the engine runs in the plant (:class:`~frictionlab.system.evaluate.FrictionKernel`).
This module only composes them with a motion or a force and hands them to a stepper:

* **prescribed motion** — the friction states s driven by a given x(t), ẋ(t):
  ṡ = f(x, ẋ, s) and F from ``fr_eval``, Ḟ from ``fr_rate``.  Compiled wrappers for the
  sinusoidal velocity ẋ = V (cos ωt + c) (the hysteresis experiment, the model plots) and
  :func:`simulate_prescribed` for any Python ẋ(t); both integrated by scipy's Radau.
  :func:`sampled_force` steps the states under a sampled velocity held over each interval
  (identification) by the exponential update of the linearised ṡ — exact when ṡ is affine in
  the states at fixed velocity, as LuGre's ż = ẋ − α|ẋ| z (2.27) is:
  z_{k+1} = z∞ + (z_k − z∞) e^{−α|ẋ|h}, z∞ = ẋ/(α|ẋ|).
* **the mass** — m ẍ = u − F (3.1) with y = [x, ẋ, friction states…] from the plant kernel
  ``pl_rhs`` under an applied force u(t, x) = a + b t − k x (+ samples interpolated linearly):
  force ramps, a spring pulled at constant speed, a measured force (:class:`MassSystem`).  For
  a model whose force jumps at ẋ = 0 (static models with stiction) the mass sticks and slips:
  ``pl_events`` are terminal events of ``solve_ivp`` and ``pl_jump`` switches the mode before the
  integration restarts (the method of :mod:`frictionlab.sim.reference`); while stuck
  F = u (the force of constraint) and ẋ ≡ 0.

Jacobians are forward differences of the compiled right-hand sides (n + 1 kernel calls, steps
√ε·max(|y_j|, scale_j)); they only steer Radau's Newton iteration, never the solution.
Parameters travel in the kernel's parameter vector, so a new value never recompiles.
"""
from __future__ import annotations

import numpy as np
from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit
from ..reference_ode import solve_ivp

from ..errors import DivergenceError, ParameterError, SolverError, check_finite, check_positive
from .ffi import call
from ..system.slots import N_EVENTS, NOUT, NW, O_F, W_A, W_DIR, W_EVENT, W_STUCK, W_U, W_UDOT, W_VM, W_XM

_SQRT_EPS = 1.4901161193847656e-08


# ============================================================================ prescribed motion
@njit(cache=True, inline="always")
def _sinusoid(t, mot):
    """x (m), ẋ (m/s), ẍ (m/s²) of ``mot = [V, ω, c, x0]``: ẋ = V (cos ωt + c), x(0) = x0."""
    V, w, c, x0 = mot[0], mot[1], mot[2], mot[3]
    return (x0 + V * (np.sin(w * t) / w + c * t), V * (np.cos(w * t) + c), -V * w * np.sin(w * t))


@njit(cache=True)
def _f_at(addr, p, t, s, x, v, ds):
    """F (N, returned) and ṡ (into ``ds``) from ``fr_eval`` at x (m), ẋ (m/s), states s (u = 0)."""
    w = np.zeros(NW)
    out = np.zeros(NOUT)
    w[W_XM] = x
    w[W_VM] = v
    ss = np.empty(s.shape[0])
    ss[:] = s
    call(addr, t, ss, p, w, ds, out)
    return out[0]


@njit(cache=True)
def _jac_at(addr, p, t, s, x, v, scale):
    """∂ṡ/∂s by forward differences of ``fr_eval``."""
    n = s.shape[0]
    d0 = np.zeros(n)
    d1 = np.zeros(n)
    J = np.zeros((n, n))
    _f_at(addr, p, t, s, x, v, d0)
    ss = np.empty(n)
    ss[:] = s
    for j in range(n):
        e = _SQRT_EPS * max(abs(s[j]), scale[j])
        ss[j] = s[j] + e
        _f_at(addr, p, t, ss, x, v, d1)
        ss[j] = s[j]
        for i in range(n):
            J[i, j] = (d1[i] - d0[i]) / e
    return J


@njit(cache=True)
def _rate_at(addr, p, t, s, x, v, a):
    """Ḟ (N/s) from ``fr_rate`` along x, ẋ, ẍ = a at states s."""
    w = np.zeros(NW)
    out = np.zeros(NOUT)
    ds = np.zeros(s.shape[0])
    w[W_XM] = x
    w[W_VM] = v
    w[W_A] = a
    ss = np.empty(s.shape[0])
    ss[:] = s
    call(addr, t, ss, p, w, ds, out)
    return out[0]


@njit(cache=True)
def sinusoid_rhs(t, s, addr, p, mot):
    """ṡ under ẋ = V (cos ωt + c) (``mot`` of :func:`_sinusoid`); ``addr`` = ``fr_eval``."""
    x, v, _ = _sinusoid(t, mot)
    ds = np.zeros(s.shape[0])
    _f_at(addr, p, t, s, x, v, ds)
    return ds


@njit(cache=True)
def sinusoid_jac(t, s, addr, p, mot, scale):
    """∂ṡ/∂s under the sinusoidal motion (forward differences)."""
    x, v, _ = _sinusoid(t, mot)
    return _jac_at(addr, p, t, s, x, v, scale)


@njit(cache=True)
def sinusoid_force(t, s, addr, p, mot):
    """F (N) under the sinusoidal motion."""
    x, v, _ = _sinusoid(t, mot)
    ds = np.zeros(s.shape[0])
    return _f_at(addr, p, t, s, x, v, ds)


@njit(cache=True)
def sinusoid_force_rate(t, s, addr_rate, p, mot):
    """Ḟ (N/s) under the sinusoidal motion (``addr_rate`` = ``fr_rate``)."""
    x, v, a = _sinusoid(t, mot)
    return _rate_at(addr_rate, p, t, s, x, v, a)


@njit(cache=True)
def sinusoid_force_array(t, S, addr, p, mot):
    """F (N) along a trajectory: ``S`` has shape (n_states, len(t))."""
    out = np.empty(t.shape[0])
    s = np.empty(S.shape[0])
    for i in range(t.shape[0]):
        for j in range(S.shape[0]):
            s[j] = S[j, i]
        out[i] = sinusoid_force(t[i], s, addr, p, mot)
    return out


class Sinusoid:
    """A friction model under the prescribed velocity ẋ = V (cos ωt + c), x(0) = x0.

    Parameters
    ----------
    kernel : FrictionKernel
    V : float
        Velocity amplitude, m/s.
    omega : float
        Angular frequency ω, rad/s (> 0).
    c : float
        Offset c of the velocity in units of V (c > 1: ẋ never changes sign).
    x0 : float
        Initial position, m.

    Notes
    -----
    The state integrated is the model's friction states (a static model gets one dummy state
    with ṡ = 0, so that the same solve and the same Ḟ events apply); u = 0 for load-dependent
    models.
    """

    def __init__(self, kernel, V: float, omega: float, c: float = 0.0, x0: float = 0.0):
        V, omega = check_finite("V", V), check_positive("omega", omega)
        c, x0 = check_finite("c", c), check_finite("x0", x0)
        self.kernel = kernel
        self.mot = np.array([V, omega, c, x0], dtype=np.float64)
        self.p = kernel.p
        self.addr = kernel.address("fr_eval")
        self.addr_rate = kernel.address("fr_rate")
        self.n = max(1, kernel.n_states)
        self.scale = kernel.scale if kernel.n_states else np.ones(1)
        self.names = kernel.definition.state_names or ("none",)

    def motion(self, t):
        """(x, ẋ) at times ``t`` (m, m/s)."""
        V, w, c, x0 = self.mot
        t = np.asarray(t, float)
        return x0 + V * (np.sin(w * t) / w + c * t), V * (np.cos(w * t) + c)

    def rhs(self, t, s):
        return sinusoid_rhs(t, s, self.addr, self.p, self.mot)

    def jac(self, t, s):
        return sinusoid_jac(t, s, self.addr, self.p, self.mot, self.scale)

    def force(self, t, s) -> float:
        return sinusoid_force(t, s, self.addr, self.p, self.mot)

    def force_rate(self, t, s) -> float:
        return sinusoid_force_rate(t, s, self.addr_rate, self.p, self.mot)

    def forces(self, t, S) -> np.ndarray:
        """F (N) at times ``t`` for states ``S`` of shape (n, len(t))."""
        return sinusoid_force_array(np.ascontiguousarray(t, dtype=np.float64),
                                    np.ascontiguousarray(S, dtype=np.float64), self.addr, self.p, self.mot)

    def s0(self, s0=None) -> np.ndarray:
        """Initial states: ``s0`` or the definition's initial values (the dummy state: 0)."""
        if s0 is None:
            return self.kernel.definition.x0.copy() if self.kernel.n_states else np.zeros(1)
        s = np.atleast_1d(np.asarray(s0, dtype=np.float64)).copy()
        if s.size != self.n:
            raise ParameterError(f"s0 has {s.size} entries, the model has {self.n} states")
        return s

    def solve(self, t_end: float, *, rtol: float, atol, max_step=np.inf, events=None, s0=None, t_eval=None):
        """Integrate from t = 0 to ``t_end`` with Radau; returns the scipy solution (dense)."""
        sol = solve_ivp(self.rhs, (0.0, float(t_end)), self.s0(s0), method="Radau", jac=self.jac, rtol=rtol,
                        atol=atol, max_step=max_step, events=events, dense_output=True, t_eval=t_eval)
        _check(sol, self.names)
        return sol


def simulate_prescribed(kernel, t, v_of_t, x_of_t=None, x0: float = 0.0, s0=None, rtol: float = 1e-10,
                        atol=None) -> dict:
    """The friction of ``kernel`` along a prescribed motion, integrated with scipy's Radau.

    Parameters
    ----------
    kernel : FrictionKernel
    t : array_like
        Output times, s (increasing; t[0] is the initial time).
    v_of_t : callable
        ẋ(t) in m/s.
    x_of_t : callable, optional
        x(t) in m; if omitted, x is integrated from ``x0`` along with the states.
    x0 : float
        Initial position, m.
    s0 : array_like, optional
        Initial friction states (default: the definition's initial values).
    rtol : float
        Relative tolerance.
    atol : float or array, optional
        Absolute tolerance on the states (default 1e-8 × each state's scale; x: 1e-12 m).

    Returns
    -------
    dict
        ``t``, ``x``, ``v``, ``F`` (N) and ``states`` (shape (n, len(t))), plus one entry per
        state name (e.g. ``z``) and its derivative (``zdot``).
    """
    t = np.asarray(t, float)
    n = kernel.n_states
    scale = kernel.scale if n else np.ones(0)
    s_init = kernel.definition.x0.copy() if s0 is None else np.atleast_1d(np.asarray(s0, float)).copy()
    if s_init.size != n:
        raise ParameterError(f"s0 has {s_init.size} entries, the model has {n} states")
    own_x = x_of_t is None
    a_s = (1e-8 * scale) if atol is None else np.broadcast_to(np.asarray(atol, float), (n,))
    addr, p = kernel.address("fr_eval"), kernel.p
    if n == 0 and not own_x:
        X = np.array([x_of_t(tt) for tt in t], float)
        V = np.array([v_of_t(tt) for tt in t], float)
        S = np.zeros((0, t.size))
    else:
        off = 1 if own_x else 0

        def rhs(tt, y):
            v = float(v_of_t(tt))
            x = y[0] if own_x else float(x_of_t(tt))
            ds = np.zeros(max(1, n))
            _f_at(addr, p, tt, np.ascontiguousarray(y[off:]) if n else np.zeros(1), x, v, ds)
            return np.concatenate([[v], ds[:n]]) if own_x else ds[:n]

        def jac(tt, y):
            v = float(v_of_t(tt))
            x = y[0] if own_x else float(x_of_t(tt))
            J = np.zeros((n + off, n + off))
            if n:
                J[off:, off:] = _jac_at(addr, p, tt, np.ascontiguousarray(y[off:]), x, v, scale)
            return J

        y0 = np.concatenate([[float(x0)], s_init]) if own_x else s_init
        atol_v = np.concatenate([[1e-12], a_s]) if own_x else a_s
        sol = solve_ivp(rhs, (t[0], t[-1]), y0, method="Radau", t_eval=t, rtol=rtol, atol=atol_v, jac=jac)
        _check(sol, (("x",) if own_x else ()) + kernel.definition.state_names)
        V = np.array([v_of_t(tt) for tt in t], float)
        X = sol.y[0] if own_x else np.array([x_of_t(tt) for tt in t], float)
        S = sol.y[off:]
    F, dS = kernel.evaluate(V, X, 0.0, S.T if n else None)
    out = {"t": t, "x": X, "v": V, "F": F, "states": S}
    for i, name in enumerate(kernel.definition.state_names):
        out[name] = S[i]
        out[f"{name}dot"] = dS[:, i]
    return out


def simulate_turning_points(kernel, points, speed: float, n: int = 201, dx: float | None = None, s0=None,
                            rtol: float = 1e-10, atol=None) -> list:
    """The friction of ``kernel`` along a motion through turning points at constant speed.

    x goes from ``points[0]`` to ``points[1]``, … (m) at |ẋ| = ``speed`` (m/s), reversing at each
    point — a triangular x(t), as a displacement-controlled presliding test drives it (the
    nested loops of hysteresis with non-local memory).  Each leg is one
    :func:`simulate_prescribed` solve (Radau at ``rtol``) from the states where the previous leg
    ended, so the velocity jump at a reversal is a restart, not a step the solver must cross;
    the same speed on every leg makes rate-dependent terms (σ1 ż, σ2 ẋ) equal at equal x on
    every branch.

    Parameters
    ----------
    kernel : FrictionKernel
    points : sequence of float
        Turning points, m (≥ 2; consecutive points differ).
    speed : float
        |ẋ| on every leg, m/s (> 0).
    n : int
        Samples per leg (≥ 2), unless ``dx`` is given.
    dx : float, optional
        Sample spacing in x, m: each leg gets round(|Δx|/dx) + 1 samples, so that legs over the
        same x share sample points (branches compare without interpolation).
    s0 : array_like, optional
        Initial friction states (default: the definition's).
    rtol : float
        Relative tolerance of each solve.
    atol : float or array, optional
        Absolute tolerance on the states (default: :func:`simulate_prescribed`'s).

    Returns
    -------
    list of dict
        One per leg: ``t`` (s, from the start of the motion), ``x`` (m), ``v`` (m/s), ``F`` (N)
        and ``states`` (shape (n_states, n)), as :func:`simulate_prescribed` returns them.
    """
    pts = [check_finite("points[]", p) for p in np.atleast_1d(np.asarray(points, float))]
    speed = check_positive("speed", speed)
    if len(pts) < 2 or any(a == b for a, b in zip(pts[:-1], pts[1:])):
        raise ParameterError(f"points must hold >= 2 turning points, consecutive ones different, got {list(pts)!r}")
    if int(n) != n or n < 2:
        raise ParameterError(f"n must be an integer >= 2, got {n!r}")
    if dx is not None:
        dx = check_positive("dx", dx)
    s = None if s0 is None else np.atleast_1d(np.asarray(s0, float))
    legs, t0 = [], 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        v = speed if b > a else -speed
        dur = abs(b - a) / speed
        t = np.linspace(0.0, dur, int(n) if dx is None else max(2, int(round(abs(b - a) / dx)) + 1))
        r = simulate_prescribed(kernel, t, lambda tt, v=v: v, x_of_t=lambda tt, a=a, v=v: a + v * tt, s0=s, rtol=rtol,
                                atol=atol)
        r["x"][-1] = b                       # the turning point itself, not its rounding a + v·dur
        r["t"] = t + t0
        t0 += dur
        s = r["states"][:, -1].copy() if kernel.n_states else None
        legs.append(r)
    return legs


@njit(cache=True)
def _sampled(addr, p, x, v, h, s0, scale, F, S):
    """F[k] at (x[k], v[k], s_k) and S[:, k] = s_k; s_{k+1,i} = s_{k,i} + φ1(J_ii h) h ṡ_i,
    J_ii = ∂ṡ_i/∂s_i."""
    n = s0.shape[0]
    m = max(1, n)
    s = np.zeros(m)
    for i in range(n):
        s[i] = s0[i]
    ds = np.zeros(m)
    d1 = np.zeros(m)
    sp = np.zeros(m)
    for k in range(v.shape[0]):
        F[k] = _f_at(addr, p, 0.0, s, x[k], v[k], ds)
        for i in range(n):
            sp[i] = s[i]
            S[i, k] = s[i]
        for i in range(n):
            e = 1e-4 * max(abs(s[i]), scale[i])
            sp[i] = s[i] + e
            _f_at(addr, p, 0.0, sp, x[k], v[k], d1)
            sp[i] = s[i]
            jh = (d1[i] - ds[i]) / e * h
            phi = np.expm1(jh) / jh if jh != 0.0 else 1.0
            s[i] = s[i] + phi * h * ds[i]
    return s


def sampled_force(kernel, v, dt: float, s0=None, x0: float = 0.0) -> np.ndarray:
    """Friction force (N) of ``kernel`` driven by a sampled velocity ``v`` (m/s) held over each
    interval ``dt`` (s): F_k = F(x_k, v_k, s_k) from ``fr_eval``, then the states advance by the
    exponential update of their linearised derivative,

        s_{k+1,i} = s_{k,i} + (e^{J_ii h} − 1)/J_ii · ṡ_i(s_k),   J_ii = ∂ṡ_i/∂s_i (difference),

    which is unconditionally stable however stiff (σ0 ~ 1e5–1e7 N/m) and exact when each ṡ_i is
    affine in s_i at fixed velocity (:meth:`FrictionKernel.linear_states`; LuGre (2.27):
    z_{k+1} = z∞ + (z_k − z∞) e^{−α|v|h}).  Positions x_k = x0 + h Σ_{j<k} v_j.
    """
    v = np.ascontiguousarray(v, dtype=np.float64)
    h = float(dt)
    n = kernel.n_states
    s = kernel.definition.x0.copy() if s0 is None else np.atleast_1d(np.asarray(s0, float)).copy()
    if s.size != n:
        raise ParameterError(f"s0 has {s.size} entries, the model has {n} states")
    return _sampled_run(kernel, v, h, s, x0)[0]


def sampled_states(kernel, v, dt: float, s0=None, x0: float = 0.0):
    """The friction states of :func:`sampled_force`: (x, S) with the positions x_k (m) and
    S[:, k] = s_k, the states at t_k before the interval's update (shape (n_states, len(v)))."""
    v = np.ascontiguousarray(v, dtype=np.float64)
    n = kernel.n_states
    s = kernel.definition.x0.copy() if s0 is None else np.atleast_1d(np.asarray(s0, float)).copy()
    if s.size != n:
        raise ParameterError(f"s0 has {s.size} entries, the model has {n} states")
    _, x, S = _sampled_run(kernel, v, float(dt), s, x0)
    return x, S


def _sampled_run(kernel, v, h, s, x0):
    n = kernel.n_states
    x = x0 + h * np.concatenate([[0.0], np.cumsum(v[:-1])]) if v.size else np.zeros(0)
    x = np.ascontiguousarray(x)
    F = np.empty(v.size)
    S = np.empty((max(1, n), v.size))
    _sampled(kernel.address("fr_eval"), kernel.p, x, v, h, s, kernel.scale if n else np.ones(1), F, S)
    return F, x, S[:n]


# ============================================================================ the mass
@njit(cache=True, inline="always")
def _programme(t, x, v, prog, tu, uu):
    """u (N) and u̇ (N/s) of u(t, x) = a + b t − k x (+ the linear interpolant of (tu, uu))."""
    u = prog[0] + prog[1] * t - prog[2] * x
    ud = prog[1] - prog[2] * v
    n = tu.shape[0]
    if n > 0:
        u += np.interp(t, tu, uu)
        if n > 1 and tu[0] <= t < tu[n - 1]:
            i = min(max(np.searchsorted(tu, t, side="right") - 1, 0), n - 2)
            ud += (uu[i + 1] - uu[i]) / (tu[i + 1] - tu[i])
    return u, ud


@njit(cache=True)
def mass_rhs(t, y, addr, p, w, prog, tu, uu):
    """ẏ of the mass, y = [x, ẋ, s…], with u(t, x) held in w[W_U] for ``pl_rhs`` at ``addr``."""
    n = y.shape[0]
    yy = np.empty(n)
    yy[:] = y
    u, _ = _programme(t, yy[0], yy[1], prog, tu, uu)
    w[W_U] = u
    dy = np.zeros(n)
    out = np.zeros(NOUT)
    call(addr, t, yy, p, w, dy, out)
    return dy


@njit(cache=True)
def mass_jac(t, y, addr, p, w, prog, tu, uu, scale):
    """∂ẏ/∂y of :func:`mass_rhs` by forward differences (the mode in ``w`` held)."""
    n = y.shape[0]
    f0 = mass_rhs(t, y, addr, p, w, prog, tu, uu)
    J = np.zeros((n, n))
    yy = np.empty(n)
    yy[:] = y
    for j in range(n):
        e = _SQRT_EPS * max(abs(y[j]), scale[j])
        yy[j] = y[j] + e
        f1 = mass_rhs(t, yy, addr, p, w, prog, tu, uu)
        yy[j] = y[j]
        for i in range(n):
            J[i, j] = (f1[i] - f0[i]) / e
    return J


@njit(cache=True)
def _mass_call(t, y, addr, p, w, prog, tu, uu):
    """One call of the kernel at ``addr`` on the mass state ``y`` with the programme's force:
    (copy of y, its derivative, the kernel's outputs, u in N, u̇ in N/s)."""
    n = y.shape[0]
    yy = np.empty(n)
    yy[:] = y
    u, ud = _programme(t, yy[0], yy[1], prog, tu, uu)
    w[W_U] = u
    dy = np.zeros(n)
    out = np.zeros(NOUT)
    call(addr, t, yy, p, w, dy, out)
    return yy, dy, out, u, ud


@njit(cache=True)
def mass_force(t, y, addr, p, w, prog, tu, uu):
    """F (N) on the mass state: ``pl_rhs``'s friction output (while stuck: the force of constraint)."""
    return _mass_call(t, y, addr, p, w, prog, tu, uu)[2][O_F]


@njit(cache=True)
def mass_force_rate(t, y, addr, addr_rate, p, w, prog, tu, uu):
    """Ḟ (N/s) on the mass state: ``fr_rate`` with ẍ from ``pl_rhs`` and u̇ of the programme;
    while stuck Ḟ = u̇ (F = u)."""
    if w[W_STUCK] > 0.5:
        return _programme(t, y[0], y[1], prog, tu, uu)[1]
    yy, dy, out, u, ud = _mass_call(t, y, addr, p, w, prog, tu, uu)
    n = y.shape[0]
    wr = np.zeros(NW)
    wr[W_XM] = yy[0]
    wr[W_VM] = yy[1]
    wr[W_A] = dy[1]
    wr[W_U] = u
    wr[W_UDOT] = ud
    ns = max(1, n - 2)
    s = np.zeros(ns)
    for i in range(n - 2):
        s[i] = yy[2 + i]
    ds = np.zeros(ns)
    call(addr_rate, t, s, p, wr, ds, out)
    return out[0]


@njit(cache=True)
def mass_force_array(t, Y, addr, p, w, prog, tu, uu):
    """F (N) along a trajectory: ``Y`` has shape (n, len(t)); the mode in ``w`` held."""
    out = np.empty(t.shape[0])
    y = np.empty(Y.shape[0])
    for i in range(t.shape[0]):
        for j in range(Y.shape[0]):
            y[j] = Y[j, i]
        out[i] = mass_force(t[i], y, addr, p, w, prog, tu, uu)
    return out


@njit(cache=True)
def mass_events(t, y, addr_ev, p, w, prog, tu, uu):
    """The stick/slip event functions of ``pl_events`` (an event when one falls through 0)."""
    out = _mass_call(t, y, addr_ev, p, w, prog, tu, uu)[2]
    g = np.empty(N_EVENTS)
    for i in range(N_EVENTS):
        g[i] = out[i]
    return g


@njit(cache=True)
def mass_jump(t, y, addr_jump, p, w, prog, tu, uu, ev):
    """Apply ``pl_jump`` for event ``ev`` (stick ↔ slip; ẋ := 0) to y and w in place."""
    u, _ = _programme(t, y[0], y[1], prog, tu, uu)
    w[W_U] = u
    w[W_EVENT] = float(ev)
    scratch = np.zeros(max(NOUT, y.shape[0]))
    call(addr_jump, t, y, p, w, scratch, scratch)


class MassSystem:
    """The mass m ẍ = u(t, x) − F (3.1) with the friction of ``kernel``; y = [x, ẋ, s…].

    Parameters
    ----------
    kernel : FrictionKernel
    m : float
        Mass, kg (> 0).
    a, b, k : float
        Applied force u = a + b t − k x: an offset (N), a ramp rate (N/s), a spring (N/m).
    t_table, u_table : array_like, optional
        Samples of a further force added to u, interpolated linearly in t (s, N) — e.g. a
        measured actuator force.

    Notes
    -----
    The mode (stuck or slipping, and the direction of motion) lives in :attr:`w`, which
    :meth:`solve` switches at every stick/slip event; :meth:`force`, :meth:`force_rate` and the
    right-hand side read it.
    """

    def __init__(self, kernel, m: float = 1.0, a: float = 0.0, b: float = 0.0, k: float = 0.0,
                 t_table=None, u_table=None):
        if not m > 0:
            raise ParameterError(f"mass must be > 0 kg, got {m!r}")
        self.kernel = kernel.with_mass(m)
        self.p = self.kernel.p
        self.prog = np.array([a, b, k], dtype=np.float64)
        if t_table is None:
            self.tu, self.uu = np.zeros(0), np.zeros(0)
        else:
            self.tu = np.ascontiguousarray(t_table, dtype=np.float64)
            self.uu = np.ascontiguousarray(u_table, dtype=np.float64)
        self.addr = self.kernel.address("pl_rhs")
        self.addr_rate = self.kernel.address("fr_rate")
        self.stick = self.kernel.stick
        # the plant kernel integrates |ẋ|, sgn ẋ in their phase form: a sticking model switches
        # stick <-> slip, any other model with them reverses its direction of motion at ẋ = 0
        self.phase = self.kernel.system.phase_pl
        self.events_on = self.stick or self.phase
        self.addr_ev = self.kernel.address("pl_events") if self.events_on else 0
        self.addr_jump = self.kernel.address("pl_jump") if self.events_on else 0
        self.w = np.zeros(NW)
        self.n = 2 + self.kernel.n_states
        self.scale = np.concatenate([[1e-5, 1e-5], self.kernel.scale])
        self.names = ("x", "xd", *self.kernel.definition.state_names)

    def y0(self, x0: float = 0.0, v0: float = 0.0, s0=None) -> np.ndarray:
        """Initial state [x0, v0, s0 (default: the definition's initial values)]."""
        s = self.kernel.definition.x0 if s0 is None else np.atleast_1d(np.asarray(s0, float))
        if s.size != self.n - 2:
            raise ParameterError(f"s0 has {s.size} entries, the model has {self.n - 2} states")
        return np.concatenate([[float(x0), float(v0)], s]).astype(np.float64)

    def u(self, t, x=0.0, v=0.0) -> float:
        """Applied force u(t, x) in N."""
        return float(_programme(float(t), float(x), float(v), self.prog, self.tu, self.uu)[0])

    def rhs(self, t, y):
        return mass_rhs(t, y, self.addr, self.p, self.w, self.prog, self.tu, self.uu)

    def jac(self, t, y):
        return mass_jac(t, y, self.addr, self.p, self.w, self.prog, self.tu, self.uu, self.scale)

    def force(self, t, y, w=None) -> float:
        """F (N) at (t, y) in the current mode (or the mode ``w`` of a segment)."""
        return mass_force(t, y, self.addr, self.p, self.w if w is None else w.copy(), self.prog, self.tu, self.uu)

    def force_rate(self, t, y, w=None) -> float:
        """Ḟ (N/s) at (t, y) in the current mode (or ``w``)."""
        return mass_force_rate(t, y, self.addr, self.addr_rate, self.p, self.w if w is None else w.copy(),
                               self.prog, self.tu, self.uu)

    def forces(self, t, Y, w=None) -> np.ndarray:
        """F (N) at times ``t`` for states ``Y`` of shape (n, len(t)), in one mode."""
        return mass_force_array(np.ascontiguousarray(t, dtype=np.float64), np.ascontiguousarray(Y, dtype=np.float64),
                                self.addr, self.p, (self.w if w is None else w).copy(), self.prog, self.tu, self.uu)

    def _jump(self, t, y, ev):
        mass_jump(t, y, self.addr_jump, self.p, self.w, self.prog, self.tu, self.uu, ev)

    def solve(self, t_span, y0, *, rtol: float, atol, max_step=np.inf, events=(), max_switches: int = 100_000):
        """Integrate from ``t_span[0]`` to ``t_span[1]`` with Radau (dense output), switching
        stick ↔ slip at the events of a sticking model.

        ``events`` are functions g(t, y) as for :func:`scipy.integrate.solve_ivp` (``terminal``,
        ``direction``); a terminal one ends the solve.  Returns a :class:`MassSolution`.

        Raises
        ------
        DivergenceError
            A state became non-finite, or the stepper failed.
        SolverError
            More than ``max_switches`` stick/slip switches (a chattering mode).
        """
        t0, t1 = float(t_span[0]), float(t_span[1])
        y = np.array(y0, dtype=np.float64)
        self.w[:] = 0.0
        self.w[W_DIR] = float(np.sign(y[1]))
        if self.stick and y[1] == 0.0:
            self._jump(t0, y, 0)              # at rest: stuck, or slipping in the push's direction
        elif self.phase and y[1] == 0.0:      # at rest: the direction of the initial acceleration
            self.w[W_DIR] = 1.0 if self.rhs(t0, y)[1] >= 0.0 else -1.0
        user = list(events or ())
        stick_ev = []
        if self.events_on:
            for i in range(N_EVENTS):
                def g(t, yy, i=i):
                    return mass_events(t, yy, self.addr_ev, self.p, self.w, self.prog, self.tu, self.uu)[i]
                g.terminal, g.direction = True, -1
                stick_ev.append(g)
        res = MassSolution(self, len(user))
        n_sw = 0
        while True:
            sol = solve_ivp(self.rhs, (t0, t1), y, method="Radau", jac=self.jac, rtol=rtol, atol=atol,
                            max_step=max_step, events=(user + stick_ev) or None, dense_output=True)
            _check(sol, self.names)
            res._add(sol, self.w.copy())
            if sol.status != 1:
                break
            te = sol.t[-1]
            fired = [i for i, ev in enumerate(user + stick_ev)
                     if getattr(ev, "terminal", False) and sol.t_events[i].size and sol.t_events[i][-1] == te]
            if any(i < len(user) for i in fired):
                res.stopped = True
                break
            n_sw += 1
            if n_sw > max_switches:
                raise SolverError(te, n_sw, f"more than {max_switches} stick/slip switches",
                                  "the mode chatters: loosen rtol or check the force programme")
            k = fired[0] - len(user)
            y = sol.y_events[fired[0]][-1].copy()
            f_before = self.force(te, y)
            stuck_before = self.w[W_STUCK] > 0.5
            self._jump(te, y, k)
            res.switches.append((float(te), f_before, self.force(te, y), bool(stuck_before), bool(self.w[W_STUCK] > 0.5)))
            t0 = te
        return res


class MassSolution:
    """The solution of :meth:`MassSystem.solve`: mode-wise segments with dense output.

    Attributes
    ----------
    t, y : float, ndarray
        Final time (s) and state.
    t_events, y_events : lists
        Per user event: the times and states at which it occurred (all segments).
    switches : list of tuple
        ``(t, F before, F after, stuck before, stuck after)`` per stick/slip switch.
    stopped : bool
        True when a terminal user event ended the solve.
    """

    def __init__(self, system: MassSystem, n_events: int):
        self.system = system
        self.segments = []
        self.t_events = [np.zeros(0) for _ in range(n_events)]
        self.y_events = [np.zeros((0, system.n)) for _ in range(n_events)]
        self.switches = []
        self.stopped = False
        self.nfev = 0

    def _add(self, sol, w):
        self.segments.append((float(sol.t[0]), float(sol.t[-1]), sol, w))
        self.nfev += sol.nfev
        for i in range(len(self.t_events)):
            if sol.t_events is not None and sol.t_events[i].size:
                self.t_events[i] = np.concatenate([self.t_events[i], sol.t_events[i]])
                self.y_events[i] = np.concatenate([self.y_events[i], sol.y_events[i]])
        self.t = float(sol.t[-1])
        self.y = sol.y[:, -1].copy()

    def _segment_index(self, t):
        ends = np.array([s[1] for s in self.segments])
        return np.minimum(np.searchsorted(ends, t, side="left"), len(self.segments) - 1)

    def sol(self, t):
        """State at time(s) ``t`` (shape (n,) or (n, len(t))) from the segments' dense output."""
        tt = np.atleast_1d(np.asarray(t, float))
        out = np.empty((self.system.n, tt.size))
        idx = self._segment_index(tt)
        for j in np.unique(idx):
            sel = idx == j
            out[:, sel] = self.segments[j][2].sol(tt[sel])
        return out if np.ndim(t) else out[:, 0]

    def forces(self, t) -> np.ndarray:
        """F (N) at times ``t``, each in the mode of its segment."""
        tt = np.atleast_1d(np.asarray(t, float))
        out = np.empty(tt.size)
        idx = self._segment_index(tt)
        for j in np.unique(idx):
            sel = idx == j
            out[sel] = self.system.forces(tt[sel], self.segments[j][2].sol(tt[sel]), self.segments[j][3])
        return out

    def mode(self, t):
        """The mode vector w of the segment holding time ``t``."""
        return self.segments[int(self._segment_index(np.atleast_1d(float(t)))[0])][3]


def _check(sol, names):
    """DivergenceError if the solve failed or a state became non-finite."""
    bad = ~np.isfinite(sol.y)
    if bad.any():
        i_state, i_step = np.argwhere(bad)[0]
        t_ok = sol.t[max(i_step - 1, 0)]
        raise DivergenceError(t_ok, int(i_step), names[i_state], float(sol.y[i_state, i_step]))
    if sol.status < 0:
        last = sol.y[:, -1] if sol.y.size else np.zeros(len(names))
        raise DivergenceError(sol.t[-1] if sol.t.size else float("nan"), sol.t.size, f"solver ({sol.message})",
                              float("nan"), dict(zip(names, last)))
