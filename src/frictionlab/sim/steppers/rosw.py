"""ROS34PW2, a 4-stage Rosenbrock-W method (Rang & Angermann, BIT 45, 2005).

Order 3 for *any* approximation W of the Jacobian, embedded order 2, L-stable with the exact
Jacobian, stiffly accurate.  W = I − hγJ is built from the Jacobian of the **stiff block** S
only (:func:`frictionlab.sim.steppers.linalg.fd_jacobian`); every other state is advanced
explicitly within the same stages.  Because a W-method keeps its order with an inexact Jacobian,
dropping the non-stiff columns and the explicit time dependence costs no order.  Stage equations
(autonomous form)::

    (I − hγJ) k_i = h f(t + α_i h, y + Σ_j α_ij k_j) + h J Σ_j γ_ij k_j,   y₁ = y + Σ b_i k_i

The embedded estimate Σ (b_i − b̂_i) k_i is filtered through W⁻¹ as Radau5 filters its own.
Steps are error-controlled (:func:`error_norm`, :func:`step_factor`) or fixed; the driver
(:func:`frictionlab.sim.steppers.driver.integrate_grid`) ends them on the output grid, locates
events and reuses the Jacobian over ``jac_every`` steps.

>>> wk = make_work(n, ns)                                            # doctest: +SKIP
>>> u0 = step(fns, t, y, h, n, S, scale, p, w, wk, out, True, True)  # y₁ in wk.ynew, error in wk.err
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from ... import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..ffi import F_RHS, NOUT, OUT_TV, call
from .linalg import fd_jacobian, lu_factor, lu_solve, scaled_rms

# ROS34PW2 tableau (Rang & Angermann 2005), standard Rosenbrock form.
GAMMA = 0.435866521508459
A_TAB = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [0.87173304301691801, 0.0, 0.0, 0.0],
    [0.84457060015369423, -0.11299064236484185, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
])
G_TAB = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [-0.87173304301691801, 0.0, 0.0, 0.0],
    [-0.90338057013044082, 0.054180672388095326, 0.0, 0.0],
    [0.24212380706095346, -1.2232505839045147, 0.54526025533510214, 0.0],
])
ALPHA_SUM = A_TAB.sum(axis=1)
B_TAB = np.array([0.24212380706095346, -1.2232505839045147, 1.5452602553351020, 0.435866521508459])
BHAT_TAB = np.array([0.37810903145819369, -0.096042292212423178, 0.5, 0.2179332607542295])
E_TAB = B_TAB - BHAT_TAB

#: the work arrays of one integration: stages K, scratch ys/f/g/rs, f0 = f(t, y), the Jacobian
#: block J and W = I − hγJ with its pivots, the step's end ynew and error err, wmeta = [h of W's
#: LU], the event functions g0/g1 at the step's ends, and ysave (the event locator's best step)
Work = namedtuple("Work", "K ys f f0 J W piv g rs ynew err wmeta g0 g1 ysave")


def make_work(n: int, ns: int) -> Work:
    """Work arrays for n states with an ns-state stiff block."""
    return Work(np.zeros((4, n)), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros((ns, ns)),
                np.zeros((ns, ns)), np.zeros(ns, dtype=np.int64), np.zeros(n), np.zeros(ns),
                np.zeros(n), np.zeros(n), np.array([-1.0]), np.zeros(NOUT), np.zeros(NOUT), np.zeros(n))


@njit(cache=True, _nrt=False)
def step(fns, t, y, h, n, S, scale, p, w, wk, out, need_err, newjac):
    """One step of size h from (t, y) into wk.ynew (and the error estimate into wk.err if
    ``need_err``).  Returns out[OUT_TV] of f(t, y).  With ``newjac`` false the previous Jacobian
    block is reused (a W-method keeps its order)."""
    K, ys, f, f0, J, W, piv, g, rs, ynew, err = wk.K, wk.ys, wk.f, wk.f0, wk.J, wk.W, wk.piv, wk.g, wk.rs, wk.ynew, wk.err
    ns = S.shape[0]
    call(fns[F_RHS], t, y, p, w, f0, out)
    u0 = out[OUT_TV]
    if newjac:
        fd_jacobian(fns, t, y, f0, n, S, scale, p, w, J, ys, f, out)
    if newjac or wk.wmeta[0] != h:  # W = I − hγJ and its LU are reused while J and h are
        for ii in range(ns):
            for jj in range(ns):
                W[ii, jj] = -h * GAMMA * J[ii, jj]
            W[ii, ii] += 1.0
        lu_factor(W, ns, piv, False)
        wk.wmeta[0] = h
    for stg in range(4):
        if stg == 0:
            for i in range(n):
                K[0, i] = h * f0[i]
        else:
            for i in range(n):
                s = y[i]
                gi = 0.0
                for j in range(stg):
                    s += A_TAB[stg, j] * K[j, i]
                    gi += G_TAB[stg, j] * K[j, i]
                ys[i] = s
                g[i] = gi
            call(fns[F_RHS], t + ALPHA_SUM[stg] * h, ys, p, w, f, out)
            for i in range(n):
                K[stg, i] = h * f[i]
            for ii in range(ns):
                s = 0.0
                for jj in range(ns):
                    s += J[ii, jj] * g[S[jj]]
                K[stg, S[ii]] += h * s
        for ii in range(ns):
            rs[ii] = K[stg, S[ii]]
        lu_solve(W, ns, piv, rs, False)
        for ii in range(ns):
            K[stg, S[ii]] = rs[ii]
    for i in range(n):
        s = y[i]
        for stg in range(4):
            s += B_TAB[stg] * K[stg, i]
        ynew[i] = s
    if need_err:
        for i in range(n):
            e = 0.0
            for stg in range(4):
                e += E_TAB[stg] * K[stg, i]
            err[i] = e
        # filter the estimate through W⁻¹ (as Radau5 does): the embedded method is not
        # L-stable, so without this its stiff components report the damped fast modes as error
        for ii in range(ns):
            rs[ii] = err[S[ii]]
        lu_solve(W, ns, piv, rs, False)
        for ii in range(ns):
            err[S[ii]] = rs[ii]
    out[OUT_TV] = u0
    return u0


@njit(cache=True, _nrt=False)
def error_norm(wk, y, n, rtol, atol):
    """RMS of the step's error estimate relative to atol + rtol max(|y_i|, |y₁_i|)
    (:func:`~.linalg.scaled_rms`)."""
    return scaled_rms(wk.err, y, wk.ynew, n, rtol, atol)


@njit(cache=True, _nrt=False)
def step_factor(en):
    """The next step over this one for the error norm ``en`` (order-3 controller, factor in
    [0.2, 5])."""
    fac = 0.9 * en ** (-1.0 / 3.0) if en > 0 else 5.0
    return min(5.0, max(0.2, fac))


# ---- the event locator's trials (frictionlab.sim.steppers.driver.locate) ---------------------
@njit(cache=True, _nrt=False)
def trial(fns, t, y, c, n, S, scale, p, w, wk, out):
    """A step of size c with the step's Jacobian (no error estimate) into wk.ynew."""
    step(fns, t, y, c, n, S, scale, p, w, wk, out, False, False)


@njit(cache=True, _nrt=False)
def trial_keep(wk, n):
    """The step in wk.ynew (the full step, or a trial that ended past the crossing) is the best
    post-crossing step so far."""
    for i in range(n):
        wk.ysave[i] = wk.ynew[i]


@njit(cache=True, _nrt=False)
def trial_end(wk, n):
    """Leave the best post-crossing step in wk.ynew."""
    for i in range(n):
        wk.ynew[i] = wk.ysave[i]
