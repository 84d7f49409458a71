"""LuGre-based adaptive NN control, case 3 (section 3.3.3): m, σ0, σ1, σ2 and α all unknown.

F = θẋ + F_z(x, ẋ, z), θ = σ1 + σ2, F_z = σ0 z − σ1 α|ẋ| z (3.54) with the bound (Lemma 2.1)
|F_z| ≤ (σ0 + σ1 α|ẋ|)/α_min = F_zm(x, ẋ) (3.55, derived — the print drops |ẋ|), learned by an
RBF network F̂_zm = Wᵀ S(x, ẋ).  Control (3.58)
    u = −c1 r + θ̂ ẋ + m̂ ẍ_r − F̂_zm sgn(r) − k sgn(r)
Adaptation (3.61)–(3.63)
    θ̂' = −η_θ ẋ r,   m̂' = −η_m ẍ_r r,   W' = Γ S(x, ẋ) |r|
Note: W' ≥ 0 componentwise (S > 0, Γ > 0), so W can only grow; boundedness needs ∫|r| < ∞,
i.e. exact sliding — with any chattering the weights drift (docs/errata.md).
``robust = "tanh"`` replaces both sgn(r) by tanh(r/ε_r) (and |r| by r tanh(r/ε_r)).
Units: θ̂ N·s/m, m̂ kg, W N, c1 N·s/m, k N.
"""
from __future__ import annotations

from ..models.rbf import CHAPTER_CENTERS, basis_exprs
from ..symbolic import functions as f
from ._common import rbf_centres, robust_options, switching
from .api import Controller


class LuGreCase3(Controller):
    type = "lugre-3"
    equations = "(3.58)-(3.63), (4.7)"
    description = "LuGre case 3: all unknown; NN bound of the dynamic friction"
    derived = "norm_w"

    def define(self, b):
        lam = b.param("lambda", 5.0, "1/s", positive=True, tune=(0.5, 100.0), doc="error filter λ (3.4)")
        c1 = b.param("c1", 50.0, "N·s/m", positive=True, tune=(1.0, 1000.0), doc="gain on r (3.58)")
        k = b.param("k", 10.0, "N", nonneg=True, tune=(0.1, 20.0), doc="robust gain (3.58)")
        gamma = b.param("gamma", 10.0, "", positive=True, tune=(1e-3, 1e3), doc="NN adaptation gain Γ (3.63)")
        eta_t = b.param("eta_theta", 10.0, "", positive=True, doc="adaptation gain of θ̂ (3.61)")
        eta_m = b.param("etam", 10.0, "", positive=True, doc="adaptation gain of m̂ (3.62)")
        robust, eps_r = robust_options(b)
        sigma2 = b.param("sigma2", 1.0, "", positive=True, doc="σ² of the RBF (2.18)")
        b.option("variant", "derived", choices=("derived", "printed"), doc="no implemented law differs")
        c_1, c_2 = rbf_centres(b, *CHAPTER_CENTERS["4.2.3"])
        cx = b.param_vector("centres_x", c_1, "m", configurable=False)
        cv = b.param_vector("centres_v", c_2, "m/s", configurable=False)
        th = b.state("theta_hat", unit="N·s/m", doc="estimate of θ = σ1 + σ2")
        mh = b.state("m_hat", unit="kg", doc="estimate of m")
        W = b.state_vector("W", len(c_1), unit="N", doc="NN weights of F̂_zm")
        v = b.v
        e, ed, r, xrdd = b.errors(lam)
        S = basis_exprs(b.x, v, cx, cv, sigma2, values=(c_1, c_2))
        sg = switching(r, robust, eps_r)
        fzm = sum(w * s for w, s in zip(W, S))
        b.output(-c1 * r + th * v + mh * xrdd - fzm * sg - k * sg)   # (3.58)
        b.derivative(th, -eta_t * v * r)                             # (3.61)
        b.derivative(mh, -eta_m * xrdd * r)                          # (3.62)
        ar = f.absolute(r) if robust == "sgn" else r * sg
        for w, s in zip(W, S):
            b.derivative(w, gamma * s * ar)                          # (3.63)

