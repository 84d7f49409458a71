"""The closed loop as generated code: plant m ẍ + F = u (3.1) + friction model + controller.

:func:`build_system` takes the friction model's and the controller's definitions, assembles the
closed loop symbolically, and generates the kernels the engine calls (all with the one
signature of :mod:`frictionlab.sim.ffi`):

===============  ==================================================================  ==========
kernel           what                                                                 y
===============  ==================================================================  ==========
``cl_rhs``       continuous closed loop: ẏ, out = [u, F]                              full
``pl_rhs``       plant alone, u = w[W_U] held (sampled loop, experiments, fits)       plant
``ctrl_pre``     the controller's per-sample values → w[NW + k]: the desired trajectory   controller
                 and the transcendental functions of t, x_meas, v_est alone
``ctrl_law``     the control u from measured x = w[W_XM], ẋ = w[W_VM] → out[0]        controller
``ctrl_deriv``   the controller's state derivatives at u = w[W_U]                     controller
``ctrl_diag``    a_i = ∂ṡ_i/∂s_i where ṡ_i is linear in s_i (else 0): the exact        controller
                 (exponential) update over a sample period
``ctrl_law_sv``  the law with its sliding-mode sgn terms set-valued (implicit Euler,   controller
                 Acary & Brogliato 2010), period w[W_TS], nominal mass w[W_MNOM]
``fr_eval``      the friction force F (out[0]) and ṡ of the friction states           friction
``fr_rate``      Ḟ (out[0]) along a motion with ẍ = w[W_A], u̇ = w[W_UDOT]            friction
``cl_events``,   stick/slip event functions and the mode switch (models whose force   full
``cl_jump``      jumps at ẋ = 0); ``pl_events``, ``pl_jump`` for the plant alone      plant
===============  ==================================================================  ==========

Layouts (computed here, by name; nothing else knows a position):

* y (full) = [x, ẋ, friction states…, controller states…]; the plant part is the first
  2 + n_friction entries;
* p = [m, friction parameters…, controller parameters…, trajectory kind, n, trajectory…];
* w = discrete modes and held inputs (``W_*`` below), then the controller's per-sample values
  (``System.nw`` entries in all); out = [u, F].

Stick/slip (the method): for a model with stiction, slip phases are integrated with sgn ẋ
replaced by the fixed direction of motion (and |ẋ| by dir·ẋ), so the right-hand side is smooth
inside a phase; the event ``ẋ·dir = 0`` ends a slip phase, ``F(0⁻) ≤ u_net ≤ F(0⁺)`` keeps the
mass stuck (ẋ ≡ 0, x frozen, F = u_net — the force of constraint), and leaving that interval
starts a slip phase in the direction of the net force.  Events are located by the steppers to
machine precision on the step size (see :mod:`frictionlab.sim.engine`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..errors import ConfigError
from ..symbolic.builder import Definition
from ..symbolic.codegen import Function, build_module

# ---- w slots ---------------------------------------------------------------------------------
(W_STUCK, W_DIR, W_U, W_D, W_XM, W_VM, W_EVENT, W_F, W_A, W_UDOT, W_TS, W_MNOM, W_SV_GZ, W_SV_R, W_SLIDE,
 W_SIGMA) = range(16)
NW = 16
# ---- out slots -------------------------------------------------------------------------------
O_U, O_F = 0, 1
NOUT = 4
N_EVENTS = 4
#: Baumgarte rate (1/s) that holds r on its surface in a Filippov sliding phase: ṙ = −KAPPA r
KAPPA = 1000.0
#: up to this many states the Jacobian block covers every state (exact-Jacobian behaviour);
#: above it only the plant and the controller's declared stiff states
FULL_JACOBIAN_MAX_STATES = 16

_W_NAMES = {W_STUCK: "w_stuck", W_DIR: "w_dir", W_U: "w_u", W_D: "w_d", W_XM: "w_xm", W_VM: "w_vm",
            W_EVENT: "w_event", W_F: "w_F", W_A: "w_a", W_UDOT: "w_udot", W_TS: "w_Ts", W_MNOM: "w_mnom",
            W_SV_GZ: "w_sv_gz", W_SV_R: "w_sv_r", W_SLIDE: "w_slide", W_SIGMA: "w_sigma"}


def _w(i):
    return sp.Symbol(_W_NAMES[i], real=True)


@dataclass(frozen=True)
class Layout:
    """Positions of every named quantity in y, p (read-only description)."""

    state_names: tuple          # full y
    n_friction: int
    n_controller: int
    p_friction: slice
    p_controller: slice
    p_traj: int                 # index of the trajectory kind in p
    n_p_fixed: int              # parameters before the trajectory block

    @property
    def n_plant(self) -> int:
        return 2 + self.n_friction

    @property
    def n(self) -> int:
        return self.n_plant + self.n_controller


@dataclass
class System:
    """A generated closed loop: kernel addresses, layout, and the definitions it came from."""

    friction: Definition
    controller: Definition | None
    layout: Layout
    module: object
    stick: bool
    oracle: bool
    names: dict = field(default_factory=dict)   # kernel name → its codegen.Function (C via .c_body())
    S_cl: np.ndarray = None                     # Jacobian block of cl_rhs (state indices)
    S_pl: np.ndarray = None                     # Jacobian block of pl_rhs
    phase_cl: bool = False                      # cl_rhs in phase form (reversal events)
    phase_pl: bool = False
    sliding: bool = False                       # cl_rhs integrates a sliding-mode sgn in the Filippov sense
    n_pre: int = 0                              # per-sample slots w[NW:NW + n_pre] that ctrl_pre fills

    @property
    def nw(self) -> int:
        """Length of the w array: the NW slots and the controller's per-sample values."""
        return NW + self.n_pre

    def address(self, kernel: str) -> int:
        """Address of a generated kernel (compiled on first use; cached on disk)."""
        if kernel not in self.names:
            return 0
        return self.module.address(kernel)

    def params(self, friction: Definition, controller: Definition | None, m: float, traj_kind: int,
               traj_params, dist_kind: int = 0, dist_params=(0.0,)) -> np.ndarray:
        """The flat parameter vector p: mass ``m`` (kg), the values of ``friction`` and
        ``controller`` (definitions of this system's structure), a trajectory and a disturbance
        (``[kind, n, data…]`` blocks, see :mod:`frictionlab.trajectories`, :mod:`frictionlab.disturbances`)."""
        parts = [[m], friction.param_values]
        if controller is not None:
            parts.append(controller.param_values)
        tp = np.asarray(traj_params, dtype=np.float64)
        dp = np.asarray(dist_params, dtype=np.float64)
        return np.concatenate([np.concatenate(parts), [float(traj_kind), float(tp.size)], tp,
                               [float(dist_kind), float(dp.size)], dp]).astype(np.float64)


