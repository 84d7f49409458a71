"""The key reference (``docs/keys.md``), generated from the validation code itself.

    python -m frictionlab.docs > docs/keys.md

Nothing here lists keys by hand: the plain sections (``[meta]``, ``[plant]``, ``[trajectory]``
for every kind, ``[initial]``, ``[simulation]``) are recorded while the loader validates
scenarios (every key read through :class:`~frictionlab.config.Section`, with its
type, default and rule); ``[friction]`` comes from every registered model's definition (its declared parameters with
unit, range and meaning, its options and its ``b.require`` rules) and
``[controller]`` from every built-in controller's definition (``.build()``: parameters, options,
states); the sweep-spec forms from :data:`frictionlab.sweep.spec.FORMS`.  Only the one-line
meanings of the plain keys are written here (:data:`MEANINGS`) — and a test fails when a key
has none, or when ``docs/keys.md`` differs from this output.
"""
from __future__ import annotations

import math
from .scenarios.loader import SECTIONS
from . import config as schema
from .scenarios.loader import compile_scenario
from .scenarios.loader import scenario
from .trajectories import KINDS
from .disturbances import KINDS as DIST_KINDS
from .models.registry import MODELS
from .controllers.registry import BUILTIN
from .models.registry import get_spec
from .symbolic.builder import PlantInfo
from .sweep.spec import FORMS
from .sweep.spec import MAX_RUNS

