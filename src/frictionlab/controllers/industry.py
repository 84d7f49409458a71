"""The compensators a practitioner tries first: disturbance observer, friction feed-forward
from an identified model, and PID with anti-windup.  All on the chapter's filtered error
r = ė + λe (3.4), ẍ_r = ẍ_d − λė (3.5), like the other baselines.

``dob`` — disturbance observer (Ohnishi; Ohishi et al. 1987) with a first-order Q filter
    The nominal plant m_n ẍ = u − d lumps friction, load and model error into d.  With
    Q(s) = ω_q/(s + ω_q):  d̂ = Q[u − m_n s ẋ] = Q u − m_n ω_q (ẋ − Q ẋ), realised with two
    states a = Q u, b = Q ẋ:
        ȧ = ω_q (u − a),   ḃ = ω_q (ẋ − b),   d̂ = a − m_n ω_q (ẋ − b)
    u = −k1 r + m_n ẍ_r + d̂.  Q(0) = 1, so a constant d is rejected exactly (the DOB is an
    integrator in the loop); ω_q = 2π q_hz is limited by the sample rate and the velocity noise.

``feedforward`` — model-based friction feed-forward
    u = −k1 r + m_ff ẍ_r + F̂, F̂ the force of a friction model (any library or user model, by
    default the plant's own model type with the values given here) driven by the desired
    velocity ẋ_d (``ff_velocity = "desired"``, the classical choice: no measurement noise, no
    feedback through F̂) or the measured ẋ (``"measured"``).  A dynamic model (LuGre) runs as an
    open-loop observer of its states: ż̂ = f(ẋ_used, ẑ).  The model's parameters are keys of the
    same [controller] section (``model = "stiction"``, ``fc = …``, ``fv = …``), so an identified
    model (``frictionlab identify … --save``) is copied in directly.

``pid-aw`` — PID with back-calculation anti-windup (Åström & Hägglund)
    u_v = −k1 r + m_ff ẍ_r − k_i I,  u = clip(u_v, ±u_max),  İ = r + k_aw (u_v − u)/k_i,
    so I stops winding up while the output saturates (k_aw in 1/s; default
    1/T_t = √(k_i/k1), T_t = √(T_i T_d) with T_i = k1 λ/k_i, T_d = 1/λ).
"""
from __future__ import annotations

import sympy as sp

from ..config import Section
from ..symbolic import functions as f
from .api import Controller
from ..models.registry import resolve


class DOB(Controller):
    type = "dob"
    equations = "Ohnishi DOB; (3.4)-(3.5)"
    description = "disturbance observer with a first-order Q filter, PD + inertia feed-forward"
    derived = "dob"

    def define(self, b):
        lam = b.param("lambda", 5.0, "1/s", positive=True, tune=(0.5, 100.0), doc="error filter λ (3.4)")
        k1 = b.param("k1", 50.0, "N·s/m", positive=True, tune=(1.0, 1000.0), doc="gain on r")
        m_n = b.param("m_n", b.plant.value("m"), "kg", positive=True, doc="nominal mass (default: the plant's)")
        q_hz = b.param("q_hz", 20.0, "Hz", positive=True, tune=(1.0, 500.0), doc="bandwidth of the Q filter")
        a = b.state("q_u", unit="N", doc="Q u")
        bq = b.state("q_v", unit="m/s", doc="Q ẋ")
        wq = 2 * f.pi * q_hz
        e, ed, r, xrdd = b.errors(lam)
        dhat = a - m_n * wq * (b.v - bq)
        b.output(-k1 * r + m_n * xrdd + dhat)
        b.derivative(a, wq * (b.u - a))
        b.derivative(bq, wq * (b.v - bq))



