"""A sweep's samples as values on one validated base: each run's ``Setup`` made from the base's.

A run of a sweep applies its varied values to the base scenario.  The full path,
``base.with_overrides(values)``, deep-copies the scenario, validates every section again and
re-defines the friction model and the controller (sympy), for a structure that does not change
(what that costs per run: docs/benchmarks.md).  When every varied key is a
parameter value — ``plant.m``, a scalar parameter of the friction model, a configurable scalar
parameter of the controller — a :class:`ValuePlan` makes each sample's ``Setup`` from the base's
instead:

- ``plant.m`` is read by the schema's own reader (same range check) and placed in the Setup, and
  the sampled loop's chain is read again (its ``m_nominal`` defaults to m);
- a friction parameter re-defines the friction model alone, on its section with the new values
  (its ranges, rules and derived quantities — LuGre's α bounds and the bristle state's divergence
  bound — exactly as the full path computes them), and [initial] is checked against it again
  (Lemma 2.1's |z(0)| bound); the controller's known plant constants ``plant_X`` of a varied
  friction parameter X (and ``plant_m``) take the new value;
- a controller parameter (or, when needed, a changed plant) re-defines the controller alone.

The rest of the base's Setup — trajectory, simulation options, the sampled loop's chain (read
again when m changes), the disturbance, the generated System — is kept.  Whether that is right is
not assumed: a plan is admitted only after *probes* — the full path and the plan on the same
values: each key alone at its sample's value and ±10 % of it, all keys together at two points —
give the same run inputs bit for bit (the initial state, scales, divergence bounds, parameter
vector and w array the engine receives, the System object, the simulation options, the chain,
the definitions' structure, information and error filter, the budget's estimate), or both refuse
the value.  A key that changes the structure (a model name, a controller type, an option, a state
count) or that is not a parameter value gets no plan, nor does one whose probes differ (a
quantity the plan would keep that the key enters): every run goes the full path.  A sample the
plan cannot make (a value out of range, a changed structure) goes the full path too, which
reports it exactly as it would alone.
"""
from __future__ import annotations

import dataclasses
from collections import OrderedDict

import numpy as np

from .. import config
from ..config import Section, plain
from ..scenarios import schema
from ..scenarios.loader import (Scenario, Setup, chain_settings, compile_scenario, controller_definition,
                                friction_definition, initial_state)
from ..sim import budget
from ..sim.result import error_filter
from ..system.assemble import fingerprint, setup_system
from ..system.initial import initial_arrays

#: the schema's reader of plant.m (its range check)
_MASS = next(k for k in schema.PLANT if k.name == "m")
#: plans kept per process (a worker sees one base and one set of keys per sweep)
PLAN_CACHE = 8
_PLANS: OrderedDict = OrderedDict()
#: relative offset of the second probe point
_NUDGE = 1e-6


class _Refused(Exception):
    """A sample (or a probe) the plan cannot make: the full path runs it."""


@dataclasses.dataclass(frozen=True)
class ValuePlan:
    """How the samples of ``keys`` are made from the base's Setup (see the module docstring)."""

    base: Scenario
    keys: tuple
    setup: Setup
    friction_keys: tuple          # parameter names of [friction] among the keys
    controller_keys: tuple        # parameter names of [controller] among the keys
    rebuild_controller: bool      # re-define the controller for every sample

    def setup_of(self, overrides: dict) -> Setup:
        """The Setup of ``base.with_overrides(overrides)`` (``overrides``: a subset of the keys);
        raises when the value is invalid or the structure changes (the caller then takes the
        full path)."""
        s, d, root = self.setup, self.base.data, self.base.root
        ov = {k: plain(v, k) for k, v in overrides.items()}
        if any(k not in self.keys for k in ov):
            raise _Refused(f"not a key of the plan: {sorted(set(ov) - set(self.keys))}")
        m, chain = s.m, s.chain
        if "plant.m" in ov:
            pl = Section("plant", {**(d.get("plant") or {}), "m": ov["plant.m"]})
            m = _MASS.read(pl)
            pl.done()
            chain = chain_settings(d, s.sim, m)        # m_nominal defaults to m
        friction, y0 = s.friction, s.y0_plant
        fr_given = {k: ov[f"friction.{k}"] for k in self.friction_keys if f"friction.{k}" in ov}
        dd = d
        if fr_given:
            dd = {**d, "friction": {**(d.get("friction") or {}), **fr_given}}
            friction = friction_definition(dd, root)
            if fingerprint(friction) != fingerprint(s.friction):
                raise _Refused("the friction model's structure changed")
            y0 = np.array(initial_state(dd, friction), dtype=np.float64)
        ct_given = {k: ov[f"controller.{k}"] for k in self.controller_keys if f"controller.{k}" in ov}
        if self.rebuild_controller:
            if ct_given:
                dd = {**dd, "controller": {**(d.get("controller") or {}), **ct_given}}
            controller, _ = controller_definition(dd, root, m, friction)
            if fingerprint(controller) != fingerprint(s.controller):
                raise _Refused("the controller's structure changed")
        else:
            known = {f"plant_{p.name}": p.value for p in friction.params if p.name in fr_given}
            if "plant.m" in ov:
                known["plant_m"] = (m,)
            controller = _with_values(s.controller, known)
        return dataclasses.replace(s, m=m, friction=friction, controller=controller, y0_plant=y0, chain=chain)


