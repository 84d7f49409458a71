"""Generalized Maxwell-slip (GMS) friction model.

Sources
-------
* [L03] V. Lampaert, F. Al-Bender, J. Swevers, "A generalized Maxwell-slip friction model
  appropriate for control purposes", Proc. IEEE PhysCon 2003, St. Petersburg, pp. 1170–1177.
* [A05] F. Al-Bender, V. Lampaert, J. Swevers, "The generalized Maxwell-slip model: a novel
  model for friction simulation and compensation", IEEE Trans. Automatic Control
  50(11):1883–1887, 2005.

What was verified, and from where: the papers' full text is not reachable from this project's
search tools (docs, pages and code corpora hold abstracts and citations only), so the equations
below are the papers' as the first draft of this module stated them, re-derived here and
cross-checked against two public implementations that cite the papers: ``phtarbiat/master_thesis`` (TU Munich,
``model/functions/friction/gmsFriction_model_midpoint.m``: the per-element latch — a sticking
element starts to slip when |zᵢ| reaches its limit with sgn zᵢ = sgn ẋ, a slipping one sticks
again when ẋ changes sign — and the slip law sgn(ẋ) C αᵢ (1 − zᵢ/z_limit,i) in deflection units)
and ``jchristopherson/friction`` (``friction_gmsm.f90``: F = Σ (kᵢ zᵢ + bᵢ żᵢ) + b_v ẋ, the same
slip law, Σαᵢ = 1, but a memory-free switch "slip whenever at the limit", which is *not* the
papers' latch and loses the frictional lag on deceleration; see the tests).  The closed-form
properties the tests check (virgin curve, Masing's rule, wipe-out, Stribeck steady state,
exponential frictional lag) follow from these equations alone.

The model
---------
N massless elements i = 1 … N, each a spring kᵢ (N/m) between the moving body and a block that
sticks or slips on the surface; zᵢ (m) the spring deflection, Fᵢ = kᵢ zᵢ its force, αᵢ > 0 its
share (Σαᵢ = 1) of the *shared* Stribeck curve

    s(ẋ) = fc + (fs − fc) exp(−(|ẋ|/ẋs)^δ)                                       (N)

    sticking:  dFᵢ/dt = kᵢ ẋ                                   [L03], [A05]
    slipping:  dFᵢ/dt = sgn(ẋ) C (αᵢ − Fᵢ/s(ẋ))               (s taken odd in ẋ)

An element sticks until its force reaches its slip limit, Fᵢ sgn ẋ = αᵢ s(ẋ), and then slips
until the velocity goes through zero, when it sticks again.  With s odd, s = sgn(ẋ) ŝ(|ẋ|),
sgn(ẋ) C (αᵢ − Fᵢ/s) = C (αᵢ sgn ẋ − Fᵢ/ŝ), so in the deflection

    żᵢ = ẋ                                   (sticking)
    żᵢ = (C/kᵢ) (αᵢ sgn ẋ − kᵢ zᵢ / s(ẋ))    (slipping, s > 0 from here on)

C (N/s) is the attraction parameter: a slipping element's force follows a change of s(ẋ) at
the rate C/s(ẋ) (the frictional lag).  (In the deflection form of the implementations above the
same constant appears as C/kᵢ, in m/s.)  The friction force is

    F = Σᵢ kᵢ zᵢ + Σ_{i sticking} σᵢ ẋ + σ2 ẋ,    σᵢ = σ1 kᵢ / Σk                    (N)

with micro-damping on the sticking elements (σᵢ żᵢ = σᵢ ẋ there; with σ1 of LuGre's (2.26) the
presliding spring–damper is Σk, σ1, LuGre's σ0, σ1) and viscous σ2.  The form with damping
(as the Fortran implementation above writes it, citing [A05]) has σᵢ żᵢ for every element; on a
slipping one żᵢ = O(C/kᵢ) and σᵢ|żᵢ| ≤ (σ1 C/Σk)|αᵢ − Fᵢ/s|
(≤ 0.063 N·|αᵢ − Fᵢ/s| with the defaults, 0 in steady sliding) is left out, so that F is
continuous at ẋ = 0 (the plant then integrates GMS like LuGre, with located reversals, instead
of as a stick/slip model).

Properties (tests/models/test_gms.py): with fs = fc the GMS is the rate-independent
Maxwell-slip (Iwan) model — virgin curve φ(x) = Σ min(kᵢ|x|, αᵢ fs) sgn x from rest, branches
F_r + 2 φ((x − x_r)/2) after a reversal at (x_r, F_r) (Masing), and non-local memory: an inner
loop closes where it opened and the outer branch continues as if it had not happened
(wipe-out).  Sliding at constant ẋ, every element slips at αᵢ s(ẋ): F_ss = s(ẋ) sgn ẋ + σ2 ẋ,
the Stribeck curve.  Under a force oscillating below fs the mass does not creep: after the
first loading every cycle is a closed Masing loop (measured ≤ 1.1e-11 m per cycle under
0.6 + 0.5 sin(4πt) N, where LuGre creeps 11.7 µm per cycle).

How the stick/slip switch is written in the definition
------------------------------------------------------
A friction definition is a smooth right-hand side; the engine locates the reversals ẋ = 0 of
a phase (sgn ẋ is the phase's direction) and the stick/slip of the *mass*, but a model cannot
declare state events of its own (an element reaching its limit): that would take an events
kernel sized per system through the engine, the Radau stepper, the sampled loop, the scipy
reference and the prescribed-motion solvers — not done here.  The papers' switch has memory (a
slipping element stays slipping below its limit until ẋ reverses), so each element carries a
latch qᵢ ∈ [0, 1] (1 sticking, 0 slipping).  With rᵢ = kᵢ zᵢ sgn ẋ (the element force along
the motion) and Lᵢ = αᵢ s(ẋ):

    βᵢ = clip((rᵢ/Lᵢ − 1)/ε, 0, 1)         past the limit: 0 at Lᵢ, 1 at (1 + ε) Lᵢ
    ρᵢ = clip(1 − rᵢ/(ε Lᵢ), 0, 1)         the force points against the motion (rᵢ ≤ 0): 1
    wᵢ = (1 − qᵢ (1 − βᵢ)) (1 − ρᵢ)         slip weight (1 slipping, 0 sticking)
    żᵢ = (1 − wᵢ) ẋ + wᵢ (C/kᵢ)(αᵢ sgn ẋ − kᵢ zᵢ/s)
    q̇ᵢ = −λ βᵢ qᵢ + κ (kᵢ |ẋ| / Lᵢ) ρᵢ (1 − qᵢ)
    F = Σ kᵢ zᵢ + Σ σᵢ (1 − wᵢ) ẋ + σ2 ẋ

An element sticks exactly up to its limit (β = 0 below Lᵢ), starts to slip past it and latches
"slipping" at the rate λ = :data:`LATCH_RATE` (1e9 1/s, integrated implicitly); it then slips
whatever s(ẋ) does (β = ρ = 0 below the limit: the papers' memory) until the velocity reverses —
its force then points against the motion, ρ = 1 sticks it at once (w = 0) and resets the latch
within a 1/κ fraction (κ = :data:`RESET_RATE` = 1e3) of its break-away displacement Lᵢ/kᵢ of
travel.  The reset runs on travel, not time, so q̇ is continuous at ẋ = 0 (a time-rate reset
switched on at the reversal defeated Radau on prescribed motions, where sgn ẋ flips inside a
step).  The ramps over ε = :data:`SLIP_MARGIN` (1e-3) keep the stage equations of an implicit
step solvable (a hard switch makes ż jump from ẋ to ≈ 0 at the limit; measured: step size
underflow).

Error of the regularisation: the element force overshoots its limit until the latch closes,
by ≈ √(2 ε Lᵢ kᵢ |ẋ| / λ) and never more than ε Lᵢ (so |ΔF| ≤ ε fs), then relaxes back at C/s.
Measured (tests): virgin curve 1.7e-6 N, Masing branch 2.3e-6 N, wiped-out branch 9.8e-8 N
(fs = fc = 1.5 N); against :func:`simulate_events` (the papers' automaton with every switch
located) 5.7e-6 N max (rms 2.0e-6 N) through sliding and reversals, 1.5e-6 N in presliding —
a few 1e-6 of fs.  The choice of (ε, λ), measured on the chapter scenarios with GMS as the plant
friction: (1e-4, 1e7) is as accurate but ``paper/lugre-2`` fails (step size underflow at 6.6 µs:
its opening transient drives the mass to 2.6 m/s with every element still stuck, and a
break-away removes σᵢ ẋ ≈ 330 N over ε·3.75 µm of travel, 1.4e-10 s); (1e-6, 1e7) is 10×
more accurate but ``paper/lip-1`` and ``paper/lugre-2`` fail (step size underflow at 1.75 ms and
8.2 µs) and prescribed motions take up to 10× longer; (1e-3, 1e9) runs all 15 ``paper/`` scenarios and the 6 ``baseline/``
ones with ``friction.model = "gms"`` (10 s each, 0.1–1.2 s of stepping).  A first draft
(band below the limit, ε = 1e-4, λ = 1e7, re-stick at a time rate) was off by 5.7e-5 N on the
virgin curve and 4.6e-5 N against the automaton in presliding, and stopped (step size
underflow) at the first reversal from sliding on a prescribed motion and at 9.25 s of
``paper/lip-1``.

Designs built on LuGre: a GMS plant states the values such a design takes as known
(``info["equivalents"]``): σ0 = Σkᵢ (the initial slope of the virgin curve, LuGre's presliding
stiffness), and α bounds σ0/fs, σ0/fc; fc, fs, ẋs, σ1, σ2 are GMS parameters of the same meaning.

Units: kᵢ in N/m, αᵢ dimensionless, C in N/s, fc, fs in N, ẋs in m/s, δ dimensionless,
σ1, σ2 in N·s/m, zᵢ in m, qᵢ dimensionless.

Defaults (illustrative; the Stribeck levels and σ1, σ2 are the chapter's (4.1)): N = 4 elements,
αᵢ = i/Σj = (0.1, 0.2, 0.3, 0.4), kᵢ = 1e5 (N + 1 − i)/Σj = (4, 3, 2, 1)·1e4 N/m (Σk = 1e5 N/m
= σ0 of (4.1)), so from rest the elements break away at αᵢ fs/kᵢ = 3.75, 10, 22.5, 60 µm;
C = 20 N/s (lag time s/C ≈ 0.05–0.075 s); fc = 1 N, fs = 1.5 N, ẋs = 1e-3 m/s, δ = 2;
σ1 = √1e5 N·s/m, σ2 = 0.4 N·s/m.
"""
from __future__ import annotations

