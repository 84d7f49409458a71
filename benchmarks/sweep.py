"""Benchmark: Monte Carlo throughput with every run held to the accuracy, and ``frictionlab sweep``.

Run on demand (``.venv/bin/python benchmarks/sweep.py``); never part of the tests.  Parts
(``--parts``, default ``accuracy,cli``):

``accuracy``
    A Monte Carlo of ``--mc-runs`` (200) variants of ``paper/lugre-1`` (T = 10 s;
    friction.fs and plant.m uniform ±30 %, drawn as ``frictionlab sweep`` draws them), one
    process, compile excluded.  Every run is compared with a tight reference of its own
    (max |x − x_ref| on the 0.01-s grid): the engine at rtol 1e-10, atol 1e-13 by default —
    cross-checked on every run against numbalsoda at rtol 1e-11, atol 1e-12 (when installed)
    and on ``--scipy-checks`` runs against scipy Radau at rtol 1e-10, atol 1e-13 (the
    reference of ``benchmarks/engine.py``); ``--reference scipy`` uses scipy Radau for every run
    instead (about 16 s per run).  For the engine and numbalsoda, each tolerance of the scan
    (atol = ratio·rtol) reports how many of the runs miss the target (1e-7 m) — LSODA's
    accuracy is not monotone in its tolerance — and the solver's *safe* tolerance is the
    loosest with no miss (of the ratios, the faster).  Runs/s at the safe tolerance: all runs,
    min of ``--repeats`` interleaved passes.  The engine's time is that of ``fl.simulate`` per
    run (scenario set-up included; its in-kernel time is printed beside it); numbalsoda's is
    that of ``lsoda`` on prepared arrays.
``cli``
    ``frictionlab sweep`` of ``--runs`` (default 400; ``--runs 10000`` for the issue's target)
    ``paper/lugre-1`` runs with ±30 % on friction.fs and plant.m, for each worker count of
    ``--workers`` (1,2): wall time of the whole command (Python start, Dask start-up, worker
    warm-up, runs, Parquet, summary; figures off), the sweep loop's own time as the command
    reports it, and — when fewer than 10,000 runs were measured — the 10,000-run time
    *extrapolated* as start-up + 10,000 × (loop time / runs), labelled so.
``scaling``
    The scaling table (issue 31): the sweep's run function in one process (the in-process rate,
    metrics-only and with a full Result), then ``frictionlab sweep`` as in ``cli`` on each worker
    count, with runs/s per worker against the in-process rate, the speed-up over one worker (of
    the whole command and of the loop), how busy the workers were (Σ run time / (workers × loop
    time): the rest is start-up of the workers' kernels, scheduling gaps and the driver) and the
    machine's load before and after each command.
``cpu``
    The CPU time of a run of the sweep's run function in one process, split into the compiled
    loop and the rest (the value plan against the full ``with_overrides`` path, interleaved;
    ``--inprocess-runs``): the per-run Python, measured so that the machine's load moves it little.
``inprocess``
    The scheduling overhead: the same sweep on an in-process LocalCluster (warm-up excluded),
    once with the real runs and once with a trivial run function (what is left is Dask,
    batching and Parquet).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

TARGET_RUNS, TARGET_S = 10_000, 60.0
MC_KEYS = ("friction.fs", "plant.m")


def spec_dict(args, n, keys=MC_KEYS):
    return {"scenario": args.scenario, "samples": n, "seed": args.seed,
            "fixed": {"simulation.t_end": args.t_end},
            "monte_carlo": {k: {"dist": "uniform", "rel": args.rel} for k in keys}}


def _md(header, rows):
    cells = [list(map(str, header))] + [[str(c) for c in r] for r in rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(header))]
    line = lambda r: "| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |"  # noqa: E731
    return "\n".join([line(cells[0]), "|" + "|".join("-" * (x + 2) for x in w) + "|", *map(line, cells[1:])])


# ================================================================================ accuracy
def accuracy(args) -> dict:
    import frictionlab as fl
    from frictionlab.sweep.spec import load_spec

    import _loop
    import _peers

    spec = load_spec(spec_dict(args, args.mc_runs))
    inputs = spec.inputs()
    base = _loop.load(args.scenario, t_end=args.t_end, dt_out=0.01)
    keys = list(MC_KEYS)
    loops = [base.variant({k: float(row[k]) for k in keys}) for _, row in inputs.iterrows()]
    lo = {k: float(inputs[k].min()) for k in keys}
    hi = {k: float(inputs[k].max()) for k in keys}
    print(f"Monte Carlo: {len(loops)} runs of {args.scenario}, T = {args.t_end:g} s, uniform ±{100 * args.rel:.0f} % "
          f"(seed {args.seed}): " + ", ".join(f"{k} in [{lo[k]:.3g}, {hi[k]:.3g}]" for k in keys)
          + f"; target max|x - x_ref| ≤ {args.target:g} m on every run")

    solvers = {"engine": _peers.Engine("radau"), "engine-auto": _peers.Engine("auto")}
    try:
        solvers["numbalsoda"] = _peers.Numbalsoda()
    except _peers.Skip as s:
        print(f"numbalsoda: skipped — {s}")
    for s in solvers.values():
        s.prepare(base)
    fl.simulate(base.sc, solver="reference", t_end=0.05)

    # ---- a tight reference per run
    t0 = time.perf_counter()
    if args.reference == "scipy":
        refs = _scipy_refs(loops, args.jobs)
        ref_name = "scipy Radau rtol 1e-10, atol 1e-13"
    else:
        refs = [fl.simulate(lp.sc, rtol=1e-10, atol=1e-13, integrator="radau")["x"] for lp in loops]
        ref_name = "engine Radau rtol 1e-10, atol 1e-13"
    print(f"references: {ref_name}, {len(refs)} runs in {time.perf_counter() - t0:.1f} s")
    checks = {}
    if "numbalsoda" in solvers:
        w = [solvers["numbalsoda"].run(lp, 1e-11, 1e-12).x for lp in loops]
        checks["numbalsoda rtol 1e-11, atol 1e-12 (every run)"] = max(float(np.max(np.abs(a - b))) for a, b in zip(w, refs))
    if args.reference != "scipy" and args.scipy_checks > 0:
        idx = np.linspace(0, len(loops) - 1, args.scipy_checks).astype(int)
        sc = _scipy_refs([loops[i] for i in idx], args.jobs)
        checks[f"scipy Radau rtol 1e-10, atol 1e-13 (runs {', '.join(map(str, idx))})"] = \
            max(float(np.max(np.abs(sc[j] - refs[i]))) for j, i in enumerate(idx))
    for k, v in checks.items():
        print(f"  reference vs {k}: max|Δx| = {v:.1e} m")

    # ---- miss counts per tolerance
    scans = {"engine": args.engine_rtols, "engine-auto": args.engine_rtols, "numbalsoda": args.lsoda_rtols}
    table, safe = [], {}
    for key, s in solvers.items():
        for r in args.atol_ratio:
            found = False   # the loosest rtol of this ratio with no miss
            for rt in sorted(scans[key], reverse=True):
                miss, fail, worst, tsum, ksum = 0, 0, 0.0, 0.0, 0.0
                for lp, xr in zip(loops, refs):
                    try:
                        run, dt = _peers.timed(s.run, lp, rt, r * rt)
                        e = float(np.max(np.abs(run.x - xr)))
                        ksum += run.stats.get("kernel_s", 0.0)
                    except Exception:  # noqa: BLE001 - a failed run is a miss
                        e, dt = math.inf, 0.0
                        fail += 1
                    tsum += dt
                    worst = max(worst, e)
                    miss += e > args.target
                table.append([key, f"rtol {rt:g}, atol {r * rt:g}", f"{miss}" + (f" ({fail} failed)" if fail else ""),
                              f"{worst:.2e}", f"{len(loops) / tsum:.1f}" if tsum > 0 else "-"])
                if miss == 0 and not found:
                    found = True
                    if key not in safe or tsum < safe[key][2]:   # of the ratios, the faster
                        safe[key] = (rt, r * rt, tsum)
    print()
    print(f"Runs missing {args.target:g} m, of {len(loops)}, per tolerance (one pass; runs/s = {len(loops)} / total time):")
    print(_md(["solver", "tolerance", "misses", "worst error (m)", "runs/s"], table))

    # ---- runs/s at the safe tolerances: interleaved passes over all runs
    best = {k: math.inf for k in safe}
    kern = {}
    for _ in range(args.repeats):
        for key in safe:
            rt, at, _ = safe[key]
            t0 = time.perf_counter()
            ks = 0.0
            for lp in loops:
                ks += solvers[key].run(lp, rt, at).stats.get("kernel_s", 0.0)
            dt = time.perf_counter() - t0
            if dt < best[key]:
                best[key], kern[key] = dt, ks
    print()
    print(f"Safe tolerance (no run of {len(loops)} misses {args.target:g} m) and throughput there, one process "
          f"(= one core), min of {args.repeats} interleaved passes:")
    rows = []
    for key in safe:
        rate = len(loops) / best[key]
        extra = f" (in-kernel: {len(loops) / kern[key]:.0f} runs/s)" if kern.get(key) else ""
        ratio = f"{rate / (len(loops) / best['numbalsoda']):.2f}" if "numbalsoda" in best else "-"
        rows.append([key, f"rtol {safe[key][0]:g}, atol {safe[key][1]:g}", f"{rate:.1f}{extra}",
                     f"{1e3 * best[key] / len(loops):.2f} ms", ratio])
    for key in solvers:
        if key not in safe:
            rows.append([key, "none in the scan", "-", "-", "-"])
    print(_md(["solver", "safe tolerance", "runs/s", "per run", "vs numbalsoda (runs/s ratio)"], rows))
    return {"checks": checks, "scan": table, "safe": {k: list(v[:2]) for k, v in safe.items()},
            "runs_per_s": {k: len(loops) / v for k, v in best.items()}}


def _scipy_ref(sc):
    import frictionlab as fl

    return fl.simulate(sc, solver="reference", rtol=1e-10, atol=1e-13)["x"]


def _scipy_refs(loops, jobs):
    """scipy Radau references (slow: ~16 s each), on ``jobs`` processes."""
    if jobs <= 1 or len(loops) == 1:
        return [_scipy_ref(lp.sc) for lp in loops]
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(jobs) as ex:
        return list(ex.map(_scipy_ref, [lp.sc for lp in loops]))


# ===================================================================================== cli
def cli_sweep(args, workers: int) -> dict:
    """``frictionlab sweep`` as a user runs it, timed from launch to exit."""
    import pandas as pd

    exe = Path(sys.executable).parent / "frictionlab"
    cmd0 = [str(exe)] if exe.exists() else [sys.executable, "-c", "import sys; from frictionlab.cli import main; sys.exit(main())"]
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "spec.toml"
        d = spec_dict(args, args.runs)
        lines = [f'scenario = "{d["scenario"]}"', f"samples = {d['samples']}", f"seed = {d['seed']}", "[fixed]",
                 f'"simulation.t_end" = {args.t_end}', "[monte_carlo]"]
        lines += [f'"{k}" = {{ dist = "uniform", rel = {args.rel} }}' for k in MC_KEYS]
        spec.write_text("\n".join(lines) + "\n")
        cmd = cmd0 + ["sweep", str(spec), "--out", str(Path(tmp) / "out"), "--workers", str(workers),
                      "--no-figures", "--no-progress"]
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "COLUMNS": "120"})
        total = time.perf_counter() - t0
        load1 = os.getloadavg()[0]
        if proc.returncode != 0:
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["?"]
            return {"workers": workers, "error": f"exit {proc.returncode}: {tail[0]}"}
        m = re.search(r"batch size (\S+), (\d+) workers, ([0-9.]+) s\)", proc.stdout)
        loop_s = float(m.group(3)) if m else math.nan
        batch = m.group(1) if m else "?"
        df = pd.read_parquet(Path(tmp) / "out" / "results.parquet")
    counts = df["status"].value_counts().to_dict()
    startup = total - loop_s
    t10k = total if args.runs >= TARGET_RUNS else startup + TARGET_RUNS * loop_s / args.runs
    busy = float(df["run_time_s"].sum())
    first = float(df["run_time_s"].max())            # the first run of a worker loads its kernels
    return {"workers": workers, "runs": len(df), "status": counts, "total_s": total, "loop_s": loop_s,
            "startup_s": startup, "runs_per_s_total": len(df) / total, "runs_per_s_loop": len(df) / loop_s,
            f"time_for_{TARGET_RUNS}_s": t10k, "extrapolated": args.runs < TARGET_RUNS,
            "busy_s": busy, "busy_fraction": busy / (workers * loop_s), "median_run_ms": 1e3 * float(df["run_time_s"].median()),
            "slowest_run_s": first, "batch_size_last": batch, "load": (load0, load1)}


# ================================================================================= scaling
def inprocess_rate(args, n: int) -> dict:
    """Runs/s of the sweep's own run function in this process (kernels loaded first, not timed):
    the metrics-only path the sweep uses and the full ``simulate`` path (a Result per run), the
    same runs in interleaved chunks of 25."""
    from frictionlab.scenarios import loader
    from frictionlab.sweep.runner import run_one
    from frictionlab.sweep.spec import load_spec

    sp = load_spec(spec_dict(args, n))
    keys = sp.keys
    ovs = [dict(zip(keys, r)) for r in sp.inputs()[list(keys)].itertuples(index=False, name=None)]
    run_one(sp.base, ovs[0])
    out = {"load": os.getloadavg()[0]}
    spent = {"metrics-only": 0.0, "full Result": 0.0}
    for i in range(0, n, 25):           # interleaved chunks: the machine's load drifts
        for name, full in (("metrics-only", False), ("full Result", True)):
            loader._COMPILED.clear()    # each path validates its runs itself (the loader caches 64 scenarios)
            t0 = time.perf_counter()
            for ov in ovs[i:i + 25]:
                run_one(sp.base, ov, full=full)
            spent[name] += time.perf_counter() - t0
    out.update({k: n / v for k, v in spent.items()})
    return out


def scaling(args) -> dict:
    """The scaling table: the in-process rate, then `frictionlab sweep` on 1 and 2 workers."""
    inproc = inprocess_rate(args, args.inprocess_runs)
    res = [cli_sweep(args, w) for w in (int(x) for x in args.workers.split(","))]
    one = next((r for r in res if r.get("workers") == 1 and "error" not in r), None)
    rate = inproc["metrics-only"]
    print(f"in one process (no Dask, kernels loaded; {args.inprocess_runs} runs, load {inproc['load']:.1f}): "
          f"{rate:.1f} runs/s metrics-only, {inproc['full Result']:.1f} runs/s with a full Result per run")
    rows = []
    for r in res:
        if "error" in r:
            rows.append([r["workers"], r["error"]] + ["-"] * 9)
            continue
        per_w = r["runs_per_s_loop"] / r["workers"]
        sp_tot = f"{one['total_s'] / r['total_s']:.2f}x" if one else "-"
        sp_loop = f"{one['loop_s'] / r['loop_s']:.2f}x" if one else "-"
        rows.append([r["workers"], f"{r['total_s']:.1f} s", f"{r['startup_s']:.1f} s", f"{r['loop_s']:.1f} s",
                     f"{r['runs_per_s_total']:.1f}", f"{per_w:.1f} ({100 * per_w / rate:.0f} % of in-process)",
                     f"{sp_tot} / {sp_loop}", f"{100 * r['busy_fraction']:.0f} %",
                     f"{r['median_run_ms']:.1f} ms (slowest {r['slowest_run_s']:.1f} s)", r["batch_size_last"],
                     f"{r['load'][0]:.1f} → {r['load'][1]:.1f}"])
    print(f"frictionlab sweep, {args.runs} runs of {args.scenario} (T = {args.t_end:g} s), figures off:")
    print(_md(["workers", "command wall", "start-up + summary", "loop", "runs/s (command)", "runs/s per worker (loop)",
               "speed-up vs 1 worker (command / loop)", "workers busy", "median run in a worker", "last batch",
               "load before → after"], rows))
    return {"inprocess": inproc, "cli": res}


# ===================================================================================== cpu
def cpu_split(args) -> dict:
    """Per-run CPU time (``time.process_time``) of the sweep's run function in this process, split
    into the compiled loop (``run_kernel``) and the rest, with the value plan
    (:mod:`frictionlab.sweep.values`) and on the full ``with_overrides`` path, interleaved in chunks
    of 25 (kernels loaded first): what a run costs beside the engine, less sensitive to the load
    than wall time."""
    import frictionlab.sim.simulate as S
    from frictionlab.scenarios import loader
    from frictionlab.sweep import batch
    from frictionlab.sweep.spec import load_spec

    n = args.inprocess_runs
    sp = load_spec(spec_dict(args, n + 1))
    ovs = [dict(zip(sp.keys, r)) for r in sp.inputs()[list(sp.keys)].itertuples(index=False, name=None)]
    batch.run_one(sp.base, ovs[0])
    kernel, plan_for, run_kernel = [0.0], batch.plan_for, S.run_kernel

    def timed(*a):
        c = time.process_time()
        try:
            return run_kernel(*a)
        finally:
            kernel[0] += time.process_time() - c

    spent = {"value plan": [0.0, 0.0], "full path": [0.0, 0.0]}
    load0 = os.getloadavg()[0]
    S.run_kernel = timed
    try:
        for i in range(1, n + 1, 25):
            for name, acc in spent.items():
                batch.plan_for = plan_for if name == "value plan" else (lambda base, ov: None)
                loader._COMPILED.clear()
                kernel[0], c0 = 0.0, time.process_time()
                for ov in ovs[i:i + 25]:
                    batch.run_one(sp.base, ov)
                acc[0] += time.process_time() - c0
                acc[1] += kernel[0]
    finally:
        batch.plan_for, S.run_kernel = plan_for, run_kernel
    out = {"runs": n, "load": (load0, os.getloadavg()[0])}
    rows = []
    for name, (tot, kern) in spent.items():
        out[name] = {"cpu_ms": 1e3 * tot / n, "kernel_ms": 1e3 * kern / n, "rest_ms": 1e3 * (tot - kern) / n}
        rows.append([name, f"{1e3 * tot / n:.2f}", f"{1e3 * kern / n:.2f}", f"{1e3 * (tot - kern) / n:.2f}"])
    print(f"CPU per run of the sweep's run function in one process ({n} runs, interleaved; load "
          f"{load0:.1f} → {os.getloadavg()[0]:.1f}), ms:")
    print(_md(["path", "whole run", "compiled loop", "the rest"], rows))
    return out


# =============================================================================== inprocess
def trivial_run(base, overrides):
    """A run that does nothing: what is left is Dask + batching + Parquet cost."""
    from frictionlab.sweep.runner import METRIC_COLUMNS

    return {"status": "ok", "message": "", **{m: 0.0 for m in METRIC_COLUMNS}}


def _warm(name):
    """Load the compiled engine in a worker (numba cache) so it is not timed."""
    import frictionlab as fl

    fl.simulate(fl.scenario(name).with_overrides({"simulation.t_end": 0.01, "simulation.dt_out": 1e-3}))
    return True


def inprocess(args, workers: int) -> dict:
    import distributed

    from frictionlab.sweep import auto_batch_size, run_sweep

    cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        client.wait_for_workers(workers)
        t0 = time.perf_counter()
        client.run(_warm, args.scenario)
        warm_s = time.perf_counter() - t0
        bs = args.batch_size or auto_batch_size(args.runs, workers)
        with tempfile.TemporaryDirectory() as tmp:
            real = run_sweep(spec_dict(args, args.runs), Path(tmp) / "real", client=client,
                             batch_size=bs, progress=False)
            n_over = max(args.runs, args.overhead_runs)
            over = run_sweep(spec_dict(args, n_over), Path(tmp) / "overhead", client=client,
                             batch_size=bs, progress=False, run_fn=trivial_run)
        df = real.results
        ok = df[df["status"] == "ok"]
        return {"workers": workers, "runs": len(df), "ok": len(ok), "batch_size": bs, "elapsed_s": real.elapsed_s,
                "runs_per_s": len(df) / real.elapsed_s,
                "mean_ok_run_s": float(ok["run_time_s"].mean()) if len(ok) else math.nan,
                "overhead_runs": n_over, "overhead_per_run_ms": 1e3 * over.elapsed_s / n_over, "warmup_s": warm_s}
    finally:
        client.close()
        cluster.close()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--parts", default="accuracy,cli", help="comma-separated: accuracy, cli, cpu, inprocess, scaling")
    p.add_argument("--scenario", default="paper/lugre-1")
    p.add_argument("--t-end", type=float, default=10.0, help="simulation.t_end, s (default 10)")
    p.add_argument("--rel", type=float, default=0.3, help="relative half-width of the uniform ranges (0.3)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--target", type=float, default=1e-7, help="accuracy, m (default 1e-7)")
    p.add_argument("--mc-runs", type=int, default=200, help="runs of the accuracy part (default 200)")
    p.add_argument("--reference", choices=("engine", "scipy"), default="engine",
                   help="per-run reference of the accuracy part (default engine; scipy: ~16 s a run)")
    p.add_argument("--scipy-checks", type=int, default=2, help="runs cross-checked against scipy Radau (default 2)")
    p.add_argument("--jobs", type=int, default=2, help="processes for the scipy references (default 2)")
    # half decades (the engine's safe tolerance was at the loose end of the decade scan from 1e-4)
    p.add_argument("--engine-rtols", type=float, nargs="+", default=[1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6, 1e-7])
    p.add_argument("--lsoda-rtols", type=float, nargs="+", default=[1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10])
    p.add_argument("--atol-ratio", type=float, nargs="+", default=[0.1, 0.01], help="atol = ratio * rtol")
    p.add_argument("--repeats", type=int, default=3, help="interleaved passes at the safe tolerances (3)")
    p.add_argument("--runs", type=int, default=400, help="runs of frictionlab sweep (default 400; 10000: the target)")
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts (default 1,2)")
    p.add_argument("--batch-size", type=int, default=None, help="inprocess part: runs per task (default automatic)")
    p.add_argument("--overhead-runs", type=int, default=2000, help="inprocess part: trivial-function runs")
    p.add_argument("--inprocess-runs", type=int, default=300, help="scaling and cpu parts: runs timed in one process (300)")
    p.add_argument("--json", metavar="PATH", help="also write the numbers as JSON")
    args = p.parse_args(argv)
    parts = [x.strip() for x in args.parts.split(",") if x.strip()]
    bad = [x for x in parts if x not in ("accuracy", "cli", "cpu", "inprocess", "scaling")]
    if bad:
        p.error(f"unknown part {bad[0]!r}")
    print(f"command: python benchmarks/sweep.py {' '.join(argv if argv is not None else sys.argv[1:])}".rstrip())
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    out = {}
    if "accuracy" in parts:
        out["accuracy"] = accuracy(args)
    if "cli" in parts:
        print()
        print(f"frictionlab sweep: {args.runs} runs of {args.scenario}, T = {args.t_end:g} s, ±{100 * args.rel:.0f} % "
              f"uniform on {', '.join(MC_KEYS)}, seed {args.seed}; wall time of the command (Dask start-up included):")
        rows, res = [], []
        for w in (int(x) for x in args.workers.split(",")):
            r = cli_sweep(args, w)
            res.append(r)
            if "error" in r:
                rows.append([w, "-", "-", "-", "-", "-", r["error"]])
                continue
            t10 = r[f"time_for_{TARGET_RUNS}_s"]
            rows.append([w, f"{r['runs']} ({', '.join(f'{v} {k}' for k, v in r['status'].items())})",
                         f"{r['total_s']:.1f} s", f"{r['startup_s']:.1f} s", f"{r['runs_per_s_total']:.1f} "
                         f"({r['runs_per_s_loop']:.1f} in the loop)",
                         f"{t10:.0f} s" + (" (extrapolated)" if r["extrapolated"] else " (measured)"),
                         "meets" if t10 <= TARGET_S else "misses"])
        print(_md(["workers", "runs", "command wall time", "start-up + summary", "runs/s",
                   f"{TARGET_RUNS:,} runs", f"{TARGET_S:.0f}-s target"], rows))
        out["cli"] = res
    if "cpu" in parts:
        print()
        out["cpu"] = cpu_split(args)
    if "scaling" in parts:
        print()
        out["scaling"] = scaling(args)
    if "inprocess" in parts:
        print()
        print(f"in-process LocalCluster: {args.runs} runs (warm-up excluded) and {max(args.runs, args.overhead_runs)} "
              "runs of a trivial function (the scheduling + storage overhead):")
        res = []
        for w in (int(x) for x in args.workers.split(",")):
            r = inprocess(args, w)
            res.append(r)
            print(f"  workers={w}: {r['runs']} runs ({r['ok']} ok) in {r['elapsed_s']:.2f} s, batch {r['batch_size']}"
                  f" -> {r['runs_per_s']:.1f} runs/s (mean ok run {1e3 * r['mean_ok_run_s']:.1f} ms); overhead "
                  f"{r['overhead_per_run_ms']:.3f} ms/run; warm-up {r['warmup_s']:.1f} s (not timed)")
        out["inprocess"] = res
    print(f"load average at the end: {os.getloadavg()[0]:.1f} (timings are only comparable on a quiet machine)")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
