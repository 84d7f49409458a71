"""C step benchmark (run on demand: `.venv/bin/python benchmarks/c_step.py [--only lip pd] [--csv F]`).

For every chapter controller and baseline, under each discretization: export the scenario's
controller as C (``frictionlab export c``), compile it with ``cc -std=c99 -Wall -Wextra
-Werror -O2`` together with a small harness, and time ``fl_step`` over the measurements a short
sampled-loop run recorded (t, x_meas, v_est of every sample, replayed from fl_init on), best
of ``--repeat`` passes.  Prints nanoseconds per call (markdown table; ``--csv`` writes it).
The machine, the compiler and its flags decide these numbers: they are for comparing designs
and discretizations with one another, not a drive's budget.
"""
from __future__ import annotations

import argparse
import csv
import platform
import subprocess
import tempfile
from pathlib import Path

import frictionlab as fl
from frictionlab.export import generate_c
from frictionlab.export.build import find_cc
from frictionlab.export.c import CFLAGS
from frictionlab.export.pyc import c_double
from frictionlab.scenarios.loader import compile_scenario

DISCRETIZATIONS = ("implicit", "euler", "exact", "set-valued")
# controller.type → (scenario, settings that keep its sampled loop stable over the recorded run)
CASES = {
    "pd": ("baseline/pd", {}),
    "pid": ("baseline/pid", {}),
    "pid-aw": ("baseline/pid-aw", {}),
    "dob": ("baseline/dob", {}),
    "feedforward": ("baseline/feedforward", {}),
    "lugre-known": ("baseline/lugre-known", {"simulation.Ts": 1e-5}),
    "lip": ("paper/lip-3", {}),
    "nn-lip": ("paper/nn-lip", {}),
    "lugre-1": ("paper/lugre-1", {"simulation.Ts": 1e-5, "actuator.u_max": 20.0}),
    "lugre-2": ("paper/lugre-2", {"simulation.Ts": 1e-5, "actuator.u_max": 20.0}),
    "lugre-3": ("paper/lugre-3", {}),
}

HARNESS = r"""#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "fl_controller.h"
#include "inputs.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
    static fl_state s;
    double best = 1e300, acc = 0.0;
    int r, k;
    for (r = 0; r < REPEAT; r++) {
        const double t0 = now();
        fl_init(&s);
        for (k = 0; k < NSAMP; k++)
            acc += fl_step(&s, IN[k][0], IN[k][1], IN[k][2]);
        {
            const double dt = now() - t0;
            if (dt < best)
                best = dt;
        }
    }
    printf("%.6g %.17g\n", 1e9 * best / NSAMP, acc);
    return 0;
}
"""


def measure(name, extra, disc, samples, repeat, cc, work: Path) -> tuple[float, int, int]:
    """(ns per fl_step call, controller states, stiff states) of one design × discretization."""
    ov = {"simulation.loop": "sampled", "simulation.Ts": 1e-4, **extra, "controller.discretization": disc}
    ov["simulation.dt_out"] = ov["simulation.Ts"]
    ov["simulation.t_end"] = samples * ov["simulation.Ts"]
    sc = fl.scenario(name, **ov)
    setup = compile_scenario(sc)
    exp = generate_c(setup, reference="compiled")
    res = fl.simulate(sc)
    d = work / f"{name.replace('/', '_')}_{disc}"
    exp.write(d)
    rows = ",\n".join(f"    {{{c_double(a)}, {c_double(b)}, {c_double(c)}}}"
                      for a, b, c in zip(res.t, res["x_meas"], res["v_est"]))
    (d / "inputs.h").write_text(f"#define NSAMP {res.t.size}\n#define REPEAT {repeat}\n"
                                f"static const double IN[{res.t.size}][3] = {{\n{rows}\n}};\n")
    (d / "bench.c").write_text(HARNESS)
    exe = d / "bench"
    subprocess.run([cc, *CFLAGS, "-o", str(exe), str(d / "bench.c"), str(d / "fl_controller.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    ns = float(subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split()[0])
    return ns, len(setup.controller.states), len(setup.controller.stiff)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", choices=sorted(CASES), help="controller types (default: all)")
    ap.add_argument("--discretizations", nargs="+", choices=DISCRETIZATIONS, default=list(DISCRETIZATIONS))
    ap.add_argument("--samples", type=int, default=2000, help="recorded samples replayed per pass")
    ap.add_argument("--repeat", type=int, default=20, help="passes; the fastest counts")
    ap.add_argument("--csv", help="also write the table as CSV")
    a = ap.parse_args()
    cc = find_cc()
    if cc is None:
        raise SystemExit("no C compiler (set CC)")
    ver = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    print(f"{platform.processor() or platform.machine()}; {ver}; {' '.join(CFLAGS)}; "
          f"{a.samples} samples x best of {a.repeat}")
    print()
    print("| controller | scenario | states (stiff) | " + " | ".join(f"{d} ns" for d in a.discretizations) + " |")
    print("|---|---|---|" + "---|" * len(a.discretizations))
    out = []
    with tempfile.TemporaryDirectory(prefix="fl-c-step-") as tmp:
        for ctype in a.only or sorted(CASES):
            name, extra = CASES[ctype]
            row = {}
            for disc in a.discretizations:
                row[disc], nc, ns = measure(name, extra, disc, a.samples, a.repeat, cc, Path(tmp))
            print(f"| {ctype} | {name} | {nc} ({ns}) | " + " | ".join(f"{row[d]:.0f}" for d in a.discretizations)
                  + " |", flush=True)
            out.append({"controller": ctype, "scenario": name, "states": nc, "stiff": ns,
                        **{f"{d}_ns": row[d] for d in a.discretizations}})
    if a.csv:
        with open(a.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(out[0]))
            w.writeheader()
            w.writerows(out)


if __name__ == "__main__":
    main()
