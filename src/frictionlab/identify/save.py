"""Saving an identification result as the identified axis a scenario can simulate.

``frictionlab identify DATA … --save axis.toml`` writes every identified part of the axis::

    [plant]                     # the mass (inertia) of m ẍ + F = u + d, kg
    m = 95.08
    [friction]                  # a library model with the identified values
    model = "stiction"
    fs = 20.44 …
    [disturbance]               # the offset as a constant force, d = −offset, N
    kind = "constant"
    amplitude = 3.18
    [parameters.plant]          # each value: fitted (with its 95 % interval) or assumed (with its source)
    m = { status = "fitted", value = 95.08, unit = "kg", std = 0.14, ci95 = [94.8, 95.4], source = "idim-ls M" }
    …
    [identified]                # everything the fit estimated, with standard deviations and 95 % intervals

``[plant] from = "axis.toml"`` in a scenario simulates the whole axis (mass, friction, offset);
``[friction] from = "axis.toml"`` the friction alone (the loader says what it leaves out).  The
offset enters as the constant disturbance of :mod:`frictionlab.disturbances`: the inverse model
τ = M q̈ + F + offset is M q̈ + F = τ + d with d = −offset.  The mapping from an identified
inverse model to a library friction model (chapter Section 2):

====================================  ======================================================
identified                            saved model
====================================  ======================================================
IDIM-LS ``coulomb-viscous-offset``    ``stiction`` (2.1)–(2.2): fc = Fc, fv = Fv fitted, fs = Fc
                                      assumed — the Coulomb + viscous law that sticks below Fc
IDIM-LS ``lip:…`` (sgn, v, v_absv,    ``lip`` (2.14): the fitted coefficients, the others 0
sqrt_sgn, x_delta)                    (assumed)
``--method stribeck --form F``        the model ``F`` (exponential, gaussian, tustin,
                                      lorentzian) with fc, fs, vs, fv (δ) and the offset fitted
``--method lugre``                    ``lugre`` (2.26)–(2.28): the free values fitted, σ2 = Fv and
                                      fc = Fc of IDIM-LS, fs = 1.2·Fc and vs = 0.01 m/s assumed
``--method presliding``               the fitted model (``lugre``, ``gms`` …) with every value;
                                      the mass of response data (``--mass`` or IDIM-LS)
====================================  ======================================================

The asymmetric inverse model has no library counterpart (a ConfigError says so).
"""
from __future__ import annotations

import datetime
from pathlib import Path
import re

from ..errors import ConfigError, ParameterError
from ..system.evaluate import build_definition

_LIP_COEF = {"sgn": "fc", "v": "fv", "v_absv": "fd", "sqrt_sgn": "fr", "x_delta": "ft"}
#: units of the saved values that the summaries do not carry
_UNITS = {"m": "kg", "amplitude": "N", "fc": "N", "fs": "N", "fv": "N·s/m", "vs": "m/s", "sigma0": "N/m",
          "sigma1": "N·s/m", "sigma2": "N·s/m", "ft": "N/m", "fd": "N·s²/m²", "fr": "N·(s/m)^½"}
#: the sections of an axis file (``[plant] from`` reads the first three)
AXIS_SECTIONS = ("plant", "friction", "disturbance", "parameters", "identified")


def fitted(summary: dict, name: str, source: str, value=None, negate: bool = False) -> dict:
    """A ``fitted`` entry: the estimate ``name`` of ``summary`` with its std and 95 % interval
    (``negate``: of −estimate, the disturbance of an offset)."""
    v = summary["parameters"][name] if value is None else value
    sd = summary.get("std", {}).get(name)
    ci = summary.get("ci95", {}).get(name)
    e = {"status": "fitted", "value": -v if negate else v}
    if sd is not None:
        e["std"] = sd
    if ci and None not in ci:
        e["ci95"] = [-ci[1], -ci[0]] if negate else list(ci)
    e["source"] = source
    return e


def assumed(value, source: str) -> dict:
    """An ``assumed`` entry: a value the fit held, and where it came from."""
    return {"status": "assumed", "value": value, "source": source}


def _idim_parts(summary: dict, label: str = "idim-ls") -> tuple[dict, dict]:
    """(plant entries, disturbance entries) of an IDIM-LS summary: M and the offset (if fitted)."""
    plant = {"m": fitted(summary, "M", f"{label} M")} if "M" in summary.get("parameters", {}) else {}
    dist = {}
    if "offset" in summary.get("parameters", {}):
        dist["amplitude"] = fitted(summary, "offset", f"{label} offset (d = −offset)", negate=True)
    return plant, dist


