"""Family 6: sweep folders — locks, failed starts, foreign parts, bad --scheduler, Ctrl-C."""
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from frictionlab.errors import ConfigError
from frictionlab.sweep import run_sweep
from frictionlab.sweep import runner as runner_mod
from frictionlab.sweep import store as store_mod

from .conftest import write_spec

SRC = str(Path(__file__).resolve().parents[2] / "src")
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [SRC, os.environ.get("PYTHONPATH")]))}
TIMING = ["wall_time_s", "run_time_s"]


def _det(df):
    return df.drop(columns=TIMING).sort_values("run").reset_index(drop=True)


def test_a_live_lock_refuses_a_stale_one_is_taken_over(client, mc_spec, tmp_path):
    spec, out = mc_spec(n=4, bs=2), tmp_path / "locked"
    run_sweep(spec, out, client=client, progress=False)
    assert not (out / "sweep.lock").exists()                   # released at the end
    owner = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        lock = {"pid": owner.pid, "host": socket.gethostname(), "start": store_mod._proc_start(owner.pid),
                "since": "earlier"}
        (out / "sweep.lock").write_text(json.dumps(lock))
        with pytest.raises(ConfigError, match=f"in use by another sweep \\(PID {owner.pid}"):
            run_sweep(spec, out, client=client, progress=False, resume=True)
    finally:
        owner.kill()
        owner.wait()
    notes = []
    res = run_sweep(spec, out, client=client, progress=False, resume=True, announce=notes.append)
    assert res.complete and any(f"stale lock" in n and str(owner.pid) in n for n in notes)
    # a lock held on another machine cannot be checked: refused, with the way out
    (out / "sweep.lock").write_text(json.dumps({**lock, "host": "elsewhere"}))
    with pytest.raises(ConfigError, match="on elsewhere.*delete"):
        run_sweep(spec, out, client=client, progress=False, resume=True)


def test_failed_start_leaves_no_folder(client, mc_spec, tmp_path, monkeypatch):
    spec, out = mc_spec(n=4, bs=2), tmp_path / "never"
    monkeypatch.setattr(runner_mod, "CONNECT_TIMEOUT_S", 1.0)
    with pytest.raises(ConfigError, match="cannot connect"):
        run_sweep(spec, out, scheduler="tcp://127.0.0.1:1", progress=False)
    assert not out.exists() and not list(tmp_path.glob(".frictionlab-new-*"))

    def broken(df, path):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(store_mod, "_atomic_write_parquet", broken)
    with pytest.raises(ConfigError, match="cannot write the sweep inputs|cannot create the sweep folder"):
        run_sweep(spec, out, client=client, progress=False)
    assert not out.exists() and not list(tmp_path.glob(".frictionlab-new-*"))
    monkeypatch.undo()
    assert run_sweep(spec, out, client=client, progress=False).complete     # the same command now works


def test_interrupted_before_the_first_part_leaves_no_folder(client, mc_spec, tmp_path, monkeypatch):
    spec, out = mc_spec(n=4, bs=2), tmp_path / "early"

    def ctrl_c(self, rows):  # Ctrl-C as the first batch comes back, before it is written
        raise KeyboardInterrupt
    monkeypatch.setattr(store_mod.SweepStore, "write_part", ctrl_c)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, out, client=client, progress=False)
    assert not out.exists()          # nothing recorded: nothing left that would block the same command
    monkeypatch.undo()
    assert run_sweep(spec, out, client=client, progress=False).complete


