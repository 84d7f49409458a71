"""Designs at gains tuned for the loop they run in: the cache of tuned gains every study shares,
and ``frictionlab study tuned`` (every servo/ design, default vs tuned).

:func:`tuned_gains` tunes each ``(key, scenario)`` by :func:`frictionlab.tune.tune` — the
controller's declared tunable gains, nominal plant, the default gains as trial 0 — and keeps
the result in ``DIR/tuned_gains.json`` (``CACHE_NAME``), each tuning run's optuna journal in
``DIR/tune/<key>/``.  An entry is reused, with no tuning, when its scenario's fingerprint (the
scenario's data and the content of every file it refers to: plugin controllers and friction
models, trajectory files), seed, objective, search span and trial count are those asked for; a
different trial count resumes the journal; a changed scenario, seed, objective or span
discards it and tunes afresh.  A controller that declares no tunable gain keeps its defaults
(the entry says so).

``frictionlab study tuned``: every servo/ design (the realistic chain: 1 µm encoder,
difference velocity, 32 N, one-sample delay, at 1 kHz and 10 kHz) tuned over a
``t_end``-second horizon, then run at the scenario's own horizon with the default and the
tuned gains.
"""
from __future__ import annotations

import hashlib
import json
import math
import re
import shutil
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from pathlib import Path

from ..errors import ConfigError, DivergenceError, FrictionlabError, SolverError
from ..interrupt import stop_workers
from ..scenarios.loader import Scenario, builtin_names, scenario
from ..sim.simulate import simulate
from ..tune import knobs_of, tune
from ..tune.core import DB_NAME

#: the drives of the ``study tuned`` table
RATES = ("1khz", "10khz")
#: the cache of tuned gains inside a study's output folder
CACHE_NAME = "tuned_gains.json"


# ---------------------------------------------------------------------------- the cache
def _referenced_files(sc: Scenario) -> list[Path]:
    """Files the scenario's behaviour depends on: plugin ``file.py:Name`` references and trajectory files."""
    out = []
    for key in ("controller.type", "friction.model", "trajectory.path"):
        ref = sc.get(key)
        if not isinstance(ref, str):
            continue
        path = ref.rsplit(":", 1)[0] if ref.count(":") == 1 and ".py:" in ref else ref
        if not (path.endswith(".py") or key == "trajectory.path"):
            continue
        p = Path(path)
        if not p.is_absolute() and sc.root is not None:
            p = Path(sc.root) / p
        if p.is_file():
            out.append(p)
    return out


def fingerprint(sc: Scenario) -> str:
    """sha256 of the scenario's data and of the content of every file it refers to."""
    h = hashlib.sha256(json.dumps(sc.data, sort_keys=True, default=str).encode())
    for p in _referenced_files(sc):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def _slug(key: str) -> str:
    return re.sub(r"[^A-Za-z0-9.-]+", "_", key).strip("_")[-80:] + "-" + hashlib.sha1(key.encode()).hexdigest()[:8]


def _settings(sc, trials, seed, objective, span, robust=0, spread=0.2) -> dict:
    out = {"fingerprint": fingerprint(sc), "trials": int(trials), "seed": int(seed), "objective": objective,
           "span": span}
    if robust:                    # (absent for nominal tuning: the caches written before these keys stay valid)
        out.update(robust=int(robust), spread=float(spread))
    return out


