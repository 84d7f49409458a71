"""DOPRI5, the explicit Dormand–Prince 5(4) pair with its 4th-order dense output.

Hairer, Nørsett & Wanner, *Solving ODEs I*, Table II.5.2 (the method), II.6 (dense output,
Hairer's CONTD5) and IV.2 (the stiffness test h‖k7 − k6‖/‖y1 − y6‖ > 3.25 of the code DOPRI5).
It is the explicit method of the stiffness-switching mode ``auto`` of
:mod:`frictionlab.sim.steppers.driver`: 6 kernel calls per step (k7 is the next step's k1, FSAL),
no Jacobian, no LU.

The stages live in ``K`` (9 × n): k1..k7 in rows 0–6, the stage-6 state (for the stiffness test)
in row 7, and out[OUT_TV] at the step's end in K[8, 0].

>>> K[0] = f0                                                      # doctest: +SKIP
>>> step(fns, t, y, h, n, p, w, K, ys, ynew, ftmp, err, out, st)   # y₁ in ynew, error in err
>>> en = error_norm(err, y, ynew, n, rtol, atol)
>>> dense(K, y, ynew, h, theta, n, y_theta)                        # y(t + θh)
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from ... import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..ffi import F_RHS, OUT_TV, call
from .linalg import scaled_rms
from .stats import ST_EXPLICIT_RHS

DP_C = np.array([0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0])
DP_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
])
# error coefficients b − b̂ (k1..k7)
DP_E = np.array([71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0])
# dense output (Hairer's CONTD5 coefficients d1..d7)
DP_D = np.array([-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0, -10690763975.0 / 1880347072.0,
                 701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0])
#: the stiffness test's threshold on h‖k7 − k6‖/‖y1 − y6‖ (the code DOPRI5's)
STIFF_RATIO = 3.25

#: the arrays of a step: stages K (9 × n), scratch ys and f, the step's end ynew, its error err
Work = namedtuple("Work", "K ys ynew f err")


def make_work(n: int, ys=None, ynew=None, f=None, err=None) -> Work:
    """Work arrays for n states (the vectors may be given, to share them with another method)."""
    new = lambda a: np.zeros(n) if a is None else a  # noqa: E731
    return Work(np.zeros((9, n)), new(ys), new(ynew), new(f), new(err))


@njit(cache=True, _nrt=False)
def step(fns, t, y, hh, n, p, w, K, ys, ynew, ftmp, err, out, st):
    """One step of size hh from (t, y) with k1 = K[0] = f(t, y) given: k2..k7 into K[1..6]
    (k7 = f(t + hh, y1), FSAL), y1 into ynew, the stage-6 state into K[7] (for the stiffness
    test), the embedded error h Σ e_i k_i into err.  Returns out[OUT_TV] of the k7 call (also in
    K[8, 0])."""
    for s_ in range(1, 7):
        for i in range(n):
            acc = y[i]
            for j in range(s_):
                acc += hh * DP_A[s_, j] * K[j, i]
            ys[i] = acc
        if s_ == 5:
            for i in range(n):
                K[7, i] = ys[i]
        if s_ == 6:
            for i in range(n):
                ynew[i] = ys[i]
        call(fns[F_RHS], t + DP_C[s_] * hh, ys, p, w, ftmp, out)
        for i in range(n):
            K[s_, i] = ftmp[i]
    K[8, 0] = out[OUT_TV]    # at (t + hh, y1): the next step's (FSAL)
    st[ST_EXPLICIT_RHS] += 6
    for i in range(n):
        e = 0.0
        for j in range(7):
            e += DP_E[j] * K[j, i]
        err[i] = hh * e
    return out[OUT_TV]


@njit(cache=True, _nrt=False)
def dense(K, y, y1, hh, x, n, outv):
    """y(t + x hh) from the step in K (Hairer's CONTD5, order 4)."""
    for i in range(n):
        r2 = y1[i] - y[i]
        r3 = hh * K[0, i] - r2
        r4 = r2 - hh * K[6, i] - r3
        d = 0.0
        for j in range(7):
            d += DP_D[j] * K[j, i]
        r5 = hh * d
        outv[i] = y[i] + x * (r2 + (1.0 - x) * (r3 + x * (r4 + (1.0 - x) * r5)))


#: RMS of err relative to atol + rtol max(|y_i|, |y1_i|) (:func:`~.linalg.scaled_rms`)
error_norm = scaled_rms


@njit(cache=True, _nrt=False)
def shrink(en):
    """The factor of a rejected step (error norm ``en`` > 1)."""
    return max(0.2, 0.9 * en ** -0.2)


@njit(cache=True, _nrt=False)
def grow(en, rejected):
    """The next step over an accepted one (at most 10; at most 1 right after a rejection)."""
    fac = 10.0 if en == 0.0 else min(10.0, 0.9 * en ** -0.2)
    if rejected:
        fac = min(fac, 1.0)
    return fac


@njit(cache=True, _nrt=False)
def is_stiff(K, ynew, hh, n):
    """Hairer's stiffness test of the step in K: h‖k7 − k6‖/‖y1 − y6‖ > STIFF_RATIO (the step
    is near the boundary of the stability region)."""
    num = 0.0
    den = 0.0
    for i in range(n):
        a_ = K[6, i] - K[5, i]
        b_ = ynew[i] - K[7, i]
        num += a_ * a_
        den += b_ * b_
    return den > 0.0 and hh * hh * num > STIFF_RATIO * STIFF_RATIO * den


# ---- the event locator's trials (frictionlab.sim.steppers.driver.locate) ---------------------
@njit(cache=True, _nrt=False)
def trial(fns, t, y, c, n, p, w, wk, out, st):
    """A full step of size c into wk.ynew (K[0] = f(t, y) is kept)."""
    step(fns, t, y, c, n, p, w, wk.K, wk.ys, wk.ynew, wk.f, wk.err, out, st)
