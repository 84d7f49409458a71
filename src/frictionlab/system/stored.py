"""Generated closed loops kept on disk: a structure built once is loaded, not rebuilt.

Building a :class:`~frictionlab.system.assemble.System` assembles the loop symbolically,
differentiates it for the Jacobians, eliminates common sub-expressions and prints the kernels —
most of the start-up of a run (docs/engine.md, "Start-up").  Its result is small: the generated
module's name (the module itself and numba's machine code are already cached by
:mod:`frictionlab.symbolic.codegen`), the layout, the Jacobian blocks and a few flags.  It is
stored in ``$FRICTIONLAB_CACHE/systems/<key>.pkl``.

The key is the *content* of what the code is generated from, so that a stored loop is never stale:

* the definitions' expressions (output, derivatives, stiction levels, shared sub-expressions),
  their parameter and state symbols, options and class — a plugin whose law is edited gets a new
  key, a changed parameter *value* does not;
* how the loop is built (Filippov sliding, phase form, shared constants);
* the source of every module of frictionlab (any change of the package rebuilds every loop once).

A stored entry that cannot be read (corrupt, written by another version) is ignored and rebuilt.
"""
from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from pathlib import Path

import sympy as sp

from ..symbolic.codegen import GENERATOR_VERSION, cache_dir, load_module

_CODE_HASH: list = []


def _code_hash() -> str:
    """Hash of the source of the whole frictionlab package (computed once per process)."""
    if not _CODE_HASH:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
        _CODE_HASH.append(h.hexdigest())
    return _CODE_HASH[0]


def _definition_text(d) -> str:
    """Everything of a definition its generated code depends on (never a parameter value)."""
    if d is None:
        return "none"
    cls = d.cls
    parts = [d.kind, d.type, f"{getattr(cls, '__module__', '')}:{getattr(cls, '__qualname__', '')}",
             repr(sorted((k, repr(o.value)) for k, o in d.options.items())),
             repr([(p.name, [s.name for s in p.symbols]) for p in d.params]),
             repr([(s.name, s.symbol.name, s.stiff) for s in d.states]),
             sp.srepr(sp.sympify(d.output)), repr([sp.srepr(sp.sympify(e)) for e in d.derivs]),
             sp.srepr(d.stiction) if d.stiction is not None else "-",
             repr(sorted((k, sp.srepr(v) if isinstance(v, sp.Basic) else repr(type(v))) for k, v in d.extras.items())),
             repr([sp.srepr(s) for s in d.inputs.symbols().values()])]
    return "\n".join(parts)


def key(friction, controller, build: tuple) -> str:
    """The content key of the loop ``friction`` + ``controller`` built with ``build``."""
    h = hashlib.sha256()
    for part in (GENERATOR_VERSION, _code_hash(), repr(build), _definition_text(friction),
                 _definition_text(controller)):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:32]


def _folder() -> Path:
    d = cache_dir().parent / "systems"
    d.mkdir(parents=True, exist_ok=True)
    return d


def load(k: str) -> dict | None:
    """The stored record of key ``k`` (the System's fields, its module imported), or None (not
    stored, the generated module gone, or an entry that cannot be read)."""
    try:
        with (_folder() / f"{k}.pkl").open("rb") as fh:
            rec = pickle.load(fh)
        rec["module"] = load_module(rec["module"])
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, KeyError, TypeError, ValueError, ImportError):
        return None
    return rec if rec["module"] is not None else None


def save(k: str, system) -> None:
    """Store ``system`` under key ``k`` (best effort: a read-only or full cache only costs a
    rebuild next time)."""
    rec = {"layout": system.layout, "module": system.module.__name__, "stick": system.stick,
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