def _idim_friction(summary: dict) -> tuple[str, dict]:
    """(model, entries) of the friction of an IDIM-LS summary."""
    model = summary.get("model", "")
    if model == "coulomb-viscous-offset":
        return "stiction", {"fs": assumed(summary["parameters"]["Fc"], "fs = Fc: the Coulomb + viscous model "
                                          "identifies no break-away peak"),
                            "fc": fitted(summary, "Fc", "idim-ls Fc"), "fv": fitted(summary, "Fv", "idim-ls Fv")}
    if model.startswith("lip:"):
        names = [n.strip() for n in model[4:].split(",") if n.strip() not in ("offset", "1", "")]
        for name in names:
            if name not in _LIP_COEF:
                raise ConfigError(f"--save: the LIP primitive {name!r} has no place in the library's lip model "
                                  f"(it holds {', '.join(_LIP_COEF)})")
        vals = {}
        for prim, coef in _LIP_COEF.items():
            vals[coef] = fitted(summary, coef, f"idim-ls {coef}") if prim in names else \
                assumed(0.0, f"not in the inverse model {model}")
        return "lip", {k: vals[k] for k in ("ft", "fc", "fv", "fd", "fr")}
    raise ConfigError(f"--save: the inverse model {model!r} has no library friction model "
                      "(use coulomb-viscous-offset, lip:… or --method stribeck/lugre)")


#: where ``identify --method lugre`` takes a LuGre value it does not fit (api.lugre_from_measurement)
_LUGRE_HELD = {"sigma2": ("Fv", None), "fc": ("Fc", None),
               "fs": (None, "1.2·Fc: the LuGre fit's start, held"), "vs": (None, "0.01 m/s: the LuGre fit's start, held"),
               "sigma0": (None, "Fc/2e-5 (a 20 µm presliding distance): the LuGre fit's start, held"),
               "sigma1": (None, "√(σ0 M): the LuGre fit's start, held")}


def _lugre_friction(summary: dict) -> dict:
    """The entries of a ``--method lugre`` summary: the free values fitted, σ2 and fc those of
    IDIM-LS (fitted there), the others assumed."""
    p, idim = summary.get("parameters", {}), summary.get("idim", {})
    out = {}
    for k, v in {**summary.get("fixed", {}), **p}.items():
        if k in p:
            out[k] = fitted(summary, k, f"lugre {k}")
            continue
        idim_name, why = _LUGRE_HELD.get(k, (None, "held at its given value"))
        if idim_name and idim_name in idim.get("parameters", {}):
            out[k] = fitted(idim, idim_name, f"idim-ls {idim_name}", value=v)
        else:
            out[k] = assumed(v, why)
    return {k: out[k] for k in ("sigma0", "sigma1", "sigma2", "fc", "fs", "vs") if k in out}


def _presliding_parts(summary: dict) -> tuple[str, dict, dict, dict]:
    """(model, friction, plant, disturbance entries) of a ``--method presliding`` summary."""
    p = summary.get("parameters", {})
    fr = {}
    for k, v in summary.get("model_options", {}).items():
        fr[k] = assumed(v, f"a model option (--set friction.{k} or its default)")
    for k, v in summary["model_values"].items():
        comps = [n for n in p if n.startswith(k + "[")]           # entries of a fitted vector (gms k)
        if k in p:
            fr[k] = fitted(summary, k, f"presliding {k}")
        elif comps:
            fr[k] = {"status": "fitted", "value": v, "std": [summary["std"].get(n) for n in comps],
                     "ci95": [summary["ci95"].get(n) for n in comps], "source": f"presliding {k}"}
        else:
            fr[k] = assumed(v, f"held: --set friction.{k}, the EMPS start from IDIM-LS, or the model's default")
    idim = summary.get("idim")
    plant, dist = _idim_parts(idim) if idim else ({}, {})
    if summary.get("kind") != "response":
        plant = {}
    elif not plant and summary.get("mass_kg") is not None:
        plant = {"m": assumed(summary["mass_kg"], "--mass")}
    elif plant and summary.get("mass_kg") is not None and summary["mass_kg"] != idim["parameters"]["M"]:
        plant = {"m": assumed(summary["mass_kg"], "--mass")}
    return summary["friction_model"], fr, plant, dist


def axis_parts(summary: dict) -> dict:
    """The identified axis of a summary: ``{"plant": …, "friction": (model, …), "disturbance": …}``,
    each entry ``{"status": "fitted" | "assumed", "value", "std", "ci95", "source"}`` by key."""
    method = summary.get("method")
    if method == "idim-ls":
        model, fr = _idim_friction(summary)
        plant, dist = _idim_parts(summary)
    elif method == "stribeck":
        form = summary["form"]
        fr = {k: fitted(summary, k, f"stribeck {k}") for k in ("fc", "fs", "vs", "fv")}
        if form == "exponential":
            fr["delta"] = fitted(summary, "delta", "stribeck delta")
        model = form
        plant, dist = _idim_parts(summary.get("idim", {}))
        if "offset" in summary.get("parameters", {}):      # the curve's own level (τ − M q̈ points)
            dist = {"amplitude": fitted(summary, "offset", "stribeck offset (d = −offset)", negate=True)}
    elif method == "lugre":
        model, fr = "lugre", _lugre_friction(summary)
        plant, dist = _idim_parts(summary.get("idim", {}))
    elif method == "presliding":
        model, fr, plant, dist = _presliding_parts(summary)
    else:
        raise ConfigError(f"--save: nothing to save for method {method!r}")
    return {"plant": plant, "friction": (model, fr), "disturbance": dist}