class FrictionFeedforward(Controller):
    type = "feedforward"
    equations = "model-based friction feed-forward; (3.4)-(3.5)"
    description = "PD + inertia feed-forward + friction feed-forward from a friction model"

    def define(self, b):

        lam = b.param("lambda", 5.0, "1/s", positive=True, tune=(0.5, 100.0), doc="error filter λ (3.4)")
        k1 = b.param("k1", 50.0, "N·s/m", positive=True, tune=(1.0, 1000.0), doc="gain on r")
        m_ff = b.param("m_ff", b.plant.value("m"), "kg", nonneg=True, doc="inertia feed-forward (default: plant mass)")
        plant_model = b.plant.friction.type if b.plant.friction is not None else "stiction"
        model = b.option("model", plant_model, kind="str", doc="friction model of the feed-forward")
        use = b.option("ff_velocity", "desired", choices=("desired", "measured"), doc="velocity driving the model")
        # the model's parameters are the section's remaining keys; defaults: the plant's values when
        # the model is the plant's
        rest = {k: v for k, v in b.section.data.items() if k not in b.section.used and k != "type"}
        fm = resolve(model)
        if b.plant.friction is not None and model == plant_model:
            own = {p.name: (p.value[0] if not p.is_vector else list(p.value))
                   for p in b.plant.friction.params if p.configurable}
            own.update({k: o.value for k, o in b.plant.friction.options.items()})
            rest = {**own, **rest}
        sec = Section("controller", rest)
        fdef = fm.build(sec, prefix="ct_ff_")
        b.section.used.update(rest)
        for p in fdef.params:
            b.params.append(p)
        vel = b.vd if use == "desired" else b.v
        pos = b.xd if use == "desired" else b.x
        # the model at zero applied force (u, and the load of a load-dependent form: the law cannot
        # read its own output)
        sub = {fdef.inputs.v: vel, fdef.inputs.x: pos, fdef.inputs.t: b.t, fdef.inputs.u: 0,
               fdef.inputs.u_act: 0, fdef.inputs.f_ext: 0}
        states = []
        for s in fdef.states:
            states.append(b.state(f"ff_{s.name}", s.init, unit=s.unit, scale=s.scale, stiff=s.stiff,
                                  doc=f"feed-forward model state {s.name}"))
        sub.update(dict(zip(fdef.state_symbols, states)))
        Fhat = sp.sympify(fdef.output).xreplace(sub)
        for s, e in zip(states, fdef.derivs):
            b.derivative(s, e.xreplace(sub))
        e, ed, r, xrdd = b.errors(lam)
        b.output(-k1 * r + m_ff * xrdd + Fhat)
        b.info["model"] = fdef.type


class PIDAntiWindup(Controller):
    type = "pid-aw"
    equations = "back-calculation anti-windup (Åström & Hägglund); (3.4)"
    description = "PID on r with output saturation and back-calculation anti-windup"

    def define(self, b):
        lam = b.param("lambda", 5.0, "1/s", positive=True, tune=(0.5, 100.0), doc="error filter λ (3.4)")
        k1 = b.param("k1", 50.0, "N·s/m", positive=True, tune=(1.0, 1000.0), doc="gain on r")
        m_ff = b.param("m_ff", 0.0, "kg", nonneg=True, doc="inertia feed-forward on ẍ_r")
        ki = b.param("ki", 100.0, "N/m", positive=True, tune=(1.0, 1e4), doc="gain on ∫r dt")
        vals = {p.name: p.value[0] for p in b.params}
        umax = b.param("u_max", 20.0, "N", positive=True, doc="output limit (the actuator's)")
        k_aw = b.param("k_aw", (vals["ki"] / vals["k1"]) ** 0.5, "1/s", nonneg=True,
                       doc="back-calculation gain 1/T_t (default √(k_i/k1))")
        ir = b.state("int_r", unit="m", scale=1e-3, doc="∫ r dt (with back-calculation)")
        e, ed, r, xrdd = b.errors(lam)
        uv = -k1 * r + m_ff * xrdd - ki * ir
        u = f.clip(uv, -umax, umax)
        b.output(u)
        b.derivative(ir, r + k_aw * (uv - u) / ki)
