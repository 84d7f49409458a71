"""Figures 4.1–4.21 of the chapter, redrawn from the runs, and the baseline comparison figures.

Each figure is drawn on a bare :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot
state), constrained layout, the chapter's caption as title. A figure whose scenario diverged
shows the part that ran (see :mod:`frictionlab.report.runner`) and a red note; a scenario that
was not run (``--only``) leaves a grey note.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from .runner import estimate_channels
from ..scenarios.loader import compile_scenario
from ..scenarios.loader import scenario as load_scenario

DPI = 110
EPS_LOG = 1e-12  # floor of |e| on log axes, m

#: chapter captions (Figs. 4.1–4.21)
CAPTIONS = {
    1: "Tracking performance of conventional LIP model based adaptive control.",
    2: "Control signals of conventional LIP model based adaptive control.",
    3: "Variations in parameters.",
    4: "Tracking performance of NN LIP model based adaptive control.",
    5: "Control signals of NN LIP model based adaptive control.",
    6: "Variations in NN weights.",
    7: "Position tracking performance of Case 1.",
    8: "Velocity tracking performance of Case 1.",
    9: "Control input of Case 1.",
    10: "Dual-observer outputs of Case 1 (z·10⁴: solid line; ẑ0·10⁴: dotted line; ẑ1: dashed line).",
    11: "Parameter estimates of Case 1 (m̂: solid line; σ̂0: dashed line; σ̂1: dotted line; σ̂2: dashdot line).",
    12: "Position tracking performance of Case 2.",
    13: "Velocity tracking performance of Case 2.",
    14: "Control input of Case 2.",
    15: "Dual-observer outputs of Case 2 (δ·10: solid line; δ̂1·10: dotted line; δ̂2: dashed line).",
    16: "Norm of estimated weights ‖W‖ of Case 2.",
    17: "Position tracking performance of Case 3.",
    18: "Velocity tracking performance of Case 3.",
    19: "Control input of Case 3.",
    20: "Norm of estimated weights ‖W‖ of Case 3.",
    21: "Parameter estimates of Case 3 (m̂: solid line; θ̂: dotted line).",
}

#: labels and units of channels
LABELS = {
    "m_hat": ("m̂", "kg"), "P_sgn": ("f̂c (sgn ẋ)", "N"), "P_v": ("f̂v (ẋ)", "N·s/m"),
    "P_v_absv": ("f̂d (|ẋ|ẋ)", "N·s²/m²"), "P_sqrt_sgn": ("f̂r (|ẋ|^½ sgn ẋ)", "N·(s/m)^½"),
    "sigma0_hat": ("σ̂0", "N/m"), "sigma1_hat": ("σ̂1", "N·s/m"), "sigma2_hat": ("σ̂2", "N·s/m"),
    "theta_hat": ("θ̂", "N·s/m"), "W_norm": ("‖W‖", "–"), "zhat0": ("ẑ0", "m"), "zhat1": ("ẑ1", "m"),
    "z": ("z", "m"), "delta": ("δ", "m"), "delta_hat1": ("δ̂1", "m"), "delta_hat2": ("δ̂2", "m"),
}

LIP = ["paper/lip-1", "paper/lip-2", "paper/lip-3", "paper/lip-4"]
#: one line style per case, so that curves lying on each other stay visible (lip-3 under lip-4)
CASE_STYLES = ["-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1)), (0, (1, 1)), "-", "--", "-."]
CASE_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink",
               "tab:gray", "tab:olive", "tab:cyan"]


def _new(nrows=1, ncols=1, size=(7.5, 4.2), **kw):
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def _short(name):
    return name.split("/", 1)[-1]


def _res(runs, name):
    r = runs.get(name)
    return None if r is None else r.result


def _status_notes(fig, runs, names):
    """Red note for each failed scenario, grey for each one not run; returns the note lines."""
    lines = []
    for n in names:
        r = runs.get(n)
        if r is None:
            lines.append((f"{n}: not run", "0.45"))
        elif r.status == "diverged":
            part = "showing the part that ran" if r.result is not None else "no trajectory could be recovered"
            lines.append((f"{n}: diverged at t = {r.div_t:.4g} s (channel {r.div_channel} = {r.div_value:.3g}); "
                          f"{part}", "red"))
        elif r.status in ("error", "solver_failed"):
            lines.append((f"{n}: {r.status.replace('_', ' ')} — {r.message[:110]}", "red"))
    for i, (text, color) in enumerate(lines):
        fig.text(0.01, 0.005 + 0.035 * i, text, color=color, fontsize="small", ha="left", va="bottom")
    if lines:
        fig.get_layout_engine().set(rect=(0, 0.04 * len(lines), 1, 1 - 0.04 * len(lines)))
    return [t for t, _ in lines]


def _finish(fig, axes, title, path):
    fig.suptitle(title, fontsize="medium")
    for ax in np.ravel(axes):
        if ax.has_data():
            ax.grid(alpha=0.3)
            handles, _ = ax.get_legend_handles_labels()
            if handles:  # beside the axes, never over a curve
                ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small")
        else:
            ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center", color="0.5")
    return save(fig, path)


def save(fig, path) -> Path:
    """Write ``fig`` to ``path`` in its suffix's format; beside an .svg or .pdf also its .png (the
    report page embeds PNGs)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    if path.suffix.lower() != ".png":
        fig.savefig(path.with_suffix(".png"), dpi=DPI)
    return path


