"""Issue 30, family 6: an input out of range is named as such, not reported as a solver failure
("step size underflow … loosen the tolerance" sent the user the wrong way)."""
import pytest

import frictionlab as fl
from frictionlab.cli import main


def _one_line(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err and err.startswith("frictionlab: error:")
    return err


CASES = [
    (["--set", "initial.v=1e300"], "initial.v = 1e+300 m/s", "divergence bound 100000"),
    (["--set", "initial.x=-5e3"], "initial.x = -5000 m", "divergence bound 1000"),
    (["--set", "disturbance.kind=\"constant\"", "--set", "disturbance.amplitude=1e300"],
     "disturbance.amplitude = 1e+300 N", "out of range"),
    (["--set", "disturbance.kind=\"sine\"", "--set", "disturbance.amplitude=-1e200"],
     "disturbance.amplitude = -1e+200 N", "out of range"),
]


@pytest.mark.parametrize("sets, needle, why", CASES)
def test_an_input_out_of_range_names_the_input_not_the_solver(capsys, sets, needle, why):
    assert main(["run", "baseline/pd", "--json", *sets]) == 2
    err = _one_line(capsys)
    assert needle in err and why in err, err
    assert "solver" not in err and "tolerance" not in err, err


def test_sensor_noise_out_of_range_in_the_sampled_loop(capsys):
    assert main(["run", "servo/1khz/pid", "--json", "--set", "sensor.noise_std=1e300"]) == 2
    err = _one_line(capsys)
    assert "sensor.noise_std = 1e+300 m" in err and "out of range" in err, err


def test_the_api_raises_a_config_error_naming_the_input():
    with pytest.raises(fl.ConfigError, match=r"initial\.v = 1e\+300"):
        fl.simulate("baseline/pd", t_end=0.1, **{"initial.v": 1e300})


def test_a_large_but_integrable_input_still_runs():
    # 1e4 N on the 1 kg mass over 1 ms is 10 m/s: far below the bound, the run goes on (and its
    # verdict reports what happened to the tracking)
    res = fl.simulate("baseline/pd", t_end=0.2, **{"disturbance.kind": "constant", "disturbance.amplitude": 1e4})
    assert res.status in ("ok", "unbounded", "saturated")
