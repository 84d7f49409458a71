"""The whole identified axis in one file: ``identify --save`` writes mass, friction and offset,
each value fitted (with its interval) or assumed (with its source); ``[plant] from`` simulates the
whole axis, ``[friction] from`` the friction alone (and says what it leaves out)."""
import tomllib
import warnings

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.errors import ConfigError
from frictionlab.identify import IdimOptions, Measurement, idim_ls
from frictionlab.identify.save import assumed_parameters, save_model
from frictionlab.scenarios.loader import PartialModelWarning, compile_scenario

from .test_sampled import PLANT, loop_log

#: the axis's offset in the logs, N (τ = M q̈ + F + offset: a constant force −offset on the mass)
OFFSET = -1.5


@pytest.fixture(scope="module")
def axis(tmp_path_factory):
    """(folder, the IDIM-LS summary, the saved axis file) of a sampled-loop log with an offset."""
    folder = tmp_path_factory.mktemp("axis")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        summary = idim_ls(loop_log(1, offset=OFFSET)).to_dict()
    path = save_model(folder / "axis.toml", summary, "loop-1")
    return folder, summary, path


def _scenario(folder, plant: dict, seed: int = 2, **sections) -> fl.Scenario:
    data = {"plant": plant,
            "trajectory": {"kind": "sine", "amplitude": 0.5, "frequency_hz": 1.0},
            "controller": {"type": "pd", "lambda": 20.0, "k1": 100.0, "m_ff": PLANT["M"]},
            "simulation": {"t_end": 10.0, "loop": "sampled", "Ts": 1e-3, "dt_out": 1e-3},
            "sensor": {"resolution": 1e-6, "noise_std": 5e-6, "seed": seed, "velocity": "difference"}, **sections}
    return fl.Scenario("from-axis", data, folder)


def test_saved_file_marks_every_value_fitted_or_assumed(axis):
    _, summary, path = axis
    saved = tomllib.loads(path.read_text())
    p = summary["parameters"]
    assert saved["plant"] == {"m": p["M"]}
    assert saved["friction"] == {"model": "stiction", "fs": p["Fc"], "fc": p["Fc"], "fv": p["Fv"]}
    assert saved["disturbance"] == {"kind": "constant", "amplitude": -p["offset"]}
    st = saved["parameters"]
    assert st["plant"]["m"]["status"] == "fitted" and st["plant"]["m"]["ci95"] == summary["ci95"]["M"]
    assert st["friction"]["fs"]["status"] == "assumed" and "fs = Fc" in st["friction"]["fs"]["source"]
    assert {k: st["friction"][k]["status"] for k in ("fc", "fv")} == {"fc": "fitted", "fv": "fitted"}
    lo, hi = summary["ci95"]["offset"]
    assert st["disturbance"]["amplitude"]["ci95"] == [-hi, -lo]
    assert [k for k, *_ in assumed_parameters(summary)] == ["friction.fs"]


def test_plant_from_reproduces_the_identified_mass_and_offset(axis):
    folder, summary, _ = axis
    p = summary["parameters"]
    # the log's axis: m = 3 kg, offset −1.5 N, identified to 0.01 % / 0.2 %
    assert p["M"] == pytest.approx(3.0, rel=1e-4) and p["offset"] == pytest.approx(OFFSET, rel=2e-3)
    sc = _scenario(folder, {"from": "axis.toml"})
    setup = compile_scenario(sc)
    assert setup.m == p["M"] and setup.dist[0] == 1 and setup.dist[1][0] == -p["offset"]
    assert setup.friction.values_by_name()["fv"] == p["Fv"]
    res = fl.simulate(sc)
    assert np.all(res.channels["d"] == -p["offset"])
    # the simulated axis, identified again from its own log, gives back the mass and the offset
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = idim_ls(Measurement(res.t, res.channels["x_meas"], res.channels["u"]))
    lo, hi = again.to_dict()["ci95"]["M"]
    assert lo <= p["M"] <= hi and again.parameters["M"] == pytest.approx(p["M"], rel=1e-4)
    assert again.parameters["offset"] == pytest.approx(p["offset"], abs=0.01)
    # keys beside from override the file's
    assert compile_scenario(_scenario(folder, {"from": "axis.toml", "m": 2.5})).m == 2.5