def _case_label(runs, name):
    r = runs.get(name)
    ctl = (r.settings.get("controller", {}) if r is not None else {}) or {}
    bits = [f"{k} = {ctl[k]:g}" for k in ("k1", "c1") if isinstance(ctl.get(k), (int, float))]
    for k in ("gamma", "Gamma", "Gamma_gain"):
        if isinstance(ctl.get(k), (int, float)):
            bits.append(f"Γ = {ctl[k]:g}")
            break
    return _short(name) + (f" ({', '.join(bits)})" if bits else "")


def _plot_ch(ax, res, ch, scale=1.0, **kw):
    if res is not None and ch in res:
        ax.plot(res.t, np.asarray(res[ch]) * scale, **kw)
        return True
    return False


def _abs_log(ax, res, ch="e", **kw):
    if res is not None and ch in res:
        ax.semilogy(res.t, np.maximum(np.abs(np.asarray(res[ch])), EPS_LOG), **kw)


def _ylab(ch, scale_text=""):
    lab, unit = LABELS.get(ch, (ch, ""))
    return f"{lab}{scale_text} ({unit})" if unit else lab


#: the start of the run excluded from the y range when a transient spike dwarfs the rest
SPIKE_WINDOW = 0.05
SPIKE_FACTOR = 5.0


def _clip_spike(ax, t, series, unit=""):
    """If the first part of the run (t < SPIKE_WINDOW·T) reaches far beyond the rest, clip the y
    range to the rest and say so above the axes (the peak and when); returns True if clipped.

    ``series``: list of (values, plot kwargs) already drawn on ``ax``.
    """
    t = np.asarray(t, dtype=float)
    if t.size < 10 or not series:
        return False
    late = t >= t[0] + SPIKE_WINDOW * (t[-1] - t[0])
    lo = min(float(np.min(np.asarray(v)[late])) for v, _ in series)
    hi = max(float(np.max(np.asarray(v)[late])) for v, _ in series)
    peak_v, peak_t = 0.0, 0.0
    for v, _ in series:
        a = np.asarray(v)
        k = int(np.argmax(np.abs(a)))
        if abs(a[k]) > abs(peak_v):
            peak_v, peak_t = float(a[k]), float(t[k])
    span = max(hi - lo, 1e-300)
    if abs(peak_v) <= max(abs(lo), abs(hi)) + SPIKE_FACTOR * span:
        return False
    ax.set_ylim(lo - 0.1 * span, hi + 0.1 * span)
    ax.set_title(f"y range clipped to t ≥ {t[late][0]:.2g} s: the initial transient reaches {peak_v:.3g}"
                 f"{(' ' + unit) if unit else ''} at t = {peak_t:.2g} s", fontsize="x-small", loc="left", color="0.3")
    return True


# -------------------------------------------------------------------------------- builders
def fig_cases_error(runs, names, title, path):
    fig, ax = _new(2, 1, size=(7.5, 5.6), sharex=True)
    for i, n in enumerate(names):
        res = _res(runs, n)
        lab = _case_label(runs, n)
        _plot_ch(ax[0, 0], res, "e", color=CASE_COLORS[i], ls=CASE_STYLES[i], lw=1.1 - 0.1 * i, label=lab)
        _abs_log(ax[1, 0], res, color=CASE_COLORS[i], ls=CASE_STYLES[i], lw=1.0 - 0.1 * i, label=lab)
    ax[0, 0].set_ylabel("tracking error e = x − x_d (m)")
    ax[1, 0].set_ylabel("|e| (m, log)")
    ax[1, 0].set_xlabel("t (s)")
    _status_notes(fig, runs, names)
    return _finish(fig, ax, title, path)


