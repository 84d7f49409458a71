"""LuGre dynamic friction model, chapter eqs (2.26)–(2.31).

    F  = σ0 z + σ1 ż + σ2 ẋ                                   (2.26)/(2.29)
    ż  = ẋ − α(x, ẋ) |ẋ| z                                     (2.27)/(2.30)
    α(ẋ) = σ0 / (fc + (fs − fc) exp(−(ẋ/ẋs)²))                 (2.28)

Units: z in m, σ0 in N/m, σ1 in N·s/m, σ2 in N·s/m, fc, fs in N, ẋs in m/s, α in 1/m.
The one implementation is the symbolic definition at the end of this module
(:class:`LuGreModel`): the engine, the experiments, the identification and the plots run the
code generated from it, and the methods of :class:`LuGre` evaluate it too (α, the steady state
z_ss = sgn(ẋ)/α(ẋ), F_ss = g(ẋ) sgn ẋ + σ2 ẋ, the response to a prescribed motion).

Also here: the Lemma 2.1 bound |z| ≤ 1/α_min (:func:`lemma21_bound`); the position-dependent
form (2.29)–(2.30) integrated for a prescribed motion with a user α(x, ẋ) (:func:`integrate_z`,
:func:`simulate_lugre`); and the dissipativity check (:func:`check_passivity`,
:class:`PassivityWarning`).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
from ..reference_ode import solve_ivp

from ..errors import DivergenceError, check_positive
from ..symbolic import functions as _f
from .api import DataclassModel, ModelParams, kernel_of


def bristle_parameters(b, sigma0_doc: str = "bristle stiffness σ0", fc_doc: str = "Coulomb level fc") -> None:
    """Declare the bristle models' parameters σ0 (N/m), σ1 (N·s/m), σ2 (N·s/m), fc, fs (N) and
    ẋs (m/s) with LuGre's defaults (section 4), and the rule fs ≥ fc: LuGre (2.26)-(2.31) and the
    elastoplastic model share them."""
    b.param("sigma0", 1e5, "N/m", positive=True, doc=sigma0_doc)
    b.param("sigma1", float(np.sqrt(1e5)), "N·s/m", nonneg=True, doc="bristle damping σ1")
    b.param("sigma2", 0.4, "N·s/m", nonneg=True, doc="viscous coefficient σ2")
    fc = b.param("fc", 1.0, "N", positive=True, doc=fc_doc)
    fs = b.param("fs", 1.5, "N", doc="stiction level fs")
    b.param("vs", 1e-3, "m/s", positive=True, doc="Stribeck velocity ẋs")
    b.require(fs >= fc, "fs must be >= fc, got fs={fs!r} < fc={fc!r}")


class LuGreModel(DataclassModel):
    """LuGre (2.26)–(2.28); with ``alpha = "posdep"`` the position-dependent (2.29)–(2.30)."""

    name, equations = "lugre", "(2.26)-(2.31)"
    description = "LuGre bristle model, alpha = 'stribeck' (2.28) or 'posdep' alpha(x, v) (2.29)-(2.30)"
    LOAD_FORM, VISCOUS = True, ("sigma2",)   # load = "actuator" | "external" (models.api.apply_load)

    def parameters(self, b):
        bristle_parameters(b)

    def physics(self, b, p, obj):
        form = b.option("alpha", "stribeck", choices=ALPHA_FORMS,
                        doc="'stribeck': alpha(v) of (2.28); 'posdep': (2.28) / (1 + kappa sin(2 pi x/ell))")
        kappa = ell = None
        vals = {"sigma0": obj.sigma0, "fc": obj.fc, "fs": obj.fs}
        if form == "posdep":
            kappa = b.param("kappa", 0.3, "1", lo=0.0, hi=0.95, doc="relative amplitude of the position dependence")
            ell = b.param("ell", 0.25, "m", positive=True, doc="spatial period of the position dependence")
            vals["kappa"] = b.params[-2].value[0]
        amin, amax = alpha_bounds(vals, form)
        z = b.state("z", 0.0, unit="m", scale=1e-5, stiff=True, bound=10.0 / amin,
                    doc="average bristle deflection (2.27)")
        a = lugre_alpha_expr(b.x, b.v, p.sigma0, p.fc, p.fs, p.vs, form, kappa, ell)
        zd = b.v - a * _f.absolute(b.v) * z                       # (2.27)/(2.30)
        b.derivative(z, zd)
        b.output(p.sigma0 * z + p.sigma1 * zd + p.sigma2 * b.v)   # (2.26)/(2.29)
        b.extras["alpha"] = a
        b.info.update(alpha_min=amin, alpha_max=amax, z_max=1.0 / amin,
                      fs_level=obj.fs, fc_level=obj.fc)   # break-away and Coulomb levels (N)


class LuGre(ModelParams, model=LuGreModel):
    """Parameters of the LuGre model (2.26)–(2.28).

    Notes
    -----
    Defaults are the chapter's simulation parameters (4.1).
    """

    @property
    def alpha_min(self) -> float:
        """Lower bound of α over ẋ, σ0/max(fc, fs) = σ0/fs (1/m) — Assumption 2.1."""
        return self.sigma0 / max(self.fc, self.fs)

    @property
    def alpha_max(self) -> float:
        """Upper bound α_m of α over ẋ, σ0/min(fc, fs) = σ0/fc (1/m) — used in (3.46)."""
        return self.sigma0 / min(self.fc, self.fs)

    # -- additions: steady state, Lemma 2.1 bound, passivity -------------------------------
    @property
    def z_max(self) -> float:
        """Lemma 2.1 bound on the bristle state, 1/α_min = fs/σ0 (m)."""
        return lemma21_bound(self.alpha_min)

    def alpha(self, v, x=0.0):
        """α(ẋ) = σ0 / g(ẋ) of (2.28) in 1/m, g(ẋ) = fc + (fs − fc) e^{−(ẋ/ẋs)²} — the
        definition's α (``LuGreModel``) evaluated with numpy; vectorised."""
        return kernel_of(self).extra("alpha")(x, v)

    def steady_z(self, v):
        """Steady-state bristle deflection z_ss = sgn(ẋ)/α(ẋ) = g(ẋ) sgn(ẋ)/σ0 (m): the root of
        ż = 0 (2.27) found on the generated kernel (:meth:`FrictionKernel.steady_state`)."""
        _, S = kernel_of(self).steady_state(v)
        z = S[:, 0].reshape(np.shape(v))
        return z if z.ndim else float(z)

    def steady_force(self, v):
        """Steady-state friction F_ss = g(ẋ) sgn ẋ + σ2 ẋ = σ0 z_ss + σ2 ẋ (N), on the generated
        kernel (:meth:`FrictionKernel.steady_state`)."""
        F, _ = kernel_of(self).steady_state(v)
        F = F.reshape(np.shape(v))
        return F if F.ndim else float(F)

    def check_passivity(self, warn: bool = True) -> bool:
        """See :func:`check_passivity`."""
        return check_passivity(self, warn=warn)


