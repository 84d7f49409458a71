"""The one driver of the compiled steppers: step loop, events, output grid, stiffness switching.

The methods (:mod:`~frictionlab.sim.steppers.rosw`, :mod:`~frictionlab.sim.steppers.radau5`,
:mod:`~frictionlab.sim.steppers.dopri5`) each provide a step, its error estimate and dense output;
this module runs them on any kernel of the ABI of :mod:`frictionlab.sim.ffi` and owns everything
around the step:

* **the step loop** — rejections, the step-size underflow and the step budget (and its
  projection, :func:`on_course`: a run whose last windows of steps, carried on to the horizon,
  would take more steps than its allowance stops at once instead of after minutes), the statistics
  of ``st`` (:mod:`~frictionlab.sim.steppers.stats`), and after every accepted step the
  divergence check (a non-finite state or one beyond its bound) and the total variation of
  ``out[OUT_TV]`` (:func:`accept`);
* **events** — when an event function falls from ≥ 0 to < 0 (or from > 0 to 0) within a step,
  :func:`locate` finds the crossing by re-stepping (an Illinois iteration on the step size, to
  ~1e-13 s; one locator, whatever the method: each supplies its trial step), the step that ends
  there is accepted and the ``jump`` kernel applies the mode switch with ``w[W_EVENT]`` = the
  event's index (:func:`jump`).  An event already below zero at the start of an interval is
  applied first (:func:`settle`).  This is how stick/slip friction switches modes;
* **the output grid** — the state and the first k entries of the kernel's ``out`` (k =
  ``OUT.shape[1]``, the caller says what they mean) are recorded at every output time
  (:func:`_record`): from the dense output of the step that passes it (Radau, DOPRI5), or at
  the end of a step ended there (ROS34PW2, which has none);
* **stiffness switching** (``auto``, after Shampine's and Hairer's DOPRI5 stiffness detection):
  after an accepted Radau step with h·ρ(J) < :data:`EXPLICIT_BELOW` (ρ from power iterations on
  each new Jacobian) the next steps are DOPRI5's, error-controlled at :data:`EXPLICIT_TOL` ×
  (rtol, atol); DOPRI5's stiffness test on :data:`STIFF_STEPS` steps running returns to Radau
  with a fresh Jacobian, and so does a hand-over after :data:`EXPLICIT_PROBE` explicit steps
  (doubled each time Radau gives the phase back at once), after which Radau runs
  :data:`RADAU_MIN_RUN` steps before the next switch.  ``radau`` alone never takes the explicit
  branch.  docs/engine.md gives the reasons and the measurements.

Entry points: :func:`run` (Python: allocate, run on an output grid, return the arrays);
compiled, :func:`run_grid` / :func:`integrate_grid` (ROS34PW2, fixed or error-controlled steps;
the sampled loop integrates its plant over each period with :func:`integrate_grid`) and
:func:`run_dense` / :func:`integrate_dense` (Radau IIA(5), alone or with DOPRI5).

>>> st = make_stats(1e6)                                                    # doctest: +SKIP
>>> status, bad, t, n_rec, Y, OUT = run(fns, "auto", y0, t_out, S, scale, bound, p, w,
...                                     h, hmax, rtol, atol, st, n_keep=2)
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from ... import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..ffi import F_EVENTS, F_JUMP, F_RHS, N_EVENTS, NOUT, OUT_TV, apply_jump, call
from . import dopri5, radau5, rosw
from .stats import (BOUND, CHECK_CONFIRM, CHECK_EVERY, MAX_STEPS, NONFINITE, OK, RUNAWAY, ST_ACCEPTED,
                    ST_ALLOWANCE, ST_CAND_EVENTS, ST_CAND_N, ST_CAND_T, ST_CHECK_EVENTS, ST_CHECK_FROM, ST_CHECK_N,
                    ST_CHECK_T, ST_EVENTS, ST_EXPLICIT, ST_HAS_LAST, ST_JAC_COUNTDOWN, ST_JAC_EVERY, ST_LAST_OUT,
                    ST_MAX_STEPS, ST_NEWTON_FAILURES, ST_NEXT_CHECK, ST_OVER_FROM, ST_PROJECTED, ST_PROJECTED_MAX,
                    ST_REJECTED, ST_SWITCHES, ST_T_END, ST_TV, ST_WINDOW_DT, ST_WINDOW_EVENTS, ST_WINDOW_STEPS,
                    STEP_TOO_SMALL)

METHODS = ("radau", "auto", "rosw")

# ---- stiffness switching (``auto``) ----------------------------------------------------------
#: switch from Radau to DOPRI5 when h·ρ(J) is below this (the explicit method is stable there:
#: its stability region reaches ≈ 3.3 on the negative real axis)
EXPLICIT_BELOW = 2.0
#: DOPRI5's stiffness test on this many consecutive steps returns to Radau
STIFF_STEPS = 3
#: the DOPRI5 steps' error test is at this fraction of (rtol, atol)
EXPLICIT_TOL = 0.01
#: an explicit phase is handed to Radau after this many DOPRI5 steps, so that Radau measures its
#: own step there (doubled after each hand-over that Radau returns at once: a non-stiff problem)
EXPLICIT_PROBE = 200
#: Radau steps after a switch back before the next switch to DOPRI5
RADAU_MIN_RUN = 5

#: the work of :func:`integrate_dense`: Radau's state, DOPRI5's (sharing Radau's vectors), the
#: driver's ``meta`` (slots D_*), the event functions g0/g1 at the step's ends, the step log
Work = namedtuple("Work", "radau dopri meta g0 g1 trace")
# meta slots: next output index, switching on, DOPRI5 now, consecutive stiff DOPRI5 steps, rows of
# ``trace`` written, steps of the current DOPRI5 run, of the current Radau run, DOPRI5 steps
# before the next hand-over, the last switch back was such a hand-over
(D_NEXT_OUT, D_AUTO, D_EXPLICIT, D_STIFF_COUNT, D_TRACE_N, D_DOPRI_RUN, D_RADAU_RUN, D_PROBE, D_PROBED,
 N_DMETA) = range(10)
#: columns of the step log: t, h, kind (0 Radau accepted, 1 Radau error-rejected, 2 Newton
#: failure, 2.5 Newton failure with a kept Jacobian, 3 DOPRI5 accepted, 4 DOPRI5 rejected),
#: Newton iterations, contraction, error norm, ρ(J), Newton norm of the first iteration
TRACE_COLUMNS = ("t", "h", "kind", "newton_iterations", "contraction", "error_norm", "rho", "newton_norm0")


def make_work(n: int, ns: int, method: str = "radau", trace: int = 0, **radau_options):
    """The work arrays of ``method`` for n states with an ns-state Jacobian block.

    ``rosw``: a :class:`frictionlab.sim.steppers.rosw.Work`; ``radau``, ``auto``: a :class:`Work`
    (``auto`` switches to DOPRI5 where the problem is not stiff).  ``trace`` > 0 logs up to that
    many step attempts in ``Work.trace`` (:data:`TRACE_COLUMNS`; ``meta[D_TRACE_N]`` rows) for
    diagnosis; 0 logs nothing.  ``radau_options``: ``stale_rate``, ``hold_frac``,
    ``hold_steps`` of :func:`frictionlab.sim.steppers.radau5.make_state`.
    """
    if method == "rosw":
        return rosw.make_work(n, ns)
    rad = radau5.make_state(n, ns, rho=method == "auto", **radau_options)
    dop = dopri5.make_work(n, ys=rad.ytmp, ynew=rad.ynew, f=rad.ftmp, err=rad.err)
    meta = np.zeros(N_DMETA)
    meta[D_NEXT_OUT] = 1.0
    meta[D_AUTO] = float(method == "auto")
    meta[D_RADAU_RUN] = RADAU_MIN_RUN
    meta[D_PROBE] = EXPLICIT_PROBE
    return Work(rad, dop, meta, np.zeros(NOUT), np.zeros(NOUT), np.zeros((trace, len(TRACE_COLUMNS))))


def run(fns, method, y0, t_out, S, scale, bound, p, w, h, hmax, rtol, atol, st, n_keep=0, adaptive=True):
    """Integrate from t_out[0] to t_out[-1] with ``method`` ("radau", "auto" or "rosw"; with
    ``adaptive`` False, ROS34PW2 at the fixed step h), recording the state and out[:n_keep] at
    every output time.

    Returns (status, bad state index, t reached, records written, Y, OUT): Y (len(t_out) × n),
    OUT (len(t_out) × n_keep); on a failure the row after the last record holds the state that
    failed.  The work comes from :func:`make_work` (looked up at each call)."""
    n = y0.shape[0]
    Y = np.zeros((t_out.shape[0], n))
    OUT = np.zeros((t_out.shape[0], n_keep))
    dense = adaptive and method in ("radau", "auto")
    wk = make_work(n, S.shape[0], method if dense else "rosw")
    if dense:
        status, bad, t, n_rec = run_dense(fns, y0, t_out, S, scale, bound, p, w, h, hmax, rtol, atol, wk, st, Y, OUT)
    else:
        status, bad, t, n_rec = run_grid(fns, y0, t_out, S, scale, bound, p, w, adaptive, h, hmax, rtol, atol, wk,
                                         st, Y, OUT)
    return status, bad, t, n_rec, Y, OUT


# ============================================================================ accepted steps
@njit(cache=True, _nrt=False)
def check_state(y, n, bound):
    """(status, index) of the first non-finite state or state beyond its bound; (OK, −1)."""
    for i in range(n):
        if not np.isfinite(y[i]):
            return NONFINITE, i
        if abs(y[i]) > bound[i]:
            return BOUND, i
    return OK, -1


@njit(cache=True, _nrt=False)
def accept(track_tv, u0, st, ynew, y, n, bound):
    """Book-keeping of an accepted step: step count, total variation of out[OUT_TV] (u0, its
    value at the step's start), divergence check. On failure y takes the bad state.  Returns
    (status, bad index)."""
    st[ST_ACCEPTED] += 1
    if track_tv:
        if st[ST_HAS_LAST] > 0.5:
            st[ST_TV] += abs(u0 - st[ST_LAST_OUT])
        st[ST_LAST_OUT] = u0
        st[ST_HAS_LAST] = 1.0
    code, bad = check_state(ynew, n, bound)
    if code != OK:
        for i in range(n):
            y[i] = ynew[i]
    return code, bad


@njit(cache=True, _nrt=False)
def _record(fns, t, ysrc, n, p, w, scratch, out, Y, OUT, k):
    """Row k of the output grid: the state ysrc at t and the first OUT.shape[1] outputs of f."""
    call(fns[F_RHS], t, ysrc, p, w, scratch, out)
    for i in range(n):
        Y[k, i] = ysrc[i]
    for j in range(OUT.shape[1]):
        OUT[k, j] = out[j]


@njit(cache=True, _nrt=False)
def on_course(st, t):
    """False when the run's steps, projected to its horizon ``st[ST_T_END]`` at the pace of its
    recent steps, exceed ``st[ST_ALLOWANCE]`` at every check from n₁ steps to
    :data:`~.stats.CHECK_CONFIRM` × n₁ (an allowance of 0: always True).

    Every :data:`CHECK_EVERY` accepted steps: ``projected = n + k (t_end − t) / Δt``, the pace
    of the last k steps (time span Δt) carried on to the horizon.  The window starts at a
    checkpoint moved forward each time the steps double, so it spans between a half and three
    quarters of the steps so far: a burst of small steps (a stiff transient, an event) weighs by
    its share of the run, while a run that stalls (steps collapsing towards zero, a mode switch
    at every step) soon projects to far more steps than its allowance.  Projections count from
    ``st[ST_CHECK_FROM]`` steps on (:data:`~.stats.CHECK_FROM` of the allowance), past any
    start-up transient.  Only counts are read: the stepping is unchanged.
    """
    if st[ST_ALLOWANCE] <= 0.0:
        return True
    n = st[ST_ACCEPTED]
    if n < st[ST_NEXT_CHECK]:
        return True
    st[ST_NEXT_CHECK] = n + CHECK_EVERY
    k = n - st[ST_CHECK_N]
    dt = t - st[ST_CHECK_T]
    rest = max(0.0, st[ST_T_END] - t)
    proj = n + k * rest / dt if dt > 0.0 else (n if rest == 0.0 else np.inf)
    st[ST_PROJECTED] = proj
    st[ST_WINDOW_DT] = dt
    st[ST_WINDOW_STEPS] = k
    st[ST_WINDOW_EVENTS] = st[ST_EVENTS] - st[ST_CHECK_EVENTS]
    if n >= 2.0 * st[ST_CAND_N]:     # the steps doubled: the window starts at the last checkpoint
        st[ST_CHECK_N], st[ST_CHECK_T], st[ST_CHECK_EVENTS] = st[ST_CAND_N], st[ST_CAND_T], st[ST_CAND_EVENTS]
        st[ST_CAND_N], st[ST_CAND_T], st[ST_CAND_EVENTS] = n, t, st[ST_EVENTS]
    if n < st[ST_CHECK_FROM]:
        return True
    st[ST_PROJECTED_MAX] = max(st[ST_PROJECTED_MAX], proj)
    if proj <= st[ST_ALLOWANCE]:
        st[ST_OVER_FROM] = 0.0
        return True
    if st[ST_OVER_FROM] <= 0.0:
        st[ST_OVER_FROM] = n
    return n < CHECK_CONFIRM * st[ST_OVER_FROM]


# ============================================================================ events
@njit(cache=True, _nrt=False)
def events_at(fns, t, y, p, w, gout):
    """Evaluate the event functions into gout (no-op without an events kernel)."""
    if fns[F_EVENTS] != 0:
        call(fns[F_EVENTS], t, y, p, w, gout, gout)


@njit(cache=True, _nrt=False)
def fired(g0, g1):
    """Index of the event crossing from g0 (step start) to g1 (step end), or −1.

    A crossing is a fall from ≥ 0 to < 0, or from > 0 to exactly 0; of several, the one whose
    linear estimate of the crossing is earliest.
    """
    best = -1
    tbest = 2.0
    for i in range(N_EVENTS):
        if (g0[i] >= 0.0 and g1[i] < 0.0) or (g0[i] > 0.0 and g1[i] == 0.0):
            th = g0[i] / (g0[i] - g1[i]) if g0[i] != g1[i] else 0.0
            if th < tbest:
                tbest = th
                best = i
    return best


@njit(cache=True, _nrt=False)
def jump(fns, t, y, p, w, ev, scratch):
    """Apply the mode switch of event ``ev`` through fns[F_JUMP] (it may change y and w)."""
    apply_jump(fns[F_JUMP], t, y, p, w, ev, scratch)


@njit(cache=True, _nrt=False)
def settle(fns, t, y, p, w, g, scratch, st):
    """Apply the switches of events that are already below zero at t; returns how many.

    Events fire on a fall through zero inside a step; an event function can also start an
    interval below zero when something outside the integration changed at t — in the sampled
    loop the held force of a stuck mass steps at a sample past its break-away force.  Its mode
    switch is applied here, before the first step (at most four switches, most negative first).
    """
    k = 0
    if fns[F_EVENTS] == 0:
        return 0
    for _ in range(4):
        events_at(fns, t, y, p, w, g)
        ev = -1
        gmin = 0.0
        for i in range(N_EVENTS):
            if g[i] < gmin:
                gmin = g[i]
                ev = i
        if ev < 0:
            return k
        jump(fns, t, y, p, w, ev, scratch)
        st[ST_EVENTS] += 1
        k += 1
    events_at(fns, t, y, p, w, g)
    return k


@njit(cache=True, _nrt=False)
def locate(fns, t, y, hh, n, S, scale, p, w, ev, g0, g1, out, st, ros, rad, dop, rtol, atol, newton_tol):
    """The zero of event ``ev`` within the step of size hh from (t, y): an Illinois iteration on
    the step size (g0[ev] ≥ 0 at 0, g1[ev] < 0 at hh), each trial a step of the method to that
    size.  Returns the size of the step to the post-crossing end of the final bracket, which the
    method's work holds on return.

    Exactly one of ``ros`` (:mod:`~.rosw`), ``rad`` (:mod:`~.radau5`) and ``dop``
    (:mod:`~.dopri5`) is given, the others are None: numba compiles one version per method and
    removes the branches of the absent ones.
    """
    if ros is not None:
        rosw.trial_keep(ros, n)
    if rad is not None:
        radau5.trial_begin(rad, n)
    a, b = 0.0, hh
    ga, gb = g0[ev], g1[ev]
    side = 0
    for _ in range(60):
        if b - a <= 1e-13 * max(1.0, abs(t)) or b - a <= 1e-9 * hh:
            break
        c = b - gb * (b - a) / (gb - ga) if ga != gb else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        if ros is not None:
            rosw.trial(fns, t, y, c, n, S, scale, p, w, ros, out)
            events_at(fns, t + c, ros.ynew, p, w, g1)
        if rad is not None:
            radau5.trial(fns, t, y, c, hh, n, S, p, w, rad, out, st, rtol, atol, newton_tol)
            events_at(fns, t + c, rad.ynew, p, w, g1)
        if dop is not None:
            dopri5.trial(fns, t, y, c, n, p, w, dop, out, st)
            events_at(fns, t + c, dop.ynew, p, w, g1)
        gc = g1[ev]
        if gc < 0.0 or (gc == 0.0 and ga > 0.0):
            b, gb = c, gc
            if ros is not None:
                rosw.trial_keep(ros, n)
            if rad is not None:
                radau5.trial_keep(rad, n)
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a, ga = c, gc
            if side == 1:
                gb *= 0.5
            side = 1
    if ros is not None:
        rosw.trial_end(ros, n)
    if rad is not None:
        radau5.trial_end(rad, y, n)
    if dop is not None:
        dopri5.trial(fns, t, y, b, n, p, w, dop, out, st)
    return b


# ============================================================================ ROS34PW2 on a grid
@njit(cache=True, _nrt=False)
def integrate_grid(fns, t0, t1, y, n, S, scale, bound, p, w, adaptive, h, hmax, rtol, atol, wk, st, out,
                   track_tv):
    """Advance y in place from t0 to t1 with ROS34PW2 (:mod:`~.rosw`; error-controlled if
    ``adaptive``, else at most h per step), the last step ending at t1.  The Jacobian is
    refreshed every ST_JAC_EVERY steps, after a rejection and after an event.
    Returns (status, bad index, t reached, next h)."""
    t = t0
    has_ev = fns[F_EVENTS] != 0
    if has_ev:
        if settle(fns, t, y, p, w, wk.g0, wk.g1, st) > 0:
            st[ST_JAC_COUNTDOWN] = 0.0
    while t1 - t > 1e-13 * max(1.0, abs(t1)):
        newjac = st[ST_JAC_COUNTDOWN] <= 0.0
        if newjac:
            st[ST_JAC_COUNTDOWN] = st[ST_JAC_EVERY]
        st[ST_JAC_COUNTDOWN] -= 1.0
        hh = min(h, hmax, t1 - t)
        if t1 - t - hh < 1e-3 * hh:  # avoid a sliver step at the interval end
            hh = t1 - t
        u0 = rosw.step(fns, t, y, hh, n, S, scale, p, w, wk, out, adaptive, newjac)
        if adaptive:
            en = rosw.error_norm(wk, y, n, rtol, atol)
            fac = rosw.step_factor(en)
            if en > 1.0:
                h = hh * fac
                st[ST_REJECTED] += 1
                st[ST_JAC_COUNTDOWN] = 0.0  # fresh Jacobian after a rejection
                if h < 1e-14 * max(1.0, abs(t)):
                    return STEP_TOO_SMALL, 0, t, h
                continue
            if hh >= h * 0.999 or fac < 1.0:
                h = hh * fac
        ev = -1
        if has_ev:
            events_at(fns, t + hh, wk.ynew, p, w, wk.g1)
            ev = fired(wk.g0, wk.g1)
            if ev >= 0:
                hh = locate(fns, t, y, hh, n, S, scale, p, w, ev, wk.g0, wk.g1, out, st, wk, None, None,
                            rtol, atol, 0.0)
        code, bad = accept(track_tv, u0, st, wk.ynew, y, n, bound)
        if code != OK:
            return code, bad, t + hh, h
        for i in range(n):
            y[i] = wk.ynew[i]
        t += hh
        if ev >= 0:
            jump(fns, t, y, p, w, ev, wk.g1)
            st[ST_EVENTS] += 1
            st[ST_JAC_COUNTDOWN] = 0.0
        if has_ev:
            events_at(fns, t, y, p, w, wk.g0)
        if st[ST_ACCEPTED] > st[ST_MAX_STEPS]:
            return MAX_STEPS, 0, t, h
        if not on_course(st, t):
            return RUNAWAY, 0, t, h
    return OK, -1, t, h


@njit(cache=True)
def run_grid(fns, y0, t_out, S, scale, bound, p, w, adaptive, h, hmax, rtol, atol, wk, st, Y, OUT):
    """ROS34PW2 over the output grid t_out, every step ending on it; records Y and OUT at each
    output time.  Returns (status, bad index, t, record count)."""
    n = y0.shape[0]
    y = y0.copy()
    out = np.zeros(NOUT)
    dy = np.zeros(n)
    for k in range(t_out.shape[0]):
        if k > 0:
            code, bad, t, h = integrate_grid(fns, t_out[k - 1], t_out[k], y, n, S, scale, bound, p, w, adaptive, h,
                                             hmax, rtol, atol, wk, st, out, True)
            if code != OK:
                for i in range(n):
                    Y[k, i] = y[i]
                return code, bad, t, k
        _record(fns, t_out[k], y, n, p, w, dy, out, Y, OUT, k)
    return OK, -1, t_out[-1], t_out.shape[0]


# ============================================================================ Radau / auto, dense output
@njit(cache=True, _nrt=False)
def integrate_dense(fns, t0, t1, y, n, S, scale, bound, p, w, h, hmax, rtol, atol, wk, st, out, t_out, Y, OUT):
    """Advance y in place from t0 to t1 with Radau IIA(5) (and DOPRI5 where not stiff, with
    ``auto``), filling every output time of t_out passed by an accepted step from the step's
    dense output (so the grid never shortens a step); wk.meta[D_NEXT_OUT] is the next output
    index.  Events end a step at the located crossing, apply the jump, and restart the Newton
    predictor and the Jacobian.  Returns (status, bad index, t, next h)."""
    rad = wk.radau
    newton_tol = radau5.newton_tol(rtol)
    has_ev = fns[F_EVENTS] != 0
    t = t0
    if has_ev and settle(fns, t, y, p, w, wk.g0, rad.ftmp, st) > 0:
        radau5.forget(rad.meta)      # a mode switch at t0: no extrapolation across it
    call(fns[F_RHS], t, y, p, w, rad.f0, out)
    u0 = out[OUT_TV]
    while t1 - t > 1e-13 * max(1.0, abs(t1)):
        hh = min(h, hmax, t1 - t)
        if t1 - t - hh < 1e-3 * hh:
            hh = t1 - t
        if wk.meta[D_EXPLICIT] > 0.5:
            code, bad, t, h, u0 = _explicit_step(fns, t, y, hh, n, S, scale, bound, p, w, rtol, atol, wk, st, out,
                                                 t_out, Y, OUT, u0, has_ev)
        else:
            code, bad, t, h, u0 = _implicit_step(fns, t, y, hh, n, S, scale, bound, p, w, rtol, atol, newton_tol,
                                                 wk, st, out, t_out, Y, OUT, u0, has_ev)
        if code != OK:
            return code, bad, t, h
        if st[ST_ACCEPTED] > st[ST_MAX_STEPS]:
            return MAX_STEPS, 0, t, h
        if not on_course(st, t):
            return RUNAWAY, 0, t, h
    return OK, -1, t, h


@njit(cache=True, inline="always")
def _implicit_step(fns, t, y, hh, n, S, scale, bound, p, w, rtol, atol, newton_tol, wk, st, out, t_out, Y, OUT, u0,
                   has_ev):
    """One accepted Radau step from (t, y) trying hh first, with its rejections, event, output
    and the choice of the next step and method.  Returns (status, bad index, t, next h, u0)."""
    rad, meta = wk.radau, wk.meta
    rm = rad.meta
    if rm[radau5.M_HAVE_J] < 0.5:  # no Jacobian yet (or invalidated)
        radau5.jacobian(fns, t, y, n, S, scale, p, w, rad.f0, rad.J, rad.ytmp, rad.ftmp, rm, out, st)
    rejected = False
    while True:
        if hh < 1e-14 * max(1.0, abs(t)):
            return STEP_TOO_SMALL, 0, t, hh, u0
        code, n_iter, rate, en, safety = radau5.attempt(fns, t, y, hh, n, S, p, w, rad, out, st, rtol, atol,
                                                        newton_tol, rejected)
        if code != radau5.NEWTON_OK:
            if wk.trace.shape[0] > 0:
                _trace(wk, t, hh, 2.5 if code == radau5.NEWTON_STALE else 2.0, n_iter, rate, -1.0)
            if code == radau5.NEWTON_STALE:  # a kept Jacobian: refresh it and retry the same step
                radau5.jacobian(fns, t, y, n, S, scale, p, w, rad.f0, rad.J, rad.ytmp, rad.ftmp, rm, out, st)
                continue
            hh = radau5.newton_failed(rm, hh)
            st[ST_REJECTED] += 1
            st[ST_NEWTON_FAILURES] += 1
            continue
        if wk.trace.shape[0] > 0:
            _trace(wk, t, hh, 1 if en > 1.0 else 0, n_iter, rate, en)
        if en <= 1.0:
            break
        hh = radau5.error_rejected(rm, hh, en, safety)
        rejected = True
        st[ST_REJECTED] += 1
    ev = -1
    h_try = hh    # the step the error test passed (an event may end it earlier)
    if has_ev:
        events_at(fns, t + hh, rad.ynew, p, w, wk.g1)
        ev = fired(wk.g0, wk.g1)
        if ev >= 0:
            hh = locate(fns, t, y, hh, n, S, scale, p, w, ev, wk.g0, wk.g1, out, st, None, rad, None,
                        rtol, atol, newton_tol)
    stc, bad = accept(True, u0, st, rad.ynew, y, n, bound)
    if stc != OK:
        return stc, bad, t + hh, hh, u0
    recompute, fac = radau5.accepted(rad, n, n_iter, rate, en, safety, h_try, hh)
    _fill_grid(fns, t, hh, y, n, S, p, w, wk, out, t_out, Y, OUT, False)
    for i in range(n):
        y[i] = rad.ynew[i]
    t += hh
    if ev >= 0:
        jump(fns, t, y, p, w, ev, rad.ftmp)
        st[ST_EVENTS] += 1
        radau5.after_event(rm)
        recompute = True
    call(fns[F_RHS], t, y, p, w, rad.f0, out)
    u0 = out[OUT_TV]
    if has_ev:
        events_at(fns, t, y, p, w, wk.g0)
    if recompute:
        radau5.jacobian(fns, t, y, n, S, scale, p, w, rad.f0, rad.J, rad.ytmp, rad.ftmp, rm, out, st)
    else:
        radau5.keep_jacobian(rm)
    h = radau5.next_step(rm, h_try, hh, fac, recompute)
    meta[D_RADAU_RUN] += 1.0
    if meta[D_AUTO] > 0.5 and h * rm[radau5.M_RHO] < EXPLICIT_BELOW and meta[D_RADAU_RUN] >= RADAU_MIN_RUN:
        meta[D_EXPLICIT] = 1.0      # not stiff at this step size: DOPRI5 (f0 = f(t, y) is set)
        meta[D_STIFF_COUNT] = 0.0
        meta[D_DOPRI_RUN] = 0.0
        radau5.release_hold(rm)
        if meta[D_PROBED] > 0.5 and meta[D_RADAU_RUN] <= RADAU_MIN_RUN:
            meta[D_PROBE] *= 2.0    # Radau gave the phase back at once: probe less often
        meta[D_PROBED] = 0.0
        st[ST_SWITCHES] += 1
    return OK, -1, t, h, u0


@njit(cache=True, inline="always")
def _explicit_step(fns, t, y, hh, n, S, scale, bound, p, w, rtol, atol, wk, st, out, t_out, Y, OUT, u0, has_ev):
    """One accepted DOPRI5 step from (t, y) trying hh first (f(t, y) in the Radau state's f0),
    with its rejections, event, output, stiffness test and the hand-over back to Radau.
    Returns (status, bad index, t, next h, u0)."""
    dop, rad, meta = wk.dopri, wk.radau, wk.meta
    K, ynew, f0 = dop.K, dop.ynew, rad.f0
    for i in range(n):
        K[0, i] = f0[i]
    rej = False
    while True:
        if hh < 1e-14 * max(1.0, abs(t)):
            return STEP_TOO_SMALL, 0, t, hh, u0
        dopri5.step(fns, t, y, hh, n, p, w, K, dop.ys, ynew, dop.f, dop.err, out, st)
        en = dopri5.error_norm(dop.err, y, ynew, n, rtol * EXPLICIT_TOL, atol * EXPLICIT_TOL)
        if wk.trace.shape[0] > 0:
            _trace(wk, t, hh, 3 if en <= 1.0 else 4, 0, 0.0, en)
        if en <= 1.0:
            break
        hh *= dopri5.shrink(en)
        rej = True
        st[ST_REJECTED] += 1
    fac = dopri5.grow(en, rej)
    ev = -1
    h_try = hh
    if has_ev:
        events_at(fns, t + hh, ynew, p, w, wk.g1)
        ev = fired(wk.g0, wk.g1)
        if ev >= 0:
            hh = locate(fns, t, y, hh, n, S, scale, p, w, ev, wk.g0, wk.g1, out, st, None, None, dop,
                        rtol, atol, 0.0)
    stc, bad = accept(True, u0, st, ynew, y, n, bound)
    if stc != OK:
        return stc, bad, t + hh, hh, u0
    st[ST_EXPLICIT] += 1
    meta[D_STIFF_COUNT] = meta[D_STIFF_COUNT] + 1.0 if dopri5.is_stiff(K, ynew, hh, n) else 0.0
    meta[D_DOPRI_RUN] += 1.0
    _fill_grid(fns, t, hh, y, n, S, p, w, wk, out, t_out, Y, OUT, True)
    for i in range(n):
        y[i] = ynew[i]
    t += hh
    if ev >= 0:
        jump(fns, t, y, p, w, ev, dop.f)
        st[ST_EVENTS] += 1
        call(fns[F_RHS], t, y, p, w, f0, out)
        u0 = out[OUT_TV]
    else:
        for i in range(n):
            f0[i] = K[6, i]
        u0 = K[8, 0]
    if has_ev:
        events_at(fns, t, y, p, w, wk.g0)
    h = h_try * fac   # from the step the error test passed (see radau5.next_step)
    probe = meta[D_DOPRI_RUN] >= meta[D_PROBE]   # a long explicit phase: let Radau try
    if meta[D_STIFF_COUNT] >= STIFF_STEPS or probe:   # back to Radau, with a fresh Jacobian
        if not probe:
            meta[D_PROBE] = EXPLICIT_PROBE
        meta[D_PROBED] = 1.0 if probe else 0.0
        meta[D_RADAU_RUN] = 0.0
        meta[D_EXPLICIT] = 0.0
        meta[D_STIFF_COUNT] = 0.0
        radau5.restart(rad.meta)
        st[ST_SWITCHES] += 1
    return OK, -1, t, h, u0


@njit(cache=True, inline="always")
def _fill_grid(fns, t, hh, y, n, S, p, w, wk, out, t_out, Y, OUT, explicit):
    """Record every output time in (t, t + hh] from the accepted step's dense output (DOPRI5's
    if ``explicit``, else Radau's C¹ interpolant)."""
    rad = wk.radau
    ko = int(wk.meta[D_NEXT_OUT])
    if not explicit and ko < t_out.shape[0] and t_out[ko] <= t + hh * (1.0 + 1e-12):
        radau5.c1_mask(rad.J, S, hh, n, rad.err)
    while ko < t_out.shape[0] and t_out[ko] <= t + hh * (1.0 + 1e-12):
        if explicit:
            dopri5.dense(wk.dopri.K, y, rad.ynew, hh, (t_out[ko] - t) / hh, n, rad.ytmp)
        else:
            radau5.dense_c1(rad.Z, y, rad.f0, hh, (t_out[ko] - t) / hh, n, rad.ytmp, rad.err)
        _record(fns, t_out[ko], rad.ytmp, n, p, w, rad.ftmp, out, Y, OUT, ko)
        ko += 1
    wk.meta[D_NEXT_OUT] = ko


@njit(cache=True, _nrt=False)
def _trace(wk, t, hh, kind, n_iter, rate, en):
    """One row of the step log (:data:`TRACE_COLUMNS`), while it has room."""
    k = int(wk.meta[D_TRACE_N])
    if k < wk.trace.shape[0]:
        r = wk.trace[k]
        rm = wk.radau.meta
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7] = t, hh, kind, n_iter, rate, en, rm[radau5.M_RHO], \
            rm[radau5.M_DNORM]
        wk.meta[D_TRACE_N] = k + 1


@njit(cache=True)
def run_dense(fns, y0, t_out, S, scale, bound, p, w, h, hmax, rtol, atol, wk, st, Y, OUT):
    """Radau IIA(5) (or ``auto``) over [t_out[0], t_out[-1]] with dense output on t_out.
    Returns (status, bad index, t, record count)."""
    n = y0.shape[0]
    y = y0.copy()
    out = np.zeros(NOUT)
    dy = np.zeros(n)
    _record(fns, t_out[0], y, n, p, w, dy, out, Y, OUT, 0)
    wk.meta[D_NEXT_OUT] = 1.0
    stt, bad, t, h = integrate_dense(fns, t_out[0], t_out[-1], y, n, S, scale, bound, p, w, h, hmax, rtol, atol,
                                     wk, st, out, t_out, Y, OUT)
    k = int(wk.meta[D_NEXT_OUT])
    if stt != OK:
        kk = min(k, t_out.shape[0] - 1)
        for i in range(n):
            Y[kk, i] = y[i]
        return stt, bad, t, kk
    return OK, -1, t_out[-1], t_out.shape[0]
