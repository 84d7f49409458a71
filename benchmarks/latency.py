"""Latency of one run as a user feels it (issue 31): wall time of ``frictionlab run … --json`` in a
fresh interpreter, Python start-up included.

    python benchmarks/latency.py [--repeat 5] [--cold]

Cases:

* **warm** — ``run paper/lugre-1 --json``, everything cached, the scenario run before: it is read
  back and run without sympy (:mod:`frictionlab.sim.warm`) (target ≤ 0.7 s);
* **a new value** — ``run paper/lugre-1 --set controller.c1=<a value not run before> --json``: the
  loop is cached, the scenario is validated again (its definitions built in sympy);
* **new structure** — ``run paper/lugre-1 --set friction.model=gms --json`` with an empty
  ``$FRICTIONLAB_CACHE`` (the loop is generated and its kernels compiled; the steppers' machine
  code stays in numba's cache) (target ≤ 3 s);
* **first run after install** — ``run paper/lugre-1 --json`` with an empty ``$FRICTIONLAB_CACHE``
  and the steppers compiled (what ``make install`` leaves, :mod:`frictionlab.sim.precompile`);
* **cold** (``--cold``, once) — an empty ``$FRICTIONLAB_CACHE`` *and* ``$NUMBA_CACHE_DIR``: a fresh
  machine's first run before anything is compiled (target ≤ 10 s).

Peers measured in the same run, each in a fresh interpreter: ``import numpy, scipy.integrate``
(the floor of a script that would integrate the loop with scipy), ``import numba``, and a numba
function loaded from numba's cache and called once (the floor of anything that runs numba-compiled
code: numba's target initialisation, which imports ``scipy.linalg`` for its BLAS check).  The table prints best and median wall time, the CPU time of
the child (user + system: what the machine's load does not inflate) and the ratio of the medians
against the scipy floor.  The machine's load average is printed before and after.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

RUN = [sys.executable, "-m", "frictionlab.cli", "run", "paper/lugre-1", "--json"]
GMS = [*RUN, "--set", "friction.model=gms"]
PEERS = {"peer: import numpy, scipy.integrate": [sys.executable, "-c", "import numpy, scipy.integrate"],
         "peer: import numba": [sys.executable, "-c", "import numba"]}


_NUMBA_PEER = """
import numpy as np
from numba import njit


@njit(cache=True)
def f(n):
    return np.arange(n).sum()
"""


def _numba_peer() -> list:
    """argv of the cached-numba floor (a module in a temporary folder; compiled once here)."""
    d = tempfile.mkdtemp(prefix="latency-numba-peer-")
    with open(os.path.join(d, "latency_peer.py"), "w") as fh:
        fh.write(_NUMBA_PEER)
    argv = [sys.executable, "-c", f"import sys; sys.path.insert(0, {d!r}); import latency_peer; latency_peer.f(10)"]
    subprocess.run(argv, check=True)
    return argv


def _timed(argv, env=None):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(argv, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({out.returncode}): {out.stderr.strip()[-300:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _fresh_env(**dirs):
    env = dict(os.environ)
    for var in dirs:
        env[var] = tempfile.mkdtemp(prefix=f"latency-{var.lower()}-")
    return env


def _case(name, argv, repeat, env_of=lambda: None):
    """``argv``: a command, or a function of the repetition's index giving one."""
    walls, cpus = zip(*(_timed(argv(i) if callable(argv) else argv, env_of()) for i in range(repeat)))
    return name, min(walls), statistics.median(walls), statistics.median(cpus)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cold", action="store_true", help="also a first run on empty frictionlab and numba caches")
    args = ap.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    _timed(RUN)                                                     # fill the caches
    peers = {**PEERS, "peer: a cached numba function": _numba_peer()}
    rows = [_case(n, argv, args.repeat) for n, argv in peers.items()]
    rows.append(_case("warm: run paper/lugre-1", RUN, args.repeat))
    stamp = time.time_ns() % 10**6                                  # values no earlier run used
    rows.append(_case("a new value: --set controller.c1", lambda i: [*RUN, "--set", f"controller.c1={80 + (stamp + i) * 1e-9!r}"],
                      args.repeat))
    rows.append(_case("first run after install", RUN, args.repeat,
                      lambda: _fresh_env(FRICTIONLAB_CACHE=1)))
    rows.append(_case("new structure: lugre-1 on GMS", GMS, args.repeat,
                      lambda: _fresh_env(FRICTIONLAB_CACHE=1)))
    if args.cold:
        rows.append(_case("cold: empty caches", RUN, 1, lambda: _fresh_env(FRICTIONLAB_CACHE=1, NUMBA_CACHE_DIR=1)))
    floor = rows[0][2]
    print(f"{'case':34s} {'best (s)':>9s} {'median (s)':>11s} {'CPU (s)':>8s} {'÷ scipy floor':>14s}")
    for name, best, med, cpu in rows:
        print(f"{name:34s} {best:9.3f} {med:11.3f} {cpu:8.3f} {med / floor:14.2f}")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