# ============================================================================ additions
# Position-dependent form (2.29)–(2.30), steady state, Lemma 2.1, dissipativity.

class PassivityWarning(UserWarning):
    """The LuGre parameters violate the sufficient condition for a dissipative map ẋ → F."""


def lemma21_bound(alpha_min: float) -> float:
    """Lemma 2.1: if |z(0)| ≤ 1/α_min then |z(t)| ≤ 1/α_min for all t ≥ 0; returns 1/α_min (m).

    Parameters
    ----------
    alpha_min : float
        Lower bound of α(x, ẋ) over ℝ² (Assumption 2.1), 1/m (> 0).
    """
    return 1.0 / check_positive("alpha_min", alpha_min)


def passivity_bound(sigma2: float, fc: float, fs: float) -> float:
    """Largest σ1 (N·s/m) allowed by the sufficient dissipativity condition σ1 < σ2 fc/(fs − fc).

    Returns ``inf`` when fs = fc (no Stribeck dip: any σ1 ≥ 0 is dissipative).
    """
    if fs <= fc:
        return math.inf
    return sigma2 * fc / (fs - fc)


def check_passivity(p: "LuGre", warn: bool = True) -> bool:
    """Check the sufficient condition for dissipativity of the LuGre map ẋ → F.

    Condition used
    --------------
    ``σ1 < σ2 · fc / (fs − fc)``   (equivalently σ2 > σ1 (fs − fc)/fc; no condition if fs = fc).

    Source: K. J. Åström and C. Canudas-de-Wit, "Revisiting the LuGre friction model",
    IEEE Control Systems Magazine 28(6):101–114, 2008, eq. (7), which builds on N. Barabanov and
    R. Ortega, "Necessary and sufficient conditions for passivity of the LuGre friction model",
    IEEE Trans. Automatic Control 45(4):830–832, 2000. (The B&O paper itself could not be read
    here; the condition was taken from the Åström/Canudas-de-Wit statement as reproduced in public
    code and re-derived below.) Note: it is *not* ``σ1 < 4 σ2 fc/(fs − fc)``.

    Derivation (storage W = σ0 z²/2, g = σ0/α ∈ [fc, fs], |σ0 z| ≤ fs by Lemma 2.1)::

        F ẋ − Ẇ = σ2 ẋ² + σ1 ẋ² (1 − σ0 z sgn(ẋ)/g) + |ẋ| (σ0 z)²/g
                ≥ (σ2 − σ1 (fs − fc)/fc) ẋ²,

    so F ẋ ≥ Ẇ + ρ ẋ² with ρ = σ2 − σ1 (fs − fc)/fc > 0: the map is (input-strictly) passive.
    The bound is attained for a large velocity step taken with σ0 z = ±fs.

    The chapter's values (4.1), σ1 = √1e5 ≈ 316 N·s/m with σ2 = 0.4, fc = 1, fs = 1.5
    (bound 0.8 N·s/m), violate it — the model still works as a plant, but passivity-based
    arguments do not cover it.

    Parameters
    ----------
    p : LuGre
    warn : bool
        Issue a :class:`PassivityWarning` when the condition fails.

    Returns
    -------
    bool
        True when the sufficient condition holds.
    """
    bound = passivity_bound(p.sigma2, p.fc, p.fs)
    ok = p.sigma1 < bound
    if not ok and warn:
        warnings.warn(
            f"LuGre sigma1={p.sigma1:.6g} N*s/m >= sigma2*fc/(fs-fc)={bound:.6g} N*s/m "
            f"(sigma2={p.sigma2:.6g}, fc={p.fc:.6g}, fs={p.fs:.6g}): the sufficient condition for a "
            f"dissipative map v -> F (Astrom & Canudas-de-Wit 2008 eq. 7; Barabanov & Ortega 2000) fails",
            PassivityWarning, stacklevel=2)
    return ok


