"""The sweep's value plan (frictionlab.sweep.values): a sample's Setup made from the base's gives
the engine the inputs of the full ``with_overrides`` path bit for bit, and the same rows; keys it
cannot make go the full path."""
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.errors import ConfigError
from frictionlab.scenarios.loader import compile_scenario
from frictionlab.sim.result import _desired_once
from frictionlab.sweep import run_batch, run_one, values
from frictionlab.system.assemble import setup_system
from frictionlab.system.initial import initial_arrays

TIMED = {"wall_time_s", "run_time_s"}      # the runs' own wall times differ between any two runs


def _same_row(a, b):
    assert a["status"] == b["status"] and a["message"] == b["message"]
    assert set(a) == set(b)
    for k in set(a) - TIMED - {"status", "message"}:
        assert a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k]) and math.isnan(b[k])), k


def _arrays(setup):
    return initial_arrays(setup, setup_system(setup))


@pytest.fixture(scope="module")
def lugre1():
    return fl.scenario("paper/lugre-1").with_overrides({"simulation.t_end": 1.0})


def test_the_benchmark_keys_get_a_plan_and_the_engine_the_same_arrays(lugre1):
    first = {"friction.fs": 1.31, "plant.m": 0.83}
    plan = values.make_plan(lugre1, first)
    assert plan is not None and plan.friction_keys == ("fs",) and not plan.rebuild_controller
    for ov in (first, {"friction.fs": 1.05, "plant.m": 1.29}, {"friction.fs": 1.94, "plant.m": 0.71}):
        fast, full = plan.setup_of(ov), compile_scenario(lugre1.with_overrides(ov))
        assert values.run_inputs(fast) == values.run_inputs(full)
        y0, scale, bound, p, w = _arrays(fast)
        # fs sits in the friction's and the controller's known constants, m in p[0]; fs also
        # enters LuGre's derived bristle bound 10 z_max = 10 fs/σ0 (m), re-derived, not copied
        assert p[0] == ov["plant.m"] and p[5] == p[15] == ov["friction.fs"]
        assert bound[2] == pytest.approx(10 * ov["friction.fs"] / 1e5, rel=1e-14)
        assert bound[2] == _arrays(full)[2][2]


def test_rows_of_the_plan_equal_the_full_path_bit_for_bit(lugre1, monkeypatch):
    samples = [{"friction.fs": 1.31, "plant.m": 0.83}, {"friction.fs": 1.62, "plant.m": 1.17},
               {"friction.fs": 1.08, "plant.m": 0.95}]
    planned = [run_one(lugre1, ov) for ov in samples]
    monkeypatch.setattr("frictionlab.sweep.batch.plan_for", lambda base, ov: None)
    for ov, row in zip(samples, planned):
        full = run_one(lugre1, ov)
        _same_row(row, full)
        assert row["status"] == "ok" and row["steps"] > 100


def test_a_batch_uses_the_plan_and_gives_the_full_paths_rows(lugre1, monkeypatch):
    keys = ("friction.fs", "plant.m", "controller.c1")
    batch = [(0, (1.2, 0.9, 45.0)), (1, (1.7, 1.1, 55.0)), (2, (1.4, 1.0, 50.0))]
    assert values.plan_for(lugre1, dict(zip(keys, batch[0][1]))).rebuild_controller
    fast = run_batch(lugre1, keys, batch)
    monkeypatch.setattr("frictionlab.sweep.batch.plan_for", lambda base, ov: None)
    full = run_batch(lugre1, keys, batch)
    for a, b in zip(fast, full):
        _same_row(a, b)


@pytest.mark.parametrize("overrides", [
    {"friction.model": "dahl"},                    # another model: another structure
    {"controller.type": "pd"},                     # another controller kind
    {"controller.variant": "printed"},             # an option of the design (its equations)
    {"simulation.rtol": 1e-5},                     # not a parameter value
    {"trajectory.amplitude": 0.4},
    {"initial.x": 0.2},
    {"friction.fs": 1.3, "simulation.t_end": 0.5},  # one key the plan cannot make is enough
])
def test_keys_that_are_not_parameter_values_go_the_full_path(lugre1, overrides):
    assert values.make_plan(lugre1, overrides) is None
    plan_row, full_row = run_one(lugre1, overrides), run_one(lugre1, overrides, full=True)
    _same_row(plan_row, full_row)


def test_a_state_count_goes_the_full_path():
    """controller.grid sets the RBF network's centres, hence its weight states (10 × 10 + m̂)."""
    base = fl.scenario("paper/nn-lip").with_overrides({"simulation.t_end": 0.2})
    assert len(compile_scenario(base).controller.states) == 101
    assert values.make_plan(base, {"controller.grid": [4, 4]}) is None
    assert values.make_plan(base, {"controller.gamma": 50.0}) is not None      # a value: a plan
    assert len(values.plan_for(base, {"controller.gamma": 50.0}).setup_of({"controller.gamma": 70.0}).controller.states) == 101


