"""The friction-model API: every model of the library — and any a user writes — is a
:class:`FrictionModel` whose ``define(self, b)`` declares parameters, states and the force.

A static model (no states)::

    import frictionlab as fl
    from frictionlab.symbolic.functions import sgn, exp

    class MyStribeck(fl.FrictionModel):
        name = "my-stribeck"
        equations = "(2.8)"
        description = "Gaussian Stribeck curve"

        def define(self, b):
            fc = b.param("fc", 1.0, "N", nonneg=True, doc="Coulomb level")
            fs = b.param("fs", 1.5, "N", nonneg=True, doc="stiction level")
            vs = b.param("vs", 1e-3, "m/s", positive=True, doc="Stribeck velocity")
            b.require(fs >= fc, "fs must be >= fc, got fs={fs!r} < fc={fc!r}")
            b.output((fc + (fs - fc) * exp(-(b.v / vs) ** 2)) * sgn(b.v))

Name, default, unit, range and one-line meaning of a parameter are declared there once:
``frictionlab models --json`` (also ``frictionlab models path/to/file.py:MyStribeck --json``)
and ``docs/keys.md`` read them from the definition, and every build checks the ranges and the
``b.require`` rules (a ConfigError naming ``friction.<key>``).  The built-in models declare
theirs the same way, in :meth:`DataclassModel.parameters`; their parameter objects (``LuGre()``,
``Gaussian(fs=2)``) are the frozen dataclasses :class:`ModelParams` derives from that
declaration.

A dynamic model adds states (``z = b.state("z", scale=1e-5, stiff=True)``) and their
derivatives (``b.derivative(z, ...)``).  The builder's inputs are ``b.x`` (m), ``b.v`` (m/s),
``b.u`` (the force applied to the mass, N, for load-dependent friction) and ``b.t`` (s).

In the plant, a model whose force jumps at ẋ = 0 (anything with sgn ẋ) sticks: the engine
switches between *slip* (ẋ ≠ 0, F = the output with sgn ẋ fixed to the direction of motion)
and *stick* (ẋ = 0, F = the applied force, as long as it lies between the break-away forces
F(0⁻) and F(0⁺)), locating every switch as an event.  The break-away forces default to the
one-sided limits of the output at ẋ → 0±; ``b.stiction(pos, neg)`` sets them (Karnopp's
stiction (2.1): ±fs while sliding friction is fc sgn ẋ + fv ẋ).

A scenario uses a model by name (``[friction] model = "gaussian"``), a user model by path
(``model = "path/to/file.py:MyStribeck"``), or a saved identified model
(``from = "model.toml"``).
"""
from __future__ import annotations

import dataclasses
import importlib
from types import SimpleNamespace

from ..errors import ConfigError, ParameterError
from ..config import Section
from ..plugins import user_code
from ..symbolic.builder import Builder, Definition


# ---- numeric evaluation: the system layer's (dependency inversion) ---------------------------
# A parameter object is data; its force(), simulate() … helpers evaluate the model by its
# generated kernel, which the system layer builds.  frictionlab.system.evaluate registers its
# kernel_of here when it is imported; the first numeric use loads it by name (the one place the
# models reach the layer above them, by registration rather than by import).
_KERNEL_OF = None


def register_kernel_of(fn) -> None:
    """Install the system layer's ``kernel_of`` (called by :mod:`frictionlab.system.evaluate`)."""
    global _KERNEL_OF
    _KERNEL_OF = fn


def kernel_of(model, m: float = 1.0):
    """The compiled kernel of ``model`` (:func:`frictionlab.system.evaluate.kernel_of`)."""
    if _KERNEL_OF is None:
        importlib.import_module("frictionlab.system.evaluate")      # registers itself
    return _KERNEL_OF(model, m)


class FrictionModel:
    """Base class of friction models (see the module docstring).

    Attributes
    ----------
    name : str
        Registry / scenario name.
    equations : str
        Chapter equation numbers (or a literature reference).
    description : str
        One line.
    """

    name: str = ""
    equations: str = ""
    description: str = ""

    def define(self, b: Builder) -> None:
        """Declare the model through ``b`` (a subclass writes it; the base class has none)."""
        raise ConfigError(f"{type(self).__name__} defines no law: subclass frictionlab.FrictionModel and write "
                          f"define(self, b) (see help(frictionlab.FrictionModel))")

    def build(self, section: Section | dict | None = None, prefix: str = "fr_") -> Definition:
        """Run :meth:`define` on the values of ``section`` (a scenario section or a dict)."""
        if not isinstance(section, Section):
            section = Section("friction", dict(section or {}))
        b = Builder("friction", section, prefix=prefix)
        with user_code(self, "define"):
            self.define(b)
        d = b.finish("friction", self.name or type(self).__name__, type(self))
        return d

    @property
    def kind(self) -> str:
        """"static" or "dynamic" (has states) — from the definition at its defaults."""
        return "dynamic" if self.build().states else "static"


