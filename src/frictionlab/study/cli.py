"""``frictionlab study sample-rate [--out DIR] [--t-end T] [--only NAME|FILE.toml|file.py:Name …] [--tuned]
[--trials N] [--jobs N]``, ``frictionlab study emps [--out DIR] [--data DIR] [--samples N] [--seed S]
[--only DESIGN …] [--tuned] [--trials N] [--jobs N]`` and ``frictionlab study tuned``."""
from __future__ import annotations

import math
from pathlib import Path

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from ..cli import _Parser
from ..errors import ConfigError
from ..report.runner import discover
from . import sample_rate as sr
from . import tuned
from . import emps


def register(subparsers) -> None:
    p = subparsers.add_parser("study", help="studies over many simulations (sample-rate, emps, tuned)")
    sub = p.add_subparsers(dest="study", metavar="STUDY")
    _register_sample_rate(sub)
    _register_emps(sub)
    _register_tuned(sub)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _register_sample_rate(sub) -> None:
    s = sub.add_parser("sample-rate", help="the largest sample period each design tolerates, per discretization",
                       description="For every chapter controller and baseline, under each discretization, the largest "
                       "sample period at which the sampled loop stays stable and within 2x its continuous rms_e_final: "
                       "ideal sensors, then a realistic chain (1 um encoder, 32 N, one-sample delay); with --tuned, again at gains "
                       "tuned for each chain, discretization and drive rate.")
    s.add_argument("--out", default="frictionlab-output/sample-rate", help="output folder")
    s.add_argument("--t-end", type=float, default=4.0, help="horizon of each run, s (default 4)")
    s.add_argument("--only", nargs="+", metavar="NAME", help="designs instead of all: built-in names, scenario TOML "
                   f"files, plugin controllers file.py:ClassName (on {sr.PLUGIN_BASE}'s plant and trajectory)")
    s.add_argument("--discretizations", nargs="+", choices=["implicit", "euler", "exact", "set-valued"],
                   help="instead of all four")
    s.add_argument("--chains", nargs="+", choices=["ideal", "realistic"], help="instead of both")
    s.add_argument("--tuned", action="store_true", help="also tune every design for each chain, discretization and "
                   "drive rate (frictionlab tune; cached in DIR/tuned_gains.json) and rank at the tuned gains")
    s.add_argument("--trials", type=int, default=30, help="with --tuned: trials per tuning run (default 30)")
    s.add_argument("--seed", type=int, default=0, help="with --tuned: seed of the sampler and the plants (default 0)")
    s.add_argument("--robust", type=int, default=0, metavar="N", help="with --tuned: tune on the robust objective "
                   "over N Monte Carlo plants (frictionlab tune --robust; default 0: the nominal plant)")
    s.add_argument("--spread", type=float, default=0.2, help="with --robust: relative spread of the plants (default 0.2)")
    s.add_argument("--jobs", type=int, default=1, help="searches in parallel processes (default 1)")
    s.add_argument("--no-progress", action="store_true")
    s.set_defaults(func=_sample_rate)


def _register_emps(sub) -> None:
    e = sub.add_parser("emps", help="the EMPS digital twin: validation, every design on it, Monte Carlo ranking",
                       description="Validate the EMPS twin (emps/cascade against the measured qm and vir), run every "
                       "chapter controller and baseline on it (tuned by the rule of frictionlab.study.emps) and over a "
                       "Monte Carlo of plants with the identified parameters +-20 %; writes emps.md/.json, "
                       "emps_runs.csv and figures.")
    e.add_argument("--out", default="frictionlab-output/emps", help="output folder")
    e.add_argument("--data", metavar="DIR", help="folder of DATA_EMPS.mat (default: $FRICTIONLAB_DATA, "
                   "../shared/data/emps, the working directory)")
    e.add_argument("--samples", type=int, default=50, help="Monte Carlo plants (default 50; 0: nominal only)")
    e.add_argument("--seed", type=int, default=2019, help="seed of the Monte Carlo draws (default 2019)")
    e.add_argument("--only", nargs="+", metavar="DESIGN", help="designs instead of all (pd, pid, …, lugre-3)")
    e.add_argument("--tuned", action="store_true", help="tune every design on the twin first (frictionlab tune around "
                   f"the rule's gains, x/÷{emps.TUNE_SPAN:g}, objective rms_e; cached in DIR/tuned_gains.json) and rank "
                   "at the tuned gains")
    e.add_argument("--trials", type=int, default=30, help="with --tuned: trials per design (default 30)")
    e.add_argument("--jobs", type=int, default=1, help="Monte Carlo runs in parallel processes (default 1)")
    e.add_argument("--force", action="store_true", help="run a study whose estimate is above the time or memory "
                   "limit (refused otherwise, with the estimate)")
    e.add_argument("--no-progress", action="store_true")
    e.set_defaults(func=_emps)


def _register_tuned(sub) -> None:
    t = sub.add_parser("tuned", help="every servo/ design at default and at gains tuned for its drive (1 and 10 kHz)",
                       description="Tune every servo/ design (frictionlab tune, its declared gains, rms_e_final) for its "
                       "own drive and print default vs tuned rms_e_final with each run's verdict; each design's tuning "
                       "is kept in DIR and resumed by a second run.")
    t.add_argument("--out", default="frictionlab-output/tuned", help="output folder")
    t.add_argument("--only", nargs="+", metavar="NAME", help="servo/ scenarios instead of all 28")
    t.add_argument("--trials", type=int, default=30, help="trials per design (default 30)")
    t.add_argument("--t-end", type=float, default=4.0, help="horizon of each tuning run, s (default 4)")
    t.add_argument("--seed", type=int, default=0, help="seed of the sampler (default 0)")
    t.add_argument("--jobs", type=int, default=1, help="designs tuned in parallel processes (default 1)")
    t.add_argument("--no-progress", action="store_true")
    t.set_defaults(func=_tuned)


