"""C99 export of a scenario's digital controller: ``fl_controller.h``, ``fl_controller.c``,
``fl_replay.c``.

What the drive runs once per sample period T_s is what the sampled loop
(:func:`frictionlab.sim.sampled.run_sampled`) runs for the controller, in the same order::

    u_cmd,k = law(t_k, x_m,k, v̂_k, c_k)                 the generated law (or its set-valued form)
    u_lim,k = clip(clip(u_cmd,k, u_lim,k−1 ± rate_max T_s), ±u_max)      the drive's limiter
    c_k+1   = c_k + update(ċ(t_k, x_m,k, v̂_k, c_k, u_lim,k))            by the discretization

Two forms of the step (``reference``): ``fl_step(s, x_meas, v_est, x_d, v_d, a_d)`` (``input``,
for a drive: the reference of the sample comes from the caller's motion planner; the kernels'
t_k is k T_s) and ``fl_step(s, t, x_meas, v_est)`` (``compiled``, for replay: the scenario's
trajectory is compiled in and evaluated at t).  Both do one sample and return u_lim,k, the
command actually applied; the law's u_cmd,k (the run's ``u_cmd`` channel) is kept in
``s->u_cmd``.  ``real = "float"`` prints the same C in single precision (:func:`_single`).
The updates are those of
:mod:`frictionlab.sim.sampled`: ``implicit`` (linearly-implicit Euler on the declared stiff
states, the Jacobian by forward differences with increments 1.4901161193847656e-08 ·
max(|c_b|, scale_b) — 2**-12 · … in float — and LU with partial pivoting as
:func:`frictionlab.sim.steppers.linalg.lu_factor`),
``euler``, ``exact`` (c_i += T_s φ1(a_i T_s) ċ_i, φ1(z) = (e^z − 1)/z) and ``set-valued``
(the law of :func:`frictionlab.system.expressions.set_valued_law`, its memory G ζ, r in the state).

Nothing here is a second copy of a law: the kernels' C is printed from the System's
:class:`~frictionlab.symbolic.codegen.Function` objects — the very sympy assignments the
simulation's numba kernels are printed from (``ctrl_law``, ``ctrl_deriv``, ``ctrl_diag``,
``ctrl_law_sv``) — and the desired trajectory from the source of
:func:`frictionlab.trajectories.desired` (:mod:`frictionlab.export.pyc`).  Only the parameter
loads are renamed: ``p[j]`` becomes the field of ``fl_params`` named after the definition's
parameter (with its unit from the :class:`~frictionlab.symbolic.builder.ParamSpec`), ``y[i]``
the controller state ``c[FL_S_<name>]``, and the loop's held inputs ``w[…]`` the step's
arguments.  No dynamic allocation; libm only.
"""
from __future__ import annotations

import math
import re
import unicodedata
from dataclasses import dataclass
from pathlib import Path

import sympy as sp

from ..errors import ConfigError
from ..symbolic.codegen import Function
from .pyc import c_double, translate
from ..sim.sampled import DISCRETIZATION
from ..system.assemble import get_system, kernel_functions
from ..system.slots import NW
from ..system.slots import W_MNOM
from ..system.slots import W_SV_GZ
from ..system.slots import W_SV_R
from ..system.slots import W_TS
from ..system.slots import W_U
from ..system.slots import W_VM
from ..system.slots import W_XM
from ..symbolic import runtime
from ..trajectories import KINDS
from ..scenarios.loader import Scenario
from ..scenarios.loader import compile_scenario
from ..scenarios.loader import scenario as load
from .. import __version__

FILES = ("fl_controller.h", "fl_controller.c", "fl_replay.c")
#: the compiler line the tests (and the README) use
CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-O2")
#: forward-difference increment factor of the implicit update (√eps, as sim/sampled.py)
FD_REL = 1.4901161193847656e-08
#: the same for single precision: √eps of float, 2**-12 (√(2**-52) would vanish in c + ε)
FD_REL_FLOAT = 0.000244140625
#: where fl_step's reference comes from, and the C floating type
REFERENCES = ("input", "compiled")
REALS = ("double", "float")


class ExportError(ConfigError):
    """The scenario's controller cannot be exported as C (one line: why, and the remedy)."""


def _ascii(text: str) -> str:
    """Comment text in plain ASCII (units like N·s/m, µm, ẋ)."""
    table = {"·": "*", "µ": "u", "²": "^2", "³": "^3", "⁻": "^-", "¹": "1", "−": "-", "–": "-", "—": "-",
             "≤": "<=", "≥": ">=", "ẋ": "x'", "ẍ": "x''", "ż": "z'", "α": "alpha", "σ": "sigma", "λ": "lambda",
             "γ": "gamma", "θ": "theta", "δ": "delta", "ζ": "zeta", "φ": "phi", "ω": "omega", "Γ": "Gamma",
             "√": "sqrt", "×": "x", "±": "+/-", "→": "->", "∞": "inf", "ṡ": "s'"}
    out = []
    for ch in str(text):
        if ord(ch) < 128:
            out.append(ch)
        elif ch in table:
            out.append(table[ch])
        elif unicodedata.combining(ch):
            continue
        else:
            base = unicodedata.normalize("NFKD", ch).encode("ascii", "ignore").decode()
            out.append(base or "?")
    return "".join(out).replace("*/", "* /")


def _ident(name: str) -> str:
    s = re.sub(r"\W", "_", name)
    return s if s and not s[0].isdigit() else "_" + s


