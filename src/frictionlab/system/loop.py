"""The closed loop as symbols: plant m ẍ + F = u (3.1), the friction model and the controller,
put together once per structure for the kernel builders (:mod:`.closed_loop`, :mod:`.controller`,
:mod:`.friction`).

Layouts (computed here, by name; nothing else knows a position):

* y (full) = [x, ẋ, friction states…, controller states…]; the plant part is the first
  2 + n_friction entries;
* p = [m, friction parameters…, controller parameters…, trajectory kind, n, trajectory…,
  disturbance kind, n, disturbance…];
* w = the slots of :mod:`.slots`, then the controller's per-sample values.

Stick/slip (the method): for a model with stiction, slip phases are integrated with sgn ẋ
replaced by the fixed direction of motion (and |ẋ| by dir·ẋ), so the right-hand side is smooth
inside a phase; the event ``ẋ·dir = 0`` ends a slip phase, ``F(0⁻) ≤ u_net ≤ F(0⁺)`` keeps the
mass stuck (ẋ ≡ 0, x frozen, F = u_net — the force of constraint), and leaving that interval
starts a slip phase in the direction of the net force.
"""
from __future__ import annotations

import sympy as sp

from ..errors import ConfigError
from ..symbolic.builder import Definition
from .expressions import has_kink, phase_form, stiction_levels, w_symbol
from .layout import Layout
from .slots import W_D, W_DIR, W_NAMES

#: up to this many states the Jacobian block covers every state (exact-Jacobian behaviour);
#: above it only the plant and the controller's declared stiff states
FULL_JACOBIAN_MAX_STATES = 16


def make_layout(friction: Definition, controller: Definition | None) -> Layout:
    """The layout of y and p for these definitions; clashing state names are a ConfigError."""
    nf = len(friction.states)
    nc = len(controller.states) if controller is not None else 0
    nfp = friction.param_values.size
    ncp = controller.param_values.size if controller is not None else 0
    p_traj = 1 + nfp + ncp
    names = ("x", "v", *friction.state_names, *(controller.state_names if controller is not None else ()))
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ConfigError(f"state names clash between plant, friction model and controller: {dup}")
    return Layout(names, nf, nc, slice(1, 1 + nfp), slice(1 + nfp, 1 + nfp + ncp), p_traj, p_traj)


