"""Generated closed loops stored on disk (frictionlab.system.stored): a stored loop gives the same
run bit for bit, an edited plugin law is never served from the store, a corrupt entry is rebuilt."""
import numpy as np
import pytest

import frictionlab as fl
from frictionlab import plugins
from frictionlab.system import assemble, stored

LAW = '''
import frictionlab as fl


class CachePD(fl.Controller):
    type = "cache-pd"

    def define(self, b):
        k1 = b.param("k1", 40.0, "N·s/m", positive=True)
        lam = b.param("lambda", 5.0, "1/s", positive=True)
        b.param("m_ff", 0.0, "kg", nonneg=True)        # baseline/pd sets it; this law does not use it
        e, ed, r, xr_dd = b.errors(lam)
        b.output({law})
'''


def _plugin(path, law: str):
    path.write_text(LAW.format(law=law))
    plugins._LOADED.clear()          # the process would otherwise keep the first import of the file
    return plugins.load_object(f"{path}:CachePD", fl.Controller, "test")


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("FRICTIONLAB_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(assemble, "_SYSTEMS", {})
    return tmp_path / "cache" / "systems"


def _run(ctl):
    return fl.simulate("baseline/pd", controller=ctl, t_end=0.5)


def test_a_stored_loop_runs_bit_for_bit_like_a_built_one(store, tmp_path):
    ctl = _plugin(tmp_path / "law.py", "-k1 * r")
    built = _run(ctl)
    assert len(list(store.glob("*.pkl"))) == 1
    assemble._SYSTEMS.clear()                       # a new process: only the disk store remains
    loaded = _run(ctl)
    sysm = next(iter(assemble._SYSTEMS.values()))
    assert sysm.functions is None                   # it came from the store, not from a build
    for ch in ("x", "v", "u"):
        assert np.array_equal(built[ch], loaded[ch]), ch
    assert set(assemble.kernel_functions(sysm)) == set(sysm.kernel_names)   # the C exporter's functions, regenerated on demand


def test_an_edited_plugin_law_is_built_again_not_served_stale(store, tmp_path):
    path = tmp_path / "law.py"
    a = _run(_plugin(path, "-k1 * r"))
    assemble._SYSTEMS.clear()
    b = _run(_plugin(path, "-2 * k1 * r"))          # same file, same class, same parameters: a new law
    assert len(list(store.glob("*.pkl"))) == 2
    lam, k1 = (a.info["controller_params"][k] for k in ("lambda", "k1"))   # baseline/pd's values
    for res, gain in ((a, k1), (b, 2 * k1)):        # u(t) is the law of that file on the recorded errors
        r = res["ed"] + lam * res["e"]
        np.testing.assert_allclose(res["u"], -gain * r, rtol=1e-12, atol=1e-12)
    assert not np.allclose(a["x"], b["x"])


def test_a_corrupt_entry_is_rebuilt(store, tmp_path):
    ctl = _plugin(tmp_path / "law.py", "-k1 * r")
    first = _run(ctl)
    (entry,) = store.glob("*.pkl")
    entry.write_bytes(b"not a pickle")
    assemble._SYSTEMS.clear()
    again = _run(ctl)
    assert np.array_equal(first["x"], again["x"])
    assert next(iter(assemble._SYSTEMS.values())).functions is not None   # built, not loaded
    assert stored.load(entry.stem) is not None                           # and stored again