#: meaning and unit of the keys of the plain sections (the validation gives type, default, rule)
MEANINGS = {
    "meta.description": ("", "one line, shown by `frictionlab scenarios`"),
    "meta.figure": ("", "the chapter figures the scenario redraws"),
    "plant.m": ("kg", "mass of m ẍ + F = u"),
    "plant.from": ("", "an axis file written by `frictionlab identify --save`: its mass, [friction] and offset (as "
                       "[disturbance] kind = \"constant\", d = −offset); keys beside `from` override the file's"),
    "trajectory.kind": ("", "desired trajectory x_d(t): sine, constant (set point), multisine, ramp, chirp, file "
                            "(measured positions)"),
    "trajectory.offset": ("m", "constant part of x_d (the set point of `constant`)"),
    "trajectory.amplitude": ("m", "amplitude A of A sin(2π f t + φ)"),
    "trajectory.frequency_hz": ("Hz", "frequency f of the (first) tone"),
    "trajectory.phase_rad": ("rad", "phase φ of the (first) tone"),
    "trajectory.amplitude2": ("m", "amplitude of the second tone A2 sin(2π f2 t)"),
    "trajectory.frequency2_hz": ("Hz", "frequency f2 of the second tone"),
    "trajectory.rate": ("m/s", "ramp: x_d = offset + rate t + accel t²/2"),
    "trajectory.accel": ("m/s²", "ramp: constant acceleration"),
    "trajectory.amplitudes": ("m", "multisine: amplitudes A_i of Σ A_i sin(2π f_i t + φ_i) (list; with frequencies_hz)"),
    "trajectory.frequencies_hz": ("Hz", "multisine: frequencies f_i (list, as long as amplitudes)"),
    "trajectory.phases_rad": ("rad", "multisine: phases φ_i (list, as long as amplitudes; default zeros)"),
    "trajectory.method": ("", "chirp: linear (f = f0 + (f1 − f0) t/T) or logarithmic (f = f0 (f1/f0)^(t/T)) sweep"),
    "trajectory.f0_hz": ("Hz", "chirp: start frequency (> 0 for logarithmic)"),
    "trajectory.f1_hz": ("Hz", "chirp: frequency reached at duration_s, kept after it"),
    "trajectory.duration_s": ("s", "chirp: sweep time T"),
    "trajectory.path": ("", "file: CSV (header row) or MATLAB .mat of measured positions; relative to the scenario, "
                            "the working directory or $FRICTIONLAB_DATA"),
    "trajectory.time": ("", "file: time column/variable (s; an expression such as \"1e-3*t_ms\" allowed)"),
    "trajectory.position": ("", "file: position column/variable (m; an expression allowed)"),
    "trajectory.smoothing_hz": ("Hz", "file: fit the cubic smoothing spline with this cut-off instead of interpolating"),
    "initial.x": ("m", "x(0)"),
    "initial.v": ("m/s", "ẋ(0)"),
    "simulation.t_end": ("s", "horizon"),
    "simulation.dt_out": ("s", "output grid (recorded channels and metrics)"),
    "simulation.step": ("", "adaptive: error control with rtol/atol; fixed: step h"),
    "simulation.h": ("s", "fixed step, or the initial step of the adaptive stepper"),
    "simulation.hmax": ("s", "largest adaptive step (0: the output grid for ROS34PW2, none for Radau)"),
    "simulation.rtol": ("", "relative tolerance, |err_i| ≤ atol + rtol |y_i| on every state"),
    "simulation.atol": ("", "absolute tolerance (units of each state)"),
    "simulation.loop": ("", "continuous: the controller is part of the ODE; sampled: u computed every Ts and held"),
    "simulation.Ts": ("s", "sample period of the sampled loop"),
    "simulation.solver": ("", "engine (compiled steppers) or reference (scipy solve_ivp)"),
    "simulation.method": ("", "solve_ivp method of the reference solver"),
    "simulation.max_steps": ("", "step budget; more steps needed is a SolverError (refused up front when known)"),
    "simulation.jac_every": ("", "ROS34PW2: re-evaluate the Jacobian every N steps"),
    "simulation.integrator": ("", "adaptive stepper: radau (Radau IIA, order 5), auto (Radau IIA while stiff, DOPRI5 while not: stiffness switching) or rosw (ROS34PW2)"),
    "simulation.metric_window": ("s", "final window of rms_e_final, max_abs_e_final, e_ss"),
    "simulation.verdict_error_ratio": ("1", "status 'unbounded' when max|e| over the final window exceeds this "
                                            "multiple of the trajectory's range (|e(0)| for regulation)"),
    "simulation.verdict_growth": ("1", "status 'unbounded' when max|e| over the final window's second half exceeds "
                                       "this multiple of its first half's"),
    "simulation.verdict_saturation": ("1", "status 'saturated' when |u| sits at actuator.u_max for more than this "
                                           "fraction of the final window"),
    "simulation.switching": ("", "a controller's sliding-mode sgn r: filippov (reaching/sliding modes as events) or "
                                 "sgn (the literal discontinuity, for fixed steps)"),
    "sensor.resolution": ("m", "sampled loop: encoder count (x_meas quantized to it; 0 = ideal)"),
    "sensor.noise_std": ("m", "sampled loop: Gaussian position noise, standard deviation"),
    "sensor.seed": ("", "sampled loop: seed of the noise"),
    "sensor.velocity": ("", "sampled loop: velocity estimate — exact, difference (backward), filtered (difference "
                            "+ first-order low-pass), observer (second-order)"),
    "sensor.velocity_cutoff_hz": ("Hz", "sampled loop: cut-off of the filtered velocity"),
    "sensor.observer_bandwidth_hz": ("Hz", "sampled loop: bandwidth of the velocity observer"),
    "actuator.u_max": ("N", "sampled loop: force limit |u| ≤ u_max (absent: none)"),
    "actuator.rate_max": ("N/s", "sampled loop: slew-rate limit of u (absent: none)"),
    "actuator.delay_samples": ("", "sampled loop: computation delay, whole samples"),
    "disturbance.kind": ("", "external force d(t) on the mass, m ẍ + F = u + d: none, constant, step, sine, random "
                             "(band-limited noise)"),
    "disturbance.amplitude": ("N", "A: the constant, step height, sine amplitude, or the noise's standard deviation"),
    "disturbance.time": ("s", "step: time of the step"),
    "disturbance.frequency_hz": ("Hz", "sine: frequency"),
    "disturbance.phase_rad": ("rad", "sine: phase"),
    "disturbance.bandwidth_hz": ("Hz", "random: bandwidth of the noise (4th-order Butterworth)"),
    "disturbance.seed": ("", "random: seed"),
}
#: keys the loader requires for some trajectory kinds only (scenarios.loader checks them first)
REQUIRED_FOR = {"trajectory.amplitude2": "multisine, two-tone keys", "trajectory.frequency2_hz": "multisine, two-tone keys"}
def plain_sections() -> tuple:
    """The loader's sections whose keys do not depend on a model or controller definition (every
    section of :data:`frictionlab.scenarios.loader.SECTIONS` but [friction] and [controller]): their
    keys are recorded from the validation, so a new section appears here by itself."""

    return tuple(s for s in SECTIONS if s not in ("friction", "controller"))