def integrate_z(t, v_of_t, alpha, x_of_t=None, x0: float = 0.0, z0: float = 0.0,
                rtol: float = 1e-10, atol: float | None = None, z_scale: float = 1e-5):
    """Integrate ż = −α(x, ẋ)|ẋ| z + ẋ, (2.30), for a prescribed motion, with scipy Radau.

    Parameters
    ----------
    t : array_like
        Output times, s (increasing; t[0] is the initial time).
    v_of_t : callable
        ẋ(t), m/s.
    alpha : callable
        α(x, ẋ) in 1/m — any Python callable or numba function of two floats (Remark 2.4).
    x_of_t : callable, optional
        x(t), m. If omitted, x is integrated from ``x0`` along with z.
    x0, z0 : float
        Initial position (m) and bristle state (m).
    rtol : float
        Relative tolerance (default 1e-10).
    atol : float, optional
        Absolute tolerance on z, m (default 1e-8·z_scale).
    z_scale : float
        Typical |z|, m (e.g. fs/σ0), used for the default atol.

    Returns
    -------
    dict
        ``t``, ``x``, ``v``, ``z`` and ``zdot`` arrays (SI units).
    """
    t = np.asarray(t, float)
    atol = 1e-8 * z_scale if atol is None else atol
    own_x = x_of_t is None

    if own_x:
        def rhs(tt, y):
            v = v_of_t(tt)
            return [v, v - alpha(y[0], v) * abs(v) * y[1]]

        def jac(tt, y):
            v = v_of_t(tt)
            return [[0.0, 0.0], [0.0, -alpha(y[0], v) * abs(v)]]

        y0 = [float(x0), float(z0)]
        atol_v = [max(atol, 1e-12), atol]
    else:
        def rhs(tt, y):
            v = v_of_t(tt)
            return [v - alpha(x_of_t(tt), v) * abs(v) * y[0]]

        def jac(tt, y):
            v = v_of_t(tt)
            return [[-alpha(x_of_t(tt), v) * abs(v)]]

        y0 = [float(z0)]
        atol_v = atol
    sol = solve_ivp(rhs, (t[0], t[-1]), y0, method="Radau", t_eval=t, rtol=rtol, atol=atol_v, jac=jac)
    if not sol.success or not np.all(np.isfinite(sol.y)):
        raise DivergenceError(sol.t[-1] if sol.t.size else t[0], sol.t.size, "z", np.nan)
    v = np.array([v_of_t(tt) for tt in t], float)
    if own_x:
        x, z = sol.y
    else:
        x, z = np.array([x_of_t(tt) for tt in t], float), sol.y[0]
    a = np.array([alpha(xi, vi) for xi, vi in zip(x, v)], float)
    zdot = v - a * np.abs(v) * z
    return {"t": t, "x": x, "v": v, "z": z, "zdot": zdot}


