"""Inverse dynamic identification model with least squares (IDIM-LS).

Pipeline (Gautier; Janot, Gautier & Brunot 2019 for the EMPS benchmark):

1. zero-phase Butterworth low-pass of the sampled position q (order, cut-off);
2. q̇, q̈ by central differences of the filtered position;
3. trimming of ``trim`` samples at both ends (filter transients, one-sided differences);
4. regressor X = [q̈, S(q̇)] of the chosen model and dependent variable y = τ — with a
   zero-order-hold log (``hold="zoh"``) τ̄_k = (τ_k−1 + τ_k)/2, the held force aligned by half a
   sample with the central-difference estimates at t_k (:func:`hold_aligned`);
5. parallel decimation of y and of every column of X with the same anti-alias filter;
6. ordinary least squares θ = argmin ||y − Xθ||, with

   σ² = ||y − Xθ||² / (N − p),  cov(θ) = σ² (XᵀX)⁻¹,  σ_θi = √cov_ii,
   relative standard deviation %σ_θi = 100 σ_θi / |θ_i|,
   relative error 100 ||y − Xθ|| / ||y||, condition number cond(X).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import DataError, ParameterError, check_positive, short
from .data import HOLDS, Measurement
from .regressors import Regressor, UNITS, parse_model
from .signals import central_derivatives, decimate_rows, lowpass_zero_phase
from .stribeck import IdentifiabilityWarning


#: highest Butterworth order of the position filter: the filter's transient grows with the order
#: and must die out within the trimmed ends (10 periods of the cut-off by default)
MAX_ORDER = 10


@dataclass(frozen=True)
class IdimOptions:
    """Processing options of IDIM-LS.

    Parameters
    ----------
    cutoff_hz : float
        Cut-off of the zero-phase Butterworth position filter, Hz. Gautier's rule: well
        above the closed-loop bandwidth (EMPS: position loop kp ≈ 160 rad/s ≈ 25 Hz → 50 Hz).
    order : int
        Order of the Butterworth prototype, 1 to :data:`MAX_ORDER` (the forward-backward pass
        doubles it).
    decimation : int
        Decimation factor of the regression rows (1 = none). The anti-alias filter passes
        0.8·fs/(2·decimation) (EMPS: 20 → 20 Hz at 1 kHz).
    trim : int or None
        Samples dropped at each end before decimation; ``None`` = 10 periods of the
        cut-off, round(10·fs/cutoff_hz).
    hold : {"auto", "zoh", "none"}
        How the force acts between the samples: ``zoh`` — held over [t_k, t_k+1) (a drive's
        command), the force aligned by half a sample (:func:`hold_aligned`); ``none`` — the force
        at t_k; ``auto`` (default) — the measurement's declared hold (a preset's), else ``zoh``
        when the log is on a sample clock, else ``none`` (:func:`resolve_hold`).
    """

    cutoff_hz: float = 50.0
    order: int = 4
    decimation: int = 20
    trim: int | None = None
    hold: str = "auto"

    def __post_init__(self):
        check_positive("cutoff_hz", self.cutoff_hz)
        o = self.order
        if not (isinstance(o, (int, float, np.integer, np.floating)) and not isinstance(o, bool)
                and float(o).is_integer() and 1 <= o <= MAX_ORDER):
            raise ParameterError(f"order must be an integer from 1 to {MAX_ORDER}, got {short(self.order)} (a "
                                 f"higher Butterworth order rings for longer than the trimmed ends)")
        if int(self.decimation) != self.decimation or self.decimation < 1:
            raise ParameterError(f"decimation must be a positive integer, got {self.decimation!r}")
        if self.trim is not None and (int(self.trim) != self.trim or self.trim < 0):
            raise ParameterError(f"trim must be a non-negative integer, got {self.trim!r}")
        if self.hold not in ("auto", *HOLDS):
            raise ParameterError(f"hold must be one of auto, {', '.join(HOLDS)}, got {short(self.hold)}")

    def trim_samples(self, fs: float) -> int:
        """Number of samples trimmed at each end for sampling frequency ``fs`` (Hz)."""
        return int(self.trim) if self.trim is not None else int(round(10 * fs / self.cutoff_hz))


@dataclass(frozen=True)
class Rows:
    """Regression rows after filtering, differentiation, trimming and decimation.

    Attributes
    ----------
    t : ndarray
        Time of each row, s.
    X : ndarray, shape (N, p)
        Regressor.
    y : ndarray, shape (N,)
        Measured force, N (decimated with the same filter as X).
    dq, ddq : ndarray
        Estimated velocity (m/s) and acceleration (m/s²) at the rows.
    """

    t: np.ndarray
    X: np.ndarray
    y: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def resolve_hold(meas: Measurement, hold: str = "auto") -> tuple[str, str]:
    """(``"zoh"`` or ``"none"``, why) for ``hold`` on ``meas``: an explicit choice stands; ``auto``
    takes the measurement's declared hold (``Measurement.hold``, set by a preset), else ``zoh``
    for a log on a sample clock (every interval within 0.1 % of the median: the time stamps are
    the instants a drive updates its held command), else ``none``."""
    if hold in HOLDS:
        return hold, "as asked"
    if meas.hold is not None:
        return meas.hold, "auto: declared by the measurement"
    if meas.on_sample_clock:
        return "zoh", "auto: uniformly sampled log"
    return "none", "auto: time stamps jitter more than 0.1 % of the interval"


def hold_aligned(force) -> np.ndarray:
    """The held force aligned with estimates at the sample instants: τ̄_k = (τ_k−1 + τ_k)/2, N
    (τ̄_0 = τ_0).

    With u_k held over [t_k, t_k+1), the central second difference of the position of a mass is
    x_k+1 − 2x_k + x_k−1 = T²(u_k−1 + u_k)/(2m) exactly: the half-sample average is the force that
    the acceleration estimated at t_k sees (docs/guide/identify.md, "Sampled-data identification").
    """
    f = np.asarray(force, dtype=float)
    out = f.copy()
    out[1:] = 0.5 * (f[1:] + f[:-1])
    return out


def build_rows(meas: Measurement, regressor: Regressor, options: IdimOptions = IdimOptions()) -> Rows:
    """Build the IDIM regression rows of ``meas`` (see the module docstring, steps 1–5)."""
    fs = meas.fs
    force = hold_aligned(meas.force) if resolve_hold(meas, options.hold)[0] == "zoh" else meas.force
    try:
        qf = lowpass_zero_phase(meas.q, fs, options.cutoff_hz, options.order)
    except ParameterError as exc:
        raise DataError(f"{meas.source}: {exc}") from None
    dq, ddq = central_derivatives(qf, meas.dt)
    k = options.trim_samples(fs)
    n = len(meas)
    if n - 2 * k < 8 * options.decimation + 32:
        raise DataError(f"{meas.source}: {n} samples are too few for trim={k} and decimation={options.decimation}")
    sl = slice(k, n - k)
    X = regressor.matrix(ddq[sl], dq[sl], qf[sl])
    stack = np.column_stack([X, force[sl], dq[sl], ddq[sl], meas.t[sl]])
    if options.decimation > 1:
        t_dec = meas.t[sl][:: options.decimation]
        stack = decimate_rows(stack[:, :-1], options.decimation)
        stack = np.column_stack([stack, t_dec[: stack.shape[0]]])
    p = X.shape[1]
    return Rows(stack[:, -1], stack[:, :p], stack[:, p], stack[:, p + 1], stack[:, p + 2])


@dataclass(frozen=True)
class LsResult:
    """Least-squares estimate with its statistics (see :func:`least_squares_stats`)."""

    theta: np.ndarray
    std: np.ndarray
    cov: np.ndarray
    residual: np.ndarray
    relative_error_percent: float
    condition_number: float


def least_squares_stats(X, y) -> LsResult:
    """Ordinary least squares by :func:`numpy.linalg.lstsq` with σ² = ||r||²/(N−p), cov = σ²(XᵀX)⁻¹."""
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    N, p = X.shape
    if N <= p:
        raise DataError(f"{N} regression rows are too few for {p} parameters")
    theta, _, rank, sv = np.linalg.lstsq(X, y, rcond=None)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    if rank < p:
        raise DataError(f"regressor is rank deficient (rank {rank} < {p} parameters; condition number {cond:.3g}): the data do not excite every term")
    r = y - X @ theta
    s2 = float(r @ r) / (N - p)
    cov = s2 * np.linalg.inv(X.T @ X)
    std = np.sqrt(np.diag(cov))
    ny = np.linalg.norm(y)
    rel = 100.0 * float(np.linalg.norm(r) / ny) if ny > 0 else float("inf")
    return LsResult(theta, std, cov, r, rel, cond)


@dataclass(frozen=True)
class IdimResult:
    """Result of :func:`idim_ls`.

    Attributes
    ----------
    model : str
    names : tuple of str
        Parameter names (SI units in :data:`~frictionlab.identify.regressors.UNITS`).
    theta, std : ndarray
        Estimates and their standard deviations.
    cov : ndarray
        Covariance matrix of the estimates.
    relative_error_percent : float
        100 ||y − Xθ|| / ||y|| on the estimation rows.
    condition_number : float
        cond(X) of the (decimated) regressor.
    n_rows : int
    options : IdimOptions
    source : str
    hold : str
        The hold the rows assumed (``zoh`` or ``none``, :func:`resolve_hold`).
    hold_reason : str
        Why (an explicit choice, a data set's declaration, the sample clock).
    """

    model: str
    names: tuple
    theta: np.ndarray
    std: np.ndarray
    cov: np.ndarray
    relative_error_percent: float
    condition_number: float
    n_rows: int
    options: IdimOptions
    source: str = ""
    hold: str = "none"
    hold_reason: str = ""

    @property
    def regressor(self) -> Regressor:
        return parse_model(self.model)

    @property
    def parameters(self) -> dict:
        """Estimates by name (SI units)."""
        return {n: float(v) for n, v in zip(self.names, self.theta)}

    @property
    def std_dict(self) -> dict:
        """Standard deviations by name (SI units)."""
        return {n: float(v) for n, v in zip(self.names, self.std)}

    @property
    def relative_std_percent(self) -> dict:
        """100 σ_θ / |θ| by name (inf for a zero estimate)."""
        return {n: (100.0 * float(s / abs(v)) if v != 0 else float("inf")) for n, v, s in zip(self.names, self.theta, self.std)}

    def predict(self, meas: Measurement) -> tuple[Rows, np.ndarray]:
        """Rows of another measurement (same processing) and the force they predict, N."""
        rows = build_rows(meas, self.regressor, self.options)
        return rows, rows.X @ self.theta

    def to_dict(self) -> dict:
        """JSON-ready summary (floats, dicts of floats, SI units)."""
        return {
            "method": "idim-ls",
            "model": self.model,
            "data": self.source,
            "parameters": self.parameters,
            "std": self.std_dict,
            "relative_std_percent": self.relative_std_percent,
            "ci95": {n: [float(a), float(b)] for n, (a, b) in
                     zip(self.names, ci95(self.theta, self.std, self.n_rows - len(self.names)))},
            "units": {n: UNITS.get(n, "") for n in self.names},
            "relative_error_percent": self.relative_error_percent,
            "condition_number": self.condition_number,
            "n_rows": self.n_rows,
            "hold": self.hold,
            "hold_reason": self.hold_reason,
            "options": asdict(self.options),
        }


def idim_ls(meas: Measurement, model: str = "coulomb-viscous-offset", options: IdimOptions | None = None) -> IdimResult:
    """Identify an inverse dynamic model by least squares (IDIM-LS).

    Parameters
    ----------
    meas : Measurement
        Sampled time (s), position (m) and actuator force (N).
    model : str
        ``coulomb-viscous-offset`` (default), ``asymmetric`` or ``lip:NAME,...``
        (see :mod:`frictionlab.identify.regressors`).
    options : IdimOptions, optional
        Filter, trimming and decimation settings.

    Returns
    -------
    IdimResult

    Examples
    --------
    >>> from frictionlab.identify import load_measurement, idim_ls   # doctest: +SKIP
    >>> r = idim_ls(load_measurement("DATA_EMPS.mat", preset="emps"))  # doctest: +SKIP
    >>> r.parameters["M"]                                               # doctest: +SKIP
    95.1...
    """
    if not isinstance(meas, Measurement):
        raise DataError(f"idim_ls: meas must be a Measurement (frictionlab.identify.load_measurement(path)), "
                        f"got {short(meas)}")
    if options is not None and not isinstance(options, IdimOptions):
        raise ParameterError(f"idim_ls: options must be an IdimOptions, got {short(options)}")
    if not isinstance(model, str):
        raise ParameterError(f"idim_ls: model must be a model name such as 'coulomb-viscous-offset', got {short(model)}")
    options = options or IdimOptions()
    reg = parse_model(model)
    rows = build_rows(meas, reg, options)
    ls = least_squares_stats(rows.X, rows.y)
    _warn_wide_intervals(reg.names, ls.theta, ls.std, int(rows.y.size) - len(reg.names))
    hold, why = resolve_hold(meas, options.hold)
    return IdimResult(reg.model, reg.names, ls.theta, ls.std, ls.cov, ls.relative_error_percent,
                      ls.condition_number, int(rows.y.size), options, meas.source, hold, why)


def ci95(theta, std, dof: int) -> np.ndarray:
    """95 % intervals θ ± t(0.975, dof)·σ as an (n, 2) array."""
    from scipy.stats import t as student_t

    q = float(student_t.ppf(0.975, max(1, dof)))
    return np.column_stack([np.asarray(theta) - q * np.asarray(std), np.asarray(theta) + q * np.asarray(std)])


def _warn_wide_intervals(names, theta, std, dof) -> tuple:
    """Warn (IdentifiabilityWarning) for every estimate whose 95 % interval is wider than it."""
    import warnings


    ci = ci95(theta, std, dof)
    poor = [(n, x, a, b) for n, x, (a, b) in zip(names, theta, ci) if not (b - a) <= abs(x)]
    if poor:
        warnings.warn("poorly identifiable: the 95 % interval is wider than the estimate for "
                      + ", ".join(f"{n}={x:.4g} [{a:.4g}, {b:.4g}]" for n, x, a, b in poor)
                      + " — the data do not determine it (drop the term or excite it)",
                      IdentifiabilityWarning, stacklevel=3)
    return tuple(p[0] for p in poor)


def relative_error_percent(y, yhat) -> float:
    """100 ||y − ŷ|| / ||y||."""
    y = np.asarray(y, dtype=float)
    return 100.0 * float(np.linalg.norm(y - np.asarray(yhat)) / np.linalg.norm(y))
