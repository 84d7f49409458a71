"""The C export's two forms (reference input / compiled) and two precisions (double / float):
compiled with ``-std=c99 -Wall -Wextra -Werror`` (single precision also with -Wdouble-promotion
-Wfloat-conversion: no double arithmetic left), and the single-precision controller in closed
loop against the simulated plant (frictionlab.export.loop), compared with the double one.

The harness is checked first: the double C in the loop is the simulation, bit for bit.  The
float loop's departure is then measured per design against its tolerance (FloatCheck: 10 times
what rounding the interface and the stored memory alone to float costs, at least 10 u max|u| and
10 u max|x|); the designs' verdicts are the table of docs/guide/export.md.
"""
import re
import subprocess

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.export import export_c, generate_c
from frictionlab.export.build import find_cc
from frictionlab.export.c import CFLAGS
from frictionlab.export.loop import U32, build_library, float_check, run_c_loop
from frictionlab.scenarios.loader import compile_scenario

pytestmark = pytest.mark.skipif(find_cc() is None, reason="no C compiler (cc, gcc, clang or $CC)")

BASE = {"simulation.loop": "sampled", "simulation.Ts": 1e-4, "simulation.t_end": 0.1}
FAST = {"simulation.Ts": 1e-5, "simulation.t_end": 0.02}
CASES = {   # as tests/export/test_c_export.py
    "pd": ("baseline/pd", {}),
    "pid": ("baseline/pid", {}),
    "pid-aw": ("baseline/pid-aw", {}),
    "dob": ("baseline/dob", {}),
    "feedforward": ("baseline/feedforward", {}),
    "lugre-known": ("baseline/lugre-known", FAST),
    "lip": ("paper/lip-3", {}),
    "nn-lip": ("paper/nn-lip", {"simulation.t_end": 0.03}),
    "lugre-1": ("paper/lugre-1", {**FAST, "actuator.u_max": 20.0}),
    "lugre-2": ("paper/lugre-2", {**FAST, "actuator.u_max": 20.0}),
    "lugre-3": ("paper/lugre-3", {}),
}
#: the float32 loop within its tolerance?  The known-LuGre observer (sigma0 = 1e5 N/m times a
#: bristle estimate whose float rounding the stiff update amplifies) is not
VERDICT = {c: c != "lugre-known" for c in CASES}
FLOAT_WARNINGS = ("-Wdouble-promotion", "-Wfloat-conversion")


def _setup(ctype, **more):
    name, extra = CASES[ctype]
    return compile_scenario(fl.scenario(name, **{**BASE, **extra, **more}))


