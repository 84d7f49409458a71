"""Per-sample values of a sampled controller (``ctrl_pre``, issue 11 target 4).

The transcendental functions of the sample's inputs alone (an RBF basis of x_meas and v_est,
a Stribeck curve of v_est) and the desired trajectory are computed once per sample into
w[NW + k]; the law, the derivatives (called 1 + n_stiff times by the implicit update) and the
exact update's rates read them from there.  The values are the same bit for bit (the pinned
servo scenarios check that; the C export's replay tests check the C against the simulation).
"""
from __future__ import annotations

import numpy as np
import sympy as sp

import frictionlab as fl
from frictionlab.export import generate_c
from frictionlab.scenarios.loader import compile_scenario
from frictionlab.sim.simulate import evaluate_controller
from frictionlab.system.assemble import kernel_functions, setup_system
from frictionlab.system.slots import NW
from frictionlab.system.expressions import sample_level_nodes

x, v, s, q = sp.symbols("x v s q", real=True)


def test_outermost_transcendental_nodes_of_the_sample_inputs_only():
    e1 = q * sp.exp(-(x - 1) ** 2) + s * sp.tanh(sp.exp(v))
    e2 = sp.exp(s * x) + sp.sqrt(sp.Abs(v)) + v ** sp.Rational(3, 2) + sp.exp(-(x - 1) ** 2)
    nodes = sample_level_nodes([e1, e2], dynamic={s, q})
    # exp(-(x-1)^2) once (shared by both), tanh(exp(v)) whole (not its inner exp), v^(3/2);
    # exp(s x) reads a state: stays; sqrt is one instruction: stays (keeps sums in order)
    assert nodes == [sp.exp(-(x - 1) ** 2), sp.tanh(sp.exp(v)), v ** sp.Rational(3, 2)]


def _kernel_exps(sysm, name):
    return kernel_functions(sysm)[name].python().count("math.exp(")


def test_nn_lip_basis_is_evaluated_once_per_sample():
    st = compile_scenario(fl.scenario("paper/nn-lip", **{"simulation.loop": "sampled"}))
    sysm = setup_system(st)
    vals = st.controller.values_by_name()
    n_centres = len(vals["centres_x"])
    assert n_centres == 100
    # the grid's 10 x 10 centres: one Gaussian per axis value (2.18 as the product of its axis
    # factors, models.rbf.basis_exprs), 10 + 10 instead of 100, each once per sample
    n_axis = len(set(vals["centres_x"])) + len(set(vals["centres_v"]))
    assert n_axis == 20
    assert sysm.n_pre == 3 + n_axis and sysm.nw == NW + 3 + n_axis
    assert _kernel_exps(sysm, "ctrl_pre") == n_axis
    for k in ("ctrl_law", "ctrl_deriv", "ctrl_diag", "ctrl_law_sv"):
        assert _kernel_exps(sysm, k) == 0, k
        assert "_desired(" not in kernel_functions(sysm)[k].python(), k
    # the generated C: 20 exp calls in all (there were 200 before issue 11: the law's and the
    # derivatives', then 100), fl_pre first in fl_step
    src = generate_c(st).source
    assert src.count("exp(") == n_axis
    step = src[src.index("double fl_step("):]
    assert step.index("fl_pre(") < step.index("fl_law(")
    assert "double pre[23];" in generate_c(st).header


def test_rbf_basis_product_form_equals_2_18():
    """The product of the axis Gaussians is (2.18) to rounding, node by node, on any centres."""
    import numpy as np
    import sympy as sp

    from frictionlab.models.rbf import basis_exprs, grid_centers

    x, v, s2 = sp.symbols("x v s2", real=True)
    c1, c2 = grid_centers([-0.6, 0.0, 0.6], [-3.5, 0.0, 3.5])
    c1 = np.append(c1, 0.25)        # and a centre off the grid
    c2 = np.append(c2, -1.0)
    m1, m2 = sp.symbols(f"m1_0:{c1.size}"), sp.symbols(f"m2_0:{c2.size}")
    prod = basis_exprs(x, v, m1, m2, s2, values=(c1, c2))
    ref = basis_exprs(x, v, c1, c2, s2)
    # 3 + 1 distinct axis values each: 8 exponentials for 10 nodes
    assert len(set().union(*(e.atoms(sp.exp) for e in prod))) == 8
    sub = {**dict(zip(m1, c1)), **dict(zip(m2, c2))}
    f = sp.lambdify((x, v, s2), [e.xreplace(sub) for e in prod])
    g = sp.lambdify((x, v, s2), ref)
    for xx, vv, ss in ((0.1, 0.3, 10.0), (-0.55, 2.9, 1.0), (0.6, -3.5, 0.5)):
        a, b = np.array(f(xx, vv, ss)), np.array(g(xx, vv, ss))
        # exp's relative error follows its argument's rounding: |ln s| ulp, plus a few
        bound = 4 * np.finfo(float).eps * (2.0 + np.abs(np.log(b)))
        assert np.all(b > 0) and np.all(np.abs(a - b) / b < bound)


def test_lugre2_implicit_columns_do_not_recompute_the_stribeck_network():
    st = compile_scenario(fl.scenario("paper/lugre-2", **{"simulation.loop": "sampled"}))
    sysm = setup_system(st)
    assert _kernel_exps(sysm, "ctrl_pre") > 0
    assert _kernel_exps(sysm, "ctrl_deriv") == 0


def test_sqrt_only_design_keeps_its_kernels():
    st = compile_scenario(fl.scenario("paper/lip-4", **{"simulation.loop": "sampled"}))
    sysm = setup_system(st)
    assert sysm.n_pre == 3          # the trajectory only
    assert "math.sqrt(" in kernel_functions(sysm)["ctrl_law"].python()


def test_law_through_ctrl_pre_equals_the_definition_evaluated_by_sympy():
    """u and the derivatives of NN-LIP from the compiled kernels (ctrl_pre, then ctrl_law and
    ctrl_deriv) against the controller's sympy definition evaluated directly."""
    st = compile_scenario(fl.scenario("paper/nn-lip", **{"trajectory.kind": "ramp", "trajectory.offset": 0.1,
                                                        "trajectory.rate": 1.0, "trajectory.accel": -2.0}))
    ct = st.controller
    rng = np.random.default_rng(3)
    states = rng.normal(size=len(ct.state_names))
    X, V = 0.12, 0.8
    u, dc = evaluate_controller(st, X, V, states)
    ci = ct.inputs
    sub = {ci.t: 0.0, ci.x: X, ci.v: V, ci.xd: 0.1, ci.vd: 1.0, ci.ad: -2.0, ci.F_true: 0.0, ci.m_true: st.m, ci.u: 0.0}
    sub.update(dict(zip(ct.state_symbols, states)))
    for p in ct.params:
        sub.update(dict(zip(p.symbols, p.value)))
    u_ref = float(sp.sympify(ct.output).xreplace(sub).evalf())
    assert abs(u - u_ref) <= 1e-12 * max(1.0, abs(u_ref))
    for name, e in zip(ct.state_names, ct.derivs):
        want = float(sp.sympify(e).xreplace(sub).evalf())
        assert abs(dc[name] - want) <= 1e-12 * max(1.0, abs(want)), name
