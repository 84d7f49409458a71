"""Engine benchmark: frictionlab against scipy, numbalsoda, SUNDIALS and diffrax on one closed loop.

Run on demand (`make bench`, or `.venv/bin/python benchmarks/engine.py`); never part of the tests.

Set-up (issue 11): ``paper/lugre-1``, T = 10 s, one process, compile excluded.  Accuracy is
max |x − x_ref| on the 0.01-s output grid, x_ref from scipy Radau at rtol 1e-10, atol 1e-13
(``fl.simulate(sc, solver="reference", …)``).  For each solver the scan runs rtol = 1e-3, 3e-4,
1e-4, …, 1e-11 (half decades) from loose to tight with atol = r·rtol for each ratio r of
``--atol-ratio`` (default 0.1 and 0.01), and stops at the first rtol whose error is ≤ the
target (1e-7 m): that is the solver's loosest passing tolerance for r.  Of its ratios, the one
whose passing run was faster is timed: min over 7 interleaved repeats (every solver once per
round).  The table gives time per run and the ratio peer time / frictionlab engine time (> 1:
frictionlab is faster).

Solvers (see ``_peers.py``): the engine (Radau, and ``integrator="rosw"``), scipy LSODA through
the same compiled right-hand side, numbalsoda (LSODA compiled; a numba cfunc that calls the
generated kernel by address), scikit-sundae CVODE BDF with an analytic Jacobian, diffrax
Kvaerno5 on the JAX right-hand side lambdified from the same sympy expressions.  A peer whose
package is missing is skipped with one line (``pip install -e ".[bench]"``).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import frictionlab as fl  # noqa: E402

import _loop  # noqa: E402
import _peers  # noqa: E402

# half-decade steps from 1e-3 (until issue 11's third session: decades from 1e-4, where the
# engine already passed, so its loosest passing tolerance was never looked for)
RTOLS = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 3e-11, 1e-11)


def _fmt_ms(s):
    return f"{1e3 * s:.1f}" if s >= 0.01 else f"{1e3 * s:.2f}"


def _md(header, rows):
    """A markdown table as text."""
    cells = [list(map(str, header))] + [[str(c) for c in r] for r in rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(header))]
    line = lambda r: "| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |"  # noqa: E731
    return "\n".join([line(cells[0]), "|" + "|".join("-" * (x + 2) for x in w) + "|", *map(line, cells[1:])])


def kernel_ns_per_call(loop, y, t=0.5, calls=1_000_000) -> float:
    """Cost of one call of the generated cl_rhs kernel through ffi.call, in a compiled loop."""
    from numba import njit

    from frictionlab.sim.ffi import call

    @njit
    def many(addr, t, y, p, w, k):
        dy = np.empty_like(y)
        out = np.zeros(4)
        s = 0.0
        for i in range(k):
            call(addr, t + 1e-9 * i, y, p, w, dy, out)
            s += dy[1]
        return s

    many(loop.addr, t, y, loop.p, loop.w, 10)
    best = np.inf
    for _ in range(7):
        t0 = time.perf_counter()
        many(loop.addr, t, y, loop.p, loop.w, calls)
        best = min(best, time.perf_counter() - t0)
    return 1e9 * best / calls


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper/lugre-1")
    ap.add_argument("--t-end", type=float, default=10.0, help="horizon, s (default 10)")
    ap.add_argument("--dt-out", type=float, default=0.01, help="output grid of the error, s (default 0.01)")
    ap.add_argument("--target", type=float, default=1e-7, help="accuracy, m: max|x - x_ref| (default 1e-7)")
    ap.add_argument("--rtols", type=float, nargs="+", default=list(RTOLS), help="scan, loose to tight")
    ap.add_argument("--atol-ratio", type=float, nargs="+", default=[0.1, 0.01],
                    help="atol = ratio * rtol; each ratio is scanned (default 0.1 0.01)")
    ap.add_argument("--repeats", type=int, default=7, help="interleaved timing repeats (default 7)")
    ap.add_argument("--solvers", default=",".join(_peers.ALL), help=f"comma-separated, from {','.join(_peers.ALL)}")
    ap.add_argument("--ref-rtol", type=float, default=1e-10)
    ap.add_argument("--ref-atol", type=float, default=1e-13)
    ap.add_argument("--json", metavar="PATH", help="also write every number as JSON")
    a = ap.parse_args(argv)
    rtols = sorted(a.rtols, reverse=True)
    keys = [k.strip() for k in a.solvers.split(",") if k.strip()]
    bad = [k for k in keys if k not in _peers.ALL]
    if bad:
        ap.error(f"unknown solver {bad[0]!r}; choose from {', '.join(_peers.ALL)}")

    print(f"command: python benchmarks/engine.py {' '.join(argv if argv is not None else sys.argv[1:])}".rstrip())
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}, "
          f"Python {platform.python_version()}; "
          + ", ".join(f"{p} {_peers.version(p)}" for p in
                      ("frictionlab", "numpy", "scipy", "numba", "numbalsoda", "scikit-sundae", "jax", "diffrax")))
    loop = _loop.load(a.scenario, t_end=a.t_end, dt_out=a.dt_out)
    grid = _peers.loop_grid(loop)
    print(f"problem: {a.scenario}, T = {a.t_end:g} s, {loop.n} states ({', '.join(loop.state_names)}); "
          f"accuracy = max|x - x_ref| on the {a.dt_out:g}-s grid ({grid.size} points), target {a.target:g} m")

    solvers = []
    for key in keys:
        try:
            solvers.append(_peers.make(key))
        except _peers.Skip as s:
            print(f"{key}: skipped — {s}")

    # ---- reference
    fl.simulate(loop.sc, solver="reference", t_end=0.05)   # compile its helpers
    t0 = time.perf_counter()
    ref = fl.simulate(loop.sc, solver="reference", rtol=a.ref_rtol, atol=a.ref_atol)
    t_ref = time.perf_counter() - t0
    x_ref = ref["x"]
    Yref = np.column_stack([ref[k] for k in loop.state_names])
    print(f"reference: scipy Radau rtol {a.ref_rtol:g}, atol {a.ref_atol:g} (same compiled RHS): "
          f"{t_ref:.1f} s, {ref.metrics['nfev']} RHS calls")

    # ---- the symbolic right-hand side the JAX / CVODE peers use agrees with the kernel
    if any(s.key in ("diffrax", "sundae-cvode") for s in solvers):
        idx = np.linspace(0, grid.size - 1, 41).astype(int)
        d = loop.check_symbolic(Yref[idx], grid[idx])
        print(f"sympy right-hand side (diffrax, CVODE's Jacobian) vs the compiled cl_rhs kernel on 41 states of "
              f"the reference: max relative difference {d:.1e}")
        if any(s.key == "sundae-cvode" for s in solvers):
            print("analytic Jacobian vs finite differences (scipy reference's, 3 states): max relative "
                  f"difference {_jac_check(loop, Yref, grid):.1e} (the FD error)")

    # ---- compile / warm up (not timed)
    for s in solvers:
        t0 = time.perf_counter()
        s.prepare(loop)
        print(f"{s.key}: compile / warm-up {time.perf_counter() - t0:.1f} s (not timed)")

    # ---- tolerance scan
    scan = {}      # (key, ratio) -> list of (rtol, err or None, seconds, message)
    chosen = {}    # key -> (rtol, atol, ratio, err, single-run seconds)
    for s in solvers:
        for r in a.atol_ratio:
            rows = scan[(s.key, r)] = []
            for rt in rtols:
                try:
                    run, dt = _peers.timed(s.run, loop, rt, r * rt)
                    err = float(np.max(np.abs(run.x - x_ref)))
                    msg = ""
                except Exception as exc:  # a failed run is a result of the scan, not an abort
                    err, dt, msg = None, float("nan"), f"{type(exc).__name__}: {str(exc).splitlines()[0][:90]}"
                rows.append((rt, err, dt, msg))
                if err is not None and err <= a.target:
                    c = chosen.get(s.key)
                    if c is None or dt < c[4]:
                        chosen[s.key] = (rt, r * rt, r, err, dt)
                    break
    print()
    print(f"Tolerance scan (error in m; scan stops at the first rtol reaching {a.target:g} m, marked *):")
    hdr = ["solver", "atol"] + [f"rtol {x:g}" for x in rtols]
    rows = []
    fails = []
    for (key, r), rs in scan.items():
        cells = []
        for rt in rtols:
            hit = next((x for x in rs if x[0] == rt), None)
            if hit is None:
                cells.append("")
            elif hit[1] is None:
                cells.append("fail")
                fails.append(f"{key} rtol {rt:g}, atol {r * rt:g}: {hit[3]}")
            else:
                cells.append(f"{hit[1]:.1e}" + ("*" if hit[1] <= a.target else ""))
        rows.append([key, f"{r:g}·rtol", *cells])
    print(_md(hdr, rows))
    for f in fails:
        print(f"  fail: {f}")

    # ---- timing: interleaved repeats at each solver's chosen tolerance
    timed_solvers = [s for s in solvers if s.key in chosen]
    for s in solvers:
        if s.key not in chosen:
            print(f"{s.key}: no scanned tolerance reaches {a.target:g} m — not timed")
    times = {s.key: [] for s in timed_solvers}
    runs = {}
    for _ in range(a.repeats):
        for s in timed_solvers:
            rt, at = chosen[s.key][:2]
            run, dt = _peers.timed(s.run, loop, rt, at)
            if not times[s.key] or dt < min(times[s.key]):
                runs[s.key] = run      # the counters of the fastest repeat
            times[s.key].append(dt)
    best = {k: min(v) for k, v in times.items()}
    base_key = "engine-auto" if "engine-auto" in best else "engine"
    base = best.get(base_key)
    print()
    print(f"{a.scenario}, T = {a.t_end:g} s, ≤ {a.target:g} m — min of {a.repeats} interleaved repeats, one process, "
          f"compile excluded; ratio = solver time / frictionlab {base_key} time:")
    rows = []
    for s in timed_solvers:
        rt, at, r, err, _ = chosen[s.key]
        ratio = f"{best[s.key] / base:.2f}" if base else "-"
        rows.append([s.label, f"rtol {rt:g}, atol {at:g}", f"{err:.1e}", f"{_fmt_ms(best[s.key])} ms", ratio])
    print(_md(["solver", "loosest passing tolerance", "error (m)", "time per run", "ratio vs frictionlab"], rows))

    # ---- run-time breakdown
    y_mid = np.ascontiguousarray(Yref[grid.size // 2])
    k_ns = kernel_ns_per_call(loop, y_mid, float(grid[grid.size // 2]))
    print()
    print(f"Run-time breakdown at the timed tolerances (the generated cl_rhs kernel alone: {k_ns:.0f} ns per call, "
          "min of 7 × 10^6 calls in a compiled loop):")
    rows = []
    n_out = grid.size
    for s in timed_solvers:
        st = dict(runs[s.key].stats)
        rt, at = chosen[s.key][:2]
        if s.key == "numbalsoda":
            st["rhs_calls"] = s.count_rhs(loop, rt, at)
        steps, rej = st.get("steps"), st.get("rejected")
        rhs = st.get("rhs_calls")
        note = ""
        if s.key in ("engine", "engine-auto") and "newton_rhs" in st:
            # Newton (3 per iteration) + analytic Jacobians (counted as one call each) + f at each
            # accepted step + dense output (+ DOPRI5's 6 per explicit step)
            ex = st.get("explicit_rhs", 0)
            rhs = st["newton_rhs"] + st["jacobians"] + steps + n_out + ex
            note = (f"≈ RHS: {st['newton_rhs']} Newton + {st['jacobians']} Jacobian + {steps} + {n_out} output"
                    + (f" + {ex} DOPRI5 ({st['explicit_steps']} explicit steps, {st['switches']} switches)" if ex else "")
                    + f"; {st['lu']} LU (real + complex); in-kernel {_fmt_ms(st['kernel_s'])} ms of "
                    f"{_fmt_ms(best[s.key])} ms")
        elif s.key == "engine-rosw":
            note = f"in-kernel {_fmt_ms(st['kernel_s'])} ms"
        elif s.key == "sundae-cvode":
            note = f"{st['jacobians']} analytic Jacobians; RHS called from Python (one numba call each)"
        elif s.key == "diffrax":
            note = "Jacobian by autodiff in each Newton solve"
        elif s.key == "scipy-lsoda":
            note = "RHS and Jacobian called from Python"
        elif s.key == "numbalsoda":
            note = "counted in a separate run"
        b = best[s.key]
        rows.append([s.key, f"{steps}" + (f" + {rej} rejected" if rej is not None else "") if steps else "-",
                     f"{'≈' if s.key in ('engine', 'engine-auto') else ''}{rhs}" if rhs else "-",
                     f"{1e6 * b / steps:.2f}" if steps else "-", f"{1e6 * b / rhs:.3f}" if rhs else "-",
                     f"{100 * rhs * k_ns * 1e-9 / b:.0f} %" if rhs else "-", note])
    print(_md(["solver", "steps", "RHS calls", "µs per step", "µs per RHS call", "kernel share", "notes"], rows))
    print("(µs per RHS call = time per run / RHS calls: everything the solver does per evaluation; "
          "kernel share = RHS calls × kernel cost / time per run)")

    print(f"load average at the end: {os.getloadavg()[0]:.1f} (timings are only comparable on a quiet machine)")
    if a.json:
        out = {"scenario": a.scenario, "t_end": a.t_end, "target_m": a.target, "reference_s": t_ref,
               "kernel_ns_per_call": k_ns,
               "scan": {f"{k}|{r:g}": [{"rtol": x[0], "atol": r * x[0], "error_m": x[1], "s": x[2], "msg": x[3]}
                                      for x in v] for (k, r), v in scan.items()},
               "timed": {k: {"rtol": chosen[k][0], "atol": chosen[k][1], "error_m": chosen[k][3],
                             "best_s": best[k], "times_s": times[k], "stats": runs[k].stats}
                         for k in best}}
        Path(a.json).write_text(json.dumps(out, indent=1, default=float))
    return 0


def _jac_check(loop, Yref, grid) -> float:
    from numba import njit

    from frictionlab.sim.ffi import call
    from frictionlab.sim.reference import _jac

    @njit
    def jac(addr, t, y, p, w, n):
        J = np.zeros(n * n)
        call(addr, t, y, p, w, J, np.zeros(4))
        return J.reshape(n, n)

    ja = loop.jacobian_kernel()
    worst = 0.0
    for i in (grid.size // 10, grid.size // 2, 9 * grid.size // 10):
        y = np.ascontiguousarray(Yref[i])
        Ja = jac(ja, float(grid[i]), y, loop.p, loop.w, loop.n)
        Jf = _jac(loop.addr, float(grid[i]), y, loop.p, loop.w, loop.scale)
        worst = max(worst, float(np.max(np.abs(Ja - Jf) / (np.abs(Ja) + 1e-6 * np.abs(Ja).max()))))
    return worst


if __name__ == "__main__":
    sys.exit(main())
