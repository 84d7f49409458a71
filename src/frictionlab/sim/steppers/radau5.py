"""Radau IIA of order 5 (3 stages) with simplified Newton iterations and a C¹ dense output.

The algorithm of Hairer & Wanner, *Solving ODEs II*, Sec. IV.8 (the code RADAU5): the
collocation system is solved by simplified Newton iterations in the eigen-basis of the Butcher
matrix (one real and one complex linear system per iteration, :func:`factor`, :func:`newton`),
the error is estimated with the embedded third-order formula filtered through (γ0/h − J)⁻¹
(:func:`attempt`, (8.19)–(8.20)), and the step is chosen by the predictive (Gustafsson)
controller (:func:`predict`).  The Jacobian (:func:`jacobian`) is that of the stiff block S
(all states for small systems, else the plant and the declared stiff states); outside S the
Newton matrix is the identity scaled by μ/h, i.e. those states are iterated as a fixed point —
the partial-Jacobian idea of :mod:`~frictionlab.sim.steppers.rosw`.  The Jacobian is kept across
steps and refreshed when the iteration converges slowly or fails; after a slow two-iteration
step it is refreshed at once while kept Jacobians have mostly failed after such steps (a running
estimate, ``stale_rate``), and after a Newton failure with a fresh Jacobian the next steps are
held below the failed one (``hold_frac``, ``hold_steps``).  docs/engine.md gives the reasons and
the measurements behind each rule.

Unlike the Rosenbrock method, Radau IIA has stage order 3 and does not suffer the order
reduction that makes ROS34PW2 take tiny steps on the LuGre closed loops.

Output between the step's ends comes from :func:`dense_c1`: the collocation polynomial plus the
step's start derivative as a fourth node (interior error O(h⁵) instead of O(h⁴) on the non-stiff
components; the stiff ones, |h J_ii| ≥ 1, keep the collocation polynomial, :func:`c1_mask`).

The step loop itself — attempts, events, output grid, stiffness switching — is the driver's
(:func:`frictionlab.sim.steppers.driver.integrate_dense`); this module holds the method:

>>> rs = make_state(n, ns)                                                   # doctest: +SKIP
>>> code, n_iter, rate, en, safety = attempt(fns, t, y, h, n, S, p, w, rs, out, st, rtol, atol, tol, False)
>>> recompute, fac = accepted(rs, n, n_iter, rate, en, safety, h, h)        # then y₁ = rs.ynew
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from ... import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..ffi import F_RHS, NOUT, OUT_TV, call
from .linalg import fd_jacobian, lu_factor, lu_solve, spectral_radius
from .stats import ST_JACOBIANS, ST_LU, ST_NEWTON_RHS

# ---- constants of the 3-stage Radau IIA method (computed, not typed in) ---------------------
_S6 = 6.0 ** 0.5
C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
A = np.array([
    [(88.0 - 7.0 * _S6) / 360.0, (296.0 - 169.0 * _S6) / 1800.0, (-2.0 + 3.0 * _S6) / 225.0],
    [(296.0 + 169.0 * _S6) / 1800.0, (88.0 + 7.0 * _S6) / 360.0, (-2.0 - 3.0 * _S6) / 225.0],
    [(16.0 - _S6) / 36.0, (16.0 + _S6) / 36.0, 1.0 / 9.0],
])


def _transform():
    lam, vec = np.linalg.eig(np.linalg.inv(A))
    ir = int(np.argmin(np.abs(lam.imag)))
    # with T = [v_r, Re v, Im v] for the eigenvector v of λ (Im λ > 0), the transformed block
    # acts on W1 + iW2 as multiplication by conj(λ)
    ic = [i for i in range(3) if i != ir and lam[i].imag > 0][0]
    v_r = vec[:, ir].real / vec[2, ir].real
    v_c = vec[:, ic] / vec[2, ic]
    T = np.column_stack([v_r, v_c.real, v_c.imag])
    return lam[ir].real, np.conj(lam[ic]), T, np.linalg.inv(T)


MU_REAL, MU_COMPLEX, T, TI = _transform()
MU_C_RE, MU_C_IM = MU_COMPLEX.real, MU_COMPLEX.imag
# embedded error estimate (Hairer & Wanner IV.8, (8.19)–(8.20)) for γ0 = MU_REAL
E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
# collocation polynomial: y(t + x h) = y + Σ_k Q_k x^k with Q = Zᵀ P
P = np.array([
    [13.0 / 3.0 + 7.0 * _S6 / 3.0, -23.0 / 3.0 - 22.0 * _S6 / 3.0, 10.0 / 3.0 + 5.0 * _S6],
    [13.0 / 3.0 - 7.0 * _S6 / 3.0, -23.0 / 3.0 + 22.0 * _S6 / 3.0, 10.0 / 3.0 - 5.0 * _S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0],
])
NEWTON_MAXITER = 6
#: a two-iteration Newton step contracting slower than this may leave a Jacobian that fails on
#: the next step; it is refreshed at once while such steps mostly did (docs/engine.md)
JAC_STALE_RATE = 0.4
#: of the refreshes the estimate asks for, every this-many-th is skipped to keep measuring
STALE_PROBE_EVERY = 4
#: after a Newton failure with a fresh Jacobian at step h_f, the next HOLD_STEPS accepted steps
#: stay ≤ HOLD_FRAC · h_f (released by the driver at a switch to DOPRI5 or an event)
HOLD_FRAC = 0.85
HOLD_STEPS = 20.0

# ---- outcomes of the Newton iteration in :func:`attempt` -------------------------------------
NEWTON_OK, NEWTON_STALE, NEWTON_FAILED = 0, 1, 2

#: the method's arrays: Jacobian block J; the LU pair Mr (real), Mc (complex) with pivots; stage
#: increments Z, the previous step's Zprev (Newton predictor), the transformed W and the stage
#: derivatives F; f0 = f(t, y); scratch ytmp, ftmp, br, bc, rs, cs; the step's end ynew and error
#: err; isc, the Newton norm's scales; ``meta`` (slots M_*); Zsave, Zbest for the event locator
State = namedtuple("State", "J Mr Mc pivr pivc Z Zprev W F f0 ytmp ftmp ynew err br bc rs cs isc meta "
                            "Zsave Zbest")
# meta slots
(M_HAVE_J, M_J_CURRENT, M_LU_H, M_HAVE_PREV, M_H_PREV, M_H_OLD, M_ERR_OLD, M_NEWTON_CAP, M_RHO_ON, M_RHO,
 M_DNORM, M_STALE_RATE, M_STALE_P, M_STALE_N, M_STALE_PENDING, M_HOLD_FRAC, M_HOLD_STEPS, M_FAIL_H,
 M_HOLD, N_META) = range(20)


def make_state(n: int, ns: int, rho: bool = False, stale_rate: float = JAC_STALE_RATE,
               hold_frac: float = HOLD_FRAC, hold_steps: float = HOLD_STEPS) -> State:
    """The arrays of the method for n states with an ns-state Jacobian block.

    ``meta`` = [have J, J current, LU step (−1 invalid), have prev, h_prev, h_old (error
    control), err_old, Newton-limited step cap, estimate ρ(J) (``rho``), ρ(J), Newton norm of
    the first iteration, ``stale_rate``, the estimated share of kept Jacobians that failed after
    a slow step, such slow steps counted, a kept Jacobian awaiting its verdict, ``hold_frac``,
    ``hold_steps``, the step of the last Newton failure, held steps left].

    ``rho``: estimate the spectral radius of each new Jacobian (:func:`jacobian`; the driver's
    stiffness switching reads it).  ``stale_rate``: the contraction above which a two-iteration
    step may refresh the Jacobian; ``np.inf`` turns the refresh off.  ``hold_frac``,
    ``hold_steps``: the hold below a Newton failure; ``hold_steps = 0`` turns it off.  Both off:
    the stepper of before issue 11's fourth session (docs/engine.md).
    """
    meta = np.zeros(N_META)
    meta[M_LU_H] = meta[M_H_OLD] = meta[M_ERR_OLD] = -1.0
    meta[M_RHO_ON] = float(rho)
    meta[M_RHO] = np.inf
    meta[M_STALE_RATE] = stale_rate
    meta[M_HOLD_FRAC] = hold_frac
    meta[M_HOLD_STEPS] = hold_steps
    return State(np.zeros((ns, ns)), np.zeros((ns, ns)), np.zeros((ns, ns), dtype=np.complex128),
                 np.zeros(ns, dtype=np.int64), np.zeros(ns, dtype=np.int64), np.zeros((3, n)),
                 np.zeros((3, n)), np.zeros((3, n)), np.zeros((3, n)), np.zeros(n), np.zeros(n),
                 np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.complex128),
                 np.zeros(ns), np.zeros(ns, dtype=np.complex128), np.zeros(n), meta,
                 np.zeros((3, n)), np.zeros((3, n)))


@njit(cache=True, _nrt=False)
def newton_tol(rtol):
    """The Newton iteration's stopping tolerance for ``rtol`` (RADAU5's FNEWT)."""
    return max(10.0 * 2.220446049250313e-16 / rtol, min(0.03, rtol ** 0.5))


@njit(cache=True, _nrt=False)
def jacobian(fns, t, y, n, S, scale, p, w, f0, J, ytmp, ftmp, meta, out, st):
    """A fresh Jacobian block at (t, y) (f0 = f(t, y)), marked current; the LU is invalidated
    and, when asked (``M_RHO_ON``), ρ(J) estimated.  out[OUT_TV] is left as it was."""
    st[ST_JACOBIANS] += 1
    u0 = out[OUT_TV]
    fd_jacobian(fns, t, y, f0, n, S, scale, p, w, J, ytmp, ftmp, out)
    out[OUT_TV] = u0
    if meta[M_RHO_ON] > 0.5:
        meta[M_RHO] = spectral_radius(J, S.shape[0], ytmp, ftmp)
    meta[M_HAVE_J] = 1.0
    meta[M_J_CURRENT] = 1.0
    meta[M_LU_H] = -1.0


@njit(cache=True, _nrt=False)
def forget(meta):
    """After a mode switch or on entering the method: a fresh Jacobian before the next step and
    no extrapolation of the previous step across the switch."""
    meta[M_HAVE_J] = 0.0
    meta[M_HAVE_PREV] = 0.0


@njit(cache=True, _nrt=False)
def restart(meta):
    """On entering the method after another one ran: as :func:`forget`, and no error history
    for the step controller."""
    forget(meta)
    meta[M_H_OLD] = -1.0


@njit(cache=True, _nrt=False)
def keep_jacobian(meta):
    """The next step reuses this Jacobian (no longer current: a Newton failure refreshes it)."""
    meta[M_J_CURRENT] = 0.0


@njit(cache=True, _nrt=False)
def factor(J, Mr, Mc, pivr, pivc, meta, ns, hh, st):
    """Mr = μr/h − J and Mc = μc/h − J, LU-factorised (μ the eigenvalues of A⁻¹).

    :func:`~frictionlab.sim.steppers.linalg.lu_factor` with ``recip``: reciprocal pivots on the
    diagonal, |re| + |im| pivoting; the pair takes 0.56 µs against 1.26 µs for the general form
    (9×9, the Jacobian pattern of ``paper/lugre-1``)."""
    mr = MU_REAL / hh
    mc = complex(MU_C_RE / hh, MU_C_IM / hh)
    for ii in range(ns):
        for jj in range(ns):
            Mr[ii, jj] = -J[ii, jj]
            Mc[ii, jj] = -J[ii, jj]
        Mr[ii, ii] += mr
        Mc[ii, ii] += mc
    lu_factor(Mr, ns, pivr, True)
    lu_factor(Mc, ns, pivc, True)
    meta[M_LU_H] = hh
    st[ST_LU] += 1


@njit(cache=True, _nrt=False)
def newton(fns, t, y, hh, n, S, p, w, rs, out, st, rtol, atol, newton_tol):
    """Simplified Newton iterations for the collocation system of one step of size hh from
    (t, y), starting from the extrapolated previous polynomial. Z holds the stage increments.
    Returns (converged, iterations, contraction rate)."""
    Z, Zprev, W, F, ytmp, ftmp, br, bc, err, ynew, meta = (rs.Z, rs.Zprev, rs.W, rs.F, rs.ytmp, rs.ftmp,
                                                           rs.br, rs.bc, rs.err, rs.ynew, rs.meta)
    ns = S.shape[0]
    # Newton predictor: extrapolate the previous collocation polynomial
    if meta[M_HAVE_PREV] > 0.5:
        hold = meta[M_H_PREV]
        for j in range(3):
            x = 1.0 + C[j] * hh / hold
            for i in range(n):
                q1 = Zprev[0, i] * P[0, 0] + Zprev[1, i] * P[1, 0] + Zprev[2, i] * P[2, 0]
                q2 = Zprev[0, i] * P[0, 1] + Zprev[1, i] * P[1, 1] + Zprev[2, i] * P[2, 1]
                q3 = Zprev[0, i] * P[0, 2] + Zprev[1, i] * P[1, 2] + Zprev[2, i] * P[2, 2]
                Z[j, i] = q1 * x + q2 * x * x + q3 * x * x * x - Zprev[2, i]
    else:
        for j in range(3):
            for i in range(n):
                Z[j, i] = 0.0
    for j in range(3):
        for i in range(n):
            W[j, i] = TI[j, 0] * Z[0, i] + TI[j, 1] * Z[1, i] + TI[j, 2] * Z[2, i]
    converged = False
    rate = 1.0
    dnorm_old = -1.0
    n_iter = 0
    finite = True
    for i in range(n):      # the Newton norm's scales atol + rtol |y_i|, fixed over the step
        rs.isc[i] = atol + rtol * abs(y[i])
    for k in range(NEWTON_MAXITER):
        n_iter = k + 1
        st[ST_NEWTON_RHS] += 3
        for j in range(3):
            for i in range(n):
                ytmp[i] = y[i] + Z[j, i]
            call(fns[F_RHS], t + C[j] * hh, ytmp, p, w, ftmp, out)
            for i in range(n):
                F[j, i] = ftmp[i]
                if not np.isfinite(ftmp[i]):
                    finite = False
        if not finite:
            break
        mr = MU_REAL / hh
        mcr = MU_C_RE / hh
        mci = MU_C_IM / hh
        den = complex(mcr, mci)
        acc = 0.0
        full = ns == n
        for i in range(n):
            fr = TI[0, 0] * F[0, i] + TI[0, 1] * F[1, i] + TI[0, 2] * F[2, i] - mr * W[0, i]
            fc_re = TI[1, 0] * F[0, i] + TI[1, 1] * F[1, i] + TI[1, 2] * F[2, i]
            fc_im = TI[2, 0] * F[0, i] + TI[2, 1] * F[1, i] + TI[2, 2] * F[2, i]
            # − μc/h · (W1 + i W2)
            g_re = fc_re - (mcr * W[1, i] - mci * W[2, i])
            g_im = fc_im - (mcr * W[2, i] + mci * W[1, i])
            if not full:   # rows outside the block: divide by the diagonal (a fixed point)
                br[i] = fr / mr
                bc[i] = complex(g_re, g_im) / den
            ftmp[i] = fr
            err[i] = g_re
            ynew[i] = g_im
        # rows of the block: solve the two linear systems
        rr, cc = rs.rs, rs.cs
        for ii in range(ns):
            rr[ii] = ftmp[S[ii]]
            cc[ii] = complex(err[S[ii]], ynew[S[ii]])
        lu_solve(rs.Mr, ns, rs.pivr, rr, True)
        lu_solve(rs.Mc, ns, rs.pivc, cc, True)
        for ii in range(ns):
            br[S[ii]] = rr[ii]
            bc[S[ii]] = cc[ii]
        for i in range(n):
            sc = rs.isc[i]
            a = br[i] / sc
            b = bc[i].real / sc
            c = bc[i].imag / sc
            acc += a * a + b * b + c * c
        dnorm = np.sqrt(acc / (3 * n))
        if k == 0:
            meta[M_DNORM] = dnorm
        if dnorm_old >= 0.0:
            rate = dnorm / dnorm_old
            if rate >= 1.0 or rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dnorm > newton_tol:
                break
        for i in range(n):
            W[0, i] += br[i]
            W[1, i] += bc[i].real
            W[2, i] += bc[i].imag
        for j in range(3):
            for i in range(n):
                Z[j, i] = T[j, 0] * W[0, i] + T[j, 1] * W[1, i] + T[j, 2] * W[2, i]
        if dnorm == 0.0 or (dnorm_old >= 0.0 and rate / (1.0 - rate) * dnorm < newton_tol):
            converged = True
            break
        dnorm_old = dnorm
    return converged, n_iter, rate


@njit(cache=True, _nrt=False)
def _err_norm(err, b, y, ynew, n, S, Mr, pivr, rs, hh, rtol, atol):
    ns = S.shape[0]
    mr = MU_REAL / hh
    for i in range(n):
        err[i] = b[i] / mr
    for ii in range(ns):
        rs[ii] = b[S[ii]]
    lu_solve(Mr, ns, pivr, rs, True)
    for ii in range(ns):
        err[S[ii]] = rs[ii]
    acc = 0.0
    for i in range(n):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        q = err[i] / sc
        acc += q * q
    return np.sqrt(acc / n)


@njit(cache=True, _nrt=False)
def attempt(fns, t, y, hh, n, S, p, w, rs, out, st, rtol, atol, newton_tol, rejected):
    """Try one step of size hh from (t, y) (f(t, y) in rs.f0): the LU pair if h changed, the
    Newton iteration and, when it converged, the error estimate (H&W IV.8, the stabilised one
    after a rejection, p. 128).  The step's end is rs.ynew.

    Returns (outcome, iterations, contraction, error norm, safety factor): outcome
    NEWTON_OK (the error norm is then set), NEWTON_STALE (no convergence with a kept Jacobian:
    refresh it and retry) or NEWTON_FAILED (no convergence with a fresh one)."""
    Z, f0, ytmp, ftmp, ynew, err, br, meta = rs.Z, rs.f0, rs.ytmp, rs.ftmp, rs.ynew, rs.err, rs.br, rs.meta
    if meta[M_LU_H] != hh:
        factor(rs.J, rs.Mr, rs.Mc, rs.pivr, rs.pivc, meta, S.shape[0], hh, st)
    converged, n_iter, rate = newton(fns, t, y, hh, n, S, p, w, rs, out, st, rtol, atol, newton_tol)
    if meta[M_STALE_PENDING] > 0.5:   # a kept Jacobian after a slow step: did it serve?
        meta[M_STALE_PENDING] = 0.0
        if meta[M_J_CURRENT] < 0.5:
            meta[M_STALE_P] = 0.75 * meta[M_STALE_P] + (0.0 if converged else 0.25)
    if not converged:
        return (NEWTON_STALE if meta[M_J_CURRENT] < 0.5 else NEWTON_FAILED), n_iter, rate, -1.0, 0.0
    # error estimate: (μr/h − J)⁻¹ (f0 + Σ E_j Z_j / h)
    for i in range(n):
        ynew[i] = y[i] + Z[2, i]
        ze = (E[0] * Z[0, i] + E[1] * Z[1, i] + E[2] * Z[2, i]) / hh
        err[i] = f0[i] + ze
        br[i] = err[i]
    en = _err_norm(err, br, y, ynew, n, S, rs.Mr, rs.pivr, rs.rs, hh, rtol, atol)
    if rejected and en > 1.0:  # stabilised estimate (H&W IV.8, p. 128)
        for i in range(n):
            ytmp[i] = y[i] + err[i]
        call(fns[F_RHS], t, ytmp, p, w, ftmp, out)
        for i in range(n):
            ze = (E[0] * Z[0, i] + E[1] * Z[1, i] + E[2] * Z[2, i]) / hh
            br[i] = ftmp[i] + ze
        en = _err_norm(err, br, y, ynew, n, S, rs.Mr, rs.pivr, rs.rs, hh, rtol, atol)
    safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
    if not np.isfinite(en):
        en = 1e10
    return NEWTON_OK, n_iter, rate, en, safety


@njit(cache=True, _nrt=False)
def newton_failed(meta, hh):
    """The step after a Newton failure with a fresh Jacobian at hh: halved, then held below hh
    and grown by at most 20 % per step (``M_NEWTON_CAP``)."""
    meta[M_FAIL_H] = hh
    meta[M_HOLD] = meta[M_HOLD_STEPS]
    hh *= 0.5
    meta[M_LU_H] = -1.0
    meta[M_NEWTON_CAP] = hh  # Newton-limited: do not grow past this step for a while
    return hh


@njit(cache=True, _nrt=False)
def error_rejected(meta, hh, en, safety):
    """The step after one of size hh failed the error test with norm en."""
    fac = predict(hh, meta[M_H_OLD], en, meta[M_ERR_OLD])
    hh *= max(0.2, safety * fac)
    meta[M_LU_H] = -1.0
    return hh


@njit(cache=True, _nrt=False)
def predict(h, h_old, en, en_old):
    """The predictive (Gustafsson) step factor from this and the last accepted step."""
    if en_old <= 0.0 or h_old <= 0.0 or en == 0.0:
        mult = 1.0
    else:
        mult = h / h_old * (en_old / en) ** 0.25
    if en == 0.0:
        return 10.0
    return min(1.0, mult) * en ** -0.25


@njit(cache=True, _nrt=False)
def accepted(rs, n, n_iter, rate, en, safety, h_try, hh):
    """Book-keeping of an accepted step that passed the error test at h_try and ends at hh
    (≤ h_try when an event ended it): the Newton predictor and the error history, and whether
    the Jacobian is to be refreshed.  Returns (refresh the Jacobian, step factor)."""
    meta = rs.meta
    recompute = n_iter > 2 and rate > 1e-3
    if not recompute and rate > meta[M_STALE_RATE]:
        meta[M_STALE_N] += 1.0
        if meta[M_STALE_P] > 0.5 and meta[M_STALE_N] % STALE_PROBE_EVERY != 0.0:
            recompute = True
        else:
            meta[M_STALE_PENDING] = 1.0
    fac = predict(h_try, meta[M_H_OLD], en, meta[M_ERR_OLD])
    fac = min(10.0, safety * fac)
    meta[M_H_OLD] = h_try
    meta[M_ERR_OLD] = en
    for j in range(3):
        for i in range(n):
            rs.Zprev[j, i] = rs.Z[j, i]
    meta[M_HAVE_PREV] = 1.0
    meta[M_H_PREV] = hh
    return recompute, fac


@njit(cache=True, _nrt=False)
def after_event(meta):
    """The solution has a kink at the step's end: no extrapolation across it, no hold."""
    meta[M_HAVE_PREV] = 0.0
    meta[M_HOLD] = 0.0


