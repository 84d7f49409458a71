"""The EMPS study: the tuning rule's numbers, the Monte Carlo's reproducibility, and the CLI
writing the ranking, figures and the report section (a 2-sample Monte Carlo)."""
import json
import math

import numpy as np
import pytest

from frictionlab.scenarios.loader import compile_scenario
from frictionlab.study import emps


def ctl(name, emps_dir):
    return emps.emps_scenario(name, emps_dir).data["controller"]


def test_feedback_masses_and_bounds_follow_the_rule(emps_dir, facts, ident):
    k1, lam = facts["gtau"] * facts["kv"], facts["kp"]
    for name in emps.DESIGNS:
        c = ctl(name, emps_dir)
        assert c["lambda"] == lam
        assert c.get("k1", c.get("c1")) == pytest.approx(k1, rel=1e-12)
    assert ctl("pd", emps_dir)["m_ff"] == pytest.approx(ident["M"])
    assert ctl("dob", emps_dir)["m_n"] == pytest.approx(ident["M"])
    assert ctl("dob", emps_dir)["q_hz"] == pytest.approx(20.0 * (k1 / ident["M"]) / 50.0)
    assert ctl("lip-1", emps_dir)["k2"] == pytest.approx(2.0 * ident["Fc"])
    assert ctl("lugre-3", emps_dir)["k"] == pytest.approx(10.0 * ident["Fc"])
    assert ctl("lugre-2", emps_dir)["k"] == 10.0
    assert ctl("pid", emps_dir)["ki"] == pytest.approx(500.0 * k1 * lam / (50.0 * 5.0))
    assert ctl("pid-aw", emps_dir)["u_max"] == pytest.approx(facts["u_max"])
    ff = ctl("feedforward", emps_dir)
    assert (ff["fc"], ff["fs"], ff["fv"]) == pytest.approx((ident["Fc"], ident["Fc"], ident["Fv"]))


def test_adaptation_gain_keeps_the_chapter_ratio(emps_dir, facts, ident):
    from frictionlab.identify.data import load_measurement

    m = load_measurement(emps_dir / "DATA_EMPS.mat", preset="emps")
    a_emps = np.sqrt(np.mean((np.diff(m.signal("qg"), 2) / m.dt ** 2) ** 2))   # rms ẍ_d, independently
    a_ch = 0.5 * (2 * math.pi) ** 2 / math.sqrt(2)                            # 0.5 m, 1 Hz sine
    k1 = facts["gtau"] * facts["kv"]
    want = 10.0 * (a_ch / a_emps) ** 2 * (k1 / 50.0) ** 2 * (1.0 / ident["M"])  # lugre-1: etam 10, c1 50, m 1
    assert ctl("lugre-1", emps_dir)["etam"] == pytest.approx(want, rel=0.01)
    # the dimensionless ratio (ω_a m/k1)² = η ψ² m/k1² is the chapter's
    assert ctl("lugre-1", emps_dir)["etam"] * a_emps ** 2 * ident["M"] / k1 ** 2 == pytest.approx(
        10.0 * a_ch ** 2 / 50.0 ** 2, rel=0.01)


def test_rbf_grid_is_mapped_onto_the_emps_motion(emps_dir, facts):
    c = ctl("nn-lip", emps_dir)
    lo, hi = facts["x_range"]
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    assert c["grid_x_range"] == pytest.approx([mid - 1.2 * half, mid + 1.2 * half], abs=1e-8)   # [-0.6, 0.6] of ±0.5
    assert c["grid_v_range"] == pytest.approx([-3.5 / math.pi * facts["v_max"], 3.5 / math.pi * facts["v_max"]],
                                              rel=1e-3)
    assert c["grid"] == [10, 10]