def tune_entry(sc: Scenario, folder, trials: int, seed: int, objective: str = "rms_e_final", span=None,
               fresh: bool = False, robust: int = 0, spread: float = 0.2) -> dict:
    """Tune ``sc`` into ``folder`` (resuming its journal unless ``fresh``) and return the cache entry:
    the settings, ``gains`` ({"controller.k": value}), ``default_score``, ``tuned_score`` and ``note``.
    ``robust``, ``spread``: the Monte Carlo plants of :func:`frictionlab.tune.tune`'s robust objective."""
    folder = Path(folder)
    entry = {**_settings(sc, trials, seed, objective, span, robust, spread), "gains": {}, "default_score": None,
             "tuned_score": None, "note": ""}
    try:
        knobs_of(sc)
    except ConfigError as exc:          # no declared tunable gain: the defaults are the design's gains
        entry["note"] = f"no tunable gains ({exc}); default gains kept"
        return entry
    if fresh and folder.exists():
        shutil.rmtree(folder)
    res = tune(sc, folder, objective=objective, trials=trials, seed=seed, span=span, robust=robust, spread=spread,
               resume=(folder / DB_NAME).exists(), force=True)
    entry["gains"] = {f"controller.{k}": float(v) for k, v in res.best.items()}
    entry["default_score"] = res.default_score if math.isfinite(res.default_score) else None
    entry["tuned_score"] = res.best_score if math.isfinite(res.best_score) else None
    if res.table[1]["nominal status"] != "ok" or res.table[1].get("Monte Carlo not ok"):
        entry["note"] = f"no candidate of {res.trials} is ok{' on every plant' if robust else ''}; the best is kept"
    return entry


