"""``frictionlab identify`` — identify friction from a measurement file.

    frictionlab identify DATA [--preset emps] [--model coulomb-viscous-offset|asymmetric|lip:sgn,v,...]
                         [--method idim-ls|stribeck|lugre|presliding] [--validate DATA2] [--out DIR] [--json]
                         [--hold auto|zoh|none] [--save AXIS.toml]
    frictionlab identify LOG.json [LOG …] --preset xl330 [--model m1..m6] [--validate LOG …] [--save servo.toml]
                         (smart-servo logs: :mod:`frictionlab.servo.cli`)
    frictionlab identify DATA --method presliding [--kind hysteresis|response] [--mass KG]
                         [--set friction.model=lugre|gms|… --set friction.KEY=VALUE …] [--free NAMES]
                         [--windows reversals --distance M] [--ratio R]
"""
from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np

from ..errors import ConfigError, FrictionlabError
from .api import SLIDING_MODEL, lugre_from_measurement, stribeck_from_rows
from .data import load_measurement
from .idim import IdimOptions, build_rows, idim_ls, relative_error_percent
from .lugre_fit import simulate_force
from .report import write_figures, write_numbers, write_presliding_figure
from .save import assumed_parameters, save_model
from .validate import LOOP_TOLERANCE_PERCENT, check_cascade_loop, simulate_cascade_loop, validate_inverse
from ..servo.options import SERVO_PRESETS, add_identify_arguments, single_file_args
from ..system.evaluate import build_definition
from .presliding import fit_presliding
from ..cli import parse_set
from ..models.registry import resolve
from .presliding import reversal_windows
from .signals import central_derivatives
from .signals import lowpass_zero_phase


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "identify",
        help="identify friction parameters from measured data (IDIM-LS, Stribeck, LuGre)",
        description="Identify friction from a .mat or .csv measurement: inverse-model least squares, "
        "Stribeck curve fits or LuGre simulation-error fits, optionally validated on a second file.",
    )
    p.add_argument("data", nargs="+", help="measurement file (.mat or .csv; --preset xl330: bam JSON logs)")
    p.add_argument("--preset", choices=["emps", *SERVO_PRESETS], help="signal mapping of a known data set (emps: t, qm, force=gtau*vir)")
    p.add_argument("--time", help="expression for time, s (default 't')")
    p.add_argument("--position", help="expression for position, m (default 'q')")
    p.add_argument("--force", help="expression for force, N, e.g. 'gtau*vir' (default 'force')")
    p.add_argument("--model", help="inverse model: coulomb-viscous-offset (default), asymmetric, or lip:sgn,v,... (xl330: m1..m6)")
    p.add_argument("--method", default="idim-ls", choices=["idim-ls", "stribeck", "lugre", "presliding"],
                   help="idim-ls (default), stribeck, lugre (sliding data), or presliding: the dynamic "
                        "parameters of a friction model from small-amplitude data")
    p.add_argument("--form", default="gaussian", choices=["exponential", "gaussian", "tustin", "lorentzian"],
                   help="Stribeck form for --method stribeck (default gaussian)")
    p.add_argument("--free", default=None,
                   help="parameters to fit for --method lugre (default sigma0,sigma1; add sigma2,fc,fs,vs) and "
                        "--method presliding (default: lugre sigma0,sigma1; gms k, the element stiffnesses on a "
                        "geometric break-away grid, 'k,ratio' fits its ratio too; k[2] one entry of a vector)")
    g = p.add_argument_group("presliding (--method presliding)")
    g.add_argument("--kind", choices=["hysteresis", "response"], default=None,
                   help="hysteresis: the force column is the friction force along the measured displacement; "
                        "response: it is the force applied to a mass (--mass) whose displacement is measured "
                        "(default: response with --preset emps, else hysteresis)")
    g.add_argument("--mass", type=float, default=None, help="mass for --kind response, kg (emps: IDIM-LS M)")
    g.add_argument("--set", action="append", metavar="friction.KEY=VALUE", default=[],
                   help="the friction model and its fixed / initial values, as in a scenario's [friction] table: "
                        "friction.model=gms, friction.fs=1.5 … (repeatable; default lugre at (4.1), "
                        "emps: fc = fs = Fc and sigma2 = Fv of IDIM-LS)")
    g.add_argument("--windows", choices=["none", "reversals"], default=None,
                   help="response: fit the whole record from rest (none) or the windows around the velocity "
                        "reversals (default: reversals with --preset emps, else none)")
    g.add_argument("--distance", type=float, default=None,
                   help="--windows reversals: largest displacement from the reversal kept, m (default 5e-5)")
    g.add_argument("--ratio", type=float, default=2.0,
                   help="gms: ratio of the geometric grid of break-away displacements (default 2)")
    _add_row_arguments(p)
    p.add_argument("--validate", metavar="DATA2", nargs="+", help="second measurement for validation (same mapping)")
    add_identify_arguments(p)
    p.add_argument("--out", metavar="DIR", help="write figures and numbers (JSON + CSV) here")
    p.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    p.add_argument("--save", metavar="AXIS.toml", help="write the identified axis (mass, friction model, offset; "
                   "each value fitted or assumed) that a scenario simulates with [plant] from = \"AXIS.toml\"")
    p.set_defaults(func=run)


