"""study sample-rate --tuned: the cache of tuned gains, the tables' grid limits and verdicts,
user scenarios and plugins in --only, and the figure (short horizons, few trials)."""
import json
import math
from pathlib import Path

import pytest

import frictionlab as fl
from frictionlab.cli import main
from frictionlab.study import sample_rate as sr
from frictionlab.study import tuned as tuned_mod

T_END = 2.5          # s: the shortest horizon the study accepts (the metric window is the last 2 s)

PLUGIN = '''
import frictionlab as fl


class TunablePD(fl.Controller):
    type = "tunable-pd"
    equations = "(3.4)"
    description = "PD on the filtered error with inertia feed-forward, gains declared tunable"

    def define(self, b):
        lam = b.param("lambda", 5.0, "1/s", positive=True, tune=(0.5, 100.0), doc="error filter")
        k1 = b.param("k1", 50.0, "N·s/m", positive=True, tune=(1.0, 1000.0), doc="gain on r")
        m_ff = b.param("m_ff", 1.0, "kg", nonneg=True, doc="inertia feed-forward")
        e, ed, r, xr_dd = b.errors(lam)
        b.output(-k1 * r + m_ff * xr_dd)
'''


@pytest.fixture
def counted(monkeypatch):
    """Count the tuning runs (calls of frictionlab.tune.tune made by the cache)."""
    calls = []
    real = tuned_mod.tune

    def tune(*a, **k):
        calls.append(a[0].name)
        return real(*a, **k)

    monkeypatch.setattr(tuned_mod, "tune", tune)
    return calls


def _user_toml(tmp_path, k1=50.0) -> Path:
    p = tmp_path / "mypd.toml"
    p.write_text(fl.scenario("baseline/pd").with_overrides({"controller.k1": k1}).to_toml())
    return p


def test_cache_is_reused_and_a_changed_scenario_is_tuned_again(tmp_path, counted):
    toml = _user_toml(tmp_path)
    out = tmp_path / "sr"
    kw = dict(designs=(str(toml),), discretizations=("implicit",), chains=("realistic",), t_end=T_END, tuned=3)
    first = sr.run_study(out, **kw)
    assert len(counted) == 2                                   # tuned at 1 kHz and at 10 kHz
    cache = (out / tuned_mod.CACHE_NAME).read_text()
    assert set(json.loads(cache)) == {f"{toml}|realistic|implicit|0.001", f"{toml}|realistic|implicit|0.0001"}
    assert [o.source for o in first if o.gains == "tuned"] == ["tuned"]

    again = sr.run_study(out, **kw)                             # same scenario, same settings: no tuning
    assert len(counted) == 2
    assert (out / tuned_mod.CACHE_NAME).read_text() == cache
    assert [o.source for o in again if o.gains == "tuned"] == ["cache"]
    t1, t2 = (next(o for o in r if o.gains == "tuned") for r in (first, again))
    assert t2.cells == t1.cells and t2.points == t1.points     # the same gains give the same runs

    _user_toml(tmp_path, k1=60.0)                               # the user edits the scenario
    sr.load_design.cache_clear()
    sr.run_study(out, **kw)
    assert len(counted) == 4
    new = json.loads((out / tuned_mod.CACHE_NAME).read_text())
    old = json.loads(cache)
    assert all(new[k]["fingerprint"] != old[k]["fingerprint"] for k in old)


def test_the_tuned_score_is_never_worse_than_the_default(tmp_path):
    """The default gains are trial 0, so the tuned rms_e_final at the tuning point is ≤ the default's."""
    sc = fl.scenario("servo/10khz/pd", **{"simulation.t_end": T_END})
    e = tuned_mod.tune_entry(sc, tmp_path / "t", trials=4, seed=1)
    assert e["default_score"] == pytest.approx(fl.simulate(sc).metrics["rms_e_final"], rel=1e-12)
    assert e["tuned_score"] <= e["default_score"]
    assert set(e["gains"]) == {"controller.lambda", "controller.k1", "controller.m_ff"}