@njit(cache=True, _nrt=False)
def release_hold(meta):
    """End the hold below a Newton failure (the failed step belonged to a phase that ended)."""
    meta[M_HOLD] = 0.0


@njit(cache=True, _nrt=False)
def next_step(meta, h_try, hh, fac, recompute):
    """The next step after an accepted one: from the step the error test passed (after an event
    located near the start of a step, the located piece can be orders of magnitude shorter, and
    growing from it, ≤ 10× per step, ended in a step-size underflow: a Monte Carlo variant of
    paper/lugre-1 at rtol 1e-10, issue 11), kept unless it grows by 20 % or the Jacobian is
    refreshed anyway; after a Newton failure ≤ 20 % growth per step, and the hold."""
    if recompute or fac >= 1.2:
        h = h_try * fac
    else:
        h = h_try
    if meta[M_NEWTON_CAP] > 0.0:  # after a Newton failure grow at most 20 % per step
        h = min(h, max(meta[M_NEWTON_CAP], hh) * 1.2)
        meta[M_NEWTON_CAP] = min(h, max(meta[M_NEWTON_CAP], hh) * 1.2)
    if meta[M_HOLD] > 0.0:
        h = min(h, meta[M_HOLD_FRAC] * meta[M_FAIL_H])
        meta[M_NEWTON_CAP] = min(meta[M_NEWTON_CAP], h)   # growth resumes from the held step
        meta[M_HOLD] -= 1.0
    return h


