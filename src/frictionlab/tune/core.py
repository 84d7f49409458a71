"""Tune a design's gains for the loop it runs in (``frictionlab tune``).

The search space is declared by the controller: every parameter built with
``b.param(..., tune=(lo, hi[, "log" | "linear"]))`` is tunable over that range, built-ins and
plugins alike; ``keys`` may name others (searched over [default/10, 10 × default] on a log scale).
The optimizer is optuna (TPE by default, CMA-ES with ``sampler="cmaes"`` when the ``cmaes``
package is present); its journal storage (``DIR/tune.journal``, optuna's file-based storage: the
SQLite one costs ~0.25 s per trial here) makes a run resumable.

Objective: a metric of :func:`frictionlab.sim.metrics.compute_metrics` (``rms_e_final`` by default,
m).  With ``robust = N`` every candidate runs on the nominal plant and on N Monte Carlo plants
(plant mass and every friction parameter scaled by independent factors uniform in
[1 − spread, 1 + spread], the same N plants for every candidate), and the score is
(mean + worst) / 2 over the N + 1 plants.  A candidate whose run on any plant is not ``ok``
(:mod:`frictionlab.sim.verdict`: saturated, unbounded, diverged, failed) scores as failed:
:data:`FAIL_FACTOR` × the default gains' score.  The default gains are the first trial, so the
tuned score is never worse than the default's on the tuner's own objective.
"""
from __future__ import annotations

import copy
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from ..errors import ConfigError, DivergenceError, FrictionlabError, SolverError
from ..interrupt import stop_workers
from ..scenarios.loader import Scenario, compile_scenario, scenario as load_scenario
from ..sim.simulate import simulate
from ..sweep.runner import METRIC_COLUMNS

#: a failed candidate scores this multiple of the default gains' score
FAIL_FACTOR = 1e3
#: up-front estimate above which a tuning run is refused unless forced, s
MAX_ESTIMATE_S = 3600.0
#: the database of a tuning run inside its output folder
DB_NAME = "tune.journal"


@dataclass(frozen=True)
class Knob:
    """One tunable gain: scenario key ``controller.<name>``, its default and search range."""

    name: str
    default: float
    lo: float
    hi: float
    scale: str
    unit: str = ""

    @property
    def key(self) -> str:
        return f"controller.{self.name}"


@dataclass
class Tuned:
    """Outcome of :func:`tune`.

    Attributes
    ----------
    best : dict
        Tuned value of every knob (SI units of its declaration).
    default_score, best_score : float
        The objective at the default and at the tuned gains (m for the error metrics).
    table : list of dict
        default vs tuned: ``plants`` ("nominal", "Monte Carlo mean", "Monte Carlo worst"), values.
    trials : int
        Trials in the study (this run's and any resumed ones).
    paths : dict
        Files written.
    """

    knobs: list
    best: dict
    default_score: float
    best_score: float
    objective: str
    table: list = field(default_factory=list)
    trials: int = 0
    paths: dict = field(default_factory=dict)


def knobs_of(sc: Scenario, keys=None, span: float | None = None) -> list[Knob]:
    """The tunable gains of ``sc``'s controller: those declared with ``tune=`` (``keys`` None or
    ``"auto"``), or the named ones.  With ``span`` (> 1), each gain whose value in ``sc`` is
    positive is searched over [value/span, value·span] on a log scale instead of its declared
    range (for a scenario whose gains are on another scale than the declarations', e.g. the EMPS
    twin's)."""
    knobs = _knobs(sc, keys)
    if span is None:
        return knobs
    if not (isinstance(span, (int, float)) and math.isfinite(span) and span > 1):
        raise ConfigError(f"span must be a finite number > 1, got {span!r}")
    return [Knob(k.name, k.default, k.default / span, k.default * span, "log", k.unit) if k.default > 0 else k
            for k in knobs]


def _knobs(sc: Scenario, keys) -> list[Knob]:
    setup = compile_scenario(sc)
    params = {p.name: p for p in setup.controller.params if p.configurable and not p.is_vector}
    if keys in (None, "auto", ["auto"]):
        out = [Knob(p.name, p.value[0], *p.tune, p.unit) for p in params.values() if p.tune]
        if not out:
            raise ConfigError(f"controller {setup.controller.type!r} declares no tunable parameter "
                              f"(b.param(..., tune=(lo, hi))); name them with --keys ({', '.join(params)})")
        return out
    out = []
    for k in keys:
        name = k.removeprefix("controller.")
        if name not in params:
            raise ConfigError(f"--keys {k!r}: controller {setup.controller.type!r} has no scalar parameter "
                              f"{name!r} (parameters: {', '.join(params)})")
        p = params[name]
        if p.tune:
            out.append(Knob(name, p.value[0], *p.tune, p.unit))
        elif p.value[0] > 0:
            out.append(Knob(name, p.value[0], p.value[0] / 10, p.value[0] * 10, "log", p.unit))
        else:
            raise ConfigError(f"--keys {k!r}: controller.{name} = {p.value[0]!r} declares no tune range and is not "
                              "positive (no default range [default/10, 10 x default])")
    return out