def test_a_part_from_another_sweep_is_set_aside_and_rerun(client, mc_spec, tmp_path):
    a_spec, b_spec = mc_spec(n=6, bs=2, seed=7, name="a.toml"), mc_spec(n=6, bs=2, seed=8, name="b.toml")
    a, b = tmp_path / "a", tmp_path / "b"
    ref = run_sweep(a_spec, a, client=client, progress=False).results
    run_sweep(b_spec, b, client=client, progress=False)
    # replace A's part holding runs 0-1 by B's part of the same runs (another seed: other inputs)
    pa = next(p for p in (a / "runs").glob("part-*.parquet") if pd.read_parquet(p)["run"].min() == 0)
    pb = next(p for p in (b / "runs").glob("part-*.parquet") if pd.read_parquet(p)["run"].min() == 0)
    pa.unlink()
    shutil.copy(pb, a / "runs" / pb.name)
    notes = []
    res = run_sweep(a_spec, a, client=client, progress=False, resume=True, announce=notes.append)
    assert res.ran == 2 and len(res.results) == 6
    assert any(pb.name in n and "does not belong to this sweep" in n and "friction.fs" in n for n in notes)
    assert (a / "runs" / pb.with_suffix(".foreign").name).exists()
    pd.testing.assert_frame_equal(_det(res.results), _det(ref))


def test_corrupt_spec_record(client, mc_spec, tmp_path, err):
    spec, out = mc_spec(n=4, bs=2), tmp_path / "c"
    run_sweep(spec, out, client=client, progress=False)
    (out / "inputs.parquet").write_bytes(b"garbage")
    notes = []
    assert run_sweep(spec, out, client=client, progress=False, resume=True, announce=notes.append).complete
    assert any("inputs.parquet" in n and "rewritten" in n for n in notes)
    (out / "spec.json").write_text("{not json")
    err(["sweep", spec, "--out", out, "--resume", "--scheduler", client.scheduler.address], "spec.json",
        "spec record is corrupt")
    (out / "spec.json").write_text("[]")
    err(["sweep", spec, "--out", out, "--resume", "--scheduler", client.scheduler.address], "spec record is corrupt")


def test_a_folder_of_other_files_is_not_a_sweep(mc_spec, tmp_path, err):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep")
    err(["sweep", mc_spec(n=2), "--out", out, "--scheduler", "tcp://127.0.0.1:1"], "not a sweep")
    assert (out / "notes.txt").read_text() == "keep" and sorted(p.name for p in out.iterdir()) == ["notes.txt"]


@pytest.mark.parametrize("address, needle", [
    ("foo://bar", "PROTOCOL://HOST:PORT"),
    ("tcp://host:abc", "PROTOCOL://HOST:PORT"),
    ("tcp://host:99999", "port 99999"),
    ("tcp://host:0", "port 0"),
    ("tcp://", "PROTOCOL://HOST:PORT"),
    ("", "--scheduler"),
    ("127.0.0.1:8786", "PROTOCOL://HOST:PORT"),
])
def test_bad_scheduler_is_one_line_and_starts_nothing(mc_spec, tmp_path, err, address, needle):
    out = tmp_path / "o"
    err(["sweep", mc_spec(n=2), "--out", out, "--scheduler", address], needle)
    assert not out.exists()


def test_sweep_of_ten_million_runs_is_refused_with_its_estimate(tmp_path, err):
    spec = write_spec(tmp_path / "big.toml", 'scenario = "baseline/pd"\nsamples = 10000000\nseed = 1\n'
                      '[monte_carlo]\n"plant.m" = { dist = "uniform", rel = 0.1 }\n')
    line = err(["sweep", spec, "--out", tmp_path / "big", "--workers", "1"], "10,000,000 runs", "--force",
               "results ≈", "GB", " h")
    assert not (tmp_path / "big").exists()
    from frictionlab.sweep import load_spec

    sp = load_spec(spec)
    e = runner_mod.estimate_sweep(sp, workers=8)
    # 10^7 runs of 15 columns of 8 bytes plus a 64-byte message: 1.84 GB; hours even on 8 workers
    assert e["memory_bytes"] == 10 ** 7 * (15 * 8 + 64) and e["seconds"] > runner_mod.SWEEP_REFUSE_SECONDS
    with pytest.raises(ConfigError, match="--force runs it anyway") as exc:      # the API: a typed error
        run_sweep(sp, tmp_path / "big", workers=8, progress=False)
    assert "≈" in str(exc.value) and "results above 1 GB" in str(exc.value) and not (tmp_path / "big").exists()
    notes = []
    runner_mod.check_sweep_budget(sp, workers=8, force=True, announce=notes.append)    # forced: announced only
    assert len(notes) == 1 and notes[0].startswith("sweep: 10,000,000 runs") and notes[0].endswith("(forced)")
    assert line.count("≈") >= 2