def fig_cases_channel_grid(runs, names, channels, title, path, ylabel=None):
    """One panel per case; ``channels`` = list of channel names (those present are drawn)."""
    ncols = 2 if len(names) > 1 else 1
    nrows = math.ceil(len(names) / ncols)
    fig, ax = _new(nrows, ncols, size=(8.5, 2.6 * nrows + 0.6), sharex=True)
    for i, n in enumerate(names):
        a = ax.flat[i]
        res = _res(runs, n)
        drawn = []
        for j, ch in enumerate(channels):
            kw = dict(color=CASE_COLORS[j % len(CASE_COLORS)], ls=CASE_STYLES[j % len(CASE_STYLES)], lw=0.8)
            if _plot_ch(a, res, ch, label=_ylab(ch) if len(channels) > 1 else None, **kw):
                drawn.append((res[ch], kw))
        if res is not None:
            _clip_spike(a, res.t, drawn, LABELS.get(channels[0], ("", "N" if channels[0] == "u" else ""))[1])
        a.set_title(_case_label(runs, n), fontsize="small")
        a.set_ylabel(ylabel or _ylab(channels[0]))
        a.set_xlabel("t (s)")
    _status_notes(fig, runs, names)
    return _finish(fig, ax, title, path)


def fig_estimates_grid(runs, names, title, path):
    """One panel per estimate (m̂, f̂c, f̂v …) with its unit on the axis; one curve per case."""

    chans = []
    for n in names:
        res = _res(runs, n)
        if res is not None:
            chans += [c for c in estimate_channels(res) if c not in chans]
    chans = chans or ["m_hat"]
    ncols = 2 if len(chans) > 1 else 1
    nrows = math.ceil(len(chans) / ncols)
    fig, ax = _new(nrows, ncols, size=(9.0, 2.5 * nrows + 0.8), sharex=True)
    for k, ch in enumerate(chans):
        a = ax.flat[k]
        for i, n in enumerate(names):
            _plot_ch(a, _res(runs, n), ch, color=CASE_COLORS[i], ls=CASE_STYLES[i], lw=1.0, label=_short(n))
        a.set_ylabel(_ylab(ch))
        a.set_xlabel("t (s)")
    for a in list(ax.flat)[len(chans):]:
        a.set_visible(False)
    _time_ticks(ax)
    _status_notes(fig, runs, names)
    return _finish(fig, ax, title, path)


def _time_ticks(ax):
    """Time tick labels on every visible panel of a grid sharing t (sharex hides those of every
    panel but the bottom row's, and of a panel above a hidden one)."""
    for a in ax.flat:
        if a.get_visible():
            a.tick_params(axis="x", labelbottom=True)


def fig_tracking(runs, name, title, path, pos=True, log_panel=False):
    """x and x_d (pos) or v and v_d, with the tracking error below (and |e| on a log axis)."""
    n = 3 if log_panel else 2
    fig, ax = _new(n, 1, size=(7.5, 2.1 * n + 1.0), sharex=True)
    res = _res(runs, name)
    a, d, err = ("x", "xd", "e") if pos else ("v", "vd", "ed")
    unit = "m" if pos else "m/s"
    what = "position" if pos else "velocity"
    _plot_ch(ax[0, 0], res, d, color="k", lw=1.0, ls="--", label=f"desired {d.replace('d', '_d')}")
    _plot_ch(ax[0, 0], res, a, color="tab:blue", lw=1.0, label=f"actual {a}")
    ax[0, 0].set_ylabel(f"{what} ({unit})")
    _plot_ch(ax[1, 0], res, err, color="tab:red", lw=0.9, label="e" if pos else "ė")
    ax[1, 0].set_ylabel(f"{'e = x − x_d' if pos else 'ė = ẋ − ẋ_d'} ({unit})")
    if log_panel:
        _abs_log(ax[2, 0], res, err, color="tab:red", lw=0.8, label="|e|" if pos else "|ė|")
        ax[2, 0].set_ylabel(f"|{'e' if pos else 'ė'}| ({unit}, log)")
    ax[-1, 0].set_xlabel("t (s)")
    _status_notes(fig, runs, [name])
    return _finish(fig, ax, title, path)


