"""The closed loop as generated code: plant m ẍ + F = u (3.1) + friction model + controller.

:func:`build_system` takes the friction model's and the controller's definitions, assembles the
closed loop symbolically (:class:`~frictionlab.system.loop.Loop`) and generates the kernels the
engine calls, all with the one signature of :mod:`frictionlab.sim.ffi`:

==============================  =============================================  ====================
kernels                         what                                           built by
==============================  =============================================  ====================
``cl_rhs``, ``cl_jac``          continuous closed loop: ẏ, out = [u, F, d]     :mod:`.closed_loop`
``pl_rhs``, ``pl_jac``          plant alone, u = w[W_U] held                   :mod:`.closed_loop`
``ctrl_pre`` … ``ctrl_law_sv``  the controller alone (sampled loop, C export)  :mod:`.controller`
``fr_eval``, ``fr_rate``        the friction force and Ḟ outside the loop      :mod:`.friction`
``cl_events``, ``cl_jump``,     stick/slip, reversals, Filippov sliding        :mod:`.closed_loop`
``pl_events``, ``pl_jump``
==============================  =============================================  ====================

:func:`get_system` builds a structure once per process (the generated module itself is cached
on disk by its text, :func:`frictionlab.symbolic.codegen.build_module`); a parameter value never
generates code: values travel in the parameter vector :meth:`System.params`.
"""
from __future__ import annotations

import hashlib

import numpy as np
import sympy as sp

from ..errors import FrictionlabError, reason
from ..plugins import defined_wrong, is_user_class
from ..sim.budget import check_build
from ..symbolic.builder import Definition
from ..symbolic import native
from ..symbolic.codegen import GENERATOR_VERSION, build_module
from .closed_loop import event_kernels, filippov_term, rhs_kernels
from .controller import controller_kernels
from .expressions import shared_constants
from .friction import friction_kernels
from .compiled import System
from .loop import Loop
from . import stored


def kernel_functions(sysm: System) -> dict:
    """Kernel name → its :class:`~frictionlab.symbolic.codegen.Function` (the C exporter reads
    ``.c_body()``); a System loaded from the disk cache regenerates them on first use."""
    if sysm.functions is None:
        sysm.functions = build_system(sysm.friction, sysm.controller, *sysm.build).functions
    return sysm.functions


def build_system(friction: Definition, controller: Definition | None = None, filippov: bool = True,
                 phase: bool = True, share: tuple = ()) -> System:
    """Generate (or load from the cache) the kernels of the closed loop ``friction`` + ``controller``.

    Parameters
    ----------
    friction, controller : Definition
        The plant friction model's and the controller's definitions (``controller=None``: the
        model alone — its ``pl_*`` and ``fr_*`` kernels).
    filippov : bool
        Integrate a sliding-mode sgn term of the law in the Filippov sense
        (:mod:`frictionlab.system.closed_loop`).
    phase : bool
        Integrate sgn ẋ and |ẋ| in their phase form with located reversals; ``False`` gives the
        literal right-hand side (what an outside solver without events must integrate — the
        benchmarks' peers).
    share : tuple of str
        Names from :func:`~frictionlab.system.expressions.shared_constants`: the closed-loop
        kernels read the friction parameter X wherever the controller reads its constant ``plant_X``.
    """
    lp = Loop(friction, controller, phase, share)
    slide = zeta_eq = None
    if controller is not None and filippov and not lp.stick:
        slide, zeta_eq = filippov_term(lp)
    funcs = rhs_kernels(lp, slide, zeta_eq)
    n_pre = 0
    if controller is not None:
        ctrl, n_pre = controller_kernels(lp)
        funcs += ctrl
    funcs += friction_kernels(lp)
    funcs += event_kernels(lp, slide, zeta_eq)
    doc = f"friction {friction.type!r}" + (f", controller {controller.type!r}" if controller is not None else "")
    lib = native.build(funcs, lp.layout.p_traj, doc)   # the C compiler runs while numba's module is written
    mod = build_module(funcs, doc=doc)
    return System(friction, controller, lp.layout, mod, lp.stick, lp.oracle, frozenset(f.name for f in funcs),
                  np.array(lp.S_cl, dtype=np.int64), np.array(lp.S_pl, dtype=np.int64), lp.phase_cl, lp.phase_pl,
                  slide is not None, n_pre, (filippov, phase, share), {f.name: f for f in funcs}, lib)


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


def store_key(friction, controller, build: tuple) -> str:
    """The content key of the loop ``friction`` + ``controller`` built with ``build``."""
    h = hashlib.sha256()
    for part in (GENERATOR_VERSION, stored.code_hash(), repr(build), _definition_text(friction),
                 _definition_text(controller)):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:32]


_SYSTEMS: dict = {}


def fingerprint(d):
    """Structure of a definition: what decides its generated code (never a parameter value)."""
    if d is None:
        return None
    opts = tuple(sorted((k, repr(o.value)) for k, o in d.options.items()))
    return (d.kind, d.type, d.cls, opts, tuple((p.name, p.size) for p in d.params), d.state_names)


def _compile_failure(exc: Exception, friction, controller):
    """The PluginError for a user's definition that cannot be compiled (a RecursionError on
    deeply nested expressions, a force that is complex or not comparable at rest …), located at
    its ``define``; None for frictionlab's own definitions (a bug, to be seen in full)."""
    user = [d.cls for d in (controller, friction) if d is not None and d.cls is not None and is_user_class(d.cls)]
    if not user:
        return None
    n = sum(len(d.states) for d in (friction, controller) if d is not None)
    if isinstance(exc, RecursionError):
        why = "its expressions nest too deeply (RecursionError); fewer states or simpler terms"
    else:
        why = reason(exc, 160)
    return defined_wrong(user[0], f"compiling the loop ({n} states) failed: {why}")


def get_system(friction, controller=None, filippov: bool = True, phase: bool = True) -> System:
    """The generated closed loop for these definitions (built once per structure per process);
    ``filippov=False, phase=False`` gives the literal right-hand side (see :func:`build_system`)."""
    share = shared_constants(friction, controller)
    key = (fingerprint(friction), fingerprint(controller), filippov, phase, share)
    sysm = _SYSTEMS.get(key)
    if sysm is None:
        # refused before the expensive work, unless forced: the Jacobian, and already the content key
        # of the store (the text of every expression: 185 s CPU for 1,200 densely coupled states)
        check_build(friction, controller)
        try:
            k = store_key(friction, controller, (filippov, phase, share))
            rec = stored.load(k)
            if rec is not None:
                sysm = System(friction, controller, **rec)
            else:
                sysm = build_system(friction, controller, filippov, phase, share)
                sysm.store_key = k
                stored.save(k, sysm)
        except FrictionlabError:
            raise
        except Exception as exc:  # noqa: BLE001 - a user's expressions that cannot be compiled: theirs
            err = _compile_failure(exc, friction, controller)
            if err is None:
                raise
            raise err from exc
        _SYSTEMS[key] = sysm
    return sysm


def setup_system(setup) -> System:
    """The System of a validated scenario (:class:`~frictionlab.scenarios.loader.Setup`), with its
    ``simulation.switching`` choice."""
    return get_system(setup.friction, setup.controller, setup.sim.get("switching", "filippov") == "filippov")
