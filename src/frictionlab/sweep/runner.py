"""Run a sweep on Dask: batches of runs per task, one Parquet part per finished batch, resumable.

The driver generates every run's inputs up front, skips the run indices already recorded in
``DIR/runs/`` and submits the rest in batches (a task runs a list of runs and returns their
rows), a few tasks per worker at a time: the next task is submitted as one finishes, so the
driver never plans more than the tasks in flight.  Batches are sized from the measured cost of
the runs (about :data:`TASK_SECONDS` of work each) unless a batch size is given.  As each task
finishes its rows are written at once, so a kill loses at most the batches in flight — which
``resume=True`` runs again.  A run that diverges or fails is a row
with ``status`` ``diverged`` / ``solver_failed`` / ``error`` and its message; it never stops the sweep.
"""
from __future__ import annotations

import math
import os
import re
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import interrupt
from ..errors import ConfigError
from ..sim.budget import forced
from ..sim.verdict import STATUSES as VERDICT_STATUSES
from .spec import SweepSpec, load_spec
from .store import SweepStore
from .batch import ENGINE_METRICS, METRIC_COLUMNS, OWN_WORKER_ENV, run_batch, run_one  # noqa: F401 - the sweep's names
from ..sim.budget import forcing
from ..outpath import check_output
from ..scenarios.loader import compile_scenario
from ..sim import budget

STATUSES = VERDICT_STATUSES
#: largest automatic batch
MAX_AUTO_BATCH = 32


def auto_batch_size(n_runs: int, n_workers: int) -> int:
    """Runs per task when the spec gives none.

    About 8 tasks per worker (so the load balances and a kill loses little), at most
    :data:`MAX_AUTO_BATCH` runs per task and at least one.  At a few milliseconds per run a
    batch of 32 costs ~0.1 s against Dask's ~1–3 ms per task.
    """
    return int(max(1, min(MAX_AUTO_BATCH, math.ceil(n_runs / (8 * max(1, n_workers))))))


def rows_frame(rows: list[dict], keys: tuple) -> pd.DataFrame:
    """Rows → DataFrame with a stable column order; metrics NaN for non-ok rows.

    Built column by column (the driver does this for every finished batch, on the cores the
    workers run on): ``run`` int64, ``message`` str, the inputs, ``status`` and ``run_time_s`` as
    pandas infers them, every other column float64 — the frame ``pd.DataFrame(rows)`` gives
    after those conversions, without inferring and converting every column of it."""
    front = list(_front(keys))
    rest = [c for c in dict.fromkeys(c for r in rows for c in r) if c not in front]
    inferred = {*keys, "status", "run_time_s"}
    data = {}
    for c in front + rest:
        col = [r.get(c, math.nan) for r in rows]
        if c == "run":
            data[c] = np.array(col, dtype=np.int64)
        elif c == "message":
            data[c] = pd.Series(col, dtype=object).fillna("").astype(str)
        elif c in inferred:
            data[c] = pd.Series(col)
        else:
            data[c] = np.array(col, dtype=np.float64)
    return pd.DataFrame(data)


