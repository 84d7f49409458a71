"""Loaders: presets, expressions, and one DataError line for every kind of bad file."""
import numpy as np
import pytest
import scipy.io

from frictionlab.errors import DataError
from frictionlab.identify import load_measurement
from frictionlab.identify.data import evaluate


def _mat(path, **kw):
    scipy.io.savemat(path, {k: np.asarray(v, dtype=float).reshape(-1, 1) for k, v in kw.items()})
    return path


def _good(n=200):
    t = np.arange(n) * 1e-3
    return dict(t=t, qm=np.sin(t), vir=np.cos(t), gtau=np.array([2.0]))


def test_emps_preset_maps_force_as_gain_times_vir(emps_paths):
    m = load_measurement(emps_paths[0], preset="emps")
    assert len(m) == 24841
    assert m.dt == pytest.approx(1e-3, rel=1e-6)
    np.testing.assert_allclose(m.force, m.scalar("gtau") * m.signal("vir"))
    assert m.scalar("kp") == pytest.approx(160.18) and m.scalar("kv") == pytest.approx(243.45)


def test_csv_with_expression_mapping(tmp_path):
    t = np.arange(100) * 0.01
    p = tmp_path / "run.csv"
    p.write_text("time,pos,current\n" + "\n".join(f"{a},{b},{c}" for a, b, c in zip(t, t ** 2, np.sin(t))))
    m = load_measurement(p, mapping={"t": "time", "q": "pos", "force": "-0.5*current"})
    np.testing.assert_allclose(m.force, -0.5 * np.sin(t))
    np.testing.assert_allclose(m.q, t ** 2)


@pytest.mark.parametrize(
    "case, message",
    [
        ("missing", "missing signal 'vir'"),
        ("length", "has 150 samples"),
        ("nonmonotonic", "not strictly increasing"),
        ("nonuniform", "not uniformly sampled"),
        ("nan", "NaN/inf"),
    ],
)
def test_bad_mat_contents(tmp_path, case, message):
    d = _good()
    if case == "missing":
        d.pop("vir")
    elif case == "length":
        d["vir"] = d["vir"][:150]
    elif case == "nonmonotonic":
        d["t"] = d["t"].copy()
        d["t"][50] = d["t"][48]
    elif case == "nonuniform":
        d["t"] = d["t"].copy()
        d["t"][100:] += 5e-4
    elif case == "nan":
        d["qm"] = d["qm"].copy()
        d["qm"][7] = np.nan
    p = _mat(tmp_path / f"{case}.mat", **d)
    with pytest.raises(DataError) as e:
        load_measurement(p, preset="emps")
    msg = str(e.value)
    assert message in msg and str(p) in msg and "\n" not in msg


@pytest.mark.parametrize(
    "name, content, message",
    [
        ("corrupt.mat", b"MATLAB 5.0 MAT-file garbage" + bytes(range(256)) * 3, "cannot read MAT file"),
        ("empty.mat", b"", "cannot read MAT file"),
        ("empty.csv", b"", "cannot read CSV file"),
        ("binary.csv", bytes(range(256)) * 4, "cannot read CSV file"),
        ("data.xyz", b"1,2,3", "unknown data format"),
    ],
)
def test_unreadable_files(tmp_path, name, content, message):
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(DataError) as e:
        load_measurement(p, preset="emps")
    assert message in str(e.value) and str(p) in str(e.value) and "\n" not in str(e.value)


def test_missing_file_and_text_column(tmp_path):
    with pytest.raises(DataError, match="no such file"):
        load_measurement(tmp_path / "none.mat")
    p = tmp_path / "text.csv"
    p.write_text("t,q,force\n" + "\n".join(f"{i * 0.01},{i},{'x' if i == 3 else i}" for i in range(40)))
    with pytest.raises(DataError, match="column 'force' is not numeric"):
        load_measurement(p)
    p2 = tmp_path / "nan.csv"
    p2.write_text("t,q,force\n" + "\n".join(f"{i * 0.01},{i},{'' if i == 3 else i}" for i in range(40)))
    with pytest.raises(DataError, match=r"signal 'force' has 1 NaN/inf values \(first at sample 3\)"):
        load_measurement(p2)


def test_unknown_preset_key_and_bad_expression():
    with pytest.raises(DataError, match="unknown data preset"):
        load_measurement("x.mat", preset="nope")
    with pytest.raises(DataError, match="unknown mapping key"):
        load_measurement("x.mat", mapping={"pos": "q"})
    with pytest.raises(DataError, match="cannot parse factor"):
        evaluate("a+b", {"a": np.ones(3)})


@pytest.mark.parametrize("method", ["idim-ls", "stribeck", "lugre"])
def test_a_log_whose_time_span_is_tiny_is_one_line_naming_the_file(tmp_path, capsys, method):
    """Issue 30, family 2: samples 1 ps apart (a time column in the wrong unit) made the 50 Hz
    low-pass singular and identify ended in numpy's LinAlgError traceback."""
    from frictionlab.cli import main

    t = np.arange(5000) * 1e-12
    p = tmp_path / "ps.csv"
    q, f = 1e-3 * np.sin(2 * np.pi * t / t[-1]), np.cos(2 * np.pi * t / t[-1])
    p.write_text("t,q,force\n" + "".join(f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(*map(np.ndarray.tolist, (t, q, f)))))
    assert main(["identify", str(p), "--method", method]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert "ps.csv" in err and "samples 1e-12 s apart" in err and "in seconds" in err, err
