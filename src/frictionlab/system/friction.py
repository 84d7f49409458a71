"""Kernels of the friction model alone (plots, experiments, identification): ``fr_eval`` (the
force F in out[0] and ṡ of the friction states at x = w[W_XM], ẋ = w[W_VM], applied force
u = w[W_U]) and ``fr_rate`` (Ḟ along a motion with ẍ = w[W_A], u̇ = w[W_UDOT])."""
from __future__ import annotations

import sympy as sp

from ..symbolic.functions import Max, Min
from .expressions import Kernel, w_symbol
from .loop import Loop
from .slots import W_A, W_D, W_U, W_UDOT, W_VM, W_XM


def friction_kernels(lp: Loop) -> list:
    """``fr_eval`` and ``fr_rate``."""
    friction, v = lp.friction, lp.v
    xm, vm = w_symbol(W_XM), w_symbol(W_VM)
    lf = [(s, f"y[{i}]") for i, s in enumerate(lp.fs_syms)] + lp.loads_p + lp.loads_w
    # outside the loop w[W_U] is the applied (net) force and w[W_D] its external part
    fsub2 = {lp.x: xm, v: vm, lp.u_app: w_symbol(W_U), lp.uvar: w_symbol(W_U) - w_symbol(W_D), lp.dist_d: sp.S.Zero}
    F_eval = lp.F_expr
    if lp.stick:
        pos, neg = lp.levels
        # a zero-velocity band only where the model declares its break-away forces (Karnopp's
        # stiction (2.1)); the "dv" of presliding/LIP models is the band of δ(ẋ) (2.3), (2.14)
        band = next((p.symbols[0] for p in friction.params if p.name == "dv"), None) \
            if friction.stiction is not None else None
        at_rest = sp.Eq(v, 0) if band is None else sp.Abs(v) < band
        F_eval = sp.Piecewise((Min(Max(lp.u_app, neg), pos), at_rest), (lp.F_expr, True))
    fbody = ([("out[0]", F_eval.xreplace(fsub2))]
             + [(f"dy[{i}]", e.xreplace(fsub2)) for i, e in enumerate(lp.dF_expr)])
    funcs = [Kernel("fr_eval", lf, fbody, "",
                    "friction force out[0] at x = w[W_XM], v = w[W_VM], u = w[W_U]; dy = ds/dt")]
    # Ḟ = ∂F/∂x ẋ + ∂F/∂ẋ ẍ + Σ ∂F/∂s_i ṡ_i + ∂F/∂u u̇ (the chain rule on the symbolic F; sgn ẋ
    # and |ẋ| differentiate to 0 and sgn ẋ away from ẋ = 0)
    Fe = lp.F_expr.xreplace(fsub2)
    rate = (sp.diff(Fe, xm) * vm + sp.diff(Fe, vm) * w_symbol(W_A) + sp.diff(Fe, w_symbol(W_U)) * w_symbol(W_UDOT)
            + sum(sp.diff(Fe, s) * e.xreplace(fsub2) for s, e in zip(lp.fs_syms, lp.dF_expr)))
    rate = rate.replace(sp.DiracDelta, lambda *a: sp.S.Zero)
    funcs.append(Kernel("fr_rate", lf, [("out[0]", rate)], "", "dF/dt along x' = w[W_VM], x'' = w[W_A], u' = w[W_UDOT]"))
    return funcs