def test_unreachable_scheduler_is_reported_within_seconds(mc_spec, tmp_path, err):
    t0 = time.perf_counter()
    err(["sweep", mc_spec(n=2), "--out", tmp_path / "o", "--scheduler", "tcp://127.0.0.1:1"], "cannot connect",
        "tcp://127.0.0.1:1")
    assert time.perf_counter() - t0 < runner_mod.CONNECT_TIMEOUT_S + 3.0 and runner_mod.CONNECT_TIMEOUT_S <= 5
    assert not (tmp_path / "o").exists()


def test_the_driver_submits_a_few_tasks_at_a_time(client, mc_spec, tmp_path):
    """Only the tasks in flight exist (3 per worker), however many runs the sweep has."""
    in_flight = []
    res = run_sweep(mc_spec(n=40, bs=1), tmp_path / "w", client=client, progress=False,
                    on_batch=lambda df: in_flight.append(len(client.futures)))
    assert res.complete and len(in_flight) == 40
    # the tasks in flight, the one just finished and the scattered base scenario (40 + 1 before)
    assert max(in_flight) <= runner_mod.IN_FLIGHT_PER_WORKER * 2 + 2


def test_batch_sizes_follow_the_measured_run_cost():
    nb = runner_mod.next_batch_size
    assert nb(10_000, 2, [], 5e-3) == 32                 # before any run: a small first batch
    assert nb(10_000, 2, [], 0.2) == 1                   # a slow estimate: one run per task
    assert nb(10_000, 2, [0.01] * 50, 5e-3) == 100       # 1 s of work at 10 ms per run
    assert nb(100_000, 2, [1e-5] * 50, 5e-3) == runner_mod.MAX_BATCH
    assert nb(400, 2, [0.01] * 50, 5e-3) == 50           # a quarter of the rest per worker
    assert nb(40, 2, [0.05] * 50, 5e-3) == 5             # the tail still spreads: 40 / (4 x 2) ...
    assert nb(40, 2, [0.001] * 50, 5e-3) == 40           # ... unless its tasks would hold < 0.2 s of work
    assert nb(1, 2, [0.001], 5e-3) == 1


def test_an_old_store_with_an_error_column_is_read_and_resumed(client, tmp_path):
    """Sweeps written before the message column was renamed (issue 26) keep working."""
    out = tmp_path / "old"
    grid = {"scenario": "baseline/pd", "fixed": {"simulation.t_end": 0.5}, "batch_size": 2,
            "grid": {"plant.m": [-1.0, -0.5, 1.0, 1.2]}}          # runs 0, 1: errors (m <= 0); 2, 3: ok

    def stop(df):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(grid, out, client=client, progress=False, on_batch=stop)
    (part,) = list((out / "runs").glob("part-*.parquet"))        # whichever batch finished first
    old = pd.read_parquet(part).rename(columns={"message": "error"})
    old.to_parquet(part, index=False)
    res = run_sweep(grid, out, client=client, progress=False, resume=True)
    df = res.results
    assert res.ran == 2 and len(df) == 4 and "error" not in df.columns and "message" in df.columns
    for r, msg in zip(old["run"], old["error"]):
        assert df.set_index("run").loc[r, "message"] == msg
    assert all("plant.m" in df.set_index("run").loc[r, "message"] for r in (0, 1))
    from frictionlab.sweep import summarize

    _, counts = summarize(df.rename(columns={"message": "error"}), 4)   # an old results table
    assert counts["error"] == 2 and counts["ok"] == 2 and "plant.m" in counts["reasons"][0][2]


NOTE = " — the finished runs are saved; run the same command with --resume to continue"