import numpy as np
import sympy as sp
from ..reference_ode import solve_ivp

from ..errors import DivergenceError, ParameterError
from ..symbolic import functions as _f
from .api import DataclassModel, ModelParams

#: rate λ (1/s) of the stick/slip latch of every element (module docstring)
LATCH_RATE = 1e9
#: relative width ε of the band above the slip limit over which an element goes from stick to slip
SLIP_MARGIN = 1e-3
#: spatial rate κ of the re-stick (per breakaway displacement αᵢ s/kᵢ travelled against the force)
RESET_RATE = 1e3
#: largest number of elements (each adds two states)
N_MAX = 20
#: Σk of the default elements, N/m (σ0 of (4.1))
K_TOTAL = 1e5


def default_elements(n: int) -> tuple:
    """(k, α) of the default ``n`` elements: αᵢ = i/Σj, kᵢ = 1e5 (n + 1 − i)/Σj N/m (i = 1 … n)."""
    n = int(n)
    tot = n * (n + 1) / 2
    alpha = tuple(i / tot for i in range(1, n + 1))
    k = tuple(K_TOTAL * (n + 1 - i) / tot for i in range(1, n + 1))
    return k, alpha


class GMSModel(DataclassModel):
    """Generalized Maxwell-slip friction (Lampaert et al. 2003; Al-Bender et al. 2005): N elements
    kᵢ, αᵢ with stick/slip latches, a shared Stribeck curve, attraction C, viscous σ2."""

    name = "gms"
    equations = "Al-Bender, Lampaert & Swevers, IEEE TAC 50(11) 2005"
    description = ("generalized Maxwell-slip: N spring-slip elements k_i, alpha_i with per-element stick/slip, "
                   "shared Stribeck curve, attraction C, viscous sigma2")

    def parameters(self, b) -> None:
        n = b.option("n", 4, kind="int", lo=1, hi=N_MAX, doc="number of elements N")
        dk, da = default_elements(n)
        b.param_vector("k", dk, "N/m", positive=True,
                       doc="element stiffnesses k_i (default 1e5 (n + 1 - i)/(n (n + 1)/2), i = 1..n)")
        als = b.param_vector("alpha", da, "1", positive=True,
                             doc="element weights alpha_i, sum 1 (default i/(n (n + 1)/2))")
        b.param("C", 20.0, "N/s", positive=True, doc="attraction parameter (slip: dF_i/dt = C (alpha_i sgn v - F_i/s))")
        fc = b.param("fc", 1.0, "N", positive=True, doc="Coulomb level of s(v)")
        fs = b.param("fs", 1.5, "N", positive=True, doc="static level of s(v)")
        b.param("vs", 1e-3, "m/s", positive=True, doc="Stribeck velocity")
        b.param("delta", 2.0, "1", positive=True, doc="Stribeck exponent")
        b.param("sigma1", float(np.sqrt(1e5)), "N·s/m", nonneg=True, doc="micro-damping of sticking elements")
        b.param("sigma2", 0.4, "N·s/m", nonneg=True, doc="viscous coefficient")
        b.require(sp.Abs(sum(als) - 1) <= 1e-9, "alpha must sum to 1 (the elements share the Stribeck curve s(v)), "
                  "got alpha = {alpha}", text="|sum(alpha) - 1| <= 1e-9")
        b.require(fs >= fc, "fs must be >= fc, got fs={fs!r} < fc={fc!r}")

    def physics(self, b, p, obj) -> None:
        n, ks, als, C, fc, fs, vs, delta, s1, s2 = (p.n, p.k, p.alpha, p.C, p.fc, p.fs, p.vs, p.delta,
                                                    p.sigma1, p.sigma2)
        v = b.v
        sg, av_ = _f.sgn(v), _f.absolute(v)
        s = fc + (fs - fc) * _f.exp(-(av_ ** delta) / vs ** delta)        # s(ẋ) > 0
        K = sum(ks)
        zs = [b.state(f"z_{i}", 0.0, unit="m", scale=obj.breakaway_displacements[i], stiff=True,
                      bound=1e3 * obj.fs / obj.k[i], doc=f"deflection of element {i}")
              for i in range(n)]
        qs = [b.state(f"stuck_{i}", 1.0, unit="1", scale=1.0, stiff=True, bound=10.0,
                      doc=f"stick/slip latch of element {i} (1 sticking, 0 slipping)")
              for i in range(n)]
        F = s2 * v
        lam, eps, kap = sp.Float(LATCH_RATE), sp.Float(SLIP_MARGIN), sp.Float(RESET_RATE)
        for i in range(n):
            k, a, z, q = ks[i], als[i], zs[i], qs[i]
            r = k * z * sg                                   # element force along the motion
            L = a * s                                        # its slip limit
            beta = _f.clip((r / L - 1) / eps, 0, 1)          # past the limit (0 at L, 1 at (1 + ε) L)
            rho = _f.clip(1 - r / (eps * L), 0, 1)           # force (almost) against the motion: stick again
            w = (1 - q * (1 - beta)) * (1 - rho)             # slip weight
            zdot_slip = (C / k) * (a * sg - k * z / s)      # dF_i/dt = C (alpha_i sgn v - F_i/s) / k_i
            b.derivative(z, (1 - w) * v + w * zdot_slip)
            b.derivative(q, -lam * beta * q + kap * k * av_ * rho * (1 - q) / L)
            F = F + k * z + (s1 * k / K) * (1 - w) * v
        b.output(F)
        b.extras["stribeck"] = s
        b.info.update(fs_level=obj.fs, fc_level=obj.fc, z_max=float(max(obj.breakaway_displacements)),
                      steady_guess=obj.steady_states, equivalents=lugre_equivalents,
                      alpha_min=sum(obj.k) / obj.fs, alpha_max=sum(obj.k) / obj.fc)