def _cell(text) -> str:
    """A Markdown table cell: pipes escaped, one line."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _fmt(v) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "—" if math.isnan(v) else f"{v:g}"
    if isinstance(v, str):
        return f'`"{v}"`'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x).strip("`") for x in v[:6]) + (", …" if len(v) > 6 else "") + "]"
    return str(v)


def _prule(rule: str) -> str:
    """A declared parameter's rule (``">0"``, ``">=1"``, ``"in [0, 0.95]"``) for a type cell."""
    for op, sign in ((">=", "≥"), ("<=", "≤"), (">", ">"), ("<", "<")):
        if rule.startswith(op):
            return f" {sign} {rule[len(op):]}"
    return f" {rule}" if rule else ""


def _otype(o) -> str:
    if o.choices:
        return " \\| ".join(f'`"{c}"`' for c in o.choices)
    d = o.default
    if isinstance(d, bool):
        return "true/false"
    if isinstance(d, str):
        return "string"
    if isinstance(d, (list, tuple)):
        return "list of numbers"
    return "option"


def _rule(kind: str, rules: dict) -> str:
    if kind == "choice":
        return " \\| ".join(f'`"{c}"`' for c in rules.get("choices", ()))
    out = {"integer": "integer", "number": "number", "string": "string", "boolean": "true/false",
           "numbers": "list of numbers", "strings": "list of strings"}.get(kind, kind)
    bits = []
    if rules.get("positive"):
        bits.append("> 0")
    if rules.get("nonneg"):
        bits.append("≥ 0")
    if rules.get("lo") is not None:
        bits.append(f"≥ {rules['lo']:g}")
    if rules.get("hi") is not None:
        bits.append(f"≤ {rules['hi']:g}")
    return out + (f" {', '.join(bits)}" if bits else "")


def record_plain_sections() -> dict:
    """``{section: {key: (kind, default, rules, when)}}`` read by the loader on the built-ins and on
    every trajectory kind (``when`` names the kinds a trajectory key belongs to)."""

    seen: dict = {}
    context = {"kind": None}

    def rec(section, key, kind, default, rules):
        if section in plain_sections():
            entry = seen.setdefault(section, {}).setdefault(key, [kind, default, rules, set()])
            if context["kind"]:
                entry[3].add(context["kind"])

    import tempfile
    from pathlib import Path


    old = schema.RECORDER
    schema.RECORDER = rec
    try:
        with tempfile.TemporaryDirectory() as tmp:
            csv = Path(tmp) / "xd.csv"
            csv.write_text("t,x\n" + "".join(f"{0.1 * i:g},{0.01 * i * i:g}\n" for i in range(20)))
            extras = {  # what each kind needs beyond its defaults (a tiny file for `file`)
                "multisine": [{"trajectory.amplitude2": 0.1, "trajectory.frequency2_hz": 2.0},
                              {"trajectory.amplitudes": [0.1, 0.2], "trajectory.frequencies_hz": [1.0, 2.0],
                               "trajectory.phases_rad": [0.0, 0.5]}],
                "chirp": [{"trajectory.f0_hz": 0.5, "trajectory.f1_hz": 5.0, "trajectory.duration_s": 4.0}],
                "file": [{"trajectory.path": str(csv), "trajectory.position": "x", "simulation.t_end": 1.0,
                          "trajectory.smoothing_hz": 5.0}],
            }
            compile_scenario(scenario("paper/lugre-1"))
            for kind in KINDS:
                context["kind"] = kind
                for extra in extras.get(kind, [{}]):
                    compile_scenario(scenario("baseline/pd").with_overrides({"trajectory.kind": kind, **extra}))
            context["kind"] = None
            compile_scenario(scenario("baseline/pd").with_overrides({"simulation.loop": "sampled"}))
            for kind in DIST_KINDS:
                extra = {"disturbance.amplitude": 1.0} if kind == "random" else {}
                compile_scenario(scenario("baseline/pd").with_overrides({"disturbance.kind": kind, **extra}))
    finally:
        schema.RECORDER = old
    return seen