def simulate_lugre(p: "LuGre", t, v_of_t, alpha=None, x_of_t=None, x0: float = 0.0, z0: float = 0.0,
                   rtol: float = 1e-10):
    """LuGre response (2.29)–(2.30) to a prescribed motion: t, x, v, z, ż and F (SI units).

    With ``alpha=None`` (the (2.28) of ``p``) the generated kernel of :class:`LuGreModel` is
    integrated (:func:`~frictionlab.sim.motion.simulate_prescribed`); a user ``alpha(x, ẋ)``
    (any Python or numba callable, Remark 2.4) goes through :func:`integrate_z` and
    F = σ0 z + σ1 ż + σ2 ẋ (2.29).
    """
    if alpha is None:
        from ..sim.motion import simulate_prescribed

        return simulate_prescribed(kernel_of(p), t, v_of_t, x_of_t=x_of_t, x0=x0, s0=[z0], rtol=rtol,
                                   atol=1e-8 * p.z_max)
    out = integrate_z(t, v_of_t, alpha, x_of_t=x_of_t, x0=x0, z0=z0, rtol=rtol, z_scale=p.z_max)
    out["F"] = p.sigma0 * out["z"] + p.sigma1 * out["zdot"] + p.sigma2 * out["v"]
    return out


# ============================================================================ definition
# The symbolic LuGre definition — the one implementation the engine, the experiments, the
# identification and the plots run (through generated code).
ALPHA_FORMS = ("stribeck", "posdep")


def lugre_alpha_expr(x, v, sigma0, fc, fs, vs, form: str = "stribeck", kappa=None, ell=None):
    """α(x, ẋ) (1/m) as a sympy expression: (2.28), or its position-dependent form (2.29)–(2.30).

    ``form = "stribeck"``: α = σ0 / (fc + (fs − fc) e^{−(ẋ/ẋs)²})  (2.28).

    ``form = "posdep"`` (our choice for (2.29)–(2.30), Remark 2.4: a normal force that varies
    along the stroke — a cam or a gear mesh — scales the whole Stribeck curve):
    α(x, ẋ) = σ0 / ((fc + (fs − fc) e^{−(ẋ/ẋs)²}) (1 + κ sin(2π x/ℓ))), with 0 ≤ κ < 1 so that
    Assumption 2.1 holds: α_min = σ0/(max(fc, fs)(1 + κ)), α_m = σ0/(min(fc, fs)(1 − κ)).
    """
    g = fc + (fs - fc) * _f.exp(-(v / vs) ** 2)
    if form == "posdep":
        g = g * (1 + kappa * _f.sin(2 * _f.pi * x / ell))
    return sigma0 / g


def alpha_bounds(values: dict, form: str) -> tuple:
    """(α_min, α_m) in 1/m for parameter values (Assumption 2.1)."""
    k = values.get("kappa", 0.0) if form == "posdep" else 0.0
    s0, fc, fs = values["sigma0"], values["fc"], values["fs"]
    return s0 / (max(fc, fs) * (1 + k)), s0 / (min(fc, fs) * (1 - k))