def resolve_designs(only) -> tuple:
    """Designs from ``--only`` entries: built-in names (as :func:`~frictionlab.report.runner.discover`),
    scenario TOML files and plugin controllers ``file.py:Name`` (loaded now: a bad one is one ConfigError)."""
    out = []
    for want in map(str, only):
        if want.endswith(".py"):
            raise ConfigError(f"--only {want!r}: a plugin controller is given as file.py:ClassName")
        ref = sr._plugin_ref(want)
        if ref is not None:
            picked = [":".join(ref)]
        elif want.endswith(".toml") or Path(want).is_file():
            picked = [str(Path(want).resolve())]
        else:
            picked = discover([want])
        for p in picked:
            sr.load_design(p)
        out += [p for p in picked if p not in out]
    return tuple(out)


def _check_trials(args) -> None:
    for flag, v, lo in (("--trials", args.trials, 1), ("--jobs", args.jobs, 1), ("--seed", args.seed, 0),
                        ("--robust", getattr(args, "robust", 0), 0)):
        if v < lo:
            raise ConfigError(f"{flag} must be >= {lo}, got {v!r}")


def _sample_rate(args) -> int:
    if not (math.isfinite(args.t_end) and args.t_end > 2.0):
        raise ConfigError(f"--t-end must be a finite number > 2 s (the metric is the RMS over the last 2 s), got {args.t_end!r}")
    _check_trials(args)
    if not (math.isfinite(args.spread) and 0 <= args.spread < 1):
        raise ConfigError(f"--spread must be in [0, 1), got {args.spread!r}")
    designs = resolve_designs(args.only) if args.only else sr.DESIGNS
    discs = tuple(args.discretizations or sr.DISCRETIZATIONS)
    chains = tuple(args.chains or sr.CHAINS)
    n_tasks = len(designs) * len(discs) * len(chains)
    if args.tuned:
        n_tasks *= 2 + max(len(v) for v in sr.TUNE_AT.values())
    with Progress(TextColumn("sample-rate study"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  TextColumn("{task.description}"), disable=args.no_progress) as pg:
        task = pg.add_task("", total=n_tasks)

        def step(text):
            pg.update(task, advance=1, description=text)

        res = sr.run_study(Path(args.out), designs, discs, chains, args.t_end, max(1, args.jobs), step,
                           tuned=args.trials if args.tuned else None, seed=args.seed, robust=args.robust,
                           spread=args.spread)
        pg.update(task, completed=n_tasks)
    print(sr.to_markdown(res, args.t_end, args.trials if args.tuned else None, args.seed, (args.robust, args.spread)))
    if args.tuned:
        src = [o.source for o in res if o.gains == "tuned"]
        print(f"tuned gains: {src.count('tuned')} searches with gains tuned by this run, {src.count('cache')} with "
              f"gains reused from {Path(args.out).resolve() / tuned.CACHE_NAME}")
    print(f"wrote {Path(args.out).resolve()}/sample_rate.md, .csv, .png")
    return 0


def _tuned(args) -> int:
    names = tuned.designs()
    if args.only:
        bad = [n for n in args.only if n not in names]
        if bad:
            raise ConfigError(f"--only {bad[0]!r} is not a servo/ design at 1khz or 10khz (e.g. servo/1khz/lip-3)")
        names = list(args.only)
    for flag, v in (("--trials", args.trials), ("--jobs", args.jobs)):
        if v < 1:
            raise ConfigError(f"{flag} must be >= 1, got {v!r}")
    if not args.t_end > 2.0:
        raise ConfigError(f"--t-end must be > 2 s (the metric is the RMS over the last 2 s), got {args.t_end!r}")
    with Progress(TextColumn("study tuned"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  TextColumn("{task.description}"), disable=args.no_progress) as pg:
        task = pg.add_task("", total=len(names))
        rows = tuned.run_study(Path(args.out), names, args.trials, args.t_end, args.seed, args.jobs,
                               lambda n: pg.update(task, advance=1, description=n))
    print(tuned.to_markdown(rows, args.trials, args.t_end), end="")
    print(f"wrote {Path(args.out).resolve()}/tuned.md")
    return 0


def _emps(args) -> int:

    if args.samples < 0:
        raise ConfigError(f"--samples must be >= 0, got {args.samples!r}")
    if args.jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, got {args.jobs!r}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be an integer >= 0 (numpy's default_rng), got {args.seed!r}")
    designs = list(args.only or emps.DESIGNS)
    for d in designs:
        if d not in emps.DESIGNS:
            raise ConfigError(f"--only {d!r}: not an EMPS design (known: {', '.join(emps.DESIGNS)})")
    _check_trials(args)
    data = emps.find_data(args.data)
    emps.check(designs, args.samples, args.jobs, args.trials if args.tuned else None, data, args.force)
    total = 1 + len(designs) * (1 + args.samples + (1 if args.tuned else 0))
    with Progress(TextColumn("EMPS study"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  TextColumn("{task.description}"), disable=args.no_progress) as pg:
        task = pg.add_task("", total=total)
        summary = emps.run_study(Path(args.out), data, args.samples, args.seed, args.jobs, designs,
                                 lambda text: pg.update(task, advance=1, description=text),
                                 tuned=args.trials if args.tuned else None, force=args.force)
        pg.update(task, completed=total)
    print(emps.to_markdown(summary))
    print(f"wrote {Path(args.out).resolve()}/emps.md, emps.json, emps_runs.csv, emps_*.png")
    return 0
