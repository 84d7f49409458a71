"""The sweep's metrics-only run path gives the metrics and verdict of the full ``simulate`` bit for bit."""
import math

import pytest

import frictionlab as fl
from frictionlab.sweep import run_one
from frictionlab.sweep.runner import METRIC_COLUMNS

TIMED = {"wall_time_s"}      # the compiled loop's own wall time differs between any two runs


def _same_row(a, b):
    assert a["status"] == b["status"] and a["message"] == b["message"]
    assert set(a) == set(b)
    for k in set(a) - TIMED - {"status", "message"}:
        assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), k     # exact, not approx


@pytest.mark.parametrize("name, overrides", [
    ("paper/lugre-1", {"simulation.t_end": 3.0, "friction.fs": 1.31, "plant.m": 0.83}),   # the benchmark's case
    ("paper/lip-1", {"simulation.t_end": 2.0, "plant.m": 1.2}),            # its controller derives channels
    ("servo/1khz/pid", {"simulation.t_end": 3.0, "actuator.u_max": 2.0}),  # the sampled loop; saturated
])
def test_metrics_only_equals_full_simulate(name, overrides):
    base = fl.scenario(name)
    fast, full = run_one(base, overrides), run_one(base, overrides, full=True)
    _same_row(fast, full)
    assert set(METRIC_COLUMNS) <= set(fast)
    ref = fl.simulate(base.with_overrides(overrides))
    for k in METRIC_COLUMNS:
        if k not in TIMED:
            assert fast[k] == float(ref.metrics[k]), k
    if "actuator.u_max" in overrides:
        assert fast["status"] == "saturated" and "actuator.u_max = 2 N" in fast["message"]
        assert fast["max_abs_u"] == 2.0


def test_failures_and_the_reference_solver_are_the_same_rows():
    base = fl.scenario("baseline/pd")
    for ov in ({"simulation.t_end": 0.5, "simulation.max_steps": 100}, {"plant.m": -1.0}):
        fast, full = run_one(base, ov), run_one(base, ov, full=True)
        assert fast == full and fast["status"] in ("solver_failed", "error")
    # the reference solver reports no rejected steps: the same row (an error naming it) both ways
    ov = {"simulation.t_end": 0.5, "simulation.solver": "reference"}
    fast, full = run_one(base, ov), run_one(base, ov, full=True)
    assert fast == full and "rejected_steps" in fast["message"]
