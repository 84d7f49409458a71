"""Sampled-data identification: the half-sample alignment of a held force (``hold="zoh"``), when
``auto`` chooses it, and its coverage on logs of the sampled loop itself (docs/guide/identify.md,
"Sampled-data identification")."""
import json
import warnings

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.errors import ConfigError, DataError, ParameterError
from frictionlab.identify import IdimOptions, Measurement, idim_ls, load_measurement
from frictionlab.identify.idim import hold_aligned, resolve_hold

#: the known plant of the sampled-loop logs: kg, N·s/m, N (issue 27)
PLANT = {"M": 3.0, "Fv": 5.0, "Fc": 2.0}
#: the seeds of sensor noise (and with it the quantization pattern) of the coverage test
SEEDS = range(50)


def loop_scenario(seed: int, noise_std: float = 5e-6, resolution: float = 1e-6, offset: float = 0.0) -> dict:
    """A 1 kHz digital servo (PD on the backward-difference velocity of a quantized, noisy
    encoder) tracking 0.5 sin 2πt m on m = 3 kg with Coulomb + viscous friction (fc = 2 N,
    fv = 5 N·s/m; sticking below fc) and a constant force −offset (N)."""
    d = {"plant": {"m": PLANT["M"]},
         "friction": {"model": "stiction", "fs": PLANT["Fc"], "fc": PLANT["Fc"], "fv": PLANT["Fv"]},
         "trajectory": {"kind": "sine", "amplitude": 0.5, "frequency_hz": 1.0},
         "controller": {"type": "pd", "lambda": 20.0, "k1": 100.0, "m_ff": PLANT["M"]},
         "simulation": {"t_end": 10.0, "loop": "sampled", "Ts": 1e-3, "dt_out": 1e-3},
         "sensor": {"resolution": resolution, "noise_std": noise_std, "seed": seed, "velocity": "difference"}}
    if offset:
        d["disturbance"] = {"kind": "constant", "amplitude": -offset}
    return d


def loop_log(seed: int, **kw) -> Measurement:
    """The drive's log of one run: time (s), the encoder reading x_meas (m), the applied u_k (N)."""
    r = fl.simulate(fl.Scenario(f"loop-{seed}", loop_scenario(seed, **kw)))
    return Measurement(r.t, r.channels["x_meas"], r.channels["u"], source=f"loop-{seed}")


def test_half_sample_average_is_exact_for_a_held_force_on_a_mass():
    # a mass under u_k held over each period, stepped exactly: x_k+1 = x_k + T v_k + T² u_k/(2m)
    T, m, n = 1e-3, 3.0, 400
    u = np.random.default_rng(0).normal(0.0, 10.0, n)
    x, v = np.zeros(n), np.zeros(n)
    for k in range(n - 1):
        x[k + 1] = x[k] + T * v[k] + T * T * u[k] / (2 * m)
        v[k + 1] = v[k] + T * u[k] / m
    d2 = (x[2:] - 2 * x[1:-1] + x[:-2]) / T ** 2
    ubar = hold_aligned(u)[1:-1]
    assert np.max(np.abs(m * d2 - ubar)) < 1e-9 * np.max(np.abs(u))
    # the force at the sample instant is off by half the jump of u: what biases the plain regression
    assert np.max(np.abs(m * d2 - u[1:-1])) > 5.0


def test_auto_chooses_zoh_for_a_sample_clock_none_for_a_jittery_log_or_the_declared_hold():
    t = np.arange(2000) * 1e-3
    q, f = np.sin(t), np.cos(3 * t)
    assert resolve_hold(Measurement(t, q, f)) == ("zoh", "auto: uniformly sampled log")
    jitter = t + np.random.default_rng(1).uniform(-2e-6, 2e-6, t.size)       # ±0.2 % of the period
    assert resolve_hold(Measurement(jitter, q, f))[0] == "none"
    assert resolve_hold(Measurement(t, q, f, hold="none")) == ("none", "auto: declared by the measurement")
    assert resolve_hold(Measurement(t, q, f), "none") == ("none", "as asked")
    assert resolve_hold(Measurement(t, q, f, hold="none"), "zoh")[0] == "zoh"
    with pytest.raises(ParameterError, match="hold must be one of auto, zoh, none"):
        IdimOptions(hold="foh")
    with pytest.raises(DataError, match="hold must be one of zoh, none"):
        Measurement(t, q, f, hold="held")
    with pytest.raises(ConfigError, match="hold applies to the sliding methods"):
        fl.identify(Measurement(t, q, f), method="presliding", hold="zoh")