def fig_control(runs, name, title, path):
    fig, ax = _new(2, 1, size=(7.5, 5.0))
    res = _res(runs, name)
    if _plot_ch(ax[0, 0], res, "u", color="tab:blue", lw=0.7, label="u"):
        _clip_spike(ax[0, 0], res.t, [(res["u"], dict(color="tab:blue", lw=0.7))], "N")
    ax[0, 0].set_ylabel("control u (N)")
    ax[0, 0].set_xlabel("t (s)")
    if res is not None and "u" in res and len(res.t) > 2:
        win = res.t >= max(res.t[-1] - 1.0, 0.5 * res.t[-1])
        ax[1, 0].plot(res.t[win], res["u"][win], color="tab:blue", lw=0.7, label="u (zoom)")
        _plot_ch_mask(ax[1, 0], res, "F", win, color="tab:orange", lw=0.9, ls="--", label="friction F (N)")
        ax[1, 0].set_title("zoom on the end of the run", fontsize="small")
    ax[1, 0].set_ylabel("u, F (N)")
    ax[1, 0].set_xlabel("t (s)")
    _status_notes(fig, runs, [name])
    return _finish(fig, ax, title, path)


def _plot_ch_mask(ax, res, ch, mask, **kw):
    if ch in res:
        ax.plot(res.t[mask], np.asarray(res[ch])[mask], **kw)


def fig_observers(runs, name, true, h1, h2, scale, scale_txt, title, path):
    """The true internal state and the first observer (both scaled by ``scale``) on one axis, the
    second observer on its own axis below (its magnitude is orders above theirs); the whole run
    on the left, the end of the run on the right."""
    fig, ax = _new(2, 2, size=(9.0, 5.4), sharex="col")
    res = _res(runs, name)
    for col, win in ((0, None), (1, "end")):
        if res is None:
            continue
        m = np.ones_like(res.t, dtype=bool)
        if win and len(res.t) > 2:
            m = res.t >= max(res.t[-1] - 1.0, 0.5 * res.t[-1])
        for row, chans in ((0, ((true, scale, "-", scale_txt, 0), (h1, scale, ":", scale_txt, 1))),
                           (1, ((h2, 1.0, "--", "", 2),))):
            a, drawn = ax[row, col], []
            for ch, sc, ls, st, j in chans:
                if ch in res:
                    kw = dict(color=CASE_COLORS[j], ls=ls, lw=1.2)
                    a.plot(res.t[m], np.asarray(res[ch])[m] * sc, label=f"{LABELS.get(ch, (ch,))[0]}{st}", **kw)
                    drawn.append((np.asarray(res[ch])[m] * sc, kw))
            if win is None:
                _clip_spike(a, res.t[m], drawn, "m")
        ax[0, col].set_ylabel(f"{LABELS[true][0]}{scale_txt}, {LABELS[h1][0]}{scale_txt} (m)")
        ax[1, col].set_ylabel(f"{LABELS[h2][0]} (m)")
        ax[1, col].set_xlabel("t (s)")
    ax[0, 1].set_title("zoom on the end of the run", fontsize="small")
    _time_ticks(ax)
    _status_notes(fig, runs, [name])
    return _finish(fig, ax, title, path)


def true_values(name) -> dict:
    """The plant's values the estimates of scenario ``name`` aim at (SI units): m̂ → m, σ̂0, σ̂1,
    σ̂2 → the LuGre σ's, θ̂ → σ1 + σ2 (Case 3); {} when the scenario cannot be loaded."""
    try:
        setup = compile_scenario(load_scenario(name))
    except Exception:  # noqa: BLE001 — a figure without reference lines, not a broken report
        return {}
    fr = setup.friction.values_by_name()
    out = {"m_hat": float(setup.m)}
    for k in ("sigma0", "sigma1", "sigma2"):
        if k in fr:
            out[f"{k}_hat"] = float(fr[k])
    if "sigma1" in fr and "sigma2" in fr:
        out["theta_hat"] = float(fr["sigma1"]) + float(fr["sigma2"])
    return out


