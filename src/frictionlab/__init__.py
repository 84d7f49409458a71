"""frictionlab — friction in servo mechanisms: models, identification, adaptive compensation.

Public API (stable names)::

    import frictionlab as fl
    sc  = fl.scenario("paper/lugre-1")          # or a TOML path
    res = fl.simulate(sc)                        # compiled engine
    ref = fl.simulate(sc, solver="reference", rtol=1e-10, atol=1e-13)   # scipy path
    res.t, res["x"], res["u"], res.metrics

    class MyPD(fl.Controller): ...              # your own law, written once (see fl.Controller)
    class MyFriction(fl.FrictionModel): ...     # your own friction model
    fit = fl.identify("run.mat", method="idim-ls")   # friction from a log (frictionlab identify)
    out = fl.sweep("mc.toml", "out/mc")          # grids / Monte Carlo on Dask (frictionlab sweep)
    best = fl.tune("servo/1khz/lip-3", "out/t")  # gains tuned for the scenario's own loop (frictionlab tune)
"""
from .errors import (ConfigError, DataError, DivergenceError, FrictionlabError, ParameterError, PluginError,
                     RunawayError, SolverError)

__version__ = "0.1.0"

#: public names and the modules they live in, imported on first use (PEP 562): ``import
#: frictionlab`` stays cheap, so ``frictionlab --help`` starts without numba, sympy or dask
_LAZY = {
    "Controller": "frictionlab.controllers.api",
    "FrictionModel": "frictionlab.models.api",
    "Result": "frictionlab.sim.result",
    "Scenario": "frictionlab.scenarios.loader",
    "builtin_names": "frictionlab.scenarios.loader",
    "scenario": "frictionlab.scenarios.loader",
    "simulate": "frictionlab.sim.api",
}
#: public names that are callable packages (:mod:`frictionlab._callable`): ``fl.identify(...)`` calls
#: :func:`frictionlab.identify.api.identify`, ``fl.sweep(...)`` :func:`frictionlab.sweep.api.sweep`
_PACKAGES = ("identify", "sweep", "tune")

__all__ = [
    "ConfigError", "DataError", "DivergenceError", "FrictionlabError", "ParameterError", "PluginError", "RunawayError", "SolverError",
    "Controller", "FrictionModel", "Result", "Scenario", "builtin_names", "identify", "scenario", "simulate", "sweep",
    "tune",
]


def __getattr__(name):
    import importlib

    if name in _PACKAGES:          # bound here by the import system itself
        return importlib.import_module(f"frictionlab.{name}")
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'frictionlab' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_PACKAGES))
