"""Family 4, the runaways the up-front estimate cannot foresee (issue 30): a run that stalls while it
steps is stopped by the projection of its steps to the horizon, with the time, the step, the state and
the projection in one line (docs/engine.md, "Stopping a run that stalls")."""
import time

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.scenarios.loader import compile_scenario
from frictionlab.sim import budget
from frictionlab.sim.run import run_kernel
from frictionlab.sim.steppers import driver, stats
from frictionlab.system.assemble import setup_system

GAIN = {"controller.gamma": 1e12}


def _progress(st, steps, pace, t=0.0):
    """Feed ``steps`` accepted steps of ``pace`` seconds each to on_course; the step it stopped at (or None)."""
    for _ in range(steps):
        st[stats.ST_ACCEPTED] += 1
        t += pace
        if not driver.on_course(st, t):
            return int(st[stats.ST_ACCEPTED]), t
    return None, t


def test_a_steady_run_is_never_stopped_and_a_stall_is_stopped_after_twice_its_first_projection():
    # allowance 1e6 steps, horizon 100 s: 1e5 steps at 1 ms go through, the projection equals the count
    st = stats.make_stats(1e9, 1, 0.0, 100.0, 1e6)
    assert _progress(st, 100_000, 1e-3)[0] is None
    assert st[stats.ST_PROJECTED] == pytest.approx(1e5, rel=1e-6)
    # the same run stalling at t = 1 s (steps of 1e-12 s from step 1000 on): at 2000 steps the window
    # [0, 2000] still projects 2e5; from 3000 on (window [1000, 3000], all stalled) beyond the
    # allowance, and still at 2 × 3000: stopped there
    st = stats.make_stats(1e9, 1, 0.0, 100.0, 1e6)
    _progress(st, 1000, 1e-3)
    stop, t = _progress(st, 10_000, 1e-12, 1.0)
    assert stop == 6000 and t == pytest.approx(1.0)
    assert st[stats.ST_PROJECTED] > 1e12
    # no allowance (forced): never stopped
    st = stats.make_stats(1e9, 1, 0.0, 100.0, 0.0)
    _progress(st, 1000, 1e-3)
    assert _progress(st, 10_000, 1e-12, 1.0)[0] is None


def test_a_burst_of_small_steps_the_window_moves_past_is_not_stopped():
    # 900 steps in 1e-9 s (a stiff start, below CHECK_FROM × allowance = 1000 steps), then 2e5 steps
    # of 0.5 ms to t_end = 100 s, allowance 1e6
    st = stats.make_stats(1e9, 1, 0.0, 100.0, 1e6)
    _progress(st, 900, 1e-12)
    assert _progress(st, 200_000, 5e-4, 9e-10)[0] is None
    assert st[stats.ST_PROJECTED_MAX] > 1e6       # the window holding the burst projected beyond it …
    assert st[stats.ST_OVER_FROM] == 0.0          # … and moved past it before twice its first step count
    assert st[stats.ST_PROJECTED] == pytest.approx(200_900)


def test_the_allowance_is_the_step_budget_or_the_refusal_time():
    setup = compile_scenario(fl.scenario("paper/lip-1"))
    per = budget.seconds_per_step(setup)
    assert per == pytest.approx(2 * (budget.SECONDS_PER_STEP + 5 * budget.SECONDS_PER_STEP_STATE))
    assert budget.step_allowance(setup) == min(5e7, budget.REFUSE_SECONDS / per) == 5e7
    assert budget.step_allowance(setup, force=True) == 0.0
    with budget.forcing():
        assert budget.step_allowance(setup) == 0.0


def test_an_adaptation_gain_of_1e12_is_stopped_within_seconds_with_time_step_state_and_projection():
    fl.simulate("paper/lip-1", t_end=0.02)      # compile outside the timing
    t0 = time.perf_counter()
    with pytest.raises(fl.RunawayError) as ei:
        fl.simulate("paper/lip-1", **GAIN)
    wall = time.perf_counter() - t0
    e = ei.value
    assert isinstance(e, fl.SolverError) and wall < 20.0
    # it stalls at t = 0.2425 s in a mode switch at every step (steps of ~4e-14 s); the projection
    # first exceeds 5e7 at 50,000 steps (CHECK_FROM) and has stayed above it at 100,000
    assert 0.242 < e.t < 0.243 and e.step == 100_000
    assert e.step_size < 1e-12 and e.projected_steps > 1e12 and e.projected_seconds > 3600
    assert max(abs(v) for v in e.state.values()) == pytest.approx(2.639e6, rel=1e-3)
    msg = str(e)
    for w in ("t=0.242466 s", "step 100000", "t_end = 10 s", "allowance of 5e+07", "mode switch", "P_sgn",
              "--force", "paper/lip-1"):
        assert w in msg, (w, msg)


