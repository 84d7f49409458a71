"""A run of a scenario validated before: no sympy, no definitions rebuilt.

The first run of a scenario validates it (:func:`~frictionlab.scenarios.loader.compile_scenario`:
the friction model's and the controller's ``define``, in sympy), gets its generated loop
(:mod:`frictionlab.system.stored`) and runs it.  Everything that run read of the validated
scenario is plain data: the parameter vector's values, the states' initial values, scales and
bounds, the settings, the trajectory's and the disturbance's blocks.  :func:`remember` keeps it
(the definitions as :class:`~frictionlab.symbolic.record.FrozenDefinition`) in
``$FRICTIONLAB_CACHE/setups/<key>.pkl``; :func:`simulate` of the same scenario later reads it
back and runs the stored loop, on the same arrays, so the numbers are the same bit for bit.

The key is the scenario's *content*: its name, its sections after the overrides, its folder, the
source of every module of frictionlab and the generator's version.  A changed value, a changed
file of the package, another scenario file at the same path — each is another key, so a stored
record is never stale.  What a scenario reads from other files (a trajectory or model file, a
user's plugin and whatever it imports) is not in that content, so such scenarios are never
stored (:func:`storable`): they take the full path every time.
"""
from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import pickle
import tempfile
import time
from pathlib import Path

from .. import config
from ..errors import ConfigError
from ..scenarios.source import locate, override
from ..symbolic.cache import GENERATOR_VERSION, cache_dir
from ..symbolic.record import freezable, freeze
from ..system import stored
from ..system.compiled import System
from . import budget
from .engine import simulate_engine
from .result import Result, error_filter
from .run import kernels

#: records written per process at most (a loop over thousands of values keeps the first ones)
MAX_REMEMBERED = 32
#: records kept in the cache folder; past it the least recently written quarter is removed
MAX_RECORDS = 4096
_REMEMBERED: list = []
#: characters of a string value that may name a file or a plugin (``path``, ``from``, ``file.py:Class``)
_FILE_CHARS = ("/", "\\", ":", ".")


#: simulation options :func:`frictionlab.simulate` takes plainly (``h=1e-5``)
PLAIN_SIM_KEYS = {"integrator", "jac_every", "solver", "rtol", "atol", "method", "h", "step", "loop", "Ts", "t_end",
                   "dt_out", "hmax", "max_steps", "metric_window", "verdict_error_ratio",
                   "verdict_growth", "verdict_saturation"}


def dotted_overrides(overrides: dict, solver=None, rtol=None, atol=None) -> dict:
    """The dotted-key overrides of :func:`frictionlab.simulate`'s keyword arguments: dotted keys as
    given, the plain simulation options and ``solver``, ``rtol``, ``atol`` under ``simulation.``;
    another plain name is a ConfigError."""
    ov = {}
    for k, v in overrides.items():
        if "." in k:
            ov[k] = v
        elif k in PLAIN_SIM_KEYS:
            ov[f"simulation.{k}"] = v
        else:
            raise ConfigError(f"unknown simulate() option {k!r} (use dotted keys such as 'controller.c1')")
    for k, v in (("solver", solver), ("rtol", rtol), ("atol", atol)):
        if v is not None:
            ov[f"simulation.{k}"] = v
    return ov


def storable(data: dict) -> bool:
    """Whether a scenario's sections ``data`` are its whole content: no string value outside
    [meta] that could name a file or a plugin (a path, ``file.py:Class``, ``package.module:Class``)."""
    def plain(v) -> bool:
        if isinstance(v, str):
            return not any(c in v for c in _FILE_CHARS)
        if isinstance(v, dict):
            return all(plain(x) for x in v.values())
        if isinstance(v, (list, tuple)):
            return all(plain(x) for x in v)
        return True
    return all(plain(table) for sec, table in data.items() if sec != "meta")


def key(name: str, data: dict, root) -> str:
    """The content key of a scenario: its name, sections, folder, frictionlab's source and the
    generator's version."""
    h = hashlib.sha256()
    text = json.dumps(data, sort_keys=True, default=repr, allow_nan=True)
    for part in ("setup-1", GENERATOR_VERSION, stored.code_hash(), name, str(root), text):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:32]


def _folder() -> Path:
    d = cache_dir().parent / "setups"
    d.mkdir(parents=True, exist_ok=True)
    return d


def remember(sc, setup, sysm: System, channels=None) -> None:
    """Keep the validated scenario ``setup`` of ``sc`` (a Scenario) with its loop ``sysm`` for
    :func:`simulate`; ``channels`` stands in for the controller object's derived channels
    (:func:`frictionlab.controllers.api.stored_channels`: None, a built-in's, or False for a
    method of its own).  Best effort: a scenario that is not :func:`storable`, channels that
    cannot be stored, a definition with non-plain options, or a read-only cache is skipped."""
    if (len(_REMEMBERED) >= MAX_REMEMBERED or config.RECORDER is not None or sysm.store_key is None
            or channels is False or not storable(sc.data) or not freezable(setup.friction)
            or not freezable(setup.controller)):
        return
    fr, ct = setup.friction, setup.controller
    frozen = dataclasses.replace(setup, friction=freeze(fr, None, fr.uses_sgn),
                                 controller=freeze(ct, error_filter(ct), ct.uses_sgn), controller_obj=channels)
    k = key(sc.name, sc.data, sc.root)
    tmp = None
    try:
        d = _folder()
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            pickle.dump({"setup": frozen, "system": sysm.store_key}, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, d / f"{k}.pkl")
        tmp = None
        _REMEMBERED.append(k)
        _prune(d)
    except (OSError, pickle.PicklingError, TypeError, AttributeError, RecursionError):
        pass                    # not stored: the run itself succeeded, and the next one takes the full path
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def _prune(d: Path) -> None:
    """Keep at most :data:`MAX_RECORDS` records in ``d``: past it, remove the oldest quarter."""
    files = list(d.glob("*.pkl"))
    if len(files) <= MAX_RECORDS:
        return
    for f in sorted(files, key=lambda f: f.stat().st_mtime)[: len(files) - 3 * MAX_RECORDS // 4]:
        f.unlink(missing_ok=True)


def recall(name: str, data: dict, root) -> tuple | None:
    """``(setup, System)`` of the scenario with this content, remembered before, or None (not
    stored, its loop gone from the store, or a record that cannot be read)."""
    try:
        with (_folder() / f"{key(name, data, root)}.pkl").open("rb") as fh:
            rec = pickle.load(fh)
        setup, skey = rec["setup"], rec["system"]
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, KeyError, TypeError, ValueError, ImportError):
        return None
    srec = stored.load(skey)
    if srec is None:
        return None
    return setup, System(setup.friction, setup.controller, **srec)


def simulate(name_or_path, overrides: dict | None = None, force: bool = False, announce=None) -> Result | None:
    """The engine's Result of the scenario ``name_or_path`` (a built-in name or a TOML path) with
    dotted-key ``overrides``, when it was validated and run before (:func:`remember`); None
    otherwise (the caller takes the full path).  Raises as
    :func:`frictionlab.sim.simulate.simulate` does."""
    if not isinstance(name_or_path, (str, Path)):
        return None
    data, name, root = locate(name_or_path)
    if overrides:
        data = override(data, overrides)
    if not storable(data):
        return None
    t0 = time.perf_counter()
    got = recall(name, data, root)
    if got is None:
        return None
    setup, sysm = got
    budget.check(setup, force, announce)
    kernels(sysm, setup.sim["loop"])
    return simulate_engine(setup, sysm, time.perf_counter() - t0)
