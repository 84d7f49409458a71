"""Desired trajectories: the file spline against an analytic trajectory written to a CSV / MAT
file, its smoothing filter, multisine with any number of tones, chirp against scipy — and the
errors for bad data and keys (trajectories.py holds the formulas)."""
import math

import numpy as np
import pytest
import scipy.io
from scipy.signal import chirp as scipy_chirp

import frictionlab as fl
from frictionlab.errors import ConfigError
from frictionlab.scenarios.loader import compile_scenario
from frictionlab.trajectories import desired_grid, spline_block

H = 1e-3   # s, the sample interval of the files below


def xa(t):
    """An analytic trajectory (m) with non-zero derivatives of every order."""
    return 0.05 * np.sin(2 * np.pi * 0.7 * t) + 0.01 * t ** 2 + 0.002 * t ** 3


def va(t):
    return 0.05 * 2 * np.pi * 0.7 * np.cos(2 * np.pi * 0.7 * t) + 0.02 * t + 0.006 * t ** 2


def aa(t):
    return -0.05 * (2 * np.pi * 0.7) ** 2 * np.sin(2 * np.pi * 0.7 * t) + 0.02 + 0.012 * t


def write_csv(path, t, x_mm, tcol="time_s", xcol="pos_mm"):
    with open(path, "w") as fh:
        fh.write(f"{tcol},{xcol}\n")
        for a, b in zip(t, x_mm):
            fh.write(f"{float(a)!r},{float(b)!r}\n")
    return path


def traj_setup(**traj):
    t_end = traj.pop("t_end", 1.0)
    sc = fl.scenario("baseline/pd").with_overrides({"trajectory.kind": traj.pop("kind"), "simulation.t_end": t_end,
                                                    **{f"trajectory.{k}": v for k, v in traj.items()}})
    return compile_scenario(sc)


@pytest.fixture
def analytic_csv(tmp_path):
    t = np.arange(3001) * H + 5.0          # the file's clock starts at 5 s: the trajectory at t = 0
    return write_csv(tmp_path / "ref.csv", t, 1e3 * xa(t - 5.0))


def test_file_spline_derivatives_match_the_analytic_trajectory(analytic_csv):
    s = traj_setup(kind="file", path=str(analytic_csv), time="time_s", position="1e-3*pos_mm", t_end=3.0)
    tm = np.linspace(0.0, 3.0, 2001) + 0.37 * H       # between samples
    tm = tm[tm <= 3.0]
    D = desired_grid(s.traj_kind, s.traj_params, tm)
    assert np.max(np.abs(D[:, 0] - xa(tm))) < 1e-12          # O(h^4): measured 2e-14 m
    assert np.max(np.abs(D[:, 1] - va(tm))) < 1e-9           # O(h^3): measured 8e-11 m/s
    assert np.max(np.abs(D[:, 2] - aa(tm))) < 2e-6           # O(h^2): h^2/12 max|x^(4)| = 1.6e-6 m/s^2
    ts = np.arange(3001) * H                          # at the samples: the recorded values exactly
    np.testing.assert_allclose(desired_grid(s.traj_kind, s.traj_params, ts)[:, 0], xa(ts), rtol=0, atol=1e-15)


def test_file_spline_acceleration_converges_at_order_2():
    errs = []
    for h in (4 * H, 2 * H, H):
        t = np.arange(int(round(3.0 / h)) + 1) * h
        tm = (t[:-1] + 0.5 * h)[(t[:-1] > 0.1) & (t[:-1] < 2.9)]          # mid-intervals, off the ends
        errs.append(np.max(np.abs(desired_grid(5, spline_block(t, xa(t)), tm)[:, 2] - aa(tm))))
    order = np.polyfit(np.log([4, 2, 1]), np.log(errs), 1)[0]
    assert 1.9 < order < 2.1