def monte_carlo_plants(sc: Scenario, n: int, spread: float, seed: int) -> list[dict]:
    """``n`` plant overrides: plant.m and every numeric friction parameter times U(1 ± spread)."""
    if not (0 <= spread < 1):
        raise ConfigError(f"--spread must be in [0, 1), got {spread!r}")
    setup = compile_scenario(sc)
    fr = {k: v for k, v in (sc.data.get("friction") or {}).items()
          if isinstance(v, (int, float)) and not isinstance(v, bool) and v != 0}
    if "from" in (sc.data.get("plant") or {}):     # an identified axis: its mass and friction live in the file
        fr = {p.name: p.value[0] for p in setup.friction.params
              if not p.is_vector and p.configurable and p.value[0] != 0} | fr
    base = {"plant.m": float(setup.m), **{f"friction.{k}": float(v) for k, v in fr.items()}}
    rng = np.random.default_rng(seed)
    plants, tries = [], 0
    while len(plants) < n:
        tries += 1
        if tries > 100 * max(n, 1):
            raise ConfigError(f"--spread {spread:g}: no valid perturbed plant in {tries - 1} draws")
        ov = {k: v * float(rng.uniform(1 - spread, 1 + spread)) for k, v in base.items()}
        try:
            compile_scenario(sc.with_overrides(ov))
        except ConfigError:          # e.g. a draw with fs < fc: not a plant of this model
            continue
        plants.append(ov)
    return plants


def evaluate(sc: Scenario, gains: dict, plants: list[dict], objective: str) -> dict:
    """The objective of ``gains`` (``{key: value}``) on the nominal plant and each of ``plants``.

    Returns ``{"values": [...], "statuses": [...], "messages": [...]}``; a failed plant's value is inf.
    """
    vals, stats, msgs = [], [], []
    for ov in [{}, *plants]:
        try:
            res = simulate(sc.with_overrides({**ov, **gains}))
        except DivergenceError as exc:
            vals.append(math.inf), stats.append("diverged"), msgs.append(str(exc))
            continue
        except SolverError as exc:
            vals.append(math.inf), stats.append("solver_failed"), msgs.append(str(exc))
            continue
        except FrictionlabError as exc:
            vals.append(math.inf), stats.append("error"), msgs.append(f"{type(exc).__name__}: {exc}")
            continue
        v = float(res.metrics[objective])
        vals.append(v if res.status == "ok" else math.inf)
        stats.append(res.status)
        msgs.append(res.info.get("status_message", ""))
    return {"values": vals, "statuses": stats, "messages": msgs}


def score(ev: dict, fail_score: float) -> float:
    """(mean + worst) / 2 over the plants (the nominal value alone without Monte Carlo plants);
    ``fail_score`` when any plant failed."""
    v = np.asarray(ev["values"], dtype=float)
    if not np.all(np.isfinite(v)):
        return fail_score
    return float(v[0]) if v.size == 1 else float(0.5 * (v.mean() + v.max()))


def _worker(args):
    sc, gains, plants, objective = args
    return evaluate(sc, gains, plants, objective)


def _check(objective, trials, robust, jobs):
    if objective not in METRIC_COLUMNS:
        raise ConfigError(f"--objective {objective!r} is not a metric ({', '.join(METRIC_COLUMNS)})")
    for flag, v, lo in (("--trials", trials, 1), ("--robust", robust, 0), ("--jobs", jobs, 1)):
        if not isinstance(v, int) or v < lo:
            raise ConfigError(f"{flag} must be an integer >= {lo}, got {v!r}")


def _sampler(name: str, seed: int):
    import optuna

    if name == "tpe":
        return optuna.samplers.TPESampler(seed=seed, multivariate=True)
    if name == "cmaes":
        try:
            import cmaes  # noqa: F401
        except ImportError:
            raise ConfigError("--sampler cmaes needs the cmaes package (pip install cmaes)") from None
        return optuna.samplers.CmaEsSampler(seed=seed)
    raise ConfigError(f"--sampler must be tpe or cmaes, got {name!r}")


