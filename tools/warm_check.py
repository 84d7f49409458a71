"""Every built-in scenario (or those named): the full path, then the stored path of
frictionlab.sim.warm (its record read back) — every channel, metric and report value must be the
same bit for bit (timings aside).

    PYTHONPATH=src python tools/warm_check.py [NAME ...]

A process stores at most warm.MAX_REMEMBERED records; the cap is lifted here.
"""
import sys, time, numpy as np
import frictionlab as fl
from frictionlab.sim import warm

warm.MAX_REMEMBERED = 10**6
TIMING = {"wall_time_s", "compile_time_s"}
bad = 0
names = fl.builtin_names() if len(sys.argv) < 2 else sys.argv[1:]
for name in names:
    t0 = time.perf_counter()
    try:
        full = fl.simulate(name)
    except Exception as exc:
        print(f"{name}: full path raises {type(exc).__name__}: {exc}"[:200]); continue
    w = warm.simulate(name)
    if w is None:
        print(f"{name}: not stored"); continue
    diffs = [k for k in full.channels if not np.array_equal(full.channels[k], w.channels[k])]
    diffs += [f"metric {k}" for k in full.metrics if k not in TIMING and not (full.metrics[k] == w.metrics[k] or (full.metrics[k] != full.metrics[k] and w.metrics[k] != w.metrics[k]))]
    diffs += [f"info {k}" for k in set(full.info) | set(w.info) if k not in TIMING and full.info.get(k) != w.info.get(k)]
    diffs += ["channel set"] if set(full.channels) != set(w.channels) else []
    bad += bool(diffs)
    print(f"{name}: {'SAME' if not diffs else 'DIFF ' + ', '.join(diffs)} ({time.perf_counter() - t0:.1f} s)", flush=True)
print(f"{bad} scenario(s) differ")
sys.exit(1 if bad else 0)