def _load_cache(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _task(args):
    return tune_entry(*args)


#: tasks submitted to the pool per worker at a time (more are submitted as these finish): the
#: pool's futures and pickled arguments stay bounded, whatever the number of tasks
IN_FLIGHT_PER_WORKER = 4


def pool_map(fn, tasks, jobs: int):
    """Yield ``(i, fn(tasks[i]))`` as each completes, in ``jobs`` spawned processes, with at most
    :data:`IN_FLIGHT_PER_WORKER` × ``jobs`` tasks submitted at a time.  The workers
    ignore SIGINT: Ctrl-C reaches the whole process group and only this process acts on it — it
    terminates the workers and re-raises — so no worker prints a KeyboardInterrupt traceback (a
    spawned worker spends seconds importing, where a SIGINT used to land).  The initializer is
    ``signal.signal`` itself: unpickling a function of this module would import the heavy modules
    (pandas, matplotlib, sympy) before it runs, with SIGINT still live."""
    ex = ProcessPoolExecutor(jobs, mp_context=get_context("spawn"), initializer=signal.signal,
                             initargs=(signal.SIGINT, signal.SIG_IGN))
    todo = iter(enumerate(tasks))
    pending = {}

    def submit():
        for i, t in todo:
            pending[ex.submit(fn, t)] = i
            if len(pending) >= IN_FLIGHT_PER_WORKER * jobs:
                return

    try:
        submit()
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                yield pending.pop(f), f.result()
            submit()
    except BaseException:
        stop_workers(ex)
        raise
    ex.shutdown(wait=True)


def tuned_gains(items, out, trials: int, seed: int = 0, jobs: int = 1, progress=None,
                objective: str = "rms_e_final", span=None, robust: int = 0, spread: float = 0.2) -> tuple[dict, dict]:
    """Tuned gains of every ``(key, scenario)`` of ``items``, from ``out/tuned_gains.json`` when
    valid (module docstring), else tuned (in ``jobs`` processes) and written there.

    Returns ``(entries, stats)``: ``entries[key]`` the cache entry, ``stats`` the keys ``"tuned"``
    and ``"reused"`` (lists of keys).  ``progress(key)`` after each entry.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / CACHE_NAME
    cache = _load_cache(path)
    entries, todo, stats = {}, [], {"tuned": [], "reused": []}
    for key, sc in items:
        want, have = _settings(sc, trials, seed, objective, span, robust, spread), cache.get(key)
        if isinstance(have, dict) and all(have.get(k) == v for k, v in want.items()):
            entries[key] = have
            stats["reused"].append(key)
            if progress:
                progress(key)
            continue
        same_run = isinstance(have, dict) and all(have.get(k) == want[k] for k in want if k != "trials") and \
            all(k in want for k in ("robust", "spread") if k in have)
        todo.append((key, (sc, out / "tune" / _slug(key), trials, seed, objective, span, not same_run, robust, spread)))

    def done(key, entry):
        entries[key] = cache[key] = entry
        stats["tuned"].append(key)
        path.write_text(json.dumps(cache, indent=1, sort_keys=True))
        if progress:
            progress(key)

    if jobs > 1 and len(todo) > 1:
        for i, entry in pool_map(_task, [args for _, args in todo], jobs):
            done(todo[i][0], entry)
    else:
        for key, args in todo:
            done(key, _task(args))
    return entries, stats


# ---------------------------------------------------------------------------- study tuned
def designs() -> list[str]:
    """Every servo/ scenario at the two drive rates (the saturating variant left out)."""
    return [n for n in builtin_names() if n.split("/")[0] == "servo" and n.split("/")[1] in RATES
            and "saturating" not in n]


def _run(sc: Scenario, gains: dict) -> tuple[float, str]:
    try:
        r = simulate(sc.with_overrides(gains))
    except DivergenceError:
        return math.inf, "diverged"
    except SolverError:
        return math.inf, "solver_failed"
    except FrictionlabError:
        return math.inf, "error"
    return float(r.metrics["rms_e_final"]), r.status


def run_study(out, names=None, trials: int = 30, t_end: float = 4.0, seed: int = 0, jobs: int = 1,
              progress=None) -> list[dict]:
    """Tune every design of ``names`` (default :func:`designs`) over a ``t_end`` horizon (cached in
    ``out``), run it at its own horizon at default and tuned gains; write ``tuned.md`` in ``out``."""
    names = list(names or designs())
    out = Path(out)
    full = {n: scenario(n) for n in names}
    items = [(n, full[n].with_overrides({"simulation.t_end": t_end})) for n in names]
    entries, _ = tuned_gains(items, out, trials, seed, jobs, progress)
    rows = []
    for n in names:
        e = entries[n]
        rows.append({"design": n, "default": _run(full[n], {}), "tuned": _run(full[n], e["gains"]),
                     "gains": {k.removeprefix("controller."): v for k, v in e["gains"].items()}, "note": e["note"]})
    (out / "tuned.md").write_text(to_markdown(rows, trials, t_end))
    return rows


def _cell(v) -> str:
    rms, status = v
    if status != "ok":
        return status if not math.isfinite(rms) else f"{1e3 * rms:.3g} ({status})"
    return f"{1e3 * rms:.3g}"


def to_markdown(rows: list[dict], trials: int, t_end: float) -> str:
    """default vs tuned rms_e_final (mm) per design and drive rate."""
    by = {r["design"]: r for r in rows}
    base = list(dict.fromkeys(r["design"].split("/")[-1] for r in rows))
    rates = [c for c in RATES if any(r["design"].split("/")[1] == c for r in rows)]
    lines = [f"rms_e_final (mm, the last 2 s of each scenario's 10 s) of every design on the realistic chain (1 µm "
             f"encoder, difference velocity, 32 N, one-sample delay) at its default gains and at gains tuned for that "
             f"drive ({trials} trials of frictionlab tune over a {t_end:g} s horizon). A status other than ok is "
             "printed with the number (the run finished but its verdict is not ok).", "",
             "| design | " + " | ".join(f"{c} default | {c} tuned" for c in rates) + " |",
             "|---|" + "---:|---:|" * len(rates)]
    for d in base:
        cells = []
        for c in rates:
            r = by.get(f"servo/{c}/{d}")
            cells += [_cell(r["default"]), _cell(r["tuned"])] if r else ["", ""]
        lines.append(f"| {d} | " + " | ".join(cells) + " |")
    notes = [f"- {r['design']}: {r['note']}" for r in rows if r.get("note")]
    return "\n".join(lines + ([""] + notes if notes else [])) + "\n"
