"""``reproduce``: run every paper/baseline scenario, draw Figs. 4.1–4.21, check the claims, write the report.

Output folder layout::

    figures/fig4_1.png … fig4_21.png   the chapter's figures, redrawn (--format svg|pdf: .svg or .pdf, and the .png)
    figures/<comparison>.png           baselines, high-gain LIP, derived-vs-printed, RMS bars
    experiments/<name>.png|.csv        canonical LuGre experiments (unless extras are off)
    models/model_<name>.png            friction characteristics (unless extras are off)
    models/presliding_memory.png       nested presliding loops: LuGre, elastoplastic, GMS (unless extras are off)
    metrics.csv, metrics.md            one row per scenario: metrics + status
    claims.md                          each Section 4 statement as a PASS/FAIL check with its numbers
    summary.json                       metrics + claims + timing, machine-readable
    report.html                        self-contained page (figures embedded)
"""
from __future__ import annotations

import csv
import datetime as _dt
import json
import os
import platform
import subprocess
import time
from pathlib import Path

from . import claims as claims_mod
from . import extras, figures
from . import investigate as investigate_mod
from . import html as html_mod
from . import servo as servo_mod
from .runner import Run, discover, run_one
from .html import UNITS
from ..study.emps import to_html
from ..study.sample_rate import CHAINS
from ..study.sample_rate import DESIGNS
from ..study.sample_rate import DISCRETIZATIONS
from ..study.sample_rate import run_study
from ..study import emps as emps_mod
from ..errors import ConfigError
from ..errors import SolverError
from ..interrupt import stop_workers
from ..outpath import check_output
from ..scenarios.loader import compile_scenario
from ..sim import budget
from ..sim.plotting import FORMATS as FIGURE_FORMATS
import frictionlab as fl

#: default output folder (relative to the working directory)
DEFAULT_OUT = "frictionlab-output"

METRIC_COLUMNS = ["scenario", "status", "t_end", "rms_e", "max_abs_e", "rms_e_final", "max_abs_e_final", "e_ss",
                  "settling_time_s", "rms_u", "max_abs_u", "tv_u", "steps", "rejected_steps", "wall_time_s",
                  "compile_time_s", "div_t", "div_channel", "div_value", "message"]


def errata_path() -> Path:
    """``docs/errata.md`` of the source tree the package was imported from."""
    import frictionlab

    return Path(frictionlab.__file__).resolve().parents[2] / "docs" / "errata.md"


def _versions() -> dict:
    import importlib.metadata as md

    import frictionlab

    v = {"frictionlab": frictionlab.__version__, "python": platform.python_version()}
    for pkg in ("numpy", "scipy", "numba", "matplotlib", "pandas"):
        try:
            v[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            v[pkg] = "?"
    root = Path(frictionlab.__file__).resolve().parents[2]
    if (root / ".git").exists():
        try:
            out = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                                 text=True, timeout=5)
            if out.returncode == 0:
                v["git"] = out.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            pass
    return v


def metric_row(run) -> dict:
    """One ``metrics.csv`` row of a :class:`~frictionlab.report.runner.Run`."""
    row = {"scenario": run.name, "status": run.status,
           "t_end": run.settings.get("simulation", {}).get("t_end"),
           "div_t": run.div_t, "div_channel": run.div_channel, "div_value": run.div_value,
           "message": run.message.replace("\n", " ")[:300]}
    if run.finished:
        # wall_time_s is the stepping only (as in the README); compilation is its own column
        for k, v in run.result.metrics.items():
            if k in METRIC_COLUMNS:
                row[k] = v
        row["compile_time_s"] = run.result.info.get("compile_time_s")
        row["t_end"] = run.result.info.get("t_end", row["t_end"])
    return row


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def write_metrics(rows, out_dir: Path) -> tuple[Path, Path]:
    csv_path, md_path = out_dir / "metrics.csv", out_dir / "metrics.md"
    with open(csv_path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=METRIC_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(r.get(k)) for k in METRIC_COLUMNS})

    cols = [c for c in METRIC_COLUMNS if c != "message"
            and (c in ("scenario", "status") or any(r.get(c) not in (None, "") for r in rows))]
    lines = ["# Metrics per scenario", "",
             "`rms_e_final`, `max_abs_e_final`, `e_ss` (mean of e): over the final window (`simulation.metric_window`, "
             "2 s, or the whole run if shorter). `wall_time_s`: the stepping only; `compile_time_s`: generating and "
             "compiling the loop (or loading it from the cache), never part of `wall_time_s`.", "",
             "| " + " | ".join(c + (f" ({UNITS[c]})" if c in UNITS else "") for c in cols) + " |",
             "|" + "---|" * len(cols)]
    for r in rows:
        cells = [(_cell(r.get(c)) if not isinstance(r.get(c), float) else f"{r[c]:.4g}") for c in cols]
        if r["status"] != "ok":
            cells[1] = f"**{r['status']}**"
        lines.append("| " + " | ".join(cells) + " |")
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        lines += ["", "## Failures", ""] + [f"- `{r['scenario']}`: {r['message']}" for r in failed]
    md_path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return csv_path, md_path