@dataclass
class SweepOutcome:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    out : Path
        The sweep folder.
    results : pandas.DataFrame
        All recorded rows (``results.parquet``), sorted by run.
    n_runs : int
        Runs in the spec.
    ran : int
        Runs executed by this call (the rest were already recorded).
    lost : int
        Runs not recorded because their task itself failed (worker died …); run again with
        ``resume=True``.
    elapsed_s : float
        Wall time of the execution phase (submission to last part written).
    """

    out: Path
    results: pd.DataFrame
    n_runs: int
    ran: int
    lost: int = 0
    elapsed_s: float = 0.0
    batch_size: int = 0
    n_workers: int = 0
    task_errors: list = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return len(self.results) == self.n_runs and self.lost == 0


#: seconds to wait for an existing scheduler (a scheduler that answers at all does within a second;
#: nothing listening is refused at once, and distributed retries until this timeout)
CONNECT_TIMEOUT_S = 3.0
#: accepted ``--scheduler`` addresses: protocol://host[:port]
_SCHEDULER = re.compile(r"^(tcp|tls|inproc|ucx|ws|wss)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.\-]+)(:(\d+))?/?$")


def check_scheduler(address) -> str:
    """Validate a scheduler address (``tcp://HOST:PORT``) before connecting; returns it."""
    if not isinstance(address, str) or not address.strip():
        raise ConfigError(f"--scheduler must be an address such as tcp://HOST:8786, got {address!r}")
    m = _SCHEDULER.match(address.strip())
    if not m:
        raise ConfigError(f"--scheduler {address!r}: expected PROTOCOL://HOST:PORT, e.g. tcp://10.0.0.5:8786 "
                          f"(protocols tcp, tls, inproc, ucx, ws, wss)")
    if m.group(4) is not None and not 0 < int(m.group(4)) < 65536:
        raise ConfigError(f"--scheduler {address!r}: port {m.group(4)} is not in 1..65535")
    return address.strip()


@contextmanager
def _quiet_distributed(warnings_too: bool = True):
    """Keep distributed's shutdown chatter (closing comms, lost workers) off the user's terminal.

    ``warnings_too`` False: the loggers only (the whole life of a client: a Ctrl-C that reaches
    ``distributed.utils.sync`` before its future exists makes tornado log a NameError traceback
    from the cancel callback — seen once in a loaded test run; the sweep reports a lost or failed
    task itself)."""
    import logging
    import warnings

    loggers = [logging.getLogger(n) for n in ("distributed", "distributed.nanny", "distributed.worker",
                                              "distributed.scheduler", "distributed.core", "distributed.comm",
                                              "distributed.client", "tornado", "tornado.application", "asyncio")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        if warnings_too:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                yield
        else:
            yield
    finally:
        for lg, lv in zip(loggers, levels):
            lg.setLevel(lv)


#: dask configuration of the local cluster's processes (read from the environment at their start):
#: critical only — a task's own failure reaches the client as its exception, and at shutdown a
#: worker whose heartbeat outlives the scheduler logs "Failed to communicate with scheduler" at
#: ERROR level (seen on a loaded machine after Ctrl-C), which is not the user's business
#: worker's statistical profiler off: it samples the task thread's stack every 10 ms (the dashboard's
#: profile), Python work in every run of a sweep that nobody looks at
_WORKER_ENV = {"DASK_LOGGING__DISTRIBUTED": "critical", "DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED": "False"}
#: the local cluster's periodic housekeeping, slowed: the event-loop health tick (20 ms), the
#: system monitor (500 ms) and the nannies' memory monitor (100 ms) ran in every process of the
#: cluster — the scheduler's and the nannies' among them in the driver — on the cores the runs
#: need (docs/benchmarks.md)
HOUSEKEEPING = {"distributed.admin.tick.interval": "1s", "distributed.admin.system-monitor.interval": "5s",
                "distributed.worker.memory.monitor-interval": "1s"}
_WORKER_ENV.update({"DASK_" + k.upper().replace(".", "__").replace("-", "_"): v for k, v in HOUSEKEEPING.items()})
_WORKER_ENV[OWN_WORKER_ENV] = "1"      # (frictionlab.sweep.batch._quick_exit_at_close)


@contextmanager
def _children_ignore_sigint():
    """Start the local cluster's processes with SIGINT ignored (inherited through exec): Ctrl-C
    reaches the whole process group, but only this process acts on it — it cancels the work and
    closes the cluster — instead of every worker printing a KeyboardInterrupt traceback."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    # and the workers log nothing below critical (no "task cancelled" or lost-heartbeat lines when the cluster closes)
    env_old = {k: os.environ.get(k) for k in _WORKER_ENV}
    os.environ.update(_WORKER_ENV)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        for k, v in env_old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None, client=None):
    """A ``distributed.Client``: the one given, one connected to ``scheduler``, or a new
    ``LocalCluster`` with ``workers`` processes (default: one per core), one thread each.

    The local cluster's dashboard listens on a free port of 127.0.0.1 (never "port 8787 in use");
    closing — also after Ctrl-C — is quiet.
    """
    if client is not None:
        yield client
        return
    import distributed

    if scheduler is not None:
        address = check_scheduler(scheduler)
        try:
            with _quiet_distributed():
                c = distributed.Client(address, timeout=f"{CONNECT_TIMEOUT_S:g}s")
        except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError from a bad address
            msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ConfigError(f"--scheduler {scheduler!r}: cannot connect ({msg[:160]})") from None
        try:
            with _quiet_distributed(warnings_too=False):
                yield c
        finally:
            with _quiet_distributed():
                c.close()
        return
    n = workers or os.cpu_count() or 1
    if n < 1:
        raise ConfigError(f"--workers must be >= 1, got {n!r}")
    with _quiet_distributed(), _children_ignore_sigint(), distributed.dask.config.set(HOUSEKEEPING):
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address="127.0.0.1:0", host="127.0.0.1")
        c = distributed.Client(cluster)
    try:
        with _quiet_distributed(warnings_too=False):
            yield c
    finally:
        with _quiet_distributed():
            try:
                c.close(timeout=5)
                cluster.close(timeout=5)
            except Exception:  # noqa: BLE001 - closing after an interrupt: nothing left to report
                pass


def _n_workers(client) -> int:
    try:
        return max(1, len(client.scheduler_info().get("workers", {})))
    except Exception:  # noqa: BLE001
        return 1


def run_sweep(spec, out, *, resume: bool = False, client=None, scheduler: str | None = None,
              workers: int | None = None, batch_size: int | None = None, progress: bool = True,
              on_batch=None, run_fn=None, force: bool = False, announce=None) -> SweepOutcome:
    """Run (or resume) a sweep and write its folder.

    Parameters
    ----------
    spec : str, Path, dict or SweepSpec
        The sweep specification (see :mod:`frictionlab.sweep.spec`).
    out : str or Path
        Output folder.
    resume : bool
        Continue the sweep already in ``out`` (same spec hash required): only the run indices
        missing from ``out/runs/`` are executed.
    client : distributed.Client, optional
        Use this client; otherwise ``scheduler`` or a new LocalCluster with ``workers``.
    scheduler : str, optional
        Address of an existing Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"``.
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    batch_size : int, optional
        Runs per task; overrides the spec's ``batch_size``; default :func:`auto_batch_size`.
    progress : bool
        Show a rich progress bar (done / failed / rate / ETA) on stderr.
    on_batch : callable, optional
        Called with each finished batch's DataFrame after it is written.
    run_fn : callable, optional
        Replaces :func:`run_one` (used by the benchmark's overhead measurement).
    force : bool
        Run even when the up-front estimate (runs × per-run cost, results memory; each run's own
        estimate) is above its limit.
    announce : callable, optional
        ``announce(text)`` receives the estimate of a long sweep and notes (a stale lock taken
        over, a part set aside) before and while the work runs.

    Returns
    -------
    SweepOutcome

    Raises
    ------
    ConfigError
        Invalid spec, ``out`` holding another sweep or in use by one (locked), an invalid or
        unreachable scheduler, or a sweep the estimate refuses.
    """

    with forcing(force):
        sp: SweepSpec = load_spec(spec)
        check_output(out, "dir", "--out")
        if scheduler is not None:
            check_scheduler(scheduler)
        est = check_sweep_budget(sp, workers or (None if scheduler is not None or client else os.cpu_count()), force,
                                 announce)
        inputs = sp.inputs()
        store = SweepStore(out)
        bs_given = batch_size or sp.batch_size
        if bs_given is not None and bs_given < 1:
            raise ConfigError(f"batch size must be >= 1, got {bs_given!r}")
        with store.session(sp, inputs, resume, note=announce):
            done = store.done_runs(inputs, note=announce)
            todo = inputs[~inputs["run"].isin(done)]
            del inputs
            run = dict(ran=0, lost=0, task_errors=[], nw=0, bs=bs_given or 0)
            t_start = time.perf_counter()
            if len(todo):
                with dask_client(scheduler, workers, client) as c:
                    t_start = time.perf_counter()
                    _execute(c, sp, todo, store, run, bs_given, est["per_run_s"], run_fn, progress,
                             (len(done), _failed_so_far(store, done)), on_batch)
            elapsed = time.perf_counter() - t_start
            results = store.consolidate(list(_front(sp.keys)))
    return SweepOutcome(out=Path(out), results=results, n_runs=sp.n_runs, ran=run["ran"], lost=run["lost"],
                        elapsed_s=elapsed, batch_size=run["bs"], n_workers=run["nw"], task_errors=run["task_errors"])


#: seconds of work per task that automatic batches aim at (Dask's ~1–3 ms per task is then
#: negligible, and a kill loses about this much work per worker)
TASK_SECONDS = 1.0
#: tasks in flight per worker (one running, the next ones queued on it: no idle gap between tasks)
IN_FLIGHT_PER_WORKER = 3


def _execute(c, sp, todo, store, run, bs_given, per_run_est, run_fn, progress, before, on_batch) -> None:
    """Submit the runs of ``todo`` a few tasks at a time (:data:`IN_FLIGHT_PER_WORKER` per worker),
    write each finished batch at once, update ``run`` (ran, lost, task_errors, nw, bs).

    Only the tasks in flight exist at any moment, so the driver's memory and its planning time do
    not grow with the sweep; an interrupt cancels those few tasks.  Without a given batch size
    the batches are sized from the measured cost of the runs so far (:func:`next_batch_size`)."""
    import distributed

    nw = run["nw"] = _n_workers(c)
    keys = sp.keys
    source = _Batches(todo, keys, nw, bs_given, per_run_est)
    base_f = c.scatter(sp.base, broadcast=True, hash=False)
    futs = {}

    def submit(ac):
        b = source.next()
        if b is not None:
            run["bs"] = source.bs
            f = c.submit(run_batch, base_f, keys, b, run_fn, forced(), pure=False)
            futs[f] = b
            ac.add(f)

    ac = distributed.as_completed([])
    with _progress(progress, sp.n_runs, *before) as bar:
        try:
            for _ in range(IN_FLIGHT_PER_WORKER * nw):
                submit(ac)
            _IN_LOOP[0] = True
            while futs:
                # polled, not blocking: SIGTERM only sets _STOP while the loop runs (raised from its
                # handler it could land in a callback of distributed's and be lost); a Ctrl-C lost
                # in a finalizer is remembered by interrupt.requested()
                if interrupt.requested() or _STOP[0]:
                    raise KeyboardInterrupt
                if not ac.has_ready():
                    time.sleep(POLL_S)
                    continue
                fut = next(ac)
                batch = futs.pop(fut)
                try:
                    rows = fut.result()
                except Exception as exc:  # noqa: BLE001 - the task itself failed
                    run["lost"] += len(batch)
                    run["task_errors"].append(f"{type(exc).__name__}: {exc}")
                    bar(len(batch), 0, lost=len(batch))
                    submit(ac)
                    continue
                submit(ac)                              # the next task first: the worker never waits for the driver
                df = rows_frame(rows, keys)
                store.write_part(df)
                source.times.extend(df["run_time_s"].tolist()[-64:])
                run["ran"] += len(df)
                bar(len(df), int((df["status"] != "ok").sum()))
                if on_batch is not None:
                    on_batch(df)
        finally:
            _IN_LOOP[0] = False
            _cancel(c, futs)


class _Batches:
    """The batches of ``todo`` in order, each made when it is submitted, sized by ``bs_given`` or
    :func:`next_batch_size` from the run times in :attr:`times` (s)."""

    def __init__(self, todo, keys, n_workers, bs_given, per_run_est):
        self.runs, self.values = todo["run"].to_numpy(), todo[list(keys)]
        self.nw, self.bs_given, self.per_run_est = n_workers, bs_given, per_run_est
        self.times: list[float] = []
        self.i = self.bs = 0

    def next(self):
        """The next batch, ``[(run index, values in key order), …]``, or None when none is left."""
        i, n = self.i, len(self.runs)
        if i >= n:
            return None
        bs = self.bs = self.bs_given or next_batch_size(n - i, self.nw, self.times, self.per_run_est)
        self.i = i + bs
        return list(zip(self.runs[i:i + bs].tolist(), self.values.iloc[i:i + bs].itertuples(index=False, name=None)))


def _cancel(c, futs: dict) -> None:
    """Cancel the tasks still in flight (one call for all of them), quietly."""
    with _quiet_distributed():
        try:
            if futs:
                c.cancel(list(futs), force=True)
        except Exception:  # noqa: BLE001 - a closing or closed client: nothing left to cancel
            pass
        futs.clear()


#: set by the CLI's SIGTERM handler (:func:`frictionlab.sweep.cli`): the loop stops like on Ctrl-C
_STOP = [False]
#: whether the loop of :func:`_execute` runs (then the SIGTERM handler only sets :data:`_STOP`)
_IN_LOOP = [False]
#: seconds between two looks of the loop at its tasks
POLL_S = 0.02
#: automatic batches hold at most this many runs
MAX_BATCH = 2000


def next_batch_size(remaining: int, n_workers: int, times: list, per_run_est: float) -> int:
    """Runs in the next task: :data:`TASK_SECONDS` of work at the median measured run time of
    the last runs (``times``, s) — before any has finished, a first small batch of
    :func:`auto_batch_size` capped by the estimate ``per_run_est`` (s) —, and never more than a
    quarter of the remaining runs per worker (so the last tasks still spread over the workers)
    unless that is less than a fifth of a task's work."""
    if times:
        per = float(np.median(times[-256:]))
        bs = int(TASK_SECONDS / max(per, 1e-6))
    else:
        bs = min(auto_batch_size(remaining, n_workers), int(0.25 * TASK_SECONDS / max(per_run_est, 1e-6)))
    tail = math.ceil(remaining / (4 * max(1, n_workers)))
    if times:   # ... but not below a fifth of a task's work (tiny tasks cost a round trip each)
        tail = max(tail, int(0.2 * TASK_SECONDS / max(per, 1e-6)))
    return int(max(1, min(bs, MAX_BATCH, tail, remaining)))


def _front(keys) -> tuple:
    return ("run", *keys, "status", "message", *METRIC_COLUMNS, "run_time_s")


#: fallback per-run cost (s) when the estimate knows nothing better: Dask + overrides + metrics
RUN_OVERHEAD_S = 2e-3
#: a sweep is refused (unless forced) above this estimated wall time, s (the limit of one run,
#: :data:`frictionlab.sim.budget.REFUSE_SECONDS`)
SWEEP_REFUSE_SECONDS = budget.REFUSE_SECONDS
#: ... or above this estimated memory of its results table, bytes (the driver holds the whole table
#: once, when it writes results.parquet and the summary at the end; while the runs go on it holds
#: only the tasks in flight)
SWEEP_REFUSE_BYTES = 1.0e9
#: bytes per result cell (inputs, metrics, status) and per error message
_CELL_BYTES, _ERROR_BYTES = 8, 64


def estimate_sweep(sp: SweepSpec, workers: int | None = None) -> dict:
    """Up-front cost of a sweep: runs × the base scenario's estimate (:mod:`frictionlab.sim.budget`)
    divided over ``workers``, and the memory of its inputs and results tables."""

    est = budget.estimate(compile_scenario(sp.base))
    per_run = est.seconds + RUN_OVERHEAD_S
    n = sp.n_runs
    w = max(1, int(workers or 1))
    cols = len(sp.keys) + len(METRIC_COLUMNS) + 4
    return {"runs": n, "per_run_s": per_run, "workers": w, "seconds": n * per_run / w,
            "memory_bytes": float(n * (cols * _CELL_BYTES + _ERROR_BYTES)), "run": est}


def check_sweep_budget(sp: SweepSpec, workers=None, force: bool = False, announce=None) -> dict:
    """Refuse (unless forced) a sweep estimated above :data:`SWEEP_REFUSE_SECONDS` of wall time or
    :data:`SWEEP_REFUSE_BYTES` of results — a :class:`~frictionlab.errors.ConfigError` whose
    message is the estimate (time and memory) —; announce one above a minute."""

    e = estimate_sweep(sp, workers)
    per = e["per_run_s"]
    per_text = budget.human_time(per) if per >= 1 else f"{per * 1e3:.3g} ms"
    text = (f"sweep: {e['runs']:,} runs × ≈{per_text} on {e['workers']} worker(s) ≈ {budget.human_time(e['seconds'])}, "
            f"results ≈ {budget.human_bytes(e['memory_bytes'])}")
    over = []
    if e["seconds"] > SWEEP_REFUSE_SECONDS:
        over.append(f"longer than {budget.human_time(SWEEP_REFUSE_SECONDS)}; use fewer samples / grid points or more workers")
    if e["memory_bytes"] > SWEEP_REFUSE_BYTES:
        over.append(f"results above {budget.human_bytes(SWEEP_REFUSE_BYTES)}; split the sweep")
    if over and not (force or budget.forced()):
        raise ConfigError(f"{text} — {'; '.join(over)}; --force runs it anyway")
    if announce is not None and (over or e["seconds"] > budget.ANNOUNCE_SECONDS):
        announce(text + (" (forced)" if over else ""))
    return e


def _failed_so_far(store: SweepStore, done: set) -> int:
    if not done:
        return 0
    df = store.load_rows()
    return int((df["status"] != "ok").sum()) if "status" in df else 0


@contextmanager
def _progress(enabled: bool, total: int, done: int, failed: int):
    """Yield ``update(n_done, n_failed, lost=0)``; a rich bar on stderr when ``enabled``."""
    if not enabled:
        yield lambda n, f, lost=0: None
        return
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    state = {"failed": failed, "lost": 0, "t0": time.perf_counter(), "new": 0}
    cols = (TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
            TextColumn("failed {task.fields[failed]}"), TextColumn("{task.fields[rate]} runs/s"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*cols, console=Console(stderr=True), transient=False) as prog:
        task = prog.add_task("sweep", total=total, completed=done, failed=failed, rate="-")

        def update(n, f, lost=0):
            state["failed"] += f
            state["lost"] += lost
            state["new"] += n - lost
            dt = time.perf_counter() - state["t0"]
            shown = f"{state['failed']}" + (f" lost {state['lost']}" if state["lost"] else "")
            prog.update(task, advance=n, failed=shown,
                        rate=f"{state['new'] / dt:.1f}" if dt > 0 else "-")

        yield update
