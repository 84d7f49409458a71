"""``frictionlab export c SCENARIO [--set key=value …] --out DIR [--check RUN.csv]`` and
``frictionlab export mujoco [--scenario S | --model MODEL.toml] --out actuator.xml``."""
from __future__ import annotations

import sys
from pathlib import Path
from ..cli import parse_set
from ..errors import ConfigError
from ..scenarios.loader import compile_scenario
from .build import compile_replay, find_cc, read_run_csv, relative_error, replay
from .c import REALS, REFERENCES, generate_c
from .loop import float_check
from .mujoco import export_mujoco
import frictionlab as fl


def register(subparsers) -> None:
    p = subparsers.add_parser("export", help="export a scenario's digital controller (C) or its LuGre plant (MuJoCo)")
    sub = p.add_subparsers(dest="target", metavar="TARGET")
    c = sub.add_parser("c", help="C99 controller: fl_controller.h/.c and fl_replay.c",
                       description="Write fl_controller.h / fl_controller.c (fl_init, fl_step) and fl_replay.c for the "
                       "scenario's controller, its parameters and its discretization (simulation.loop = sampled).")
    c.add_argument("scenario", help="built-in name (e.g. paper/lip-3) or path to a .toml file")
    c.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="dotted-key override, e.g. --set simulation.loop=sampled (repeatable)")
    c.add_argument("--out", required=True, help="folder to write the C files into")
    c.add_argument("--reference", choices=REFERENCES, default="input",
                   help="input (default, a drive): fl_step(s, x_meas, v_est, x_d, v_d, a_d) takes the reference from "
                   "the caller; compiled (replay): fl_step(s, t, x_meas, v_est) evaluates the scenario's trajectory")
    c.add_argument("--real", choices=REALS, default="double",
                   help="double (default) or float: single precision, checked in closed loop against the double C "
                   "(needs a C compiler); a design whose float loop departs beyond its tolerance is refused")
    c.add_argument("--force", action="store_true",
                   help="with --real float: write it even if the float loop departs beyond its tolerance (a warning)")
    c.add_argument("--check", metavar="RUN.csv",
                   help="also compile fl_replay (cc -std=c99 -Wall -Wextra -Werror -O2) and replay this CSV of "
                   "'frictionlab run … --set simulation.dt_out=Ts --out DIR' (columns t, x_meas, v_est, u_cmd; "
                   "and xd, vd, ad for --reference input)")
    c.set_defaults(func=_export_c)
    mj = sub.add_parser("mujoco", help="MJCF model: the plant's mass and its LuGre friction as MuJoCo's dcmotor",
                        description="Write an MJCF model (MuJoCo >= 4): the plant's mass on a slide or hinge joint "
                        "and a passive dcmotor actuator with lugre=\"stiffness damping coulomb static stribeck\" and "
                        "sigma2 in damping, translated to the joint's units. LuGre (alpha = 'stribeck') only: it is "
                        "MuJoCo's form exactly.")
    src = mj.add_mutually_exclusive_group(required=True)
    src.add_argument("--scenario", metavar="S", help="built-in name (e.g. paper/lugre-1) or .toml path: its "
                     "[friction], plant.m and [initial]")
    src.add_argument("--model", metavar="MODEL.toml", help="a [friction] file (what 'frictionlab identify ... "
                     "--save MODEL.toml' writes); needs --mass")
    mj.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                    help="dotted-key override of the scenario, e.g. --set friction.fs=2 (repeatable)")
    mj.add_argument("--mass", type=float, metavar="KG", help="moving mass in kg (with --model only)")
    mj.add_argument("--joint", choices=["slide", "hinge"], default="slide",
                    help="slide (default: x in m, N) or hinge (theta = x/r in rad, N*m; needs --radius)")
    mj.add_argument("--radius", type=float, metavar="R", help="hinge transmission radius r in m/rad (x = r theta)")
    mj.add_argument("--timestep", type=float, metavar="H",
                    help="option/timestep in s (default 0.1*min(sqrt(m/sigma0), m/sigma1))")
    mj.add_argument("--out", required=True, metavar="FILE.xml", help="the MJCF file to write")
    mj.set_defaults(func=_export_mujoco)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _export_c(args) -> int:
    import numpy as np


    sc = fl.scenario(args.scenario)
    ov = parse_set(args.set)
    if ov:
        sc = sc.with_overrides(ov)
    if args.check and args.real == "float":
        raise ConfigError("--check replays a run bit for bit, which only the double build can: check the float build "
                          "in closed loop (what --real float does) or drop --check")
    setup = compile_scenario(sc)
    exp = generate_c(setup, reference=args.reference, real=args.real)
    if args.real == "float" and _float_refused(setup, args.force):
        return 2
    paths = exp.write(args.out)
    out = Path(args.out).resolve()
    print(f"{sc.name}: controller {setup.controller.type!r}, discretization {exp.discretization!r}, "
          f"Ts = {exp.Ts:g} s, {len(exp.state_names)} states, reference {exp.reference}, {exp.real}")
    print(f"wrote {', '.join(str(p.name) for p in paths)} to {out}")
    if args.check:
        prog = compile_replay(out)
        cols = read_run_csv(args.check, exp.Ts, reference=exp.reference == "input")
        t, x, v, u = cols[:4]
        uc = replay(prog, t, x, v) if exp.reference == "compiled" else replay(prog, x, v, *cols[4:])
        rel = float(np.max(relative_error(uc, u))) if u.size else 0.0
        print(f"replayed {u.size} samples of {args.check}: max relative |u_cmd(C) - u_cmd(run)| = {rel:.3g}")
        return 0 if rel <= 1e-9 else 1
    print(f"build: cc -std=c99 -Wall -Wextra -Werror -O2 -o {out}/fl_replay {out}/fl_replay.c {out}/fl_controller.c -lm")
    return 0


def _float_refused(setup, force: bool) -> bool:
    """--real float: run the float and the double C in the sampled loop (frictionlab.export.loop);
    True (refused, one line on stderr) when the float loop departs beyond its tolerance and not
    ``force`` (then a one-line warning).  Without a compiler: a one-line note, not refused."""
    if find_cc() is None:
        print(f"frictionlab: warning: {setup.name}: the float32 loop is not checked against double (no C compiler)",
              file=sys.stderr)
        return False
    fc = float_check(setup)
    if fc.ok:
        print(fc.line())
        return False
    if force:
        print(f"frictionlab: warning: {fc.line()}; written anyway (--force)", file=sys.stderr)
        return False
    print(f"frictionlab: error: {fc.line()}: single precision refused for this design (--real double, or --force)",
          file=sys.stderr)
    return True


def _export_mujoco(args) -> int:

    exp = export_mujoco(args.scenario, args.out, model_file=args.model, mass=args.mass,
                        overrides=parse_set(args.set) if args.set else None, joint=args.joint,
                        radius=args.radius, timestep=args.timestep)
    what = args.scenario if args.scenario else args.model
    where = (f"hinge joint, r = {exp.radius:g} m/rad, J = {exp.inertia:g} kg*m^2" if exp.joint == "hinge"
             else f"slide joint, m = {exp.mass:g} kg")
    print(f"{what}: LuGre -> dcmotor lugre=\"{' '.join(f'{q:.6g}' for q in exp.lugre)}\" "
          f"damping={exp.damping:.6g}; {where}; timestep {exp.timestep:.3g} s")
    print(f"wrote {Path(args.out).resolve()}")
    return 0