# ---- dense output ----------------------------------------------------------------------------
@njit(cache=True, _nrt=False)
def dense(Z, y, x, n, out):
    """y(t + x h) from the collocation polynomial of the step with stage increments Z."""
    for i in range(n):
        q1 = Z[0, i] * P[0, 0] + Z[1, i] * P[1, 0] + Z[2, i] * P[2, 0]
        q2 = Z[0, i] * P[0, 1] + Z[1, i] * P[1, 1] + Z[2, i] * P[2, 1]
        q3 = Z[0, i] * P[0, 2] + Z[1, i] * P[1, 2] + Z[2, i] * P[2, 2]
        out[i] = y[i] + q1 * x + q2 * x * x + q3 * x * x * x


_C1C2 = C[0] * C[1]
_L3 = (C[0] + C[1] + 1.0) / 3.0
_L2 = (C[0] * C[1] + C[0] + C[1]) / 2.0


@njit(cache=True, _nrt=False)
def c1_mask(J, S, hh, n, mask):
    """1 for the components :func:`dense_c1` corrects, 0 for the stiff ones (|h J_ii| ≥ 1 on
    the Jacobian block), whose derivative f(t, y) at a step's start can differ from the
    collocation polynomial's by the stiff rate times a tolerance-sized deviation."""
    for i in range(n):
        mask[i] = 1.0
    for ii in range(S.shape[0]):
        if abs(hh * J[ii, ii]) >= 1.0:
            mask[S[ii]] = 0.0


