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
    res_off, stale_off = _run(monkeypatch, "paper/lugre-1", np.inf, 2.0)
    res, stale = _run(monkeypatch, "paper/lugre-1", radau.JAC_STALE_RATE, 2.0)
    assert stale_off > 40                       # the failure mode exists here (≈ 70 in 2 s)
    assert stale <= 0.4 * stale_off             # most of them are gone (3 of 4 refreshes taken)
    assert res.info["lu_factorizations"] < 0.95 * res_off.info["lu_factorizations"]
    # both runs are held to rtol 1e-4, atol 1e-6: they agree far below the benchmark's 1e-7 m
    assert np.max(np.abs(res["x"] - res_off["x"])) < 2e-8


@pytest.mark.slow
def test_estimate_keeps_refreshes_off_where_they_do_not_pay(monkeypatch):
    res_off, _ = _run(monkeypatch, "paper/nn-lip", np.inf, 2.0)
    res, _ = _run(monkeypatch, "paper/nn-lip", radau.JAC_STALE_RATE, 2.0)
    # refreshing after every slow step would cost nn-lip ~60 % more Jacobians
    assert res.info["jacobians"] <= 1.05 * res_off.info["jacobians"]
