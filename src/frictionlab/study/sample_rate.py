"""The sample-rate study: the largest sample period each design tolerates on a digital drive.

For every chapter controller and every baseline, under each discretization of
:mod:`frictionlab.sim.sampled`, find the largest T_s at which the sampled loop

* stays stable (no divergence, no solver failure) with a run whose verdict is ``ok``
  (:mod:`frictionlab.sim.verdict`: not saturated, not unbounded), and
* keeps rms_e_final within ``factor`` (2) × the design's own continuous-time rms_e_final,

first with **ideal** sensors (exact x and ẋ, no limits) over T_s ∈ [1e-6, 1e-2] s, then with a
**realistic** chain — 1 µm encoder, velocity by the backward difference of the counts,
u_max = 32 N (1.5 x the trajectory's peak need), one sample of computation delay — over T_s ∈ [1e-4, 1e-3] s (10 kHz … 1 kHz
drives).  (Of the estimators, the raw difference tracks best on the chapter's 1 Hz, 0.5 m sine:
its lag is T_s/2, against 1/ω_c for a first-order filter and 2/ω_o under acceleration for the
second-order observer; at 1 kHz: 0.5–0.6 mm rms for the DOB, feed-forward and known-LuGre
designs, against 2 mm with a 100 Hz filter and 4 mm with a 100 Hz observer.)

Search: T_s = 1e-2, 1e-3, … (decades) until one passes, then 4 bisections in log T_s between
the passing and the failing decade (a resolution of 10^(1/16) ≈ 1.155); this assumes the pass
region is an interval [T_min, T_s,max], which the measured curves show.  Every evaluated point
is kept for the figure (rms_e_final against T_s).  The horizon is ``t_end`` (default 4 s; the
metric is the RMS over its last 2 s) — shorter than the scenarios' 10 s to keep 1 µs periods
affordable.

Designs are built-in names, scenario TOML files, or plugin controllers ``file.py:Name`` (run on
:data:`PLUGIN_BASE`'s plant and trajectory).  With ``tuned`` (:func:`run_study`) every design is
first tuned for each chain, discretization and period of :data:`TUNE_AT` by
:func:`frictionlab.study.tuned.tuned_gains` (cached in the output folder) and the search repeated
at the tuned gains.
"""
from __future__ import annotations

import csv
import functools
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import sympy as sp
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

import frictionlab as fl
from frictionlab.errors import ConfigError, FrictionlabError
from frictionlab.scenarios.loader import Scenario, compile_scenario
from . import tuned as tuned_mod

DESIGNS = ("paper/lip-1", "paper/lip-2", "paper/lip-3", "paper/lip-4", "paper/nn-lip", "paper/lugre-1",
           "paper/lugre-2", "paper/lugre-3", "baseline/pd", "baseline/pid", "baseline/lugre-known",
           "baseline/dob", "baseline/feedforward", "baseline/pid-aw")
DISCRETIZATIONS = ("implicit", "euler", "exact", "set-valued")
CHAINS = {
    "ideal": ({}, (1e-6, 1e-2)),
    "realistic": ({"sensor.resolution": 1e-6, "sensor.velocity": "difference", "actuator.u_max": 32.0,
                   "actuator.delay_samples": 1}, (1e-4, 1e-3)),
}
#: with ``tuned``: the sample periods (s) each chain's gains are tuned at; the T_s,max search runs
#: at the gains tuned at the first (1 kHz), the realistic table's cells each at their own
TUNE_AT = {"ideal": (1e-3,), "realistic": (1e-3, 1e-4)}
#: the plant, trajectory and horizon a plugin controller (``--only file.py:Name``) runs on
PLUGIN_BASE = "baseline/pd"


@dataclass
class Outcome:
    """Result of one (design, discretization, chain) search, at the default or the tuned gains."""

    design: str
    discretization: str
    chain: str
    ts_max: float | None            # s; None: fails at the smallest period searched
    rms_at_ts_max: float | None     # m
    rms_continuous: float           # m
    points: list = field(default_factory=list)   # (Ts, rms_e_final (inf: no finished run), status)
    note: str = ""
    wall_s: float = 0.0
    gains: str = "default"          # "default" or "tuned"
    cells: dict = field(default_factory=dict)    # Ts -> (rms_e_final, status) of the table's drive rates
    source: str = ""                # tuned: "tuned" (tuned by this run) or "cache" (reused)