class Loop:
    """The symbols and expressions of one closed loop, shared by the kernel builders.

    Parameters
    ----------
    friction, controller : Definition
        The plant friction model's and the controller's (None: the friction model alone).
    phase : bool
        Integrate sgn ẋ and |ẋ| in their phase form with located reversals.
    share : tuple of str
        Names from :func:`~frictionlab.system.expressions.shared_constants`: the closed-loop
        kernels read the friction parameter X wherever the controller reads ``plant_X``.
    """

    def __init__(self, friction: Definition, controller: Definition | None, phase: bool, share: tuple):
        self.friction, self.controller = friction, controller
        self.layout = make_layout(friction, controller)
        self.nf = self.layout.n_friction
        self.x, self.v = sp.Symbol("y_x", real=True), sp.Symbol("y_v", real=True)
        self.m = sp.Symbol("p_m", real=True)
        self.t = sp.Symbol("t", real=True)
        self.xd, self.vd, self.ad = (sp.Symbol(n, real=True) for n in ("tr_xd", "tr_vd", "tr_ad"))
        self.dist_d = sp.Symbol("dist_d", real=True)
        self.dir = w_symbol(W_DIR)
        self.fs_syms = friction.state_symbols
        self.cs_syms = controller.state_symbols if controller is not None else []
        self._loads(friction, controller)
        self._friction_exprs(friction)
        self._controller(controller, share)
        self._phases(phase, friction, controller)
        self._prelude()

    # ---- argument loads -------------------------------------------------------------------
    def _loads(self, friction, controller):
        nfp = friction.param_values.size
        loads_p = [(self.m, "p[0]")]
        for i, s in enumerate(friction.param_symbols):
            loads_p.append((s, f"p[{1 + i}]"))
        if controller is not None:
            for i, s in enumerate(controller.param_symbols):
                loads_p.append((s, f"p[{1 + nfp + i}]"))
        self.loads_p = loads_p
        self.loads_w = [(w_symbol(i), f"w[{i}]") for i in W_NAMES]
        nf = self.nf
        self.loads_y = ([(self.x, "y[0]"), (self.v, "y[1]")] + [(s, f"y[{2 + i}]") for i, s in enumerate(self.fs_syms)]
                        + [(s, f"y[{2 + nf + i}]") for i, s in enumerate(self.cs_syms)])
        self.loads = self.loads_y + self.loads_p + self.loads_w
        self.all_y = [self.x, self.v, *self.fs_syms, *self.cs_syms]

    # ---- friction, as a function of plant (x, ẋ), its states and the applied force: the net
    # force u_net = u_ + d (the inputs u), and its parts the actuator force u_ (u_act) and the
    # external force d = w[W_D] + dist_d(t) of [disturbance] (f_ext), for load-dependent friction
    def _friction_exprs(self, friction):
        fi = friction.inputs
        self.u_app = sp.Symbol("u_net", real=True)
        self.uvar = sp.Symbol("u_", real=True)
        self.d_ext = w_symbol(W_D) + self.dist_d
        self.fsub = {fi.x: self.x, fi.v: self.v, fi.t: self.t, fi.u: self.u_app, fi.u_act: self.uvar,
                     fi.f_ext: self.d_ext}
        self.F_expr = sp.sympify(friction.output).xreplace(self.fsub)
        self.dF_expr = [sp.sympify(e).xreplace(self.fsub) for e in friction.derivs]

    # ---- controller ---------------------------------------------------------------------
    def _controller(self, controller, share):
        self.oracle = False
        if controller is not None:
            ci = controller.inputs
            if ci.u in sp.sympify(controller.output).free_symbols:
                raise ConfigError(f"controller {controller.type!r}: the law may not read its own output b.u")
            self.oracle = controller.uses("F_true") or controller.uses("m_true")
        # the controller's known plant constants → the plant's parameters, in the closed loop only
        self.shared = {}
        if controller is not None and share:
            fr_sym = {q.name: q.symbols[0] for q in self.friction.params if len(q.symbols) == 1}
            self.shared = {q.symbols[0]: fr_sym[q.name[len("plant_"):]] for q in controller.params
                           if q.name.startswith("plant_") and q.name[len("plant_"):] in share}

    def ctrl_exprs(self, xs, vs, F_true, u_sym, closed=True):
        """(law, state derivatives) of the controller at measured ``xs``, ``vs``, oracle
        ``F_true``, its own output ``u_sym``; ``closed``: with the shared plant constants."""
        ci = self.controller.inputs
        sub = {ci.t: self.t, ci.x: xs, ci.v: vs, ci.xd: self.xd, ci.vd: self.vd, ci.ad: self.ad, ci.F_true: F_true,
               ci.m_true: self.m, ci.u: u_sym, **(self.shared if closed else {})}
        law = sp.sympify(self.controller.output).xreplace(sub)
        der = [sp.sympify(e).xreplace(sub) for e in self.controller.derivs]
        return law, der

    # ---- phases of constant direction of motion: a right-hand side with sgn ẋ or |ẋ| is
    # integrated in its phase form (smooth), and the event ẋ·dir = 0 ends a phase: a reversal,
    # or — for a model with stiction — the end of a slip phase
    def _phases(self, phase, friction, controller):
        x, v, dir_ = self.x, self.v, self.dir
        self.law_cl, self.der_cl = (self.ctrl_exprs(x, v, sp.S.Zero, self.uvar) if controller is not None
                                    else (sp.S.Zero, []))
        self.phase_pl = phase and has_kink([self.F_expr, *self.dF_expr], v)
        self.phase_cl = phase and (self.phase_pl or (controller is not None and has_kink([self.law_cl, *self.der_cl], v)))
        self.F_phase = phase_form(self.F_expr, v, dir_)
        self.dF_phase = [phase_form(e, v, dir_) for e in self.dF_expr]
        levels = stiction_levels(self.F_phase, v, dir_, friction)
        if levels is not None and friction.stiction is not None:
            levels = tuple(sp.sympify(e).xreplace(self.fsub) for e in levels)
        self.levels = levels
        self.stick = levels is not None
        n_all, n_pl = len(self.all_y), 2 + self.nf
        # the Jacobian block the steppers solve implicitly: every state of a small system, else the
        # plant and the states a definition declares stiff
        self.S_cl = list(range(n_all)) if n_all <= FULL_JACOBIAN_MAX_STATES else \
            list(range(n_pl)) + [n_pl + i for i in (controller.stiff if controller is not None else ())]
        self.S_pl = list(range(n_pl))

    # ---- the trajectory and disturbance blocks at the end of p: [kind, n, data…] each
    def _prelude(self):
        p_traj = self.layout.p_traj
        blocks = (f"    _o = {p_traj + 2} + int(p[{p_traj + 1}])\n"
                  f"    _pa = _carray(p, (_o + 2 + int(p[_o + 1]),))\n"
                  f"    dist_d = _disturbance(int(_pa[_o]), _pa[_o + 2:], t)")
        self.traj_pre = blocks + f"\n    tr_xd, tr_vd, tr_ad = _desired(int(_pa[{p_traj}]), _pa[{p_traj + 2}:_o], t)"
        self.dist_pre = blocks
