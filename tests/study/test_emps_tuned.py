"""study emps --tuned: each design tuned on the twin around the rule's gains, cached, then ranked."""
import json
from pathlib import Path

import pytest

from frictionlab.cli import main
from frictionlab.study import emps
from frictionlab.study import tuned as tuned_mod
from frictionlab.tune import knobs_of

EMPS_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "emps"


@pytest.fixture(scope="module")
def emps_dir():
    if not (EMPS_DIR / "DATA_EMPS.mat").is_file():
        pytest.skip(f"EMPS data not found in {EMPS_DIR} (DATA_EMPS.mat)")
    return EMPS_DIR


def test_the_search_is_centred_on_the_rules_gains(emps_dir):
    """The twin's k1 = gtau·kv ≈ 8557 N·s/m lies outside the chapter-scale declared range (1 … 1000)."""
    sc = emps.emps_scenario("pd", emps_dir)
    k = {k.name: k for k in knobs_of(sc, span=emps.TUNE_SPAN)}
    k1 = sc.get("controller.k1")
    assert k1 > 1000
    assert (k["k1"].lo, k["k1"].default, k["k1"].hi) == pytest.approx((k1 / 10, k1, k1 * 10))
    assert k["lambda"].lo == pytest.approx(sc.get("controller.lambda") / 10) and k["k1"].scale == "log"


def test_tuned_study_ranks_at_cached_gains(tmp_path, emps_dir, monkeypatch, capsys):
    calls = []
    real = tuned_mod.tune
    monkeypatch.setattr(tuned_mod, "tune", lambda *a, **k: calls.append(1) or real(*a, **k))
    out = tmp_path / "emps"
    argv = ["study", "emps", "--data", str(emps_dir), "--samples", "0", "--only", "pd", "--tuned", "--trials", "3",
            "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    assert len(calls) == 1
    s = json.loads((out / "emps.json").read_text())
    info = s["tuned"]["designs"]["pd"]
    rule_rms = emps.run_design("pd", emps_dir)["rms_e"]
    assert info["rule_rms_e"] == pytest.approx(rule_rms, rel=1e-12)
    # the rule's gains are trial 0: the tuned nominal rms e is no worse
    assert s["nominal"]["pd"]["rms_e"] <= rule_rms * (1 + 1e-12)
    assert s["controllers"]["pd"]["k1"] == pytest.approx(info["gains"]["controller.k1"])
    assert "**At tuned gains**" in capsys.readouterr().out
    again = emps.tune_designs(["pd"], emps_dir, out, 3)      # a second run reuses the cache
    assert len(calls) == 1
    assert again["pd"]["source"] == "cache" and again["pd"]["gains"] == info["gains"]
