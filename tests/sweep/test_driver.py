"""The driver's per-batch work: rows_frame gives the frame of the plain pandas construction, and
the local cluster's housekeeping intervals reach its processes."""
import math

import numpy as np
import pandas as pd
import pytest

from frictionlab.sweep.runner import HOUSEKEEPING, METRIC_COLUMNS, _WORKER_ENV, _front, rows_frame

from ..fresh_python import run_fresh


def _reference(rows, keys):
    """The frame as it was built before: pd.DataFrame(rows), then the column conversions."""
    df = pd.DataFrame(rows)
    for m in METRIC_COLUMNS:
        if m not in df:
            df[m] = np.nan
    front = list(_front(keys))
    rest = [c for c in df.columns if c not in front]
    df["run"] = df["run"].astype("int64")
    df["message"] = (df["message"] if "message" in df else pd.Series("", index=df.index)).fillna("").astype(str)
    for c in (*METRIC_COLUMNS, *rest):
        if c not in keys and c not in ("status", "message"):
            df[c] = df[c].astype("float64")
    return df[front + rest]


def _ok(i, inputs, rng):
    row = {"run": i, **inputs, "status": "ok", "message": ""}
    row.update({m: float(rng.normal()) for m in METRIC_COLUMNS})
    row.update(e_ss=1e-8 * i, metric_window_s=2.0, settling_time_s=0.25, run_time_s=0.012)
    return row


def _failed(i, inputs, status="error", message="ConfigError: friction.fs must be >= fc"):
    return {"run": i, **inputs, "status": status, "message": message, "run_time_s": 0.002}


def _cases():
    rng = np.random.default_rng(3)
    mc = [_ok(i, {"friction.fs": np.float64(1.0 + 0.01 * i), "plant.m": float(i)}, rng) for i in range(90)]
    mc[7] = _failed(7, {"friction.fs": np.float64(0.5), "plant.m": 7.0})
    grid = [_ok(0, {"friction.model": "dahl", "controller.n": 3}, rng),
            _failed(1, {"friction.model": "lugre", "controller.n": 5}, "diverged", "x = 1e9 at t = 0.2 s")]
    reference = [_ok(0, {"plant.m": 1.0}, rng), _ok(1, {"plant.m": 2.0}, rng)]
    for r in reference:                        # scipy counts no steps: those columns absent
        r.pop("steps"), r.pop("rejected_steps")
    all_failed = [_failed(0, {"plant.m": -1.0}), _failed(1, {"plant.m": -2.0})]
    no_keys = [_ok(4, {}, rng)]
    return [(mc, ("friction.fs", "plant.m")), (grid, ("friction.model", "controller.n")),
            (reference, ("plant.m",)), (all_failed, ("plant.m",)), (no_keys, ())]


@pytest.mark.parametrize("rows, keys", _cases())
def test_rows_frame_is_the_plain_pandas_frame(rows, keys):
    got, want = rows_frame(rows, keys), _reference(rows, keys)
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    assert list(got.columns) == list(want.columns) and list(got.dtypes) == list(want.dtypes)
    assert got["run"].dtype == np.int64 and got["message"].map(type).eq(str).all()
    failed = got["status"] != "ok"
    assert got.loc[failed, "rms_e"].map(math.isnan).all()


def test_the_housekeeping_intervals_reach_the_cluster_processes():
    # the workers read them from the environment they start with, the driver's scheduler and
    # nannies from the configuration set around their creation
    assert _WORKER_ENV["DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL"] == HOUSEKEEPING["distributed.admin.tick.interval"]
    assert _WORKER_ENV["DASK_DISTRIBUTED__WORKER__MEMORY__MONITOR_INTERVAL"] == "1s"
    import dask

    with dask.config.set(HOUSEKEEPING):
        assert dask.config.get("distributed.admin.system-monitor.interval") == "5s"


def test_a_worker_imports_none_of_the_drivers_table_libraries():
    """A worker unpickles frictionlab.sweep.batch.run_batch: the package and that module import
    no pandas, Parquet, store or summary (its start-up is on the cores its runs need)."""
    code = ("import sys, pickle\nfrom frictionlab.sweep.runner import run_batch\n"
            "print(run_batch.__module__)\n"
            "blob = pickle.dumps(run_batch)\n"
            "for m in [m for m in sys.modules if m.startswith(('frictionlab', 'pandas', 'pyarrow'))]:\n"
            "    del sys.modules[m]\n"
            "pickle.loads(blob)\n"
            "print(','.join(m for m in ('pandas', 'pyarrow', 'frictionlab.sweep.store', 'frictionlab.sweep.summary',"
            " 'frictionlab.sweep.runner') if m in sys.modules))")
    stdout = run_fresh(code)
    module, heavy = (stdout.splitlines() + [""])[:2]
    assert module == "frictionlab.sweep.batch" and heavy == "", stdout