class _Progress:
    """A rich progress display on stderr (or nothing when disabled)."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self._p = None
        self._counts = {}

    def __enter__(self):
        if self.enabled:
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, SpinnerColumn, TextColumn,
                                       TimeElapsedColumn)

            self._p = Progress(SpinnerColumn(), TextColumn("[bold]{task.description:<12}"), BarColumn(),
                               MofNCompleteColumn(), TimeElapsedColumn(), TextColumn("{task.fields[item]}"),
                               console=Console(stderr=True), transient=False)
            self._p.__enter__()
        return self

    def __exit__(self, *exc):
        if self._p is not None:
            self._p.__exit__(*exc)

    def add(self, desc, total):
        if self._p is None:
            return None
        task = self._p.add_task(desc, total=total, item="")
        self._counts[task] = [0, total]
        return task

    def update(self, task, item="", advance=0):
        """Advance ``task`` — never past its total (a bar never shows 20/10)."""
        if self._p is not None and task is not None:
            done, total = self._counts[task]
            advance = max(0, min(advance, total - done))
            self._counts[task][0] += advance
            self._p.update(task, item=item, advance=advance)

    def log(self, text):
        if self._p is not None:
            self._p.console.print(text)


def _emps_html(emps_dir) -> str:

    return to_html(emps_dir)


def reproduce(out_dir=DEFAULT_OUT, t_end=None, only=None, progress=True, *, extras_on: bool = True,
              jobs: int = 1, overrides: dict | None = None, command: str | None = None,
              investigate: bool = True, sample_rate: bool = False, emps=None, force: bool = False,
              announce=None, fmt: str = "png") -> dict:
    """Run the chapter's scenarios and write the reproduction report into ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
        Output folder (created), default ``frictionlab-output``.
    t_end : float, optional
        Overrides ``simulation.t_end`` (s) of every scenario (a short horizon for CI).
    only : list of str, optional
        Scenario names (``paper/lugre-1`` or ``lugre-1``) to run instead of all of them.
    progress : bool
        Show a rich progress bar on stderr.
    extras_on : bool
        Also run the canonical LuGre experiments and the friction-model plots.
    jobs : int
        Scenarios simulated in parallel (separate processes); 1 = in this process.
    overrides : dict, optional
        ``{scenario name: {dotted key: value}}`` extra overrides (tests use it to force a failure).
    command : str, optional
        Text recorded as "command" in the report (the CLI passes its command line).
    investigate : bool
        For every claim that FAILs, run the variant simulations of :mod:`.investigate`
        (sampled loop, step, smoothing, printed law) and add their table to claims.md and the page.
    sample_rate : bool
        Also run the sample-rate study (:mod:`frictionlab.study.sample_rate`, several minutes)
        into ``out_dir/sample-rate``; its table and figure join the page's digital-servo section
        (a study already in that folder is shown either way).
    emps : bool or path-like, optional
        Also run the EMPS digital-twin study (:mod:`frictionlab.study.emps`, ~2 min) into
        ``out_dir/emps``; True looks for the data where ``frictionlab study emps`` does, a path
        names its folder.  The page shows a study found in that folder either way.
    force : bool
        Run scenarios whose up-front estimate (:mod:`frictionlab.sim.budget`) is above its limit.
    announce : callable, optional
        ``announce(text)`` receives the estimate when the simulations would take long.
    fmt : {"png", "svg", "pdf"}
        Format of ``figures/`` (Figs. 4.1–4.21, comparisons); with svg or pdf each also as PNG for the page.

    Returns
    -------
    dict
        ``out_dir`` (absolute Path), ``paths`` (name → Path of every file written), ``metrics``
        (scenario → row), ``claims`` (list of dicts), ``timing`` (s), ``status`` (scenario → status).

    Notes
    -----
    A divergence or error in one scenario is recorded (status, time and channel of the divergence)
    and the others still run; figures of a failed scenario show the part that ran and a red note.
    """
    t_start = time.perf_counter()
    if fmt not in FIGURE_FORMATS:
        raise ConfigError(f"figure format {fmt!r}: one of {', '.join(FIGURE_FORMATS)}")
    names = preflight(out_dir, t_end, only, jobs, overrides, force, announce)
    emps_data = None
    if emps is not None and emps is not False:
        emps_data = emps_mod.find_data(None if emps is True else emps)   # a clear DataError before any work
    out = Path(out_dir).resolve()
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    command = command or (f"frictionlab.report.reproduce(out_dir={str(out_dir)!r}, t_end={t_end!r}, "
                          f"only={only!r})")
    paths: dict[str, Path] = {}

    runs, paper_figs, comp_figs, exp_rows, model_rows, t_run = _run_and_draw(
        names, t_end, overrides or {}, max(1, int(jobs)), force, extras_on, out, fig_dir, progress, paths, fmt)

    # -------------------------------------------------------------------- tables, claims, page
    rows = [metric_row(r) for r in runs.values()]
    paths["metrics_csv"], paths["metrics_md"] = write_metrics(rows, out)
    claims, errata_lines, inv_rows, t_inv = _check_claims(runs, t_end, investigate, progress)
    header = _claims_header(command, len(runs), t_end)
    servo_rows = servo_mod.rows(runs)
    study_dir, emps_dir = out / "sample-rate", out / "emps"
    if sample_rate:
        _sample_rate_study(study_dir, jobs, progress)
    if emps_data is not None:
        _emps_study(emps_dir, emps_data, jobs, progress)
    _write_markdown(out, paths, servo_rows, claims_mod.to_markdown(claims, errata_lines, header)
                    + investigate_mod.to_markdown(inv_rows))

    timing = {"simulation_s": t_run["simulation_s"], "simulation_cpu_s": sum(r.wall_time_s for r in runs.values()),
              "jobs": jobs, "plotting_s": t_run["plotting_s"], "extras_s": t_run["extras_s"], "investigations_s": t_inv,
              "total_s": time.perf_counter() - t_start}
    ctx = {"claims": claims, "runs": runs, "errata_lines": errata_lines, "metric_columns": METRIC_COLUMNS,
           "metric_rows": rows, "paper_figures": paper_figs, "comparison_figures": comp_figs,
           "experiments": exp_rows, "models": model_rows, "errata_html": html_mod.errata_summary_html(errata_path()),
           "command": command, "date": _now(), "out_dir": out, "versions": _versions(), "t_end": t_end,
           "timing": timing, "investigations_html": investigate_mod.to_html(inv_rows) if investigate else None,
           "servo_html": servo_mod.to_html(servo_rows, study_dir), "emps_html": _emps_html(emps_dir)}
    summary = _write_page(out, ctx, inv_rows, paths, t_start)
    return {"out_dir": out, "paths": paths, "metrics": summary["metrics"], "claims": summary["claims"],
            "claims_text": claims_mod.to_text(claims), "timing": timing,
            "status": {n: r.status for n, r in runs.items()}}


def _run_and_draw(names, t_end, overrides: dict, jobs: int, force: bool, extras_on: bool, out: Path, fig_dir: Path,
                  progress, paths: dict, fmt: str = "png") -> tuple:
    """(runs, paper figures, comparison figures, experiment rows, model rows, timing): the
    simulations, the figures and (``extras_on``) the experiments and model plots, under one
    progress display; timing in s by ``simulation_s``, ``plotting_s``, ``extras_s``."""
    with _Progress(progress) as pg:
        task = pg.add("simulating", len(names))
        t0 = time.perf_counter()
        runs = _simulate_all(names, t_end, overrides, jobs, pg, task, force)
        t_sim = time.perf_counter() - t0

        t0 = time.perf_counter()
        paper_figs, comp_figs = _draw_figures(runs, fig_dir, pg, paths, fmt)
        t_plot = time.perf_counter() - t0

        t0 = time.perf_counter()
        exp_rows, model_rows = _run_extras(out, pg, paths) if extras_on else (None, None)
        t_extras = time.perf_counter() - t0
    return (runs, paper_figs, comp_figs, exp_rows, model_rows,
            {"simulation_s": t_sim, "plotting_s": t_plot, "extras_s": t_extras})


def _draw(draw, runs, title: str, path: Path, label: str, pg) -> Path:
    """Draw one figure into ``path``; one that fails becomes an error figure (and a red log line)."""
    try:
        draw(runs, title, path)
    except Exception as exc:  # noqa: BLE001 — one broken figure must not stop the report
        pg.log(f"[red]{label}: {type(exc).__name__}: {exc}[/red]")
        path = _error_figure(path, title, exc)
    return path


def _draw_figures(runs, fig_dir: Path, pg, paths: dict, fmt: str = "png") -> tuple:
    """(paper figures, comparison figures): Figs. 4.1–4.21 and the comparisons drawn into
    ``fig_dir`` as (number or stem, path, caption), in the format ``fmt`` (png, svg, pdf: beside
    an svg or pdf, its PNG for the page); their paths are added to ``paths``."""
    paper_specs, comp_specs = figures.paper_figure_specs(), figures.comparison_specs()
    task = pg.add("figures", len(paper_specs) + len(comp_specs))
    paper_figs = []
    for num, _scen, draw in paper_specs:
        path = fig_dir / f"fig4_{num}.{fmt}"
        pg.update(task, item=path.name)
        title = f"Fig. 4.{num}. {figures.CAPTIONS[num]}"
        paths[f"fig4_{num}"] = path = _draw(draw, runs, title, path, f"fig4_{num}", pg)
        paper_figs.append((num, path, figures.CAPTIONS[num]))
        pg.update(task, advance=1)
    comp_figs = []
    for stem, title, draw in comp_specs:
        path = fig_dir / f"{stem}.{fmt}"
        pg.update(task, item=path.name)
        paths[stem] = path = _draw(draw, runs, title, path, stem, pg)
        comp_figs.append((stem, path, title))
        pg.update(task, advance=1)
    return paper_figs, comp_figs


def _run_extras(out: Path, pg, paths: dict) -> tuple:
    """(experiment rows, model rows): the canonical LuGre experiments and the friction-model plots
    into ``out``; the figures' paths are added to ``paths``."""
    task = pg.add("extras", extras.count())
    step = lambda item: pg.update(task, item=item, advance=1)  # noqa: E731
    exp_rows = extras.run_experiments(out / "experiments", progress=step)
    model_rows = extras.run_model_plots(out / "models", progress=step)
    model_rows += extras.run_comparisons(out / "models", progress=step)
    for prefix, rows_ in (("experiment_", exp_rows), ("model_", model_rows)):
        for r in rows_:
            if r.get("figure"):
                paths[prefix + r["name"]] = Path(r["figure"])
    pg.update(task, item="done")
    return exp_rows, model_rows


