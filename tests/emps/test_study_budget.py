"""Issue 30, family 4: a Monte Carlo of thousands of plants is refused up front with its time and memory
(unless forced), and what the study keeps per run is a row of metrics (docs/engine.md, "Runaway work")."""
import time

import numpy as np
import pytest

from frictionlab.errors import ConfigError
from frictionlab.scenarios.loader import compile_scenario
from frictionlab.sim import budget
from frictionlab.study import emps

#: the rows of monte_carlo(["pd", "lip-1"], 3, 7) and the nominal lip-1 run on main at 097053c (before
#: the refusal and the bounded pool): (design, sample, rms_e, max_abs_e, tv_u), (rms_e, rms_u)
BEFORE = {
    "mc": [
        ["pd", 0, "3.0890481364899124e-05", "4.138315023214864e-05", "53005.705441726015"],
        ["pd", 1, "3.158215594438099e-05", "5.3685638758821375e-05", "55837.838449648116"],
        ["pd", 2, "2.7544946277007204e-05", "4.4453533817996604e-05", "54862.68527842975"],
        ["lip-1", 0, "3.701761058782619e-06", "1.1242456678769303e-05", "248316.2361017011"],
        ["lip-1", 1, "3.5726338103300476e-06", "1.4164801179661346e-05", "272418.2540026756"],
        ["lip-1", 2, "2.240484603832706e-06", "1.1551478811655524e-05", "306141.9444529281"],
    ],
    "nominal": ["2.3411817703738175e-06", "55.26832152212963"],
}


def test_the_estimate_counts_the_runs_and_scales_with_the_samples(emps_dir):
    per = budget.estimate(compile_scenario(emps.emps_scenario("pd", emps_dir))).seconds
    grid = budget.estimate(compile_scenario(emps.emps_scenario("pd", emps_dir))).memory_bytes
    e = emps.estimate(["pd"], 100, 1, None, emps_dir)
    assert e["runs"] == 101 and e["seconds"] == pytest.approx(101 * per)
    assert e["memory_bytes"] == pytest.approx(emps.PROCESS_BYTES + grid + 101 * emps.ROW_BYTES)
    two = emps.estimate(["pd"], 100, 2, None, emps_dir)        # the samples on two workers, two processes more
    assert two["seconds"] == pytest.approx(per * (1 + 100 / 2))
    assert two["memory_bytes"] == pytest.approx(emps.PROCESS_BYTES + 2 * emps.WORKER_BYTES + 2 * grid + 101 * emps.ROW_BYTES)
    # 14 designs × 5001 runs: hours on one worker (about 1.65 s per sample of all designs measured)
    big = emps.estimate(list(emps.DESIGNS), 5000, 1, None, emps_dir)
    assert big["runs"] == 70_014 and 3600 < big["seconds"] < 4 * 3600


def test_cli_refuses_thousands_of_samples_in_one_line_before_any_work(emps_dir, tmp_path, err):
    out = tmp_path / "emps"
    t0 = time.perf_counter()
    line = err(["study", "emps", "--data", emps_dir, "--samples", 5000, "--out", out, "--no-progress"],
               "study emps: 70,014 runs", "14 designs × (1 + 5,000 samples)", "2.2 h", "memory ≈", "longer than 30 min",
               "--force")
    assert time.perf_counter() - t0 < 10.0 and not out.exists(), line
    # with --tuned: 30 tuning trials and the rule's run more per design
    err(["study", "emps", "--data", emps_dir, "--samples", 20000, "--tuned", "--only", "pd", "lip-1", "--out", out],
        "40,064 runs", "+ tuning")


def test_the_api_refuses_and_force_runs_it_with_the_numbers_of_before(emps_dir, tmp_path):
    with pytest.raises(ConfigError, match=r"study emps: 70,014 runs .* --force"):
        emps.run_study(None, emps_dir, n=5000)
    old = budget.REFUSE_SECONDS
    try:
        budget.REFUSE_SECONDS = 1e-3                 # make a 3-sample study "too long"
        with pytest.raises(ConfigError, match="2 designs × \\(1 \\+ 3 samples\\)"):
            emps.run_study(None, emps_dir, n=3, seed=7, designs=["pd", "lip-1"])
        s = emps.run_study(None, emps_dir, n=3, seed=7, designs=["pd", "lip-1"], force=True, jobs=2)
    finally:
        budget.REFUSE_SECONDS = old
    got = [[r["design"], r["sample"], repr(r["rms_e"]), repr(r["max_abs_e"]), repr(r["tv_u"])] for r in s["monte_carlo"]]
    assert got == BEFORE["mc"]
    assert [repr(s["nominal"]["lip-1"]["rms_e"]), repr(s["nominal"]["lip-1"]["rms_u"])] == BEFORE["nominal"]


def test_a_monte_carlo_row_holds_metrics_only(emps_dir):
    row = emps.run_design("pd", emps_dir, emps.draw_factors(1, 0)[0])
    assert row["status"] == "ok" and np.isfinite(row["rms_e"])
    assert all(isinstance(v, (str, int, float)) for v in row.values()), row
    assert all(len(v) <= 200 for v in row.values() if isinstance(v, str))