def _add_row_arguments(p) -> None:
    """The options of the regression rows: filter, decimation, trimming, and the force's hold."""
    p.add_argument("--cutoff", type=float, default=50.0, help="Butterworth cut-off, Hz (default 50)")
    p.add_argument("--order", type=int, default=4, help="Butterworth order (default 4)")
    p.add_argument("--decimation", type=int, default=20, help="decimation factor of the rows (default 20)")
    p.add_argument("--trim", type=int, default=None, help="samples trimmed at each end (default 10·fs/cutoff)")
    p.add_argument("--hold", choices=["auto", "zoh", "none"], default=None,
                   help="how the force acts between samples: zoh (a drive's command held over each sample: aligned "
                        "by half a sample), none (the force at the sample instants); default auto: the preset's "
                        "(emps: none), else zoh for a uniformly sampled log")


def _clean(obj):
    """Make a summary JSON-safe (numpy → float, non-finite → None)."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if np.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def run(args) -> int:
    """``frictionlab identify``: load the measurement, fit by ``--method``, report (see :func:`_report`);
    a servo preset (``--preset xl330``) fits a smart servo's logs (:mod:`frictionlab.servo`)."""
    if args.preset in SERVO_PRESETS:
        if args.hold is not None:
            raise ConfigError(f"--hold applies to .mat/.csv measurements, not --preset {args.preset} logs")
        from ..servo.cli import run_identify

        return run_identify(args)
    single_file_args(args)
    mapping = {"t": args.time, "q": args.position, "force": args.force}
    meas = load_measurement(args.data, preset=args.preset, mapping=mapping)
    _check_method_options(args)
    val = load_measurement(args.validate, preset=args.preset, mapping=mapping) if args.validate else None
    opts = IdimOptions(cutoff_hz=args.cutoff, order=args.order, decimation=args.decimation, trim=args.trim,
                       hold=args.hold or "auto")
    if not 0 < opts.cutoff_hz < meas.fs / 2:
        raise ConfigError(f"--cutoff must be in (0, {meas.fs / 2:g}) Hz for {meas.source}, got {opts.cutoff_hz!r}")
    if args.method == "presliding":
        return _run_presliding(args, meas, opts)
    if args.free is None:
        args.free = "sigma0,sigma1"

    with warnings.catch_warnings(record=True) as wlist:
        warnings.simplefilter("always")
        idim, fit, summary, curves = _SLIDING_FITS[args.method](args, meas, opts)
        if val is not None:
            summary["validation_relative_error_percent"], summary["validation"] = \
                _validation(args, idim, fit, val, opts)
    caught = [str(w.message).splitlines()[0] for w in wlist]

    def figure(out):
        vfig = None
        if val is not None:
            vrows, vy = idim.predict(val)
            vfig = (vrows.t, vrows.y, vy)
        write_figures(out, *curves, title=f"{meas.source}: {args.method} ({summary.get('model', summary.get('form', ''))})",
                      validation=vfig)
    return _report(args, summary, caught, meas.source, figure)