@dataclass(frozen=True)
class CExport:
    """The three generated files (text) of one scenario's controller.

    Attributes
    ----------
    scenario : str
    header, source, replay : str
        ``fl_controller.h``, ``fl_controller.c``, ``fl_replay.c``.
    discretization : str
    Ts : float
        Sample period, s.
    state_names : tuple of str
        The controller states (``fl_state.c`` order).
    reference : str
        ``"input"`` (fl_step takes x_d, v_d, a_d) or ``"compiled"`` (fl_step takes t).
    real : str
        ``"double"`` or ``"float"``.
    """

    scenario: str
    header: str
    source: str
    replay: str
    discretization: str
    Ts: float
    state_names: tuple
    reference: str = "compiled"
    real: str = "double"

    def write(self, out) -> list:
        """Write the three files into directory ``out`` (created); returns their paths."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        for name, text in zip(FILES, (self.header, self.source, self.replay)):
            p = out / name
            p.write_text(text)
            paths.append(p)
        return paths


# ------------------------------------------------------------------------------ parameters
@dataclass(frozen=True)
class _Field:
    name: str          # C field name in fl_params
    values: tuple      # one (scalar) or more (array) doubles
    unit: str
    doc: str
    vector: bool
    owner: str = "controller"     # or "plant", "friction", "drive"


def _param_fields(setup, sysm):
    """fl_params fields and the map p-index → C expression, by name from the definitions."""
    lay = sysm.layout
    fields, where = [], {}
    # the plant's mass p[0] (a law reads it only as the oracle m_true: the design's known mass)
    fields.append(_Field("m_true", (float(setup.m),), "kg", "the plant's mass (the law reads the input m_true)", False, "plant"))
    where[0] = "s->p.m_true"

    def add(defn, start, prefix, owner, role):
        j = start
        for ps in defn.params:
            name = prefix + _ident(ps.name)
            vec = ps.is_vector
            fields.append(_Field(name, tuple(float(v) for v in ps.value), ps.unit, ps.doc or owner, vec, role))
            for i in range(ps.size):
                where[j + i] = f"s->p.{name}[{i}]" if vec else f"s->p.{name}"
            j += ps.size

    add(setup.friction, lay.p_friction.start, "friction_", f"friction model {setup.friction.type!r}", "friction")
    add(setup.controller, lay.p_controller.start, "", f"controller {setup.controller.type!r}", "controller")
    return fields, where


# ------------------------------------------------------------------------------ kernels
_KERNEL_ARGS = ("s", "c", "t", "x_meas", "v_est", "u_lim", "dy", "out")


def _kernel_c(f: Function, cname: str, p_where: dict, w_where: dict, state_names, traj_syms, oracle_msg: str,
              writes_state: bool = False, reference: str = "compiled"):
    """A System kernel as a C function over fl_state: its loads renamed by name, its body as printed
    (``writes_state``: the kernel assigns fields of ``s``, as fl_pre does; ``reference``: the desired
    trajectory from fl_desired(t) compiled in, or ``"input"``, the caller's x_d, v_d, a_d of this
    sample, kept in the state by fl_step)."""
    used = f._used_symbols()
    loads, p_used = _kernel_loads(f, used, p_where, w_where, state_names, oracle_msg)
    load_syms = {s for s, _ in f.loads}
    locals_ = {sp.Symbol(it[0], real=True) for it in f.body if it[0] not in ("if", "else", "end") and "[" not in it[0]}
    t = sp.Symbol("t", real=True)
    free = {s for s in used if s not in load_syms and s not in locals_ and s != t and s not in traj_syms}
    if free:
        raise ExportError(f"internal: kernel {f.name} uses {sorted(map(str, free))} that the C step does not define")
    clash = {str(s) for s in used} & set(_KERNEL_ARGS)
    if clash:
        raise ExportError(f"internal: kernel {f.name} has symbols named like the C arguments: {sorted(clash)}")
    body = Function(f.name, loads, f.body).c_body()
    doc = f.doc
    for slot, name in (("w[W_XM]", "x_meas"), ("w[W_VM]", "v_est"), ("w[W_U]", "u_lim"), ("w[W_SV_GZ]", "s->sv_gz"),
                       ("w[W_SV_R]", "s->sv_r")):
        doc = doc.replace(slot, name)
    lines = [f"/* {_ascii(doc)} */",
             f"static void {cname}({'' if writes_state else 'const '}fl_state *s, const double *c, double t, "
             "double x_meas, double v_est,",
             f"{' ' * (13 + len(cname))}double u_lim, double *dy, double *out)", "{"]
    lines += ["    " + "; ".join(f"(void){a}" for a in _KERNEL_ARGS) + ";"]
    for loc in sorted(locals_, key=str):
        lines.append(f"    double {loc};")
    if (used & set(traj_syms)) - load_syms:    # else read from s->pre (fl_pre evaluates it)
        lines += ["    double tr_xd, tr_vd, tr_ad;"]
        lines += (["    fl_desired(t, &tr_xd, &tr_vd, &tr_ad);"] if reference == "compiled" else
                  ["    tr_xd = s->x_d;", "    tr_vd = s->v_d;", "    tr_ad = s->a_d;"])
    lines += ["    " + ln for ln in body]
    lines.append("}")
    return "\n".join(lines), used, p_used


def _kernel_loads(f: Function, used: set, p_where: dict, w_where: dict, state_names, oracle_msg: str):
    """(loads, parameter indices read): each load of ``f`` that its body uses, renamed by name —
    y[i] the state c[FL_S_<name>], p[j] its fl_params field, w[k] the step's argument."""
    loads, p_used = [], set()
    for sym, src in f.loads:
        if sym not in used:
            continue
        m = re.fullmatch(r"(\w)\[(\d+)\]", src)
        if m is None:
            raise ExportError(f"internal: kernel {f.name} loads {sym} from {src!r}")
        arr, k = m.group(1), int(m.group(2))
        if arr == "y":
            loads.append((sym, f"c[FL_S_{_ident(state_names[k])}]"))
        elif arr == "p":
            if k not in p_where:
                raise ExportError(f"internal: kernel {f.name} reads p[{k}] outside the parameters")
            loads.append((sym, p_where[k]))
            p_used.add(k)
        elif arr == "w":
            if k not in w_where:
                raise ExportError(oracle_msg if sym.name == "w_F" else
                                  f"kernel {f.name} reads the loop's slot {sym.name}, which the C step has no value for")
            loads.append((sym, w_where[k]))
        else:
            raise ExportError(f"internal: kernel {f.name} loads {sym} from {src!r}")
    return loads, p_used


