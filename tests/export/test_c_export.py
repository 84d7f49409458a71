"""C export of the digital controller: compiled warning-free, it replays the sampled loop's
recorded measurements and reproduces every recorded u_cmd within 1e-9 relative — with the
trajectory compiled in (``reference="compiled"``: fl_step(s, t, x_meas, v_est)) and with the
reference from the caller (``"input"``: fl_step(s, x_meas, v_est, x_d, v_d, a_d), fed the run's
x_d, v_d, a_d); fl_step returns the applied command (after the drive's limiter).

The reference is what ``frictionlab run SCENARIO --out DIR`` writes (the CSV of the result's
DataFrame, every sample recorded with simulation.dt_out = Ts); the C is compiled with
``cc -std=c99 -Wall -Wextra -Werror -O2 … -lm``.  Single precision: tests/export/test_c_float.py.
"""
import re

import numpy as np
import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.controllers.registry import BUILTIN
from frictionlab.errors import DataError
from frictionlab.export import ExportError, export_c, generate_c
from frictionlab.export.build import compile_replay, find_cc, read_run_csv, relative_error, replay
from frictionlab.scenarios.loader import compile_scenario

pytestmark = pytest.mark.skipif(find_cc() is None, reason="no C compiler (cc, gcc, clang or $CC)")

DISCRETIZATIONS = ("implicit", "euler", "exact", "set-valued")
TOL = 1e-9

# every chapter controller and baseline (controller.type → scenario, sampled-loop settings that
# keep it stable over the horizon).  LuGre cases 1 and 2 with the derived damping gain
# rho = sigma1^3 alpha_m / sigma0 (~3e7) diverge on a sampled loop without a force limit even at
# Ts = 1 us; with the drive's 20 N limit they run (the limiter is then part of the replay).
BASE = {"simulation.loop": "sampled", "simulation.Ts": 1e-4, "simulation.t_end": 0.1}
FAST = {"simulation.Ts": 1e-5, "simulation.t_end": 0.02}
CASES = {
    "pd": ("baseline/pd", {}),
    "pid": ("baseline/pid", {}),
    "pid-aw": ("baseline/pid-aw", {}),
    "dob": ("baseline/dob", {}),
    "feedforward": ("baseline/feedforward", {}),
    "lugre-known": ("baseline/lugre-known", FAST),            # euler diverges at 1e-4 s
    "lip": ("paper/lip-3", {}),
    "nn-lip": ("paper/nn-lip", {"simulation.t_end": 0.03}),
    "lugre-1": ("paper/lugre-1", {**FAST, "actuator.u_max": 20.0}),
    "lugre-2": ("paper/lugre-2", {**FAST, "actuator.u_max": 20.0}),
    "lugre-3": ("paper/lugre-3", {}),
}


def _overrides(extra, disc):
    ov = {**BASE, **extra, "controller.discretization": disc}
    ov["simulation.dt_out"] = ov["simulation.Ts"]       # record every sample
    return ov


def _replay_error(name, ov, tmp_path, reference="compiled", applied=False):
    """(max relative error, run result) of the exported C against a simulated run (``applied``:
    and what fl_step returned, N)."""
    sc = fl.scenario(name, **ov)
    res = fl.simulate(sc)
    tmp_path.mkdir(parents=True, exist_ok=True)
    csv = tmp_path / "run.csv"
    res.to_dataframe().to_csv(csv, index=False)          # what `frictionlab run --out` writes
    d = tmp_path / "c"
    export_c(sc, d, reference=reference)
    t, x, v, u, xd, vd, ad = read_run_csv(csv, ov["simulation.Ts"], reference=True)
    prog = compile_replay(d)
    u_c, u_lim = replay(prog, t, x, v, applied=True) if reference == "compiled" else \
        replay(prog, x, v, xd, vd, ad, applied=True)
    err = float(np.max(relative_error(u_c, u)))
    return (err, res, u_lim) if applied else (err, res)


def test_every_builtin_controller_has_a_case():
    assert set(CASES) == set(BUILTIN)


@pytest.mark.parametrize("disc", DISCRETIZATIONS)
@pytest.mark.parametrize("ctype", sorted(CASES))
def test_replay_reproduces_u_cmd(ctype, disc, tmp_path):
    name, extra = CASES[ctype]
    err, res = _replay_error(name, _overrides(extra, disc), tmp_path)
    assert res.info["controller"] == ctype
    assert np.all(np.isfinite(res["u_cmd"])) and np.max(np.abs(res["u_cmd"])) > 1.0
    assert err <= TOL, f"{name} {disc}: max relative error {err:.3g}"


@pytest.mark.parametrize("ctype", sorted(CASES))
def test_replay_with_the_reference_as_input_reproduces_u_cmd(ctype, tmp_path):
    """--reference input: the run's x_d, v_d, a_d fed as fl_step's arguments give the same
    commands as the simulation (which evaluated the trajectory itself), to the same 1e-9."""
    name, extra = CASES[ctype]
    err, res = _replay_error(name, _overrides(extra, "implicit"), tmp_path, reference="input")
    assert np.max(np.abs(res["u_cmd"])) > 1.0
    assert err <= TOL, f"{name} input: max relative error {err:.3g}"


