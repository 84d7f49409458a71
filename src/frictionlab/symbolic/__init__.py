"""The definition layer (laws written once as sympy expressions) and its code generators.

``Builder`` collects a definition; :mod:`.codegen` turns expressions into compiled kernels
and C; :mod:`.functions` holds the mathematical functions a definition may use.  The names are
imported on first use (PEP 562), so the parts that read generated code without sympy
(:mod:`.cache`, :mod:`.nativelib`, :mod:`.record`) import this package without sympy.
"""
from .._lazy import lazy_names

_NAMES = {"Builder": "builder", "Definition": "builder", "OptionSpec": "builder", "ParamSpec": "builder",
          "PlantInfo": "builder", "StateSpec": "builder"}

__all__ = ["Builder", "Definition", "OptionSpec", "ParamSpec", "PlantInfo", "StateSpec", "functions"]


__getattr__ = lazy_names(__name__, _NAMES, ("functions",))