# ------------------------------------------------------------------------------ the generator
def generate_c(setup, system=None, reference: str = "input", real: str = "double") -> CExport:
    """Generate the C of ``setup``'s controller (a compiled scenario, sampled loop).

    Parameters
    ----------
    setup : frictionlab.scenarios.loader.Setup
        From :func:`~frictionlab.scenarios.loader.compile_scenario`; ``simulation.loop`` must
        be ``"sampled"``.
    system : frictionlab.system.assemble.System, optional
        Its generated closed loop (default: :func:`frictionlab.system.assemble.get_system`).
    reference : {"input", "compiled"}
        ``"input"`` (a drive): ``fl_step(s, x_meas, v_est, x_d, v_d, a_d)`` takes this sample's
        reference (m, m/s, m/s²) from the caller's motion planner; ``"compiled"`` (replay):
        ``fl_step(s, t, x_meas, v_est)`` evaluates the scenario's trajectory at t (s) itself.
    real : {"double", "float"}
        The C type of every quantity: ``"float"`` generates single precision (``f`` literals,
        ``sinf``, ``expf`` …; the implicit update's difference increment √eps of float).

    Returns
    -------
    CExport

    Raises
    ------
    ExportError
        A continuous-loop scenario, a design that reads the plant's true friction force
        (the printed case-1 law: an oracle no drive measures), or a trajectory the C cannot
        evaluate.
    """

    _check_form(reference, real)
    if setup.sim["loop"] != "sampled":
        raise ExportError(f"scenario {setup.name!r} runs the continuous loop (simulation.loop = "
                          f"{setup.sim['loop']!r}); the C export is the digital controller: "
                          f"--set simulation.loop=sampled (and simulation.Ts)")
    if system is None:
        system = get_system(setup.friction, setup.controller)
    ct = setup.controller
    disc = setup.chain["discretization"]
    if disc not in DISCRETIZATION:
        raise ExportError(f"controller.discretization = {disc!r} has no C export")
    Ts = float(setup.sim["Ts"])
    nc = len(ct.states)
    names = ct.state_names
    fields, p_where = _param_fields(setup, system)
    sv = disc == "set-valued"
    drive = _drive_fields(setup.chain, sv)
    w_where = {W_XM: "x_meas", W_VM: "v_est", W_U: "u_lim", W_TS: "FL_TS", W_MNOM: "s->p.sv_m_nominal",
               W_SV_GZ: "s->sv_gz", W_SV_R: "s->sv_r"}
    if not sv:
        for k in (W_MNOM, W_SV_GZ, W_SV_R):
            w_where.pop(k)
    # the per-sample values of the kernels (an RBF basis …) live in s->pre, filled by fl_pre at the
    # start of each fl_step
    n_pre = system.n_pre
    w_where.update({NW + k: f"s->pre[{k}]" for k in range(n_pre)})
    code, used_all, p_used = _kernels(setup, system, p_where, w_where, NW, sv, reference)
    fields, unread = _read_fields(fields, p_where, p_used, drive)
    traj_c = _trajectory_c(setup, used_all) if reference == "compiled" else ""
    stiff = list(ct.stiff) if disc in ("implicit", "set-valued") else []
    helpers = _helpers(code, len(stiff), disc == "exact" and nc > 0)
    header = _header(setup, fields, names, ct, disc, Ts, sv, unread, n_pre, reference, real)
    step = _step(nc, len(stiff), stiff, ct, disc, sv, n_pre, reference, FD_REL if real == "double" else FD_REL_FLOAT)
    source = _source(setup, fields, helpers, traj_c, code, step, ct, disc, n_pre, reference)
    replay_c = _REPLAY_C if reference == "compiled" else _REPLAY_INPUT_C
    if real == "float":
        header, source, replay_c = _single(header), _single(source), _single(replay_c)
    return CExport(setup.name, header, source, replay_c, disc, Ts, tuple(names), reference, real)


def _check_form(reference: str, real: str) -> None:
    if reference not in REFERENCES:
        raise ExportError(f"reference = {reference!r}: one of {', '.join(REFERENCES)}")
    if real not in REALS:
        raise ExportError(f"real = {real!r}: one of {', '.join(REALS)}")


#: the desired trajectory's symbols in a kernel (x_d m, ẋ_d m/s, ẍ_d m/s²)
_TRAJ_SYMS = tuple(sp.Symbol(n, real=True) for n in ("tr_xd", "tr_vd", "tr_ad"))


