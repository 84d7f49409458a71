"""The exported C in the sampled loop: ``fl_step`` against the simulated plant.

The generated controller is compiled with a small shim into a shared library whose law kernel
calls ``fl_step`` once per sample; :func:`frictionlab.sim.sampled.run_sampled` then runs the
scenario's sensor chain, drive (limiter, delay) and plant — the very code of a simulation —
with that kernel in place of the generated law and no controller states of its own.  The
reference of the ``input`` form is the scenario's trajectory at t_k = k Ts, given by the
caller (the shim), as a motion planner would.

:func:`float_check` runs the double and the single-precision C in this loop and measures how far
the float32 loop departs from the double one, against the tolerance of the module's
:class:`FloatCheck`.
"""
from __future__ import annotations

import ctypes
import dataclasses
import math
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..sim.run import _sampled, kernels
from ..sim.sampled import K_DERIV, K_DIAG, K_LAW, K_LAW_SV, K_PRE
from ..sim.steppers.stats import make_stats
from ..system.assemble import setup_system
from ..system.initial import initial_arrays
from ..system.slots import W_VM, W_XM
from ..trajectories import desired_grid
from .build import find_cc
from .c import CFLAGS, ExportError, generate_c

#: float's unit roundoff u = 2**-24 (half its machine epsilon)
U32 = 2.0 ** -24
#: the float loop may depart from the double one by this many times what rounding its inputs
#: alone to float costs (module docstring of :class:`FloatCheck`)
ARITH_FACTOR = 10.0

_SHIM_C = """/* fl_shim.c - fl_step as the sampled loop's law kernel (frictionlab.export.loop) */
#include "fl_controller.h"

static fl_state S;
static const double *REF;      /* x_d, v_d, a_d (m, m/s, m/s^2) per sample */
static long NREF;
static int ROUND_IN;           /* store as float: the double build's interface and memory rounded */

static fl_real in_(double a)
{
    return ROUND_IN ? (fl_real)(float)a : (fl_real)a;
}

void fl_shim_init(const double *ref, long nref, int round_inputs)
{
    REF = ref;
    NREF = nref;
    ROUND_IN = round_inputs;
    fl_init(&S);
}

void fl_shim_law(double t, double *y, double *p, double *w, double *dy, double *out)
{
    long k = S.k < NREF ? S.k : NREF - 1;
    (void)t; (void)y; (void)p; (void)dy; (void)k;
    out[0] = (double)fl_step(&S, %(ARGS)s);
    if (ROUND_IN) {            /* and what the controller keeps to the next sample, stored as float */
        int i;
        for (i = 0; i < FL_NC; i++)
            S.c[i] = (fl_real)(float)S.c[i];
        S.u_lim = (fl_real)(float)S.u_lim;
        S.sv_gz = (fl_real)(float)S.sv_gz;
        S.sv_r = (fl_real)(float)S.sv_r;
        out[0] = (double)S.u_lim;
    }
}

void fl_shim_none(double t, double *y, double *p, double *w, double *dy, double *out)
{
    (void)t; (void)y; (void)p; (void)w; (void)dy; (void)out;
}
"""
_ARGS = {"input": "in_(w[%(XM)d]), in_(w[%(VM)d]), in_(REF[3 * k]), in_(REF[3 * k + 1]), in_(REF[3 * k + 2])",
         "compiled": "in_(t), in_(w[%(XM)d]), in_(w[%(VM)d])"}


def build_library(directory, reference: str, cc: str | None = None) -> Path:
    """Compile ``directory``'s fl_controller.c with the shim into ``fl_loop.so`` (the strict flags,
    position-independent); returns its path.  ExportError when there is no compiler or it fails."""
    d = Path(directory)
    cc = cc or find_cc()
    if cc is None:
        raise ExportError("no C compiler found (set CC or install cc/gcc/clang) to run the C in the loop")
    shim = _SHIM_C % {"ARGS": _ARGS[reference] % {"XM": W_XM, "VM": W_VM}}
    (d / "fl_shim.c").write_text(shim)
    out = d / "fl_loop.so"
    cmd = [cc, *CFLAGS, "-fPIC", "-shared", "-o", str(out), str(d / "fl_shim.c"), str(d / "fl_controller.c"), "-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 or r.stderr.strip():
        first = (r.stderr.strip().splitlines() or ["(no message)"])[0]
        raise ExportError(f"{' '.join(cmd)} failed: {first}")
    return out


@dataclass(frozen=True)
class LoopRun:
    """One run of the C in the sampled loop, every sample recorded (SI units)."""

    t: np.ndarray      #: t_k = k Ts, s
    x: np.ndarray      #: the plant's position, m
    e: np.ndarray      #: tracking error x − x_d, m
    u: np.ndarray      #: fl_step's result (the applied command u_lim,k), N
    status: int        #: the loop's status (0: ran to the end)


def run_c_loop(setup, library, reference: str = "input", round_inputs: bool = False, t_end: float | None = None,
               sysm=None) -> LoopRun:
    """Run ``setup``'s sampled loop with the compiled C (``library`` from :func:`build_library`) as
    its controller, up to ``t_end`` (s; default the scenario's); ``round_inputs``: round fl_step's
    arguments to float (a double build fed as a float interface would feed it)."""
    sysm = sysm or setup_system(setup)
    Ts = float(setup.sim["Ts"])
    t_end = float(setup.sim["t_end"] if t_end is None else t_end)
    # the shim's law stands for the whole controller: no controller states in the loop, the
    # plain law kernel (the set-valued memory is the C's own), every sample recorded
    sim = {**setup.sim, "dt_out": Ts, "t_end": t_end}
    st_ = dataclasses.replace(setup, sim=sim, chain={**setup.chain, "discretization": "implicit"})
    lib = ctypes.CDLL(str(Path(library).resolve()))
    nsamp = max(1, int(round(t_end / Ts)))
    ref = np.ascontiguousarray(desired_grid(setup.traj_kind, setup.traj_params, np.arange(nsamp + 1) * Ts))
    lib.fl_shim_init.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_int]
    lib.fl_shim_init(ref.ctypes.data, ref.shape[0], int(bool(round_inputs)))
    law = ctypes.cast(lib.fl_shim_law, ctypes.c_void_p).value
    none = ctypes.cast(lib.fl_shim_none, ctypes.c_void_p).value
    fns = kernels(sysm, "sampled").copy()       # the loop of a simulation, with the shim's kernels
    fns[K_LAW] = law
    for k in (K_DERIV, K_DIAG, K_LAW_SV, K_PRE):
        fns[k] = none
    y0, scale, bound, p, w = initial_arrays(st_, sysm)
    npl = sysm.layout.n_plant
    y0, scale, bound = (np.ascontiguousarray(a[:npl]) for a in (y0, scale, bound))
    st = make_stats(sim["max_steps"], sim["jac_every"])
    status, _bad, _tf, nrec, t, Y, _OUT, _h, extra = _sampled(st_, sysm, t_end, fns, y0, scale, bound, p, w, st)
    del lib
    n = max(1, nrec)
    x = Y[:n, 0].copy()
    return LoopRun(t[:n].copy(), x, x - ref[:n, 0], extra["u_cmd"][:n].copy(), int(status))