def fig_param_estimates(runs, name, channels_styles, title, path):
    """One panel per estimate, each on its own scale with its unit (a shared axis would show every
    estimate but the largest as a flat line); the chapter's line style per estimate, and the
    plant's true value as a thin black line."""
    k = len(channels_styles)
    ncols = 2 if k > 1 else 1
    nrows = math.ceil(k / ncols)
    fig, ax = _new(nrows, ncols, size=(8.5, 2.5 * nrows + 0.9), sharex=True)
    res = _res(runs, name)
    truth = true_values(name) if res is not None else {}
    for i, (ch, ls) in enumerate(channels_styles):
        a = ax.flat[i]
        lab, unit = LABELS.get(ch, (ch, ""))
        if _plot_ch(a, res, ch, color=CASE_COLORS[i], ls=ls, lw=1.1, label=lab) and ch in truth:
            a.axhline(truth[ch], color="k", lw=0.8, alpha=0.8, label=f"true {truth[ch]:.4g}")
        a.set_ylabel(f"{lab} ({unit})" if unit else lab)
        a.set_xlabel("t (s)")
    for a in list(ax.flat)[k:]:
        a.set_visible(False)
    _time_ticks(ax)
    _status_notes(fig, runs, [name])
    return _finish(fig, ax, title, path)


def fig_weights(runs, name, title, path, all_weights=True):
    res = _res(runs, name)
    fig, ax = _new(2 if all_weights else 1, 1, size=(7.5, 5.2 if all_weights else 3.6), sharex=True)
    if res is not None:
        ws = sorted((c for c in res.channels if c.startswith("W_") and c[2:].isdigit()), key=lambda c: int(c[2:]))
        unit = (res.units.get(ws[0]) if ws else "") or "–"
        if all_weights:
            for c in ws:
                ax[0, 0].plot(res.t, res[c], lw=0.6)
            ax[0, 0].set_ylabel(f"weights W_i, i = 0…{len(ws) - 1} ({unit})")
        a = ax[-1, 0]
        if "W_norm" in res:
            a.plot(res.t, res["W_norm"], color="k", lw=1.1, label="‖W‖")
        elif ws:
            a.plot(res.t, np.sqrt(sum(np.square(res[c]) for c in ws)), color="k", lw=1.1, label="‖W‖")
        ax[-1, 0].set_ylabel(f"‖W‖ ({unit})")
    ax[-1, 0].set_xlabel("t (s)")
    _status_notes(fig, runs, [name])
    return _finish(fig, ax, title, path)


def fig_compare_log_error(runs, names, title, path):
    fig, ax = _new(1, 1, size=(8.0, 4.6))
    for i, n in enumerate(names):
        res = _res(runs, n)
        _abs_log(ax[0, 0], res, color=CASE_COLORS[i % 10], ls=CASE_STYLES[i % len(CASE_STYLES)], lw=1.0,
                 label=_short(n))
    ax[0, 0].set_ylabel("|e| = |x − x_d| (m, log)")
    ax[0, 0].set_xlabel("t (s)")
    _status_notes(fig, runs, names)
    return _finish(fig, ax, title, path)


def fig_rms_bar(runs, title, path):
    names = list(runs)
    fig, ax = _new(1, 1, size=(8.0, 0.32 * len(names) + 1.6))
    a = ax[0, 0]
    vals, colors, notes = [], [], []
    for n in names:
        r = runs[n]
        if r.finished:
            vals.append(max(r.result.metrics["rms_e_final"], EPS_LOG))
            colors.append("tab:blue")
            notes.append("")
        else:
            vals.append(np.nan)
            colors.append("red")
            notes.append(f"{r.status}" + (f" at t = {r.div_t:.3g} s ({r.div_channel})" if r.div_t is not None else ""))
    y = np.arange(len(names))
    finite = [v for v in vals if np.isfinite(v)]
    a.barh(y, [v if np.isfinite(v) else 0 for v in vals], color=colors)
    if finite:
        a.set_xscale("log")
        lo = min(finite) / 3
        for yi, (v, note) in enumerate(zip(vals, notes)):
            if note:
                a.text(lo * 1.2, yi, note, color="red", va="center", fontsize="small")
        a.set_xlim(lo, max(finite) * 3)
    a.set_yticks(y, [_short(n) if not n.startswith("baseline/") else n for n in names], fontsize="small")
    a.invert_yaxis()
    a.set_xlabel("rms_e_final — RMS tracking error over the final window (m, log)")
    a.grid(alpha=0.3, axis="x")
    return _finish(fig, ax, title, path)