def _friction_reference() -> list[str]:

    out = ["## [friction]", "",
           "`model` (default `\"lugre\"`) is one of the models below, or `\"path/to/file.py:Class\"` "
           "(a `frictionlab.FrictionModel`); `from = \"model.toml\"` reads the `[friction]` table of a file "
           "written by `frictionlab identify --save` (keys beside `from` override it; the file's mass and offset "
           "are left out, with a warning — `[plant] from` brings the whole axis). The other keys depend "
           "on the model (generated from each model's definition, as `frictionlab models --json`); a "
           "dynamic model's states are also `[initial]` keys.", ""]
    for name, model in MODELS.items():
        d = model.build()
        out += [f"### model = \"{name}\" — {_cell(model.description)} {model.equations}".rstrip(), ""]
        rows = [f"| `{p.name}` | number{_prule(p.rule)} | {_fmt(p.default)} | {p.unit or '–'} | "
                f"{_cell(p.doc)} |" for p in d.params if p.configurable and not p.is_vector]
        rows += [f"| `{p.name}` | list of {p.size} numbers{_prule(p.rule)} | (computed) | {p.unit or '–'} | "
                 f"{_cell(p.doc)} |" for p in d.params if p.configurable and p.is_vector]
        rows += [f"| `{o.name}` | {_otype(o)} | {_fmt(o.default)} | – | {_cell(o.doc)} |"
                 for o in d.options.values()]
        if "load" in d.options:        # the parameters of the load-dependent form (load ≠ "none")
            from .models.cli import load_form

            rows += [f"| `{p['name']}` | number ≥ 0 | required with `load` ≠ \"none\" | {p['unit'] or '–'} | "
                     f"{_cell(p['doc'])} |" for p in load_form(model, d)["parameters"]]
        if rows:
            out += ["| key | type | default | unit | meaning |", "|---|---|---|---|---|", *rows]
        rules = [r.text for r in d.requires if r.text]
        if rules:
            out += ["", "Rules: " + "; ".join(f"`{r}`" for r in rules) + "."]
        if d.states:
            out += ["", "States (`[initial]` keys): " + ", ".join(f"`{s.name}` ({s.unit or '–'}, default "
                                                                  f"{_fmt(s.init)})" for s in d.states)]
        out.append("")
    return out


def _controller_reference() -> list[str]:

    plant = PlantInfo(1.0, get_spec("lugre").build())
    out = ["## [controller]", "",
           "`type` (default `\"pd\"`) is one of the controllers below, or `\"path/to/file.py:Class\"` (a "
           "`frictionlab.Controller`); `variant`-like structural choices are options. Every state `S` also "
           "takes `S_init` (its initial value). Generated from each controller's definition at its defaults "
           "on the LuGre plant (4.1); a basis or grid option changes the states. With `simulation.loop = "
           "\"sampled\"` every type also takes `discretization` (`\"implicit\"` default \\| `\"euler\"` \\| "
           "`\"exact\"` \\| `\"set-valued\"`: how its states advance over one period, docs/digital.md) and "
           "`m_nominal` (kg, default the plant mass: the mass the set-valued sgn assumes).", ""]
    for name, cls in BUILTIN.items():
        d = cls().build({}, plant)
        out += [f"### type = \"{name}\" — {_cell(cls.description)} {cls.equations}".rstrip(), ""]
        rows = [f"| `{p.name}` | number{_prule(p.rule)} | {_fmt(p.default)} | {p.unit or '–'} | "
                f"{_cell(p.doc)} |" for p in d.params if p.configurable and not p.is_vector]
        rows += [f"| `{o.name}` | {_otype(o)} | {_fmt(o.default)} | – | {_cell(o.doc)} |" for o in d.options.values()]
        out += ["| key | type | default | unit | meaning |", "|---|---|---|---|---|", *rows, ""]
        states = [s for s in d.states if not (s.name.startswith("W_") and s.name[2:].isdigit())]
        nw = len(d.states) - len(states)
        text = ", ".join(f"`{s.name}` ({s.unit or '–'})" for s in states)
        if nw:
            text += (", " if text else "") + f"`W_0` … `W_{nw - 1}` (NN weights, one per RBF centre)"
        out += [f"States: {text or 'none'}.", ""]
    return out