def _drive_fields(chain, sv: bool) -> list:
    """The drive's settings in fl_params: its force and slew-rate limits, and the set-valued law's
    nominal mass."""
    drive = [_Field("drive_u_max", (float(chain["u_max"]),), "N", "the drive's force limit |u_lim| <= drive_u_max", False, "drive"),
             _Field("drive_rate_max", (float(chain["rate_max"]),), "N/s",
                    "the drive's slew-rate limit |u_lim,k - u_lim,k-1| <= drive_rate_max Ts", False, "drive")]
    if sv:
        drive.append(_Field("sv_m_nominal", (float(chain["m_nominal"]),), "kg",
                            "nominal mass m_n of the set-valued sgn term (controller.m_nominal)", False, "drive"))
    return drive


def _kernels(setup, system, p_where: dict, w_where: dict, nw: int, sv: bool, reference: str = "compiled"):
    """(C text, symbols used, parameter indices read) of the System's kernels the step calls:
    fl_pre (when there are per-sample values), fl_law, fl_deriv and, for ``exact``, fl_diag."""
    ct = setup.controller
    disc = setup.chain["discretization"]
    variant = ct.option("variant")
    oracle_msg = (f"controller {ct.type!r}" + (f" (variant {variant!r})" if variant else "")
                  + f" of scenario {setup.name!r} reads the plant's true friction force F_true, an oracle no "
                  "drive measures: it cannot be exported to C (use the derived variant)")
    law_name = "ctrl_law_sv" if sv else "ctrl_law"
    want = [("ctrl_pre", "fl_pre")] if system.n_pre else []
    want.append((law_name, "fl_law"))
    if len(ct.states) > 0:
        want.append(("ctrl_deriv", "fl_deriv"))
        if disc == "exact":
            want.append(("ctrl_diag", "fl_diag"))
    kernels, used_all, p_used = [], set(), set()
    for kname, cname in want:
        f = kernel_functions(system).get(kname)
        if f is None:
            raise ExportError(f"internal: the system of {setup.name!r} has no kernel {kname!r}")
        if kname == "ctrl_pre":   # its targets w[NW + k] are the state's s->pre[k]
            f = Function(f.name, f.loads, [(f"s->pre[{int(t_[2:-1]) - nw}]", e) for t_, e in f.body], f.doc)
        text, used, pu = _kernel_c(f, cname, p_where, w_where, ct.state_names, _TRAJ_SYMS, oracle_msg,
                                   kname == "ctrl_pre", reference)
        p_used |= pu
        if kname == law_name and sp.Symbol("w_u", real=True) in used:
            raise ExportError(f"internal: the law of {ct.type!r} reads the held command w_u")
        kernels.append(text)
        used_all |= used
    return "\n\n".join(kernels), used_all, p_used


def _read_fields(fields, p_where: dict, p_used: set, drive: list):
    """(fl_params fields, unread controller parameters): the parameters this build reads (a
    parameter of another option, e.g. eps_r with robust = "sgn", would do nothing here) and the
    drive's settings; ExportError for a name that occurs twice."""
    read = {p_where[k].split(".")[1].split("[")[0] for k in p_used}
    unread = [f.name for f in fields if f.name not in read and f.owner == "controller"]
    fields = [f for f in fields if f.name in read] + drive
    dup = sorted({f.name for f in fields if [g.name for g in fields].count(f.name) > 1})
    if dup:
        raise ExportError(f"parameter name {dup[0]!r} occurs twice in fl_params (controller and plant/drive)")
    return fields, unread


def _trajectory_c(setup, used: set) -> str:
    """fl_desired and its parameter block, translated from frictionlab.trajectories.desired — only
    if a kernel reads x_d, ẋ_d or ẍ_d (else "")."""

    if not used & set(_TRAJ_SYMS):
        return ""
    kind_name = {v: k for k, v in KINDS.items()}.get(setup.traj_kind, str(setup.traj_kind))
    tp = [float(x) for x in setup.traj_params]
    fn = translate(runtime.desired, "fl_desired", fixed={"kind": int(setup.traj_kind)},
                   arrays={"tp": ("fl_traj", len(tp))}, scalars={"t": "double"}, n_out=3,
                   where=f"trajectory.kind = {kind_name!r}")
    return (f"/* desired trajectory '{kind_name}' (x_d m, x_d' m/s, x_d'' m/s^2 at t s), translated from\n"
            f"   frictionlab.trajectories.desired; its parameter block: */\n"
            f"static const double fl_traj[{len(tp)}] = {{{', '.join(c_double(x) for x in tp)}}};\n\n{fn}")


def _helpers(code: str, ns: int, phi1: bool) -> list:
    """The C helpers the kernels and the step call: fl_sgn, the LU of the ``ns`` stiff states, fl_phi1."""
    helpers = []
    if "fl_sgn(" in code:
        helpers.append("/* sgn(a) with sgn(0) = 0 (sympy's sign) */\n"
                       "static double fl_sgn(double a)\n{\n    return a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : 0.0);\n}")
    if ns > 0:
        helpers.append(_LU_C.replace("FL_NS_", str(ns)) if ns > 1 else _LU1_C)
    if phi1:
        helpers.append(_PHI1_C)
    return helpers