def _stiction_levels(F, v, dir_sym, d: Definition):
    """(F(0⁺), F(0⁻)) as expressions, or None when F does not jump at ẋ = 0."""
    if d.stiction is not None:
        pos, neg = d.stiction
    else:
        pos = F.subs(dir_sym, 1).subs(v, 0)
        neg = F.subs(dir_sym, -1).subs(v, 0)
    if sp.simplify(pos - neg) == 0:
        return None
    return sp.sympify(pos), sp.sympify(neg)


def _phase_form(expr, v, dir_sym):
    """The right-hand side inside a phase of constant direction of motion: sgn ẋ → dir and
    |ẋ| → dir·ẋ (exact while ẋ keeps the sign dir), so that it is smooth up to the event ẋ = 0.
    |ẋ| under a fractional power (√|ẋ| of the LIP model) stays |ẋ|: a Newton iterate that
    overshoots ẋ = 0 inside a step must not take the root of a negative number."""
    e = sp.sympify(expr).replace(sp.sign, lambda a: dir_sym if a == v else sp.sign(a))
    keep = sp.Dummy("absv")
    e = e.replace(lambda q: q.is_Pow and q.base == sp.Abs(v) and not q.exp.is_integer,
                  lambda q: sp.Pow(keep, q.exp))
    e = e.replace(sp.Abs, lambda a: dir_sym * v if a == v else sp.Abs(a))
    return e.xreplace({keep: sp.Abs(v)})


def _has_kink(exprs, v) -> bool:
    """True when an expression has sgn ẋ or |ẋ| (a kink or jump at ẋ = 0)."""
    return any(sp.sympify(e).has(sp.sign(v)) or sp.sympify(e).has(sp.Abs(v)) for e in exprs)


def _derivative(e, s):
    """∂e/∂s with the distributions of sgn/|·|/max/min replaced by their values off the kink."""
    d = sp.diff(e, s)
    d = d.replace(lambda q: isinstance(q, sp.Derivative) and q.expr.func in (sp.sign, sp.Heaviside),
                  lambda q: sp.S.Zero)
    d = d.replace(sp.DiracDelta, lambda *a: sp.S.Zero)
    d = d.replace(sp.Heaviside, lambda a, *r: sp.Piecewise((1, a > 0), (0, True)))
    return d


def _jacobian_body(rows, cols, exprs, target="dy"):
    """Assignments J[ii, jj] = ∂exprs[rows[ii]]/∂cols[jj] (row-major, every entry written)."""
    body = []
    ns = len(cols)
    for ii, i in enumerate(rows):
        for jj, c in enumerate(cols):
            body.append((f"{target}[{ii * ns + jj}]", _derivative(exprs[i], c)))
    return body


def sliding_term(law, xd):
    """(sgn atom, its argument r, the gain G) of the law's sliding-mode term −G sgn r, or None.

    A sgn whose argument involves the desired trajectory switches on the sliding variable r;
    u must be linear in it with G = −∂u/∂sgn r (state dependent allowed)."""
    law = sp.sympify(law)
    for s in sorted(law.atoms(sp.sign), key=sp.default_sort_key):
        arg = s.args[0]
        if xd not in arg.free_symbols:
            continue
        z = sp.Dummy("zeta")
        G = -sp.diff(law.xreplace({s: z}), z)
        if G.has(z):
            return None
        return s, arg, G
    return None