def _check_claims(runs, t_end, investigate: bool, progress) -> tuple:
    """(claims, errata consequences, investigation rows, investigation time s): the verdicts of
    :mod:`.claims` on the runs' summaries and, with ``investigate``, the variant runs of the FAILs."""
    summaries = {n: r.summary() for n, r in runs.items()}
    claims = claims_mod.evaluate(summaries)
    errata_lines = claims_mod.errata_consequences(summaries)
    t0 = time.perf_counter()
    inv_rows = _investigate(claims, t_end, progress) if investigate else []
    return claims, errata_lines, inv_rows, time.perf_counter() - t0


def _write_markdown(out: Path, paths: dict, servo_rows: list, claims_md: str) -> None:
    """servo.md (when there are digital-servo rows) and claims.md into ``out``; their paths into ``paths``."""
    if servo_rows:
        paths["servo_md"] = out / "servo.md"
        paths["servo_md"].write_text(servo_mod.to_markdown(servo_rows), encoding="utf-8")
    paths["claims_md"] = out / "claims.md"
    paths["claims_md"].write_text(claims_md, encoding="utf-8")


def _investigate(claims, t_end, progress) -> list:
    """The variant runs of :mod:`.investigate` for every claim that FAILs (their table rows)."""
    failed = [c.id for c in claims if c.verdict == "FAIL"]
    with _Progress(progress) as pg:
        n_var = sum(len(investigate_mod.VARIANTS[c][1]) for c in failed if c in investigate_mod.VARIANTS)
        task = pg.add("investigating", max(1, n_var))
        return investigate_mod.run_investigations(
            failed, t_end, progress=lambda item: pg.update(task, item=item, advance=1))