def to_model(summary: dict) -> tuple[str, dict]:
    """(library model name, its parameter values) for an identification summary."""
    model, fr = axis_parts(summary)["friction"]
    return model, {k: e["value"] for k, e in fr.items()}


def assumed_parameters(summary: dict) -> list[tuple[str, object, str, str]]:
    """(dotted key, value, unit, source) of every saved value that was assumed, not fitted."""
    parts = axis_parts(summary)
    out = []
    for sec, entries in (("plant", parts["plant"]), ("friction", parts["friction"][1]),
                         ("disturbance", parts["disturbance"])):
        out += [(f"{sec}.{k}", e["value"], _UNITS.get(k, ""), e["source"]) for k, e in entries.items()
                if e["status"] == "assumed"]
    return out


def _toml(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_toml(x)}" for k, x in v.items()) + " }"
    if isinstance(v, int) and not isinstance(v, bool):
        return str(v)                       # an integer option stays one (gms n = 4)
    return repr(float(v))


def _key(k: str) -> str:
    """A TOML key: bare when it can be, else quoted (``"k[0]"`` of a vector entry)."""
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else _toml(k)


def _status_lines(section: str, entries: dict) -> list[str]:
    """``[parameters.<section>]`` with one inline table per saved value."""
    if not entries:
        return []
    lines = ["", f"[parameters.{section}]"]
    for k, e in entries.items():
        unit = _UNITS.get(k)
        e = {"status": e["status"], "value": e["value"], **({"unit": unit} if unit else {}),
             **{n: e[n] for n in ("std", "ci95", "source") if n in e}}
        lines.append(f"{_key(k)} = {_toml(e)}")
    return lines


def save_model(path, summary: dict, source: str = "") -> Path:
    """Write the identified axis of ``summary`` to ``path`` (TOML); returns the path.

    The friction model is validated first (e.g. a Stribeck fit with fs < fc is refused, naming it).
    """

    parts = axis_parts(summary)
    name, fr = parts["friction"]
    vals = {k: e["value"] for k, e in fr.items()}
    try:
        build_definition({"model": name, **vals})    # what [friction] from = "…" will build
    except (ParameterError, ConfigError) as exc:
        raise ConfigError(f"--save: the identified {name} model is not valid: {exc}") from None
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    what = summary.get("model") or summary.get("form") or summary.get("mode") or summary.get("kind", "")
    fname = Path(path).name
    lines = [f"# Axis identified by frictionlab identify ({summary.get('method')}, {what})",
             f"# from {source or summary.get('data', '?')} on {stamp}.",
             f'# The whole axis (mass, friction, offset) in a scenario:   [plant]     from = "{fname}"',
             f'# The friction alone:                                      [friction]  from = "{fname}"',
             "# Every value is marked fitted (with its 95 % interval) or assumed (with its source) "
             "in [parameters.*]."]
    if parts["plant"]:
        lines += ["", "[plant]"] + [f"{k} = {_toml(e['value'])}" for k, e in parts["plant"].items()]
    lines += ["", "[friction]", f"model = {_toml(name)}"] + [f"{_key(k)} = {_toml(v)}" for k, v in vals.items()]
    if parts["disturbance"]:
        lines += ["", "# the offset as a constant force on the mass: m ẍ + F = u + d, d = −offset (N)",
                  "[disturbance]", 'kind = "constant"',
                  f"amplitude = {_toml(parts['disturbance']['amplitude']['value'])}"]
    lines += _status_lines("plant", parts["plant"]) + _status_lines("friction", fr) \
        + _status_lines("disturbance", parts["disturbance"])
    lines += ["", "# everything the fit estimated, with standard deviations and 95 % intervals (SI units)",
              "[identified]", f"method = {_toml(summary.get('method', ''))}"]
    units = summary.get("units", {})
    for k, v in summary.get("parameters", {}).items():
        lines.append(f"{_key(k)} = {_toml(v)}" + (f"   # {units[k]}" if units.get(k) else ""))
    for k, v in summary.get("std", {}).items():
        if v is not None:
            lines.append(f"{_key('std_' + k)} = {_toml(v)}")
    for k, ci in summary.get("ci95", {}).items():
        if ci and None not in ci:
            lines.append(f"{_key('ci95_' + k)} = {_toml(ci)}")
    if summary.get("relative_error_percent") is not None:
        lines.append(f"relative_error_percent = {_toml(summary['relative_error_percent'])}")
    if summary.get("hold") or summary.get("idim", {}).get("hold"):
        lines.append(f"hold = {_toml(summary.get('hold') or summary['idim']['hold'])}")
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path
