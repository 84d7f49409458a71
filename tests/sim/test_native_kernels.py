"""Kernels built by the system's C compiler (frictionlab.symbolic.native) give the numba kernels'
runs bit for bit — continuous and sampled loops, events, sliding, a GMS plant, trajectories from
a file and from a chirp, disturbances — and the numba kernels stand in whenever the library is
missing, the compiler is absent or rejects the code."""
from pathlib import Path

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.sim import simulate as full
from frictionlab.symbolic import native, nativelib
from frictionlab.system import assemble

EMPS_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "emps"
needs_cc = pytest.mark.skipif(native.find_cc() is None, reason="no C compiler on PATH (cc, gcc, clang or $CC)")

CASES = [
    ("paper/lugre-1", {"t_end": 1.0}),
    ("paper/nn-lip", {"t_end": 0.5}),
    ("paper/lugre-1", {"t_end": 0.5, "friction.model": "gms"}),
    ("servo/1khz/lip-3", {"t_end": 0.5}),
    ("emps/lip-1", {"t_end": 1.0}),
    ("baseline/pd", {"t_end": 0.5, "trajectory.kind": "chirp", "trajectory.amplitude": 0.05,
                     "trajectory.f0_hz": 0.5, "trajectory.f1_hz": 4.0, "trajectory.duration_s": 0.5,
                     "disturbance.kind": "sine", "disturbance.amplitude": 0.3, "disturbance.frequency_hz": 3.0}),
]


def _channels(name, over):
    r = fl.simulate(name, **over)
    return {k: np.asarray(v) for k, v in r.channels.items()}, r


@needs_cc
@pytest.mark.parametrize("name,over", CASES, ids=[c[0] + ("+" + next(iter(c[1])) if len(c[1]) > 1 else "")
                                                   for c in CASES])
def test_native_kernels_run_bit_for_bit_like_numba(name, over, monkeypatch):
    if name.startswith("emps/"):
        if not (EMPS_DIR / "DATA_EMPS.mat").is_file():
            pytest.skip(f"EMPS data not found in {EMPS_DIR} (DATA_EMPS.mat)")
        monkeypatch.setenv("FRICTIONLAB_DATA", str(EMPS_DIR))
    monkeypatch.setenv("FRICTIONLAB_KERNELS", "auto")
    a, ra = _channels(name, over)
    sysm = [s for s in assemble._SYSTEMS.values() if s.native is not None]
    assert sysm and native.load(sysm[-1].native) is not None      # the library was built and is used
    monkeypatch.setenv("FRICTIONLAB_KERNELS", "numba")
    b, rb = _channels(name, over)
    assert ra.status == rb.status
    assert set(a) == set(b)
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=True), k


def _fresh(tmp_path, monkeypatch):
    monkeypatch.setenv("FRICTIONLAB_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(assemble, "_SYSTEMS", {})
    monkeypatch.setattr(nativelib, "_LIBS", {})


def test_without_a_compiler_the_numba_kernels_run(tmp_path, monkeypatch):
    ref = fl.simulate("baseline/pd", t_end=0.3)["x"]
    _fresh(tmp_path, monkeypatch)
    monkeypatch.setattr(native, "find_cc", lambda: None)
    r = fl.simulate("baseline/pd", t_end=0.3)
    sysm = next(iter(assemble._SYSTEMS.values()))
    assert sysm.native is None
    assert not list((tmp_path / "cache").rglob("flnat_*.so"))
    assert np.array_equal(r["x"], ref)


@needs_cc
def test_code_the_compiler_rejects_falls_back(tmp_path, monkeypatch):
    ref = fl.simulate("baseline/pd", t_end=0.3)["x"]
    _fresh(tmp_path, monkeypatch)
    monkeypatch.setattr(native, "source", lambda *a, **k: "this is not C;\n")
    name = native.build([], None)
    assert name is not None and native.load(name) is None        # compiled beside, rejected, not loaded
    r = fl.simulate("baseline/pd", t_end=0.3)
    sysm = next(iter(assemble._SYSTEMS.values()))
    assert native.load(sysm.native) is None
    assert not list((tmp_path / "cache").rglob("flnat_*"))       # no library, no temporary folder left
    assert np.array_equal(r["x"], ref)


@needs_cc
def test_a_deleted_library_is_replaced_by_numba_not_an_error(tmp_path, monkeypatch):
    _fresh(tmp_path, monkeypatch)
    ref = fl.simulate("baseline/pd", t_end=0.3)["x"]
    libs = list((tmp_path / "cache").rglob("flnat_*.so"))
    assert len(libs) == 1
    libs[0].unlink()
    monkeypatch.setattr(assemble, "_SYSTEMS", {})             # a new process: the stored record names it
    monkeypatch.setattr(nativelib, "_LIBS", {})
    r = fl.simulate("baseline/pd", t_end=0.3)                  # the warm path (frictionlab.sim.warm)
    assert assemble._SYSTEMS == {} and nativelib._LIBS == {}   # no library loaded: numba's kernels ran
    assert np.array_equal(r["x"], ref)
    r = full.simulate("baseline/pd", t_end=0.3)                # the full path reads the same record
    assert next(iter(assemble._SYSTEMS.values())).native is not None and nativelib._LIBS == {}
    assert np.array_equal(r["x"], ref)


def test_the_library_name_is_the_hash_of_its_text():
    class F:
        def __init__(self, name, body):
            self.name, self.body, self.loads, self.prelude = name, body, [], ""

        def _used_symbols(self):
            return set()

        def _render(self, printer, lang):
            return [f"out[0] = {self.body};"]

    a = native.source([F("k", "1.0")], None)
    b = native.source([F("k", "2.0")], None)
    assert a != b and "out[0] = 1.0;" in a and "out[0] = 2.0;" in b


def test_max_and_min_select_like_numba():
    """numba's max(a, b, c) reduces left to right keeping the accumulator unless the next is
    greater; the C nests fl_max2 over the same argument order (the numba printer's)."""
    import sympy as sp

    from frictionlab.symbolic.codegen import NumbaPrinter

    x, y = sp.symbols("x y", real=True)
    e = sp.Max(x, y, 1, evaluate=False)
    a, b, c = (NumbaPrinter().doprint(q) for q in e.args)
    assert NumbaPrinter().doprint(e) == f"max({a}, {b}, {c})"
    assert native.NativePrinter().doprint(e) == f"fl_max2(fl_max2({a}, {b}), {c})"
    assert native.NativePrinter().doprint(sp.Min(x, y, evaluate=False)).startswith("fl_min2(")
    assert "static inline double fl_max2(double a, double b) { return b > a ? b : a; }" in native._HEAD.replace("{{", "{").replace("}}", "}")