def _sample_rate_study(study_dir: Path, jobs: int, progress) -> None:
    """The sample-rate study (:mod:`frictionlab.study.sample_rate`) into ``study_dir``."""

    with _Progress(progress) as pg:
        task = pg.add("sample-rate study", len(DESIGNS) * len(DISCRETIZATIONS) * len(CHAINS))
        run_study(study_dir, jobs=max(1, int(jobs)), progress=lambda item: pg.update(task, item=item, advance=1))


def _emps_study(emps_dir: Path, emps_data, jobs: int, progress) -> None:
    """The EMPS digital-twin study (:mod:`frictionlab.study.emps`) on ``emps_data`` into ``emps_dir``."""

    with _Progress(progress) as pg:
        task = pg.add("EMPS study", 1 + len(emps_mod.DESIGNS) * 51)
        emps_mod.run_study(emps_dir, emps_data, 50, 2019, max(1, int(jobs)), None,
                           lambda item: pg.update(task, item=item, advance=1))


def _claims_header(command: str, n_runs: int, t_end) -> str:
    """The first paragraph of claims.md: when and how the claims were checked."""
    horizon = f"t_end overridden to {t_end:g} s for every scenario" if t_end is not None else \
        "each scenario's own t_end"
    return (f"Produced {_now()} by `{command}`; {n_runs} scenarios ({horizon}). Tracking measure: "
            "`rms_e_final` (RMS of e over the last 2 s, or the whole run if shorter). N/A = a scenario the check "
            "needs was not run (see `--only`) or failed with a non-divergence error.")