def _with_values(d, values: dict):
    """Definition ``d`` with the values of the named parameters replaced (name → value tuple)."""
    if not values:
        return d
    params = tuple(dataclasses.replace(p, value=tuple(values[p.name])) if p.name in values else p for p in d.params)
    return dataclasses.replace(d, params=params)


def run_inputs(setup: Setup) -> tuple:
    """Everything a run of ``setup`` reads, comparable with ``==`` (arrays as dtype, shape and
    bytes): the engine's arrays and System, the options, the definitions' structure and values."""
    sysm = setup_system(setup)
    arrays = tuple((a.dtype.str, a.shape, a.tobytes()) for a in map(np.asarray, initial_arrays(setup, sysm)))
    fr, ct = setup.friction, setup.controller
    return (id(sysm), arrays, setup.name, setup.traj_kind, np.asarray(setup.traj_params).tobytes(),
            np.asarray(setup.y0_plant, dtype=np.float64).tobytes(), repr(setup.sim), repr(setup.chain),
            repr(setup.dist), type(setup.controller_obj), fingerprint(fr), fingerprint(ct), repr(fr.info),
            repr(ct.info), repr(fr.stiction), ct.stiff, fr.param_values.tobytes(), ct.param_values.tobytes(),
            error_filter(ct), repr(budget.estimate(setup)))


def _probes(keys: tuple, values: tuple) -> list[dict]:
    """The probe points: each key alone at its value and ±10 % of it (±0.1 about a zero), all keys
    at their values, all keys nudged by :data:`_NUDGE` — never only the base's own values."""
    points = []
    for k, v in zip(keys, values):
        f = float(v)
        off = 0.1 if f == 0.0 else 0.0
        points += [{k: v}, {k: 1.1 * f + off}, {k: 0.9 * f - off}]
    nudged = {k: float(v) * (1.0 + _NUDGE) + (_NUDGE if float(v) == 0.0 else 0.0) for k, v in zip(keys, values)}
    return points + [dict(zip(keys, values)), nudged]


def _outcome(make) -> tuple:
    """:func:`run_inputs` of the Setup ``make()`` gives, or ``("refused",)`` when it raises (a value
    out of range: the full path and the plan must both refuse it)."""
    try:
        return run_inputs(make())
    except Exception:  # noqa: BLE001 - a refused value is a probe's outcome too
        return ("refused",)


def make_plan(base: Scenario, overrides: dict) -> ValuePlan | None:
    """The plan of ``base`` for the keys of ``overrides`` (a first sample, also the probe
    points), or None when its keys are not all parameter values or a probe differs from the
    full path."""
    if config.RECORDER is not None or not isinstance(base, Scenario) or not overrides:
        return None
    d = base.data
    if any(isinstance(d.get(sec), dict) and "from" in d[sec] for sec in ("plant", "friction")):
        return None                                 # an axis or model file: its keys merge in
    try:
        s = compile_scenario(base)
    except Exception:  # noqa: BLE001 - the base itself fails: every run reports it on the full path
        return None
    keys = tuple(overrides)
    fr_names = {p.name for p in s.friction.params if p.size == 1 and not p.is_vector}
    ct_names = {p.name for p in s.controller.params if p.size == 1 and not p.is_vector and p.configurable}
    fr_keys, ct_keys = [], []
    for k in keys:
        sec, _, name = k.partition(".")
        if (sec, name) == ("plant", "m"):
            continue
        if sec == "friction" and name in fr_names:
            fr_keys.append(name)
        elif sec == "controller" and name in ct_names:
            ct_keys.append(name)
        else:
            return None                             # not a parameter value: the full path
    try:
        probes = _probes(keys, tuple(overrides.values()))
    except (TypeError, ValueError):             # a value that is no number: the full path says so
        return None
    full = [_outcome(lambda p=p: compile_scenario(base.with_overrides(p))) for p in probes]
    if all(f == ("refused",) for f in full):
        return None
    for rebuild in ((False, True) if not ct_keys else (True,)):
        plan = ValuePlan(base, keys, s, tuple(fr_keys), tuple(ct_keys), rebuild)
        if all(_outcome(lambda p=p: plan.setup_of(p)) == f for p, f in zip(probes, full)):
            return plan
    return None


def plan_for(base: Scenario, overrides: dict) -> ValuePlan | None:
    """The cached :func:`make_plan` of ``base`` (the same object) and the keys of ``overrides``."""
    key = (id(base), tuple(overrides))
    hit = _PLANS.get(key)
    if hit is not None and hit[0] is base:
        _PLANS.move_to_end(key)
        return hit[1]
    plan = make_plan(base, overrides)
    _PLANS[key] = (base, plan)
    while len(_PLANS) > PLAN_CACHE:
        _PLANS.popitem(last=False)
    return plan