def export_c(sc, out, reference: str = "input", real: str = "double", **overrides) -> list:
    """Write ``fl_controller.h``, ``fl_controller.c`` and ``fl_replay.c`` for scenario ``sc``.

    Parameters
    ----------
    sc : str or Scenario
        Built-in name (``"paper/lip-3"``) or TOML path, or a scenario object.
    out : path
        Directory to write into (created).
    reference, real : str
        As :func:`generate_c`.
    **overrides
        Dotted-key overrides (``**{"simulation.loop": "sampled"}``).

    Returns
    -------
    list of Path
    """

    sc = sc if isinstance(sc, Scenario) else load(sc)
    if overrides:
        sc = sc.with_overrides(overrides)
    return generate_c(compile_scenario(sc), reference=reference, real=real).write(out)


# ------------------------------------------------------------------------------ text pieces
def _field_decl(f: _Field) -> str:
    decl = f"double {f.name}[{len(f.values)}];" if f.vector else f"double {f.name};"
    unit = f.unit or "1"
    return f"    {decl:<34s} /* {_ascii(unit)}: {_ascii(f.doc)} */"


def _field_init(f: _Field) -> str:
    if f.vector:
        return f"    .{f.name} = {{{', '.join(c_double(v) for v in f.values)}}},"
    return f"    .{f.name} = {c_double(f.values[0])},"


def _describe(setup, ct, disc, Ts) -> list:
    opts = ", ".join(f"{k} = {o.value!r}" for k, o in ct.options.items() if o.value is not None)
    return [f"Scenario {setup.name!r}: controller {ct.type!r}" + (f" ({opts})" if opts else ""),
            f"discretization {disc!r}, sample period Ts = {Ts!r} s."]


def _header(setup, fields, names, ct, disc, Ts, sv, unread=(), n_pre=0, reference="compiled", real="double") -> str:

    nc = len(names)
    pre_decl = (f"    double pre[{n_pre}];{' ' * max(1, 26 - len(str(n_pre)))}/* per-sample values of the kernels "
                f"(fl_pre: exp, tanh ... of the sample's inputs) */\n" if n_pre else "")
    ref_decl = ("    double x_d, v_d, a_d;                /* m, m/s, m/s^2: this sample's reference (fl_step's "
                "arguments) */\n" if reference == "input" else "")
    unread_note = ("\n   (not read by this build, so not here: " + ", ".join(unread) + ")") if unread else ""
    enum = "\n".join(f"    FL_S_{_ident(n)} = {i},{' ' * max(1, 24 - len(n))}/* {_ascii(s.unit or '1')}: "
                     f"{_ascii(s.doc or s.name)} */" for i, (n, s) in enumerate(zip(names, ct.states)))
    proto = _STEP_DOC[reference][2]
    return f"""{_header_doc(setup, ct, disc, Ts, reference, real)}
#ifndef FL_CONTROLLER_H
#define FL_CONTROLLER_H

typedef double fl_real;   /* the floating type of every argument, parameter and state */

#define FL_TS ({c_double(Ts)})   /* sample period, s */
#define FL_NC {nc}   /* number of controller states */

/* positions of the controller states in fl_state.c */
enum {{
{enum + chr(10) if nc else ""}    FL_S_COUNT_ = {nc}
}};

/* parameters (SI units); fl_init sets them to fl_params_default, the scenario's values{unread_note} */
typedef struct {{
{chr(10).join(_field_decl(f) for f in fields)}
}} fl_params;

typedef struct {{
    fl_params p;                         /* parameters */
    double c[{max(1, nc)}];                        /* controller states, FL_S_* order (units above) */
    double u_cmd;                        /* N: the law's last output, before the drive's limiter */
    double u_lim;                        /* N: the last command applied (fl_step's result) */
    double sv_gz, sv_r;                  /* set-valued memory: G zeta (N), r (m/s) */
{ref_decl}{pre_decl}    long k;                              /* samples stepped since fl_init */
}} fl_state;

extern const fl_params fl_params_default;

/* reset: parameters to fl_params_default, states to their initial values */
void fl_init(fl_state *s);
/* one sample (arguments above): returns the applied command u_lim (N) and advances the states by Ts */
{proto}

#endif
"""


def _header_doc(setup, ct, disc, Ts, reference, real) -> str:
    """The header's opening comment: the design, the sample period, fl_step's arguments and result
    with their units."""
    desc = "\n".join("   " + _ascii(s) for s in _describe(setup, ct, disc, Ts))
    prec = ("single precision (float: f literals, sinf, expf ...)" if real == "float" else "double precision")
    call, args, _, tnote = _STEP_DOC[reference]
    return f"""/* fl_controller.h - generated by frictionlab {__version__} (frictionlab export c) - do not edit.
{desc}
   Generated for the sample period Ts = {Ts!r} s ({1.0 / Ts:g} Hz): call fl_step exactly once every Ts.
   Per sample: {call}
{args}   returns u    N      the command actually applied, u_lim,k: the law's u_cmd,k (kept in s->u_cmd)
                          after the drive's slew-rate and force limits (drive_rate_max, drive_u_max);
                          the states are updated with it, as in frictionlab.sim.sampled.
{tnote}   Reference: {reference}; {prec}.  C99, no dynamic allocation, only <math.h> (libm):
       cc -std=c99 -Wall -Wextra -Werror -O2 -c fl_controller.c      (link with -lm)
   (bit-for-bit agreement with the simulation needs no -ffast-math and no FMA contraction) */"""


