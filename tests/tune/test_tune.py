"""frictionlab tune: the tuner finds a gain whose optimum is known in closed form; the search
space comes from the controller's declaration (built-ins and plugins alike); failed candidates
score as failed; a run resumes; bad input is one line."""
import math

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.tune import knobs_of, monte_carlo_plants, tune
from frictionlab.tune.core import score

M = 2.5
# PD with inertia feed-forward on a frictionless mass, r(0) = 0: m r' = -k1 r + (m_ff - m) x_r'',
# so e = 0 for all t exactly when m_ff = m, and |e| grows with |m_ff - m|: the optimum is m_ff = m.
SCENARIO = f"""
[meta]
description = "PD with inertia feed-forward on a frictionless {M} kg mass"
[plant]
m = {M}
[friction]
model = "coulomb"
fc = 0.0
[trajectory]
kind = "sine"
amplitude = 0.5
frequency_hz = 1.0
[initial]
x = 0.0
v = {0.5 * 2 * math.pi!r}
[controller]
type = "ctl.py:FeedForwardPD"
k1 = 20.0
[simulation]
t_end = 3.0
"""
PLUGIN = '''
import frictionlab as fl


class FeedForwardPD(fl.Controller):
    type = "ff-pd"

    def define(self, b):
        lam = b.param("lambda", 5.0, "1/s", positive=True)
        k1 = b.param("k1", 50.0, "N·s/m", positive=True)
        m_ff = b.param("m_ff", 0.0, "kg", nonneg=True, tune=(0.1, 10.0), doc="inertia feed-forward")
        e, ed, r, xr_dd = b.errors(lam)
        b.output(-k1 * r + m_ff * xr_dd)
'''


@pytest.fixture
def plant(tmp_path):
    (tmp_path / "ctl.py").write_text(PLUGIN)
    (tmp_path / "ff.toml").write_text(SCENARIO)
    return fl.scenario(tmp_path / "ff.toml")


def test_closed_form_optimum(plant):
    assert fl.simulate(plant, **{"controller.m_ff": M}).metrics["rms_e_final"] < 1e-9   # the closed form holds
    knobs = knobs_of(plant)
    assert [(k.name, k.lo, k.hi, k.scale) for k in knobs] == [("m_ff", 0.1, 10.0, "log")]  # the plugin's declaration
    res = tune(plant, plant.root / "out", trials=60, seed=1)
    assert res.best["m_ff"] == pytest.approx(M, rel=0.05)
    assert res.best_score < 0.05 * res.default_score
    tuned = fl.scenario(res.paths["tuned"])
    assert tuned.get("controller.m_ff") == pytest.approx(res.best["m_ff"], rel=1e-12)
    assert fl.simulate(tuned).metrics["rms_e_final"] == pytest.approx(res.best_score, rel=1e-9)
    assert "| tuned |" in res.paths["table"].read_text() and res.paths["figure"].stat().st_size > 5000


def test_resume_continues_and_checks_the_setup(plant):
    out = plant.root / "o"
    tune(plant, out, trials=5, seed=3)
    with pytest.raises(fl.ConfigError, match="--resume"):
        tune(plant, out, trials=5, seed=3)
    res = tune(plant, out, trials=8, seed=3, resume=True)
    assert res.trials == 8
    with pytest.raises(fl.ConfigError, match="different tuning run"):
        tune(plant, out, trials=9, seed=3, resume=True, objective="max_abs_e_final")


def test_builtin_declared_space_and_named_keys():
    sc = fl.scenario("servo/1khz/lip-3")
    names = [k.name for k in knobs_of(sc)]
    assert names == ["lambda", "k1", "k2", "gamma"]
    (k1,) = knobs_of(sc, ["controller.k1"])
    assert (k1.default, k1.lo, k1.hi, k1.scale) == (80.0, 1.0, 1000.0, "log")
    (dv,) = knobs_of(sc, ["dv"])                      # undeclared: [default/10, 10 x default], log
    assert (dv.lo, dv.hi) == pytest.approx((1e-5, 1e-3))
    with pytest.raises(fl.ConfigError, match="no scalar parameter 'kz'"):
        knobs_of(sc, ["kz"])


def test_failed_candidates_score_as_failed():
    assert score({"values": [1.0, 2.0, 4.0]}, 99.0) == pytest.approx(0.5 * (7.0 / 3 + 4.0))
    assert score({"values": [1.0, math.inf]}, 99.0) == 99.0
    assert score({"values": [0.5]}, 99.0) == 0.5


def test_monte_carlo_plants_are_seeded_and_within_the_spread():
    sc = fl.scenario("servo/1khz/lip-3")
    a, b = monte_carlo_plants(sc, 4, 0.2, 7), monte_carlo_plants(sc, 4, 0.2, 7)
    assert a == b and len(a) == 4
    f = np.array([[p["plant.m"] / 1.0, p["friction.fs"] / 1.5, p["friction.sigma0"] / 1e5] for p in a])
    assert np.all((f >= 0.8) & (f <= 1.2)) and np.std(f) > 0.01


@pytest.mark.parametrize("argv, needle", [
    (["--objective", "rms"], "--objective 'rms' is not a metric"),
    (["--trials", "0"], "--trials must be an integer >= 1"),
    (["--keys", "kz"], "no scalar parameter 'kz'"),
])
def test_bad_input_is_one_line_exit_2(plant, capsys, argv, needle):
    assert main(["tune", str(plant.root / "ff.toml"), "--out", str(plant.root / "x"), "--no-progress", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_fl_tune_is_the_tuner(plant):
    res = fl.tune(plant, plant.root / "t", trials=3, seed=0)
    assert res.trials == 3 and res.best_score <= res.default_score
    from frictionlab.tune import knobs_of as k2      # the package keeps its names
    assert k2 is knobs_of


def test_monte_carlo_plants_of_an_identified_axis_vary_around_its_mass_and_friction(tmp_path):
    """A scenario with [plant] from = "axis.toml" has no plant.m of its own: the Monte Carlo
    plants scale the identified mass and friction, not the 1 kg default."""
    (tmp_path / "axis.toml").write_text('[plant]\nm = 3.0\n[friction]\nmodel = "coulomb_viscous"\nfc = 2.0\nfv = 5.0\n')
    (tmp_path / "s.toml").write_text('[plant]\nfrom = "axis.toml"\n[controller]\ntype = "pd"\n'
                                     '[simulation]\nt_end = 1.0\n')
    plants = monte_carlo_plants(fl.scenario(tmp_path / "s.toml"), 6, 0.2, 3)
    for key, nominal in (("plant.m", 3.0), ("friction.fc", 2.0), ("friction.fv", 5.0)):
        f = np.array([p[key] / nominal for p in plants])
        assert np.all((f >= 0.8) & (f <= 1.2)) and np.std(f) > 0.01, key
