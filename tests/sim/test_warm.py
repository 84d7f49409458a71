"""A scenario validated and run before is read back and run without sympy (frictionlab.sim.warm):
the same numbers bit for bit, never a stale record, and the full path whenever in doubt."""
import json
import pickle

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.scenarios.loader import scenario
from frictionlab.sim import simulate as full, warm
from frictionlab.system import stored

from ..fresh_python import run_fresh

TIMING = {"wall_time_s", "compile_time_s"}


@pytest.fixture
def records():
    """The test's own folder of records (tests/conftest.py; the generated loops stay in the
    session's cache)."""
    return warm._folder()


def _assert_same(a, b):
    assert set(a.channels) == set(b.channels)
    for k in a.channels:
        assert np.array_equal(a.channels[k], b.channels[k]), k
    assert {k: v for k, v in a.metrics.items() if k not in TIMING} == {k: v for k, v in b.metrics.items() if k not in TIMING}
    assert {k: v for k, v in a.info.items() if k not in TIMING} == {k: v for k, v in b.info.items() if k not in TIMING}


@pytest.mark.parametrize("name, t_end", [
    ("paper/lugre-1", 1.0),            # continuous, Radau with stick/slip events
    ("paper/lugre-2", 1.0),            # RBF centres as list options, derived channels W_norm and delta
    ("paper/lip-1", 1.0),              # a sgn law: Filippov sliding
    ("baseline/dob", 1.0),             # the observer's derived d_hat
    ("servo/1khz/nn-lip", 0.5),        # the sampled chain with quantisation, RBF weights
    ("servo/10khz/pid-aw", 0.5),       # saturation and anti-windup in the sampled loop
])
def test_a_stored_scenario_runs_bit_for_bit_like_the_full_path(records, name, t_end):
    ov = {"simulation.t_end": t_end}
    assert warm.simulate(name, ov) is None                        # not run before: the full path
    first = full.simulate(name, **{"simulation.t_end": t_end})
    assert len(list(records.glob("*.pkl"))) == 1
    again = warm.simulate(name, ov)
    assert again is not None
    _assert_same(first, again)
    assert fl.simulate(name, **{"simulation.t_end": t_end}).metrics["rms_e"] == first.metrics["rms_e"]


def test_a_record_is_never_stale(records, tmp_path, monkeypatch):
    full.simulate("baseline/pd", t_end=0.5)
    assert warm.simulate("baseline/pd", {"simulation.t_end": 0.5}) is not None
    # another value is another scenario: not stored yet
    assert warm.simulate("baseline/pd", {"simulation.t_end": 0.5, "controller.k1": 41.0}) is None
    # a changed file of frictionlab changes every key
    with monkeypatch.context() as m:
        m.setattr(stored, "_CODE_HASH", ["another version of the package"])
        assert warm.simulate("baseline/pd", {"simulation.t_end": 0.5}) is None
    # a scenario file edited in place: its content is the key
    path = tmp_path / "mine.toml"
    path.write_text(scenario("baseline/pd").to_toml() + "\n")
    base = full.simulate(str(path), t_end=0.5)
    assert warm.simulate(str(path), {"simulation.t_end": 0.5}) is not None
    path.write_text(scenario("baseline/pd").with_overrides({"controller.k1": 20.0}).to_toml() + "\n")
    assert warm.simulate(str(path), {"simulation.t_end": 0.5}) is None
    edited = full.simulate(str(path), t_end=0.5)
    assert edited.metrics["rms_e"] != base.metrics["rms_e"]
    assert warm.simulate(str(path), {"simulation.t_end": 0.5}).metrics["rms_e"] == edited.metrics["rms_e"]


def test_scenarios_that_read_other_files_are_never_stored(records, tmp_path):
    law = tmp_path / "law.py"
    law.write_text("import frictionlab as fl\n\n\nclass P(fl.Controller):\n    type = 'p'\n\n"
                   "    def define(self, b):\n        k1 = b.param('k1', 40.0, 'N·s/m', positive=True)\n"
                   "        lam = b.param('lambda', 5.0, '1/s', positive=True)\n        b.param('m_ff', 0.0, 'kg')\n"
                   "        e, ed, r, xr_dd = b.errors(lam)\n        b.output(-k1 * r)\n")
    ov = {"controller.type": f"{law}:P", "simulation.t_end": 0.3}
    assert not warm.storable(scenario("baseline/pd").with_overrides(ov).data)
    full.simulate("baseline/pd", **ov)
    assert list(records.glob("*.pkl")) == [] and warm.simulate("baseline/pd", ov) is None
    assert not warm.storable({"trajectory": {"kind": "file", "path": "DATA_EMPS.mat"}})
    assert not warm.storable({"friction": {"from": "axis.toml"}})
    assert warm.storable({"meta": {"description": "a sentence. With dots: and colons"}, "plant": {"m": 1.0}})