@pytest.mark.parametrize("disc", ["euler", "exact", "set-valued"])
def test_replay_input_reference_other_discretizations(disc, tmp_path):
    for ctype in ("lip", "lugre-3", "dob"):
        name, extra = CASES[ctype]
        err, _ = _replay_error(name, _overrides(extra, disc), tmp_path / ctype, reference="input")
        assert err <= TOL, f"{name} {disc} input: {err:.3g}"


@pytest.mark.parametrize("name", ["paper/lip-1", "paper/lip-2", "paper/lip-4", "paper/nn-lip-wide",
                                  "paper/lugre-2-printed"])
def test_replay_other_chapter_variants(name, tmp_path):
    extra = {"simulation.t_end": 0.03} if "nn-lip" in name else (
        {**FAST, "actuator.u_max": 20.0} if "lugre-2" in name else {})
    err, _ = _replay_error(name, _overrides(extra, "implicit"), tmp_path)
    assert err <= TOL


def test_replay_through_the_drive_limiter_and_a_real_sensor_chain(tmp_path):
    # 1 um encoder, backward-difference velocity, 20 N and 2e4 N/s: the states see the limited command
    ov = _overrides({"sensor.resolution": 1e-6, "sensor.velocity": "difference", "actuator.u_max": 20.0,
                     "actuator.rate_max": 2e4, "actuator.delay_samples": 1, "simulation.t_end": 0.3}, "implicit")
    for name in ("baseline/pid", "baseline/dob"):
        for ref in ("compiled", "input"):
            err, res, u_lim = _replay_error(name, ov, tmp_path / name.replace("/", "_") / ref, ref, applied=True)
            limited = np.abs(res["u_cmd"][:-1] - res["u"][1:]) > 1e-9      # u_k+1 = u_lim,k (one-sample delay)
            assert limited.mean() > 0.05          # the limiter acts on a good part of the run
            assert err <= TOL
            # fl_step returns the applied command: the plant's u one sample later, bit for bit
            assert np.array_equal(u_lim[:-1], res["u"][1:])
            assert np.all(np.abs(u_lim) <= 20.0) and np.all(np.abs(np.diff(u_lim)) <= 2e4 * 1e-4 * (1 + 1e-12))


def test_cli_run_then_export_check_lip3(tmp_path, capsys):
    """The issue's done-criterion, on a short horizon: run --out, export c, compile, replay."""
    sets = ["--set", "simulation.loop=sampled", "--set", "simulation.t_end=0.2", "--set", "simulation.dt_out=1e-4"]
    assert main(["run", "paper/lip-3", *sets, "--out", str(tmp_path / "run")]) == 0
    csv = tmp_path / "run" / "paper_lip-3.csv"
    for ref in ("input", "compiled"):      # input: the default; reads the CSV's xd, vd, ad
        d = tmp_path / ref
        assert main(["export", "c", "paper/lip-3", "--set", "simulation.loop=sampled", "--out", str(d),
                     "--check", str(csv)] + (["--reference", ref] if ref == "compiled" else [])) == 0
        out = capsys.readouterr().out
        assert "replayed 2001 samples" in out and f"reference {ref}" in out
        rel = float(out.rsplit("=", 1)[1])
        assert rel <= TOL
        for f in ("fl_controller.h", "fl_controller.c", "fl_replay.c"):
            assert (d / f).is_file()
    assert "x_d" in (tmp_path / "input" / "fl_replay.c").read_text()


def test_generated_c_names_parameters_with_units_and_uses_only_libm(tmp_path):
    exp = generate_c(compile_scenario(fl.scenario("paper/lip-3", **{"simulation.loop": "sampled",
                                                                     "controller.k1": 80.0})))
    assert "double k1;" in exp.header and "N*s/m: gain on r (3.8)" in exp.header
    assert ".k1 = 80.0," in exp.source
    code = re.sub(r"/\*.*?\*/", "", exp.source, flags=re.S)
    assert not re.search(r"\b[pwy]\[", code)                            # nothing positional
    assert "#define FL_TS (0.0001)" in exp.header
    for text in (exp.header, exp.source):
        assert not any(w in text for w in ("malloc", "calloc", "realloc", "free("))
    includes = [ln for ln in exp.source.splitlines() if ln.startswith("#include")]
    assert includes == ["#include <math.h>", '#include "fl_controller.h"']