def test_force_lifts_the_projection():
    # forced, the same run goes on past the projection's stop until its (here small) step budget
    with pytest.raises(fl.SolverError, match="step budget exhausted") as ei:
        fl.simulate("paper/lip-1", force=True, max_steps=150_000, **GAIN)
    assert not isinstance(ei.value, fl.RunawayError) and ei.value.step == 150_001


def test_cli_one_line_exit_2(err):
    line = err(["run", "paper/lip-1", "--set", "controller.gamma=1e12"], "projected", "allowance", "--force",
               "largest state P_sgn")
    assert "µs/step" in line


def test_builtin_runs_never_come_near_the_allowance():
    # the sampled 10 kHz loop takes the most steps of the built-ins: its projection is its count
    setup = compile_scenario(fl.scenario("servo/10khz/pd", **{"simulation.t_end": 1.0}))
    ro = run_kernel(setup, setup_system(setup), 1.0)
    st = ro.stats
    assert ro.status == stats.OK and st[stats.ST_ALLOWANCE] == 5e7
    assert st[stats.ST_PROJECTED] == pytest.approx(st[stats.ST_ACCEPTED], rel=0.05)
    assert np.isfinite(st[stats.ST_PROJECTED]) and st[stats.ST_PROJECTED] < 1e-3 * st[stats.ST_ALLOWANCE]


# ---------------------------------------------------------------------------- a plugin's build
DENSE = '''import sympy as sp
import frictionlab as fl

N = {n}


class Dense(fl.Controller):
    """N adapted states, each driven by the sum of all of them: a dense Jacobian."""

    type = "dense-{n}"

    def define(self, b):
        k1 = b.param("k1", 50.0, "N·s/m", positive=True)
        g = b.param("gamma", 0.1, "1", positive=True)
        e, ed, r, xr_dd = b.errors(5.0)
        s = [b.state(f"s{{i}}") for i in range(N)]
        total = sp.Add(*s) if {dense} else 0
        for i, si in enumerate(s):
            b.derivative(si, -g * (si + 0.01 * total * sp.tanh(s[(i + 1) % N])) - g * r * sp.cos(i * b.x))
        b.output(-k1 * r - 0.01 * sp.Add(*s))
'''


def _plugin(tmp_path, n, dense=True):
    path = tmp_path / f"dense{n}_{int(dense)}.py"
    path.write_text(DENSE.format(n=n, dense=dense))
    return f"{path}:Dense"


def test_the_build_estimate_counts_the_jacobian_pattern(tmp_path):
    pd = compile_scenario(fl.scenario("baseline/pd"))
    fr = budget.build_estimate(pd.friction, None)
    # 30 densely coupled states: each derivative and the law depend on all 30 states and on x, ẋ
    # (through r): 31 rows of 32 entries
    setup = compile_scenario(fl.scenario("baseline/pd", **{"controller.type": _plugin(tmp_path, 30)}))
    est = budget.build_estimate(setup.friction, setup.controller)
    assert est.states == 2 + 1 + 30 and est.entries - fr.entries == 31 * 32
    assert est.seconds == pytest.approx(budget.SECONDS_PER_JACOBIAN_ENTRY * est.entries)
    # decoupled, 300 states cost less than 30 coupled ones per state: a few entries per row
    setup = compile_scenario(fl.scenario("baseline/pd", **{"controller.type": _plugin(tmp_path, 300, dense=False)}))
    loose = budget.build_estimate(setup.friction, setup.controller)
    assert loose.entries - fr.entries < 4 * 301 and loose.seconds < 10.0 < budget.REFUSE_SECONDS
    # the built-in loops are far below the limit (nn-lip, 104 states, is the largest)
    nn = compile_scenario(fl.scenario("paper/nn-lip"))
    assert budget.build_estimate(nn.friction, nn.controller).seconds < 0.01 * budget.REFUSE_SECONDS


def test_a_densely_coupled_plugin_is_refused_before_its_build_unless_forced(tmp_path, monkeypatch, err):
    ctl = _plugin(tmp_path, 40)
    sc = fl.scenario("baseline/pd", **{"controller.type": ctl, "simulation.t_end": 0.2})
    est = budget.build_estimate(*(lambda s: (s.friction, s.controller))(compile_scenario(sc)))
    monkeypatch.setattr(budget, "REFUSE_SECONDS", est.seconds / 2)     # make 40 states "too many"
    t0 = time.perf_counter()
    with pytest.raises(fl.ConfigError) as ei:
        fl.simulate(sc)
    assert time.perf_counter() - t0 < 3.0               # before the symbolic Jacobian and numba
    msg = str(ei.value)
    for w in ("controller dense-40", "43 states", f"{est.entries:,} Jacobian entries", "--force"):
        assert w in msg, (w, msg)
    err(["run", "baseline/pd", "--set", f"controller.type={ctl}", "--set", "simulation.t_end=0.2"],
        "43 states", "would take about", "--force")
    res = fl.simulate(sc, force=True)                   # forced: built and run
    assert res.status == "ok" and np.isfinite(res.metrics["rms_e"])
