"""Elastoplastic (single-state) friction model of Dupont, Hayward, Armstrong and Altpeter.

P. Dupont, V. Hayward, B. Armstrong, F. Altpeter, "Single state elastoplastic friction models",
IEEE Trans. Automatic Control 47(5):787–792, 2002 (doi 10.1109/TAC.2002.1000274).

The LuGre model (2.26)–(2.28) of the chapter has ż = ẋ − σ0|ẋ|z/g(ẋ) for every z: any motion,
however small, is partly plastic (ż ≠ ẋ), so a force that oscillates below the break-away
level makes the mass creep ("drift") by a fixed amount per cycle.  The elastoplastic model
multiplies the plastic term by a break-away function α(z, ẋ) that vanishes below a break-away
deflection z_ba: presliding there is purely elastic (ż = ẋ, x − z constant), and the drift is
gone.  Equations (SI units: x, z, z_ba, z_ss in m; ẋ, ẋs in m/s; σ0 N/m; σ1, σ2 N·s/m;
fc, fs, F in N; α, k_ba dimensionless)::

    F     = σ0 z + σ1 ż + σ2 ẋ                                          (as LuGre (2.26))
    ż     = ẋ (1 − α(z, ẋ) z / z_ss(ẋ)),   z_ss(ẋ) = sgn(ẋ) f_ss(ẋ)/σ0
          = ẋ − α(z, ẋ) |ẋ| z σ0 / f_ss(ẋ)
    f_ss(ẋ) = fc + (fs − fc) e^{−(ẋ/ẋs)²}                               (the g of (2.28))
    z_ba  = k_ba fc / σ0,  0 < k_ba < 1  (so 0 < z_ba < min |z_ss| = fc/σ0 for fs ≥ fc)

    α(z, ẋ) = 0                                      if |z| ≤ z_ba or sgn z ≠ sgn ẋ
            = ½ sin(π (|z| − (z_max + z_ba)/2) / (z_max − z_ba)) + ½
                                                     if z_ba < |z| < z_max,  sgn z = sgn ẋ
            = 1                                      if |z| ≥ z_max,          sgn z = sgn ẋ
    with z_max(ẋ) = |z_ss(ẋ)| = f_ss(ẋ)/σ0.

Written with s = z sgn ẋ (the deflection along the motion; s ≤ 0 when sgn z ≠ sgn ẋ):
α = 0 for s ≤ z_ba, the sine for z_ba < s < z_max, 1 for s ≥ z_max — continuous in z (0 at
z_ba, 1 at z_max) and ż continuous in ẋ (ż → 0 at ẋ → 0 whatever α).

Properties (tested in ``tests/models/test_elastoplastic.py``):

* steady sliding at constant ẋ ≠ 0: ż = 0 needs α z/z_ss = 1, i.e. z = z_ss(ẋ) (α = 1 there), so
  F_ss = f_ss(ẋ) sgn ẋ + σ2 ẋ — the Stribeck curve, the same as LuGre's;
* |z(0)| ≤ fs/σ0 implies |z(t)| ≤ fs/σ0 (= z_max of the largest f_ss, as Lemma 2.1 for LuGre):
  beyond z_max(ẋ) along the motion α = 1 and |z| decreases, against the motion ż = ẋ decreases
  |z| too;
* |z| ≤ z_ba for all t ⇒ ż ≡ ẋ (no plastic slip), and the position returns exactly with the
  force: no drift under a force oscillating below σ0 z_ba = k_ba fc.

What was verified and where.  The full text of the 2002 paper could not be read here, so its
equation numbers are not quoted; the same authors' follow-up (V. Hayward, B. Armstrong,
F. Altpeter, P. Dupont, "Discrete-time elasto-plastic friction estimation", IEEE Trans. Control
Systems Technology 17(3), 2009) was readable only as its abstract (single-state models "based
on elasto-plastic presliding" that "reduce drift").  The equations above were checked line by
line against the Sound Design Toolkit's implementation of this model (SkAT-VG/SDT,
``src/SDT/SDTInteractors.c``, ``SDTFriction_ElastoPlastic``): z_ss = sgn(v)(fc + (fs − fc)
e^{−(v/vs)²})/σ0; z_ba = k_ba fc/σ0 (its ``breakAway`` ratio); α = 0 if sgn v ≠ sgn z or
|z| < |z_ba|, ½ + ½ sin(π(z − (z_ss + z_ba)/2)/(z_ss − z_ba)) if |z| < |z_ss|, else 1;
ż = v(1 − α z/z_ss); F = σ0 z + σ1 ż + σ2 v (plus a noise term of its own, not used here).
A Julia implementation seen in the code index (``ElastoPlasticModels.jl``) has the same
sinusoidal α and ż = v(1 − α σ0 sgn(v) z/f_ss(v)) but a constant z_max and no sign condition —
a simplification we do not follow.  z_ba = k_ba fc/σ0 (the break-away deflection as a fraction
of the smallest steady deflection) is SDT's parametrisation; the model only needs
0 < z_ba < z_max(ẋ) for every ẋ, which 0 < k_ba < 1 guarantees.

Defaults: the chapter's (4.1) σ0 = 1e5 N/m, σ1 = √1e5 N·s/m, σ2 = 0.4 N·s/m, fc = 1 N,
fs = 1.5 N, ẋs = 1e-3 m/s, and k_ba = 0.5: below σ0 z_ba = 0.5 N (z_ba = 5 µm) the contact is
purely elastic.

The one implementation is the symbolic definition :class:`ElastoplasticModel`; the engine, the
experiments and the plots run the code generated from it (the methods of
:class:`Elastoplastic` evaluate it too).  With ``load = "actuator" | "external"`` the bristle
force σ0 z + σ1 ż is multiplied by 1 + μ_load|F_load|/fc (:func:`frictionlab.models.api.apply_load`):
fc, fs, and the elastic limit σ0 z_ba of the force, grow with the transmitted force while z and
z_ba keep their no-load dynamics.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from ..symbolic import functions as _f
from .api import DataclassModel, ModelParams, kernel_of
from .lugre import bristle_parameters


class ElastoplasticModel(DataclassModel):
    """Elastoplastic model (Dupont et al. 2002): LuGre's F and Stribeck curve, ż = ẋ − α(z, ẋ)|ẋ| z/z_max."""

    name = "elastoplastic"
    equations = "Dupont et al. 2002 (F of (2.26), g of (2.28))"
    description = ("elastoplastic bristle model: purely elastic below z_ba = kba fc/sigma0 (no drift), "
                   "LuGre's Stribeck curve when sliding")
    LOAD_FORM, VISCOUS = True, ("sigma2",)

    def parameters(self, b):
        bristle_parameters(b, sigma0_doc="bristle (presliding) stiffness σ0",
                           fc_doc="Coulomb level fc (z_ba = kba fc/σ0 must be positive)")
        kba = b.param("kba", 0.5, "1", doc="break-away ratio k_ba = σ0 z_ba/fc: purely elastic while |σ0 z| ≤ k_ba fc")
        b.require(sp.And(kba > 0, kba < 1), "kba must lie in (0, 1) (z_ba = kba fc/sigma0 below the smallest "
                  "steady deflection fc/sigma0), got kba={kba!r}", text="0 < kba < 1")

    def physics(self, b, p, obj):
        zbound = obj.z_max
        z = b.state("z", 0.0, unit="m", scale=1e-5, stiff=True, bound=10.0 * zbound,
                    doc="average bristle deflection (elastic below z_ba)")
        a, zmax = elastoplastic_alpha_expr(z, b.v, p.sigma0, p.fc, p.fs, p.vs, p.kba)
        zd = b.v - a * _f.absolute(b.v) * z / zmax
        b.derivative(z, zd)
        b.output(p.sigma0 * z + p.sigma1 * zd + p.sigma2 * b.v)
        b.extras["alpha"] = a
        # Newton's start for the steady state: deep in the α = 1 region, where ż = ẋ − |ẋ| z/z_max
        # is linear in z and one step lands on z_ss (from α = 0 the slope ∂ż/∂z is 0)
        b.info["steady_guess"] = lambda v, zz=10.0 * zbound: (np.sign(v) * zz)[:, None]
        b.info.update(z_max=zbound, z_ba=obj.z_ba, fs_level=obj.fs, fc_level=obj.fc)