def _compile(d, real):
    cc = find_cc()
    extra = list(FLOAT_WARNINGS) if real == "float" else []
    r = subprocess.run([cc, *CFLAGS, *extra, "-c", "-o", str(d / "fl_controller.o"), str(d / "fl_controller.c")],
                       capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr
    r = subprocess.run([cc, *CFLAGS, "-o", str(d / "fl_replay"), str(d / "fl_replay.c"), str(d / "fl_controller.c"),
                        "-lm"], capture_output=True, text=True)
    assert r.returncode == 0 and not r.stderr.strip(), r.stderr


@pytest.mark.parametrize("ctype", sorted(CASES))
def test_both_forms_in_both_precisions_compile_strictly(ctype, tmp_path):
    setup = _setup(ctype)
    for ref in ("input", "compiled"):
        for real in ("double", "float"):
            d = tmp_path / f"{ref}_{real}"
            exp = generate_c(setup, reference=ref, real=real)
            exp.write(d)
            assert (exp.reference, exp.real) == (ref, real)
            _compile(d, real)


@pytest.mark.parametrize("disc", ["euler", "exact", "set-valued"])
def test_float_compiles_under_every_discretization(disc, tmp_path):
    for ctype in ("lip", "lugre-3", "nn-lip"):
        d = tmp_path / ctype
        generate_c(_setup(ctype, **{"controller.discretization": disc}), real="float").write(d)
        _compile(d, "float")


def _code(text):
    return re.sub(r"/\*.*?\*/", "", text, flags=re.S)


def test_float_source_is_single_precision_throughout():
    exp = generate_c(_setup("nn-lip", **{"controller.discretization": "exact"}), reference="compiled", real="float")
    for text in (exp.header, exp.source):
        code = _code(text)
        assert not re.search(r"\bdouble\b", code)
        # every floating literal carries the f suffix; every libm call is the float one
        lits = re.findall(r"(?<![\w.])(\d+\.\d*(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+)(f?)(?![\w.])", code)
        assert lits and all(f == "f" for _, f in lits)
        assert not re.search(r"\b(sin|cos|exp|expm1|tanh|fabs|fmax|fmin|sqrt|pow)\(", code)
    src = _code(exp.source)
    assert "expf(" in src and "sinf(" in src and "expm1f(" in src and "fabsf(" in src
    assert "float fl_step(fl_state *s, float t, float x_meas, float v_est)" in src
    assert "typedef float fl_real;" in exp.header
    # the implicit update's difference increment is float's sqrt(eps), 2**-12, not double's 2**-26
    imp = _code(generate_c(_setup("lugre-known"), real="float").source)     # its bristle observer is stiff
    assert "0.000244140625f * fmaxf(fabsf(" in imp and "1.4901161193847656e-08" not in imp


def test_header_documents_arguments_states_units_and_sample_time():
    exp = generate_c(_setup("lip"))
    h = exp.header
    assert "Generated for the sample period Ts = 0.0001 s (10000 Hz): call fl_step exactly once every Ts." in h
    for arg, unit in (("x_meas", "m"), ("v_est", "m/s"), ("x_d", "m"), ("v_d", "m/s"), ("a_d", "m/s^2"), ("u", "N")):
        assert re.search(rf"^   (returns )?{arg}\s+{re.escape(unit)}\s+\S", h, flags=re.M), arg
    assert "double fl_step(fl_state *s, double x_meas, double v_est, double x_d, double v_d, double a_d);" in h
    for st in _setup("lip").controller.states:       # every controller state with its unit
        assert re.search(rf"FL_S_{st.name} = \d+,\s+/\* {re.escape(st.unit or '1')}:", h), st.name
    for field in ("u_cmd;", "u_lim;", "x_d, v_d, a_d;", "long k;"):
        assert re.search(rf"{re.escape(field)}\s+/\* (N|m, m/s, m/s\^2|samples)", h), field
    src = exp.source
    assert not any(w in h + src for w in ("malloc", "calloc", "realloc", "free("))
    assert [ln for ln in src.splitlines() if ln.startswith("#include")] == ["#include <math.h>",
                                                                             '#include "fl_controller.h"']
    assert "fl_desired" not in src and "fl_traj" not in src          # the reference is the caller's


@pytest.mark.parametrize("ctype", ["pd", "dob", "lip", "lugre-3"])
def test_double_c_in_the_loop_is_the_simulation(ctype, tmp_path):
    """The harness: the double C in the sampled loop (the shim's fl_step as the law, the run's
    own sensor, drive and plant) gives the simulation's x and u bit for bit."""
    name, extra = CASES[ctype]
    sc = fl.scenario(name, **{**BASE, **extra, "simulation.dt_out": BASE["simulation.Ts"]})
    res = fl.simulate(sc)
    setup = compile_scenario(sc)
    for ref in ("input", "compiled"):
        d = tmp_path / ref
        generate_c(setup, reference=ref).write(d)
        run = run_c_loop(setup, build_library(d, ref), ref)
        assert run.status == 0 and run.x.size == res.t.size
        assert np.array_equal(run.x, res["x"]) and np.array_equal(run.u, res["u"])
        assert np.array_equal(run.e, res["e"])


TABLE = {}


@pytest.mark.parametrize("ctype", list(CASES))
def test_float_loop_against_double(ctype):
    fc = float_check(_setup(ctype))
    TABLE[ctype] = fc
    print(f"\n{ctype}: max|du| {fc.du:.3g} N, max|de| {fc.de:.3g} m; floor {fc.du_in:.3g} N, {fc.de_in:.3g} m; "
          f"tolerance {fc.tol_u:.3g} N, {fc.tol_e:.3g} m: {'within' if fc.ok else 'beyond'}")
    assert np.isfinite(fc.du) and np.isfinite(fc.de)
    assert fc.tol_u >= 10 * U32 * fc.u_max and fc.tol_e > 0
    assert fc.ok == VERDICT[ctype], fc.line()
    if fc.du > 0:                  # the float build is float: it departs at float's scale, not double's
        assert fc.du > 1e3 * 2.0 ** -53 * fc.u_max


def test_pd_floor_is_the_first_order_rounding_bound():
    """PD (3.4)-(3.5): u = -k1 (v - v_d + lam (x - x_d)) + m_ff (a_d - lam (v - v_d)); rounding its
    five arguments by u32 relative moves u by at most u32 (2 k1 lam max|x| + 2 (k1 + m_ff lam) max|v|
    + m_ff max|a_d|) per sample, which the measured floor (closed loop, 0.1 s) must respect."""
    fc = float_check(_setup("pd"))
    vals = compile_scenario(fl.scenario("baseline/pd")).controller.values_by_name()
    k1, lam, m = vals["k1"], vals["lambda"], vals["m_ff"]
    xmax, vmax, amax = 0.6, np.pi * 1.1, 0.5 * (2 * np.pi) ** 2       # x_d = 0.5 sin(2 pi t), x(0) = 0.1
    bound = U32 * (2 * k1 * lam * xmax + 2 * (k1 + m * lam) * vmax + m * amax)
    assert 0.1 * bound < fc.du_in <= bound
    assert fc.du <= fc.tol_u


def test_cli_real_float_refuses_a_design_beyond_its_tolerance_unless_forced(tmp_path, capsys):
    name, extra = CASES["lugre-known"]
    sets = [a for k, v in {**BASE, **extra}.items() for a in ("--set", f"{k}={v}")]
    assert main(["export", "c", name, *sets, "--real", "float", "--out", str(tmp_path / "no")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "BEYOND the tolerance" in err and "--force" in err
    assert not (tmp_path / "no").exists()
    assert main(["export", "c", name, *sets, "--real", "float", "--force", "--out", str(tmp_path / "yes")]) == 0
    cap = capsys.readouterr()
    assert cap.err.count("\n") == 1 and cap.err.startswith("frictionlab: warning:")
    assert "float fl_step(" in (tmp_path / "yes" / "fl_controller.c").read_text()
    # a design within it: written, the check's line on stdout
    name, extra = CASES["pd"]
    sets = [a for k, v in {**BASE, **extra}.items() for a in ("--set", f"{k}={v}")]
    assert main(["export", "c", name, *sets, "--real", "float", "--out", str(tmp_path / "pd")]) == 0
    cap = capsys.readouterr()
    assert "float32 loop vs double" in cap.out and "within" in cap.out and not cap.err


def test_export_c_rejects_unknown_forms(tmp_path):
    with pytest.raises(fl.ConfigError, match="reference = 'planner'"):
        export_c("baseline/pd", tmp_path, reference="planner", **{"simulation.loop": "sampled"})
    with pytest.raises(fl.ConfigError, match="real = 'half'"):
        export_c("baseline/pd", tmp_path, real="half", **{"simulation.loop": "sampled"})


def test_check_of_a_float_build_is_refused_with_the_reason(tmp_path, capsys):
    csv = tmp_path / "run.csv"
    csv.write_text("t,x_meas,v_est,u_cmd,xd,vd,ad\n0,0,0,0,0,0,0\n0.0001,0,0,0,0,0,0\n")
    assert main(["export", "c", "baseline/pd", "--set", "simulation.loop=sampled", "--real", "float", "--check",
                 str(csv), "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "only the double build" in err
    assert not (tmp_path / "d").exists()


def test_a_constant_beyond_float_range_is_refused_for_float_only():
    setup = _setup("pd", **{"controller.k1": 1e39})           # N*s/m: beyond float's 3.4e38
    with pytest.raises(fl.ConfigError, match="1e[+]39 is outside float's range"):
        generate_c(setup, real="float")
    assert ".k1 = 1e+39," in generate_c(setup).source                 # double holds it