# ---------------------------------------------------------------------------- the designs
def _plugin_ref(spec: str):
    """(absolute path, class name) of a ``file.py:Name`` design, or None."""
    head, sep, name = spec.rpartition(":")
    if sep and head.endswith(".py") and name.isidentifier():
        return str(Path(head).resolve()), name
    return None


@functools.lru_cache(maxsize=None)
def load_design(spec: str) -> Scenario:
    """The scenario of a design: a built-in name, a TOML file, or a plugin controller
    ``file.py:Name`` on :data:`PLUGIN_BASE`'s plant and trajectory (its own default gains)."""
    ref = _plugin_ref(spec)
    if ref is None:
        return fl.scenario(spec)
    if not Path(ref[0]).is_file():
        raise ConfigError(f"--only {spec!r}: no such plugin file {ref[0]}")
    sc = fl.scenario(PLUGIN_BASE).with_overrides({"controller.type": f"{ref[0]}:{ref[1]}"})
    return Scenario(label(spec), sc.data, sc.root)


def label(spec: str) -> str:
    """How a design is named in the tables: the built-in name, the file name, or file.py:Name."""
    ref = _plugin_ref(spec)
    if ref is not None:
        return f"{Path(ref[0]).name}:{ref[1]}"
    return Path(spec).name if spec.endswith(".toml") else spec


def _has_sliding_sgn(name: str) -> bool:
    d = compile_scenario(load_design(name)).controller
    xd = d.inputs.xd
    return any(xd in s.args[0].free_symbols for s in sp.sympify(d.output).atoms(sp.sign))


def continuous_rms(name: str, t_end: float, gains: dict | None = None) -> float:

    return float(fl.simulate(load_design(name), t_end=t_end, **(gains or {})).metrics["rms_e_final"])


def _overrides(name, Ts, disc, chain_ov, t_end) -> dict:
    """The overrides that put design ``name`` on the sampled chain at period ``Ts``."""
    ov = {"simulation.loop": "sampled", "simulation.Ts": float(Ts), "simulation.t_end": t_end,
          "simulation.dt_out": max(float(Ts), 1e-3) if Ts <= 1e-3 else float(Ts), "controller.discretization": disc,
          **chain_ov}
    if chain_ov.get("sensor.velocity") == "filtered":
        ov["sensor.velocity_cutoff_hz"] = 0.1 / Ts
    if "actuator.u_max" in chain_ov and load_design(name).get("controller.type") == "pid-aw":
        ov["controller.u_max"] = chain_ov["actuator.u_max"]     # its anti-windup limit is the drive's
    return ov


def _evaluate(name, Ts, disc, chain_ov, t_end, gains=None):
    """(rms_e_final, status) of one sampled run; rms inf when the run did not finish."""
    try:
        r = fl.simulate(load_design(name), **{**_overrides(name, Ts, disc, chain_ov, t_end), **(gains or {})})
    except fl.DivergenceError:
        return math.inf, "diverged"
    except fl.SolverError:
        return math.inf, "solver_failed"
    except FrictionlabError:
        return math.inf, "error"
    v = float(r.metrics["rms_e_final"])
    return (v, r.status) if math.isfinite(v) else (math.inf, "diverged")


