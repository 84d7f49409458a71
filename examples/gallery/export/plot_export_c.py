"""
A controller exported to C and replayed
=======================================

``frictionlab.export.export_c`` prints a scenario's digital controller as C99 (``fl_init``,
``fl_step``: no dynamic allocation, only libm) from the same sympy definition the simulation
compiles. Here the LIP design (3.8)/(3.10) of ``paper/lip-3`` in the sampled loop: simulate it,
export it, compile the C with the system's compiler and feed it the simulated encoder readings —
its commands are the simulated ``u_cmd``, to rounding.
"""
import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import frictionlab as fl
from frictionlab.export import export_c

sampled = {"simulation.loop": "sampled", "simulation.t_end": 1.0}
run = fl.simulate("paper/lip-3", **sampled, **{"simulation.dt_out": 1e-4})   # every sample (Ts = 1e-4 s)
out = Path(tempfile.mkdtemp())
files = export_c("paper/lip-3", out, reference="compiled", **sampled)   # fl_step(s, t, x_meas, v_est)
print("\n".join(str(Path(f).name) for f in files))
print((out / "fl_controller.h").read_text()[:1200])

# %%
# Compile and replay: ``fl_replay`` reads lines ``t x_meas v_est`` and prints ``u_cmd`` and the
# applied command fl_step returns (after the drive's limiter) per line.
cc = shutil.which("cc") or shutil.which("gcc")
if cc is None:
    print("no C compiler on PATH: the replay is skipped")
else:
    exe = out / "fl_replay"
    subprocess.run([cc, "-std=c99", "-O2", "-o", str(exe), str(out / "fl_replay.c"), str(out / "fl_controller.c"),
                    "-lm"], check=True)
    lines = "\n".join(f"{t:.17g} {x:.17g} {v:.17g}" for t, x, v in zip(run.t, run["x_meas"], run["v_est"]))
    u_c = np.loadtxt(subprocess.run([str(exe)], input=lines, capture_output=True, text=True, check=True)
                     .stdout.splitlines())[:, 0]
    rel = np.max(np.abs(u_c - run["u_cmd"])) / np.max(np.abs(run["u_cmd"]))
    print(f"largest difference between C and the simulation: {rel:.2e} of max |u_cmd|")

    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 4.2))
    a1.plot(run.t, run["u_cmd"], lw=1.5, label="simulated u_cmd")
    a1.plot(run.t, u_c, "--", lw=0.9, label="fl_step in C")
    a1.set_ylabel("u_cmd (N)")
    a1.legend(fontsize="small")
    a2.plot(run.t, u_c - run["u_cmd"], lw=0.8)
    a2.set_ylabel("C − simulation (N)")
    a2.set_xlabel("time t (s)")