def test_file_spline_from_mat_equals_csv_and_holds_outside(tmp_path, analytic_csv):
    t = np.arange(3001) * H
    scipy.io.savemat(tmp_path / "ref.mat", {"tt": t[:, None], "q": xa(t)[:, None]})
    a = traj_setup(kind="file", path=str(tmp_path / "ref.mat"), time="tt", position="q")
    b = traj_setup(kind="file", path=str(analytic_csv), time="time_s", position="1e-3*pos_mm")
    tm = np.linspace(0, 3, 777)
    Da, Db = desired_grid(a.traj_kind, a.traj_params, tm), desired_grid(b.traj_kind, b.traj_params, tm)
    # the CSV clock starts at 5 s: t - 5 rounds the times by ~1e-15 s, which ẍ_d sees as ~1e-10
    np.testing.assert_allclose(Da, Db, rtol=0, atol=1e-9)
    np.testing.assert_allclose(Da[:, 0], Db[:, 0], rtol=0, atol=1e-14)
    after = desired_grid(a.traj_kind, a.traj_params, np.array([3.5]))[0]
    assert after[0] == pytest.approx(xa(3.0), abs=1e-15) and after[1] == 0.0 and after[2] == 0.0


def test_file_trajectory_in_the_closed_loop_equals_the_sine(tmp_path):
    t = np.arange(2001) * H
    path = write_csv(tmp_path / "sine.csv", t, 1e3 * 0.5 * np.sin(2 * np.pi * t), "t", "x_mm")
    ov = {"simulation.t_end": 2.0}
    ref = fl.simulate("baseline/pd", **ov)
    res = fl.simulate("baseline/pd", **ov, **{"trajectory.kind": "file", "trajectory.path": str(path),
                                              "trajectory.position": "1e-3*x_mm"})
    assert np.max(np.abs(res["xd"] - ref["xd"])) < 1e-12
    # the spline's ẍ_d is within h^2/12 max|x^(4)| = 6.5e-5 m/s^2 of the sine's; through m_ff ẍ_r
    # that moves x by ~1e-8 m
    assert np.max(np.abs(res["x"] - ref["x"])) < 1e-7
    assert res.metrics["rms_e"] == pytest.approx(ref.metrics["rms_e"], rel=1e-5)


def test_relative_path_resolves_against_the_scenario_folder_and_the_data_env(tmp_path, monkeypatch):
    t = np.arange(100) * H
    d = tmp_path / "data"
    d.mkdir()
    write_csv(d / "r.csv", t, 0.1 * t, "t", "x")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match=r"trajectory\.path = 'r\.csv': file not found.*FRICTIONLAB_DATA"):
        traj_setup(kind="file", path="r.csv", position="x", t_end=0.05)
    monkeypatch.setenv("FRICTIONLAB_DATA", str(d))
    s = traj_setup(kind="file", path="r.csv", position="x", t_end=0.05)
    assert desired_grid(s.traj_kind, s.traj_params, np.array([0.05]))[0, 1] == pytest.approx(0.1, rel=1e-9)
    toml = tmp_path / "sc" / "mine.toml"
    toml.parent.mkdir()
    (toml.parent / "local.csv").write_text((d / "r.csv").read_text())
    toml.write_text('[trajectory]\nkind = "file"\npath = "local.csv"\nposition = "x"\n[simulation]\nt_end = 0.05\n')
    assert fl.scenario(str(toml)).get("trajectory.path") == "local.csv"


def test_smoothing_spline_is_the_stated_low_pass(tmp_path):
    t = np.arange(10001) * H
    for f, gain in ((5.0, 0.5), (1.25, 1 / (1 + 0.25 ** 4)), (20.0, 1 / (1 + 4.0 ** 4))):
        tp = spline_block(t, np.sin(2 * np.pi * f * t), smoothing_hz=5.0)
        mid = t[2000:8000]
        amp = np.max(np.abs(desired_grid(5, tp, mid)[:, 0]))
        assert amp == pytest.approx(gain, rel=0.01, abs=1e-3), f