class DataclassModel(FrictionModel):
    """A built-in model: :meth:`parameters` declares its parameters and options through the
    builder, exactly as a plugin's ``define`` does (``b.param(name, default, unit, positive=...,
    doc=...)``, ``b.option``, ``b.require``), :meth:`physics` its law; the parameter object
    (``LuGre()``, ``Gaussian(fs=2)``) is the frozen dataclass :class:`ModelParams` derives from
    that declaration (:attr:`params_class`), so name, default, unit, range and meaning of every
    parameter are written once.

    :meth:`physics` receives a namespace of the declared symbols (parameters) and values
    (options) and the parameter object of this build's values.  A model with :attr:`LOAD_FORM`
    also has the load-dependent form of :func:`apply_load` (option ``load``, parameter
    ``mu_load``; :attr:`VISCOUS` names the part it leaves unscaled).
    """

    #: the parameter dataclass derived from :meth:`parameters` (set by :class:`ModelParams`)
    params_class: type = None
    #: True: the model has the load-dependent form of :func:`apply_load` (option ``load``)
    LOAD_FORM: bool = False
    #: its viscous coefficients (parameter names): the part of F the load does not scale
    VISCOUS: tuple = ()

    def parameters(self, b: Builder) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def define(self, b: Builder) -> None:
        n_params, n_options = len(b.params), len(b.options)
        self.parameters(b)
        declared = {p.name: (list(p.symbols) if p.is_vector else p.symbols[0]) for p in b.params[n_params:]}
        declared.update((k, o.value) for k, o in list(b.options.items())[n_options:])
        values = b.values()
        obj = self.params_class.declared(values)
        b.info["params_object"] = obj
        self.physics(b, SimpleNamespace(**declared), obj)
        if self.LOAD_FORM:
            apply_load(b, [declared[n] for n in self.VISCOUS], declared["fc"], values["fc"])

    def physics(self, b: Builder, p, obj) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    # ---- registry view: the parameter class, its defaults, units and meanings ---------------
    @property
    def cls(self) -> type:
        return self.params_class

    @property
    def defaults(self) -> dict:
        """Parameter name → default value (the fields of the parameter object at its defaults)."""
        obj = self.params_class()
        return {k: getattr(obj, k) for k in self.params_class.FIELDS}

    @property
    def units(self) -> dict:
        """Parameter name → SI unit, from the declaration (options: ``"-"``)."""
        return dict(self.params_class.UNITS)

    def make(self, overrides: dict | None = None):
        """The parameter object from defaults and ``overrides`` (unknown key → ParameterError)."""
        overrides = dict(overrides or {})
        known = self.params_class.FIELDS
        for k in overrides:
            if k not in known:
                raise ParameterError(f"unknown parameter {k!r} for model {self.name!r}; known: {', '.join(known)}")
        return self.params_class(**overrides)


def declaration(model: DataclassModel, values: dict | None = None) -> Builder:
    """The builder after ``model.parameters(b)`` on ``values`` (default: every default):
    its parameters, options and rules (a ConfigError names ``friction.<key>``)."""
    b = Builder("friction", Section("friction", dict(values or {})), prefix="fr_")
    model.parameters(b)
    b.section.done()
    return b


