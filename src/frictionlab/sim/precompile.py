"""Compile the integrators once, at installation: ``python -m frictionlab.sim.precompile``.

The compiled steppers (:mod:`frictionlab.sim.steppers`, the sampled loop of
:mod:`frictionlab.sim.sampled`) and the friction-model evaluators are numba functions cached on
disk; compiling them is most of a first run on a fresh installation (docs/engine.md,
"Start-up").  ``make install`` runs this module, so that a user's first run loads them: one short
run of each, in parallel processes — the continuous loop with Radau/DOPRI5 events, the sampled
loop with ROS34PW2, the continuous loop on ROS34PW2's grid (``simulation.integrator = "rosw"`` or
fixed steps), and a model's curves (``plot-model``, the experiments' prescribed motions: the
pointwise evaluators, the state update of a sampled velocity, the right-hand side and Jacobian
scipy's Radau calls) — which also leaves those structures' kernels in ``$FRICTIONLAB_CACHE``.
"""
from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from ..system.evaluate import kernel_of
from .motion import sampled_force, simulate_prescribed
from .simulate import simulate

#: (scenario, horizon in s, overrides): together they compile every stepper a built-in scenario
#: runs, and the fixed-grid one
RUNS = (("paper/lugre-1", 0.01, {}), ("servo/1khz/lip-3", 0.01, {}),
        ("paper/lugre-1", 0.01, {"simulation.integrator": "rosw"}))


def _one(name: str, t_end: float, overrides: dict) -> int:
    """Points the run recorded (its verdict on so short a horizon means nothing)."""
    return len(simulate(name, t_end=t_end, **overrides).t)


def _model_curves(model: str = "lugre") -> int:
    """Evaluate ``model`` as ``plot-model`` and the experiments do (points computed)."""
    k = kernel_of(model)
    v = np.linspace(-1e-2, 1e-2, 9)
    k.evaluate(v)
    k.expression(v)
    k.steady_state(v)
    k.rate(0.0 * v, v, 0.0 * v, None)
    F = sampled_force(k, v, 1e-3)
    out = simulate_prescribed(k, np.linspace(0.0, 1e-3, 5), lambda t: 1e-3)
    return F.size + out["F"].size


def main(argv=None) -> int:
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=2) as pool:
        jobs = [pool.submit(_one, *r) for r in RUNS] + [pool.submit(_model_curves)]
        for j in jobs:
            j.result()
    print(f"frictionlab: integrators compiled and cached in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
