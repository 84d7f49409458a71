"""Sweeps on a 2-worker LocalCluster: rows, statuses, reproducibility, kill + resume, CLI."""
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from frictionlab.cli import main
from frictionlab.errors import ConfigError
from frictionlab.sweep import METRIC_COLUMNS, run_sweep, summarize

from .conftest import write_spec

TIMING = ["wall_time_s", "run_time_s"]        # the only columns allowed to differ between reruns
INPUTS = ["friction.fs", "friction.fc", "plant.m", "controller.k1"]


def _deterministic(df):
    return df.drop(columns=TIMING).sort_values("run").reset_index(drop=True)


def test_small_monte_carlo_rows_and_files(client, mc_spec, tmp_path):
    out = tmp_path / "o"
    res = run_sweep(mc_spec(n=12, bs=3), out, client=client, progress=False)
    df = res.results
    assert res.complete and res.ran == 12 and res.n_workers == 2 and res.batch_size == 3
    assert df["run"].tolist() == list(range(12))
    assert list(df.columns[:7]) == ["run", *INPUTS, "status", "message"]
    ok = df[df["status"] == "ok"]
    assert set(df["status"]) <= {"ok", "diverged", "solver_failed", "error"}
    assert len(ok) >= 10                                      # a few may violate fs >= fc
    assert not ok[list(METRIC_COLUMNS) + ["run_time_s"]].isna().any().any()
    assert (ok["message"] == "").all() and (df.loc[df.status != "ok", "message"] != "").all()
    assert len(list((out / "runs").glob("part-*.parquet"))) == 4
    assert pd.read_parquet(out / "results.parquet").equals(df)
    meta = json.loads((out / "spec.json").read_text())
    assert meta["n_runs"] == 12 and len(meta["hash"]) == 64
    assert pd.read_parquet(out / "inputs.parquet")[INPUTS].equals(df[INPUTS])


def test_diverged_and_error_runs_are_recorded_not_fatal(client, tmp_path):
    spec = {"scenario": "baseline/pd", "fixed": {"simulation.t_end": 0.5}, "batch_size": 2,
            "grid": {"simulation.max_steps": [100, 50000], "plant.m": [-1.0, 1.0, 1.2]}}
    df = run_sweep(spec, tmp_path / "g", client=client, progress=False).results
    st = dict(zip(zip(df["simulation.max_steps"], df["plant.m"]), df["status"]))
    assert st == {(100, -1.0): "error", (100, 1.0): "solver_failed", (100, 1.2): "solver_failed",
                  (50000, -1.0): "error", (50000, 1.0): "ok", (50000, 1.2): "ok"}
    err = df.set_index("run")["message"]
    assert "plant.m" in err[0] and "-1.0" in err[0]
    assert "solver failed" in err[1] and "step budget" in err[1]
    table, counts = summarize(df, 6)
    reasons = counts.pop("reasons")
    assert counts == {"ok": 2, "saturated": 0, "unbounded": 0, "diverged": 0, "solver_failed": 2, "error": 2,
                      "runs": 6, "expected": 6, "failure_rate": 4 / 6}
    assert [(s, c) for s, c, _ in reasons] == [("solver_failed", 2), ("error", 2)]
    assert "step budget" in dict((s, m) for s, _, m in reasons)["solver_failed"]
    assert table.loc["rms_e", "n"] == 2


def test_seeded_reproducibility(client, mc_spec, tmp_path):
    spec = mc_spec(n=10, bs=4)
    a = run_sweep(spec, tmp_path / "a", client=client, progress=False).results
    b = run_sweep(spec, tmp_path / "b", client=client, progress=False, batch_size=3).results
    pd.testing.assert_frame_equal(_deterministic(a), _deterministic(b))
    assert a[INPUTS].equals(b[INPUTS])
    c = run_sweep(mc_spec(n=10, seed=8, name="c.toml"), tmp_path / "c", client=client, progress=False).results
    assert not np.array_equal(a["friction.fs"], c["friction.fs"])


def test_interrupted_in_process_then_resumed(client, mc_spec, tmp_path):
    spec, out = mc_spec(n=20, bs=2), tmp_path / "r"
    seen = []

    def stop_after_three(df):
        seen.append(len(df))
        if len(seen) == 3:
            raise KeyboardInterrupt          # what Ctrl-C does mid-sweep

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, client=client, progress=False, on_batch=stop_after_three)
    parts = list((out / "runs").glob("part-*.parquet"))
    assert len(parts) == 3
    with pytest.raises(ConfigError, match="--resume"):
        run_sweep(spec, out, client=client, progress=False)
    res = run_sweep(spec, out, client=client, progress=False, resume=True)
    assert res.ran == 14 and len(res.results) == 20 and res.results["run"].is_unique
    assert res.results["run"].tolist() == list(range(20))
    ref = run_sweep(spec, tmp_path / "ref", client=client, progress=False).results
    pd.testing.assert_frame_equal(_deterministic(res.results), _deterministic(ref))
    again = run_sweep(spec, out, client=client, progress=False, resume=True)   # nothing left
    assert again.ran == 0 and len(again.results) == 20


