"""The scenario schema as data: one :class:`KeySpec` per key of every section whose keys do not
depend on a model or a controller ([meta], [plant], [trajectory], [initial], [simulation],
[sensor], [actuator], [disturbance], and the sampled loop's keys of [controller]).

Validation reads a section through its table (:func:`read`): the type, default, unit, rule and
meaning of a key are written once, here, and both the loader and the key reference
(``docs/keys.md``, :mod:`frictionlab.docs`) read them.  A section whose keys depend on a *kind*
(``trajectory.kind``, ``disturbance.kind``) lists for each key the kinds it belongs to; a key of
another kind is an unknown key.  Rules across keys (the two tones of a multisine, a chirp's
positive frequencies when logarithmic, t_end against the output grid …) are code, in the module
that uses the values (:mod:`frictionlab.trajectories`, :mod:`frictionlab.scenarios.loader`).

[friction] and [controller] are validated by the model's and the controller's own declarations
(``b.param``, ``b.option`` in ``define``).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..config import Section
from ..errors import ConfigError


@dataclass(frozen=True)
class KeySpec:
    """One scenario key.

    Attributes
    ----------
    name : str
        The key (``t_end``).
    type : {"number", "integer", "string", "boolean", "choice", "numbers", "strings"}
    default : object
        Its value when absent (None: no value — the key is optional and means "none").
    unit : str
        SI unit ("" when dimensionless).
    doc : str
        One line: what it means.
    positive, nonneg : bool
        > 0, ≥ 0 (numbers).
    lo, hi : float, optional
        Bounds (numbers).
    choices : tuple
        The allowed values of a ``choice``.
    required : bool
        The key must be given.
    required_when : str
        It must be given in the case this names (shown in the reference; the rule is code).
    kinds : tuple of str
        For a section with a ``kind`` key: the kinds it belongs to (empty: every kind).
    """

    name: str
    type: str
    default: object = None
    unit: str = ""
    doc: str = ""
    positive: bool = False
    nonneg: bool = False
    lo: float | None = None
    hi: float | None = None
    choices: tuple = ()
    required: bool = False
    required_when: str = ""
    kinds: tuple = ()

    def read(self, sec: Section):
        """The validated value of this key in ``sec`` (its default when absent)."""
        if self.type in ("number", "integer"):
            return sec.number(self.name, self.default, required=self.required, positive=self.positive,
                              nonneg=self.nonneg, lo=self.lo, hi=self.hi, integer=self.type == "integer")
        if self.type == "choice":
            return sec.choice(self.name, set(self.choices), self.default, required=self.required)
        if self.type == "string":
            return sec.string(self.name, self.default, required=self.required)
        if self.type == "boolean":
            return sec.boolean(self.name, self.default)
        if self.type == "numbers":
            return sec.numbers(self.name, self.default, required=self.required)
        if self.type == "strings":
            return sec.strings(self.name, self.default, required=self.required)
        raise ConfigError(f"schema: unknown key type {self.type!r} of {sec.key(self.name)}")  # pragma: no cover


def _k(name, type_, default=None, unit="", doc="", **kw) -> KeySpec:
    return KeySpec(name, type_, default, unit, doc, **kw)


TRAJECTORY_KINDS = ("sine", "constant", "multisine", "ramp", "chirp", "file")
DISTURBANCE_KINDS = ("none", "constant", "step", "sine", "random")

META = (
    _k("description", "string", "", doc="one line, shown by `frictionlab scenarios`"),
    _k("figure", "string", "", doc="the chapter figures the scenario redraws"),
)
PLANT = (
    _k("m", "number", 1.0, "kg", "mass of m ẍ + F = u", positive=True),
    _k("from", "string", None, doc="an axis file of `frictionlab identify --save`: its mass, [friction] and offset "
       "(a constant [disturbance], d = −offset); keys beside it override the file's"),
)
_TONES = ("sine", "multisine", "chirp")
TRAJECTORY = (
    _k("kind", "choice", "sine", doc="desired trajectory x_d(t): sine, constant (set point), multisine, ramp, chirp, "
                                      "file (measured positions)", choices=TRAJECTORY_KINDS),
    _k("offset", "number", 0.0, "m", "constant part of x_d (the set point of `constant`)"),
    _k("amplitude", "number", 0.5, "m", "amplitude A of A sin(2π f t + φ)", kinds=_TONES),
    _k("frequency_hz", "number", 1.0, "Hz", "frequency f of the (first) tone", nonneg=True, kinds=("sine", "multisine")),
    _k("phase_rad", "number", 0.0, "rad", "phase φ of the (first) tone", kinds=_TONES),
    _k("amplitude2", "number", None, "m", "amplitude of the second tone A2 sin(2π f2 t)",
       required_when="multisine, two-tone keys", kinds=("multisine",)),
    _k("frequency2_hz", "number", None, "Hz", "frequency f2 of the second tone", nonneg=True,
       required_when="multisine, two-tone keys", kinds=("multisine",)),
    _k("amplitudes", "numbers", None, "m", "multisine: amplitudes A_i of Σ A_i sin(2π f_i t + φ_i) (list; with "
       "frequencies_hz)", required=True, kinds=("multisine",)),
    _k("frequencies_hz", "numbers", None, "Hz", "multisine: frequencies f_i (list, as long as amplitudes)",
       required=True, kinds=("multisine",)),
    _k("phases_rad", "numbers", None, "rad", "multisine: phases φ_i (list, as long as amplitudes; default zeros)",
       kinds=("multisine",)),
    _k("rate", "number", 0.0, "m/s", "ramp: x_d = offset + rate t + accel t²/2", kinds=("ramp",)),
    _k("accel", "number", 0.0, "m/s²", "ramp: constant acceleration", kinds=("ramp",)),
    _k("method", "choice", "linear", doc="chirp: linear (f = f0 + (f1 − f0) t/T) or logarithmic (f = f0 (f1/f0)^(t/T)) "
       "sweep", choices=("linear", "logarithmic"), kinds=("chirp",)),
    _k("f0_hz", "number", None, "Hz", "chirp: start frequency (> 0 for logarithmic)", nonneg=True, required=True,
       kinds=("chirp",)),
    _k("f1_hz", "number", None, "Hz", "chirp: frequency reached at duration_s, kept after it", nonneg=True,
       required=True, kinds=("chirp",)),
    _k("duration_s", "number", None, "s", "chirp: sweep time T", positive=True, required=True, kinds=("chirp",)),
    _k("path", "string", None, doc="file: CSV (header row) or MATLAB .mat of measured positions; relative to the "
       "scenario, the working directory or $FRICTIONLAB_DATA", required=True, kinds=("file",)),
    _k("time", "string", "t", doc="file: time column/variable (s; an expression such as \"1e-3*t_ms\" allowed)",
       kinds=("file",)),
    _k("position", "string", None, doc="file: position column/variable (m; an expression allowed)", required=True,
       kinds=("file",)),
    _k("smoothing_hz", "number", None, "Hz", "file: fit the cubic smoothing spline with this cut-off instead of "
       "interpolating", positive=True, kinds=("file",)),
)
INITIAL = (
    _k("x", "number", 0.0, "m", "x(0)"),
    _k("v", "number", 0.0, "m/s", "ẋ(0)"),
)
SIMULATION = (
    _k("t_end", "number", 10.0, "s", "horizon", positive=True),
    _k("dt_out", "number", 1e-3, "s", "output grid (recorded channels and metrics)", positive=True),
    _k("step", "choice", "adaptive", doc="adaptive: error control with rtol/atol; fixed: step h",
       choices=("adaptive", "fixed")),
    _k("h", "number", 1e-4, "s", "fixed step, or the initial step of the adaptive stepper", positive=True),
    _k("hmax", "number", 0.0, "s", "largest adaptive step (0: the output grid for ROS34PW2, none for Radau)",
       nonneg=True),
    _k("rtol", "number", 1e-8, doc="relative tolerance, |err_i| ≤ atol + rtol |y_i| on every state", positive=True,
       hi=0.1),
    _k("atol", "number", 1e-10, doc="absolute tolerance (units of each state)", positive=True),
    _k("loop", "choice", "continuous", doc="continuous: the controller is part of the ODE; sampled: u computed every "
       "Ts and held", choices=("continuous", "sampled")),
    _k("Ts", "number", 1e-4, "s", "sample period of the sampled loop", positive=True),
    _k("solver", "choice", "engine", doc="engine (compiled steppers) or reference (scipy solve_ivp)",
       choices=("engine", "reference")),
    _k("method", "choice", "Radau", doc="solve_ivp method of the reference solver", choices=("Radau", "LSODA", "BDF")),
    _k("max_steps", "integer", 5e7, doc="step budget; more steps needed is a SolverError (refused up front when "
       "known)", positive=True),
    _k("jac_every", "integer", 1, doc="ROS34PW2: re-evaluate the Jacobian every N steps", positive=True),
    _k("integrator", "choice", "radau", doc="adaptive stepper: radau (Radau IIA, order 5), auto (Radau IIA while "
       "stiff, DOPRI5 while not: stiffness switching) or rosw (ROS34PW2)", choices=("radau", "auto", "rosw")),
    _k("switching", "choice", "filippov", doc="a controller's sliding-mode sgn r: filippov (reaching/sliding modes as "
       "events) or sgn (the literal discontinuity, for fixed steps)", choices=("filippov", "sgn")),
    _k("metric_window", "number", 2.0, "s", "final window of rms_e_final, max_abs_e_final, e_ss", positive=True),
    _k("verdict_error_ratio", "number", 1.0, "1", "status 'unbounded' when max|e| over the final window exceeds "
       "this multiple of the trajectory's range (|e(0)| for regulation)", positive=True),
    _k("verdict_growth", "number", 10.0, "1", "status 'unbounded' when max|e| over the final window's second half "
       "exceeds this multiple of its first half's", positive=True),
    _k("verdict_saturation", "number", 0.05, "1", "status 'saturated' when |u| sits at actuator.u_max for more "
       "than this fraction of the final window", nonneg=True, hi=1.0),
)
VELOCITY_ESTIMATES = ("exact", "difference", "filtered", "observer")
DISCRETIZATIONS = ("implicit", "euler", "exact", "set-valued")
SENSOR = (
    _k("resolution", "number", 0.0, "m", "sampled loop: encoder count (x_meas quantized to it; 0 = ideal)", nonneg=True),
    _k("noise_std", "number", 0.0, "m", "sampled loop: Gaussian position noise, standard deviation", nonneg=True),
    _k("seed", "integer", 0, doc="sampled loop: seed of the noise", nonneg=True),
    _k("velocity", "choice", "exact", doc="sampled loop: velocity estimate — exact, difference (backward), filtered "
       "(difference + first-order low-pass), observer (second-order)", choices=VELOCITY_ESTIMATES),
    _k("velocity_cutoff_hz", "number", 200.0, "Hz", "sampled loop: cut-off of the filtered velocity", positive=True),
    _k("observer_bandwidth_hz", "number", 100.0, "Hz", "sampled loop: bandwidth of the velocity observer",
       positive=True),
)
ACTUATOR = (
    _k("u_max", "number", None, "N", "sampled loop: force limit |u| ≤ u_max (absent: none)", positive=True),
    _k("rate_max", "number", None, "N/s", "sampled loop: slew-rate limit of u (absent: none)", positive=True),
    _k("delay_samples", "integer", 0, doc="sampled loop: computation delay, whole samples", nonneg=True, hi=1000),
)
DISTURBANCE = (
    _k("kind", "choice", "none", doc="external force d(t) on the mass, m ẍ + F = u + d: none, constant, step, sine, "
       "random (band-limited noise)", choices=DISTURBANCE_KINDS),
    _k("amplitude", "number", 0.0, "N", "A: the constant, step height, sine amplitude, or the noise's standard "
       "deviation", kinds=("constant", "step", "sine")),
    _k("amplitude", "number", None, "N", "A: the constant, step height, sine amplitude, or the noise's standard "
       "deviation", nonneg=True, required=True, kinds=("random",)),
    _k("time", "number", 0.0, "s", "step: time of the step", nonneg=True, kinds=("step",)),
    _k("frequency_hz", "number", 1.0, "Hz", "sine: frequency", positive=True, kinds=("sine",)),
    _k("phase_rad", "number", 0.0, "rad", "sine: phase", kinds=("sine",)),
    _k("bandwidth_hz", "number", 50.0, "Hz", "random: bandwidth of the noise (4th-order Butterworth)", positive=True,
       kinds=("random",)),
    _k("seed", "integer", 0, doc="random: seed", nonneg=True, kinds=("random",)),
)
#: the sampled loop's keys of [controller] (beside the controller's own declarations)
CONTROLLER_SAMPLED = (
    _k("discretization", "choice", "implicit", doc="how the controller's states advance over one period "
       "(docs/digital.md)", choices=DISCRETIZATIONS),
    _k("m_nominal", "number", None, "kg", "the mass the set-valued sgn assumes (default: the plant mass)",
       positive=True),
)

#: the plain sections, in scenario order
SECTIONS = {"meta": META, "plant": PLANT, "trajectory": TRAJECTORY, "initial": INITIAL, "simulation": SIMULATION,
            "sensor": SENSOR, "actuator": ACTUATOR, "disturbance": DISTURBANCE}


def keys_of(table: tuple, kind: str | None = None) -> list[KeySpec]:
    """The keys of ``table`` that belong to ``kind`` (all when ``kind`` is None), each name once."""
    out, seen = [], set()
    for k in table:
        if kind is not None and k.kinds and kind not in k.kinds:
            continue
        if k.name in seen:
            continue
        seen.add(k.name)
        out.append(k)
    return out


def read(sec: Section, table: tuple, *, skip=(), done: bool = True) -> dict:
    """Validated values of every key of ``table`` in ``sec`` (defaults for the absent ones).

    A table with a ``kind`` key reads it first and then only the keys of that kind; ``skip`` names
    keys read by code (cross-key rules); ``done``: refuse the keys left over (unknown keys).
    """
    kind_spec = next((k for k in table if k.name == "kind"), None)
    kind = kind_spec.read(sec) if kind_spec is not None else None
    out = {} if kind is None else {"kind": kind}
    for k in keys_of(table, kind):
        if k.name == "kind" or k.name in skip:
            continue
        out[k.name] = k.read(sec)
    if done:
        sec.done()
    return out
