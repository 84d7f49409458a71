"""LuGre-based adaptive NN control, case 2 (section 3.3.2): known m, σ0, σ1, σ2; unknown α(x, ẋ).

Auxiliary state δ = z + (m/σ1) r; α̂ = Wᵀ S(x, ẋ) (RBF, (2.18)).  Dual observer (3.40)–(3.41)
    δ̂1' = ẋ − (σ0/σ1) δ̂1 + (mσ0/σ1²) r + (u − (σ1+σ2)ẋ − mẍ_r)/σ1 − r
    δ̂2' = ẋ − (σ0/σ1) δ̂2 + (mσ0/σ1²) r + (u − (σ1+σ2)ẋ − mẍ_r)/σ1 + σ1 r ẋ
Control (3.45)–(3.46)
    u = (σ1+σ2)ẋ + m ẍ_r + u_ar
    u_ar = −c1 r + σ0 δ̂1 − σ1 α̂ |ẋ| δ̂2 − (mσ0/σ1) r − ρ r ẋ² − k σ1 |ẋ| |δ̂2| sgn(r)
NN weights (3.48):  W' = Γ S(x, ẋ) σ1 |ẋ| δ̂2 r.

Damping gain ρ (docs/errata.md, items on (3.43), (3.51)–(3.52)): the observer error obeys
δ̃2' = −(σ0/σ1) δ̃2 − σ1 r ẋ (the print's σ0/σ2 is a typo), and completing the square in the
Lyapunov derivative then needs ρ = σ1³ α_m/σ0 (``variant = "derived"``, default), not the
printed σ1² σ2 α_m/σ0 (``variant = "printed"``).  With (4.1): 3.16e7 vs 4e4 N·s³/m³.
m, σ0, σ1, σ2 are the plant's (known to the design).
Units: δ in m, W in 1/m, c1 N·s/m, k dimensionless, α_m 1/m.
"""
from __future__ import annotations

from ..errors import ConfigError
from ..models.rbf import CHAPTER_CENTERS, basis_exprs
from ..symbolic import functions as f
from ._common import known, rbf_centres, robust_options, switching
from .api import Controller


class LuGreCase2(Controller):
    type = "lugre-2"
    equations = "(3.40)-(3.48), (4.5)-(4.6)"
    description = "LuGre case 2: known m, sigma0-2, NN for alpha(x, v); dual observer"
    derived = "lugre_case2"

    def define(self, b):
        lam = b.param("lambda", 5.0, "1/s", positive=True, tune=(0.5, 100.0), doc="error filter λ (3.4)")
        c1 = b.param("c1", 30.0, "N·s/m", positive=True, tune=(1.0, 1000.0), doc="gain on r (3.46)")
        k = b.param("k", 10.0, "1", nonneg=True, tune=(0.1, 100.0), doc="robust gain (3.46)")
        gamma = b.param("gamma", 10.0, "", positive=True, tune=(1e-3, 1e3), doc="NN adaptation gain Γ (3.48)")
        variant = b.option("variant", "derived", choices=("derived", "printed"), doc="damping gain ρ derived or printed")
        robust, eps_r = robust_options(b)
        sigma2 = b.param("sigma2", 1.0, "", positive=True, doc="σ² of the RBF (2.18)")
        c_1, c_2 = rbf_centres(b, *CHAPTER_CENTERS["4.2.2"])
        m = known(b, "m", "kg", self.type)
        s0, s1, s2 = (known(b, n, u, self.type) for n, u in (("sigma0", "N/m"), ("sigma1", "N·s/m"),
                                                            ("sigma2", "N·s/m")))
        if b.plant.value("sigma1") <= 0:
            raise ConfigError(f"friction.sigma1 must be > 0 for controller lugre-2 (delta = z + m r/sigma1), "
                              f"got {b.plant.value('sigma1')!r}")
        amax = b.plant.friction.info.get("alpha_max") if b.plant.friction is not None else None
        alpha_m = b.param("alpha_m", amax, "1/m", positive=True, doc="upper bound α_m of α (Assumption 2.1)")
        rho = s1 ** 3 * alpha_m / s0 if variant == "derived" else s1 ** 2 * s2 * alpha_m / s0
        cx = b.param_vector("centres_x", c_1, "m", configurable=False)
        cv = b.param_vector("centres_v", c_2, "m/s", configurable=False)
        d1 = b.state("delta_hat1", unit="m", scale=1e-3, stiff=True, doc="observer (3.40)")
        d2 = b.state("delta_hat2", unit="m", scale=1e-3, stiff=True, doc="observer (3.41)")
        W = b.state_vector("W", len(c_1), unit="1/m", doc="NN weights of α̂")
        v = b.v
        e, ed, r, xrdd = b.errors(lam)
        S = basis_exprs(b.x, v, cx, cv, sigma2, values=(c_1, c_2))
        ahat = sum(w * s for w, s in zip(W, S))
        av = f.absolute(v)
        uar = (-c1 * r + s0 * d1 - s1 * ahat * av * d2 - m * s0 / s1 * r - rho * r * v ** 2
               - k * s1 * av * f.absolute(d2) * switching(r, robust, eps_r))          # (3.46)
        b.output((s1 + s2) * v + m * xrdd + uar)                                       # (3.45)
        common = v + m * s0 / s1 ** 2 * r + (b.u - (s1 + s2) * v - m * xrdd) / s1
        b.derivative(d1, common - s0 / s1 * d1 - r)                                    # (3.40)
        b.derivative(d2, common - s0 / s1 * d2 + s1 * r * v)                           # (3.41)
        g = gamma * s1 * av * d2 * r
        for w, s in zip(W, S):
            b.derivative(w, g * s)                                                     # (3.48)
        vals = {p.name: p.value[0] for p in b.params if not p.is_vector}
        sv1, sv0, sv2, am = vals["plant_sigma1"], vals["plant_sigma0"], vals["plant_sigma2"], vals["alpha_m"]
        b.info.update(rho=sv1 ** 3 * am / sv0 if variant == "derived" else sv1 ** 2 * sv2 * am / sv0)

