"""The runs of a sweep on a worker: :func:`run_batch` (the Dask task) and :func:`run_one`.

What a worker process imports to run its tasks — the scenario loader, the engine and the value
plan (:mod:`frictionlab.sweep.values`), not pandas or the sweep's store and summary (the
driver's): a worker's start-up is on the cores its runs need.
"""
from __future__ import annotations

import atexit
import math
import os
import sys
import time
import traceback

import numpy as np

from ..errors import DivergenceError, FrictionlabError, SolverError
from ..scenarios.loader import compile_scenario
from ..sim.budget import forcing
from ..sim.simulate import setup_metrics, simulate
from .values import plan_for

#: the metrics every ``ok`` row carries (see :func:`frictionlab.sim.metrics.compute_metrics`)
METRIC_COLUMNS = ("rms_e", "max_abs_e", "rms_e_final", "max_abs_e_final", "rms_u", "max_abs_u",
                  "tv_u", "wall_time_s", "steps", "rejected_steps")
#: metrics only the compiled engine reports (the reference solver's scipy ``solve_ivp`` counts no
#: steps): empty in the rows of a ``simulation.solver = "reference"`` sweep
ENGINE_METRICS = ("steps", "rejected_steps")
def run_one(base, overrides: dict, full: bool = False) -> dict:
    """Simulate ``base`` with ``overrides``; return ``status``, ``message`` and the metrics.

    The metrics come from :func:`~frictionlab.sim.simulate.simulate_metrics` (no Result is
    built: a sweep keeps only metrics), the same numbers bit for bit as ``simulate(...).metrics``
    — which ``full=True`` uses instead.  When every key of ``overrides`` is a parameter value,
    the run's Setup is made from the base's by the sweep's value plan
    (:mod:`frictionlab.sweep.values`: the structure is kept, only the values change) instead of
    ``base.with_overrides(overrides)``; same inputs to the engine, bit for bit.

    Never raises for a run's own failure: a :class:`~frictionlab.errors.DivergenceError` gives
    ``status = "diverged"`` (the solution blew up), a :class:`~frictionlab.errors.SolverError`
    ``"solver_failed"`` (the integrator could not continue), any other exception ``"error"``
    (message kept).  An ``ok``
    row has every metric finite — a non-finite metric turns the row into ``error``.
    """

    try:
        setup = None if full else _planned_setup(base, overrides)
        if setup is None:
            sc = base.with_overrides(overrides)
            if full:
                res = simulate(sc)
                metrics, status, why = res.metrics, res.status, res.info.get("status_message", "")
            else:
                setup = compile_scenario(sc)
        if setup is not None:
            metrics, status, why = setup_metrics(setup)
    except DivergenceError as exc:
        return {"status": "diverged", "message": str(exc)}
    except SolverError as exc:
        return {"status": "solver_failed", "message": str(exc)}
    except FrictionlabError as exc:
        return {"status": "error", "message": f"{type(exc).__name__}: {exc}"}
    except Exception as exc:  # noqa: BLE001 - a run's failure is data, not a crash of the sweep
        last = traceback.extract_tb(exc.__traceback__)[-1:]
        where = f" ({last[0].filename.rsplit('/', 1)[-1]}:{last[0].lineno})" if last else ""
        return {"status": "error", "message": f"{type(exc).__name__}: {exc}{where}"}
    row = {"status": status, "message": why}   # the verdict (sim/verdict.py)
    for k, v in metrics.items():
        if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool):
            row[k] = float(v)
    engine = (setup.sim["solver"] if setup is not None else sc.get("simulation.solver", "engine")) != "reference"
    if not engine:                              # scipy counts no steps: those columns stay empty
        for k in ENGINE_METRICS:
            row.pop(k, None)
    bad = [k for k in METRIC_COLUMNS if (engine or k not in ENGINE_METRICS) and not math.isfinite(row.get(k, math.nan))]
    if bad:
        return {"status": "error", "message": f"metric {bad[0]} is {row.get(bad[0], 'missing')} for an ok run"}
    return row


def _planned_setup(base, overrides: dict):
    """The run's Setup made by the sweep's :class:`~frictionlab.sweep.values.ValuePlan` of
    ``base`` and these keys, or None: no plan (a key that is not a parameter value), or a sample
    the plan cannot make — the full path then runs it and reports what is wrong."""
    try:
        plan = plan_for(base, overrides) if overrides else None
        return None if plan is None else plan.setup_of(overrides)
    except Exception:  # noqa: BLE001 - the full path says why, exactly as it would alone
        return None


def run_batch(base, keys: tuple, batch: list, run_fn=None, force: bool = False) -> list[dict]:
    """Run one batch on a worker.

    Parameters
    ----------
    base : Scenario
        Base scenario (fixed overrides applied).
    keys : tuple of str
        The varied dotted keys.
    batch : list of (int, tuple)
        ``(run index, values in key order)`` per run.
    run_fn : callable, optional
        ``run_fn(base, overrides) -> dict`` replacing :func:`run_one` (the benchmark uses a
        trivial one to measure the scheduling overhead).
    force : bool
        The sweep was forced (``--force``): each run's own estimate only announces.

    Returns
    -------
    list of dict
        One row per run: ``run``, the inputs, ``status``, ``message``, metrics, ``run_time_s``
        (wall time of the whole run, including applying the overrides).
    """

    _quick_exit_at_close()
    fn = run_fn or run_one
    rows = []
    with forcing(force):
        for idx, values in batch:
            ov = dict(zip(keys, values))
            t0 = time.perf_counter()
            out = fn(base, ov)
            row = {"run": int(idx), **ov, **out, "run_time_s": time.perf_counter() - t0}
            rows.append(row)
    return rows


#: set in the worker processes of a sweep's own local cluster (:func:`_quick_exit_at_close`)
OWN_WORKER_ENV = "FRICTIONLAB_SWEEP_WORKER"
_QUICK_EXIT = [False]


def _quick_exit_at_close() -> None:
    """In a worker of the sweep's own cluster: end the process at its first exit handler.

    Tearing down an interpreter that holds sympy, numba and pandas took 2–3 s per worker on a
    loaded machine — the nanny waits for it, so every sweep ended seconds after its last row.
    A worker of a cluster the user gave (``scheduler=``, ``client=``) is left alone."""
    if _QUICK_EXIT[0] or not os.environ.get(OWN_WORKER_ENV):
        return
    _QUICK_EXIT[0] = True
    atexit.register(_exit_now)


def _exit_now() -> None:
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(0)