def _check_method_options(args) -> None:
    """ConfigError for a presliding option given with another ``--method``, or ``--validate`` with presliding."""
    if args.method != "presliding":
        for opt, value in (("--kind", args.kind), ("--mass", args.mass), ("--windows", args.windows),
                           ("--distance", args.distance), ("--set", args.set or None)):
            if value is not None:
                raise ConfigError(f"{opt} applies to --method presliding, not --method {args.method}")
    if args.method == "presliding" and args.validate:
        raise ConfigError("--validate is not available with --method presliding")
    if args.method == "presliding" and args.hold is not None:
        raise ConfigError("--hold applies to the sliding methods (idim-ls, stribeck, lugre), not --method presliding")


def _idim_rows(args, meas, opts):
    """(IDIM-LS result, its rows, friction-force points τ − M q̈ (N), a velocity grid (m/s) without 0)."""
    idim_model = args.model if args.method == "idim-ls" else SLIDING_MODEL
    idim = idim_ls(meas, idim_model, opts)
    rows = build_rows(meas, idim.regressor, opts)
    f_points = rows.y - idim.parameters["M"] * rows.ddq
    vgrid = np.linspace(rows.dq.min(), rows.dq.max(), 400)
    return idim, rows, f_points, vgrid[vgrid != 0]


def _fit_idim(args, meas, opts):
    """``--method idim-ls``: (idim, None, summary, figure curves)."""
    idim, rows, f_points, vgrid = _idim_rows(args, meas, opts)
    yhat = rows.X @ idim.theta
    f_curve = idim.regressor.friction(idim.theta, vgrid)
    return idim, None, idim.to_dict(), (rows.t, rows.y, yhat, rows.dq, f_points, vgrid, f_curve)


def _fit_stribeck(args, meas, opts):
    """``--method stribeck``: a Stribeck curve through the steady-velocity points of the IDIM-LS rows."""
    idim, rows, f_points, vgrid = _idim_rows(args, meas, opts)
    fit, v_pts, F_pts = stribeck_from_rows(rows, idim, args.form)
    summary = fit.to_dict() | {"data": meas.source, "idim": idim.to_dict()}
    pred = idim.parameters["M"] * rows.ddq + fit.predict(rows.dq)
    return idim, fit, summary, (rows.t, rows.y, pred, v_pts, F_pts, vgrid, fit.predict(vgrid))


def _fit_lugre(args, meas, opts):
    """``--method lugre``: LuGre by simulation error on the undecimated rows, started from IDIM-LS."""
    idim, _, _, _ = _idim_rows(args, meas, opts)
    free = tuple(s.strip() for s in args.free.split(",") if s.strip())
    fit, full, target = lugre_from_measurement(meas, idim, opts, free)
    summary = fit.to_dict() | {"data": meas.source, "idim": idim.to_dict()}
    fl = simulate_force(full.dq, meas.dt, fit.params)
    pred = idim.parameters["M"] * full.ddq + fl + idim.parameters.get("offset", 0.0)
    return idim, fit, summary, (full.t, full.y, pred, full.dq, target, full.dq, fl)


#: --method → its fit: (args, measurement, IdimOptions) → (idim, fit or None, summary, figure curves)
_SLIDING_FITS = {"idim-ls": _fit_idim, "stribeck": _fit_stribeck, "lugre": _fit_lugre}