def _outcome(chain, ts_max, points, design="baseline/pd", gains="default"):
    return sr.Outcome(design, "implicit", chain, ts_max, None if ts_max is None else 1e-3, 1e-3, points, gains=gains)


def test_grid_limits_and_verdicts_are_printed_as_such():
    # the top of the searched grid is a bound, not a measured period
    assert sr._fmt_ts(_outcome("ideal", 1e-2, [(1e-2, 1e-3, "ok")])) == "≥ 0.01"
    assert sr._fmt_ts(_outcome("realistic", 1e-3, [(1e-3, 1e-3, "ok")])) == "≥ 0.001"
    # failing at the bottom: the bound and the verdict there
    assert sr._fmt_ts(_outcome("realistic", None, [(1e-3, 5e-3, "saturated"), (1e-4, 4e-3, "saturated")])) \
        == "< 1e-04 (saturated)"
    assert sr._fmt_ts(_outcome("realistic", None, [(1e-4, 9e-3, "ok")])) == "< 1e-04 (> 2×)"
    assert sr._fmt_ts(_outcome("ideal", None, [(1e-6, math.inf, "diverged")])) == "< 1e-06 (diverged)"
    # a measured limit, and what stops the next larger period
    pts = [(1e-2, math.inf, "diverged"), (1e-3, 1e-3, "ok"), (10 ** -2.5, 5e-3, "unbounded"), (10 ** -2.75, 1e-3, "ok")]
    assert sr._fmt_ts(_outcome("ideal", 10 ** -2.75, pts)) == "0.00178 (unbounded)"
    # the rms table: mm and the verdict of every run
    assert sr._fmt_cell((9.2e-4, "ok")) == "0.92 ok"
    assert sr._fmt_cell((4.63e-3, "saturated")) == "4.63 saturated"
    assert sr._fmt_cell((math.inf, "diverged")) == "diverged"


def test_to_markdown_puts_default_and_tuned_side_by_side():
    d = _outcome("realistic", 1e-3, [(1e-3, 1e-3, "ok"), (1e-4, 2e-3, "ok")])
    t = _outcome("realistic", None, [(1e-3, 5e-3, "saturated"), (1e-4, 4e-3, "saturated")], gains="tuned")
    t.cells = {1e-3: (5e-3, "saturated"), 1e-4: (2e-4, "ok")}
    md = sr.to_markdown([d, t], 4.0, tuned_trials=7)
    assert "| baseline/pd | 0.001 | ≥ 0.001 | < 1e-04 (saturated) |" in md
    assert "| baseline/pd | 1 ok | 5 saturated | 2 ok | 0.2 ok |" in md
    assert "7 trials" in md


def test_figure_has_one_line_per_design_per_chain_and_notes_the_left_out():
    names = [f"paper/d{i}" for i in range(14)]
    res = []
    for chain, (lo, hi) in ((c, sr.CHAINS[c][1]) for c in ("ideal", "realistic")):
        for i, n in enumerate(names):
            pts = [(hi, (i + 1) * 1e-3, "ok"), (lo, (i + 1) * 5e-4, "saturated" if i % 3 else "ok")]
            res.append(_outcome(chain, hi, pts, design=n))
        res.append(_outcome(chain, None, [(hi, math.inf, "diverged")], design="paper/gone"))
    fig = sr.make_figure(res)
    lines = [(ax, ln) for ax in fig.axes for ln in ax.get_lines() if ln.get_gid()]
    assert sorted(ln.get_gid() for _, ln in lines) == sorted(f"{c}:{n}" for c in ("ideal", "realistic") for n in names)
    assert len(fig.axes) == 2 and {ax.get_title().split()[0] for ax in fig.axes} == {"ideal", "realistic"}
    colours = {n: ln.get_color() for _, ln in lines for n in [ln.get_gid().split(":", 1)[1]]}
    assert len(set(map(tuple, colours.values()))) == 14              # distinct colours
    notes = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert len(notes) == 2 and all("gone (diverged)" in t for t in notes)
    _assert_inside(fig)
    one = sr.make_figure([o for o in res if o.chain == "realistic"], which="default")   # one chain: narrower
    assert len(one.axes) == 1 and len([ln for ln in one.axes[0].get_lines() if ln.get_gid()]) == 14
    _assert_inside(one)
    tuned = [sr.Outcome(**{**o.__dict__, "gains": "tuned"}) for o in res if o.chain == "realistic"]
    _assert_inside(sr.make_figure(tuned, which="tuned"))