@pytest.mark.parametrize("content, match", [
    ("t,x\n0,0\n0.001,1\n0.001,2\n0.003,3\n0.004,4\n", r"not strictly increasing at sample 2"),
    ("t,x\n0,0\n0.001,1\n0.002,nan\n0.003,3\n0.004,4\n", r"position has 1 NaN/inf values \(first at sample 2\)"),
    ("t,x\n0,0\n0.001,1\n0.002,2\n", r"at least 4 samples, got 3"),
    ("t,y\n0,0\n0.001,1\n0.002,2\n0.003,3\n", r"missing signal 'x'"),
])
def test_bad_trajectory_files_are_one_line_errors(tmp_path, content, match):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    with pytest.raises(ConfigError, match=r"trajectory\.path") as ei:
        traj_setup(kind="file", path=str(p), position="x", t_end=0.002)
    assert "\n" not in str(ei.value)
    with pytest.raises(ConfigError, match=match):
        traj_setup(kind="file", path=str(p), position="x", t_end=0.002)


def test_horizon_beyond_the_file_and_missing_keys(tmp_path):
    p = write_csv(tmp_path / "r.csv", np.arange(100) * H, np.zeros(100), "t", "x")
    with pytest.raises(ConfigError, match=r"simulation\.t_end = 1\.0 exceeds the span of the trajectory file"):
        traj_setup(kind="file", path=str(p), position="x", t_end=1.0)
    with pytest.raises(ConfigError, match=r"trajectory\.position is required"):
        traj_setup(kind="file", path=str(p), t_end=0.05)
    with pytest.raises(ConfigError, match=r"trajectory\.amplitude"):
        traj_setup(kind="file", path=str(p), position="x", amplitude=1.0, t_end=0.05)


