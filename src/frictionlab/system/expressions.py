"""The symbolic pieces the system layer assembles kernels from (no code generation here).

* the phase form of a right-hand side with sgn ẋ / |ẋ| (smooth inside a phase of fixed direction
  of motion) and the break-away forces of a model with stiction;
* the analytic Jacobian entries (the distributions of sgn/|·| replaced by their values off the kink);
* the sliding-mode term −G sgn r of a law (Filippov modes) and its set-valued (implicit Euler) form;
* the per-sample values of a sampled controller (transcendental functions of its inputs alone);
* the constants a design takes as known that equal the plant's parameters.
"""
from __future__ import annotations

import sympy as sp

from ..symbolic.builder import Definition
from ..symbolic.codegen import Function
from ..symbolic.functions import Max, Min
from .slots import W_NAMES


def w_symbol(i):
    """The symbol the kernels read from w[i]."""
    return sp.Symbol(W_NAMES[i], real=True)


def stiction_levels(F, v, dir_sym, d: Definition):
    """(F(0⁺), F(0⁻)) as expressions, or None when F does not jump at ẋ = 0."""
    if d.stiction is not None:
        pos, neg = d.stiction
    else:
        pos = F.subs(dir_sym, 1).subs(v, 0)
        neg = F.subs(dir_sym, -1).subs(v, 0)
    if sp.simplify(pos - neg) == 0:
        return None
    return sp.sympify(pos), sp.sympify(neg)


def phase_form(expr, v, dir_sym):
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


def has_kink(exprs, v) -> bool:
    """True when an expression has sgn ẋ or |ẋ| (a kink or jump at ẋ = 0)."""
    return any(sp.sympify(e).has(sp.sign(v)) or sp.sympify(e).has(sp.Abs(v)) for e in exprs)


def derivative(e, s):
    """∂e/∂s with the distributions of sgn/|·|/max/min replaced by their values off the kink."""
    e = sp.sympify(e)
    if s not in e.free_symbols:      # most entries of a Jacobian: no need to walk the expression
        return sp.S.Zero
    d = sp.diff(e, s)
    d = d.replace(lambda q: isinstance(q, sp.Derivative) and q.expr.func in (sp.sign, sp.Heaviside),
                  lambda q: sp.S.Zero)
    d = d.replace(sp.DiracDelta, lambda *a: sp.S.Zero)
    d = d.replace(sp.Heaviside, lambda a, *r: sp.Piecewise((1, a > 0), (0, True)))
    return d


def jacobian_body(rows, cols, exprs, target="dy"):
    """Assignments J[ii, jj] = ∂exprs[rows[ii]]/∂cols[jj] (row-major, every entry written)."""
    body = []
    ns = len(cols)
    for ii, i in enumerate(rows):
        for jj, c in enumerate(cols):
            body.append((f"{target}[{ii * ns + jj}]", derivative(exprs[i], c)))
    return body


def sliding_term(law, xd):
    """(sgn atom, its argument r, the gain G) of the law's sliding-mode term −G sgn r, or None.

    A sgn whose argument involves the desired trajectory switches on the sliding variable r;
    u must be linear in it with G = −∂u/∂sgn r (state dependent allowed)."""
    for s, arg, z, _, G in _sgn_terms(law, xd):
        return None if G.has(z) else (s, arg, G)
    return None


def _sgn_terms(law, xd):
    """Each sgn atom of ``law`` whose argument involves the desired trajectory ``xd``, in a fixed
    order, as (atom, its argument, a dummy ζ, the law with ζ for the atom, G = −∂law/∂ζ)."""
    law = sp.sympify(law)
    for s in sorted(law.atoms(sp.sign), key=sp.default_sort_key):
        arg = s.args[0]
        if xd not in arg.free_symbols:
            continue
        z = sp.Dummy("zeta")
        lz = law.xreplace({s: z})
        yield s, arg, z, lz, -sp.diff(lz, z)


def shared_constants(friction: Definition, controller: Definition | None) -> tuple:
    """Names X of the controller's constants ``plant_X`` (a plant value the design takes as
    known, :func:`frictionlab.controllers._common.known`) that equal the friction model's scalar
    parameter X in these definitions.

    The closed-loop kernels (``cl_*``) then read the plant's parameter for both, so that what
    the design and the plant compute alike is computed once per call: the LuGre designs' known
    α(ẋ) = σ0 / g(ẋ) and the plant's ż share the Stribeck curve g(ẋ) and its exp (paper/lugre-1:
    two exp calls and two divisions become one each; the right-hand side ≈ 15 % cheaper).  The
    values are equal, so the results are too; the controller's own kernels (sampled loop, C
    export) keep reading its constants.  Part of :func:`frictionlab.system.assemble.get_system`'s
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
    for s, arg, z, lz, G in _sgn_terms(law, xd):
        if G.has(z):
            continue  # not linear in sgn r
        raw = (gz_prev + m_nom * (2 * arg - r_prev) / Ts) / G
        zeta = sp.Piecewise((Min(Max(raw, -1), 1), G > 0), (s, True))
        return lz.xreplace({z: zeta}), G * zeta, arg
    return law, sp.S.Zero, sp.S.Zero


class Kernel(Function):
    """A generated kernel with an optional Python prelude (the trajectory and disturbance evaluation)."""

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
