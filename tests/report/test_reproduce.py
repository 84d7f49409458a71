"""``reproduce`` end to end on a short horizon: files, tables, claims, embedded figures, failures."""
from __future__ import annotations

import csv
import re

import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.report import reproduce
from frictionlab.report.runner import discover

ONLY = ["paper/lugre-1", "baseline/pd"]
UNSTABLE = {"simulation.loop": "sampled", "simulation.Ts": 0.01, "controller.k1": 250.0}


@pytest.fixture(scope="module")
def with_failure(tmp_path_factory):
    """lugre-1 and pd at t_end = 0.3 s, pd made to diverge (sampled at Ts = 0.01 s with k1 = 250:
    the discrete loop is unstable and v exceeds its bound at t ≈ 0.24 s → DivergenceError)."""
    out = tmp_path_factory.mktemp("repro_fail")
    res = reproduce(out, t_end=0.3, only=ONLY, progress=False, extras_on=False, overrides={"baseline/pd": UNSTABLE})
    return out, res


@pytest.mark.parametrize("fmt, magic", [("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_cli_format_writes_the_figures_in_it_and_the_page_embeds_their_pngs(tmp_path, capsys, fmt, magic):
    out = tmp_path / "o"
    assert main(["reproduce", "--out", str(out), "--t-end", "0.2", "--only", "baseline/pd", "--no-extras",
                 "--no-progress", "--no-investigate", "--format", fmt]) == 0
    capsys.readouterr()
    figs = sorted((out / "figures").glob(f"fig4_*.{fmt}"))
    assert {p.name for p in figs} == {f"fig4_{i}.{fmt}" for i in range(1, 22)}
    for p in (out / "figures").glob(f"*.{fmt}"):
        assert p.read_bytes().startswith(magic) and p.with_suffix(".png").read_bytes()[:4] == b"\x89PNG"
    page = (out / "report.html").read_text()
    assert page.count("data:image/png;base64,") >= 21 and f"--format {fmt}" in page


def test_cli_writes_the_folder(tmp_path, capsys):
    out = tmp_path / "o"
    rc = main(["reproduce", "--out", str(out), "--t-end", "0.3", "--only", "lugre-1", "baseline/pd",
               "--no-extras", "--no-progress"])
    assert rc == 0
    stdout = capsys.readouterr().out
    assert re.search(r"^\[(PASS|FAIL| N/A)\] C1", stdout, re.M)
    assert f"output written to {out.resolve()}" in stdout
    figs = sorted((out / "figures").glob("fig4_*.png"))
    assert {p.name for p in figs} == {f"fig4_{i}.png" for i in range(1, 22)}
    for p in (out / "figures").glob("*.png"):
        assert p.stat().st_size > 5000 and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out / "metrics.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["scenario"] for r in rows] == ONLY
    assert all(r["status"] == "ok" for r in rows)
    assert float(rows[0]["rms_e_final"]) > 0 and float(rows[0]["t_end"]) == pytest.approx(0.3)
    claims_md = (out / "claims.md").read_text()
    assert re.search(r"^## C\d+ — (PASS|FAIL)", claims_md, re.M)
    assert "N/A" in claims_md  # lip cases were not run
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 21
    assert "Errata summary" in html and "How this was produced" in html
    assert "src=\"http" not in html  # self-contained
    assert (out / "metrics.md").read_text().count("\n| ") >= 3


def test_failure_is_reported_and_the_rest_runs(with_failure):
    out, res = with_failure
    assert res["status"] == {"paper/lugre-1": "ok", "baseline/pd": "diverged"}
    pd = res["metrics"]["baseline/pd"]
    assert pd["div_t"] > 0 and pd["div_channel"] == "v" and "exceeded its bound" in pd["message"]
    assert res["metrics"]["paper/lugre-1"]["rms_e_final"] > 0
    with open(out / "metrics.csv", newline="") as f:
        rows = {r["scenario"]: r for r in csv.DictReader(f)}
    assert rows["baseline/pd"]["status"] == "diverged" and rows["baseline/pd"]["rms_e"] == ""
    assert len(res["claims"]) == 13  # claims are still evaluated (N/A where scenarios are missing)
    md = (out / "metrics.md").read_text()
    assert "**diverged**" in md and "## Failures" in md
    html = (out / "report.html").read_text()
    assert "diverged" in html
    assert (out / "figures" / "baselines_error.png").stat().st_size > 5000


def test_api_returns_paths_metrics_claims(with_failure):
    out, res = with_failure
    assert res["out_dir"] == out.resolve()
    for key in ("fig4_1", "fig4_21", "metrics_csv", "metrics_md", "claims_md", "report_html", "summary_json"):
        assert res["paths"][key].is_file(), key
    assert {c["verdict"] for c in res["claims"]} <= {"PASS", "FAIL", "N/A"}
    assert len(res["claims"]) == 13
    assert res["timing"]["simulation_s"] > 0 and res["timing"]["plotting_s"] > 0


def test_partial_trajectory_of_a_diverged_scenario(tmp_path):
    """A late divergence keeps the part that ran (re-simulated up to just before t_fail)."""
    from frictionlab.report.runner import run_one

    r = run_one("baseline/pd", t_end=0.3, overrides=UNSTABLE)
    assert r.status == "diverged" and 0.2 < r.div_t < 0.3          # measured 0.239 s
    assert r.result is not None and 0 < r.result.t[-1] < r.div_t
    assert "u" in r.stats["bounds"]


def test_exhausted_step_budget_is_a_solver_failure_not_a_divergence():
    from frictionlab.report.runner import run_one

    # fixed steps of 1e-4 s with a 2000-step budget need 3000 steps: refused before the start
    # (it used to run 0.2 s and stop) with the SolverError it would have ended in
    r = run_one("baseline/pd", t_end=0.3, overrides={"simulation.step": "fixed", "simulation.h": 1e-4,
                                                     "simulation.max_steps": 2000})
    assert r.status == "solver_failed" and r.div_t == 0.0
    assert "step budget" in r.message and "3e+03 steps" in r.message and "max_steps = 2e+03" in r.message
    # an adaptive run that exhausts its budget still stops where it does
    r = run_one("baseline/pd", t_end=0.3, overrides={"simulation.max_steps": 20})
    assert r.status == "solver_failed" and 0 < r.div_t < 0.3 and "step budget exhausted" in r.message


def test_only_unknown_name_is_one_line_exit_2(capsys):
    assert main(["reproduce", "--only", "no-such-scenario", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no-such-scenario" in err


def test_discover_covers_paper_and_baselines():
    names = discover()
    assert sorted(names) == sorted(n for n in fl.builtin_names() if n.startswith(("paper/", "baseline/", "servo/")))
    assert names[0].startswith("paper/") and names[-1].startswith("servo/")
    assert discover(["lugre-1"]) == ["paper/lugre-1"]


def test_parallel_jobs_give_the_same_numbers(tmp_path, with_failure):
    _, serial = with_failure
    res = reproduce(tmp_path, t_end=0.3, only=ONLY, progress=False, extras_on=False, jobs=2,
                    overrides={"baseline/pd": UNSTABLE})
    assert list(res["status"]) == ONLY and res["status"] == serial["status"]
    a, b = res["metrics"]["paper/lugre-1"], serial["metrics"]["paper/lugre-1"]
    assert a["rms_e_final"] == pytest.approx(b["rms_e_final"], rel=1e-12)