class Elastoplastic(ModelParams, model=ElastoplasticModel):
    """Parameters of the elastoplastic model (Dupont et al. 2002; see the module docstring).

    Notes
    -----
    Defaults are the chapter's (4.1) with k_ba = 0.5 (z_ba = 5e-6 m).
    """

    @property
    def z_ba(self) -> float:
        """Break-away deflection z_ba = k_ba fc/σ0, m: below it presliding is purely elastic."""
        return self.kba * self.fc / self.sigma0

    @property
    def z_max(self) -> float:
        """Bound on |z| (m): fs/σ0, the largest steady deflection f_ss(0)/σ0."""
        return max(self.fs, self.fc) / self.sigma0

    def stribeck(self, v):
        """f_ss(ẋ) = fc + (fs − fc) e^{−(ẋ/ẋs)²} in N (numpy, vectorised; the closed form)."""
        v = np.asarray(v, float)
        return self.fc + (self.fs - self.fc) * np.exp(-(v / self.vs) ** 2)

    def alpha(self, z, v):
        """α(z, ẋ) (dimensionless) of the generated definition, evaluated with numpy; vectorised."""
        zz, vv = np.broadcast_arrays(np.asarray(z, float), np.asarray(v, float))
        return kernel_of(self).extra("alpha")(np.zeros(zz.shape), vv, states=zz[..., None])

    def steady_z(self, v):
        """Steady-state deflection z_ss = sgn(ẋ) f_ss(ẋ)/σ0 (m): the root of ż = 0 found on the
        generated kernel (:meth:`FrictionKernel.steady_state`)."""
        _, S = kernel_of(self).steady_state(v)
        z = S[:, 0].reshape(np.shape(v))
        return z if z.ndim else float(z)

    def steady_force(self, v):
        """Steady-state friction F_ss = f_ss(ẋ) sgn ẋ + σ2 ẋ (N), on the generated kernel."""
        F, _ = kernel_of(self).steady_state(v)
        F = F.reshape(np.shape(v))
        return F if F.ndim else float(F)


def elastoplastic_alpha_expr(z, v, sigma0, fc, fs, vs, kba):
    """(α(z, ẋ), z_max(ẋ) = f_ss(ẋ)/σ0) as sympy expressions (see the module docstring)."""
    g = fc + (fs - fc) * _f.exp(-(v / vs) ** 2)          # f_ss(ẋ), N
    zmax = g / sigma0                                     # |z_ss(ẋ)|, m
    zba = kba * fc / sigma0                               # z_ba, m
    s = z * _f.sgn(v)                                     # deflection along the motion, m
    transition = (1 + _f.sin(_f.pi * (s - (zmax + zba) / 2) / (zmax - zba))) / 2
    a = _f.Piecewise((0, s <= zba), (transition, s < zmax), (1, True))
    return a, zmax


__all__ = ["Elastoplastic", "ElastoplasticModel", "elastoplastic_alpha_expr"]