@njit(cache=True, _nrt=False)
def dense_c1(Z, y, f0, hh, x, n, out, mask):
    """y(t + x h) from the step's C¹ interpolant u(x) = y + h ∫₀ˣ q, q the cubic through the
    derivatives f(t, y) at x = 0 and f(Y_j) at the collocation nodes c_j (Y₃ = the step's end).

    The collocation polynomial (:func:`dense`) is the same construction with q the quadratic
    through the f(Y_j) alone: its interior values are O(h⁴) against O(h⁵) at the step ends
    (superconvergence), so on an output grid the interpolation, not the step, would set the
    error.  Written as the collocation polynomial plus (h f₀ − h u_c'(0)) Λ(x), with
    Λ(x) = ∫₀ˣ ℓ₀ and ℓ₀ the Lagrange basis polynomial of node 0 on {0, c₁, c₂, 1}.  Λ(1) = 0
    because the Radau quadrature on {c₁, c₂, 1} (exact to degree 4) integrates the cubic ℓ₀,
    which vanishes at those nodes, to zero: u(1) is the step's end, so the output is continuous,
    and C¹ since u'(0) = f₀ is the previous step's u'(1).  ``mask`` (:func:`c1_mask`) leaves the
    stiff components on the collocation polynomial."""
    lam = -(x * x * x * x / 4.0 - _L3 * x * x * x + _L2 * x * x - _C1C2 * x) / _C1C2
    for i in range(n):
        q1 = Z[0, i] * P[0, 0] + Z[1, i] * P[1, 0] + Z[2, i] * P[2, 0]
        q2 = Z[0, i] * P[0, 1] + Z[1, i] * P[1, 1] + Z[2, i] * P[2, 1]
        q3 = Z[0, i] * P[0, 2] + Z[1, i] * P[1, 2] + Z[2, i] * P[2, 2]
        out[i] = y[i] + q1 * x + q2 * x * x + q3 * x * x * x + mask[i] * (hh * f0[i] - q1) * lam


