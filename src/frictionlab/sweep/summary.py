"""What the user sees after a sweep: metric distributions, failure rate, figures.

``summary.csv`` / ``summary.md`` hold, for every metric over the ``ok`` runs, the mean, std,
min, p5, median, p95 and max; the failure rate counts every run that is not ``ok``.
Figures (``DIR/figures/``): histograms of the metrics (Monte Carlo), heat maps of the metrics
over a 2-D grid (a line plot for a 1-D grid), and e(t) of the three worst runs by
``rms_e_final``, re-simulated from their inputs.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .runner import METRIC_COLUMNS, STATUSES
from .spec import SweepSpec
from ..sim.simulate import simulate

#: statistics of the summary table, in order
STATS = ("mean", "std", "min", "p5", "median", "p95", "max")
#: metrics shown in the figures
FIGURE_METRICS = ("rms_e", "max_abs_e", "rms_e_final", "max_abs_e_final", "rms_u", "tv_u")


def summarize(results: pd.DataFrame, n_runs: int | None = None) -> tuple[pd.DataFrame, dict]:
    """Distribution of each metric over the ``ok`` runs (a metric no ok run reported is left out:
    no row of NaN), and the run counts.

    Returns
    -------
    table : pandas.DataFrame
        Index: metric; columns: ``n`` and :data:`STATS`.
    counts : dict
        ``runs`` (recorded), ``expected``, one count per status of :data:`STATUSES` (``ok``,
        ``saturated``, ``unbounded``, ``diverged``, ``solver_failed``, ``error``), ``failure_rate``
        and ``reasons`` — (status, count, most frequent message) of each failing status.
    """
    status = results["status"] if "status" in results else pd.Series([], dtype=str)
    ok = results[status == "ok"]
    rows = {}
    for m in METRIC_COLUMNS:
        v = ok[m].to_numpy(dtype=float) if m in ok else np.array([])
        v = v[np.isfinite(v)]          # a metric the runs did not report (steps of the reference solver)
        if v.size:
            q = np.percentile(v, [5, 50, 95])
            rows[m] = [v.size, v.mean(), v.std(ddof=1) if v.size > 1 else 0.0, v.min(), q[0], q[1], q[2], v.max()]
    table = pd.DataFrame.from_dict(rows, orient="index", columns=["n", *STATS]) if rows else \
        pd.DataFrame(columns=["n", *STATS])
    table.index.name = "metric"
    counts = {s: int((status == s).sum()) for s in STATUSES}
    n = int(len(results))
    counts.update(runs=n, expected=int(n_runs if n_runs is not None else n),
                  failure_rate=(n - counts["ok"]) / n if n else 0.0)
    counts["reasons"] = _reasons(results, status)
    return table, counts


def _reasons(results: pd.DataFrame, status) -> list[tuple[str, int, str]]:
    """(status, count, the most frequent message) of every status but ``ok``, most frequent first."""
    col = "message" if "message" in results else "error" if "error" in results else None   # "error": a table of an older sweep
    if col is None:
        return []
    out = []
    for s in STATUSES[1:]:
        msgs = results.loc[status == s, col].astype(str)
        if len(msgs):
            out.append((s, int(len(msgs)), str(msgs.str.slice(0, 160).mode().iloc[0])))
    return sorted(out, key=lambda r: -r[1])


def _tally(counts: dict) -> str:
    return ", ".join(f"{s.replace('_', ' ')} {counts[s]}" for s in STATUSES)


def write_summary(table: pd.DataFrame, counts: dict, out) -> tuple[Path, Path]:
    """Write ``summary.csv`` and ``summary.md`` into ``out``."""
    out = Path(out)
    csv = out / "summary.csv"
    table.to_csv(csv, float_format="%.6g")
    lines = ["# Sweep summary", "",
             f"runs recorded: {counts['runs']} of {counts['expected']}; {_tally(counts)}; "
             f"failure rate {100 * counts['failure_rate']:.2f} %", "",
             *[f"- {s} ({c}): {msg}" for s, c, msg in counts.get("reasons", [])],
             *([""] if counts.get("reasons") else []),
             "| metric | n | " + " | ".join(STATS) + " |",
             "|---|---:|" + "---:|" * len(STATS)]
    for m, r in table.iterrows():
        lines.append(f"| {m} | {int(r['n'])} | " + " | ".join(f"{r[s]:.4g}" for s in STATS) + " |")
    md = out / "summary.md"
    md.write_text("\n".join(lines) + "\n")
    return csv, md


def print_summary(table: pd.DataFrame, counts: dict, console=None) -> None:
    """Print the summary as a rich table."""
    from rich.console import Console
    from rich.table import Table

    console = console or Console()
    t = Table(title=f"{counts['runs']}/{counts['expected']} runs — {_tally(counts)} "
                    f"(failure rate {100 * counts['failure_rate']:.2f} %)")
    t.add_column("metric", no_wrap=True)
    t.add_column("n", justify="right")
    for s in STATS:
        t.add_column(s, justify="right")
    for m, r in table.iterrows():
        t.add_row(m, str(int(r["n"])), *(f"{r[s]:.4g}" for s in STATS))
    console.print(t)
    for s, c, msg in counts.get("reasons", []):
        console.print(f"{s} ({c}): {msg}", markup=False)


#: units of the metrics in the figures
METRIC_UNITS = {"rms_e": "m", "max_abs_e": "m", "rms_e_final": "m", "max_abs_e_final": "m", "e_ss": "m",
                "settling_time_s": "s", "rms_u": "N", "max_abs_u": "N", "tv_u": "N"}


def _label(m: str) -> str:
    return f"{m} ({METRIC_UNITS[m]})" if m in METRIC_UNITS else m


def _figure(size):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _constant(v: np.ndarray) -> bool:
    v = v[np.isfinite(v)]
    return v.size == 0 or float(np.ptp(v)) <= 1e-12 * max(1.0, float(np.max(np.abs(v))))


def make_figures(spec: SweepSpec, results: pd.DataFrame, out, n_worst: int = 3) -> list[Path]:
    """Write the sweep's figures into ``out/figures``; return their paths.

    Monte Carlo: histograms of the metrics (a metric that is the same in every run is stated, not
    drawn as one bar) and scatter plots of each sampled input against each varying metric; a 2-D
    numeric grid: heat maps (colour bar with the metric's unit); a 1-D grid: lines; and e(t) of the
    worst runs.
    """
    fig_dir = Path(out) / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    ok = results[results["status"] == "ok"]
    paths = []
    if len(ok) == 0:
        return paths
    if spec.kind == "monte_carlo":
        fig = _figure((12, 6.5))
        axes = fig.subplots(2, 3)
        for ax, m in zip(axes.flat, FIGURE_METRICS):
            v = ok[m].to_numpy(float)
            if _constant(v):
                ax.axis("off")
                ax.text(0.5, 0.5, f"{_label(m)}\nthe same in all {len(v)} ok runs:\n{v[0]:.6g}", ha="center",
                        va="center", transform=ax.transAxes)
                continue
            ax.hist(v, bins=min(50, max(5, int(np.sqrt(len(ok))))), color="C0")
            ax.set_xlabel(_label(m))
            ax.set_ylabel("runs")
        fig.suptitle(f"{spec.base.name}: {len(ok)} ok runs of {len(results)} (Monte Carlo, seed {spec.seed})")
        paths.append(_save(fig, fig_dir / "histograms.png"))
        varying = [m for m in FIGURE_METRICS if not _constant(ok[m].to_numpy(float))]
        inputs = [k for k in spec.keys if k in ok and _numeric(list(ok[k]))]
        if varying and inputs:
            fig = _figure((2.6 * len(varying) + 1.0, 2.2 * len(inputs) + 0.8))
            axes = np.atleast_2d(fig.subplots(len(inputs), len(varying), squeeze=False))
            for i, k in enumerate(inputs):
                for j, m in enumerate(varying):
                    ax = axes[i, j]
                    ax.scatter(ok[k], ok[m], s=6, alpha=0.6, color="C0", linewidths=0)
                    ax.set_xlabel(k, fontsize="small")              # the input, on x
                    ax.set_ylabel(_label(m), fontsize="small")      # the metric and its unit, on y
                    ax.tick_params(labelsize="x-small")
            fig.suptitle(f"{spec.base.name}: each sampled input (rows) against each metric (columns), {len(ok)} ok runs")
            paths.append(_save(fig, fig_dir / "scatter.png"))
    elif len(spec.keys) == 2 and all(_numeric(spec.grid[k]) for k in spec.keys):
        k1, k2 = spec.keys
        v1, v2 = spec.grid[k1], spec.grid[k2]
        for m in ("rms_e_final", "rms_e", "rms_u"):
            Z = np.full((len(v1), len(v2)), np.nan)
            for _, r in ok.iterrows():
                Z[v1.index(r[k1]), v2.index(r[k2])] = r[m]
            fig = _figure((6.5, 5))
            ax = fig.subplots()
            im = ax.imshow(Z, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(range(len(v2)), [f"{x:.3g}" for x in v2])
            ax.set_yticks(range(len(v1)), [f"{x:.3g}" for x in v1])
            ax.set_xlabel(k2)
            ax.set_ylabel(k1)
            fig.colorbar(im, ax=ax, label=_label(m))
            ax.set_title(f"{spec.base.name}: {m} (blank = diverged / error)")
            paths.append(_save(fig, fig_dir / f"heatmap_{m}.png"))
    elif len(spec.keys) == 1 and _numeric(spec.grid[spec.keys[0]]):
        k = spec.keys[0]
        fig = _figure((6.5, 4))
        ax = fig.subplots()
        srt = ok.sort_values(k)
        for m in ("rms_e", "rms_e_final", "max_abs_e_final"):
            ax.plot(srt[k], srt[m], "o-", label=m)
        ax.set_xlabel(k)
        ax.set_ylabel("tracking error (m)")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize="small")
        paths.append(_save(fig, fig_dir / "grid_line.png"))
    worst = worst_runs(results, n_worst)
    if len(worst):
        paths.append(plot_worst(spec, worst, fig_dir / "worst_runs.png"))
    return paths


def _numeric(vals) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals)


def worst_runs(results: pd.DataFrame, n: int = 3) -> pd.DataFrame:
    """The ``n`` ok runs with the largest ``rms_e_final``."""
    ok = results[results["status"] == "ok"]
    return ok.sort_values(["rms_e_final", "run"], ascending=[False, True]).head(n)


def plot_worst(spec: SweepSpec, worst: pd.DataFrame, path: Path) -> Path:
    """Re-simulate the given runs from their inputs and plot e(t)."""

    fig = _figure((8, 4.2))
    ax = fig.subplots()
    for _, r in worst.iterrows():
        ov = {k: _py(r[k]) for k in spec.keys}
        res = simulate(spec.base.with_overrides(ov))
        lab = ", ".join(f"{k.split('.')[1]}={v:.4g}" if isinstance(v, float) else f"{k.split('.')[1]}={v}"
                        for k, v in ov.items())
        ax.plot(res.t, res["e"], lw=0.9, label=f"run {int(r['run'])}: rms_e_final={r['rms_e_final']:.3g} m ({lab})")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tracking error e (m)")
    ax.set_title(f"{spec.base.name}: worst {len(worst)} runs by rms_e_final (re-simulated)")
    fig.legend(loc="outside lower center", fontsize=7)
    return _save(fig, path)


def _py(v):
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=110)
    return path
