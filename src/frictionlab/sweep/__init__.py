"""Parameter grids and Monte Carlo robustness studies on Dask, resumable.

::

    from frictionlab.sweep import load_spec, run_sweep, summarize
    out = run_sweep("mc.toml", "out/mc", workers=2)          # or scheduler="tcp://host:8786"
    table, counts = summarize(out.results, out.n_runs)

See :mod:`frictionlab.sweep.spec` for the TOML format and :mod:`frictionlab.sweep.store` for
the output folder. The package is callable: ``fl.sweep(spec, out)`` is :func:`~frictionlab.sweep.api.sweep`
(``run_sweep`` and the summary, as ``frictionlab sweep`` writes them).
"""
from .._callable import make_callable
from .._lazy import lazy_names

#: public name → the submodule that defines it, imported on first use: a Dask worker that
#: unpickles its task (frictionlab.sweep.batch.run_batch) imports this package, and needs none
#: of the driver's pandas, Parquet store and summary
_LAZY = {
    "sweep": "api",
    "METRIC_COLUMNS": "batch", "run_batch": "batch", "run_one": "batch",
    "SweepOutcome": "runner", "auto_batch_size": "runner", "run_sweep": "runner",
    "DISTRIBUTIONS": "spec", "Distribution": "spec", "SweepSpec": "spec", "load_spec": "spec",
    "SweepStore": "store",
    "make_figures": "summary", "print_summary": "summary", "summarize": "summary", "write_summary": "summary",
}
_SUBMODULES = ("api", "batch", "cli", "runner", "spec", "store", "summary", "values")

__all__ = [
    "DISTRIBUTIONS", "Distribution", "METRIC_COLUMNS", "SweepOutcome", "SweepSpec", "SweepStore",
    "auto_batch_size", "load_spec", "make_figures", "print_summary", "run_batch", "run_one",
    "run_sweep", "summarize", "sweep", "write_summary",
]


__getattr__ = lazy_names(__name__, _LAZY, _SUBMODULES)


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_SUBMODULES))


def _sweep(*args, **kwargs):
    """``fl.sweep(spec, out, ...)``: :func:`frictionlab.sweep.api.sweep`."""
    return __getattr__("sweep")(*args, **kwargs)


make_callable(__name__, _sweep)
