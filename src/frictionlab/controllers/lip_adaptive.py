"""LIP-based adaptive control (section 3.2) and its NN (RBF) variant (section 4.1.2).

Control (3.8)
    u = −k1 r + m̂ ẍ_r + Sᵀ(x, ẋ) P̂ − k_i ∫₀ᵗ r dτ − u_r
with u_r = k2 sgn(r) (default) or k2 tanh(r/ε_r) (3.15)–(3.18).
Adaptation (3.10), with the optional σ-modification (3.19)
    θ̂' = −Γ ψ r − σ θ̂,   θ = [m, P],  ψ = [ẍ_r, Sᵀ]ᵀ
Re-derived (docs/errata.md): (3.8) in (3.7) gives m ṙ = −k1 r − u_r − k_i∫r − ψᵀθ̃ − ε
(the print has +ε), and V̇ = −k1 r² + r(−ε − u_r) ≤ −k1 r² for k2 ≥ |ε| — (3.10) as printed.
(4.2) prints SᵀP for SᵀP̂ and (4.3) Sᵀ(ẋ)W for Sᵀ(x, ẋ)W; the estimates are used.

Basis: ``basis`` = a list of LIP primitives (``models.lip``: "sgn", "v", "v_absv", "sqrt_sgn",
"x_delta", "exp", "lorentz") or a named set ("case1" … "case4"); ``nn-lip`` uses an RBF centre
grid and ``sigma2`` (σ² of (2.18)).  States: ``m_hat``, ``P_<primitive>`` or ``W_<i>``,
``int_r`` (present when k_i > 0 — the integral term is structural).
Units: k1 N·s/m, k2 N, Γ per state, λ 1/s.
"""
from __future__ import annotations

import numpy as np

from ..errors import ConfigError, ParameterError
from ..models.lip import BASES, PRIMITIVES, primitive_codes, regressor_exprs
from ..models.rbf import basis_exprs
from ._common import rbf_centres, robust_options, switching
from .api import Controller


class LIPAdaptive(Controller):
    type = "lip"
    equations = "(3.8), (3.10), (3.19), (4.2)"
    description = "LIP adaptive control with a basis of LIP primitives"
    nn = False

    def define(self, b):
        nn = self.nn
        lam = b.param("lambda", 5.0, "1/s", positive=True, tune=(0.5, 100.0), doc="error filter λ (3.4)")
        k1 = b.param("k1", 10.0, "N·s/m", positive=True, tune=(1.0, 1000.0), doc="gain on r (3.8)")
        k2 = b.param("k2", 2.0, "N", nonneg=True, tune=(0.01, 20.0), doc="robust gain k2 of u_r (3.8)")
        ki = b.param("ki", 0.0, "N/m", nonneg=True, doc="integral gain (3.8); > 0 adds the state int_r")
        ki_val = b.params[-1].value[0]
        robust, eps_r = robust_options(b)
        sig = b.param("sigma_mod", 0.0, "1/s", nonneg=True, doc="σ-modification (3.19)")
        gamma = b.param("gamma", 100.0 if nn else 0.1, "", positive=True, tune=(1e-3, 1e3), doc="adaptation gain Γ (3.10)")
        gamma_val = b.params[-1].value[0]
        gamma_m = b.param("gamma_m", gamma_val, "", positive=True, doc="adaptation gain of m̂ (default Γ)")
        b.option("variant", "derived", choices=("derived", "printed"), doc="no implemented law differs")
        dv = b.param("dv", 1e-4, "m/s", positive=True, doc="band of x_delta")
        vs = b.param("vs", b.plant.value("vs", 1e-3), "m/s", positive=True, doc="known ẋs of exp/lorentz")
        delta = b.param("delta", 2.0, "1", positive=True, doc="known δ of exp")
        x, v = b.x, b.v
        if nn:
            sigma2 = b.param("sigma2", 10.0, "", positive=True, doc="σ² of (2.18)")
            c1, c2 = rbf_centres(b, list(np.linspace(-0.6, 0.6, 10)), list(np.linspace(-3.5, 3.5, 10)))
            cx = b.param_vector("centres_x", c1, "m", configurable=False)
            cv = b.param_vector("centres_v", c2, "m/s", configurable=False)
            S = basis_exprs(x, v, cx, cv, sigma2, values=(c1, c2))
            P = b.state_vector("W", len(S), unit="N", doc="NN weights (on the dimensionless RBF basis: N)")
            b.info["basis"] = f"rbf {len(S)} centres"
        else:
            basis = b.option("basis", "case1", kind="any", doc="LIP primitives or case1..case4")
            if isinstance(basis, str) and basis not in BASES:
                raise ConfigError(f"controller.basis = {basis!r}: not a basis set ({', '.join(BASES)}) or a list of "
                                  f"primitives ({', '.join(PRIMITIVES)})")
            try:
                names = [PRIMITIVES[i] for i in primitive_codes(basis)]
            except ParameterError as exc:
                raise ConfigError(f"controller.basis: {exc}") from None
            S = regressor_exprs(names, x, v, dv, vs, delta)
            P = [b.state(f"P_{n}", doc=f"estimate of the coefficient of {n}") for n in names]
            b.info["basis"] = ",".join(names)
        mh = _state_first(b, "m_hat", "kg", "estimate of m")   # state order as ψ = [ẍ_r, Sᵀ]ᵀ
        e, ed, r, xrdd = b.errors(lam)
        ur = k2 * switching(r, robust, eps_r)
        u = -k1 * r + mh * xrdd + sum(s * p for s, p in zip(S, P)) - ur
        if ki_val > 0:
            ir = b.state("int_r", unit="m", scale=1.0, doc="∫ r dt")
            b.derivative(ir, r)
            u = u - ki * ir
        b.output(u)
        b.derivative(mh, -gamma_m * xrdd * r - sig * mh)          # (3.10)/(3.19), m̂
        for s, p in zip(S, P):
            b.derivative(p, -gamma * s * r - sig * p)              # (3.10)/(3.19), P̂



def _state_first(b, name, unit, doc):
    """Declare state ``name`` and move it to the front of the state list."""
    sym = b.state(name, 0.0, unit=unit, doc=doc)
    b.states.insert(0, b.states.pop())
    return sym


class NNLIPAdaptive(LIPAdaptive):
    type = "nn-lip"
    equations = "(3.8), (3.10), (4.3)"
    description = "NN (RBF) LIP adaptive control"
    nn = True
    derived = "norm_w"