def test_resume_with_another_spec_is_config_error(client, mc_spec, tmp_path):
    out = tmp_path / "x"
    run_sweep(mc_spec(n=4, bs=2), out, client=client, progress=False)
    with pytest.raises(ConfigError, match="spec differs"):
        run_sweep(mc_spec(n=4, seed=99, name="other.toml"), out, client=client, progress=False, resume=True)


def test_cli_killed_subprocess_then_resumed(client, mc_spec, tmp_path, capsys):
    """Kill `frictionlab sweep` (SIGKILL, no clean-up) once some parts exist; --resume completes it."""
    n = 60
    spec, out = mc_spec(n=n, bs=2, t_end=2.0), tmp_path / "killed"
    addr = client.scheduler.address
    cmd = [sys.executable, "-m", "frictionlab.cli", "sweep", str(spec), "--out", str(out),
           "--scheduler", addr, "--no-progress", "--no-figures"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        t0 = time.time()
        while len(list((out / "runs").glob("part-*.parquet"))) < 4:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.time() - t0 < 60
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(10)
    n_parts = len(list((out / "runs").glob("part-*.parquet")))
    before = pd.concat([pd.read_parquet(p) for p in (out / "runs").glob("part-*.parquet")])
    assert 4 <= n_parts < n // 2 and before["run"].is_unique and len(before) < n
    assert not (out / "results.parquet").exists()
    with capsys.disabled():
        print(f"\nkilled after {len(before)} of {n} runs in {n_parts} parts")
    rc = main(["sweep", str(spec), "--out", str(out), "--scheduler", addr, "--resume", "--no-progress"])
    assert rc == 0
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == n and df["run"].is_unique and df["run"].tolist() == list(range(n))
    # the rows recorded before the kill were kept, not rerun
    kept = df.set_index("run").loc[before["run"], "run_time_s"]
    assert np.array_equal(kept.to_numpy(), before["run_time_s"].to_numpy())
    for f in ("summary.csv", "summary.md", "figures/histograms.png", "figures/worst_runs.png"):
        assert (out / f).stat().st_size > 0
    printed = capsys.readouterr().out
    assert "failure rate" in printed and "p95" in printed


def test_cli_grid_heatmaps(client, tmp_path, capsys):
    spec = write_spec(tmp_path / "grid.toml", """
scenario = "baseline/pd"
[fixed]
"simulation.t_end" = 3.0
[grid]
controller.k1 = [20.0, 50.0, 100.0]
controller.lambda = { start = 2.0, stop = 8.0, num = 3 }
""")
    out = tmp_path / "g"
    assert main(["sweep", str(spec), "--out", str(out), "--scheduler", client.scheduler.address,
                 "--no-progress"]) == 0
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == 9 and (df["status"] == "ok").all()
    for m in ("rms_e_final", "rms_e", "rms_u"):
        assert (out / "figures" / f"heatmap_{m}.png").stat().st_size > 0
    summ = pd.read_csv(out / "summary.csv", index_col=0)
    assert list(summ.columns) == ["n", "mean", "std", "min", "p5", "median", "p95", "max"]
    assert summ.loc["rms_e", "n"] == 9
    assert summ.loc["rms_e", "max"] == pytest.approx(df["rms_e"].max(), rel=1e-5)
    # larger k1 and lambda, smaller final tracking error (last 2 s of 3 s): 13.7 mm -> 1.76 mm
    e = df.set_index(["controller.k1", "controller.lambda"])["rms_e_final"]
    assert e[(20.0, 2.0)] == pytest.approx(0.01374, rel=0.02) and e[(100.0, 8.0)] == pytest.approx(0.001758, rel=0.02)
    assert e.idxmin() == (100.0, 8.0) and e.idxmax() == (20.0, 2.0)
    assert main(["sweep", str(spec), "--out", str(out), "--scheduler", client.scheduler.address]) == 2
    assert "--resume" in capsys.readouterr().err


def test_task_failure_counts_as_lost_and_resume_recovers(client, mc_spec, tmp_path):
    spec, out = mc_spec(n=6, bs=2), tmp_path / "lost"

    def flaky(base, ov):  # pickled by value (a closure): an exception outside run_one fails the task
        if ov["plant.m"] > 0:
            raise MemoryError("simulated worker-level failure")
        return {}

    res = run_sweep(spec, out, client=client, progress=False, run_fn=flaky)
    assert res.lost == 6 and res.ran == 0 and not res.complete and "MemoryError" in res.task_errors[0]
    res = run_sweep(spec, out, client=client, progress=False, resume=True)
    assert res.complete and res.ran == 6