# ---- the event locator's trials (frictionlab.sim.steppers.driver.locate) ---------------------
@njit(cache=True, _nrt=False)
def trial_begin(rs, n):
    """Keep the full step's stage increments (for the dense fallback) and as the best so far."""
    for j in range(3):
        for i in range(n):
            rs.Zsave[j, i] = rs.Z[j, i]
            rs.Zbest[j, i] = rs.Z[j, i]


@njit(cache=True, _nrt=False)
def trial(fns, t, y, c, hh, n, S, p, w, rs, out, st, rtol, atol, newton_tol):
    """A collocation step of size c (≤ the full step hh) into rs.Z, rs.ynew; where the Newton
    iteration fails, the full step's collocation polynomial at c instead."""
    factor(rs.J, rs.Mr, rs.Mc, rs.pivr, rs.pivc, rs.meta, S.shape[0], c, st)
    conv, nit, rate = newton(fns, t, y, c, n, S, p, w, rs, out, st, rtol, atol, newton_tol)
    if conv:
        for i in range(n):
            rs.ynew[i] = y[i] + rs.Z[2, i]
    else:  # dense output of the full step
        dense(rs.Zsave, y, c / hh, n, rs.ynew)
        for j in range(3):
            xj = C[j] * c / hh
            dense(rs.Zsave, y, xj, n, rs.ytmp)
            for i in range(n):
                rs.Z[j, i] = rs.ytmp[i] - y[i]


@njit(cache=True, _nrt=False)
def trial_keep(rs, n):
    """The last trial ended past the crossing: it is the best step so far."""
    for j in range(3):
        for i in range(n):
            rs.Zbest[j, i] = rs.Z[j, i]


@njit(cache=True, _nrt=False)
def trial_end(rs, y, n):
    """Leave the best post-crossing step in rs.Z, rs.ynew (its LU is not the last one's)."""
    for j in range(3):
        for i in range(n):
            rs.Z[j, i] = rs.Zbest[j, i]
    for i in range(n):
        rs.ynew[i] = y[i] + rs.Z[2, i]
    rs.meta[M_LU_H] = -1.0