def _assert_inside(fig):
    """The title and the legend lie inside the figure once drawn (nothing clipped)."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    box = fig.bbox
    for artist in (fig._suptitle, *fig.legends):
        b = artist.get_window_extent(r)
        assert box.x0 - 1 <= b.x0 and b.x1 <= box.x1 + 1 and box.y0 - 1 <= b.y0 and b.y1 <= box.y1 + 1, artist


def test_colours_are_distinct_beyond_twenty():
    for n in (3, 14, 20, 33):
        c = sr._colours(n)
        assert len(c) == n and len(set(map(tuple, c))) == n


def test_cli_only_takes_a_user_toml_and_a_plugin_file(tmp_path, capsys):
    toml = _user_toml(tmp_path)
    (tmp_path / "tpd.py").write_text(PLUGIN)
    out = tmp_path / "sr"
    rc = main(["study", "sample-rate", "--only", str(toml), f"{tmp_path / 'tpd.py'}:TunablePD", "pd",
               "--chains", "realistic", "--discretizations", "implicit", "--t-end", str(T_END), "--tuned",
               "--trials", "2", "--out", str(out), "--no-progress"])
    text = capsys.readouterr().out
    assert rc == 0
    for row in ("| mypd.toml |", "| tpd.py:TunablePD |", "| baseline/pd |"):
        assert row in text
    assert "3 searches with gains tuned by this run, 0 with gains reused" in text
    cache = json.loads((out / tuned_mod.CACHE_NAME).read_text())
    plug = [e for k, e in cache.items() if k.startswith(f"{tmp_path / 'tpd.py'}:TunablePD|")]
    assert len(plug) == 2 and all(set(e["gains"]) == {"controller.lambda", "controller.k1"} for e in plug)
    assert (out / "sample_rate_tuned.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("only, needle", [("missing.toml", "missing.toml"), ("ctl.py", "file.py:ClassName"),
                                          ("nope.py:Ctl", "no such plugin file"), ("lugre-9", "lugre-9")])
def test_bad_only_is_one_line(tmp_path, err, only, needle):
    err(["study", "sample-rate", "--only", only, "--tuned", "--out", tmp_path / "x", "--no-progress"], needle)


def test_bad_toml_content_is_one_line(tmp_path, err):
    bad = tmp_path / "bad.toml"
    bad.write_text("[plant\nm = 1")
    err(["study", "sample-rate", "--only", bad, "--out", tmp_path / "x", "--no-progress"], "bad.toml")


def test_bad_trials_is_one_line(tmp_path, err):
    err(["study", "sample-rate", "--tuned", "--trials", "0", "--out", tmp_path / "x"], "--trials")


def test_robust_tuning_is_its_own_cache_entry(tmp_path, counted):
    sc = fl.scenario("servo/10khz/pd", **{"simulation.t_end": T_END})
    items = [("pd", sc)]
    tuned_mod.tuned_gains(items, tmp_path, trials=2)
    e, stats = tuned_mod.tuned_gains(items, tmp_path, trials=2, robust=2)     # other settings: tuned afresh
    assert stats["tuned"] == ["pd"] and len(counted) == 2
    assert (e["pd"]["robust"], e["pd"]["spread"]) == (2, 0.2)
    _, stats = tuned_mod.tuned_gains(items, tmp_path, trials=2, robust=2)
    assert stats["reused"] == ["pd"] and len(counted) == 2
