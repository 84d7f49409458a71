"""Scenarios are data: TOML files with sections [plant], [friction], [trajectory], [initial],
[controller], [simulation] (and an optional [meta]).  Built-ins ship in this package
(``paper/lugre-1``, ``baseline/pd`` …).  Every key is validated; an unknown section or key, a
wrong type or an out-of-range value is a :class:`ConfigError` naming the dotted key and value.
"""
from __future__ import annotations

import math
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..trajectories import from_section as traj_from_section, span as traj_span
from ..sim.budget import check_structure
from ..config import Section, guarded, read_toml, short
from . import schema
from .setup import Setup
from .source import DATA_FOLDERS, SECTIONS, builtin_names, data_scenario_names, locate, override  # noqa: F401 - the loader's names
from .. import config
from ..errors import ParameterError
from ..models.api import FrictionModel
from ..models.registry import get_spec
from ..plugins import instantiate, load_object
from ..sim.sampled import DISCRETIZATION
from ..sim.sampled import VELOCITY
from ..controllers.api import Controller
from ..controllers.registry import resolve as resolve_controller
from ..symbolic.builder import Definition, PlantInfo
from ..disturbances import from_section

#: ``with_overrides()`` without overrides (an explicit None is a ConfigError)
_NO_OVERRIDES = object()


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: a name and its nested data (dict of sections).

    ``Scenario(name, data)`` with a name that is not a string or data that is not a dict of
    sections is a :class:`~frictionlab.errors.ConfigError` (so is a missing one).
    """

    name: str = None
    data: dict = field(default=None, repr=False)
    root: Path | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"Scenario(name, data): name must be a non-empty string, got {short(self.name)}")
        if not isinstance(self.data, dict):
            raise ConfigError(f"Scenario({short(self.name)}, data): data must be a dict of sections "
                              f"(e.g. {{'plant': {{'m': 1.0}}}}), got {short(self.data)}")

    def with_overrides(self, overrides: dict = _NO_OVERRIDES, *, controller=None, **kw) -> "Scenario":
        """Return a copy with dotted-key overrides applied, e.g. ``{"controller.c1": 80}``.

        Validated at once (with ``controller`` in place of ``[controller] type`` if given).
        Overriding ``friction.model``/``friction.from``, ``controller.type`` or
        ``trajectory.kind`` with a new value starts that section afresh (the old keys belonged
        to the old model, controller or trajectory).
        """
        if not isinstance(self.data, dict):
            raise ConfigError(f"scenario {short(self.name)}: its data must be a dict of sections, got "
                              f"{type(self.data).__name__}")
        if overrides is _NO_OVERRIDES:
            overrides = {}
        if not isinstance(overrides, dict):
            got = "None" if overrides is None else f"a {type(overrides).__name__}"
            raise ConfigError(f"overrides must be a dict of dotted keys such as {{'controller.k1': 80.0}}, got {got} "
                              "(with_overrides() with no argument gives an unchanged copy)")
        d = override(self.data, {**overrides, **kw})
        out = Scenario(self.name, d, self.root)
        compile_scenario(out, controller=controller)  # validate now, where the bad value enters
        return out

    def get(self, dotted: str, default=None):
        """The value of ``"section.key"`` as written (``default`` when absent)."""
        parts = dotted.split(".", 1) if isinstance(dotted, str) else []
        if len(parts) != 2 or not all(parts):
            raise ConfigError(f"Scenario.get expects 'section.key', got {short(dotted)}")
        table = self.data.get(parts[0], {})
        return table.get(parts[1], default) if isinstance(table, dict) else default

    def to_toml(self) -> str:
        lines = []
        for sec in SECTIONS:
            if sec in self.data:
                lines.append(f"[{sec}]")
                for k, v in self.data[sec].items():
                    lines.append(f"{k} = {_toml_value(v)}")
                lines.append("")
        return "\n".join(lines)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


def load_toml(path, what: str = "scenario file") -> dict:
    """Read a TOML file; a missing, unreadable or non-TOML file is one ConfigError line."""
    return read_toml(path, what)


def scenario(name_or_path, **overrides) -> Scenario:
    """Load a built-in scenario by name (``"paper/lugre-1"``) or a TOML file by path."""
    if isinstance(name_or_path, Scenario):
        return name_or_path.with_overrides(overrides) if overrides else name_or_path
    if not isinstance(name_or_path, (str, Path)):
        raise ConfigError(f"a scenario is a built-in name, a TOML path or a Scenario, got type {type(name_or_path).__name__}")
    data, name, root = locate(name_or_path)
    sc = Scenario(name, data, root)
    compile_scenario(sc)
    return sc.with_overrides(overrides) if overrides else sc


class PartialModelWarning(UserWarning):
    """``[friction] from`` reads the friction of a file that also holds the mass or the offset."""


#: the model files whose left-out parts ``[friction] from`` has named (once per file and process)
_WARNED: set = set()


def _model_file(key: str, src, root) -> tuple[dict, str]:
    """(the parsed TOML, its path) of the ``from`` file of ``key`` (relative to the scenario's folder
    when it is there, else to the working directory)."""
    if not isinstance(src, str) or not src:
        raise ConfigError(f"{key} must be a path string, got {short(src)}")
    path = Path(src)
    if not path.is_absolute() and root is not None and (root / path).is_file():
        path = root / path
    try:
        return load_toml(path, f"{key} = {src!r}: model file"), str(path)
    except ConfigError as exc:                  # invalid TOML names the path only: name the key too
        if str(exc).startswith(key):
            raise
        raise ConfigError(f"{key} = {src!r}: {exc}") from None


def _friction_section(d: dict, root) -> Section:
    """[friction], with ``from = "model.toml"`` merged in (keys beside ``from`` override the file's).

    A file that also holds the axis's mass or offset (``identify --save``) warns once
    (:class:`PartialModelWarning`) that they are left out: ``[plant] from`` takes them too."""
    fr = dict(d.get("friction") or {})
    src = fr.pop("from", None)
    if src is not None:
        saved, path = _model_file("friction.from", src, root)
        table = saved.get("friction")
        if not isinstance(table, dict) or "model" not in table:
            raise ConfigError(f"friction.from = {src!r}: the file has no [friction] table with a model")
        fr = {**table, **fr}
        left = _left_out(saved, given_mass="m" in (d.get("plant") or {}), given_d=bool(d.get("disturbance")))
        if left and path not in _WARNED:
            _WARNED.add(path)
            warnings.warn(f"friction.from = {src!r} takes the friction only: the file's {' and '.join(left)} "
                          f"{'are' if len(left) > 1 else 'is'} left out ([plant] from = {src!r} brings the whole "
                          "axis)", PartialModelWarning, stacklevel=4)
    return Section("friction", fr)


def _left_out(saved: dict, given_mass: bool = False, given_d: bool = False) -> list[str]:
    """The parts of an ``identify --save`` file beside its friction that the scenario does not give
    itself: its mass (unless ``given_mass``) and its offset (unless ``given_d``)."""
    ident = saved.get("identified") if isinstance(saved.get("identified"), dict) else {}
    plant = saved.get("plant") if isinstance(saved.get("plant"), dict) else {}
    dist = saved.get("disturbance") if isinstance(saved.get("disturbance"), dict) else {}
    out = []
    m = plant.get("m", ident.get("M"))
    if isinstance(m, (int, float)) and not given_mass:
        out.append(f"mass m = {m:.6g} kg")
    off = -dist["amplitude"] if isinstance(dist.get("amplitude"), (int, float)) else ident.get("offset")
    if isinstance(off, (int, float)) and not given_d:
        out.append(f"offset {off:.6g} N")
    return out


#: the sections of the scenario that ``[plant] from`` fills from the axis file
AXIS_PARTS = ("plant", "friction", "disturbance")
#: every section an axis file may hold (``[parameters]``, ``[identified]``: provenance, not read)
AXIS_FILE_SECTIONS = (*AXIS_PARTS, "parameters", "identified")


def _with_axis(d: dict, root) -> dict:
    """The scenario's sections with ``[plant] from = "axis.toml"`` (an ``identify --save`` file)
    merged in: its mass, friction and offset (``[disturbance] kind = "constant"``, d = −offset).
    Keys beside ``from`` in [plant] override the file's; so does a scenario [friction] of the same
    model (another model replaces the file's), and a [disturbance] of the same kind.  Every problem
    of the file is one ConfigError line naming ``plant.from``."""
    plant = d.get("plant")
    src = Section("plant", plant).string("from", None)    # read through the Section: the key reference records it
    if src is None:
        return d
    saved, _ = _model_file("plant.from", src, root)
    key = f"plant.from = {src!r}"
    for sec in saved:
        if sec not in AXIS_FILE_SECTIONS:
            raise ConfigError(f"{key}: unknown section [{sec}] in the axis file (it holds "
                              f"{', '.join(AXIS_FILE_SECTIONS)})")
        if not isinstance(saved[sec], dict):
            raise ConfigError(f"{key}: [{sec}] of the axis file must be a table, got {short(saved[sec])}")
    file_plant, file_fr, file_d = (dict(saved.get(s) or {}) for s in AXIS_PARTS)
    for k in file_plant:
        if k != "m":
            raise ConfigError(f"{key}: unknown key plant.{k} in the axis file (it holds plant.m)")
    if "m" not in file_plant:
        raise ConfigError(f"{key}: the file has no [plant] m (a friction model alone: use [friction] from)")
    if "model" not in file_fr:
        raise ConfigError(f"{key}: the file has no [friction] table with a model")
    for sec, table in (("plant", file_plant), ("friction", file_fr), ("disturbance", file_d)):
        _check_axis_part(key, sec, table)
    out = dict(d)
    out["plant"] = {**file_plant, **{k: v for k, v in plant.items() if k != "from"}}
    fr = dict(d.get("friction") or {})
    if "from" in fr:
        raise ConfigError(f"{key} and friction.from = {fr['from']!r}: give one (plant.from brings the friction too)")
    out["friction"] = fr if fr.get("model", file_fr["model"]) != file_fr["model"] else {**file_fr, **fr}
    ds = dict(d.get("disturbance") or {})
    if file_d and ds and ds.get("kind", "none") != file_d.get("kind"):
        raise ConfigError(f"{key} brings the identified offset as [disturbance] kind = {file_d.get('kind')!r}; the "
                          f"scenario's own [disturbance] kind = {ds.get('kind', 'none')!r} cannot be combined with it")
    if file_d or ds:
        out["disturbance"] = {**file_d, **ds}
    return out


def _check_axis_part(key: str, sec: str, table: dict) -> None:
    """ConfigError naming ``key`` for a bad value in the axis file's [plant], [friction] or
    [disturbance] (validated as the scenario will)."""
    try:
        if sec == "plant":
            s = Section("plant", table)
            next(k for k in schema.PLANT if k.name == "m").read(s)
        elif sec == "friction":
            s = Section("friction", table)
            guarded(s, "friction.model", lambda: _friction(s, None))
        elif table:
            s = Section("disturbance", table)
            from_section(s, 1.0)
        else:
            return
        s.done()
    except ConfigError as exc:
        raise ConfigError(f"{key}: in the axis file, {exc}") from None


def _friction(sec: Section, root):
    """The plant friction model's definition: a registered model, or a user's ``file.py:Class``."""

    name = sec.string("model", "lugre")
    if ":" in name:
        obj = load_object(name, FrictionModel, "friction.model", root)
        model = instantiate(obj, "friction.model", name)
    else:
        try:
            model = get_spec(name)
        except ParameterError as exc:
            raise ConfigError(f"friction.model = {name!r}: {exc}") from None
    return model.build(sec)


def chain_settings(d: dict, sim: dict, m: float) -> dict:
    """The sampled loop's [sensor], [actuator] and controller.discretization/m_nominal settings.

    In the continuous loop every one of these keys is a ConfigError naming it.
    """

    sampled = sim["loop"] == "sampled"
    given = [f"{sec}.{k}" for sec in ("sensor", "actuator") for k in (d.get(sec) or {})]
    given += [f"controller.{k}" for k in ("discretization", "m_nominal") if k in (d.get("controller") or {})]
    if given and not sampled:
        raise ConfigError(f"{given[0]} needs simulation.loop = 'sampled' (the continuous loop has ideal sensors and "
                          "actuator and no sample period)")
    se = Section("sensor", d.get("sensor"))
    out = {
        "resolution": se.number("resolution", 0.0, nonneg=True),
        "noise_std": se.number("noise_std", 0.0, nonneg=True),
        "seed": se.number("seed", 0, integer=True, nonneg=True),
        "velocity": se.choice("velocity", set(VELOCITY), "exact"),
        "cutoff_hz": se.number("velocity_cutoff_hz", 200.0, positive=True),
        "observer_hz": se.number("observer_bandwidth_hz", 100.0, positive=True),
    }
    se.done()
    ac = Section("actuator", d.get("actuator"))
    umax, rmax = ac.number("u_max", None, positive=True), ac.number("rate_max", None, positive=True)
    out.update(u_max=math.inf if umax is None else umax, rate_max=math.inf if rmax is None else rmax,
               delay=ac.number("delay_samples", 0, integer=True, nonneg=True, hi=1000))
    ac.done()
    ct = Section("controller", {k: v for k, v in (d.get("controller") or {}).items() if k in ("discretization", "m_nominal")})
    out.update(discretization=ct.choice("discretization", set(DISCRETIZATION), "implicit"),
               m_nominal=ct.number("m_nominal", m, positive=True))
    return out


def compile_scenario(sc: Scenario, controller=None) -> Setup:
    """Validate every section of ``sc`` and build the definitions for the engine.

    ``controller`` (a Controller class or instance) replaces ``[controller] type``.  The last
    :data:`COMPILED_CACHE` results are kept, keyed by the scenario's name, data, root and the
    controller object, so that ``simulate()`` of a ``with_overrides()`` copy validates once (a
    Setup is never modified by its users).
    """
    if config.RECORDER is not None:        # docs.py records the keys the loader reads: no cache
        return _compile(sc, controller)
    key = (sc.name, repr(sc.data), str(sc.root), id(controller))
    hit = _COMPILED.get(key)
    if hit is not None and hit[0] is controller:
        _COMPILED.move_to_end(key)
        return hit[1]
    setup = _compile(sc, controller)
    _COMPILED[key] = (controller, setup)       # the controller is held so that its id stays its own
    while len(_COMPILED) > COMPILED_CACHE:
        _COMPILED.popitem(last=False)
    return setup


#: validated scenarios kept by :func:`compile_scenario` (least recently used dropped first)
COMPILED_CACHE = 64
_COMPILED: OrderedDict = OrderedDict()


def _compile(sc: Scenario, controller) -> Setup:

    d = sc.data
    for sec in d:
        if sec not in SECTIONS:
            raise ConfigError(f"unknown section [{sec}] (sections: {', '.join(SECTIONS)})")
    d = _with_axis(d, sc.root)
    check_structure(d)  # a 10⁶-centre RBF grid is refused before anything is built
    meta = Section("meta", d.get("meta"))
    for k in schema.META:
        k.read(meta)
    meta.done()

    pl = Section("plant", d.get("plant"))
    m = next(k for k in schema.PLANT if k.name == "m").read(pl)
    pl.done()

    friction = _defined_friction(_friction_section(d, sc.root), sc.root)   # (warnings: stacklevel from here)

    tr = Section("trajectory", d.get("trajectory"))
    traj_code, tp = traj_from_section(tr, sc.root)
    tr.done()

    y0 = initial_state(d, friction)
    cdef, cobj = controller_definition(d, sc.root, m, friction, controller)

    si = Section("simulation", d.get("simulation"))
    sim = {k.name: k.read(si) for k in schema.SIMULATION}
    si.done()
    if sim["dt_out"] > sim["t_end"]:
        raise ConfigError(f"simulation.dt_out = {sim['dt_out']!r} exceeds simulation.t_end = {sim['t_end']!r}")
    if sim["loop"] == "sampled" and sim["Ts"] > sim["t_end"]:
        raise ConfigError(f"simulation.Ts = {sim['Ts']!r} exceeds simulation.t_end = {sim['t_end']!r}")
    if sim["t_end"] > traj_span(traj_code, tp) * (1 + 1e-9):
        raise ConfigError(f"simulation.t_end = {sim['t_end']!r} exceeds the span of the trajectory file "
                          f"{tr.data.get('path')!r}, {traj_span(traj_code, tp)!r} s")
    if sim["loop"] == "sampled" and sim["solver"] == "reference":
        raise ConfigError("simulation.solver = 'reference' supports loop = 'continuous' only")
    if not math.isfinite(sim["t_end"] / sim["dt_out"]) or sim["t_end"] / sim["dt_out"] > 5e6:
        raise ConfigError(f"simulation.t_end = {sim['t_end']:g} s at simulation.dt_out = {sim['dt_out']:g} s gives "
                          f"{sim['t_end'] / sim['dt_out']:.3g} output points (limit 5e6): use a larger dt_out")
    chain = chain_settings(d, sim, m)

    ds = Section("disturbance", d.get("disturbance"))
    dist = from_section(ds, sim["t_end"])
    ds.done()
    return Setup(sc.name, m, friction, traj_code, tp, np.array(y0, dtype=np.float64), cdef, cobj, sim,
                 chain, dist, type(cobj).channels is not Controller.channels or bool(cobj.derived))


def friction_definition(d: dict, root) -> Definition:
    """The plant friction model's definition from the sections ``d`` (axis file merged in):
    [friction] validated and built (its values, ranges and rules)."""
    return _defined_friction(_friction_section(d, root), root)


def _defined_friction(fr: Section, root) -> Definition:
    friction = guarded(fr, "friction.model", lambda: _friction(fr, root))
    fr.done()
    return friction


def initial_state(d: dict, friction: Definition) -> list:
    """[initial] validated against the friction model: [x (m), ẋ (m/s), friction states…] at t = 0."""
    ini = Section("initial", d.get("initial"))
    y0 = [ini.number("x", 0.0), ini.number("v", 0.0)]
    zmax = friction.info.get("z_max")
    for s in friction.states:
        val = ini.number(s.name, s.init)
        if s.name == "z" and zmax is not None and abs(val) > zmax:
            raise ConfigError(f"initial.z = {val!r} violates Lemma 2.1's |z(0)| <= 1/alpha_min = {zmax:.4g} m")
        y0.append(val)
    if "z" in ini.data and "z" not in friction.state_names:
        ini.used.add("z")
        if ini.data["z"] != 0:
            raise ConfigError(f"initial.z = {ini.data['z']!r}: the friction model {friction.type!r} has no "
                              f"bristle state z (it must be 0 or absent)")
    ini.done()
    return y0


def controller_definition(d: dict, root, m: float, friction: Definition, controller=None):
    """``(definition, controller object)`` of [controller] on the plant of mass ``m`` (kg) with
    ``friction`` (``controller``: a class or instance in place of ``[controller] type``)."""
    ct = Section("controller", d.get("controller"))
    for key in ("discretization", "m_nominal"):   # the sampled loop's, read by chain_settings
        ct.used.add(key)
    if controller is None:
        ctype = ct.data.get("type", "pd")
        ct.used.add("type")
        cobj = resolve_controller(ctype, root)
    else:
        ct.used.add("type")
        cobj = resolve_controller(controller)
    cdef = guarded(ct, "controller.type", lambda: cobj.build(ct, PlantInfo(m, friction)))
    ct.done()
    return cdef, cobj
