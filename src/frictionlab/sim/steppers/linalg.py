"""Dense linear algebra of the implicit steppers: LU with partial pivoting, the Jacobian block.

The Jacobian is that of the stiff block S (state indices): J[ii, jj] = ∂f_{S[ii]}/∂y_{S[jj]},
from the analytic kernel ``fns[F_JAC]`` when there is one, else by forward differences with
increments √ε·max(|y_j|, scale_j).  The LU routines work in place on the leading ns×ns block of a
real or complex matrix; they are the ones the C export writes out (``export/c.py``).
"""
from __future__ import annotations

import numpy as np
from ... import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..ffi import F_JAC, F_RHS, call


@njit(cache=True, _nrt=False)
def lu_factor(W, ns, piv, recip):
    """In-place LU with partial pivoting of the leading ns×ns block of W (real or complex).

    Rows whose multiplier is zero are skipped (closed-loop Jacobians are sparse; the skipped
    update would subtract an exact zero).  ``recip`` False: the pivot of largest |w|, division by
    it, U's diagonal kept — the Rosenbrock and sampled-loop steppers.  ``recip`` True (the Radau
    pair, :func:`frictionlab.sim.steppers.radau5.factor`): the pivot of largest |re| + |im| (no
    square root for complex W), one reciprocal per pivot, stored on U's diagonal for
    :func:`lu_solve` to multiply by; the factors differ by rounding only, in half the time."""
    for k in range(ns):
        p = k
        big = _mag(W[k, k], recip)
        for i in range(k + 1, ns):
            a = _mag(W[i, k], recip)
            if a > big:
                big = a
                p = i
        piv[k] = p
        if p != k:
            for j in range(ns):
                tmp = W[k, j]
                W[k, j] = W[p, j]
                W[p, j] = tmp
        if W[k, k] == 0.0:
            W[k, k] = 1e-300
        d = 1.0 / W[k, k] if recip else W[k, k]
        for i in range(k + 1, ns):
            lik = W[i, k] * d if recip else W[i, k] / d
            W[i, k] = lik
            if lik != 0.0:
                for j in range(k + 1, ns):
                    W[i, j] -= lik * W[k, j]
        if recip:
            W[k, k] = d


@njit(cache=True, _nrt=False)
def _mag(w, cheap):
    return abs(w.real) + abs(w.imag) if cheap else abs(w)


@njit(cache=True, _nrt=False)
def lu_solve(W, ns, piv, b, recip):
    """Solve W x = b in b with the LU of :func:`lu_factor` (the same ``recip``)."""
    for i in range(ns):
        p = piv[i]
        if p != i:
            tmp = b[i]
            b[i] = b[p]
            b[p] = tmp
    for i in range(1, ns):
        s = b[i]
        for j in range(i):
            s -= W[i, j] * b[j]
        b[i] = s
    for i in range(ns - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, ns):
            s -= W[i, j] * b[j]
        b[i] = s * W[i, i] if recip else s / W[i, i]


@njit(cache=True, _nrt=False)
def fd_jacobian(fns, t, y, f0, n, S, scale, p, w, J, ytmp, ftmp, out):
    """Jacobian block J[ii, jj] = ∂f_{S[ii]}/∂y_{S[jj]} at (t, y) with f0 = f(t, y): the analytic
    kernel fns[F_JAC] (generated for the same block) when there is one, else forward differences."""
    ns = S.shape[0]
    if fns[F_JAC] != 0:
        call(fns[F_JAC], t, y, p, w, J.reshape(ns * ns), ftmp)
        finite = True
        for ii in range(ns):
            for jj in range(ns):
                if not np.isfinite(J[ii, jj]):
                    finite = False
        if finite:
            return
        # an infinite slope (√|ẋ| at ẋ = 0 in the LIP basis): the secant of the forward
        # difference instead
    for jj in range(ns):
        b = S[jj]
        eps = 1.4901161193847656e-08 * max(abs(y[b]), scale[b])
        for i in range(n):
            ytmp[i] = y[i]
        ytmp[b] = y[b] + eps
        call(fns[F_RHS], t, ytmp, p, w, ftmp, out)
        for ii in range(ns):
            J[ii, jj] = (ftmp[S[ii]] - f0[S[ii]]) / eps


@njit(cache=True, _nrt=False)
def spectral_radius(J, ns, v, u):
    """An estimate of the spectral radius of the ns×ns block J by 8 power iterations: the largest
    growth factor of iterations 5–8 and, for a dominant complex pair (whose growth oscillates),
    the geometric mean of two successive factors.  ``v``, ``u``: scratch of ≥ ns entries.  Used
    only to decide when DOPRI5 may take Radau's step size; a wrong estimate costs time, not
    accuracy (the explicit steps are error controlled, and DOPRI5's own stiffness test switches
    back)."""
    for i in range(ns):
        v[i] = 1.0 + 0.1 * i
    rho = 0.0
    nrm_prev = 0.0
    for k in range(8):
        nrm = 0.0
        for i in range(ns):
            s = 0.0
            for j in range(ns):
                s += J[i, j] * v[j]
            u[i] = s
            nrm += s * s
        nrm = np.sqrt(nrm)
        if nrm == 0.0 or not np.isfinite(nrm):
            return 0.0 if nrm == 0.0 else np.inf
        for i in range(ns):
            v[i] = u[i] / nrm
        if k >= 4:
            rho = max(rho, nrm)
            if k >= 5:
                rho = max(rho, np.sqrt(nrm * nrm_prev))
        nrm_prev = nrm
    return rho


@njit(cache=True, _nrt=False)
def scaled_rms(err, y, ynew, n, rtol, atol):
    """RMS of ``err`` relative to atol + rtol max(|y_i|, |ynew_i|) (the error norm of every
    stepper's step control); 1e10 when it is not finite."""
    acc = 0.0
    for i in range(n):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        q = err[i] / sc
        acc += q * q
    en = np.sqrt(acc / n)
    if not np.isfinite(en):
        en = 1e10
    return en