def search(name: str, disc: str, chain: str, t_end: float = 4.0, factor: float = 2.0,
           rms_cont: float | None = None, bisections: int = 4, gains: dict | None = None) -> Outcome:
    """Largest passing T_s of one design (see the module docstring), at ``gains`` (controller
    overrides; the design's own when None).  A period passes when its run is ``ok`` (the verdict
    of every run, :mod:`frictionlab.sim.verdict`) with rms_e_final ≤ ``factor`` × the continuous one."""
    t0 = time.perf_counter()
    chain_ov, (lo, hi) = CHAINS[chain]
    rc = continuous_rms(name, t_end, gains) if rms_cont is None else rms_cont
    limit = factor * rc
    pts = []

    def ok(Ts):
        for ts_, v_, s_ in pts:
            if abs(ts_ / Ts - 1) < 1e-9:
                return s_ == "ok" and v_ <= limit, v_
        v, status = _evaluate(name, Ts, disc, chain_ov, t_end, gains)
        pts.append((float(Ts), v, status))
        return status == "ok" and v <= limit, v

    if chain == "realistic":          # the two drive rates are always measured (for the table)
        for Ts in (hi, lo):
            ok(Ts)
    decades = [hi]
    while decades[-1] / 10.0 >= lo * (1 - 1e-9):
        decades.append(decades[-1] / 10.0)
    if lo not in decades:
        decades.append(lo)
    good = bad = None
    good_v = None
    for Ts in decades:
        passed, v = ok(Ts)
        if passed:
            good, good_v = Ts, v
            break
        bad = Ts
    which = "default" if gains is None else "tuned"
    if good is None:
        return Outcome(name, disc, chain, None, None, rc, pts, f"fails at T_s = {lo:g} s", time.perf_counter() - t0,
                       which)
    if bad is not None:
        a, b = math.log10(good), math.log10(bad)
        for _ in range(bisections):
            mid = 0.5 * (a + b)
            passed, v = ok(10 ** mid)
            if passed:
                a, good_v = mid, v
            else:
                b = mid
        good = 10 ** a
    return Outcome(name, disc, chain, good, good_v, rc, pts, "", time.perf_counter() - t0, which)


def _at(o: Outcome, Ts: float):
    return next(((v, s) for ts, v, s in o.points if abs(ts / Ts - 1) < 1e-9), None)


def _task(args):
    """One search; with ``cell_gains`` ({Ts: gains}) also the table's cells, each at its own gains."""
    *search_args, cell_gains = args
    o = search(*search_args)
    if o.chain == "realistic":
        for Ts in (1e-3, 1e-4):
            g = (cell_gains or {}).get(Ts)
            o.cells[Ts] = _at(o, Ts) if g is None or g == search_args[-1] else \
                _evaluate(o.design, Ts, o.discretization, CHAINS["realistic"][0], search_args[3], g)
    return o


def _pool_map(tasks, jobs, progress):
    results = []
    if jobs > 1 and len(tasks) > 1:
        for _, o in tuned_mod.pool_map(_task, tasks, jobs):
            results.append(o)
            if progress:
                progress(f"{o.design} {o.discretization} {o.chain}")
    else:
        for t in tasks:
            results.append(_task(t))
            if progress:
                progress(f"{results[-1].design} {results[-1].discretization} {results[-1].chain}")
    return results


def tuning_items(designs, discretizations, chains, t_end: float, sliding: dict) -> list:
    """``(key, scenario)`` of every tuning run of a ``tuned`` study: each design, chain,
    discretization and period of :data:`TUNE_AT`, the scenario on that sampled chain."""
    items = []
    for c in chains:
        for n in designs:
            for d in discretizations:
                if d == "set-valued" and not sliding[n]:
                    continue
                for Ts in TUNE_AT[c]:
                    sc = load_design(n).with_overrides(_overrides(n, Ts, d, CHAINS[c][0], t_end))
                    items.append((f"{n}|{c}|{d}|{Ts:g}", sc))
    return items


