"""The chapter's figures as a reviewer reads them: Fig. 4.3 keeps its time ticks on every panel,
Fig. 4.6's weights are in N, Fig. 4.10 gives ẑ1 its own axis (z and ẑ0 share theirs, scaled
·10⁴), Fig. 4.11 draws the plant's true values beside the estimates."""
import numpy as np
import pytest

from frictionlab.report import figures as F
from frictionlab.report.runner import run_one


@pytest.fixture(scope="module")
def runs():
    return {n: run_one(n, t_end=0.3) for n in ("paper/lugre-1", "paper/nn-lip", "paper/lip-4")}


@pytest.fixture
def drawn(monkeypatch):
    figs = {}

    def keep(fig, path):
        figs[path.name] = fig
        return path
    monkeypatch.setattr(F, "save", keep)
    return figs


def _draw(num, runs, tmp_path):
    spec = {n: d for n, _s, d in F.paper_figure_specs()}[num]
    spec(runs, f"Fig. 4.{num}", tmp_path / f"fig4_{num}.png")


def test_fig_4_3_every_visible_panel_keeps_its_time_ticks(runs, drawn, tmp_path):
    _draw(3, {"paper/lip-4": runs["paper/lip-4"]}, tmp_path)
    fig = drawn["fig4_3.png"]
    visible = [a for a in fig.axes if a.get_visible()]
    assert len(visible) == 5                            # m̂, f̂c, f̂v, f̂d, f̂r of lip-4 (a 3 x 2 grid, one hidden)
    fig.canvas.draw()
    for a in visible:
        labels = [t.get_text() for t in a.get_xticklabels() if t.get_visible()]
        assert a.get_xlabel() == "t (s)" and any(labels), a.get_ylabel()


def test_fig_4_6_weights_are_in_newtons(runs, drawn, tmp_path):
    _draw(6, runs, tmp_path)
    top, bottom = drawn["fig4_6.png"].axes[:2]
    assert top.get_ylabel() == "weights W_i, i = 0…99 (N)" and bottom.get_ylabel() == "‖W‖ (N)"
    assert runs["paper/nn-lip"].result.units["W_0"] == "N"


def test_fig_4_10_z_hat1_has_its_own_axis(runs, drawn, tmp_path):
    _draw(10, runs, tmp_path)
    fig = drawn["fig4_10.png"]
    axes = fig.axes[:4]
    assert [a.get_ylabel() for a in axes] == ["z·10⁴, ẑ0·10⁴ (m)"] * 2 + ["ẑ1 (m)"] * 2
    res = runs["paper/lugre-1"].result
    top, below = axes[0], axes[2]
    assert [ln.get_label() for ln in top.get_lines()] == ["z·10⁴", "ẑ0·10⁴"]
    assert np.array_equal(top.get_lines()[0].get_ydata(), res["z"] * 1e4)
    assert np.array_equal(below.get_lines()[0].get_ydata(), res["zhat1"])      # unscaled, on its own axis


def test_fig_4_11_draws_the_true_values(runs, drawn, tmp_path):
    _draw(11, runs, tmp_path)
    fig = drawn["fig4_11.png"]
    truth = F.true_values("paper/lugre-1")
    assert truth == {"m_hat": 1.0, "sigma0_hat": 1e5, "sigma1_hat": pytest.approx(316.22776601683796),
                     "sigma2_hat": 0.4, "theta_hat": pytest.approx(316.62776601683796)}
    for a, ch in zip(fig.axes, ("m_hat", "sigma0_hat", "sigma1_hat", "sigma2_hat")):
        ref = [ln for ln in a.get_lines() if ln.get_label().startswith("true")]
        assert len(ref) == 1 and set(ref[0].get_ydata()) == {truth[ch]}
