"""The Radau stepper's Jacobian refresh after slow Newton steps (issue 11, fourth session; see
"Refreshing the Jacobian" in :mod:`frictionlab.sim.radau`): on ``paper/lugre-1``, where a kept
Jacobian fails after almost every slow step, the refresh removes most of those failures and LU
pairs without moving the solution beyond the tolerance; on ``paper/nn-lip``, where slow steps do
not predict a failure, the running estimate keeps the refreshes off."""
from __future__ import annotations

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.sim import radau
from frictionlab.sim import simulate as simmod

_MAKE = radau.make_radau_state


def _run(monkeypatch, name, stale_rate, t_end):
    keep = []

    def make(n, ns, auto=False, trace=0):
        rw = _MAKE(n, ns, auto, trace=50_000, stale_rate=stale_rate)
        keep.append(rw)
        return rw

    monkeypatch.setattr(radau, "make_radau_state", make)
    res = simmod.simulate(fl.scenario(name).with_overrides({"simulation.t_end": t_end}))
    rw = keep[-1]
    kinds = rw.trace[:int(rw.meta[radau.M_TRACE_N]), 2]
    return res, int((kinds == 2.5).sum())


def test_refresh_removes_the_kept_jacobians_failures_on_lugre_1(monkeypatch):
    res_off, stale_off = _run(monkeypatch, "paper/lugre-1", np.inf, 10.0)
    res, stale = _run(monkeypatch, "paper/lugre-1", radau.JAC_STALE_RATE, 10.0)
    assert stale_off > 100                      # the failure mode exists here (174 in 10 s)
    assert stale <= 0.55 * stale_off            # most of them are gone (82; 3 of 4 refreshes taken)
    # both runs are held to rtol 1e-4, atol 1e-6: they agree far below the benchmark's 1e-7 m
    assert np.max(np.abs(res["x"] - res_off["x"])) < 2e-8


@pytest.mark.slow
def test_estimate_keeps_refreshes_off_where_they_do_not_pay(monkeypatch):
    res_off, _ = _run(monkeypatch, "paper/nn-lip", np.inf, 2.0)
    res, _ = _run(monkeypatch, "paper/nn-lip", radau.JAC_STALE_RATE, 2.0)
    # refreshing after every slow step would cost nn-lip ~60 % more Jacobians
    assert res.info["jacobians"] <= 1.05 * res_off.info["jacobians"]


def _run_hold(monkeypatch, name, hold_steps, t_end=10.0):
    keep = []

    def make(n, ns, auto=False, trace=0):
        rw = _MAKE(n, ns, auto, trace=50_000, hold_steps=hold_steps)
        keep.append(rw)
        return rw

    monkeypatch.setattr(radau, "make_radau_state", make)
    res = simmod.simulate(fl.scenario(name).with_overrides({"simulation.t_end": t_end}))
    rw = keep[-1]
    return res, rw.trace[:int(rw.meta[radau.M_TRACE_N])]


def test_hold_below_a_newton_failure_saves_failures_not_accuracy(monkeypatch):
    """paper/lugre-3 (Radau): the step held at 0.85 × a failed step for 20 steps."""
    res_off, _ = _run_hold(monkeypatch, "paper/lugre-3", 0.0)
    res, _ = _run_hold(monkeypatch, "paper/lugre-3", radau.HOLD_STEPS)
    assert res.info["newton_failures"] < 0.5 * res_off.info["newton_failures"]        # 970 -> 329
    assert res.info["lu_factorizations"] < 0.6 * res_off.info["lu_factorizations"]    # 6242 -> 2637
    # same tolerance (rtol 1e-6, atol 1e-8 here): the trajectories agree to the integration error
    assert np.max(np.abs(res["x"] - res_off["x"])) < 1e-9


def test_step_grows_at_most_20_percent_after_a_hold(monkeypatch):
    """After the first Newton failure, consecutive accepted Radau steps grow by ≤ 20 %, also when
    a hold ends (a version whose 20 % cap grew during the hold jumped 10× on paper/lugre-2-posdep
    at t = 9.18 s and lost accuracy there)."""
    res, T = _run_hold(monkeypatch, "paper/lugre-2-posdep", radau.HOLD_STEPS)
    kinds, h = T[:, 2], T[:, 1]
    first_fail = int(np.flatnonzero(kinds == 2.0)[0])
    acc = np.flatnonzero(kinds == 0.0)
    acc = acc[acc > first_fail]
    # an accepted step after an accepted step, followed by an accepted one (after an error-test
    # rejection the error controller may grow the step back past 20 %)
    pairs = acc[:-1][(np.diff(acc) == 1) & (kinds[acc[:-1] - 1] == 0.0)]
    assert pairs.size > 1000
    assert np.all(h[pairs + 1] <= 1.2 * h[pairs] * (1 + 1e-9))
    tight = fl.simulate(fl.scenario("paper/lugre-2-posdep").with_overrides(
        {"simulation.rtol": 1e-8, "simulation.atol": 1e-10}))
    assert np.max(np.abs(res["x"] - tight["x"])) < 2e-9     # 4e-10 m here; the bad version: 2.2e-7 m