class GMS(ModelParams, model=GMSModel):
    """Parameters of the generalized Maxwell-slip model (module docstring); ``k`` and ``alpha``
    default to :func:`default_elements` of ``n``.

    Notes
    -----
    The methods are closed forms in numpy, independent of the generated code: the tests hold the
    definition (:class:`GMSModel`) against them; :meth:`steady_states` also starts the kernel's
    Newton solve of the sliding steady state (``info["steady_guess"]``).
    """

    # -- closed forms ------------------------------------------------------------------------
    def stribeck(self, v):
        """s(ẋ) = fc + (fs − fc) exp(−(|ẋ|/ẋs)^δ), N (the magnitude; vectorised)."""
        a = np.abs(np.asarray(v, float)) / self.vs
        return self.fc + (self.fs - self.fc) * np.exp(-a ** self.delta)

    def steady_force(self, v):
        """F_ss = s(ẋ) sgn ẋ + σ2 ẋ, N: every element slipping at αᵢ s(ẋ)."""
        v = np.asarray(v, float)
        return np.sign(v) * self.stribeck(v) + self.sigma2 * v

    def steady_states(self, v) -> np.ndarray:
        """Sliding steady state at velocities ``v`` (m/s), shape (len(v), 2n): zᵢ = αᵢ s(ẋ) sgn ẋ/kᵢ
        (every element slipping at its share of the Stribeck curve), stuck_i = 0."""
        v = np.atleast_1d(np.asarray(v, float)).ravel()
        z = np.sign(v)[:, None] * self.stribeck(v)[:, None] * np.array(self.alpha) / np.array(self.k)
        return np.concatenate([z, np.zeros_like(z)], axis=1)

    @property
    def breakaway_displacements(self) -> np.ndarray:
        """Deflection αᵢ fs / kᵢ (m) at which element i starts to slip from rest."""
        return np.array(self.alpha) * self.fs / np.array(self.k)

    def virgin_curve(self, x, level=None):
        """F(x) = Σ min(kᵢ |x|, αᵢ s) sgn x, N, of a slow monotone motion x from rest (all zᵢ = 0)
        with a constant slip level s = ``level`` (default fs): the GMS with fs = fc is exactly this
        Maxwell-slip (Iwan) model."""
        x = np.asarray(x, float)
        s = self.fs if level is None else float(level)
        k, a = np.array(self.k), np.array(self.alpha)
        return np.sign(x) * np.minimum(k * np.abs(x)[..., None], a * s).sum(axis=-1)