def shared_constants(friction: Definition, controller: Definition | None) -> tuple:
    """Names X of the controller's constants ``plant_X`` (a plant value the design takes as
    known, :func:`frictionlab.controllers._common.known`) that equal the friction model's scalar
    parameter X in these definitions.

    The closed-loop kernels (``cl_*``) then read the plant's parameter for both, so that what
    the design and the plant compute alike is computed once per call: the LuGre designs' known
    α(ẋ) = σ0 / g(ẋ) and the plant's ż share the Stribeck curve g(ẋ) and its exp (paper/lugre-1:
    two exp calls and two divisions become one each; the right-hand side ≈ 15 % cheaper).  The
    values are equal, so the results are too; the controller's own kernels (sampled loop, C
    export) keep reading its constants.  Part of :func:`frictionlab.sim.simulate.get_system`'s
    key: a design whose constant differs from the plant's (none of the built-in ones) gets a
    System of its own.
    """
    if controller is None:
        return ()
    fr = {q.name: q for q in friction.params if len(q.symbols) == 1}
    out = []
    for q in controller.params:
        if q.configurable or len(q.symbols) != 1 or not q.name.startswith("plant_"):
            continue
        f = fr.get(q.name[len("plant_"):])
        if f is not None and float(f.value[0]) == float(q.value[0]):
            out.append(f.name)
    return tuple(out)