def test_monte_carlo_is_reproducible_and_controllers_keep_the_nominal_values(emps_dir, ident):
    F = emps.draw_factors(2, 5)
    assert F.shape == (2, len(emps.MC_PARAMS)) and np.all((F >= 0.8) & (F <= 1.2))
    np.testing.assert_array_equal(F, emps.draw_factors(2, 5))
    a = emps.monte_carlo(["pd", "lugre-known"], 2, 5, emps_dir)
    b = emps.monte_carlo(["pd", "lugre-known"], 2, 5, emps_dir, jobs=2)      # in two worker processes
    assert [r["status"] for r in a] == ["ok"] * 4
    assert [(r["design"], r["sample"]) for r in a] == [(r["design"], r["sample"]) for r in b]   # task order
    assert [r["rms_e"] for r in a] == [r["rms_e"] for r in b]
    assert [r["max_abs_e"] for r in a] == [r["max_abs_e"] for r in b]
    nominal = emps.run_design("lugre-known", emps_dir)
    assert all(r["rms_e"] != nominal["rms_e"] for r in a if r["design"] == "lugre-known")
    # the plant is perturbed, the design keeps the identified values it was tuned with
    from frictionlab.controllers.registry import resolve
    from frictionlab.symbolic.builder import PlantInfo

    sc = emps.emps_scenario("lugre-known", emps_dir)
    nom = compile_scenario(sc)
    pert = sc.with_overrides(emps.perturbation(sc, F[0]))
    s = compile_scenario(pert, controller=emps.NominalPlant(resolve("lugre-known"), PlantInfo(nom.m, nom.friction)))
    assert s.m == pytest.approx(ident["M"] * F[0][0])
    assert s.friction.values_by_name()["sigma0"] == pytest.approx(ident["sigma0"] * F[0][4])
    vals = s.controller.values_by_name()
    assert vals["plant_m"] == pytest.approx(ident["M"]) and vals["plant_sigma0"] == pytest.approx(ident["sigma0"])


def test_cli_study_writes_ranking_figures_and_report_section(emps_dir, tmp_path, capsys):
    from frictionlab.cli import main

    out = tmp_path / "emps"
    assert main(["study", "emps", "--out", str(out), "--data", str(emps_dir), "--samples", "2", "--seed", "3",
                 "--only", "pd", "feedforward", "--no-progress"]) == 0
    assert "| motor position qm: max |" in capsys.readouterr().out
    for f in ("emps.md", "emps.json", "emps_runs.csv", "emps_validation.png", "emps_ranking.png", "emps_errors.png"):
        assert (out / f).is_file(), f
    s = json.loads((out / "emps.json").read_text())
    assert [r["design"] for r in s["ranking"]] == ["feedforward", "pd"]     # friction compensated beats none
    assert s["ranking"][0]["mc_runs"] == 2 and s["ranking"][0]["mc_failures"] == 0
    assert s["validation"]["q_max_error_m"] < 11e-6
    rows = (out / "emps_runs.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 + 4
    frag = emps.to_html(out)
    assert frag.startswith("<h2 id='emps'>") and frag.count("data:image/png;base64,") == 3
    assert "<td>feedforward</td>" in frag and "<html" not in frag
    assert emps.to_html(tmp_path / "nothing") == ""
    assert main(["study", "emps", "--data", str(emps_dir), "--only", "mpc", "--no-progress"]) == 2


def test_reproduce_shows_an_emps_study_in_its_folder_and_emps_flag_errors_are_one_line(emps_dir, tmp_path, capsys):
    """`reproduce` puts a study found in OUT/emps on the page (with a contents link); `--emps DIR`
    without the data is exit 2 naming the folder, before any simulation."""
    from frictionlab.cli import main
    from frictionlab.report.pipeline import reproduce

    out = tmp_path / "out"
    emps.run_study(out / "emps", emps_dir, n=0, designs=["pd"])
    reproduce(out, t_end=0.3, only=["baseline/pd"], progress=False, extras_on=False, investigate=False)
    page = (out / "report.html").read_text()
    assert "<h2 id='emps'>The EMPS digital twin</h2>" in page and "<a href='#emps'>" in page
    assert page.index("id='emps'") < page.index("id='errata'")
    capsys.readouterr()
    assert main(["reproduce", "--out", str(tmp_path / "o2"), "--only", "baseline/pd", "--t-end", "0.3",
                 "--no-extras", "--no-progress", "--emps", str(tmp_path / "no-data")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no-data" in err[0] and "Traceback" not in err[0]
