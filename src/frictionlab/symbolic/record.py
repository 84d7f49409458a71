"""A definition's values and layout without its expressions: what a run reads of it, no sympy.

:class:`DefinitionValues` holds the read-only views both kinds of definition share — the
parameter vector, the states' names, initial values, scales and bounds, values by name.
:class:`~frictionlab.symbolic.builder.Definition` (with its sympy expressions) and
:class:`FrozenDefinition` (its record, :func:`freeze`) both have them, so the engine, the budget
and the result read either the same way.  A frozen definition is what a stored scenario keeps
(:mod:`frictionlab.sim.warm`): a run of a scenario validated before needs no sympy.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class DefinitionValues:
    """Views of ``params`` and ``states`` shared by a definition and its frozen record."""

    params: tuple
    states: tuple
    options: dict

    @property
    def param_values(self) -> np.ndarray:
        return np.array([v for p in self.params for v in p.value], dtype=np.float64)

    @property
    def state_names(self) -> tuple:
        return tuple(s.name for s in self.states)

    @property
    def x0(self) -> np.ndarray:
        return np.array([s.init for s in self.states], dtype=np.float64)

    @property
    def scale(self) -> np.ndarray:
        return np.array([s.scale for s in self.states], dtype=np.float64)

    @property
    def bounds(self) -> np.ndarray:
        return np.array([s.bound for s in self.states], dtype=np.float64)

    @property
    def stiff(self) -> tuple:
        return tuple(i for i, s in enumerate(self.states) if s.stiff)

    def values_by_name(self) -> dict:
        """Parameter name → value (float, or ndarray for vectors)."""
        return {p.name: (p.value[0] if not p.is_vector else np.array(p.value)) for p in self.params}

    def param_slice(self, name: str) -> slice:
        """Position of parameter ``name`` in :attr:`param_values`."""
        i = 0
        for p in self.params:
            if p.name == name:
                return slice(i, i + p.size)
            i += p.size
        raise KeyError(name)

    def option(self, name: str, default=None):
        o = self.options.get(name)
        return o.value if o is not None else default


@dataclass(frozen=True)
class FrozenParam:
    """A parameter's name, value(s) (SI) and flags, as :class:`~frictionlab.symbolic.builder.ParamSpec`."""

    name: str
    value: tuple
    unit: str
    configurable: bool
    is_vector: bool

    @property
    def size(self) -> int:
        return len(self.value)


@dataclass(frozen=True)
class FrozenState:
    """A state's name, initial value, unit, scale, bound and stiffness (SI)."""

    name: str
    init: float
    unit: str
    scale: float
    stiff: bool
    bound: float


@dataclass(frozen=True)
class FrozenOption:
    """A structural option's value."""

    value: object


@dataclass(frozen=True)
class FrozenDefinition(DefinitionValues):
    """The record of a :class:`~frictionlab.symbolic.builder.Definition`: its kind, type, values,
    states, options and report values, without expressions (:func:`freeze`).

    ``extras`` keeps only ``lambda``, the filtered-error gain (1/s) as a number, and
    ``uses_sgn`` whether the law switches through sgn (for the solver's failure hint).
    """

    kind: str
    type: str
    params: tuple
    states: tuple
    options: dict
    info: dict = field(default_factory=dict)
    extras: dict = field(default_factory=dict)
    uses_sgn: bool = False
    cls = None
    param_symbols = ()


def _plain(v) -> bool:
    if isinstance(v, (tuple, list)):
        return all(_plain(x) for x in v)
    return isinstance(v, (bool, int, float, str)) or v is None


def freeze(d, lam: float | None = None, uses_sgn: bool = False) -> FrozenDefinition:
    """The :class:`FrozenDefinition` of definition ``d``; ``lam`` its filtered-error gain (1/s) if
    it has one.  Its options and report values are kept when they are plain (numbers, strings,
    None); anything else (an array of centres, an expression) is left out."""
    params = tuple(FrozenParam(p.name, tuple(float(v) for v in p.value), p.unit, bool(p.configurable),
                               bool(p.is_vector)) for p in d.params)
    states = tuple(FrozenState(s.name, float(s.init), s.unit, float(s.scale), bool(s.stiff), float(s.bound))
                   for s in d.states)
    options = {k: FrozenOption(o.value) for k, o in d.options.items() if _plain(o.value)}
    info = {k: v for k, v in d.info.items() if _plain(v)}
    return FrozenDefinition(d.kind, d.type, params, states, options, info,
                            {} if lam is None else {"lambda": float(lam)}, bool(uses_sgn))


def freezable(d) -> bool:
    """Whether :func:`freeze` keeps everything a run reads of ``d``: its options plain (a run's
    report reads the plain values of ``info`` only)."""
    return all(_plain(o.value) for o in d.options.values())
