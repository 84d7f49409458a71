"""``frictionlab sweep SPEC.toml --out DIR``: run a grid or Monte Carlo sweep on Dask."""
from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager

from .. import interrupt
from ..errors import ConfigError
from . import runner
from .runner import check_scheduler
from .runner import run_sweep
from .spec import load_spec
from .summary import make_figures
from .summary import print_summary
from .summary import summarize
from .summary import write_summary


def register(subparsers) -> None:
    """Add the ``sweep`` command."""
    p = subparsers.add_parser(
        "sweep", help="parameter grid or Monte Carlo robustness study on Dask (resumable)",
        description="Run every run of SPEC.toml (a base scenario plus [grid] or [monte_carlo] "
                    "dotted keys) on a Dask cluster; rows go to DIR/runs/ as batches finish, "
                    "then DIR/results.parquet, DIR/summary.csv/.md and DIR/figures/.")
    p.add_argument("spec", metavar="SPEC.toml", help="sweep specification")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="address of an existing Dask scheduler (default: a local cluster)")
    p.add_argument("--workers", type=int, metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--batch-size", type=int, metavar="N",
                   help="runs per Dask task (default: the spec's batch_size, else automatic)")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in DIR: run only the missing run indices")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true",
                   help="run even when the up-front estimate says the sweep would take very long or too much memory")
    p.set_defaults(func=_cmd_sweep)


def _cmd_sweep(args) -> int:
    from rich.console import Console


    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    if args.batch_size is not None and args.batch_size < 1:
        raise ConfigError(f"--batch-size must be >= 1, got {args.batch_size}")
    if args.scheduler is not None and args.workers is not None:
        raise ConfigError("--workers applies to the local cluster only; not with --scheduler")
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    spec = load_spec(args.spec)
    # Ctrl-C from here on: the rows written so far are kept; say how to continue
    args.interrupt_note = (" — the finished runs are saved; run the same command with --resume to continue"
                           if not args.resume else " — the finished runs are saved; run it again to continue")
    term = {"got": False}
    try:
        with _sigterm_like_sigint(term):
            outcome = run_sweep(spec, args.out, resume=args.resume, scheduler=args.scheduler,
                                workers=args.workers, batch_size=args.batch_size,
                                progress=not args.no_progress, force=args.force, announce=_announce)
    except KeyboardInterrupt:
        if not term["got"]:
            raise
        # a KeyboardInterrupt of the handler lost in a finalizer was remembered as a Ctrl-C
        # (interrupt._unraisable): this command ends as terminated, with one line
        interrupt._requested[0] = False
        print(f"frictionlab: terminated{args.interrupt_note}", file=sys.stderr)
        return TERMINATED_EXIT
    table, counts = summarize(outcome.results, outcome.n_runs)
    write_summary(table, counts, outcome.out)
    console = Console() if sys.stdout.isatty() else Console(width=120)
    print_summary(table, counts, console)
    if not args.no_figures:
        figs = make_figures(spec, outcome.results, outcome.out)
        console.print(f"figures: {', '.join(str(f) for f in figs) or 'none (no ok runs)'}")
    console.print(f"results: {outcome.out / 'results.parquet'} ({len(outcome.results)} rows; "
                  f"{outcome.ran} run now, batch size {outcome.batch_size or '-'}, "
                  f"{outcome.n_workers or '-'} workers, {outcome.elapsed_s:.1f} s)")
    if outcome.lost:
        print(f"frictionlab: {outcome.lost} runs not recorded (task failures: "
              f"{outcome.task_errors[0]}); run again with --resume", file=sys.stderr)
        return 1
    return 0


#: exit status after SIGTERM (128 + 15, as a shell reports a process ended by the signal)
TERMINATED_EXIT = 143


@contextmanager
def _sigterm_like_sigint(term: dict):
    """While the sweep runs, SIGTERM (``kill``, a batch system's time limit) ends it as Ctrl-C does:
    the loop stops, the tasks in flight are cancelled, the cluster is closed (no child survives, no
    leaked semaphore) and the finished rows stay for ``--resume``; ``term["got"]`` says it came.
    A second SIGTERM during that clean-up is ignored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_term(signum, frame):
        if term["got"]:
            return
        term["got"] = True
        runner._STOP[0] = True
        if not runner._IN_LOOP[0]:     # the loop polls _STOP; anywhere else: stop at once
            raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)
        runner._STOP[0] = False


def _announce(text: str) -> None:
    print(f"frictionlab: {text}", file=sys.stderr, flush=True)