def _open_study(out: Path, knobs, objective, robust, spread, seed, sampler, resume: bool):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    db = out / DB_NAME
    if db.exists() and not resume:
        raise ConfigError(f"{db} exists: add --resume to continue that tuning run, or choose another --out")
    if resume and not db.exists():
        raise ConfigError(f"--resume: {db} does not exist (nothing to continue)")
    setup = {"knobs": [[k.name, k.lo, k.hi, k.scale] for k in knobs], "objective": objective, "robust": robust,
             "spread": spread, "seed": seed}
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    storage = JournalStorage(JournalFileBackend(str(db)))
    study = optuna.create_study(study_name="tune", storage=storage, direction="minimize",
                                sampler=_sampler(sampler, seed), load_if_exists=resume)
    if resume:
        was = study.user_attrs.get("setup")
        if was != json.loads(json.dumps(setup)):
            raise ConfigError(f"--resume: {db} was a different tuning run ({was}); this one is {setup}")
    else:
        study.set_user_attr("setup", setup)
    return study


def _suggest(trial, knobs) -> dict:
    return {k.key: trial.suggest_float(k.name, k.lo, k.hi, log=k.scale == "log") for k in knobs}


def tune(sc, out, *, keys=None, objective: str = "rms_e_final", trials: int = 60, robust: int = 0,
         spread: float = 0.2, seed: int = 0, jobs: int = 1, sampler: str = "tpe", resume: bool = False,
         force: bool = False, progress=None, announce=None, span: float | None = None) -> Tuned:
    """Tune the gains of ``sc`` (a scenario name, path or :class:`Scenario`) for its own loop.

    Parameters
    ----------
    out : path
        Output folder: ``tune.journal`` (the optuna study), ``tuned.toml``, ``tune.md``, ``trials.csv``,
        ``convergence.png``.
    keys : list of str, optional
        Gains to tune (default: those the controller declares tunable).
    objective : str
        Metric to minimize (m for the error metrics, N for the effort metrics).
    trials : int
        Trials in the study in total (a resumed study runs the missing ones).
    robust, spread, seed : int, float, int
        Monte Carlo plants per candidate, their relative spread and seed (module docstring).
    jobs : int
        Candidates evaluated in parallel processes.
    progress : callable, optional
        ``progress(done, total, best)`` after each batch.
    span : float, optional
        Search each positive gain over [value/span, value·span] (log) instead of its declared range.
    """
    _check(objective, trials, robust, jobs)
    sc = sc if isinstance(sc, Scenario) else load_scenario(sc)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    knobs = knobs_of(sc, keys, span)
    plants = monte_carlo_plants(sc, robust, spread, seed) if robust else []
    t0 = time.perf_counter()
    ref = evaluate(sc, {}, plants, objective)
    per = (time.perf_counter() - t0) / (1 + len(plants))
    estimate = per * (1 + len(plants)) * trials / jobs
    if estimate > MAX_ESTIMATE_S and not force:
        raise ConfigError(f"tuning would take about {estimate / 3600:.1f} h ({trials} trials x {1 + len(plants)} "
                          f"runs of {per:.2g} s on {jobs} processes): fewer --trials/--robust, more --jobs, or --force")
    if announce:
        announce(f"tuning {', '.join(k.name for k in knobs)} of {sc.name} on {objective}: {trials} trials x "
                 f"{1 + len(plants)} plants, about {estimate:.0f} s")
    finite = [v for v in ref["values"] if math.isfinite(v)]
    ref_score = score(ref, math.nan)
    fail_score = FAIL_FACTOR * (ref_score if math.isfinite(ref_score) else max(finite, default=1.0))
    study = _open_study(out, knobs, objective, robust, spread, seed, sampler, resume)
    if not study.trials:
        study.enqueue_trial({k.name: min(max(k.default, k.lo), k.hi) for k in knobs})
    _run_trials(study, sc, knobs, plants, objective, trials, jobs, fail_score, progress)
    return _finish(study, sc, knobs, plants, objective, ref, out)


def _run_trials(study, sc, knobs, plants, objective, trials, jobs, fail_score, progress):
    import optuna

    left = trials - len([t for t in study.trials if t.state.is_finished()])
    pool = ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) if jobs > 1 else None
    try:
        while left > 0:
            batch = [study.ask() for _ in range(min(jobs, left))]
            gains = [_suggest(t, knobs) for t in batch]
            args = [(sc, g, plants, objective) for g in gains]
            evs = list(pool.map(_worker, args)) if pool else [_worker(a) for a in args]
            for t, ev in zip(batch, evs):
                t.set_user_attr("statuses", ev["statuses"])
                t.set_user_attr("values", [v if math.isfinite(v) else None for v in ev["values"]])
                bad = [m for s, m in zip(ev["statuses"], ev["messages"]) if s != "ok"]
                if bad:
                    t.set_user_attr("message", bad[0][:300])
                study.tell(t, score(ev, fail_score), state=optuna.trial.TrialState.COMPLETE)
            left -= len(batch)
            if progress:
                progress(trials - left, trials, study.best_value)
    except BaseException:
        if pool:
            stop_workers(pool)
        raise
    if pool:
        pool.shutdown()


