"""The kernel ABI: the one C signature of every generated kernel, and what the steppers may read.

Every kernel the library generates (:mod:`frictionlab.symbolic.codegen`) is a C-callable function

    void f(double t, double *y, double *p, double *w, double *dy, double *out)

handed to compiled code by its address (int64) and called there with :func:`call`.  Passing the
address as an integer keeps every stepper's type signature fixed, so no stepper is recompiled for
a new controller or friction model, and the call costs about as much as a direct call (measured:
~6 ns including a 2-state update; numba first-class function objects passed down a call chain
cost ~35 ns per call).

The steppers (:mod:`frictionlab.sim.steppers`) integrate ẏ = f(t, y; p, w) knowing only this
contract, nothing of what the states, parameters or outputs mean:

* ``fns = [rhs, jac, events, jump]`` (int64 addresses at :data:`F_RHS`, :data:`F_JAC`,
  :data:`F_EVENTS`, :data:`F_JUMP`; 0 = absent);
* ``rhs`` writes ẏ to ``dy`` and up to ``NOUT`` scalar outputs to ``out``; ``out[OUT_TV]`` is
  the output whose total variation the driver sums over the steps, and the first k outputs (k
  chosen by the caller) are recorded on the output grid;
* ``jac`` writes the Jacobian block ∂f_S/∂y_S of the stiff states S row-major into ``dy``;
* ``events`` writes ``N_EVENTS`` event functions to ``out``; an event fires when one falls
  through zero within a step;
* ``jump`` applies the mode switch of the event whose index the caller wrote to ``w[W_EVENT]``
  (:func:`apply_jump`); it may change y and w;
* ``p`` (parameters) and ``w`` (discrete modes, held inputs) are opaque to the steppers, but
  for ``w[W_EVENT]``.

The sizes and the one w slot the steppers write are the generated code's
(:mod:`frictionlab.system.slots`); what a closed loop puts in ``p``, ``w`` and ``out`` is
:mod:`frictionlab.system`'s business.
"""
from __future__ import annotations

import numpy as np
from llvmlite import ir
from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit, types
from numba.extending import intrinsic

from ..system.slots import N_EVENTS, NOUT, O_U, W_EVENT

__all__ = ["F_EVENTS", "F_JAC", "F_JUMP", "F_RHS", "NOUT", "N_EVENTS", "OUT_TV", "W_EVENT", "apply_jump", "call",
           "outputs_once", "rhs_once"]

# ---- kernel slots of ``fns`` -----------------------------------------------------------------
F_RHS, F_JAC, F_EVENTS, F_JUMP = 0, 1, 2, 3
#: the output whose total variation the driver accumulates (the control u of a closed loop)
OUT_TV = O_U


@intrinsic
def call(typingctx, addr, t, y, p, w, dy, out):
    """call(addr, t, y, p, w, dy, out): invoke the kernel at ``addr`` on 1-d float64 arrays."""
    for a in (y, p, w, dy, out):
        if not (isinstance(a, types.Array) and a.dtype == types.float64 and a.ndim == 1):
            return None
    sig = types.void(addr, t, y, p, w, dy, out)

    def codegen(context, builder, signature, args):
        dptr = ir.DoubleType().as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [ir.DoubleType()] + [dptr] * 5)
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        ptrs = []
        for aty, val in zip(signature.args[2:], args[2:]):
            ary = context.make_array(aty)(context, builder, val)
            ptrs.append(builder.bitcast(ary.data, dptr))
        tt = context.cast(builder, args[1], signature.args[1], types.float64)
        builder.call(fn, [tt] + ptrs)
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True)
def rhs_once(addr, t, y, p, w):
    """dy of the kernel at ``addr`` at one point (a fresh array; ``out`` discarded)."""
    dy = np.empty_like(y)
    out = np.zeros(NOUT)
    call(addr, t, y, p, w, dy, out)
    return dy


@njit(cache=True)
def outputs_once(addr, t, y, p, w):
    """out of the kernel at ``addr`` at one point (event values, [u, F, d] …)."""
    dy = np.empty_like(y)
    out = np.zeros(NOUT)
    call(addr, t, y, p, w, dy, out)
    return out


@njit(cache=True)
def apply_jump(jump_addr, t, y, p, w, ev, scratch):
    """Apply the mode switch of event ``ev`` through the jump kernel (it may change y and w)."""
    w[W_EVENT] = float(ev)
    call(jump_addr, t, y, p, w, scratch, scratch)