def run_study(out_dir=None, designs=DESIGNS, discretizations=DISCRETIZATIONS, chains=tuple(CHAINS),
              t_end: float = 4.0, jobs: int = 1, progress=None, *, tuned: int | None = None,
              seed: int = 0, robust: int = 0, spread: float = 0.2) -> list[Outcome]:
    """Run the study; write ``sample_rate.csv``, ``sample_rate.md`` and ``sample_rate.png`` into
    ``out_dir`` when given. ``progress(text)`` is called after each search (and each tuning).

    ``tuned`` (trials): also tune every design for each chain, discretization and period of
    :data:`TUNE_AT` (:func:`frictionlab.study.tuned.tuned_gains`, cached in ``out_dir``) and
    search again at the tuned gains; those outcomes have ``gains == "tuned"``.  ``robust``,
    ``spread``: tune on the robust objective over that many Monte Carlo plants.
    """
    rcs = {n: continuous_rms(n, t_end) for n in designs}
    sliding = {n: _has_sliding_sgn(n) for n in designs}
    tasks = [(n, d, c, t_end, 2.0, rcs[n], 4, None, None) for c in chains for n in designs for d in discretizations
             if d != "set-valued" or sliding[n]]
    results = _pool_map(tasks, jobs, progress)
    if tuned:
        if out_dir is None:
            raise ConfigError("a tuned sample-rate study needs an output folder (the cache of its tuned gains)")
        items = tuning_items(designs, discretizations, chains, t_end, sliding)
        entries, stats = tuned_mod.tuned_gains(items, out_dir, tuned, seed, jobs, progress, robust=robust,
                                               spread=spread)
        fresh = set(stats["tuned"])
        ttasks, source = [], {}
        for n, d, c, *_ in tasks:
            keys = {Ts: f"{n}|{c}|{d}|{Ts:g}" for Ts in TUNE_AT[c]}
            g = {Ts: entries[k]["gains"] for Ts, k in keys.items()}
            ttasks.append((n, d, c, t_end, 2.0, None, 4, g[TUNE_AT[c][0]], g))
            source[(n, d, c)] = "tuned" if any(k in fresh for k in keys.values()) else "cache"
        for o in _pool_map(ttasks, jobs, progress):
            o.source = source[(o.design, o.discretization, o.chain)]
            results.append(o)
    order = {(n, d, c, g): i for i, (g, (n, d, c, *_)) in enumerate(
        [("default", t) for t in tasks] + ([("tuned", t) for t in tasks] if tuned else []))}
    results.sort(key=lambda o: order[(o.design, o.discretization, o.chain, o.gains)])
    if out_dir is not None:
        write_outputs(results, out_dir, t_end, sliding, tuned_trials=tuned, seed=seed, robust=(robust, spread))
    return results


def _fmt_ts(o: Outcome) -> str:
    """The largest passing period: ``≥ hi`` at the top of the searched grid, ``< lo`` when even the
    smallest period fails; in brackets what stops the next larger period (its verdict, or
    "> 2×" when it ran ok with a larger error)."""
    lo, hi = CHAINS[o.chain][1]
    if o.ts_max is None:
        at_lo = _at(o, lo)
        return f"< {lo:.0e} ({_why(at_lo)})" if at_lo else f"< {lo:.0e}"
    if abs(o.ts_max / hi - 1) < 1e-9:
        return f"≥ {hi:g}"
    above = min(((ts, v, s) for ts, v, s in o.points if ts > o.ts_max * (1 + 1e-9)), default=None)
    return f"{o.ts_max:.3g}" + (f" ({_why(above[1:])})" if above else "")


def _why(vs) -> str:
    return "> 2×" if vs[1] == "ok" else vs[1]


def _fmt_cell(vs) -> str:
    """rms_e_final in mm and the verdict of the run."""
    if vs is None:
        return "—"
    v, status = vs
    return status if not math.isfinite(v) else f"{1e3 * v:.3g} {status}"