def _write_page(out: Path, ctx: dict, inv_rows: list, paths: dict, t_start: float) -> dict:
    """Write report.html (the total time measured just before) and summary.json; returns the summary."""
    paths["report_html"] = out / "report.html"
    ctx["timing"]["total_s"] = time.perf_counter() - t_start
    paths["report_html"].write_text(html_mod.render(ctx), encoding="utf-8")
    summary = _summary(ctx, inv_rows)
    paths["summary_json"] = out / "summary.json"
    paths["summary_json"].write_text(json.dumps(summary, indent=1, default=_json_default), encoding="utf-8")
    return summary


def _summary(ctx: dict, inv_rows: list) -> dict:
    """``summary.json``: the page's numbers (metrics, claims, errata, timing) machine-readable."""
    exp_rows = ctx["experiments"]
    return {"out_dir": str(ctx["out_dir"]), "command": ctx["command"], "date": ctx["date"], "versions": ctx["versions"],
            "t_end": ctx["t_end"], "timing": ctx["timing"], "metrics": {r["scenario"]: r for r in ctx["metric_rows"]},
            "claims": [c.to_dict() for c in ctx["claims"]], "errata_consequences": ctx["errata_lines"],
            "investigations": inv_rows,
            "experiments": [_jsonable(r) for r in exp_rows] if exp_rows else None}


