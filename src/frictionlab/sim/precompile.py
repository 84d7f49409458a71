"""Compile the integrators once, at installation: ``python -m frictionlab.sim.precompile``.

The compiled steppers (:mod:`frictionlab.sim.steppers`, the sampled loop of
:mod:`frictionlab.sim.sampled`) are numba functions cached on disk; compiling them is most of a
first run on a fresh installation (docs/engine.md, "Start-up").  ``make install`` runs this
module, so that a user's first run loads them: one short run of each loop, in parallel processes
(the continuous loop with Radau/DOPRI5 events, the sampled loop with ROS34PW2), which also leaves
those two structures' kernels in ``$FRICTIONLAB_CACHE``.
"""
from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor

from .simulate import simulate

#: (scenario, horizon in s): together they compile every stepper a built-in scenario runs
RUNS = (("paper/lugre-1", 0.01), ("servo/1khz/lip-3", 0.01))


def _one(name: str, t_end: float) -> int:
    """Points the run recorded (its verdict on so short a horizon means nothing)."""
    return len(simulate(name, t_end=t_end).t)


def main(argv=None) -> int:
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=len(RUNS)) as pool:
        list(pool.map(_one, *zip(*RUNS)))
    print(f"frictionlab: integrators compiled and cached in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