# ------------------------------------------------------------------------------------ driver
def paper_figure_specs():
    """``[(number, scenarios, draw(runs, title, path))]`` for Figs. 4.1–4.21."""
    L1, L2, L3, NN = "paper/lugre-1", "paper/lugre-2", "paper/lugre-3", "paper/nn-lip"
    lip_est = lambda runs, t, p: fig_estimates_grid(runs, LIP, t, p)  # noqa: E731
    return [
        (1, LIP, lambda runs, t, p: fig_cases_error(runs, LIP, t, p)),
        (2, LIP, lambda runs, t, p: fig_cases_channel_grid(runs, LIP, ["u"], t, p, ylabel="u (N)")),
        (3, LIP, lip_est),
        (4, [NN], lambda runs, t, p: fig_tracking(runs, NN, t, p, pos=True, log_panel=True)),
        (5, [NN], lambda runs, t, p: fig_control(runs, NN, t, p)),
        (6, [NN], lambda runs, t, p: fig_weights(runs, NN, t, p)),
        (7, [L1], lambda runs, t, p: fig_tracking(runs, L1, t, p, pos=True, log_panel=True)),
        (8, [L1], lambda runs, t, p: fig_tracking(runs, L1, t, p, pos=False)),
        (9, [L1], lambda runs, t, p: fig_control(runs, L1, t, p)),
        (10, [L1], lambda runs, t, p: fig_observers(runs, L1, "z", "zhat0", "zhat1", 1e4, "·10⁴", t, p)),
        (11, [L1], lambda runs, t, p: fig_param_estimates(
            runs, L1, [("m_hat", "-"), ("sigma0_hat", "--"), ("sigma1_hat", ":"), ("sigma2_hat", "-.")], t, p)),
        (12, [L2], lambda runs, t, p: fig_tracking(runs, L2, t, p, pos=True, log_panel=True)),
        (13, [L2], lambda runs, t, p: fig_tracking(runs, L2, t, p, pos=False)),
        (14, [L2], lambda runs, t, p: fig_control(runs, L2, t, p)),
        (15, [L2], lambda runs, t, p: fig_observers(runs, L2, "delta", "delta_hat1", "delta_hat2", 10.0, "·10",
                                                    t, p)),
        (16, [L2], lambda runs, t, p: fig_weights(runs, L2, t, p, all_weights=False)),
        (17, [L3], lambda runs, t, p: fig_tracking(runs, L3, t, p, pos=True, log_panel=True)),
        (18, [L3], lambda runs, t, p: fig_tracking(runs, L3, t, p, pos=False)),
        (19, [L3], lambda runs, t, p: fig_control(runs, L3, t, p)),
        (20, [L3], lambda runs, t, p: fig_weights(runs, L3, t, p, all_weights=False)),
        (21, [L3], lambda runs, t, p: fig_param_estimates(runs, L3, [("m_hat", "-"), ("theta_hat", ":")], t, p)),
    ]


def comparison_specs():
    """``[(file stem, title, draw(runs, title, path))]`` for the project's comparison figures."""
    base = ["baseline/pd", "baseline/pid", "baseline/lugre-known", "paper/nn-lip", "paper/lugre-1",
            "paper/lugre-2", "paper/lugre-3"]
    return [
        ("baselines_error", "Tracking error of the baselines (PD, PID, known-parameter LuGre observer) and the "
                            "adaptive designs", lambda runs, t, p: fig_compare_log_error(runs, base, t, p)),
        ("lip_high_gain", "LIP cases 1–2: nominal (k1 = 10, Γ = 0.1) vs high gain (k1 = 80, Γ = 10)",
         lambda runs, t, p: fig_compare_log_error(
             runs, ["paper/lip-1", "paper/lip-1-k80", "paper/lip-2", "paper/lip-2-k80"], t, p)),
        ("errata_variants", "Derived (default) vs printed laws: errata items 4 (case 1) and 8 (case 2)",
         lambda runs, t, p: fig_compare_log_error(
             runs, ["paper/lugre-1", "paper/lugre-1-printed", "paper/lugre-2", "paper/lugre-2-printed"], t, p)),
        ("rms_e_final", "Final-window RMS tracking error of every scenario run",
         lambda runs, t, p: fig_rms_bar(runs, t, p)),
    ]