def preflight(out_dir, t_end, only, jobs, overrides, force: bool = False, announce=None) -> list[str]:
    """Check every option before anything runs: the output folder, ``t_end``, ``jobs``, the
    scenario names, and each scenario's up-front estimate (a scenario that would take hours or
    exhaust memory is refused unless ``force``; more steps than its budget always).  Returns the
    scenario names."""
    import math


    check_output(out_dir, "dir", "--out")
    if t_end is not None:
        if isinstance(t_end, bool) or not isinstance(t_end, (int, float)) or not math.isfinite(t_end) or t_end <= 0:
            raise ConfigError(f"--t-end must be a finite number > 0 (s), got {t_end!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError(f"--jobs must be an integer >= 1, got {jobs!r}")
    names = discover(only)

    total, budget_failures = 0.0, []
    with budget.forcing(force):
        for name in names:
            ov = dict((overrides or {}).get(name, {}))
            if t_end is not None:
                ov["simulation.t_end"] = float(t_end)
            try:
                setup = compile_scenario(fl.scenario(name).with_overrides(ov) if ov else fl.scenario(name))
                total += budget.check(setup, force).seconds
            except SolverError as exc:
                budget_failures.append(f"{name}: {exc}")
                continue   # a step budget too small for the horizon: recorded as solver_failed when run
            except ConfigError as exc:
                if "--force" in str(exc) or "RBF centres" in str(exc):
                    raise ConfigError(f"reproduce: {exc}") from None
                if t_end is not None:  # the scenario is fine at its own horizon: the option is wrong
                    try:
                        compile_scenario(fl.scenario(name))
                    except Exception:  # noqa: BLE001 - broken on its own: recorded for it when run
                        continue
                    raise ConfigError(f"--t-end {t_end:g}: {exc}") from None
                continue   # any other error is recorded for its scenario when run
    if names and len(budget_failures) == len(names):
        raise ConfigError(f"reproduce: no scenario can finish{f' at --t-end {t_end:g} s' if t_end else ''} "
                          f"(e.g. {budget_failures[0]})")
    if announce is not None and total > budget.ANNOUNCE_SECONDS:
        announce(f"reproduce: {len(names)} scenarios, simulations ≈ {budget.human_time(total / max(1, jobs))}"
                 + (f" on {jobs} jobs" if jobs > 1 else ""))
    return names


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity; ``os.cpu_count()`` where there is none)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _simulate_all(names, t_end, overrides, jobs, pg, task, force=False) -> dict:
    """``{name: Run}`` in the order of ``names``; ``jobs > 1`` runs them in worker processes."""
    runs = {}

    def done(name, r):
        runs[name] = r
        if not r.ok:
            pg.log(f"[red]{name}: {r.status}[/red] — {r.message[:160]}")
        pg.update(task, item=name, advance=1)

    if jobs == 1 or len(names) < 2:
        for name in names:
            pg.update(task, item=name)
            done(name, run_one(name, t_end, overrides.get(name), force))
        return runs
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    # the workers ignore SIGINT: Ctrl-C reaches the whole process group, and only this process
    # acts on it (it stops the workers) — no KeyboardInterrupt traceback from each of them
    ex = ProcessPoolExecutor(max_workers=min(jobs, len(names)), mp_context=mp.get_context("spawn"),
                             initializer=_ignore_sigint)
    try:
        futs = {ex.submit(run_one, name, t_end, overrides.get(name), force): name for name in names}
        pg.update(task, item=f"{min(jobs, len(names))} workers")
        for fut in as_completed(futs):
            name = futs[fut]
            try:
                r = fut.result()
            except Exception as exc:  # noqa: BLE001 — a dead worker is reported like any failure
                r = Run(name, "error", message=f"worker failed: {type(exc).__name__}: {exc}")
            done(name, r)
    except BaseException:
        stop_workers(ex)
        raise
    ex.shutdown(wait=True)
    return {name: runs[name] for name in names}


def _ignore_sigint() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _now() -> str:
    return _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M:%S %Z")


def _jsonable(row: dict) -> dict:
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in row.items() if k != "trace"}


def _json_default(o):
    if isinstance(o, Path):
        return str(o)
    try:
        return float(o)
    except (TypeError, ValueError):
        return str(o)


def _error_figure(path: Path, title: str, exc: Exception) -> Path:
    """A placeholder PNG saying the figure could not be drawn (keeps the file set complete)."""
    fig, ax = figures._new(1, 1)
    ax[0, 0].axis("off")
    ax[0, 0].text(0.5, 0.5, f"figure could not be drawn:\n{type(exc).__name__}: {exc}"[:300], color="red",
                  ha="center", va="center", wrap=True, transform=ax[0, 0].transAxes)
    fig.suptitle(title, fontsize="medium")
    figures.save(fig, path)
    return path