def test_a_corrupt_or_orphaned_record_takes_the_full_path(records, monkeypatch):
    res = full.simulate("baseline/pd", t_end=0.4)
    (rec,) = records.glob("*.pkl")
    rec.write_bytes(b"not a pickle")
    assert warm.simulate("baseline/pd", {"simulation.t_end": 0.4}) is None
    monkeypatch.setattr(warm, "_REMEMBERED", [])
    _assert_same(res, full.simulate("baseline/pd", t_end=0.4))                # and written again
    assert warm.simulate("baseline/pd", {"simulation.t_end": 0.4}) is not None
    monkeypatch.setattr(stored, "load", lambda k: None)                      # its loop gone from the store
    assert warm.simulate("baseline/pd", {"simulation.t_end": 0.4}) is None


def test_a_setup_that_cannot_be_stored_leaves_the_run_and_no_file(records, monkeypatch):
    """A record that cannot be written (here pickle refuses it) is skipped: the run returns its
    numbers, no record and no temporary file are left, and the next run takes the full path."""
    def refuse(*a, **k):
        raise pickle.PicklingError("cannot pickle this setup")

    ref = full.simulate("baseline/pd", t_end=0.3)
    for f in records.iterdir():
        f.unlink()
    monkeypatch.setattr(warm, "_REMEMBERED", [])
    monkeypatch.setattr(warm.pickle, "dump", refuse)
    res = full.simulate("baseline/pd", t_end=0.3)
    _assert_same(ref, res)
    assert list(records.iterdir()) == []
    assert warm.simulate("baseline/pd", {"simulation.t_end": 0.3}) is None


def test_a_process_writes_at_most_MAX_REMEMBERED_records(records, monkeypatch):
    monkeypatch.setattr(warm, "MAX_REMEMBERED", 2)
    for k1 in (40.0, 41.0, 42.0):
        full.simulate("baseline/pd", t_end=0.2, **{"controller.k1": k1})
    assert len(list(records.glob("*.pkl"))) == 2


def test_the_folder_keeps_at_most_MAX_RECORDS_the_latest_written(records, monkeypatch):
    monkeypatch.setattr(warm, "MAX_RECORDS", 8)
    for i in range(8):
        (records / f"old{i}.pkl").write_bytes(b"x")
    full.simulate("baseline/pd", t_end=0.2, **{"controller.k1": 43.0})       # the 9th: 3 oldest go
    left = sorted(f.stem for f in records.glob("*.pkl"))
    assert len(left) == 6 and warm.simulate("baseline/pd", {"simulation.t_end": 0.2, "controller.k1": 43.0}) is not None


def test_a_run_of_a_stored_scenario_imports_no_sympy(records):
    """The CLI and fl.simulate of a scenario run before: no sympy, and the first run's numbers."""
    ov = {"simulation.t_end": 0.6, "controller.k1": 37.5}
    first = full.simulate("baseline/pd", **ov)
    code = ("import sys, io, json, contextlib, pathlib\nimport frictionlab as fl\nfrom frictionlab.cli import main\n"
            f"from frictionlab.sim import warm\nwarm._folder = lambda: pathlib.Path({str(records)!r})\n"
            "buf = io.StringIO()\nwith contextlib.redirect_stdout(buf):\n"
            "    rc = main(['run', 'baseline/pd', '--set', 'simulation.t_end=0.6', '--set', 'controller.k1=37.5', '--json'])\n"
            "api = fl.simulate('baseline/pd', **{'simulation.t_end': 0.6, 'controller.k1': 37.5})\n"
            "print(json.dumps({'rc': rc, 'cli': json.loads(buf.getvalue()), 'api': api.metrics['rms_e'], "
            "'sympy': 'sympy' in sys.modules}))")
    got = json.loads(run_fresh(code, timeout=600).strip().splitlines()[-1])
    assert got["rc"] == 0 and got["sympy"] is False
    assert got["api"] == first.metrics["rms_e"]
    for k, v in first.metrics.items():
        if k not in TIMING:
            assert got["cli"][k] == v, k
