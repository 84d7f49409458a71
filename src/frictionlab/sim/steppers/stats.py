"""What a compiled run reports: its status code and its step statistics.

``st`` is a float64 array of :data:`N_STATS` slots, made by :func:`make_stats` and filled by the
driver and the steppers (each counts its own work: kernel calls, Jacobians, LU factorisations);
:data:`STAT_NAMES` names the counters a result reports.  A few slots hold the run's controls
rather than counts: the step budget (``ST_MAX_STEPS``), the W-method's Jacobian reuse
(``ST_JAC_EVERY``, ``ST_JAC_COUNTDOWN``), the last value of ``out[OUT_TV]`` for the total
variation (``ST_LAST_OUT``, ``ST_HAS_LAST``), and the projection of the steps to the horizon
(``ST_T_END``, ``ST_ALLOWANCE``; the last window's ``ST_CHECK_*``, ``ST_WINDOW_*`` and
``ST_PROJECTED``; see :func:`frictionlab.sim.steppers.driver.on_course`).
"""
from __future__ import annotations

import numpy as np

# ---- status codes returned by the compiled loops --------------------------------------------
OK, NONFINITE, BOUND, STEP_TOO_SMALL, MAX_STEPS, RUNAWAY = 0, 1, 2, 3, 4, 5
STATUS_TEXT = {NONFINITE: "non-finite state", BOUND: "state exceeded its bound",
               STEP_TOO_SMALL: "step size underflow", MAX_STEPS: "step budget exhausted",
               RUNAWAY: "projected steps beyond the allowance"}
#: the statuses that mean the method failed (not the solution)
SOLVER_FAILURES = (STEP_TOO_SMALL, MAX_STEPS, RUNAWAY)

# ---- the projection of the steps to the horizon (frictionlab.sim.steppers.driver.on_course) ----
#: accepted steps between two projections (the first after as many)
CHECK_EVERY = 1000
#: a run stops when its projection stayed above the allowance at every check since it first
#: did, from n₁ steps until this multiple of n₁ (a burst of small steps that its window moves
#: past falls back below it first)
CHECK_CONFIRM = 2.0
#: no run stops before it has taken this share of its allowance (a start-up transient of small
#: steps would project far beyond it: 0.13 of it on servo/1khz/lugre-known over its first 2000 steps)
CHECK_FROM = 1e-3

# ---- run statistics (float64 array ``st``; slots by name) -----------------------------------
(ST_ACCEPTED, ST_REJECTED, ST_TV, ST_LAST_OUT, ST_HAS_LAST, ST_MAX_STEPS, ST_JAC_COUNTDOWN, ST_JAC_EVERY,
 ST_NEWTON_RHS, ST_JACOBIANS, ST_LU, ST_NEWTON_FAILURES, ST_EVENTS, ST_EXPLICIT, ST_EXPLICIT_RHS, ST_SWITCHES,
 ST_T_END, ST_ALLOWANCE, ST_CHECK_T, ST_CHECK_N, ST_CHECK_EVENTS, ST_CAND_T, ST_CAND_N, ST_CAND_EVENTS,
 ST_NEXT_CHECK, ST_CHECK_FROM, ST_OVER_FROM, ST_PROJECTED, ST_PROJECTED_MAX, ST_WINDOW_DT, ST_WINDOW_STEPS,
 ST_WINDOW_EVENTS, N_STATS) = range(33)
STAT_NAMES = {ST_ACCEPTED: "steps", ST_REJECTED: "rejected_steps", ST_NEWTON_RHS: "newton_rhs_evals",
              ST_JACOBIANS: "jacobians", ST_LU: "lu_factorizations", ST_NEWTON_FAILURES: "newton_failures",
              ST_EVENTS: "events", ST_EXPLICIT: "explicit_steps", ST_EXPLICIT_RHS: "explicit_rhs_evals",
              ST_SWITCHES: "method_switches"}


def make_stats(max_steps: float, jac_every: int = 1, t_start: float = 0.0, t_end: float = 0.0,
               allowance: float = 0.0) -> np.ndarray:
    """A fresh ``st``: at most ``max_steps`` accepted steps; the W-method refreshes its Jacobian
    every ``jac_every`` steps; a run from ``t_start`` to ``t_end`` (s) whose steps, projected to
    ``t_end`` from the last windows, exceed ``allowance`` stops with :data:`RUNAWAY` (0: never)."""
    st = np.zeros(N_STATS)
    st[ST_MAX_STEPS] = float(max_steps)
    st[ST_JAC_EVERY] = float(jac_every)
    st[ST_T_END] = float(t_end)
    st[ST_ALLOWANCE] = float(allowance)
    st[ST_CHECK_T] = st[ST_CAND_T] = float(t_start)
    st[ST_NEXT_CHECK] = CHECK_EVERY
    st[ST_CHECK_FROM] = CHECK_FROM * float(allowance)
    return st


def stats_dict(st: np.ndarray) -> dict:
    """The named counters of ``st`` (:data:`STAT_NAMES`) as integers."""
    return {name: int(st[i]) for i, name in STAT_NAMES.items()}