def build_system(friction: Definition, controller: Definition | None = None, filippov: bool = True,
                 phase: bool = True, share: tuple = ()) -> System:
    """Generate (or load from the cache) the kernels of the closed loop ``friction`` + ``controller``.

    ``share``: names from :func:`shared_constants` — the closed-loop kernels read the friction
    parameter X wherever the controller reads its constant ``plant_X``.

    ``filippov``: integrate a sliding-mode sgn term of the law in the Filippov sense (below).
    ``phase``: integrate sgn ẋ and |ẋ| in their phase form with located reversals; ``False``
    gives the literal right-hand side (what an outside solver without events must integrate —
    the benchmarks' peers).

    Sliding modes as sliding modes
    ------------------------------
    For a law u = u_rest − G sgn r (r the sliding variable), the continuous loop has two modes.
    *Reaching* (w[W_SLIDE] = 0): sgn r is the fixed sign σ = w[W_SIGMA] of r, the event σr = 0
    ends it.  There, ṙ is linear in ζ = the value of sgn r: ṙ = A + Bζ (A, B from the
    symbolic closed loop: ṙ = r_x ẋ + r_ẋ ẍ + r_xd ẋ_d + r_vd ẍ_d with ẍ = (u(ζ) + d − F)/m), and
    Filippov's solution slides iff the equivalent control ζ_eq = −(A + κ r)/B lies in [−1, 1]
    (κ = KAPPA holds r on the surface against drift).  *Sliding* (w[W_SLIDE] = 1): ζ = ζ_eq, a
    smooth right-hand side; the events 1 ∓ ζ_eq = 0 end it (the switching can no longer hold r)
    and reaching resumes with σ = sgn ζ_eq.  |r| in the laws (case 3's Ẇ = Γ S |r|) is σr.  The
    step size is then set by accuracy, not by chattering.  Not combined with stiction in the
    plant (there the literal sgn runs).
    """
    fi = friction.inputs
    nf = len(friction.states)
    nc = len(controller.states) if controller is not None else 0
    nfp = friction.param_values.size
    ncp = controller.param_values.size if controller is not None else 0
    p_fr = slice(1, 1 + nfp)
    p_ct = slice(1 + nfp, 1 + nfp + ncp)
    p_traj = 1 + nfp + ncp
    names = ("x", "v", *friction.state_names, *(controller.state_names if controller is not None else ()))
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ConfigError(f"state names clash between plant, friction model and controller: {dup}")
    layout = Layout(names, nf, nc, p_fr, p_ct, p_traj, p_traj)

    # ---- symbols
    x, v = sp.Symbol("y_x", real=True), sp.Symbol("y_v", real=True)
    m = sp.Symbol("p_m", real=True)
    t = sp.Symbol("t", real=True)
    xd, vd, ad = (sp.Symbol(n, real=True) for n in ("tr_xd", "tr_vd", "tr_ad"))
    dist_d = sp.Symbol("dist_d", real=True)
    dir_ = _w(W_DIR)
    fs_syms = friction.state_symbols
    cs_syms = controller.state_symbols if controller is not None else []

    loads_p = [(m, "p[0]")]
    for i, s in enumerate(friction.param_symbols):
        loads_p.append((s, f"p[{1 + i}]"))
    if controller is not None:
        for i, s in enumerate(controller.param_symbols):
            loads_p.append((s, f"p[{1 + nfp + i}]"))
    loads_w = [(_w(i), f"w[{i}]") for i in _W_NAMES]

    # ---- friction, as a function of plant (x, ẋ), its states and the applied force: the net
    # force u_net = u_ + d (the inputs u), and its parts the actuator force u_ (u_act) and the
    # external force d = w[W_D] + dist_d(t) of [disturbance] (f_ext), for load-dependent friction
    u_app = sp.Symbol("u_net", real=True)
    uvar = sp.Symbol("u_", real=True)
    d_ext = _w(W_D) + dist_d
    fsub = {fi.x: x, fi.v: v, fi.t: t, fi.u: u_app, fi.u_act: uvar, fi.f_ext: d_ext}
    F_expr = sp.sympify(friction.output).xreplace(fsub)
    dF_expr = [sp.sympify(e).xreplace(fsub) for e in friction.derivs]

    # ---- controller
    oracle = False
    if controller is not None:
        ci = controller.inputs
        if ci.u in sp.sympify(controller.output).free_symbols:
            raise ConfigError(f"controller {controller.type!r}: the law may not read its own output b.u")
        oracle = controller.uses("F_true") or controller.uses("m_true")

    # the controller's known plant constants → the plant's parameters, in the closed loop only
    shared = {}
    if controller is not None and share:
        fr_sym = {q.name: q.symbols[0] for q in friction.params if len(q.symbols) == 1}
        shared = {q.symbols[0]: fr_sym[q.name[len("plant_"):]] for q in controller.params
                  if q.name.startswith("plant_") and q.name[len("plant_"):] in share}

    def ctrl_exprs(xs, vs, F_true, u_sym, closed=True):
        ci = controller.inputs
        sub = {ci.t: t, ci.x: xs, ci.v: vs, ci.xd: xd, ci.vd: vd, ci.ad: ad, ci.F_true: F_true, ci.m_true: m,
               ci.u: u_sym, **(shared if closed else {})}
        law = sp.sympify(controller.output).xreplace(sub)
        der = [sp.sympify(e).xreplace(sub) for e in controller.derivs]
        return law, der

    # ---- phases of constant direction of motion: a right-hand side with sgn ẋ or |ẋ| is
    # integrated in its phase form (smooth), and the event ẋ·dir = 0 ends a phase: a reversal,
    # or — for a model with stiction — the end of a slip phase (stick/slip below)
    Fvar, unet_var = sp.Symbol("F_", real=True), u_app
    law_cl, der_cl = ctrl_exprs(x, v, sp.S.Zero, uvar) if controller is not None else (sp.S.Zero, [])
    phase_pl = phase and _has_kink([F_expr, *dF_expr], v)
    phase_cl = phase and (phase_pl or (controller is not None and _has_kink([law_cl, *der_cl], v)))
    F_phase = _phase_form(F_expr, v, dir_)
    dF_phase = [_phase_form(e, v, dir_) for e in dF_expr]
    levels = _stiction_levels(F_phase, v, dir_, friction)
    if levels is not None and friction.stiction is not None:
        levels = tuple(sp.sympify(e).xreplace(fsub) for e in levels)
    stick = levels is not None

    # the trajectory and disturbance blocks at the end of p: [kind, n, data…] each
    blocks = (f"    _o = {p_traj + 2} + int(p[{p_traj + 1}])\n"
              f"    _pa = _carray(p, (_o + 2 + int(p[_o + 1]),))\n"
              f"    dist_d = _disturbance(int(_pa[_o]), _pa[_o + 2:], t)")
    traj_pre = blocks + f"\n    tr_xd, tr_vd, tr_ad = _desired(int(_pa[{p_traj}]), _pa[{p_traj + 2}:_o], t)"
    dist_pre = blocks
    funcs = []

    def plant_exprs(with_ctrl, zeta=None):
        """(body of the rhs kernel, full expressions of ẏ per mode for the Jacobian); ``zeta``:
        the value given to the sliding-mode sgn term (Filippov modes)."""
        phase = phase_cl if with_ctrl else phase_pl
        Fp = F_phase if phase else F_expr
        dFp = dF_phase if phase else dF_expr
        body = []
        if with_ctrl:
            # the oracle F at the last held actuator force (F may read u_, u_net: load dependence)
            F_or = Fp.xreplace({u_app: sp.Symbol("u_or", real=True), uvar: _w(W_U)}) if oracle else sp.S.Zero
            law, der = ctrl_exprs(x, v, F_or, uvar)
            if phase:
                law, der = _phase_form(law, v, dir_), [_phase_form(e, v, dir_) for e in der]
            if zeta is not None:
                sat, sarg = slide[0], slide[1]
                rep = {sat: zeta, sp.Abs(sarg): _w(W_SIGMA) * sarg}
                law, der = law.xreplace(rep), [sp.sympify(e).xreplace(rep) for e in der]
            if oracle:   # the oracle F (static models: at u_net = u of the last held value)
                body.append(("u_or", _w(W_U) + d_ext))
            body.append(("u_", law))
        else:
            law, der = _w(W_U), []
            body.append(("u_", law))
        body.append(("u_net", uvar + d_ext))
        slip = [v, (unet_var - Fvar) / m]
        if stick:
            body.append(("if", _w(W_STUCK) > 0.5))
            body += [("F_", unet_var), ("dy[0]", sp.S.Zero), ("dy[1]", sp.S.Zero)]
            body.append(("else",))
            body += [("F_", Fp), ("dy[0]", slip[0]), ("dy[1]", slip[1])]
            body.append(("end",))
        else:
            body += [("F_", Fp), ("dy[0]", slip[0]), ("dy[1]", slip[1])]
        for i, e in enumerate(dFp):
            body.append((f"dy[{2 + i}]", e))
        for i, e in enumerate(der):
            body.append((f"dy[{2 + nf + i}]", e))
        body += [("out[0]", uvar), ("out[1]", Fvar), ("out[2]", d_ext)]
        # full expressions (locals substituted) for differentiation, per mode
        oracle_sub = {sp.Symbol("u_or", real=True): _w(W_U) + d_ext}
        usub = {uvar: sp.sympify(law).xreplace(oracle_sub)}
        unet_full = (uvar + d_ext).xreplace(usub)
        tail = [e.xreplace({unet_var: unet_full}).xreplace(usub) for e in dFp] + \
               [sp.sympify(e).xreplace(oracle_sub).xreplace(usub).xreplace({unet_var: unet_full}) for e in der]
        F_full = Fp.xreplace({unet_var: unet_full}).xreplace(usub)
        slip_full = [v, (unet_full - F_full) / m] + tail
        stuck_full = [sp.S.Zero, sp.S.Zero] + tail
        return body, slip_full, stuck_full

    loads_y = [(x, "y[0]"), (v, "y[1]")] + [(s, f"y[{2 + i}]") for i, s in enumerate(fs_syms)] + \
              [(s, f"y[{2 + nf + i}]") for i, s in enumerate(cs_syms)]
    loads = loads_y + loads_p + loads_w
    all_y = [x, v, *fs_syms, *cs_syms]
    n_all = len(all_y)
    n_pl = 2 + nf
    # the Jacobian block the steppers solve implicitly: every state of a small system, else the
    # plant and the states a definition declares stiff
    S_cl = list(range(n_all)) if n_all <= FULL_JACOBIAN_MAX_STATES else \
        list(range(n_pl)) + [n_pl + i for i in (controller.stiff if controller is not None else ())]
    S_pl = list(range(n_pl))

    def jac_body(slip_full, stuck_full, S):
        cols = [all_y[j] for j in S]
        if stick:
            return ([("if", _w(W_STUCK) > 0.5)] + _jacobian_body(S, cols, stuck_full) + [("else",)]
                    + _jacobian_body(S, cols, slip_full) + [("end",)])
        return _jacobian_body(S, cols, slip_full)

    # ---- Filippov sliding modes of the continuous loop (see the docstring)
    slide = zeta_eq = None
    if controller is not None and filippov and not stick:
        law_p = _phase_form(law_cl, v, dir_) if phase_cl else law_cl
        found = sliding_term(law_p, xd)
        if found is not None:
            sat, sarg, G = found
            ok = not (sarg.free_symbols & (set(cs_syms) | set(fs_syms) | {ad})) and \
                not G.has(sp.Abs(sarg)) and not G.has(sat)
            if ok:
                Z = sp.Dummy("Z")
                slide = (sat, sarg)
                u_z = law_p.xreplace({sat: Z, sp.Abs(sarg): _w(W_SIGMA) * sarg})
                Fp = F_phase if phase_cl else F_expr
                unet_z = u_z + d_ext
                acc = (unet_z - Fp.xreplace({u_app: unet_z, uvar: u_z})) / m
                rdot = (sp.diff(sarg, x) * v + sp.diff(sarg, v) * acc + sp.diff(sarg, xd) * vd
                        + sp.diff(sarg, vd) * ad + sp.diff(sarg, t))
                B = sp.diff(rdot, Z)
                A = rdot.xreplace({Z: 0})
                if not B.has(Z) and B != 0:
                    zeta_eq = -(A + KAPPA * sarg) / B
                else:
                    slide = None

    for pre, with_ctrl, S, prelude in (("cl", True, S_cl, traj_pre), ("pl", False, S_pl, dist_pre)):
        if with_ctrl and controller is None:
            continue
        what = ("continuous closed loop: dy = [x', v', friction states', controller states'], out = [u, F, d]"
                if with_ctrl else "plant with held force u = w[W_U]: dy = [x', v', friction states'], out = [u, F, d]")
        if with_ctrl and slide is not None:
            bs, slip_s, stuck_s = plant_exprs(True, zeta_eq)
            bn, slip_n, stuck_n = plant_exprs(True, _w(W_SIGMA))
            body = [("if", _w(W_SLIDE) > 0.5)] + bs + [("else",)] + bn + [("end",)]
            jac = ([("if", _w(W_SLIDE) > 0.5)] + jac_body(slip_s, stuck_s, S) + [("else",)]
                   + jac_body(slip_n, stuck_n, S) + [("end",)])
        else:
            body, slip_full, stuck_full = plant_exprs(with_ctrl)
            jac = jac_body(slip_full, stuck_full, S)
        funcs.append(_F(f"{pre}_rhs", loads, body, prelude, what))
        funcs.append(_F(f"{pre}_jac", loads, jac, prelude,
                        f"analytic Jacobian of {pre}_rhs on the block S = {S} (row-major into dy)"))

        # ---- controller alone (sampled loop, C export)
    n_pre = 0
    if controller is not None:
        xm, vm = _w(W_XM), _w(W_VM)
        law, der = ctrl_exprs(xm, vm, _w(W_F), _w(W_U), closed=False)
        # the rate of each state in its own derivative along the controller's loop: the law is
        # substituted for u (an observer driven by u, as in a DOB, sees u move with its state)
        diag = []
        for i, (s, e) in enumerate(zip(cs_syms, der)):
            a = sp.diff(e.xreplace({_w(W_U): law}), s)
            diag.append((f"dy[{i}]", a if not a.has(s) else sp.S.Zero))
        u_sv, gz, rr = set_valued_law(law, xd, _w(W_TS), _w(W_MNOM), _w(W_SV_GZ), _w(W_SV_R))
        # per-sample values (ctrl_pre), computed once per sample into w[NW + k] instead of in
        # every kernel call: the desired trajectory (when the controller reads it) and the
        # transcendental functions of the sample's inputs alone (t, x_meas, v_est, F_true,
        # parameters) — an RBF basis, a Stribeck curve of the measured velocity.  The kernels
        # then read the same values (bit for bit) from w.
        dynamic = set(cs_syms) | {_w(W_U), _w(W_SV_GZ), _w(W_SV_R)}
        ctrl_all = [law, *der, *(e for _, e in diag), u_sv, gz, rr]
        nodes = sample_level_nodes(ctrl_all, dynamic)
        pre_syms = [sp.Symbol(f"w_pre{k}", real=True) for k in range(len(nodes))]
        to_pre = dict(zip(nodes, pre_syms))
        law, u_sv, gz, rr = (sp.sympify(e).xreplace(to_pre) for e in (law, u_sv, gz, rr))
        der = [sp.sympify(e).xreplace(to_pre) for e in der]
        diag = [(t_, sp.sympify(e).xreplace(to_pre)) for t_, e in diag]
        traj = [xd, vd, ad] if any(sp.sympify(e).has(xd, vd, ad) for e in ctrl_all) else []
        slots = list(zip(traj + pre_syms, traj + nodes))     # (symbol the kernels load, its value)
        n_pre = len(slots)
        lc = ([(s, f"y[{i}]") for i, s in enumerate(cs_syms)] + loads_p + loads_w
              + [(q, f"w[{NW + k}]") for k, (q, _) in enumerate(slots)])
        funcs.append(_F("ctrl_pre", loads_p + loads_w, [(f"w[{NW + k}]", e) for k, (_, e) in enumerate(slots)],
                        traj_pre, f"per-sample values w[{NW}:{NW + n_pre}] from t, x = w[W_XM], v = w[W_VM], "
                        "F_true = w[W_F] (call before the kernels below at each sample)"))
        funcs.append(_F("ctrl_law", lc, [("out[0]", law)], "", "u = out[0] from measured x = w[W_XM], v = w[W_VM]"))
        funcs.append(_F("ctrl_deriv", lc, [(f"dy[{i}]", e) for i, e in enumerate(der)], "",
                        "controller state derivatives at u = w[W_U]"))
        funcs.append(_F("ctrl_diag", lc, diag, "",
                        "a_i = d(s_i')/d(s_i) where s_i' is linear in s_i (else 0): exact update s_i += Ts phi1(a_i Ts) s_i'"))
        funcs.append(_F("ctrl_law_sv", lc, [("out[0]", u_sv), ("out[1]", gz), ("out[2]", rr)], "",
                        "u with the sliding-mode sgn term set-valued (implicit Euler); out[1] = G zeta, out[2] = r "
                        "(the memory for the next sample, in w[W_SV_GZ], w[W_SV_R])"))

    # ---- friction alone (plots, experiments, identification)
    xm, vm = _w(W_XM), _w(W_VM)
    lf = [(s, f"y[{i}]") for i, s in enumerate(fs_syms)] + loads_p + loads_w
    # outside the loop w[W_U] is the applied (net) force and w[W_D] its external part
    fsub2 = {x: xm, v: vm, u_app: _w(W_U), uvar: _w(W_U) - _w(W_D), dist_d: sp.S.Zero}
    F_eval = F_expr
    if stick:
        pos, neg = levels
        # a zero-velocity band only where the model declares its break-away forces (Karnopp's
        # stiction (2.1)); the "dv" of presliding/LIP models is the band of δ(ẋ) (2.3), (2.14)
        band = next((p.symbols[0] for p in friction.params if p.name == "dv"), None) \
            if friction.stiction is not None else None
        at_rest = sp.Eq(v, 0) if band is None else sp.Abs(v) < band
        F_eval = sp.Piecewise((sp.Min(sp.Max(u_app, neg), pos), at_rest), (F_expr, True))
    fbody = [("out[0]", F_eval.xreplace(fsub2))] + [(f"dy[{i}]", e.xreplace(fsub2)) for i, e in enumerate(dF_expr)]
    funcs.append(_F("fr_eval", lf, fbody, "", "friction force out[0] at x = w[W_XM], v = w[W_VM], u = w[W_U]; dy = ds/dt"))
    # Ḟ = ∂F/∂x ẋ + ∂F/∂ẋ ẍ + Σ ∂F/∂s_i ṡ_i + ∂F/∂u u̇ (the chain rule on the symbolic F; sgn ẋ
    # and |ẋ| differentiate to 0 and sgn ẋ away from ẋ = 0)
    Fe = F_expr.xreplace(fsub2)
    rate = (sp.diff(Fe, xm) * vm + sp.diff(Fe, vm) * _w(W_A) + sp.diff(Fe, _w(W_U)) * _w(W_UDOT)
            + sum(sp.diff(Fe, s) * e.xreplace(fsub2) for s, e in zip(fs_syms, dF_expr)))
    rate = rate.replace(sp.DiracDelta, lambda *a: sp.S.Zero)
    funcs.append(_F("fr_rate", lf, [("out[0]", rate)], "", "dF/dt along x' = w[W_VM], x'' = w[W_A], u' = w[W_UDOT]"))

    # ---- events and jumps: stick/slip (models with stiction) or reversals (phase forms) in
    # out[0..1]; the Filippov sliding-mode events of the continuous loop in out[2..3]
    for pre, with_ctrl in (("cl", True), ("pl", False)):
        if with_ctrl and controller is None:
            continue
        phase = phase_cl if with_ctrl else phase_pl
        sliding = with_ctrl and slide is not None
        prelude = traj_pre if (with_ctrl and (stick or sliding)) else dist_pre
        ev, jp = [], []
        if stick:
            pos, neg = levels
            if with_ctrl:
                F_or = F_phase.xreplace({u_app: _w(W_U) + d_ext, uvar: _w(W_U)}) if oracle else sp.S.Zero
                law_v, _ = ctrl_exprs(x, v, F_or, uvar)
                law_v = _phase_form(law_v, v, dir_)
                law0 = law_v.xreplace({v: 0})
            else:
                law0 = law_v = _w(W_U)
            ev = [("u_", law_v), ("u_net", uvar + d_ext),
                  ("if", _w(W_STUCK) > 0.5),
                  ("out[0]", pos - unet_var), ("out[1]", unet_var - neg),
                  ("else",), ("out[0]", v * dir_), ("out[1]", sp.S.One), ("end",)]
            p0, n0 = pos.xreplace({v: 0}), neg.xreplace({v: 0})
            jp = [("u_", law0), ("u_net", uvar + d_ext), ("y[1]", sp.S.Zero),
                  ("if", _w(W_STUCK) > 0.5),
                  ("w[0]", sp.S.Zero), ("w[1]", sp.Piecewise((1.0, sp.Eq(_w(W_EVENT), 0)), (-1.0, True))),
                  ("else",),
                  ("if", sp.And(unet_var <= p0, unet_var >= n0)),
                  ("w[0]", sp.S.One),
                  ("else",),
                  ("w[1]", sp.Piecewise((1.0, unet_var > p0), (-1.0, True))),
                  ("end",), ("end",)]
        elif phase:
            ev = [("out[0]", v * dir_), ("out[1]", sp.S.One)]
            jp = [("w[1]", -dir_)]
        else:
            ev = [("out[0]", sp.S.One), ("out[1]", sp.S.One)]
        if sliding:
            sat, sarg = slide
            ev += [("if", _w(W_SLIDE) > 0.5), ("out[2]", 1 - zeta_eq), ("out[3]", 1 + zeta_eq),
                   ("else",), ("out[2]", _w(W_SIGMA) * sarg), ("out[3]", sp.S.One), ("end",)]
            # at r = 0 (reaching ends): slide if |ζ_eq| < 1, else cross (σ = −σ); leaving the
            # surface (ζ_eq = ±1): reaching with σ = sgn ζ_eq
            sl = [("if", _w(W_SLIDE) > 0.5),
                  ("w[14]", sp.S.Zero), ("w[15]", sp.Piecewise((1.0, sp.Eq(_w(W_EVENT), 2)), (-1.0, True))),
                  ("else",),
                  ("if", sp.Abs(zeta_eq) < 1),
                  ("w[14]", sp.S.One),
                  ("else",),
                  ("w[15]", -_w(W_SIGMA)),
                  ("end",), ("end",)]
            jp = ([("if", _w(W_EVENT) > 1.5)] + sl + ([("else",)] + jp if jp else []) + [("end",)])
        else:
            ev += [("out[2]", sp.S.One), ("out[3]", sp.S.One)]
        if stick or phase or sliding:
            funcs.append(_F(f"{pre}_events", loads, ev, prelude,
                            "event functions: [stick/slip or reversal] + [Filippov sliding]; an event when "
                            "one falls from >= 0 to < 0"))
            funcs.append(_F(f"{pre}_jump", loads, jp or [("w[6]", _w(W_EVENT))], prelude,
                            "mode switch at event w[W_EVENT]: stick <-> slip, a reversal, or reaching <-> sliding"))
    fnames = {f.name: f for f in funcs}
    doc = f"friction {friction.type!r}" + (f", controller {controller.type!r}" if controller is not None else "")
    mod = build_module(funcs, doc=doc)
    return System(friction, controller, layout, mod, stick, oracle, fnames, np.array(S_cl, dtype=np.int64),
                  np.array(S_pl, dtype=np.int64), phase_cl, phase_pl, slide is not None, n_pre)