#: fl_step's documentation in the header, per reference form: (call, arguments, prototype, note)
_STEP_DOC = {
    "input": ("u = fl_step(&s, x_meas, v_est, x_d, v_d, a_d)",
              "   x_meas  m      the measured position x_m,k (encoder)\n"
              "   v_est   m/s    the velocity estimate v_k (the drive's own: difference, filter, observer)\n"
              "   x_d     m      the desired position x_d(t_k) of this sample (the motion planner's)\n"
              "   v_d     m/s    the desired velocity x_d'(t_k)\n"
              "   a_d     m/s^2  the desired acceleration x_d''(t_k)\n",
              "double fl_step(fl_state *s, double x_meas, double v_est, double x_d, double v_d, double a_d);",
              "   (the kernels' time is t_k = k Ts, s->k samples since fl_init; the reference is the caller's)\n"),
    "compiled": ("u = fl_step(&s, t, x_meas, v_est)",
                 "   t       s      the sample's time t_k = k Ts (the trajectory compiled in is evaluated at t)\n"
                 "   x_meas  m      the measured position x_m,k (encoder)\n"
                 "   v_est   m/s    the velocity estimate v_k\n",
                 "double fl_step(fl_state *s, double t, double x_meas, double v_est);", ""),
}


def _source(setup, fields, helpers, traj_c, kernels, step, ct, disc, n_pre=0, reference="compiled") -> str:

    init_c = "\n".join(f"    s->c[FL_S_{_ident(st.name)}] = {c_double(st.init)};" for st in ct.states)
    parts = [f"/* fl_controller.c - generated by frictionlab {__version__} from scenario {_ascii(setup.name)!r} - do not edit.\n"
             f"   Kernels printed from the same sympy definition as the simulation's (frictionlab.system). */",
             "#include <math.h>\n#include \"fl_controller.h\"",
             "const fl_params fl_params_default = {\n" + "\n".join(_field_init(f) for f in fields) + "\n};",
             *helpers]
    if traj_c:
        parts.append(traj_c)
    parts.append(kernels)
    parts.append("void fl_init(fl_state *s)\n{\n    int i;\n    s->p = fl_params_default;\n"
                 "    for (i = 0; i < " + str(max(1, len(ct.states))) + "; i++)\n        s->c[i] = 0.0;\n"
                 + (init_c + "\n" if init_c else "")
                 + (f"    for (i = 0; i < {n_pre}; i++)\n        s->pre[i] = 0.0;\n" if n_pre else "")
                 + "    s->u_cmd = 0.0;\n    s->u_lim = 0.0;\n    s->sv_gz = 0.0;\n    s->sv_r = 0.0;\n"
                 + ("    s->x_d = 0.0;\n    s->v_d = 0.0;\n    s->a_d = 0.0;\n" if reference == "input" else "")
                 + "    s->k = 0;\n}")
    parts.append(step)
    return "\n\n".join(parts) + "\n"


def _step(nc, ns, stiff, ct, disc, sv, n_pre=0, reference="compiled", fd_rel=FD_REL) -> str:
    """fl_step: the per-sample order of frictionlab.sim.sampled.run_sampled."""
    head = ("double fl_step(fl_state *s, double t, double x_meas, double v_est)" if reference == "compiled" else
            "double fl_step(fl_state *s, double x_meas, double v_est, double x_d, double v_d, double a_d)")
    L = [head, "{"]
    if reference == "input":
        L.append("    const double t = (double)s->k * FL_TS;   /* t_k, s: the kernels' time */")
    L += ["    double out[4] = {0.0, 0.0, 0.0, 0.0};",
          f"    double dc[{max(1, nc)}];",
          "    double u_cmd, u_lim;",
          "    const double rmax = s->p.drive_rate_max * FL_TS;"]
    if nc:
        L.append("    int i;")
    if disc == "exact" and nc:
        L.append(f"    double a[{nc}];")
    if reference == "input":
        L += ["    s->x_d = x_d;", "    s->v_d = v_d;", "    s->a_d = a_d;"]
    if n_pre:
        L.append("    fl_pre(s, s->c, t, x_meas, v_est, 0.0, dc, out);   /* this sample's values of the kernels */")
    if sv:
        L += ["    if (s->k == 0) {      /* set-valued memory: no drift estimate at the first sample */",
              "        fl_law(s, s->c, t, x_meas, v_est, 0.0, dc, out);",
              "        s->sv_r = out[2];",
              "        s->sv_gz = 0.0;",
              "    }"]
    L += ["    fl_law(s, s->c, t, x_meas, v_est, 0.0, dc, out);", "    u_cmd = out[0];", "    s->u_cmd = u_cmd;"]
    if sv:
        L += ["    s->sv_gz = out[1];", "    s->sv_r = out[2];"]
    L += _LIMITER_LINES
    if nc:
        L += [f"    /* state update over [t, t + Ts]: {disc} */",
              "    fl_deriv(s, s->c, t, x_meas, v_est, u_lim, dc, out);"]
        if disc == "euler" or (ns == 0 and disc != "exact"):
            L += ["    for (i = 0; i < FL_NC; i++)", "        s->c[i] += FL_TS * dc[i];"]
        elif disc == "exact":
            L += _EXACT_UPDATE_LINES
        else:
            L += _implicit_update(nc, ns, stiff, ct, fd_rel)
    else:
        L.append("    (void)dc;")
    L += ["    s->k += 1;", "    return u_lim;", "}"]
    return "\n".join(L)