def test_cli_run_with_a_bad_file_exits_2(tmp_path, capsys):
    from frictionlab.cli import main

    p = tmp_path / "bad.csv"
    p.write_text("t,x\n0,0\n0.002,1\n0.001,2\n0.003,3\n")
    assert main(["run", "baseline/pd", "--set", "trajectory.kind=file", "--set", f"trajectory.path={p}",
                 "--set", "trajectory.position=x", "--set", "simulation.t_end=0.002"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "not strictly increasing" in err


# ---------------------------------------------------------------------------- multisine, chirp
def test_multisine_any_number_of_tones():
    A, f, ph = [0.1, 0.02, 0.005], [0.5, 3.0, 11.0], [0.0, 1.0, -0.4]
    s = traj_setup(kind="multisine", amplitudes=A, frequencies_hz=f, phases_rad=ph, offset=0.01)
    t = np.linspace(0, 1, 301)
    w = 2 * np.pi * np.array(f)[:, None]
    arg = w * t + np.array(ph)[:, None]
    a = np.array(A)[:, None]
    D = desired_grid(s.traj_kind, s.traj_params, t)
    np.testing.assert_allclose(D[:, 0], 0.01 + (a * np.sin(arg)).sum(0), atol=1e-15)
    np.testing.assert_allclose(D[:, 1], (a * w * np.cos(arg)).sum(0), atol=1e-13)
    np.testing.assert_allclose(D[:, 2], -(a * w ** 2 * np.sin(arg)).sum(0), atol=1e-11)


def test_multisine_two_tone_keys_equal_the_list_form():
    old = traj_setup(kind="multisine", amplitude=0.3, frequency_hz=1.0, phase_rad=0.2, amplitude2=0.05,
                     frequency2_hz=4.0)
    new = traj_setup(kind="multisine", amplitudes=[0.3, 0.05], frequencies_hz=[1.0, 4.0], phases_rad=[0.2, 0.0])
    t = np.linspace(0, 1, 101)
    np.testing.assert_array_equal(desired_grid(old.traj_kind, old.traj_params, t),
                                  desired_grid(new.traj_kind, new.traj_params, t))
    one = traj_setup(kind="multisine", amplitudes=[0.3], frequencies_hz=[1.0])     # one tone: the list form
    assert desired_grid(one.traj_kind, one.traj_params, np.array([0.25]))[0, 0] == pytest.approx(0.3)
    # the two-tone keys without the second tone are refused (a multisine that silently is a sine)
    with pytest.raises(ConfigError, match=r"trajectory\.amplitude2 is required"):
        traj_setup(kind="multisine", amplitude=0.3, frequency_hz=1.0)


@pytest.mark.parametrize("keys, match", [
    ({"amplitude2": 0.1}, r"trajectory\.amplitude2 = 0\.1 needs trajectory\.frequency2_hz"),
    ({"frequency2_hz": 3.0}, r"trajectory\.frequency2_hz = 3\.0 needs trajectory\.amplitude2"),
    ({"amplitudes": [0.1, 0.2], "frequencies_hz": [1.0]}, r"equal lengths, got 2, 1"),
    ({"amplitudes": [0.1]}, r"trajectory\.frequencies_hz is required"),
    ({"amplitudes": [0.1], "frequencies_hz": [1.0], "amplitude": 0.2}, r"either as lists"),
    ({"amplitudes": [0.1], "frequencies_hz": [-1.0]}, r"frequencies_hz\[0\] must be >= 0"),
])
def test_multisine_errors(keys, match):
    with pytest.raises(ConfigError, match=match):
        traj_setup(kind="multisine", **keys)


@pytest.mark.parametrize("method", ["linear", "logarithmic"])
def test_chirp_matches_scipy_and_its_derivatives(method):
    A, f0, f1, T = 0.02, 0.5, 8.0, 4.0
    s = traj_setup(kind="chirp", amplitude=A, f0_hz=f0, f1_hz=f1, duration_s=T, method=method, t_end=5.0)
    t = np.linspace(0, T, 4001)
    D = desired_grid(s.traj_kind, s.traj_params, t)
    np.testing.assert_allclose(D[:, 0], A * scipy_chirp(t, f0, T, f1, method=method, phi=-90), atol=1e-12)
    h = 1e-6
    for j in (1, 2):
        fd = (desired_grid(s.traj_kind, s.traj_params, t[1:-1] + h)[:, j - 1]
              - desired_grid(s.traj_kind, s.traj_params, t[1:-1] - h)[:, j - 1]) / (2 * h)
        np.testing.assert_allclose(D[1:-1, j], fd, atol=2e-7 * (2 * math.pi * f1) ** j)
    # after T the phase runs on at f1: period 1/f1, continuous at T
    after = desired_grid(s.traj_kind, s.traj_params, np.array([T, T + 1 / f1]))
    assert after[0, 0] == pytest.approx(after[1, 0], abs=1e-12)


def test_chirp_needs_its_band():
    with pytest.raises(ConfigError, match=r"trajectory\.f1_hz is required"):
        traj_setup(kind="chirp", f0_hz=1.0, duration_s=2.0)
    with pytest.raises(ConfigError, match=r"trajectory\.f0_hz must be > 0"):
        traj_setup(kind="chirp", f0_hz=0.0, f1_hz=2.0, duration_s=2.0, method="logarithmic")


@pytest.mark.parametrize("fc, x_scale, match", [
    (1e-100, 1.0, r"smoothing_hz = 1e-100 is out of range .* weight λ .* is inf"),
    (1e300, 1.0, r"smoothing_hz = 1e\+300 is out of range .* weight λ .* is 0\)"),
    (5.0, 1e307, r"smoothing spline with trajectory\.smoothing_hz = 5\.0 cannot be computed"),
])
def test_a_smoothing_cut_off_that_overflows_is_one_line_naming_the_key(fc, x_scale, match):
    """Issue 30, family 2: a cut-off whose weight λ = 1/(h̄ (2π f_c)⁴) overflows, or positions whose
    smoothed coefficients do, were an OverflowError or scipy's "array must not contain infs or NaNs"."""
    t = np.arange(2001) * H
    with pytest.raises(ConfigError, match=match) as ei:
        spline_block(t, x_scale * np.sin(2 * np.pi * t), smoothing_hz=fc)
    assert "Nyquist frequency 500 Hz" in str(ei.value)