def _validation(args, idim, fit, val, opts):
    """(relative error %, the summary's ``validation`` entry) of the fit on the second measurement:
    the inverse model, the Stribeck force, and the closed-loop replay when the file has the drive's loop."""

    vres = validate_inverse(idim, val)
    vinfo = {"data": val.source, "n_rows": vres["n_rows"], "inverse_model_relative_error_percent": vres["relative_error_percent"]}
    if args.method == "stribeck":
        vrows = build_rows(val, idim.regressor, opts)
        M = idim.parameters["M"]
        vinfo["stribeck_force_relative_error_percent"] = relative_error_percent(vrows.y, M * vrows.ddq + fit.predict(vrows.dq))
    if {"qg", "vir", "kp", "kv"} <= set(val.signals) and idim.model in ("coulomb-viscous-offset", "asymmetric"):
        loop = check_cascade_loop(val)
        if loop["relative_error_percent"] <= LOOP_TOLERANCE_PERCENT:
            fwd = simulate_cascade_loop(idim, val)
            fwd.pop("series")
            vinfo["forward_simulation"] = fwd
        else:
            vinfo["forward_simulation"] = None
            vinfo["forward_simulation_skipped"] = (f"controller law reproduces vir only to "
                                                   f"{loop['relative_error_percent']:.3g} %; loop structure not established")
    return vres["relative_error_percent"], vinfo


def _report(args, summary: dict, caught: list, source: str, figure=None) -> int:
    """Warnings to stderr, then --out / --save / --json or the human summary."""
    for msg in caught:
        print(f"frictionlab: warning: {msg}", file=sys.stderr)
    if caught:
        summary["warnings"] = caught
    summary = _clean(summary)
    if args.out:
        out = Path(args.out)
        if figure is not None:
            figure(out)
        write_numbers(out, summary)
    saved = None
    if args.save:
        saved = save_model(args.save, summary, source)
    if args.json:
        print(json.dumps(summary))
    else:
        _print_human(summary)
        if saved is not None:
            print(f"  saved the axis to {saved} (a scenario simulates it with [plant] from = \"{saved.name}\"; "
                  f"[friction] from = \"{saved.name}\" takes the friction alone)")
            held = assumed_parameters(summary)
            if held:
                print("  assumed, not fitted: " + "; ".join(
                    f"{k} = {_g(v, '.6g') if isinstance(v, float) else v}{' ' + u if u else ''} ({why})"
                    for k, v, u, why in held))
    return 0


#: default --distance of --windows reversals, m (a few presliding distances fs/σ0; EMPS: 23 samples a window)
REVERSAL_DISTANCE_M = 5e-5


def _run_presliding(args, meas, opts) -> int:
    """``--method presliding``: :func:`~frictionlab.identify.presliding.fit_presliding` on the file."""

    emps = args.preset == "emps"
    kind, windows, distance = _presliding_options(args, emps)
    summary: dict = {}
    force = meas.force
    mass = args.mass
    user = _friction_settings(args.set)
    name = user.get("model", "lugre")
    table = {}
    with warnings.catch_warnings(record=True) as wlist:
        warnings.simplefilter("always")
        if emps:            # the inverse model gives the mass, the offset and the sliding friction
            mass, force, table, summary["idim"] = _emps_start(meas, opts, name, mass)
        table = {**table, **user}
        model = build_definition(table) if table else "lugre"
        wins = v0 = None
        if windows == "reversals":
            wins, v0, summary["windows"] = _reversals(meas, opts, distance)
        fit = fit_presliding(meas.t, meas.q, force, kind=kind, model=model, free=args.free, m=mass,
                             windows=wins, v0=v0, ratio=args.ratio)
    caught = [str(w.message).splitlines()[0] for w in wlist]
    summary = _presliding_summary(fit, meas, summary, kind, mass, wins)

    def figure(out):
        write_presliding_figure(out, fit, title=f"{meas.source}: presliding ({fit.model}, {kind})")
    return _report(args, summary, caught, meas.source, figure)