#: fl_step's drive limiter: slew rate, then force limit (frictionlab.sim.sampled)
_LIMITER_LINES = [
    "    /* the drive's limiter: slew rate, then force limit; the states see u_lim */",
    "    u_lim = u_cmd;",
    "    if (s->k > 0 && rmax < INFINITY) {",
    "        if (u_lim > s->u_lim + rmax)",
    "            u_lim = s->u_lim + rmax;",
    "        else if (u_lim < s->u_lim - rmax)",
    "            u_lim = s->u_lim - rmax;",
    "    }",
    "    if (u_lim > s->p.drive_u_max)",
    "        u_lim = s->p.drive_u_max;",
    "    else if (u_lim < -s->p.drive_u_max)",
    "        u_lim = -s->p.drive_u_max;",
    "    s->u_lim = u_lim;"]

#: fl_step's ``exact`` update c_i += Ts φ1(a_i Ts) ċ_i, one φ1 per run of equal rates
_EXACT_UPDATE_LINES = [
    "    fl_diag(s, s->c, t, x_meas, v_est, u_lim, a, out);",
    "    {   /* states sharing a rate (sigma-modified weights) share phi1 */",
    "        double a_prev = NAN, ph = 0.0;",
    "        for (i = 0; i < FL_NC; i++) {",
    "            if (a[i] != a_prev) {",
    "                a_prev = a[i];",
    "                ph = fl_phi1(a_prev * FL_TS);",
    "            }",
    "            s->c[i] += FL_TS * ph * dc[i];",
    "        }",
    "    }"]


def _replay_input_c() -> str:
    """fl_replay.c of the ``input`` form: lines "x_meas v_est x_d v_d a_d"."""
    return (_REPLAY_C.replace('lines "t x_meas v_est" (s, m, m/s;', 'lines "x_meas v_est x_d v_d a_d" (m, m/s, m, m/s, m/s^2;')
            .replace("double v[3], u;", "double v[5], u;").replace("k < 3;", "k < 5;")
            .replace("expected three numbers 't x_meas v_est'", "expected five numbers 'x_meas v_est x_d v_d a_d'")
            .replace("fl_step(&s, (fl_real)v[0], (fl_real)v[1], (fl_real)v[2])",
                     "fl_step(&s, (fl_real)v[0], (fl_real)v[1], (fl_real)v[2], (fl_real)v[3], (fl_real)v[4])"))


def _implicit_update(nc, ns, stiff, ct, fd_rel=FD_REL) -> list:
    """fl_step's linearly-implicit Euler on the ``ns`` stiff states: the Jacobian by forward
    differences (increment FD_REL · max(|c_b|, scale_b)), LU with partial pivoting."""
    sidx = ", ".join(str(b) for b in stiff)
    scl = ", ".join(c_double(ct.states[b].scale) for b in stiff)
    return ["    {   /* linearly-implicit Euler on the stiff states: (I - Ts J) d = Ts c' */",
            f"        static const int S[{ns}] = {{{sidx}}};",
            f"        static const double SCALE[{ns}] = {{{scl}}};   /* their typical magnitudes */",
            f"        double J[{ns}][{ns}], rs[{ns}], cp[{nc}], dcp[{nc}];",
            f"        int piv[{ns}], ii, jj;",
            f"        for (jj = 0; jj < {ns}; jj++) {{",
            "            const int b = S[jj];",
            "            double eps;",
            "            for (i = 0; i < FL_NC; i++)",
            "                cp[i] = s->c[i];",
            f"            eps = {c_double(fd_rel)} * fmax(fabs(s->c[b]), SCALE[jj]);",
            "            cp[b] += eps;",
            "            fl_deriv(s, cp, t, x_meas, v_est, u_lim, dcp, out);",
            f"            for (ii = 0; ii < {ns}; ii++)",
            "                J[ii][jj] = -FL_TS * (dcp[S[ii]] - dc[S[ii]]) / eps;",
            "        }",
            f"        for (ii = 0; ii < {ns}; ii++)",
            "            J[ii][ii] += 1.0;",
            "        fl_lu(J, piv);",
            f"        for (ii = 0; ii < {ns}; ii++)",
            "            rs[ii] = FL_TS * dc[S[ii]];",
            "        fl_lu_solve(J, piv, rs);",
            "        for (i = 0; i < FL_NC; i++)",
            "            s->c[i] += FL_TS * dc[i];",
            f"        for (ii = 0; ii < {ns}; ii++)",
            "            s->c[S[ii]] += rs[ii] - FL_TS * dc[S[ii]];",
            "    }"]


_LU_C = """/* in-place LU with partial pivoting of the FL_NS_ x FL_NS_ matrix W (frictionlab.sim.engine._lu) */
static void fl_lu(double W[FL_NS_][FL_NS_], int piv[FL_NS_])
{
    int i, j, k;
    for (k = 0; k < FL_NS_; k++) {
        int p = k;
        double big = fabs(W[k][k]);
        for (i = k + 1; i < FL_NS_; i++) {
            if (fabs(W[i][k]) > big) {
                big = fabs(W[i][k]);
                p = i;
            }
        }
        piv[k] = p;
        if (p != k) {
            for (j = 0; j < FL_NS_; j++) {
                const double tmp = W[k][j];
                W[k][j] = W[p][j];
                W[p][j] = tmp;
            }
        }
        if (W[k][k] == 0.0)
            W[k][k] = 1e-300;
        for (i = k + 1; i < FL_NS_; i++) {
            W[i][k] /= W[k][k];
            for (j = k + 1; j < FL_NS_; j++)
                W[i][j] -= W[i][k] * W[k][j];
        }
    }
}

/* solve W x = b in b with the LU of fl_lu (frictionlab.sim.engine._lu_solve) */
static void fl_lu_solve(double W[FL_NS_][FL_NS_], const int piv[FL_NS_], double b[FL_NS_])
{
    int i, j;
    for (i = 0; i < FL_NS_; i++) {
        const int p = piv[i];
        if (p != i) {
            const double tmp = b[i];
            b[i] = b[p];
            b[p] = tmp;
        }
    }
    for (i = 0; i < FL_NS_; i++) {
        double acc = b[i];
        for (j = 0; j < i; j++)
            acc -= W[i][j] * b[j];
        b[i] = acc;
    }
    for (i = FL_NS_ - 1; i >= 0; i--) {
        double acc = b[i];
        for (j = i + 1; j < FL_NS_; j++)
            acc -= W[i][j] * b[j];
        b[i] = acc / W[i][i];
    }
}"""

