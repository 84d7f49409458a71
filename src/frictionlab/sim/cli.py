"""``frictionlab run NAME``, ``frictionlab scenarios`` and ``frictionlab plot RUN``."""
from __future__ import annotations

import json
import sys
from pathlib import Path
from . import warm
from .budget import forcing
from ..cli import parse_set
from .plotting import FORMATS, save_plot
from .result import load_run
import frictionlab as fl


def register(sub):
    p = sub.add_parser("run", help="simulate one scenario (built-in name or TOML path)")
    p.add_argument("scenario", help="built-in name (e.g. paper/lugre-1) or path to a .toml file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="dotted-key override, e.g. --set controller.c1=80 (repeatable)")
    p.add_argument("--solver", choices=["engine", "reference"], help="override simulation.solver")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.add_argument("--out", help="write the result (NPZ + CSV) into this folder")
    p.add_argument("--plot", action="store_true",
                   help="also write a figure of the run (NAME.png) into --out, or the current folder")
    p.add_argument("--force", action="store_true",
                   help="run even when the up-front estimate says it would take very long or too much memory")
    p.set_defaults(func=_run)
    q = sub.add_parser("scenarios", help="list the built-in scenarios")
    q.set_defaults(func=_list)
    r = sub.add_parser("plot", help="plot a saved run (RUN.npz or a run --out folder): error, control, "
                                    "estimates, friction",
                       description="Plot a run saved by `frictionlab run NAME --out DIR` (the folder or its "
                                   ".npz file): position, tracking error, control, friction force and the "
                                   "controller's estimates vs time, with units.")
    r.add_argument("run", metavar="RUN", help="RUN.npz or a folder written by `frictionlab run … --out`")
    r.add_argument("--channels", metavar="A,B,…", help="one panel per channel, e.g. x,e,u (default: position, "
                   "error, control, friction force and estimates)")
    r.add_argument("--out", required=True, metavar="F.png", help="output image (.png, .pdf or .svg)")
    r.add_argument("--format", choices=FORMATS, default=None,
                   help="figure format (default: the suffix of --out; added to --out when it has none)")
    r.set_defaults(func=_plot)


def _run(args):

    with forcing(args.force):
        return _run_forced(args)


def _run_forced(args):

    ov = parse_set(args.set)
    if args.solver:
        ov["simulation.solver"] = args.solver
    res = warm.simulate(args.scenario, ov, force=args.force, announce=_announce)   # validated and run before
    if res is None:
        sc = fl.scenario(args.scenario)
        if ov:
            sc = sc.with_overrides(ov)
        res = fl.simulate(sc, force=args.force, announce=_announce)
    name = res.info["scenario"]
    stem = name.replace("/", "_")
    written = []
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        written.append(res.save(out / f"{stem}.npz"))
        res.to_dataframe().to_csv(out / f"{stem}.csv", index=False)
        written.append(out / f"{stem}.csv")
    if args.plot:
        from .plotting import save_plot

        written.append(save_plot(res, Path(args.out or ".") / f"{stem}.png"))
    for note in res.info.get("notes", []):
        print(f"frictionlab: note: {note}", file=sys.stderr)
    if args.json:
        print(json.dumps({"scenario": name, **res.metrics, "info": res.info}, default=float))
    else:
        m = res.metrics
        print(f"{name}: rms_e = {m['rms_e']:.4g} m, rms_e_final = {m['rms_e_final']:.4g} m, "
              f"max|e|_final = {m['max_abs_e_final']:.4g} m, e_ss = {m['e_ss']:.4g} m, "
              f"settling time {m['settling_time_s']:.4g} s, rms_u = {m['rms_u']:.4g} N, "
              f"{m['steps']} steps in {m['wall_time_s']:.3g} s")
        need = res.info.get("force_need")
        print(f"status: {res.status}" + (f" — {res.info['status_message']}" if res.status != "ok" else "")
              + (f"; the trajectory needs {need:.4g} N at its peak" if need else ""))
        for w in written:
            print(f"wrote {Path(w).resolve()}")
    return 0


def _announce(text: str) -> None:
    print(f"frictionlab: {text}", file=sys.stderr, flush=True)


def _list(args):
    """Name and full description of every built-in (read from the files, not simulated)."""
    import textwrap
    import tomllib
    from importlib import resources

    root = Path(str(resources.files("frictionlab.scenarios")))  # as scenarios.loader, without numpy
    for path in sorted(root.rglob("*.toml"), key=lambda p: str(p.relative_to(root).with_suffix(""))):
        name = str(path.relative_to(root).with_suffix(""))
        try:
            meta = tomllib.loads(path.read_text(encoding="utf-8")).get("meta", {})
        except (OSError, tomllib.TOMLDecodeError):
            meta = {}
        desc = " ".join(str(meta.get("description", "")).split())
        if name.split("/", 1)[0] == "emps":   # scenarios.loader.DATA_FOLDERS (not imported: no numpy here)
            desc = "[reads DATA_EMPS.mat: set FRICTIONLAB_DATA to its folder] " + desc
        lines = textwrap.wrap(desc, 96) or [""]
        print(f"{name:24s} {lines[0]}")
        for line in lines[1:]:
            print(f"{'':24s} {line}")
    return 0


def _plot(args):

    res = load_run(args.run)
    path = save_plot(res, args.out, args.channels, fmt=args.format)
    print(f"wrote {Path(path).resolve()}")
    return 0