def to_markdown(results: list[Outcome], t_end: float = 4.0, tuned_trials: int | None = None, seed: int = 0,
                robust=(0, 0.2)) -> str:
    chains = list(dict.fromkeys(o.chain for o in results))
    discs = list(dict.fromkeys(o.discretization for o in results))
    which = list(dict.fromkeys(o.gains for o in results))
    by = {(o.design, o.discretization, o.chain, o.gains): o for o in results}
    designs = list(dict.fromkeys(o.design for o in results))
    tag = {"default": "", "tuned": ", tuned"}
    lines = [f"Largest sample period T_s (s) at which the loop stays stable with rms_e_final ≤ 2 × its continuous "
             f"value (horizon {t_end:g} s, RMS over the last 2 s) and its run is ok (the verdict of every run). "
             "Ideal: exact sensors, T_s ∈ [1e-6, 1e-2] s; realistic: 1 µm encoder, backward-difference velocity, "
             "u_max 32 N (1.5 x the trajectory's peak need of 21.2 N), one-sample delay, T_s ∈ [1e-4, 1e-3] s. "
             "≥ / < : the top / bottom of the searched grid, not a measured limit; in brackets what stops the next "
             "larger period (its verdict, or > 2× when it ran ok with a larger error). — = no sliding-mode sgn term "
             "(set-valued equals implicit)."]
    if "tuned" in which:
        lines[0] += (f" Tuned: every design's declared tunable gains tuned by frictionlab tune ({tuned_trials} trials, "
                     f"TPE, seed {seed}, the default gains as trial 0, objective rms_e_final over the same {t_end:g} s"
                     + (f", robust: (mean + worst)/2 over the nominal and {robust[0]} Monte Carlo plants ±"
                        f"{100 * robust[1]:g} %, a candidate not ok on any plant failed" if robust[0] else "") + ") "
                     "for each chain, discretization and drive rate; the T_s search runs at the gains tuned at 1 kHz "
                     "(its continuous reference at those gains), each cell of the realistic table at the gains tuned "
                     "for that rate.")
    cols = [(c, d, g) for c in chains for d in discs for g in which]
    lines += ["", "| design | continuous rms_e_final (m) | " + " | ".join(f"{c}: {d}{tag[g]}" for c, d, g in cols)
              + " |", "|---|---:|" + "---:|" * len(cols)]
    for n in designs:
        rc = next(o.rms_continuous for o in results if o.design == n and o.gains == "default")
        cells = ["—" if by.get((n, d, c, g)) is None else _fmt_ts(by[(n, d, c, g)]) for c, d, g in cols]
        lines.append(f"| {label(n)} | {rc:.3g} | " + " | ".join(cells) + " |")
    if "realistic" in chains:
        rcols = [(d, Ts, g) for d in discs for Ts in (1e-3, 1e-4) for g in which]
        lines += ["", "Realistic chain: rms_e_final (mm) and the verdict of each run at the two drive rates.", "",
                  "| design | " + " | ".join(f"{d}: {1e-3 / Ts:g} kHz{tag[g]}" for d, Ts, g in rcols) + " |",
                  "|---|" + "---:|" * len(rcols)]
        for n in designs:
            cells = []
            for d, Ts, g in rcols:
                o = by.get((n, d, "realistic", g))
                cells.append("—" if o is None else _fmt_cell(o.cells.get(Ts) or _at(o, Ts)))
            lines.append(f"| {label(n)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def gains_markdown(out_dir) -> str:
    """The tuned gains of the cache in ``out_dir``, one row per tuning run."""
    cache = tuned_mod._load_cache(Path(out_dir) / tuned_mod.CACHE_NAME)
    if not cache:
        return ""
    lines = ["| design | chain | discretization | T_s (s) | tuned gains | default → tuned score (m) | note |",
             "|---|---|---|---:|---|---|---|"]
    for key in sorted(cache):
        e = cache[key]
        n, c, d, ts = key.rsplit("|", 3)
        g = ", ".join(f"{k.removeprefix('controller.')} = {v:.4g}" for k, v in e["gains"].items()) or "(defaults)"
        sc = "—" if e.get("tuned_score") is None else \
            f"{'failed' if e.get('default_score') is None else format(e['default_score'], '.3g')} → {e['tuned_score']:.3g}"
        lines.append(f"| {label(n)} | {c} | {d} | {ts} | {g} | {sc} | {e.get('note', '')} |")
    return "\n".join(lines) + "\n"


def write_outputs(results, out_dir, t_end=4.0, sliding=None, tuned_trials=None, seed=0, robust=(0, 0.2)) -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "sample_rate.csv"
    with open(csv_path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["design", "discretization", "chain", "gains", "ts_max_s", "rms_e_final_at_ts_max_m",
                    "rms_e_final_continuous_m", "rms_e_final_1khz_m", "status_1khz", "rms_e_final_10khz_m",
                    "status_10khz", "evaluations", "note"])
        for o in results:
            c1, c10 = (o.cells.get(Ts) or _at(o, Ts) or ("", "") for Ts in (1e-3, 1e-4))
            w.writerow([o.design, o.discretization, o.chain, o.gains, "" if o.ts_max is None else f"{o.ts_max:.6g}",
                        "" if o.rms_at_ts_max is None else f"{o.rms_at_ts_max:.6g}", f"{o.rms_continuous:.6g}",
                        *(x if isinstance(x, str) else f"{x:.6g}" for x in (*c1, *c10)), len(o.points), o.note])
    md_path = out / "sample_rate.md"
    text = "# Sample-rate study\n\n" + to_markdown(results, t_end, tuned_trials, seed, robust)
    if any(o.gains == "tuned" for o in results):
        text += "\n## Tuned gains (" + tuned_mod.CACHE_NAME + ")\n\n" + gains_markdown(out)
    md_path.write_text(text)
    paths = {"csv": csv_path, "md": md_path, "figure": out / "sample_rate.png"}
    figure(results, paths["figure"])
    if any(o.gains == "tuned" for o in results):
        paths["figure_tuned"] = figure(results, out / "sample_rate_tuned.png", which="tuned")
    return paths


def _colours(n: int) -> list:
    """``n`` distinct colours of qualitative colormaps (tab10, tab20, then tab20 + tab20b + tab20c)."""
    if n <= 10:
        return list(colormaps["tab10"].colors[:n])
    if n <= 20:
        return list(colormaps["tab20"].colors[:n])
    pool = [*colormaps["tab20"].colors, *colormaps["tab20b"].colors, *colormaps["tab20c"].colors]
    return [pool[i % len(pool)] for i in range(n)]


def make_figure(results, discretization="implicit", which="default") -> Figure:
    """rms_e_final against T_s (log–log), one axes per chain and one line per design (its evaluated
    finished runs; × marks a run whose verdict is not ok, ★ the largest passing T_s), for the
    given discretization (the first of the results when it was not run) and gain set; a design
    with no finished run is named in a note under its axes."""
    sel = [o for o in results if o.gains == which]
    if sel and not any(o.discretization == discretization for o in sel):
        discretization = sel[0].discretization
    sel = [o for o in sel if o.discretization == discretization]
    chains = list(dict.fromkeys(o.chain for o in sel)) or ["ideal"]
    designs = list(dict.fromkeys(o.design for o in sel))
    colour = dict(zip(designs, _colours(len(designs))))
    width = max(10.0, 6.5 * len(chains))        # in: room for the title and a legend of every design
    fig = Figure(figsize=(width, 6.5), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(chains), squeeze=False)[0]
    drawn = set()
    for ax, chain in zip(axes, chains):
        left_out = []
        for o in (o for o in sel if o.chain == chain):
            pts = sorted((ts, v, s) for ts, v, s in o.points if math.isfinite(v))
            if not pts:
                left_out.append(f"{label(o.design)} ({', '.join(sorted({s for _, _, s in o.points}))})")
                continue
            ts, v, st = zip(*pts)
            drawn.add(o.design)
            ax.loglog(ts, v, marker="o", ms=3, color=colour[o.design], label=label(o.design),
                      gid=f"{chain}:{o.design}")
            bad = [(t_, v_) for t_, v_, s_ in pts if s_ != "ok"]
            if bad:
                ax.plot(*zip(*bad), ls="none", marker="x", ms=7, color=colour[o.design], label="_not ok")
            if o.ts_max is not None:
                ax.plot([o.ts_max], [o.rms_at_ts_max], ls="none", marker="*", ms=11, color=colour[o.design],
                        label="_largest passing")
        lo, hi = CHAINS[chain][1]
        ax.set(xlim=(lo / 1.5, hi * 1.5), xlabel="sample period $T_s$ (s)", ylabel="rms_e_final (m)")
        ax.set_title(f"{chain} chain" + (" (1 µm encoder, difference velocity, 32 N, 1-sample delay)"
                                          if chain == "realistic" else " (exact sensors)"), fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
        if left_out:
            ax.text(0.0, -0.14, "not shown (no finished run): " + "; ".join(left_out), transform=ax.transAxes,
                    fontsize="x-small", va="top", wrap=True)
    handles = [Line2D([], [], color=colour[d], marker="o", ms=3, label=label(d)) for d in designs if d in drawn]
    handles += [Line2D([], [], ls="none", marker="x", color="k", label="run not ok"),
                Line2D([], [], ls="none", marker="*", ms=9, color="k", label="largest passing $T_s$")]
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), int(width / 2.0)), fontsize="small")
    gains = "default gains" if which == "default" else "gains tuned at 1 kHz for each chain"
    fig.suptitle(f"Sampled loop, {discretization} update, {gains}: tracking error vs sample period", wrap=True)
    return fig


def figure(results, path, discretization="implicit", which="default"):
    """Save :func:`make_figure` to ``path``."""
    make_figure(results, discretization, which).savefig(path, dpi=120)
    return path