def _presliding_options(args, emps: bool):
    """(kind, windows, distance m) of ``--method presliding``, defaults by preset; ConfigError for an
    option that does not apply."""
    kind = args.kind or ("response" if emps else "hysteresis")
    windows = args.windows or ("reversals" if emps else "none")
    if windows == "reversals" and kind != "response":
        raise ConfigError("--windows reversals applies to --kind response")
    if args.distance is not None and windows != "reversals":
        raise ConfigError("--distance applies to --windows reversals")
    distance = REVERSAL_DISTANCE_M if args.distance is None else args.distance
    if not (np.isfinite(distance) and distance > 0):
        raise ConfigError(f"--distance must be a positive length in m, got {distance!r}")
    if args.mass is not None and kind != "response":
        raise ConfigError("--mass applies to --kind response")
    return kind, windows, distance


def _friction_settings(settings) -> dict:
    """The ``--set friction.KEY=VALUE`` values by KEY (``model`` a name); ConfigError for any other key."""

    user = {}
    for key, value in parse_set(settings).items():
        if not key.startswith("friction.") or key == "friction.":
            raise ConfigError(f"--set {key}: --method presliding takes friction.model and friction.<parameter> only")
        user[key[len("friction."):]] = value
    name = user.get("model", "lugre")
    if not isinstance(name, str):
        raise ConfigError(f"--set friction.model must be a model name, got {name!r}")
    return user


def _emps_start(meas, opts, name: str, mass):
    """EMPS: (mass kg, force N without the offset, the model's start values, the IDIM-LS summary) from
    the inverse model — sliding levels fc = fs = Fc and sigma2 = Fv (EMPS identifies no Stribeck dip),
    a bristle stiffness for a 2 µm presliding distance — keeping the values ``name`` has."""

    idim = idim_ls(meas, "coulomb-viscous-offset", opts)
    p = idim.parameters
    mass = p["M"] if mass is None else mass
    force = meas.force - p["offset"]
    table = {"fc": p["Fc"], "fs": p["Fc"], "sigma2": p["Fv"], "vs": 0.01,
             "sigma0": p["Fc"] / 2e-6, "sigma1": float(np.sqrt(p["Fc"] / 2e-6 * mass))}
    try:
        known = {q.name for q in resolve(name).build({}).params}
    except FrictionlabError as exc:
        raise ConfigError(f"--set friction.model = {name!r}: {exc}") from None
    return mass, force, {k: v for k, v in table.items() if k in known}, idim.to_dict()


def _reversals(meas, opts, distance: float):
    """(windows, their initial velocities m/s, the summary's ``windows`` entry) around the velocity
    reversals of the filtered position."""

    qf = lowpass_zero_phase(meas.q, meas.fs, opts.cutoff_hz, opts.order)
    vel, _ = central_derivatives(qf, meas.dt)
    wins = reversal_windows(meas.q, vel, distance)
    v0 = [float(vel[a]) for a, _ in wins]
    return wins, v0, {"distance_m": distance, "ranges": [[int(a), int(b)] for a, b in wins],
                      "velocity_filter_hz": opts.cutoff_hz}


def _presliding_summary(fit, meas, extra: dict, kind: str, mass, wins) -> dict:
    """The fit's summary with the data's sampling, resolution and presliding distance; for response
    data the mass, the quantization-limited precision and the samples near each reversal."""
    res = _resolution(meas.q)
    summary = {**fit.to_dict(), "data": meas.source, **extra, "sampling_hz": meas.fs, "position_resolution_m": res}
    z_max = fit.definition.info.get("z_max")          # presliding (break-away) distance of the fitted model, m
    if z_max:
        summary["presliding_distance_m"] = float(z_max)
    if kind == "response":
        summary["mass_kg"] = mass
        if res:             # a perfect model: the residual would be the encoder's quantization q/√12
            summary["quantization_limited"] = fit.at_noise(res / np.sqrt(12.0))
        if wins and z_max:  # how many samples each reversal spends within 2 z_max of its turning point
            near = []
            for a, b in wins:
                seg = meas.q[a:b]
                turn = seg[np.argmax(np.abs(seg - seg[0]))]
                near.append(int(np.sum(np.abs(seg - turn) <= 2 * z_max)))
            summary["windows"]["samples_within_2_presliding_distances"] = near
    return summary


