"""``frictionlab reproduce``: run every paper/baseline scenario and write the reproduction report."""
from __future__ import annotations

import math
import shlex
import sys
from ..sim.plotting import FORMATS as FIGURE_FORMATS
from ..errors import ConfigError
from .pipeline import reproduce, usable_cores

#: up to this many scenarios (--only) run in this process by default
FEW_SCENARIOS = 4


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "reproduce", help="re-run the chapter's Section 4: figures 4.1-4.21, metrics, claims, report.html",
        description="Run every paper/, baseline/ and servo/ scenario, redraw Figs. 4.1-4.21, check the claims of "
                    "Section 4 and Remarks 4.1-4.4, and write metrics.csv/.md, claims.md and a self-contained "
                    "report.html into the output folder. The claims are also printed on stdout.")
    p.add_argument("--out", default="frictionlab-output", metavar="DIR",
                   help="output folder (default: ./frictionlab-output)")
    p.add_argument("--t-end", type=float, default=None, metavar="T",
                   help="override simulation.t_end (s) of every scenario, e.g. 0.5 for a quick check")
    p.add_argument("--only", nargs="+", default=None, metavar="NAME",
                   help="run only these scenarios (paper/lugre-1 or lugre-1)")
    p.add_argument("--no-extras", action="store_true",
                   help="skip the canonical LuGre experiments and the friction-model plots")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="simulate N scenarios in parallel worker processes (default: the cores this process "
                        f"may use, or 1 for --only with up to {FEW_SCENARIOS} scenarios; 1 runs everything in this process)")
    p.add_argument("--no-investigate", action="store_true",
                   help="skip the variant runs that investigate each failing claim")
    p.add_argument("--sample-rate", action="store_true",
                   help="also run the sample-rate study (several minutes; its table and figure join the report)")
    p.add_argument("--emps", nargs="?", const="", default=None, metavar="DATA_DIR",
                   help="also run the EMPS digital-twin study (~2 min; the folder of DATA_EMPS.mat, default "
                        "$FRICTIONLAB_DATA or ../shared/data/emps); its section joins the report")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--format", choices=FIGURE_FORMATS, default="png",
                   help="format of the figures in DIR/figures (default png; svg or pdf also write a PNG of each, "
                        "which report.html embeds)")
    p.add_argument("--force", action="store_true",
                   help="run even when the up-front estimate says a scenario would take very long or too much memory")
    p.set_defaults(func=_run)


def _run(args) -> int:

    if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
        raise ConfigError(f"--t-end must be a finite number > 0 (s), got {args.t_end!r}")
    command = "frictionlab reproduce --out " + shlex.quote(args.out)
    if args.t_end is not None:
        command += f" --t-end {args.t_end:g}"
    if args.only:
        command += " --only " + " ".join(shlex.quote(n) for n in args.only)
    if args.no_extras:
        command += " --no-extras"
    if args.no_investigate:
        command += " --no-investigate"
    if args.format != "png":
        command += f" --format {args.format}"
    if args.sample_rate:
        command += " --sample-rate"
    if args.emps is not None:
        command += " --emps" + (" " + shlex.quote(args.emps) if args.emps else "")
    if args.jobs is not None and args.jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, got {args.jobs!r}")
    if args.jobs is not None:
        command += f" --jobs {args.jobs}"
    else:   # a worker starts in seconds (imports, kernels from the cache): a few scenarios run faster here
        args.jobs = 1 if args.only and len(args.only) <= FEW_SCENARIOS else usable_cores()
    out = reproduce(args.out, t_end=args.t_end, only=args.only, progress=not args.no_progress,
                    extras_on=not args.no_extras, jobs=args.jobs, command=command,
                    investigate=not args.no_investigate, sample_rate=args.sample_rate,
                    emps=None if args.emps is None else (args.emps or True), force=args.force, announce=_announce,
                    fmt=args.format)
    print(out["claims_text"])
    bad = [n for n, s in out["status"].items() if s != "ok"]
    if bad:
        listed = ", ".join(f"{n} ({out['status'][n]})" for n in bad)
        print(f"scenarios not ok: {listed}")
    print(f"report: {out['paths']['report_html']}")
    print(f"output written to {out['out_dir']}")
    return 0


def _announce(text: str) -> None:
    print(f"frictionlab: {text}", file=sys.stderr, flush=True)