#: functions worth computing once per sample rather than in every kernel call
_TRANSCENDENTAL = (sp.exp, sp.log, sp.sin, sp.cos, sp.tan, sp.tanh, sp.sinh, sp.cosh, sp.atan, sp.erf)


def sample_level_nodes(exprs, dynamic) -> list:
    """The outermost transcendental sub-expressions of ``exprs`` (exp, tanh, … and powers with a
    non-integer exponent other than ±½) that read none of the ``dynamic`` symbols, each once, in
    first-seen order: the values a sampled controller can compute once per sample (``ctrl_pre``).

    A square root is one instruction and stays where it is: replacing a sub-expression by a
    symbol can reorder the sums and products around it (sympy's canonical order), which moves
    the result by rounding — worth it for an exp (~20 cycles), not for a sqrt."""
    found, seen = {}, set()

    def visit(e):
        if e in seen or not e.args:
            return
        seen.add(e)
        costly = (isinstance(e, _TRANSCENDENTAL) or
                  (isinstance(e, sp.Pow) and not e.exp.is_Integer and e.exp not in (sp.S.Half, -sp.S.Half)))
        if costly and e.free_symbols and not (e.free_symbols & dynamic):
            found.setdefault(e, None)
            return
        for a in e.args:
            visit(a)

    for ex in exprs:
        visit(sp.sympify(ex))
    return list(found)


