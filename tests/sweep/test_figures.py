"""Sweep figures: constant metrics stated (not a one-bar histogram), units on colour bars and axes,
scatter plots of every sampled input against every varying metric."""
import numpy as np
import pytest

from frictionlab.sweep import load_spec
from frictionlab.sweep import summary as S

BASE = {"scenario": "baseline/pd", "fixed": {"simulation.t_end": 0.2}}


@pytest.fixture
def captured(monkeypatch):
    figs = {}

    def keep(fig, path):
        figs[path.name] = fig
        return path
    monkeypatch.setattr(S, "_save", keep)
    return figs


def _results(sp, rng):
    df = sp.inputs()
    df["status"], df["message"] = "ok", ""
    for m in S.METRIC_UNITS:
        df[m] = rng.uniform(1e-3, 2e-3, len(df))
    df["tv_u"] = 5.0                                  # the same in every run
    return df


def test_monte_carlo_histograms_and_scatter(captured, tmp_path):
    sp = load_spec({**BASE, "samples": 30, "seed": 2, "monte_carlo": {
        "plant.m": {"dist": "uniform", "rel": 0.1}, "controller.k1": {"dist": "normal", "mean": 50.0, "std": 2.0}}})
    df = _results(sp, np.random.default_rng(0))
    S.make_figures(sp, df, tmp_path, n_worst=0)
    assert set(captured) == {"histograms.png", "scatter.png"}
    hist = captured["histograms.png"]
    texts = [t.get_text() for ax in hist.axes for t in ax.texts]
    assert any("tv_u (N)" in t and "the same in all 30 ok runs" in t for t in texts)
    assert {ax.get_xlabel() for ax in hist.axes if ax.get_xlabel()} == {
        "rms_e (m)", "max_abs_e (m)", "rms_e_final (m)", "max_abs_e_final (m)", "rms_u (N)"}
    sc = captured["scatter.png"]
    assert len(sc.axes) == 2 * 5                       # 2 inputs x 5 varying metrics (tv_u is constant)
    # every panel names its axes: the sampled input on x, the metric (with its unit) on y
    names = [(ax.get_xlabel(), ax.get_ylabel()) for ax in sc.axes]
    assert len(set(names)) == 10 and {x for x, _ in names} == {"plant.m", "controller.k1"}
    assert {y for _, y in names} == {"rms_e (m)", "max_abs_e (m)", "rms_e_final (m)", "max_abs_e_final (m)",
                                     "rms_u (N)"}
    for ax in sc.axes:              # and the points drawn are that input against that metric
        x, y = np.asarray(ax.collections[0].get_offsets()).T
        assert np.array_equal(x, df[ax.get_xlabel()].to_numpy(float))
        assert np.array_equal(y, df[ax.get_ylabel().split(" (")[0]].to_numpy(float))


def test_heat_map_colour_bar_has_the_unit(captured, tmp_path):
    sp = load_spec({**BASE, "grid": {"controller.k1": [20.0, 50.0], "controller.lambda": [2.0, 5.0, 8.0]}})
    S.make_figures(sp, _results(sp, np.random.default_rng(1)), tmp_path, n_worst=0)
    fig = captured["heatmap_rms_e_final.png"]
    assert fig.axes[-1].get_ylabel() == "rms_e_final (m)"
    assert captured["heatmap_rms_u.png"].axes[-1].get_ylabel() == "rms_u (N)"