def _sweep_reference() -> list[str]:

    out = ["## Sweep specs (`frictionlab sweep SPEC.toml`)", "",
           "| key | type | meaning |", "|---|---|---|",
           "| `scenario` | string, required | base scenario: a built-in name or a TOML path (relative to the spec) |",
           f"| `samples` | integer 1 … {MAX_RUNS:.0e} | Monte Carlo: number of runs (required) |",
           "| `seed` | integer ≥ 0 | Monte Carlo: `numpy.random.default_rng(seed)` (required) |",
           "| `batch_size` | integer ≥ 1 | runs per Dask task (default: automatic) |",
           "| `[fixed]` | table of dotted keys | overrides applied to every run |",
           "| `[grid]` | table of dotted keys | full factorial, the last key varying fastest |",
           "| `[monte_carlo]` | table of dotted keys | one distribution per key |", "",
           "Exactly one of `[grid]` and `[monte_carlo]`. Dotted keys may be quoted (`\"plant.m\" = …`) or "
           "nested tables (`plant.m = …`).", "", "### [grid] values", "",
           "| form | meaning |", "|---|---|",
           "| `[v1, v2, …]` | these values: all numbers, all strings or all booleans |",
           "| `{ values = [v1, v2, …] }` | the same |",
           f"| `{{ start = a, stop = b, num = n }}` | n points from a to b, linearly (n ≤ {MAX_RUNS:.0e}) |",
           "| `{ start = a, stop = b, num = n, log = true }` | n points from a to b, geometrically (a, b > 0) |", "",
           "### [monte_carlo] distributions", "", "| dist | keys | meaning |", "|---|---|---|"]
    for f in FORMS:
        keys = ", ".join(f"`{k}`" + (" > 0" if f.rules[k].get("positive") else "") for k in f.keys)
        out.append(f"| `\"{f.dist}\"` | {keys} | {_cell(f.meaning)}"
                   + (" (base: the base scenario's value)" if f.relative else "") + " |")
    out.append("")
    return out


def reference() -> str:
    """The whole key reference as Markdown."""
    seen = record_plain_sections()
    out = ["# Key reference", "",
           "Generated by `python -m frictionlab.docs` from the validation code (do not edit: "
           "`tests/test_docs.py` fails when this file differs from the code). Units are SI; an unknown key, a "
           "wrong type or an out-of-range value is one `ConfigError` line naming the dotted key.", ""]
    for sec in plain_sections():
        keys = seen.get(sec, {})
        out += [f"## [{sec}]", ""]
        if sec == "initial":
            out.append("Also every state of the plant's friction model (LuGre, Dahl: `z`, m; see [friction]).")
            out.append("")
        out += ["| key | type | default | unit | meaning |", "|---|---|---|---|---|"]
        for k, (kind, default, rules, when) in keys.items():
            if sec == "initial" and f"{sec}.{k}" not in MEANINGS:
                continue  # friction states: listed per model
            unit, meaning = MEANINGS.get(f"{sec}.{k}", ("", "(undocumented)"))
            req = rules.get("required")
            if sec == "trajectory" and when and k != "kind" and len(when) < 4:
                meaning += f" — kinds: {', '.join(sorted(when))}"
            shown = "required" if req else (f"required ({REQUIRED_FOR[f'{sec}.{k}']})"
                                            if f"{sec}.{k}" in REQUIRED_FOR else _fmt(default))
            out.append(f"| `{k}` | {_rule(kind, rules)}{', required' if req else ''} | {shown} | {unit or '–'} | "
                       f"{_cell(meaning)} |")
        out.append("")
    out += _friction_reference()
    out += _controller_reference()
    out += _sweep_reference()
    return "\n".join(out).rstrip() + "\n"


def undocumented() -> list[str]:
    """Dotted keys the loader reads that have no entry in :data:`MEANINGS`."""
    seen = record_plain_sections()
    return [f"{s}.{k}" for s, keys in seen.items() for k in keys
            if f"{s}.{k}" not in MEANINGS and not (s == "initial" and k not in ("x", "v"))]


if __name__ == "__main__":  # pragma: no cover
    import sys

    sys.stdout.write(reference())
