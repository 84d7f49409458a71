"""The closed-loop kernels read the plant's parameter where a design reads its known copy of it
(``frictionlab.system.expressions.shared_constants``): the same numbers with one Stribeck exp instead of
two, and never across a mismatch between the design's constant and the plant's value."""
from pathlib import Path

import numpy as np
import pytest

from frictionlab.scenarios.loader import compile_scenario, scenario
from frictionlab.sim.reference import _f, _outputs
from frictionlab.system.assemble import get_system
from frictionlab.system.slots import W_DIR, W_VM, W_XM
from frictionlab.system.assemble import build_system
from frictionlab.system.expressions import shared_constants


def _kernel_source(sysm, name):
    src = Path(sysm.generated().__file__).read_text()
    i = src.index(f"def {name}(")
    return src[i:src.index("\ndef ", i + 1)]


def _states(n, nf, rng):
    """Random states of a LuGre loop moving forward (ẋ > 0): x, ẋ, z, then the controller's."""
    y = np.empty(n)
    y[0], y[1] = rng.uniform(-0.5, 0.5), 10.0 ** rng.uniform(-4.0, 0.5)   # through the Stribeck range
    y[2:2 + nf] = rng.uniform(-1.5e-5, 1.5e-5, nf)
    y[2 + nf:] = rng.uniform(0.5, 2.0, n - 2 - nf) * np.where(rng.random(n - 2 - nf) < 0.5, 1e-5, 1.0)
    return y


def _law_alone(sysm, ct, p, t, y, nf):
    """u of the controller's own kernel (ctrl_law reads the design's constants)."""
    c = y[2 + nf:].copy()
    w = np.zeros(sysm.nw)
    w[W_XM], w[W_VM] = y[0], y[1]
    _outputs(sysm.address("ctrl_pre"), t, c, p, w)
    return float(_outputs(sysm.address("ctrl_law"), t, c, p, w)[0])


def _compare(friction, setup, rng, n_points=25):
    """(max relative difference of ẏ and u between the shared and the unshared closed loop,
    max relative difference of the closed loop's u against the controller's own kernel)."""
    ct = setup.controller
    shared = get_system(friction, ct)
    plain = build_system(friction, ct)
    nf = len(friction.states)
    p = shared.params(friction, ct, setup.m, setup.traj_kind, setup.traj_params, *setup.dist)
    assert np.array_equal(p, plain.params(friction, ct, setup.m, setup.traj_kind, setup.traj_params, *setup.dist))
    w = np.zeros(shared.nw)
    w[W_DIR] = 1.0
    d_loop = d_law = 0.0
    for _ in range(n_points):
        t = rng.uniform(0.0, 10.0)
        y = _states(len(setup.y0_plant) + len(ct.x0), nf, rng)
        dy_s, dy_p = _f(shared.address("cl_rhs"), t, y, p, w), _f(plain.address("cl_rhs"), t, y, p, w)
        u_s = float(_outputs(shared.address("cl_rhs"), t, y, p, w)[0])
        u_p = float(_outputs(plain.address("cl_rhs"), t, y, p, w)[0])
        scale = np.maximum(np.abs(dy_p), 1e-300)
        d_loop = max(d_loop, float(np.max(np.abs(dy_s - dy_p) / scale)), abs(u_s - u_p) / abs(u_p))
        u_alone = _law_alone(shared, ct, p, t, y, nf)
        d_law = max(d_law, abs(u_s - u_alone) / abs(u_alone))
    return shared, plain, d_loop, d_law


def test_lugre_case1_shares_the_stribeck_curve_and_computes_the_same_loop():
    setup = compile_scenario(scenario("paper/lugre-1"))
    assert shared_constants(setup.friction, setup.controller) == ("sigma0", "fc", "fs", "vs")
    shared, plain, d_loop, d_law = _compare(setup.friction, setup, np.random.default_rng(0))
    # one exp (the Stribeck curve g(ẋ) of (2.28)) where the unshared loop computes it twice:
    # once for the plant's ż, once for the design's known α(ẋ) = σ0/g(ẋ)
    assert _kernel_source(plain, "cl_rhs").count("math.exp(") == 2
    assert _kernel_source(shared, "cl_rhs").count("math.exp(") == 1
    assert d_loop < 1e-11, d_loop     # equal values: the same loop up to rounding
    assert d_law < 1e-11, d_law       # u as the controller alone computes it


def test_a_design_constant_that_differs_from_the_plant_is_not_shared():
    """Plant fs = 2.0 N, the design built for fs = 1.5 N: fs stays the design's own."""
    design = compile_scenario(scenario("paper/lugre-1"))
    plant = compile_scenario(scenario("paper/lugre-1", **{"friction.fs": 2.0})).friction
    assert shared_constants(plant, design.controller) == ("sigma0", "fc", "vs")
    shared, plain, d_loop, d_law = _compare(plant, design, np.random.default_rng(1))
    src = _kernel_source(shared, "cl_rhs")
    # the design's g(ẋ) reads its own fs; exp(−ẋ²/vs²) has the same argument in both and is shared
    assert "ct_plant_fs" in src and "ct_plant_vs" not in src and "ct_plant_sigma0" not in src
    assert src.count("math.exp(") == 1
    assert d_loop < 1e-11, d_loop
    assert d_law < 1e-11, d_law       # the closed loop's u uses the design's fs = 1.5 N
    assert get_system(plant, design.controller) is not get_system(design.friction, design.controller)
    # what sharing fs anyway would do: the closed loop's u no longer the design's
    wrong = build_system(plant, design.controller, share=("sigma0", "fc", "fs", "vs"))
    ct = design.controller
    p = wrong.params(plant, ct, design.m, design.traj_kind, design.traj_params, *design.dist)
    w = np.zeros(wrong.nw)
    w[W_DIR] = 1.0
    y = np.array([0.1, 1e-3, 1e-5, 1e-5, 2e-5, 1e5, 300.0, 0.4, 1.0])   # ẋ = vs: g(ẋ) depends on fs
    u_wrong = float(_outputs(wrong.address("cl_rhs"), 0.3, y, p, w)[0])
    u_design = _law_alone(wrong, ct, p, 0.3, y, len(plant.states))
    assert abs(u_wrong - u_design) > 1e-3 * abs(u_design), (u_wrong, u_design)


@pytest.mark.parametrize("name, names", [("paper/lugre-2", ("sigma0", "sigma1", "sigma2")),
                                         ("paper/lugre-3", ()), ("paper/lip-1", ())])
def test_which_constants_are_shared(name, names):
    setup = compile_scenario(scenario(name))
    assert shared_constants(setup.friction, setup.controller) == names