def _signalled_sweep(tmp_path, sig, to_group=True, samples=3000, extra=()):
    """Start `frictionlab sweep` in its own session, send ``sig`` once 3 parts exist; return
    (exit code, stderr lines, seconds from the signal to the exit, the folder, the spec)."""
    spec = write_spec(tmp_path / "mc.toml", f'scenario = "baseline/pd"\nsamples = {samples}\nseed = 3\n'
                      + ('batch_size = 2\n' if samples <= 3000 else '')
                      + '[fixed]\n"simulation.t_end" = 10.0\n[monte_carlo]\n"friction.fs" = { dist = "uniform", rel = 0.3 }\n')
    out = tmp_path / "o"
    busy = socket.socket()
    try:  # hold the default dashboard port: the sweep must not warn about it
        busy.bind(("127.0.0.1", 8787))
        busy.listen()
    except OSError:
        pass
    cmd = [sys.executable, "-m", "frictionlab.cli", "sweep", str(spec), "--out", str(out), "--workers", "2",
           "--no-progress", "--no-figures", *extra]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV, start_new_session=True)
    try:
        t0 = time.time()
        while len(list((out / "runs").glob("part-*.parquet"))) < 3:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.time() - t0 < 180
            time.sleep(0.05)
        t_sig = time.time()
        if to_group:
            os.killpg(proc.pid, sig)                     # what Ctrl-C in a terminal does
        else:
            os.kill(proc.pid, sig)                       # what `kill PID` or a batch system's limit does
        _, err = proc.communicate(timeout=60)
        dt = time.time() - t_sig
    finally:
        busy.close()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    left = []
    for _ in range(50):  # every process of the sweep's session is gone within a few seconds
        ps = subprocess.run(["ps", "-eo", "sid=,pid=,stat=,args="], capture_output=True, text=True).stdout.splitlines()
        left = [line for line in ps if line.split()[0] == str(proc.pid)]
        if not left:
            break
        time.sleep(0.2)
    assert not left, f"processes of the sweep outlived it: {left}"
    assert not (out / "sweep.lock").exists()
    return proc.returncode, err.decode().strip().splitlines(), dt, out, spec


def _rows(out):
    return pd.concat([pd.read_parquet(p) for p in (out / "runs").glob("part-*.parquet")])


def test_cli_ctrl_c_ends_every_dask_process_with_one_line(tmp_path):
    rc, lines, _, out, _ = _signalled_sweep(tmp_path, signal.SIGINT)
    assert rc == 130 and lines == ["frictionlab: interrupted" + NOTE], lines
    done = _rows(out)
    assert 0 < len(done) < 3000 and done["run"].is_unique


@pytest.mark.parametrize("to_group", [False, True], ids=["pid", "group"])
def test_cli_sigterm_is_like_ctrl_c_and_the_sweep_resumes(client, tmp_path, to_group):
    """SIGTERM (issue 30 family 5): one line, exit 143, no resource_tracker warning, rows saved, --resume completes."""
    rc, lines, _, out, spec = _signalled_sweep(tmp_path, signal.SIGTERM, to_group, samples=100)
    assert rc == 143 and lines == ["frictionlab: terminated" + NOTE], lines
    before = _rows(out)
    assert 0 < len(before) < 100 and before["run"].is_unique
    res = run_sweep(spec, out, client=client, progress=False, resume=True)
    assert res.complete and res.ran == 100 - len(before) and res.results["run"].tolist() == list(range(100))
    kept = res.results.set_index("run").loc[before["run"], "run_time_s"]
    assert (kept.to_numpy() == before["run_time_s"].to_numpy()).all()       # kept, not run again


def test_cli_ctrl_c_of_a_huge_sweep_is_one_line_and_prompt(tmp_path):
    """10^6 runs (forced past the estimate): Ctrl-C cancels the few tasks in flight, not a million."""
    rc, lines, dt, out, _ = _signalled_sweep(tmp_path, signal.SIGINT, samples=10 ** 6, extra=("--force",))
    assert rc == 130 and len(lines) == 2, lines
    assert lines[0].startswith("frictionlab: sweep: 1,000,000 runs") and lines[0].endswith("(forced)")
    assert lines[1] == "frictionlab: interrupted" + NOTE
    assert dt < 30, f"{dt:.1f} s from Ctrl-C to the exit"
    assert _rows(out)["run"].is_unique