def test_friction_from_takes_the_friction_alone_and_says_so_once(axis):
    folder, summary, _ = axis
    from frictionlab.scenarios import loader

    loader._WARNED.discard(str(folder / "axis.toml"))
    with pytest.warns(PartialModelWarning, match=r"friction only: the file's mass m = 3\.000\d* kg and offset "
                                                 r"-1\.50\d* N are left out"):
        setup = compile_scenario(_scenario(folder, {}, friction={"from": "axis.toml"}))
    assert setup.m == 1.0 and setup.dist[0] == 0
    assert setup.friction.values_by_name()["fc"] == summary["parameters"]["Fc"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")            # a second scenario reading it: no second warning
        compile_scenario(_scenario(folder, {"m": 2.0}, seed=3, friction={"from": "axis.toml"}))
    # a scenario that gives its own mass hears only of the offset
    loader._WARNED.clear()
    with pytest.warns(PartialModelWarning) as rec:
        compile_scenario(_scenario(folder, {"m": 2.0}, seed=4, friction={"from": "axis.toml"}))
    assert "offset -1.50" in str(rec[0].message) and "mass" not in str(rec[0].message)


@pytest.mark.parametrize("text, message", [
    (None, r"plant\.from = 'bad\.toml': model file not found"),
    ("[plant\nm = 3\n", r"plant\.from = 'bad\.toml': .*invalid TOML"),
    ("[plant]\nmass = 3.0\n[friction]\nmodel = \"viscous\"\nfv = 1.0\n",
     r"plant\.from = 'bad\.toml': unknown key plant\.mass in the axis file"),
    ("[plant]\nm = 3.0\n[friction]\nmodel = \"viscous\"\nfv = 1.0\nfoo = 2\n",
     r"plant\.from = 'bad\.toml': in the axis file, unknown key friction\.foo"),
    ("[plant]\nm = 3.0\n[friction]\nmodel = \"viscous\"\nfv = 1.0\n[controller]\ntype = \"pd\"\n",
     r"plant\.from = 'bad\.toml': unknown section \[controller\]"),
    ("[plant]\nm = -3.0\n[friction]\nmodel = \"viscous\"\nfv = 1.0\n", r"plant\.from = 'bad\.toml': in the axis file, plant\.m"),
    ("[friction]\nmodel = \"viscous\"\nfv = 1.0\n", r"the file has no \[plant\] m .*use \[friction\] from"),
])
def test_a_bad_axis_file_is_one_line_naming_the_key(tmp_path, capsys, text, message):
    if text is not None:
        (tmp_path / "bad.toml").write_text(text)
    sc = _scenario(tmp_path, {"from": "bad.toml"})
    with pytest.raises(ConfigError, match=message):
        compile_scenario(sc)
    (tmp_path / "scenario.toml").write_text(sc.to_toml())
    assert main(["run", str(tmp_path / "scenario.toml")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "plant.from = 'bad.toml'" in err and "Traceback" not in err


def test_plant_from_with_friction_from_or_another_disturbance_is_refused(axis):
    folder = axis[0]
    with pytest.raises(ConfigError, match="give one"):
        compile_scenario(_scenario(folder, {"from": "axis.toml"}, friction={"from": "axis.toml"}))
    with pytest.raises(ConfigError, match=r"cannot be combined"):
        compile_scenario(_scenario(folder, {"from": "axis.toml"},
                                   disturbance={"kind": "sine", "amplitude": 1.0, "frequency_hz": 2.0}))


def test_lugre_save_lists_the_assumed_values(axis, tmp_path, capsys):
    folder, _, _ = axis
    meas = loop_log(4, offset=OFFSET)
    log = tmp_path / "log.csv"
    np.savetxt(log, np.column_stack([meas.t, meas.q, meas.force]), delimiter=",", header="t,q,force", comments="")
    out = tmp_path / "lugre.toml"
    assert main(["identify", str(log), "--method", "lugre", "--save", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "assumed, not fitted: friction.fs = " in printed and "(1.2·Fc: the LuGre fit's start, held)" in printed
    assert "friction.vs = 0.01 m/s" in printed and "sigma0 =" not in printed.split("assumed, not fitted:")[1]
    st = tomllib.loads(out.read_text())["parameters"]
    assert {k: e["status"] for k, e in st["friction"].items()} == {
        "sigma0": "fitted", "sigma1": "fitted", "sigma2": "fitted", "fc": "fitted", "fs": "assumed", "vs": "assumed"}
    assert st["friction"]["sigma2"]["source"] == "idim-ls Fv" and st["plant"]["m"]["status"] == "fitted"
    fs = tomllib.loads(out.read_text())["friction"]["fs"]
    assert fs == pytest.approx(1.2 * tomllib.loads(out.read_text())["friction"]["fc"])
