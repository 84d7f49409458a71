"""The definition layer (laws written once as sympy expressions) and its code generators.

``Builder`` collects a definition; :mod:`.codegen` turns expressions into compiled kernels
and C; :mod:`.functions` holds the mathematical functions a definition may use.  The names are
imported on first use (PEP 562), so the parts that read generated code without sympy
(:mod:`.cache`, :mod:`.nativelib`, :mod:`.record`) import this package without sympy.
"""
import importlib

_NAMES = {"Builder": "builder", "Definition": "builder", "OptionSpec": "builder", "ParamSpec": "builder",
          "PlantInfo": "builder", "StateSpec": "builder"}

__all__ = ["Builder", "Definition", "OptionSpec", "ParamSpec", "PlantInfo", "StateSpec", "functions"]


def __getattr__(name):
    if name == "functions":
        return importlib.import_module(f"{__name__}.functions")
    mod = _NAMES.get(name)
    if mod is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{mod}"), name)
    globals()[name] = value
    return value