class ModelParams:
    """Base of a built-in model's parameter object: ``class LuGre(ModelParams, model=LuGreModel)``
    makes ``LuGre`` a frozen dataclass whose fields are the parameters and options that
    ``LuGreModel.parameters(b)`` declares, in their order, with their defaults (a vector
    parameter's default is ``None``: computed by the declaration, e.g. from an option), and whose
    construction validates the values by that declaration — its ranges, choices and
    ``b.require`` rules, a failure being a :class:`~frictionlab.errors.ParameterError` naming the
    field.  The class docstring gains a ``Parameters`` section generated from the declaration
    (unit, range, meaning).  The model's :attr:`~DataclassModel.params_class` is set to it.

    Class attributes set: ``MODEL`` (the model instance), ``FIELDS`` (names, in order), ``UNITS``
    (name → unit; ``"-"`` for options), ``DOCS`` (name → meaning).
    """

    MODEL: DataclassModel = None
    FIELDS: tuple = ()
    UNITS: dict = {}
    DOCS: dict = {}

    def __init_subclass__(cls, model: type | None = None, **kw):
        super().__init_subclass__(**kw)
        if model is None:
            return
        inst = model()
        b = declaration(inst)
        fields, units, docs = {}, {}, {}
        for p in b.params:
            fields[p.name] = None if p.is_vector else p.value[0]
            units[p.name], docs[p.name] = p.unit, p.doc
        for k, o in b.options.items():
            fields[k], units[k], docs[k] = o.value, "-", o.doc
        order = [n for n in b.declared if n in fields]
        cls.__annotations__ = {n: object for n in order}
        for n in order:
            setattr(cls, n, fields[n])
        cls.MODEL, cls.FIELDS = inst, tuple(order)
        cls.UNITS, cls.DOCS = {n: units[n] for n in order}, {n: docs[n] for n in order}
        cls.__doc__ = _with_parameters(cls.__doc__ or "", _parameters_section(b))
        dataclasses.dataclass(frozen=True)(cls)
        model.params_class = cls

    @classmethod
    def declared(cls, values: dict):
        """The parameter object of ``values`` that a build has just read and checked by this
        same declaration (:meth:`DataclassModel.define`): what ``cls(**values)`` gives, without
        running the declaration a second time."""
        obj = object.__new__(cls)
        for n in cls.FIELDS:
            object.__setattr__(obj, n, values[n])
        return obj

    def __post_init__(self):
        given = {}
        for n in self.FIELDS:
            v = getattr(self, n)
            if v is not None:
                given[n] = list(v) if isinstance(v, (tuple, list)) or getattr(v, "ndim", 0) else v
        try:
            b = declaration(self.MODEL, given)
        except ConfigError as exc:
            msg = str(exc)
            raise ParameterError(msg[len("friction."):] if msg.startswith("friction.") else msg) from None
        values = b.values()
        for n in self.FIELDS:
            object.__setattr__(self, n, values[n])


def _with_parameters(doc: str, section: str) -> str:
    """``doc`` with ``section`` inserted before its ``Notes`` (or appended)."""
    i = doc.find("\n    Notes\n")
    if i < 0:
        return doc.rstrip() + section + "\n"
    return doc[:i].rstrip() + section + "\n" + doc[i:]


def _parameters_section(b: Builder) -> str:
    """The numpydoc ``Parameters`` section of a :class:`ModelParams` class, from the declaration."""
    lines = []
    ordered = {p.name: p for p in b.params}
    for n in b.declared:
        if n in ordered:
            p = ordered[n]
            kind = "tuple of float" if p.is_vector else "float"
            rule = {">0": "> 0", ">=0": "≥ 0", "": "finite"}.get(p.rule, p.rule)
            lines += [f"{n} : {kind}", f"    {_sentence(p.doc)}, {p.unit} ({rule})."]
        elif n in b.options:
            o = b.options[n]
            kind = "{" + ", ".join(repr(c) for c in o.choices) + "}" if o.choices else (o.kind or "option")
            lines += [f"{n} : {kind}", f"    {_sentence(o.doc)}."]
    rules = [r.text for r in b.requires if r.text]
    if rules:
        lines += ["", "Rules across parameters (checked on construction): " + "; ".join(rules) + "."]
    text = "".join(f"\n    {line}" if line else "\n" for line in lines)
    return ("\n\n    Parameters\n    ----------" + text) if lines else ""


def _sentence(doc: str) -> str:
    """A declared one-line meaning as the start of a sentence."""
    doc = doc.rstrip(".")
    return doc[:1].upper() + doc[1:]


# ---------------------------------------------------------------------------- load dependence
#: values of the ``load`` option: which force the friction level grows with
LOAD_CHOICES = ("none", "actuator", "external")


