"""A generated closed loop as the engine sees it: kernel addresses, layout, flags — no sympy.

:class:`System` is what :mod:`frictionlab.system.assemble` builds from two definitions and what
:mod:`frictionlab.system.stored` loads from the disk.  The engine (:mod:`frictionlab.sim.run`)
reads only this: the kernels' addresses (the native library, else numba's cfuncs), the layout of
y and p, the Jacobian blocks and the discrete-mode flags.  The definitions it came from are kept
for the parameter vector (:meth:`System.params`) and for regenerating its functions.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..symbolic import nativelib
from ..symbolic.cache import load_module
from .layout import Layout
from .slots import NW


@dataclass
class System:
    """A generated closed loop: kernel addresses, layout, and the definitions it came from."""

    friction: object                            # the friction model's Definition (or its frozen record)
    controller: object                          # the controller's, or None (the model alone)
    layout: Layout
    module: object                              # the generated numba module (or its name, imported when used)
    stick: bool
    oracle: bool
    kernel_names: frozenset = frozenset()       # the kernels the module holds
    S_cl: np.ndarray = None                     # Jacobian block of cl_rhs (state indices)
    S_pl: np.ndarray = None                     # Jacobian block of pl_rhs
    phase_cl: bool = False                      # cl_rhs in phase form (reversal events)
    phase_pl: bool = False
    sliding: bool = False                       # cl_rhs integrates a sliding-mode sgn in the Filippov sense
    n_pre: int = 0                              # per-sample slots w[NW:NW + n_pre] that ctrl_pre fills
    build: tuple = ()                           # (filippov, phase, share) it was built with
    functions: dict | None = field(default=None, repr=False)   # kernel name → codegen.Function, when built here
    native: str | None = None                   # name of the kernels' shared library (symbolic.native), if built
    store_key: str | None = None                # its key in the store of generated loops (system.stored)

    @property
    def nw(self) -> int:
        """Length of the w array: the NW slots and the controller's per-sample values."""
        return NW + self.n_pre

    def address(self, kernel: str) -> int:
        """Address of a generated kernel: in the native library when there is one (and
        ``FRICTIONLAB_KERNELS`` is not ``numba``), else the numba cfunc (compiled on first use;
        cached on disk)."""
        if kernel not in self.kernel_names:
            return 0
        lib = nativelib.load(self.native) if nativelib.enabled() else None
        if lib is not None:
            return lib.address(kernel)
        return self.generated().address(kernel)

    def generated(self):
        """The generated numba module (imported here when the System was loaded from the store)."""
        if isinstance(self.module, str):
            self.module = load_module(self.module)
        return self.module

    def params(self, friction, controller, m: float, traj_kind: int,
               traj_params, dist_kind: int = 0, dist_params=(0.0,)) -> np.ndarray:
        """The flat parameter vector p: mass ``m`` (kg), the values of ``friction`` and
        ``controller`` (definitions of this system's structure), a trajectory and a disturbance
        (``[kind, n, data…]`` blocks, see :mod:`frictionlab.trajectories`, :mod:`frictionlab.disturbances`)."""
        parts = [[m], friction.param_values]
        if controller is not None:
            parts.append(controller.param_values)
        tp = np.asarray(traj_params, dtype=np.float64)
        dp = np.asarray(dist_params, dtype=np.float64)
        return np.concatenate([np.concatenate(parts), [float(traj_kind), float(tp.size)], tp,
                               [float(dist_kind), float(dp.size)], dp]).astype(np.float64)
