"""Plot a run: Result.plot(), `frictionlab plot RUN.npz|RUN_DIR`, `frictionlab run … --plot`."""
import matplotlib.image as mpimg
import pytest

import frictionlab as fl
from frictionlab.cli import main


@pytest.fixture(scope="module")
def res():
    return fl.simulate("paper/lugre-1", t_end=0.3)


def _labels(fig):
    return [ax.get_ylabel() for ax in fig.axes]


def test_result_plot_default_panels_carry_units(res, tmp_path):
    fig = res.plot()
    labels = _labels(fig)
    assert labels[:4] == ["position (m)", "tracking error e = x − x_d (m)", "control u (N)", "friction force F (N)"]
    # every estimate of the LuGre case-1 controller has its own panel with its unit
    assert "zhat0 (m)" in labels and "sigma0_hat (N/m)" in labels
    assert fig.axes[-1].get_xlabel() == "time t (s)"
    # the plotted data are the channels
    line = fig.axes[1].get_lines()[0]
    assert list(line.get_ydata()) == list(res["e"])
    p = tmp_path / "run.png"
    res.plot(path=p)
    img = mpimg.imread(p)
    assert img.shape[0] > 300 and img.shape[1] > 300


def test_result_plot_channels_and_errors(res):
    fig = res.plot("x,e,u")
    assert _labels(fig) == ["position x (m)", "tracking error e = x − x_d (m)", "control u (N)"]
    with pytest.raises(fl.ConfigError, match="unknown channel 'nope'"):
        res.plot(["x", "nope"])


def test_cli_plot_of_a_saved_run_and_of_its_folder(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "baseline/pd", "--set", "simulation.t_end=0.2", "--out", str(out), "--plot"]) == 0
    assert (out / "baseline_pd.png").is_file() and (out / "baseline_pd.npz").is_file()
    capsys.readouterr()
    for src in (out / "baseline_pd.npz", out):
        f = tmp_path / f"plot-{src.name}.png"
        assert main(["plot", str(src), "--channels", "x,e,u", "--out", str(f)]) == 0
        assert mpimg.imread(f).shape[0] > 200


@pytest.mark.parametrize("make, argv_tail, needle", [
    (lambda d: None, ["--out", "{d}/f.png"], "no run file"),
    (lambda d: [fl.simulate("baseline/pd", t_end=0.05).save(d / n) for n in ("a.npz", "b.npz")],
     ["--out", "{d}/f.png"], "holds 2 runs"),
    (lambda d: fl.simulate("baseline/pd", t_end=0.05).save(d / "a.npz"), ["--channels", "x,bogus", "--out", "{d}/f.png"],
     "unknown channel 'bogus'"),
    (lambda d: (d / "a.npz").write_bytes(b"junk"), ["--out", "{d}/f.png"], "not a frictionlab result file"),
    (lambda d: fl.simulate("baseline/pd", t_end=0.05).save(d / "a.npz"), ["--out", "{d}/f.gif"], "unknown format"),
    (lambda d: fl.simulate("baseline/pd", t_end=0.05).save(d / "a.npz"), ["--out", "{d}/f.png", "--format", "svg"],
     "is not the format 'svg'"),
])
def test_cli_plot_bad_input_is_one_line(err, tmp_path, make, argv_tail, needle):
    make(tmp_path)
    err(["plot", str(tmp_path), *[a.format(d=tmp_path) for a in argv_tail]], needle)


def test_sampled_loop_channels_keep_their_units_and_no_panel_is_all_zero(tmp_path, capsys):
    """A sampled-loop run: x_meas m, v_est m/s, u_cmd N, d N on their panels (also from a saved
    file whose units the run did not record); u_cmd is drawn with u; the zero disturbance gets
    no panel of its own."""
    res = fl.simulate("servo/1khz/pd", t_end=0.2)
    assert res.info.get("loop", "sampled") == "sampled" and "u_cmd" in res and not res["d"].any()
    units = res.units
    assert (units["x_meas"], units["v_est"], units["u_cmd"], units["d"]) == ("m", "m/s", "N", "N")
    labels = _labels(res.plot())
    assert labels[:3] == ["position (m)", "tracking error e = x − x_d (m)", "control (N)"]
    assert not any("disturbance" in lb or "(–)" in lb for lb in labels)
    fig = res.plot()
    assert [ln.get_label() for ln in fig.axes[2].get_lines()] == ["control u", "command u_cmd"]
    assert _labels(res.plot("x_meas,v_est,u_cmd,d")) == ["measured x_m (m)", "velocity estimate v̂ (m/s)",
                                                         "command u_cmd (N)", "disturbance d (N)"]
    # a result whose info recorded no unit for them (files written before) still shows them
    res.info["units"].update(x_meas="", v_est="", u_cmd="", d="")
    assert res.units["v_est"] == "m/s"
    f = res.save(tmp_path / "old.npz")
    for fmt in ("svg", "pdf", "png"):
        assert main(["plot", str(f), "--channels", "v_est,u_cmd", "--format", fmt, "--out", str(tmp_path / "p")]) == 0
        out = tmp_path / f"p.{fmt}"
        head = out.read_bytes()[:8]
        assert {"svg": b"<?xml", "pdf": b"%PDF", "png": b"\x89PNG"}[fmt] in head
    assert "m/s" in (tmp_path / "p.svg").read_text()        # the unit is on the axis (svg text)
    capsys.readouterr()