def set_valued_law(law, xd, Ts, m_nom, gz_prev, r_prev):
    """The law with its sliding-mode term −G sgn(r) made set-valued (implicit Euler).

    A sgn whose argument involves the desired trajectory is the switching term on the sliding
    variable r; u = u_rest − G sgn r, G = −∂u/∂sgn r (state dependent allowed).  With the rest
    of the loop in one lumped, unknown force A, m_n ṙ = A − G ζ, and its implicit Euler step
    (Acary & Brogliato, Systems & Control Letters 59 (2010) 284–293)

        r_k+1 = r_k + (T_s/m_n)(A_k − G_k ζ_k),   ζ_k ∈ Sgn(r_k+1)

    has the unique solution ζ_k = proj_[−1,1]((m_n r_k + T_s A_k)/(T_s G_k)).  A_k is not known;
    the previous step gives A_k−1 = G_k−1 ζ_k−1 + m_n (r_k − r_k−1)/T_s, and with A_k ≈ A_k−1
    (as Acary, Brogliato & Orlov, IEEE TAC 57(5) 2012, estimate the perturbation)

        ζ_k = proj_[−1,1]((G_k−1 ζ_k−1 + m_n (2 r_k − r_k−1)/T_s) / G_k).

    In the sliding phase r then stays within O(T_s²) (the change of A over one period), with no
    sign chatter; explicit sgn chatters with |r| ~ T_s G/m_n.  The memory (G ζ, r) is kept by
    the loop (w[W_SV_GZ], w[W_SV_R]).  Only the first such sgn argument is made set-valued (the
    built-in designs have one, r); where G ≤ 0 the term stays sgn.  Returns (u, G ζ, r).
    """
    law = sp.sympify(law)
    for s in sorted(law.atoms(sp.sign), key=sp.default_sort_key):
        arg = s.args[0]
        if xd not in arg.free_symbols:
            continue
        z = sp.Dummy("zeta")
        lz = law.xreplace({s: z})
        G = -sp.diff(lz, z)
        if G.has(z):
            continue  # not linear in sgn r
        raw = (gz_prev + m_nom * (2 * arg - r_prev) / Ts) / G
        zeta = sp.Piecewise((sp.Min(sp.Max(raw, -1), 1), G > 0), (s, True))
        return lz.xreplace({z: zeta}), G * zeta, arg
    return law, sp.S.Zero, sp.S.Zero


class _F(Function):
    """A generated kernel with an optional Python prelude (the trajectory evaluation)."""

    def __init__(self, name, loads, body, prelude, doc):
        super().__init__(name, loads, body, doc)
        self.prelude = prelude

    def python(self) -> str:
        src = super().python()
        if not self.prelude:
            return src
        head, rest = src.split("\n", 1)
        if self.doc:
            d, rest = rest.split("\n", 1)
            head = head + "\n" + d
        return head + "\n" + self.prelude + "\n" + rest
