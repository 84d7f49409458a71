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
from frictionlab.sim.simulate import evaluate_controller, setup_system
from frictionlab.sim.system import NW, sample_level_nodes

x, v, s, q = sp.symbols("x v s q", real=True)


def test_outermost_transcendental_nodes_of_the_sample_inputs_only():
    e1 = q * sp.exp(-(x - 1) ** 2) + s * sp.tanh(sp.exp(v))
    e2 = sp.exp(s * x) + sp.sqrt(sp.Abs(v)) + v ** sp.Rational(3, 2) + sp.exp(-(x - 1) ** 2)
    nodes = sample_level_nodes([e1, e2], dynamic={s, q})
    # exp(-(x-1)^2) once (shared by both), tanh(exp(v)) whole (not its inner exp), v^(3/2);
    # exp(s x) reads a state: stays; sqrt is one instruction: stays (keeps sums in order)
    assert nodes == [sp.exp(-(x - 1) ** 2), sp.tanh(sp.exp(v)), v ** sp.Rational(3, 2)]


def _kernel_exps(sysm, name):
    return sysm.names[name].python().count("math.exp(")


def test_nn_lip_basis_is_evaluated_once_per_sample():
    st = compile_scenario(fl.scenario("paper/nn-lip", **{"simulation.loop": "sampled"}))
    sysm = setup_system(st)
    n_centres = len(st.controller.values_by_name()["centres_x"])
    assert n_centres == 100
    # the trajectory (3 slots) and one Gaussian per centre
    assert sysm.n_pre == 3 + n_centres and sysm.nw == NW + 3 + n_centres
    assert _kernel_exps(sysm, "ctrl_pre") == n_centres
    for k in ("ctrl_law", "ctrl_deriv", "ctrl_diag", "ctrl_law_sv"):
        assert _kernel_exps(sysm, k) == 0, k
        assert "_desired(" not in sysm.names[k].python(), k
    # the generated C: 100 exp calls in all (there were 200: the law's and the derivatives'),
    # fl_pre first in fl_step
    src = generate_c(st).source
    assert src.count("exp(") == n_centres
    step = src[src.index("double fl_step("):]
    assert step.index("fl_pre(") < step.index("fl_law(")
    assert "double pre[103];" in generate_c(st).header


def test_lugre2_implicit_columns_do_not_recompute_the_stribeck_network():
    st = compile_scenario(fl.scenario("paper/lugre-2", **{"simulation.loop": "sampled"}))
    sysm = setup_system(st)
    assert _kernel_exps(sysm, "ctrl_pre") > 0
    assert _kernel_exps(sysm, "ctrl_deriv") == 0


def test_sqrt_only_design_keeps_its_kernels():
    st = compile_scenario(fl.scenario("paper/lip-4", **{"simulation.loop": "sampled"}))
    sysm = setup_system(st)
    assert sysm.n_pre == 3          # the trajectory only
    assert "math.sqrt(" in sysm.names["ctrl_law"].python()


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