def simulate_events(p: GMS, t, x_of_t, v_of_t, *, z0=None, rtol: float = 1e-10) -> dict:
    """The papers' GMS under a prescribed motion with every switch located as an event — the
    reference the definition (:class:`GMSModel`) is checked against; numpy and scipy only,
    independent of the generated code.

    Each element is a hybrid automaton (Lampaert et al. 2003; Al-Bender et al. 2005): sticking,
    żᵢ = ẋ, until its force along the motion reaches its slip limit, kᵢ zᵢ sgn ẋ = αᵢ s(ẋ)
    (a terminal event); slipping, żᵢ = (C/kᵢ)(αᵢ sgn ẋ − kᵢ zᵢ/s(ẋ)), until the velocity goes
    through zero (a terminal event), when every element sticks again.  Between events the modes
    are fixed and scipy's Radau integrates the smooth right-hand side.

    Parameters
    ----------
    p : GMS
    t : array_like
        Output times, s (increasing; t[0] is the start).
    x_of_t, v_of_t : callable
        Position x(t) (m) and velocity ẋ(t) (m/s) of the motion.
    z0 : array_like, optional
        Initial deflections zᵢ (m), default 0; every element starts sticking.
    rtol : float
        Relative tolerance of Radau (atol: 1e-12 of the smallest breakaway displacement).

    Returns
    -------
    dict
        ``t``, ``x``, ``v``, ``z`` (shape (n, len(t))), ``sticking`` (bool, same shape), ``F``
        = Σ kᵢ zᵢ + Σ_sticking σᵢ ẋ + σ2 ẋ (N) and ``events`` (list of (t, what)).
    """
    k, a = np.array(p.k), np.array(p.alpha)
    t = np.asarray(t, float)
    z = np.zeros(p.n) if z0 is None else np.array(z0, float).ravel()
    if z.size != p.n:
        raise ParameterError(f"z0 must have n = {p.n} entries, got {z.size}")
    stick = np.ones(p.n, bool)
    span = t[-1] - t[0]

    def direction(tt):
        v = v_of_t(tt)
        return float(np.sign(v if v != 0 else v_of_t(tt + 1e-9 * span)))

    t0, d = t[0], direction(t[0])
    Z = np.empty((p.n, t.size))
    M = np.empty((p.n, t.size), bool)
    atol = 1e-12 * float(np.min(p.breakaway_displacements))
    log = []
    while True:
        stick &= ~(k * z * d >= a * p.stribeck(v_of_t(t0)))     # already at the limit: slipping

        def rhs(tt, zz, d=d, st=stick.copy()):
            v = v_of_t(tt)
            return np.where(st, v, (p.C / k) * (a * d - k * zz / p.stribeck(v)))

        events, owner = [], []
        for i in np.flatnonzero(stick):
            def limit(tt, zz, i=i, d=d):
                return k[i] * zz[i] * d - a[i] * p.stribeck(v_of_t(tt))
            limit.terminal, limit.direction = True, 1
            events.append(limit)
            owner.append(i)

        def reversal(tt, zz, d=d):
            return v_of_t(tt) * d
        reversal.terminal, reversal.direction = True, -1
        sol = solve_ivp(rhs, (t0, t[-1]), z, method="Radau", rtol=rtol, atol=atol, events=events + [reversal],
                        dense_output=True)
        if sol.status < 0:
            raise DivergenceError(sol.t[-1], sol.t.size, f"solver ({sol.message})", float("nan"))
        t1 = sol.t[-1]
        sel = (t >= t0) & (t <= t1)
        Z[:, sel] = sol.sol(t[sel])
        M[:, sel] = stick[:, None]
        if sol.status != 1:
            break
        z = sol.y[:, -1].copy()
        j = next(i for i, te in enumerate(sol.t_events) if te.size)
        if j < len(owner):
            stick[owner[j]] = False
            log.append((float(t1), f"element {owner[j]} slips"))
        else:
            stick[:] = True
            d = -d
            log.append((float(t1), "reversal: every element sticks"))
        t0 = t1
    X = np.array([x_of_t(tt) for tt in t], float)
    V = np.array([v_of_t(tt) for tt in t], float)
    sig = p.sigma1 * k / k.sum()
    F = (k[:, None] * Z).sum(axis=0) + (sig[:, None] * M).sum(axis=0) * V + p.sigma2 * V
    return {"t": t, "x": X, "v": V, "z": Z, "sticking": M, "F": F, "events": log}


def lugre_equivalents(values: dict) -> dict:
    """The values a LuGre-based design takes as known for a GMS plant: σ0 = Σkᵢ (N/m), the initial
    slope of the virgin curve (LuGre's presliding stiffness, (2.26) with z ≈ x); fc, fs, vs, σ1, σ2
    are GMS parameters of the same meaning."""
    return {"sigma0": float(np.sum(values["k"]))}


