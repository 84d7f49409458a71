"""The definition layer: a law is written once, as sympy expressions, through a :class:`Builder`.

A controller or a friction model is a small class whose ``define(self, b)`` method declares,
through the builder ``b``,

* its **options** (structural choices read from the scenario: a basis, sgn/tanh, a grid size —
  changing one generates and compiles new code, once, cached on disk),
* its **parameters** (numbers with a unit, a default and a validation rule — changing a value
  never recompiles: values travel in the engine's parameter vector),
* its **states** (name, initial value, unit, typical magnitude, whether the engine must treat it
  implicitly because it is stiff),
* its **output** (the control u, or the friction force F) and each state's **derivative**, as
  sympy expressions of the builder's input symbols, parameters and states.

From these expressions :mod:`frictionlab.symbolic.codegen` generates the compiled kernels the
engine calls (numba cfuncs), the C code of a digital controller, and (symbolically) Jacobians;
the proofs and the documentation read the very same expressions.  Parameters and states are
always addressed by *name*; their positions in the engine's flat arrays are computed here and
nowhere else.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from ..errors import ConfigError, ParameterError, short
from ..config import Section
from ..plugins import defined_wrong, is_user_class
from .record import DefinitionValues


def _ident(name: str) -> str:
    s = re.sub(r"\W", "_", name)
    return s if s and not s[0].isdigit() else "_" + s


@dataclass(frozen=True)
class ParamSpec:
    """A named parameter (scalar, or a vector of ``size`` entries named ``name[i]``).

    Attributes
    ----------
    name : str
        Scenario key (``controller.k1``).
    default : float or tuple of float
        Default value(s), SI units.
    unit : str
        SI unit.
    doc : str
        One line.
    symbols : tuple of sympy.Symbol
        The symbol(s) the expressions use.
    value : tuple of float
        The value(s) of this build (default or from the scenario).
    configurable : bool
        False for values the definition computes itself (e.g. RBF centres from a grid option).
    rule : str
        The range the value is checked against (``">0"``, ``">=0"``, ``"in [0, 0.95]"``; ``""``:
        any finite number).
    tune : tuple
        ``(lo, hi, scale)``: the range ``frictionlab tune`` searches (scale ``"log"`` or
        ``"linear"``); ``()``: not declared tunable.
    """

    name: str
    default: object
    unit: str
    doc: str
    symbols: tuple
    value: tuple
    configurable: bool = True
    rule: str = ""
    tune: tuple = ()

    @property
    def size(self) -> int:
        return len(self.symbols)

    @property
    def is_vector(self) -> bool:
        return not isinstance(self.default, float)


@dataclass(frozen=True)
class StateSpec:
    """A named state with its initial value (SI), unit, typical magnitude and stiffness flag."""

    name: str
    symbol: sp.Symbol
    init: float
    unit: str = ""
    scale: float = 1.0
    stiff: bool = False
    doc: str = ""
    bound: float = 1e15


@dataclass(frozen=True)
class OptionSpec:
    """A structural option (changing it generates new code): name, value, default, choices."""

    name: str
    value: object
    default: object
    choices: tuple = ()
    doc: str = ""
    kind: str = ""


@dataclass(frozen=True)
class Requirement:
    """A rule across parameters (``b.require(fs >= fc, "...")``).

    Attributes
    ----------
    condition : sympy boolean or bool
        On the parameter symbols (a Python bool for a rule on options).
    message : str
        The failure, a format string of the parameter and option names
        (``"fs must be >= fc, got fs={fs!r} < fc={fc!r}"``).
    text : str
        The condition in the parameters' names (``fs >= fc``), for the documentation.
    """

    condition: object
    message: str
    text: str = ""


_CHECKS: dict = {}


def holds(condition, values: dict) -> bool:
    """Whether ``condition`` holds for ``values`` (symbol → float): compiled once per condition
    (``lambdify``) and evaluated in IEEE doubles."""
    if isinstance(condition, (bool, np.bool_)):
        return bool(condition)
    condition = sp.sympify(condition)
    if condition in (sp.true, sp.false):
        return bool(condition)
    used = tuple(sorted(condition.free_symbols, key=str))
    key = (condition, used)
    f = _CHECKS.get(key)
    if f is None:
        f = _CHECKS[key] = sp.lambdify(used, condition, modules="math")
    return bool(f(*(values[s] for s in used)))


#: the text of a rule by (condition, the parameters' names and symbols): printed once, not at every build
_RULE_TEXTS: dict = {}


def _rule_text(condition, params) -> str:
    """The condition of a ``b.require`` in the parameters' names (a vector's entries as ``name_i``)."""
    if isinstance(condition, bool):
        return ""
    key = (condition, tuple((p.name, p.is_vector, p.symbols) for p in params))
    text = _RULE_TEXTS.get(key)
    if text is None:
        names = {s: sp.Symbol(p.name if not p.is_vector else f"{p.name}_{i}")
                 for p in params for i, s in enumerate(p.symbols)}
        text = sp.sstr(sp.sympify(condition).xreplace(names))
        if len(_RULE_TEXTS) > 4096:
            _RULE_TEXTS.clear()
        _RULE_TEXTS[key] = text
    return text


class Inputs:
    """The input symbols a definition may use (SI units).

    For a controller: ``t`` (s), ``x`` (m), ``v`` = ẋ (m/s) as measured, ``xd``, ``vd``, ``ad``
    (desired position, velocity, acceleration), ``u`` (its own output, for observers driven by
    u), and the *oracle* inputs ``F_true`` (N) and ``m_true`` (kg) — the plant's true friction
    force and mass, for designs that (unrealisably) use them; a law that reads them is flagged.
    For a friction model: ``t``, ``x``, ``v`` and ``u`` (the net force applied to the mass, N:
    actuator + external), and for load-dependent friction its two parts ``u_act`` (the actuator
    force, N: the control u) and ``f_ext`` (the external force d of ``[disturbance]``, N), so that
    u = u_act + f_ext.  (Outside the loop — plots, experiments, fits — ``u`` is the applied force
    and ``f_ext`` the held w[W_D], 0 unless set.)  A controller never reads ``u_act``/``f_ext``.
    """

    NAMES = ("t", "x", "v", "xd", "vd", "ad", "u", "F_true", "m_true", "u_act", "f_ext")

    def __init__(self, prefix: str):
        for n in self.NAMES:
            setattr(self, n, sp.Symbol(f"{prefix}in_{n}", real=True))

    def symbols(self) -> dict:
        return {n: getattr(self, n) for n in self.NAMES}


@dataclass
class PlantInfo:
    """What a controller may know of the plant it is built for (its defaults for "known" values).

    Attributes
    ----------
    m : float
        True mass, kg.
    friction : Definition or None
        The plant friction model's definition (``friction.value("sigma0")``, ``friction.model``).
    """

    m: float
    friction: object = None

    def value(self, name: str, default=None):
        """The plant friction model's parameter ``name`` (or ``m``), or ``default``.

        A model without a parameter of that name may state the value a design built on another
        model takes for it: ``info["equivalents"](values)`` → {name: value}, from the model's
        current values (GMS: the LuGre σ0 is Σkᵢ, the initial slope of its virgin curve)."""
        if name == "m":
            return self.m
        if self.friction is None:
            return default
        vals = self.friction.values_by_name()
        if name in vals:
            return vals[name]
        equiv = self.friction.info.get("equivalents")
        return equiv(vals).get(name, default) if equiv is not None else default



def _tune_range(key: str, tune) -> tuple:
    """The validated ``tune=`` of :meth:`Builder.param`: ``()`` or ``(lo, hi, scale)``."""
    if tune is None:
        return ()
    try:
        lo, hi, *rest = tune
        scale = rest[0] if rest else ("log" if float(lo) > 0 else "linear")
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ConfigError(f"{key}: tune must be (lo, hi) or (lo, hi, 'log'|'linear'), got {tune!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi) or scale not in ("log", "linear") \
            or (scale == "log" and lo <= 0):
        raise ConfigError(f"{key}: tune range {tune!r} is not lo < hi (lo > 0 on a log scale)")
    return (lo, hi, scale)

class Builder:
    """Collects a definition's options, parameters, states and expressions (see module doc).

    Parameters
    ----------
    role : {"controller", "friction", "ode"}
    section : Section or None
        The scenario section the values come from (None: every value at its default).
    prefix : str
        Symbol prefix keeping controller and friction symbols apart in one closed loop.
    plant : PlantInfo, optional
        For controllers.
    """

    def __init__(self, role: str, section: Section | None = None, prefix: str = "", plant: PlantInfo | None = None):
        self.role = role
        self.section = section if section is not None else Section(role, {})
        self.prefix = prefix
        self.plant = plant if plant is not None else PlantInfo(1.0)
        self.inputs = Inputs(prefix)
        self.params: list[ParamSpec] = []
        self.states: list[StateSpec] = []
        self.options: dict[str, OptionSpec] = {}
        self.output_expr = None
        self.derivs: dict[str, object] = {}
        self.stiction_levels = None
        self.info: dict = {}
        self.extras: dict = {}
        self.requires: list[Requirement] = []
        self._names = set()
        self._order: list[str] = []     # every declared name, in declaration order

    # ------------------------------------------------------------------ inputs
    @property
    def t(self):
        return self.inputs.t

    @property
    def x(self):
        return self.inputs.x

    @property
    def v(self):
        return self.inputs.v

    @property
    def xd(self):
        return self.inputs.xd

    @property
    def vd(self):
        return self.inputs.vd

    @property
    def ad(self):
        return self.inputs.ad

    @property
    def u(self):
        return self.inputs.u

    # ------------------------------------------------------------------ declarations
    def _claim(self, name):
        if name in self._names:
            raise ParameterError(f"{self.role} definition declares {name!r} twice")
        self._names.add(name)
        self._order.append(name)

    def option(self, name: str, default, *, choices=None, kind: str | None = None, doc: str = "",
               lo: int | None = None, hi: int | None = None):
        """Declare a structural option and return its value (from the scenario or ``default``).

        ``kind``: ``"str"`` (default for string defaults), ``"bool"``, ``"int"``, ``"number"``,
        ``"numbers"`` (list of numbers), ``"strings"`` (list of strings) or ``"any"`` (validated by
        the caller). ``choices`` restricts a string option; ``lo``/``hi`` bound an ``"int"`` one.
        """
        self._claim(name)
        sec = self.section
        if kind is None:
            kind = ("bool" if isinstance(default, bool) else "str" if isinstance(default, str)
                    else "int" if isinstance(default, int) else "number" if isinstance(default, float) else "any")
        if choices is not None:
            val = sec.choice(name, set(choices), default)
        elif kind == "str":
            val = sec.string(name, default)
        elif kind == "bool":
            val = sec.boolean(name, default)
        elif kind == "int":
            val = self._int_option(name, default, lo, hi)
        elif kind == "number":
            val = sec.number(name, default)
        elif kind == "numbers":
            val = sec.numbers(name, default)
        elif kind == "strings":
            val = sec.strings(name, default)
        else:
            sec.used.add(name)
            val = sec.data.get(name, default)
        self.options[name] = OptionSpec(name, val, default, tuple(choices or ()), doc, kind)
        return val

    def _int_option(self, name, default, lo, hi):
        sec = self.section
        try:
            return sec.number(name, default, integer=True, lo=lo, hi=hi)
        except ConfigError:
            if lo is None and hi is None:
                raise
            what = ("a positive integer" if (lo, hi) == (1, None) else f"an integer in [{lo}, {hi}]"
                    if lo is not None and hi is not None else f"an integer >= {lo}" if lo is not None
                    else f"an integer <= {hi}")
            raise ConfigError(f"{sec.key(name)} must be {what}, got {short(sec.data.get(name, default))}") from None

    def param(self, name: str, default: float | None, unit: str = "", *, positive=False, nonneg=False,
              lo=None, hi=None, doc: str = "", required: bool = False, tune=None):
        """Declare a scalar parameter; returns its sympy symbol. ``default=None`` makes it required.

        ``tune=(lo, hi)`` or ``(lo, hi, "log" | "linear")`` declares it tunable over that range
        (``frictionlab tune``; log scale by default when lo > 0).
        """
        self._claim(name)
        tune = _tune_range(self.section.key(name), tune)
        req = required or default is None
        try:
            val = self.section.number(name, default, required=req, positive=positive, nonneg=nonneg, lo=lo, hi=hi)
        except ConfigError as exc:
            if req and name not in self.section.data:
                raise ConfigError(f"{self.section.key(name)} is required ({doc or unit}) but missing") from None
            raise exc
        sym = sp.Symbol(_ident(f"{self.prefix}{name}"), real=True)
        rule = (">0" if positive else ">=0" if nonneg else "in [{:g}, {:g}]".format(lo, hi)
                if lo is not None and hi is not None else f">={lo:g}" if lo is not None
                else f"<={hi:g}" if hi is not None else "")
        self.params.append(ParamSpec(name, float(default) if default is not None else float("nan"), unit, doc,
                                     (sym,), (float(val),), True, rule, tune))
        return sym

    def param_vector(self, name: str, default, unit: str = "", *, doc: str = "", configurable: bool = True,
                     positive=False, nonneg=False):
        """Declare a vector parameter; returns a list of symbols ``name[0]`` …

        With ``configurable=False`` the value is ``default`` as given (computed by the definition,
        e.g. RBF centres from a grid option); otherwise the scenario may give a list of the same
        length.
        """
        self._claim(name)
        default = [float(d) for d in default]
        n = len(default)
        val = default
        if configurable:
            val = self.section.numbers(name, default, min_len=1)
            if len(val) != n:
                raise ConfigError(f"{self.section.key(name)} must have {n} entries, got {len(val)}")
        for i, x in enumerate(val):
            if not math.isfinite(x) or (positive and x <= 0) or (nonneg and x < 0):
                raise ConfigError(f"{self.section.key(name)}[{i}] = {x!r} is out of range")
        syms = tuple(sp.Symbol(_ident(f"{self.prefix}{name}_{i}"), real=True) for i in range(n))
        self.params.append(ParamSpec(name, tuple(default), unit, doc, syms, tuple(float(x) for x in val), configurable))
        return list(syms)

    def require(self, condition, message: str, *, text: str | None = None):
        """A rule across parameters, e.g. ``b.require(fs >= fc, "fs must be >= fc, got fs={fs!r} < fc={fc!r}")``.

        ``condition`` is a sympy condition on declared parameter symbols (or a Python bool, for a
        rule on options); ``message`` a format string of the declared names, filled with their
        values.  Checked now, on this build's values: a failure is a ConfigError naming
        ``<section>.<message>``.  The rule is part of the definition (:attr:`Definition.requires`,
        documented in ``docs/keys.md`` as ``text``, by default the condition in the parameters'
        names, a vector's entries as ``name_i``).
        """
        if text is None:
            text = _rule_text(condition, self.params)
        req = Requirement(condition, message, text)
        self.requires.append(req)
        values = {s: v for p in self.params for s, v in zip(p.symbols, p.value)}
        if not holds(condition, values):
            raise ConfigError(f"{self.section.name}.{message.format_map(self.values())}")

    @property
    def declared(self) -> tuple:
        """Every name declared so far (parameters, options, states), in declaration order."""
        return tuple(self._order)

    def value(self, name: str):
        """This build's value of the declared parameter (float, tuple for a vector) or option ``name``."""
        for p in self.params:
            if p.name == name:
                return p.value if p.is_vector else p.value[0]
        if name in self.options:
            return self.options[name].value
        raise ParameterError(f"{self.role} definition has no parameter or option {name!r}")

    def values(self) -> dict:
        """Name → this build's value of every parameter and option declared so far."""
        out = {p.name: (p.value if p.is_vector else p.value[0]) for p in self.params}
        out.update((k, o.value) for k, o in self.options.items())
        return out

    def constant(self, name: str, value: float, unit: str = "", *, doc: str = ""):
        """A parameter whose value the definition computes (not a scenario key); returns its symbol."""
        self._claim(name)
        sym = sp.Symbol(_ident(f"{self.prefix}{name}"), real=True)
        self.params.append(ParamSpec(name, float(value), unit, doc, (sym,), (float(value),), False))
        return sym

    def state(self, name: str, init: float = 0.0, *, unit: str = "", scale: float = 1.0, stiff: bool = False,
              doc: str = "", bound: float = 1e15):
        """Declare a state; returns its symbol.

        ``scale``: typical magnitude (finite-difference increments, tolerances); ``stiff``: the
        engine solves it implicitly; ``bound``: |state| above it is a divergence.  A controller
        state's initial value may be set by the scenario key ``<name>_init``.
        """
        self._claim(name)
        if self.role == "controller":
            self._claim(f"{name}_init")
            init = self.section.number(f"{name}_init", float(init))
        sym = sp.Symbol(_ident(f"{self.prefix}st_{name}"), real=True)
        self.states.append(StateSpec(name, sym, float(init), unit, float(scale), bool(stiff), doc, float(bound)))
        return sym

    def state_vector(self, name: str, n: int, init: float = 0.0, *, unit: str = "", scale: float = 1.0,
                     stiff: bool = False, doc: str = ""):
        """Declare ``n`` states ``name_0`` … ``name_{n-1}``; returns their symbols."""
        return [self.state(f"{name}_{i}", init, unit=unit, scale=scale, stiff=stiff, doc=doc) for i in range(n)]

    def output(self, expr):
        """The control u (controllers, N) or the friction force F (friction models, N)."""
        self.output_expr = sp.sympify(expr)

    def derivative(self, state, expr):
        """d(state)/dt = expr (state: its symbol or name)."""
        name = state if isinstance(state, str) else self._state_name(state)
        if name in self.derivs:
            raise ParameterError(f"derivative of {name!r} given twice")
        self.derivs[name] = sp.sympify(expr)

    def stiction(self, pos, neg):
        """Friction models: the break-away forces at rest, F(0⁺) = ``pos`` ≥ 0 ≥ ``neg`` = F(0⁻), N.

        Without this call they are the one-sided limits of the output at ẋ → 0±.
        """
        self.stiction_levels = (sp.sympify(pos), sp.sympify(neg))

    def _problem(self) -> str:
        """What is wrong with the definition so far ("" if nothing)."""
        if self.output_expr is None:
            return "define() must call b.output(...)"
        for s in self.states:
            if s.name not in self.derivs:
                return f"state {s.name!r} has no derivative (b.derivative)"
        for k in self.derivs:
            if k not in {s.name for s in self.states}:
                return f"derivative of undeclared state {k!r}"
        what = "the control" if self.role == "controller" else "the force"
        exprs = [(f"{what} b.output(...)", self.output_expr)]
        exprs += [(f"the derivative of state {s.name!r}", self.derivs[s.name]) for s in self.states]
        for label, e in exprs:
            if isinstance(e, sp.Basic) and e.has(sp.nan, sp.zoo):
                return f"{label} is not a finite expression ({short(str(e))}): NaN or infinite for every input"
        return ""

    def _state_name(self, sym):
        for s in self.states:
            if s.symbol == sym:
                return s.name
        raise ParameterError(f"{sym} is not a declared state")

    def finish(self, kind: str, type_name: str, cls=None) -> "Definition":
        """The :class:`Definition`; an incomplete or undefined (NaN, ±∞) one is a ParameterError —
        a :class:`~frictionlab.errors.PluginError` naming ``define`` in the user's file when
        ``cls`` is a user's class."""
        problem = self._problem()
        if problem:
            if cls is not None and is_user_class(cls):
                raise defined_wrong(cls, f"{type_name}: {problem}")
            raise ParameterError(f"{type_name}: {problem}")
        return Definition(kind, type_name, tuple(self.params), tuple(self.states), dict(self.options),
                          self.output_expr, tuple(self.derivs[s.name] for s in self.states), self.inputs,
                          self.stiction_levels, dict(self.info), dict(self.extras), cls, tuple(self.requires))


@dataclass(frozen=True)
class Definition(DefinitionValues):
    """The result of ``define``: everything needed to generate code and to read values by name.

    Attributes
    ----------
    kind : {"controller", "friction", "ode"}
    type : str
        The registry/scenario name (``controller.type`` / ``friction.model``).
    params, states : tuple of ParamSpec / StateSpec
    options : dict of OptionSpec
    output : sympy expression
        u (controllers) or F (friction).
    derivs : tuple of sympy expressions
        One per state, in state order.
    inputs : Inputs
    stiction : (pos, neg) or None
    info : dict
        Human-readable values for reports.
    extras : dict
        Named sympy sub-expressions a definition exposes (e.g. ``alpha``) for other definitions.
    cls : type or None
        The class whose ``define`` built it.
    requires : tuple of Requirement
        The rules across parameters (``b.require``).
    """

    kind: str
    type: str
    params: tuple
    states: tuple
    options: dict
    output: object
    derivs: tuple
    inputs: Inputs
    stiction: tuple | None = None
    info: dict = field(default_factory=dict)
    extras: dict = field(default_factory=dict)
    cls: object = None
    requires: tuple = ()

    # ---- layout, by name ---------------------------------------------------------------
    @property
    def param_symbols(self) -> list:
        return [s for p in self.params for s in p.symbols]

    @property
    def state_symbols(self) -> list:
        return [s.symbol for s in self.states]

    @property
    def uses_sgn(self) -> bool:
        """Whether the output or a derivative switches through sgn (a sliding mode the
        error-controlled stepper cannot follow)."""
        return any(sp.sympify(e).has(sp.sign) for e in (self.output, *self.derivs))

    def uses(self, input_name: str) -> bool:
        """True when the output or a derivative reads input ``input_name`` (e.g. "F_true")."""
        s = getattr(self.inputs, input_name)
        return any(s in sp.sympify(e).free_symbols for e in (self.output, *self.derivs))

    def with_values(self, **values) -> "Definition":
        """A copy with some parameter values replaced (same structure: no recompilation)."""
        ps = []
        for p in self.params:
            if p.name in values:
                v = values[p.name]
                v = tuple(float(x) for x in np.atleast_1d(v))
                if len(v) != p.size:
                    raise ParameterError(f"{p.name} needs {p.size} values, got {len(v)}")
                p = replace(p, value=v)
            ps.append(p)
        unknown = set(values) - {p.name for p in self.params}
        if unknown:
            raise ParameterError(f"unknown parameter {sorted(unknown)[0]!r} of {self.type!r}")
        return replace(self, params=tuple(ps))

    def describe(self) -> dict:
        """JSON-friendly description: parameters (default, unit, value), states, options."""
        return {
            "type": self.type,
            "options": {k: o.value for k, o in self.options.items()},
            "parameters": [{"name": p.name, "default": (list(p.default) if p.is_vector else p.default),
                            "unit": p.unit, "doc": p.doc} for p in self.params if p.configurable],
            "states": [{"name": s.name, "unit": s.unit, "init": s.init, "stiff": s.stiff} for s in self.states],
        }