@pytest.fixture(scope="module")
def coverage():
    """(estimate − truth, std) of M, Fv, Fc over the 50 seeds, for hold none and zoh (one run each)."""
    out = {"none": [], "zoh": []}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for seed in SEEDS:
            meas = loop_log(seed)
            for hold in out:
                r = idim_ls(meas, options=IdimOptions(hold=hold))
                p, s = r.parameters, r.std_dict
                out[hold].append([(p[k] - PLANT[k], s[k]) for k in ("M", "Fv", "Fc")])
    return {h: np.array(v) for h, v in out.items()}


def test_zoh_intervals_cover_the_known_plant_on_sampled_loop_logs(coverage):
    # 50 seeds of 5 µm noise on a 1 µm encoder; the table in docs/guide/identify.md
    err, std = coverage["zoh"][..., 0], coverage["zoh"][..., 1]
    covered = np.mean(np.abs(err) <= 2.0 * std, axis=0)          # t(0.975, ≈480) = 1.965
    assert np.all(covered >= 0.90), covered                      # measured 0.94, 1.00, 0.96
    bias = 100 * err.mean(axis=0) / np.array([3.0, 5.0, 2.0])
    assert abs(bias[0]) < 0.005 and abs(bias[1]) < 0.05 and abs(bias[2]) < 0.3, bias   # −0.0003, +0.017, −0.11 %


def test_the_plain_regression_on_the_same_logs_is_biased_outside_its_intervals(coverage):
    err, std = coverage["none"][..., 0], coverage["none"][..., 1]
    bias = 100 * err.mean(axis=0) / np.array([3.0, 5.0, 2.0])
    # u_k acts half a sample after t_k: M + (T/2) Fv and Fv − (T/2) M ω² (ω = 2π rad/s), −1.2 %
    assert bias[0] == pytest.approx(100 * 5e-4 * 5.0 / 3.0, rel=0.2)               # +0.094 %
    assert bias[1] == pytest.approx(-100 * 5e-4 * 3.0 * (2 * np.pi) ** 2 / 5.0, rel=0.2)   # −1.33 %
    assert np.mean(np.abs(err[:, 1]) <= 2.0 * std[:, 1]) == 0.0


def test_emps_keeps_its_published_numbers_and_zoh_is_an_option(emps_paths):
    meas = load_measurement(emps_paths[0], preset="emps")
    auto = idim_ls(meas)
    assert meas.hold == "none" and auto.hold == "none" and auto.parameters["Fv"] == pytest.approx(203.056, rel=1e-5)
    zoh = idim_ls(meas, options=IdimOptions(hold="zoh")).parameters
    # half a sample moves Fv by +2.2 %, Fc by −1.6 %, M by −0.16 % (docs: the residual does not decide)
    assert zoh["M"] == pytest.approx(94.933, rel=1e-4)
    assert zoh["Fv"] == pytest.approx(207.469, rel=1e-4)
    assert zoh["Fc"] == pytest.approx(20.0994, rel=1e-4)
    assert zoh["offset"] == pytest.approx(-3.1800, rel=1e-3)


def test_cli_says_which_hold_it_used(tmp_path, capsys):
    meas = loop_log(3)
    path = tmp_path / "log.csv"
    np.savetxt(path, np.column_stack([meas.t, meas.q, meas.force]), delimiter=",", header="t,q,force", comments="")
    assert main(["identify", str(path)]) == 0
    out = capsys.readouterr().out
    assert "hold zoh (auto: uniformly sampled log)" in out
    assert main(["identify", str(path), "--hold", "none", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["hold"] == "none" and s["options"]["hold"] == "none"
    assert s["parameters"]["Fv"] == pytest.approx(4.934, abs=0.01)        # the plain regression's −1.3 %
    assert main(["identify", str(path), "--method", "presliding", "--hold", "zoh"]) == 2
    assert "--hold applies to the sliding methods" in capsys.readouterr().err
