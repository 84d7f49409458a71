"""Generated closed loops kept on disk: a structure built once is loaded, not rebuilt.

Building a :class:`~frictionlab.system.compiled.System` assembles the loop symbolically,
differentiates it for the Jacobians, eliminates common sub-expressions and prints the kernels —
most of the start-up of a run (docs/engine.md, "Start-up").  Its result is small: the generated
module's name (the module itself and numba's machine code are already cached by
:mod:`frictionlab.symbolic.codegen`), the layout, the Jacobian blocks and a few flags.  It is
stored in ``$FRICTIONLAB_CACHE/systems/<key>.pkl``.

The key (:func:`frictionlab.system.assemble.store_key`, made where the definitions' sympy
expressions are) is the *content* of what the code is generated from, so that a stored loop is
never stale:

* the definitions' expressions (output, derivatives, stiction levels, shared sub-expressions),
  their parameter and state symbols, options and class — a plugin whose law is edited gets a new
  key, a changed parameter *value* does not;
* how the loop is built (Filippov sliding, phase form, shared constants);
* the source of every module of frictionlab (any change of the package rebuilds every loop once).

A stored entry that cannot be read (corrupt, written by another version) is ignored and rebuilt.
Reading an entry needs no sympy (a run of a scenario validated before, :mod:`frictionlab.sim.warm`).
"""
from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from pathlib import Path

from ..symbolic.cache import cache_dir, module_available

_CODE_HASH: list = []


def code_hash() -> str:
    """Hash of the source of the whole frictionlab package (computed once per process)."""
    if not _CODE_HASH:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
        _CODE_HASH.append(h.hexdigest())
    return _CODE_HASH[0]


def _folder() -> Path:
    d = cache_dir().parent / "systems"
    d.mkdir(parents=True, exist_ok=True)
    return d


def load(k: str) -> dict | None:
    """The stored record of key ``k`` (the System's fields; its generated module by name, imported
    when first needed), or None (not stored, the generated module gone, or an entry that cannot
    be read)."""
    try:
        with (_folder() / f"{k}.pkl").open("rb") as fh:
            rec = pickle.load(fh)
        ok = isinstance(rec, dict) and module_available(rec["module"])
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, KeyError, TypeError, ValueError, ImportError):
        return None
    return dict(rec, store_key=k) if ok else None


def save(k: str, system) -> None:
    """Store ``system`` under key ``k`` (best effort: a read-only or full cache only costs a
    rebuild next time)."""
    module = system.module if isinstance(system.module, str) else system.module.__name__
    rec = {"layout": system.layout, "module": module, "stick": system.stick,
           "oracle": system.oracle, "kernel_names": system.kernel_names, "S_cl": system.S_cl, "S_pl": system.S_pl,
           "phase_cl": system.phase_cl, "phase_pl": system.phase_pl, "sliding": system.sliding,
           "n_pre": system.n_pre, "build": system.build, "native": system.native}
    try:
        d = _folder()
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(rec, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, d / f"{k}.pkl")
    except OSError:
        pass
