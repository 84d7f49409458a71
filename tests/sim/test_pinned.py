"""Every built-in scenario's numbers are pinned (tests/sim/pinned_metrics.json, T = 10 s).

A change of an interface, a kernel or a stepper that moves rms_e_final or max_abs_e_final of a
built-in scenario by more than 1e-6 relative (for the 10 adaptive continuous-loop scenarios measured
on a second platform: twice their cross-platform spread, ≤ 1.4e-8 m; paper/lugre-1, re-pinned on one
platform since: twice its ``platform_spread``) fails here; an intended change re-pins the file and
explains each difference (the JSON keeps the previous value as ``before_issue9`` where the
generated kernels moved it, with the reason in its ``_doc``).
"""
import json
from pathlib import Path

import pytest

import frictionlab as fl

PINNED = json.loads((Path(__file__).with_name("pinned_metrics.json")).read_text())["scenarios"]


def test_every_builtin_scenario_is_pinned():
    assert sorted(PINNED) == sorted(fl.builtin_names())


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(PINNED))
def test_pinned_metrics(name):
    res = fl.simulate(name)
    alt = PINNED[name].get("second_platform", {})
    given = PINNED[name].get("platform_spread", {})
    for key in ("rms_e_final", "max_abs_e_final"):
        pin = PINNED[name][key]
        # an adaptive continuous-loop run is reproducible bit for bit on one platform only: on a
        # second one (another CPU, libm or numpy) its step sequence changes at the rounding level
        # and the metrics move at the integration-error level; where that spread was measured
        # (second_platform) or estimated (platform_spread, for a pin re-made on one platform since),
        # twice it is allowed (see the JSON's _doc)
        spread = 2.0 * (abs(alt[key] - pin) if key in alt else given.get(key, 0.0))
        assert res.metrics[key] == pytest.approx(pin, rel=1e-6, abs=max(1e-12, spread)), key