_LU1_C = """/* the 1 x 1 case of fl_lu / fl_lu_solve (frictionlab.sim.engine._lu, _lu_solve): b = b / W */
static void fl_lu(double W[1][1], int piv[1])
{
    piv[0] = 0;
    if (W[0][0] == 0.0)
        W[0][0] = 1e-300;
}

static void fl_lu_solve(double W[1][1], const int piv[1], double b[1])
{
    (void)piv;
    b[0] = b[0] / W[0][0];
}"""

_PHI1_C = """/* phi1(z) = (e^z - 1)/z, accurate near 0 (frictionlab.sim.sampled._phi1) */
static double fl_phi1(double z)
{
    if (fabs(z) < 1e-5)
        return 1.0 + z * (0.5 + z / 6.0);
    return expm1(z) / z;
}"""

_REPLAY_C = r"""/* fl_replay.c - generated by frictionlab (frictionlab export c) - do not edit.
   Reads lines "t x_meas v_est" (s, m, m/s; separated by blanks or commas) on stdin, calls fl_step
   per line and prints the law's u_cmd (N, s.u_cmd: the run's u_cmd channel, before the drive's
   limiter) and the applied command fl_step returned (N), with 17 significant digits.  A first line that starts with
   a letter is a header and skipped; so are empty lines and lines starting with '#'.
       cc -std=c99 -Wall -Wextra -Werror -O2 -o fl_replay fl_replay.c fl_controller.c -lm */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ctype.h>
#include "fl_controller.h"

static const char *skip_sep(const char *p)
{
    while (*p == ' ' || *p == '\t')
        p++;
    if (*p == ',')
        p++;
    return p;
}

int main(void)
{
    static char line[4096];
    fl_state s;
    long lineno = 0, rows = 0;
    fl_init(&s);
    while (fgets(line, (int)sizeof line, stdin) != NULL) {
        const char *p = line;
        double v[3], u;
        int k;
        lineno++;
        if (strchr(line, '\n') == NULL && !feof(stdin)) {
            fprintf(stderr, "fl_replay: line %ld is longer than %d characters\n", lineno, (int)sizeof line - 2);
            return 2;
        }
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '\0' || *p == '\n' || *p == '\r' || *p == '#')
            continue;
        if (rows == 0 && isalpha((unsigned char)*p))
            continue;   /* header */
        for (k = 0; k < 3; k++) {
            char *end;
            v[k] = strtod(p, &end);
            if (end == p) {
                fprintf(stderr, "fl_replay: line %ld: expected three numbers 't x_meas v_est', got: %s", lineno, line);
                return 2;
            }
            p = skip_sep(end);
        }
        rows++;
        u = (double)fl_step(&s, (fl_real)v[0], (fl_real)v[1], (fl_real)v[2]);
        printf("%.17g %.17g\n", (double)s.u_cmd, u);
    }
    return 0;
}
"""

_REPLAY_INPUT_C = _replay_input_c()


#: libm functions of the generated C → their float forms (C99 7.12)
_FLOAT_FUNCS = ("sin", "cos", "tan", "exp", "log", "sqrt", "asin", "acos", "atan", "atan2", "tanh", "sinh", "cosh",
                "floor", "ceil", "fabs", "expm1", "log1p", "hypot", "log10", "fmod", "nearbyint", "pow", "fmax",
                "fmin", "erf", "cbrt")
_FLT_MAX = 3.4028234663852886e38
_FLT_TRUE_MIN = 1.401298464324817e-45
_NUMBER = re.compile(r"(?<![\w.])(\d+\.\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+)(?![\w.])")
_FUNC = re.compile(r"\b(" + "|".join(_FLOAT_FUNCS) + r")\(")


def _single(text: str) -> str:
    """The single-precision form of generated C: outside comments, ``double`` → ``float``, every
    floating literal with the ``f`` suffix, every libm call its float form (sinf, expf, fabsf …),
    the LU's zero-pivot guard 1e-300 → 1e-30 (representable in float).  A literal beyond float's
    range is an ExportError."""
    parts = re.split(r"(/\*.*?\*/)", text, flags=re.S)
    for i in range(0, len(parts), 2):
        code = parts[i].replace("1e-300", "1e-30")
        code = re.sub(r"\bdouble\b", "float", code)
        for m in _NUMBER.finditer(code):
            v = float(m.group(1))
            if v > _FLT_MAX or 0.0 < v < _FLT_TRUE_MIN:
                raise ExportError(f"the constant {m.group(1)} is outside float's range (1.4e-45 to 3.4e38): "
                                  "export with --real double")
        code = _NUMBER.sub(lambda m: m.group(1) + "f", code)
        parts[i] = _FUNC.sub(lambda m: m.group(1) + "f(", code)
    return "".join(parts)
