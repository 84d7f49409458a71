"""Where a scenario's data comes from, read without validating it: a built-in name or a TOML
path, and dotted-key overrides applied to its sections.

:func:`locate` and :func:`override` are the first steps of
:func:`frictionlab.scenarios.loader.scenario` and
:meth:`~frictionlab.scenarios.loader.Scenario.with_overrides`; a run that finds the scenario
validated before (:mod:`frictionlab.sim.warm`) takes only these steps.
"""
from __future__ import annotations

import copy
import difflib
import tomllib
from importlib import resources
from pathlib import Path

from ..config import plain, read_toml, short
from ..errors import ConfigError

SECTIONS = ("meta", "plant", "friction", "trajectory", "initial", "controller", "simulation", "sensor", "actuator",
            "disturbance")


def builtin_root():
    """The folder of the built-in scenarios (inside the package)."""
    return resources.files("frictionlab.scenarios")


#: built-in folders whose scenarios need measured data from outside the package (the EMPS files,
#: :mod:`frictionlab.study.emps`): loadable by name, listed by :func:`data_scenario_names`, not by
#: :func:`builtin_names` (which lists the self-contained ones that run anywhere)
DATA_FOLDERS = ("emps",)


def _all_builtin() -> list[str]:
    root = Path(str(builtin_root()))
    return sorted(str(p.relative_to(root).with_suffix("").as_posix()) for p in root.rglob("*.toml"))


def builtin_names() -> list[str]:
    """Names of the self-contained built-in scenarios, e.g. ``paper/lugre-1``."""
    return [n for n in _all_builtin() if n.split("/", 1)[0] not in DATA_FOLDERS]


def data_scenario_names() -> list[str]:
    """Names of the built-in scenarios that read measured data (``emps/…``; see DATA_FOLDERS)."""
    return [n for n in _all_builtin() if n.split("/", 1)[0] in DATA_FOLDERS]


def locate(name_or_path) -> tuple[dict, str, Path | None]:
    """``(data, name, root)`` of a built-in scenario name (``"paper/lugre-1"``) or a TOML path: its
    parsed sections, its name (the built-in's, or the file's stem) and the folder relative paths
    in it are read from (None for a built-in).  Unknown names, folders, unreadable files and
    unknown sections are one ConfigError line each."""
    if not isinstance(name_or_path, (str, Path)):
        raise ConfigError(f"a scenario is a built-in name, a TOML path or a Scenario, got type {type(name_or_path).__name__}")
    s = str(name_or_path)
    p = Path(s)
    root = None
    try:
        p.is_dir(), builtin_root().joinpath(*f"{s}.toml".split("/")).is_file()
    except OSError as exc:           # ENAMETOOLONG and kin: Path.is_file only swallows "not found"
        raise ConfigError(f"scenario {short(s)} ({len(s)} characters): not a usable name or path "
                          f"({exc.strerror or exc})") from None
    if p.is_dir():
        raise ConfigError(f"scenario path {s} is a folder, not a TOML file")
    if s.endswith(".toml") or p.is_file():
        data, name, root = read_toml(p, "scenario file"), p.stem, p.resolve().parent
    else:
        res = builtin_root().joinpath(*f"{s}.toml".split("/"))
        if not s or not res.is_file():
            close = difflib.get_close_matches(s, builtin_names(), n=3)
            raise ConfigError(f"unknown scenario {short(s)}" + (f" (did you mean {', '.join(close)}?)" if close else "")
                              + "; `frictionlab scenarios` lists the built-ins, or give a .toml path")
        data, name = tomllib.loads(res.read_text(encoding="utf-8")), s
    for sec in data:
        if sec not in SECTIONS:
            raise ConfigError(f"unknown section [{sec}] in scenario {name!r} (sections: {', '.join(SECTIONS)})")
    return data, name, root


def override(data: dict, overrides: dict) -> dict:
    """A copy of the sections ``data`` with the dotted-key ``overrides`` (``{"controller.c1": 80}``)
    applied; a bad key or value is a ConfigError naming it.  Overriding ``friction.model``,
    ``friction.from``, ``controller.type`` or ``trajectory.kind`` with a new value starts that
    section afresh (the old keys belonged to the old model, controller or trajectory)."""
    d = copy.deepcopy(data)
    ov = dict(overrides)
    for key in ov:
        parts = key.split(".") if isinstance(key, str) else []
        if len(parts) != 2 or not all(parts):
            raise ConfigError(f"override key must be section.key, got {short(key)}")
        ov[key] = plain(ov[key], key)  # numpy scalars → float; None, objects → ConfigError
        if parts[0] not in SECTIONS:
            raise ConfigError(f"unknown section {parts[0]!r} in override {key!r} (sections: {', '.join(SECTIONS)})")
    # a new friction model or controller type starts its section afresh: the base
    # scenario's keys belonged to the old one (later overrides set the new one's values)
    for sec, k in (("friction", "model"), ("friction", "from"), ("controller", "type"), ("trajectory", "kind")):
        key = f"{sec}.{k}"
        if key in ov and ov[key] != d.get(sec, {}).get(k):
            d[sec] = {}
    for key, value in ov.items():
        sec, k = key.split(".")
        d.setdefault(sec, {})[k] = value
    return d