def _finish(study, sc, knobs, plants, objective, ref, out) -> Tuned:
    best = {k.name: float(study.best_params[k.name]) for k in knobs}
    gains = {f"controller.{n}": v for n, v in best.items()}
    tuned_ev = evaluate(sc, gains, plants, objective)
    tuned_sc = sc.with_overrides(gains)
    data = copy.deepcopy(tuned_sc.data)        # (an override of controller.type would reset its section)
    for key, path in _absolute_refs(sc).items():
        sec, k = key.split(".")
        data[sec][k] = path
    tuned_sc = Scenario(sc.name, data, sc.root)
    paths = {"tuned": out / "tuned.toml", "table": out / "tune.md", "trials": out / "trials.csv",
             "figure": out / "convergence.png", "db": out / DB_NAME}
    paths["tuned"].write_text(tuned_sc.to_toml())
    study.trials_dataframe().to_csv(paths["trials"], index=False)
    table = _table(ref, tuned_ev, bool(plants))
    res = Tuned(knobs, best, score(ref, math.inf), study.best_value, objective, table, len(study.trials), paths)
    paths["table"].write_text(to_markdown(res, sc.name))
    _figure(study, objective, paths["figure"], sc.name)
    return res


def _absolute_refs(sc: Scenario) -> dict:
    """Overrides that make the scenario's relative file references (plugins ``file.py:Name``,
    trajectory files) absolute, so that the tuned TOML works from the output folder."""
    out = {}
    for key in ("controller.type", "friction.model", "trajectory.path"):
        ref = sc.get(key)
        if not isinstance(ref, str) or sc.root is None:
            continue
        path, sep, name = ref.partition(":") if ref.count(":") == 1 else (ref, "", "")
        if (path.endswith(".py") or key == "trajectory.path") and not Path(path).is_absolute() \
                and (Path(sc.root) / path).exists():
            out[key] = str((Path(sc.root) / path).resolve()) + sep + name
    return out


def _table(ref: dict, tuned: dict, robust: bool) -> list[dict]:
    def stats(ev):
        v = np.asarray(ev["values"], dtype=float)
        row = {"nominal": v[0], "nominal status": ev["statuses"][0]}
        if robust:
            mc = v[1:]
            row.update({"Monte Carlo mean": float(mc.mean()), "Monte Carlo worst": float(mc.max()),
                        "Monte Carlo not ok": sum(s != "ok" for s in ev["statuses"][1:])})
        return row

    return [{"gains": "default", **stats(ref)}, {"gains": "tuned", **stats(tuned)}]


def to_markdown(res: Tuned, name: str) -> str:
    """The default-vs-tuned table and the gains, as Markdown."""
    unit = "N" if res.objective.endswith("_u") else "s" if res.objective.endswith("_s") else "m"
    cols = [c for c in res.table[0] if c != "gains"]
    fmt = lambda v: (f"{v:.4g}" if isinstance(v, float) and math.isfinite(v) else "failed"  # noqa: E731
                     if isinstance(v, float) else str(v))
    lines = [f"# Tuning {name}: {res.objective} ({unit}), {res.trials} trials", "",
             "| gains | " + " | ".join(cols) + " |", "|---|" + "---:|" * len(cols)]
    lines += [f"| {r['gains']} | " + " | ".join(fmt(r[c]) for c in cols) + " |" for r in res.table]
    lines += ["", "| gain | default | tuned | range |", "|---|---:|---:|---|"]
    lines += [f"| {k.name}{f' ({k.unit})' if k.unit else ''} | {k.default:.4g} | {res.best[k.name]:.4g} | {k.lo:g} … {k.hi:g} {k.scale} |"
              for k in res.knobs]
    return "\n".join(lines) + "\n"


def _figure(study, objective, path, name):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    vals = np.array([t.value for t in study.trials if t.value is not None], dtype=float)
    ok = np.array([all(s == "ok" for s in t.user_attrs.get("statuses", ["ok"])) for t in study.trials
                   if t.value is not None])
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    n = np.arange(1, vals.size + 1)
    ax.semilogy(n[ok], vals[ok], "o", ms=3, color="tab:blue", label="trial")
    if (~ok).any():
        ax.semilogy(n[~ok], vals[~ok], "x", ms=4, color="tab:red", label="not ok (scored as failed)")
    ax.semilogy(n, np.minimum.accumulate(vals), "-", color="k", label="best so far")
    ax.axhline(vals[0], ls="--", color="gray", lw=1, label="default gains")
    ax.set_xlabel("trial")
    ax.set_ylabel(f"score: {objective} ({'N' if objective.endswith('_u') else 's' if objective.endswith('_s') else 'm'})")
    ax.set_title(f"frictionlab tune {name}")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