def test_parameter_changed_at_run_time_in_the_state(tmp_path):
    """fl_params lives in the state: a drive may retune a gain without regenerating."""
    sc = fl.scenario("baseline/pd", **{"simulation.loop": "sampled"})
    d = tmp_path / "c"
    export_c(sc, d, reference="compiled")
    (d / "main.c").write_text('#include <stdio.h>\n#include "fl_controller.h"\nint main(void)\n{\n'
                              "    fl_state s;\n    double u1, u2;\n    fl_init(&s);\n"
                              "    u1 = fl_step(&s, 0.0, 0.1, 0.0);\n    fl_init(&s);\n    s.p.k1 *= 2.0;\n"
                              "    u2 = fl_step(&s, 0.0, 0.1, 0.0);\n    printf(\"%.17g %.17g\\n\", u1, u2);\n"
                              "    return 0;\n}\n")
    import subprocess

    from frictionlab.export.c import CFLAGS

    exe = d / "main"
    subprocess.run([find_cc(), *CFLAGS, "-o", str(exe), str(d / "main.c"), str(d / "fl_controller.c"), "-lm"],
                   check=True, capture_output=True)
    u1, u2 = map(float, subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split())
    k1, u_ff = _pd_at_start()
    assert u1 == pytest.approx(-k1 * (-np.pi + 0.5) + u_ff, rel=1e-15)
    assert u2 == pytest.approx(-2.0 * k1 * (-np.pi + 0.5) + u_ff, rel=1e-15)


def _pd_at_start():
    """baseline/pd at t = 0, x = 0.1 m, v = 0 (x_d = 0, v_d = pi m/s, a_d = 0, lambda = 5 1/s):
    r = ed + lambda e = -pi + 0.5 m/s, u = -k1 r + m_ff (a_d - lambda ed) (3.4)-(3.5); returns k1 and
    the feed-forward part m_ff lambda pi."""
    vals = compile_scenario(fl.scenario("baseline/pd")).controller.values_by_name()
    assert vals["lambda"] == 5.0
    return vals["k1"], vals["m_ff"] * 5.0 * np.pi


USER_CONTROLLER = '''
import frictionlab as fl

class ObserverPD(fl.Controller):
    type = "observer-pd"
    description = "PD with a stiff first-order velocity observer driven by u (a user's law)"

    def define(self, b):
        lam = b.param("lambda", 5.0, "1/s", positive=True)
        k1 = b.param("k1", 50.0, "N*s/m", positive=True)
        wo = b.param("wo", 2.0e4, "1/s", positive=True, doc="observer bandwidth")
        vh = b.state("vhat", unit="m/s", scale=1.0, stiff=True)
        e, ed, r, xr_dd = b.errors(lam)
        b.output(-k1 * r + 0.1 * (vh - b.v))
        b.derivative(vh, b.u + wo * (b.v - vh))
'''


def test_a_users_controller_is_exported_from_its_definition(tmp_path):
    (tmp_path / "obs.py").write_text(USER_CONTROLLER)
    ov = _overrides({"controller.type": f"{tmp_path / 'obs.py'}:ObserverPD"}, "implicit")
    err, res = _replay_error("baseline/pd", ov, tmp_path)
    assert res.info["controller"] == "observer-pd"
    assert err <= TOL


def test_continuous_loop_is_refused_with_the_remedy(tmp_path, capsys):
    with pytest.raises(ExportError, match="--set simulation.loop=sampled"):
        export_c("paper/lip-3", tmp_path)
    assert main(["export", "c", "paper/lip-3", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "simulation.loop=sampled" in err


def test_oracle_design_is_refused():
    with pytest.raises(ExportError, match="F_true"):
        export_c("paper/lugre-1-printed", "unused", **{"simulation.loop": "sampled"})


def test_replay_needs_every_sample(tmp_path):
    sc = fl.scenario("baseline/pd", **{"simulation.loop": "sampled", "simulation.t_end": 0.01})
    fl.simulate(sc).to_dataframe().to_csv(tmp_path / "r.csv", index=False)   # dt_out 1e-3 > Ts
    with pytest.raises(DataError, match="simulation.dt_out=0.0001"):
        read_run_csv(tmp_path / "r.csv", 1e-4)
    fl.simulate("baseline/pd", t_end=0.01).to_dataframe().to_csv(tmp_path / "c.csv", index=False)
    with pytest.raises(DataError, match="x_meas"):
        read_run_csv(tmp_path / "c.csv")


def test_replay_program_reads_csv_columns_and_rejects_garbage(tmp_path):
    d = tmp_path / "c"
    export_c("baseline/pd", d, reference="compiled", **{"simulation.loop": "sampled"})
    prog = compile_replay(d)
    import subprocess

    r = subprocess.run([str(prog)], input="t,x_meas,v_est\n0,0.1,0\n\n# note\n1e-4, 0.1, 0.0\n",
                       capture_output=True, text=True)
    assert r.returncode == 0
    rows = [[float(s) for s in ln.split()] for ln in r.stdout.splitlines()]
    k1, u_ff = _pd_at_start()
    assert len(rows) == 2 and rows[0][0] == pytest.approx(-k1 * (-np.pi + 0.5) + u_ff, rel=1e-15)
    assert rows[0][1] == rows[0][0]        # no force limit: applied = commanded
    r = subprocess.run([str(prog)], input="0 0.1\n", capture_output=True, text=True)
    assert r.returncode == 2 and "line 1" in r.stderr