@dataclass(frozen=True)
class FloatCheck:
    """How far the single-precision C departs from the double C, both in the sampled loop
    against the simulated plant (SI units).

    The tolerance.  A float implementation of the loop cannot do better than its interface: its
    arguments x_meas, v_est, x_d, v_d, a_d are floats, rounded by at most u = 2**-24 relative.
    The double C fed those rounded arguments (``du_in``, ``de_in``) measures that floor — the
    first-order forward error Σ_i |∂u/∂q_i| u |q_i| of the law, carried through the closed loop
    (the loop's gains times the signals' magnitudes, as the loop itself weighs them).  Rounding
    the arithmetic as well adds at most γ_n = n u/(1 − n u) ≈ n u per expression of n operations
    (Higham, *Accuracy and Stability of Numerical Algorithms*, 2002, §3.1); for the chapter's laws
    (n of 10 to 100 operations whose rounding errors add like a random walk, √n ≤ 10) the float
    loop may depart by :data:`ARITH_FACTOR` = 10 times the floor, never less than 10 u times the
    largest |u| and |x|::

        tol_u = 10 · max(du_in, u · max|u|),   tol_e = 10 · max(de_in, u · max|x|)

    A design that departs beyond it computes something float cannot resolve (a large gain times
    a small difference, a stiff observer's update): it needs double.
    """

    scenario: str
    du: float          #: max |u_float − u_double|, N
    de: float          #: max |e_float − e_double|, m
    du_in: float       #: the same with only the inputs rounded to float, N
    de_in: float       #: m
    tol_u: float       #: N
    tol_e: float       #: m
    u_max: float       #: max |u| of the double loop, N
    e_max: float       #: max |e| of the double loop, m

    @property
    def ok(self) -> bool:
        return bool(self.du <= self.tol_u and self.de <= self.tol_e)

    def line(self) -> str:
        """One line: the departure, the tolerance, the verdict."""
        return (f"{self.scenario}: float32 loop vs double: max |du| = {self.du:.3g} N (tolerance {self.tol_u:.3g}), "
                f"max |de| = {self.de:.3g} m (tolerance {self.tol_e:.3g}): "
                + ("within" if self.ok else "BEYOND the tolerance"))


def _departure(a: LoopRun, b: LoopRun) -> tuple:
    n = min(a.u.size, b.u.size)
    if a.status != 0 or b.status != 0 or a.u.size != b.u.size:
        return math.inf, math.inf
    du = float(np.max(np.abs(a.u[:n] - b.u[:n])))
    de = float(np.max(np.abs(a.e[:n] - b.e[:n])))
    return du, de


def float_check(setup, t_end: float | None = None, cc: str | None = None, work=None) -> FloatCheck:
    """Run ``setup``'s controller as double and as float C (``input`` reference) in the sampled
    loop and compare (:class:`FloatCheck`); ``work``: a directory for the builds (default a
    temporary one)."""
    sysm = setup_system(setup)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(work or tmp)
        runs = {}
        for real in ("double", "float"):
            d = root / real
            generate_c(setup, sysm, reference="input", real=real).write(d)
            lib = build_library(d, "input", cc)
            runs[real] = run_c_loop(setup, lib, "input", False, t_end, sysm)
            if real == "double":
                runs["rounded"] = run_c_loop(setup, lib, "input", True, t_end, sysm)
    dbl = runs["double"]
    if dbl.status != 0:
        raise ExportError(f"{setup.name}: the double C loop failed (status {dbl.status}): nothing to compare against")
    du, de = _departure(runs["float"], dbl)
    du_in, de_in = _departure(runs["rounded"], dbl)
    u_max = float(np.max(np.abs(dbl.u)))
    x_max = float(np.max(np.abs(dbl.x)))
    tol_u = ARITH_FACTOR * max(du_in, U32 * u_max)
    tol_e = ARITH_FACTOR * max(de_in, U32 * x_max)
    return FloatCheck(setup.name, du, de, du_in, de_in, tol_u, tol_e, u_max, float(np.max(np.abs(dbl.e))))