def test_a_dependency_the_plan_would_miss_is_caught_by_its_probes(lugre1, monkeypatch):
    """If the plan kept a quantity the key enters (here: the chain's m_nominal, which defaults to
    m), its probes differ from the full path and there is no plan."""
    assert values.make_plan(lugre1, {"plant.m": 1.2}) is not None
    monkeypatch.setattr(values, "chain_settings", lambda d, sim, m: compile_scenario(lugre1).chain)
    assert values.make_plan(lugre1, {"plant.m": 1.2}) is None


def test_a_known_plant_mass_is_placed_or_the_controller_redefined():
    base = fl.scenario("paper/lugre-2").with_overrides({"simulation.t_end": 0.5})
    plan = values.make_plan(base, {"plant.m": 1.2})
    assert plan is not None
    for ov in ({"plant.m": 1.2}, {"plant.m": 0.77}):
        assert values.run_inputs(plan.setup_of(ov)) == values.run_inputs(compile_scenario(base.with_overrides(ov)))


def test_a_sample_the_plan_cannot_make_is_the_full_paths_error_row(lugre1):
    plan = values.make_plan(lugre1, {"friction.fs": 1.3})
    with pytest.raises(ConfigError, match="fs must be >= fc"):
        plan.setup_of({"friction.fs": 0.5})
    with pytest.raises(ConfigError, match="plant.m"):
        values.make_plan(lugre1, {"plant.m": 1.1}).setup_of({"plant.m": -1.0})
    row = run_one(lugre1, {"friction.fs": 1.3})
    assert row["status"] == "ok"
    bad = run_one(lugre1, {"friction.fs": 0.5})
    assert bad == run_one(lugre1, {"friction.fs": 0.5}, full=True)
    assert bad["status"] == "error" and "fs must be >= fc" in bad["message"]


def test_the_plan_is_kept_per_base_object_and_keys(lugre1):
    ov = {"friction.fs": 1.4}
    a = values.plan_for(lugre1, ov)
    assert values.plan_for(lugre1, {"friction.fs": 1.1}) is a
    other = lugre1.with_overrides({})
    assert values.plan_for(other, ov) is not a and values.plan_for(other, ov).base is other


def test_the_desired_trajectory_is_evaluated_once_per_grid():
    from frictionlab.trajectories import desired_grid

    t = np.linspace(0.0, 2.0, 2001)
    tp = np.array([0.0, 0.5, 1.0, 0.0])
    kind = 0
    D1 = _desired_once(kind, tp, t)
    assert np.array_equal(D1, desired_grid(kind, tp, t))
    assert _desired_once(kind, tp, t.copy()) is D1          # equal grid: the same array
    assert not D1.flags.writeable
    D2 = _desired_once(kind, np.array([0.0, 0.4, 1.0, 0.0]), t)
    assert D2 is not D1 and np.array_equal(D2, desired_grid(kind, np.array([0.0, 0.4, 1.0, 0.0]), t))


def test_the_probes_move_every_key_off_the_base_and_zero():
    pts = values._probes(("controller.ki", "plant.m"), (0.0, 1.0))
    ki = {p["controller.ki"] for p in pts if "controller.ki" in p}
    m = {p["plant.m"] for p in pts if "plant.m" in p}
    assert len(ki) >= 3 and len(ki - {0.0}) >= 2 and len(m - {1.0}) >= 2


def test_a_value_both_paths_refuse_is_a_consistent_probe(lugre1):
    # fs = 1.05: its probe at 0.945 breaks fs >= fc (fc = 1) on both paths: the plan stands
    plan = values.make_plan(lugre1, {"friction.fs": 1.05})
    assert plan is not None
    assert values._outcome(lambda: plan.setup_of({"friction.fs": 0.945})) == ("refused",)


def test_a_probe_the_full_path_refuses_but_the_plan_accepts_means_no_plan(lugre1, monkeypatch):
    class Lenient:                        # a plan whose reader of plant.m would let a negative mass through
        @staticmethod
        def read(section):
            section.used.add("m")
            return section.data["m"]
    chain = compile_scenario(lugre1).chain
    monkeypatch.setattr(values, "_MASS", Lenient)
    monkeypatch.setattr(values, "chain_settings", lambda d, sim, m: {**chain, "m_nominal": m})
    assert values.make_plan(lugre1, {"plant.m": 1.2}) is not None         # every probe valid: a plan
    monkeypatch.setattr(values, "_probes", lambda keys, vals: [{"plant.m": 1.2}, {"plant.m": -1.0}])
    assert values.make_plan(lugre1, {"plant.m": 1.2}) is None