def apply_load(b: Builder, viscous_syms, fc_sym, fc_value: float) -> None:
    """The load-dependent form of a model: option ``load`` and parameter ``mu_load``.

    With ``load = "actuator"`` or ``"external"`` the model's dry-friction part — its force with
    the viscous coefficient(s) ``viscous_syms`` (fv, σ2) set to zero: the Coulomb / Stribeck
    force of a static model, σ0 z + σ1 ż of a bristle model — is multiplied by the load factor

        λ(F_load) = 1 + μ_load |F_load| / fc          (dimensionless; μ_load ≥ 0, fc > 0 in N)
        F = λ(F_load) F_dry + F_viscous,               F_viscous = fv ẋ (σ2 ẋ), unscaled

    and so are the declared break-away forces; the state equations are the model's own (z
    evolves as at no load).  Hence, for every model, the Coulomb level grows as

        fc(F_load) = fc + μ_load |F_load|

    and the static level in proportion, fs(F_load) = fs λ = fs + μ_load (fs/fc) |F_load| (the
    ratio fs/fc, the Stribeck shape, σ0/σ1 and the presliding deflection are those at no load):
    the load scales the whole dry-friction characteristic as a normal force does in Amontons'
    law — the way a normal load enters LuGre in its tyre form (F = F_n (σ0 z + σ1 ż + σ2 v),
    z-dynamics load-free: Canudas de Wit, Tsiotras, Velenis, Basset, Gissinger, Vehicle System
    Dynamics 39(3), 2003).  F_load is the actuator force u_act (the control u: the force a gear
    transmits) or the external force f_ext (``[disturbance]``; see
    :class:`~frictionlab.symbolic.builder.Inputs`).

    Why not fc, fs → fc + μ|F| inside the bristle dynamics: then ż = ẋ − σ0|ẋ| z/g(ẋ, F) jumps
    with F, and σ1 ż makes ∂F/∂F_load ≈ σ1 |ẋ| μ/g — about 13 for the chapter's σ1 = √1e5 N·s/m at
    1 m/s, μ = 0.1: a friction force that grows faster than the actuator force pushing it, which
    turned the chapter's ``lugre-1`` loop into chatter (rms u 139 N, 1e6 steps, measured).  Here
    ∂F/∂F_load = μ F_dry/fc ≈ μ fs/fc.

    The motivation is a gearhead whose loss grows with the torque it transmits, "friction loss
    more like mu * T_in * sign(w)", with the sign(w) replaced by a saturating LuGre/Dahl-like
    state for micro-slip (MuJoCo issue #3528 "Torque-proportional loss in dcmotor",
    google-deepmind/mujoco) — here fc (1 + μ|u|/fc) × the model's normalised dry friction.

    Consequences, stated: at rest under an actuator force u alone the break-away force is
    fs + μ (fs/fc)|u|, so for μ fs/fc ≥ 1 the actuator never breaks away (a self-locking drive,
    as a worm gear); ``load = "none"`` (default) leaves the model unchanged and ``mu_load`` is
    then an unknown key; with a load, fc must be > 0.
    """
    import sympy as sp

    load = b.option("load", "none", choices=LOAD_CHOICES,
                    doc="dry friction grows with |F_load|: 'none', 'actuator' (control u) or 'external' (disturbance)")
    if load == "none":
        return
    mu = b.param("mu_load", None, "1", nonneg=True,
                 doc="load coefficient: fc(F) = fc + mu_load |F_load|, fs(F) = fs (1 + mu_load |F_load|/fc)")
    if not fc_value > 0:
        raise ConfigError(f"{b.section.key('fc')} = {fc_value!r}: the load-dependent form needs fc > 0 "
                          f"(the load factor is 1 + mu_load |F_load|/fc)")
    f_load = b.inputs.u_act if load == "actuator" else b.inputs.f_ext
    lam = 1 + mu * sp.Abs(f_load) / fc_sym
    F = sp.sympify(b.output_expr)
    dry = F.xreplace({s: 0 for s in viscous_syms})
    b.output_expr = lam * dry + (F - dry)
    if b.stiction_levels is not None:
        b.stiction_levels = tuple(lam * sp.sympify(e) for e in b.stiction_levels)
    b.info["load"] = load


def without_load(d: Definition) -> Definition:
    """The definition ``d`` with ``load = "none"`` and its other values (``d`` itself when it has
    no load dependence): the zero-load model, e.g. for the force levels that scale experiments."""
    if d.option("load", "none") == "none":
        return d
    vals = {p.name: (p.value[0] if not p.is_vector else list(p.value))
            for p in d.params if p.configurable and p.name != "mu_load"}
    opts = {k: o.value for k, o in d.options.items() if k != "load"}
    return d.cls().build({**vals, **opts})