def _resolution(q) -> float | None:
    """An encoder's count, m: the smallest non-zero step of a position record when every sample
    is a whole multiple of it (to 1e-3 of a count); None for a record that is not quantized."""
    q = np.asarray(q, float)
    d = np.abs(np.diff(q))
    d = d[d > 0]
    if not d.size:
        return None
    c = float(d.min())
    r = (q - q[0]) / c
    return c if float(np.max(np.abs(r - np.round(r)))) < 1e-3 else None


def _g(x, fmt=".3g"):
    return "n/a" if x is None else format(x, fmt)


def _print_human(s: dict) -> None:
    units = s.get("units", {})
    print(f"{s.get('method')} on {s.get('data')}" + (f" — model {s['model']}" if "model" in s else "")
          + (f" — form {s['form']}" if "form" in s else "")
          + (f" — {s['friction_model']}, {s['kind']} data" if "friction_model" in s else ""))
    for n, v in s["parameters"].items():
        sd = s["std"].get(n)
        rel = f" ({100 * sd / abs(v):.3g} %)" if sd is not None and v else ""
        sd_s = _g(sd)
        ci = s.get("ci95", {}).get(n)
        cis = f"  95 % CI [{ci[0]:.5g}, {ci[1]:.5g}]" if ci and None not in ci else ""
        print(f"  {n:8s} = {v:12.6g} ± {sd_s} {units.get(n, '')}{rel}{cis}")
    print(f"  relative error {_g(s['relative_error_percent'])} %, condition number {_g(s['condition_number'])}")
    src = s if "hold" in s else s.get("idim", {})
    if src.get("hold"):
        print(f"  hold {src['hold']} ({src.get('hold_reason', '')}): " + (
            "the force is held over each sample, aligned by half a sample" if src["hold"] == "zoh"
            else "the force is taken at the sample instants"))
    if s.get("method") == "presliding":
        w = s.get("windows")
        print(f"  {s['n_points']} samples" + (f" in {s['n_windows']} windows within {w['distance_m']:.3g} m of the "
                                              f"velocity reversals" if w else "")
              + f", residual std {_g(s['noise_std'])} {s['noise_unit']}"
              + (f", position resolution {_g(s['position_resolution_m'])} m" if s.get("position_resolution_m") else ""))
        print("  Fisher information (ln θ): relative std of each combination, weakest first")
        for c in s["combinations"]:
            rs = c["relative_std"]
            print(f"    {c['combination']:40s} ± {'inf' if rs is None else format(100 * rs, '.3g')} %")
        alone = ", ".join(f"{n} ± {'inf' if v is None else format(100 * v, '.3g')} %"
                          for n, v in s["relative_std_alone"].items())
        print(f"  each alone (the others known): {alone}")
        if s.get("presliding_distance_m"):
            print(f"  presliding distance of the fitted model {_g(s['presliding_distance_m'])} m"
                  + (f"; samples within twice it of each reversal: {w['samples_within_2_presliding_distances']}"
                     if w and "samples_within_2_presliding_distances" in w else ""))
        ql = s.get("quantization_limited")
        if ql:
            print(f"  with a perfect model (residual = quantization {_g(ql['noise_std'])} m): "
                  + ", ".join(f"{n} ± {'inf' if v is None else format(100 * v, '.3g')} %" for n, v in ql["relative_std"].items())
                  + f"; weakest combination ± {'inf' if ql['weakest_relative_std'] is None else format(100 * ql['weakest_relative_std'], '.3g')} %")
    if "validation" in s:
        v = s["validation"]
        print(f"  validation on {v['data']}: relative error {_g(s['validation_relative_error_percent'])} %")
        fwd = v.get("forward_simulation")
        if fwd:
            print(f"  closed-loop replay: vir error {fwd['vir_relative_error_percent']:.3g} %, "
                  f"tracking-error error {fwd['tracking_error_relative_error_percent']:.3g} %, max |Δq| {fwd['q_max_error_m']:.3g} m")
