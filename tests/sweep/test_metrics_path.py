"""The sweep's metrics-only run path gives the metrics and verdict of the full ``simulate`` bit for bit."""
import math

import numpy as np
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
    # the reference solver counts no steps: an ok row without the engine's step columns, the
    # same both ways, its error metrics those of fl.simulate on the reference path
    ov = {"simulation.t_end": 0.5, "simulation.solver": "reference"}
    fast, full = run_one(base, ov), run_one(base, ov, full=True)
    fast.pop("wall_time_s"), full.pop("wall_time_s")
    assert fast == full and fast["status"] == "ok", fast
    assert "steps" not in fast and "rejected_steps" not in fast
    ref = fl.simulate(base.with_overrides(ov))
    assert fast["rms_e"] == ref.metrics["rms_e"] and fast["max_abs_u"] == ref.metrics["max_abs_u"]


def test_the_summary_leaves_out_a_metric_no_run_reported():
    """A reference-solver sweep has no step counts: its summary has no steps row (no row of NaN),
    and a sweep whose runs all failed has an empty table."""
    import pandas as pd

    from frictionlab.sweep.runner import rows_frame
    from frictionlab.sweep.summary import summarize

    base = fl.scenario("baseline/pd")
    rows = [{"run": i, **run_one(base, {"simulation.t_end": 0.3, "simulation.solver": "reference"}), "run_time_s": 0.1}
            for i in range(2)]
    table, counts = summarize(rows_frame(rows, ()), 2)
    assert counts["ok"] == 2 and "steps" not in table.index and "rejected_steps" not in table.index
    assert table.loc["rms_e", "n"] == 2 and np.isfinite(table.to_numpy(dtype=float)).all()
    failed = pd.DataFrame({"run": [0, 1], "status": ["error", "diverged"], "message": ["a", "b"]})
    assert summarize(failed, 2)[0].empty
