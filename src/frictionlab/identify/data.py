"""Measurement loaders: MATLAB ``.mat`` and CSV files mapped to time, position and force.

A *mapping* names, for each of the three signals the identification needs, an expression over
the file's variables / columns:

* ``t``     — time, s (strictly increasing, uniformly sampled);
* ``q``     — position, m;
* ``force`` — applied (actuator) force, N.

An expression is a product of factors separated by ``*``; a factor is a variable name or a
number, optionally preceded by ``-`` (``"gtau*vir"``, ``"2.5*u"``, ``"-f"``). Scalars
broadcast, e.g. the drive gain ``gtau`` (N/V) of the EMPS files.

Every problem is reported as one :class:`~frictionlab.errors.DataError` line naming the file.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import os
from pathlib import Path
import re

import numpy as np

from ..datafiles import evaluate, read_variables  # noqa: F401 - the readers, re-exported
from ..errors import DataError

#: named mappings of the signals of known data sets
PRESETS: dict[str, dict[str, str]] = {
    # Janot, Gautier & Brunot (2019) EMPS benchmark: force = drive gain (N/V) × controller output (V)
    "emps": {"t": "t", "q": "qm", "force": "gtau*vir"},
}

#: how the force of a preset's data set acts between the samples (``Measurement.hold``; the
#: identification's ``hold="auto"`` follows it): EMPS keeps ``none`` — its published IDIM-LS
#: reference is computed without a hold, and its own data do not establish the half-sample lag
#: (docs/guide/identify.md, "Sampled-data identification")
PRESET_HOLD: dict[str, str] = {"emps": "none"}

#: the hold of a force between samples: ``zoh`` (a drive's command u_k, held over [t_k, t_k+1)),
#: ``none`` (the force at the sample instants, e.g. a load cell sampled)
HOLDS = ("zoh", "none")

#: largest relative deviation of an interval from the median for a log to be on a sample clock
#: (the ``hold="auto"`` test; time stamps of a logger with more jitter than this are not the hold
#: instants of a drive)
CLOCK_TOL = 1e-3

#: mapping used when neither a preset nor an explicit mapping is given
DEFAULT_MAPPING: dict[str, str] = {"t": "t", "q": "q", "force": "force"}

REQUIRED = ("t", "q", "force")

#: allowed relative deviation of a sampling interval from the median interval
UNIFORM_TOL = 0.01



@dataclass(frozen=True)
class Measurement:
    """Sampled measurement of a 1-DOF servo mechanism.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Time, s, strictly increasing and uniformly sampled.
    q : ndarray, shape (N,)
        Position, m.
    force : ndarray, shape (N,)
        Applied actuator force, N.
    source : str
        File name (used in messages and reports).
    signals : dict of str to ndarray
        Every numeric variable / column of the file, flattened (scalars have size 1), in the
        file's own units — e.g. ``qg``, ``vir``, ``kp``, ``kv`` of the EMPS files.
    mapping : dict of str to str
        The expressions that produced ``t``, ``q`` and ``force``.
    hold : {"zoh", "none"} or None
        How the force acts between the samples when it is known: ``zoh`` — u_k is held over
        [t_k, t_k+1) (a digital drive's command), ``none`` — the samples are the force at t_k
        (a sampled force sensor); None (default): unknown, the identification decides
        (:func:`~frictionlab.identify.idim.resolve_hold`).
    """

    t: np.ndarray
    q: np.ndarray
    force: np.ndarray
    source: str = "<memory>"
    signals: dict = field(default_factory=dict)
    mapping: dict = field(default_factory=dict)
    hold: str | None = None

    def __post_init__(self):
        validate_signals(self.source, {"t": self.t, "q": self.q, "force": self.force})
        if self.hold is not None and self.hold not in HOLDS:
            raise DataError(f"{self.source}: hold must be one of {', '.join(HOLDS)} or None, got {self.hold!r}")

    @property
    def on_sample_clock(self) -> bool:
        """True when every sampling interval is within :data:`CLOCK_TOL` of the median one."""
        d = np.diff(self.t)
        h = float(np.median(d))
        return bool(np.max(np.abs(d - h)) <= CLOCK_TOL * h)

    @property
    def dt(self) -> float:
        """Sampling interval, s (mean interval (t[-1] − t[0]) / (N − 1))."""
        return float((self.t[-1] - self.t[0]) / (self.t.size - 1))

    @property
    def fs(self) -> float:
        """Sampling frequency, Hz."""
        return 1.0 / self.dt

    def __len__(self) -> int:
        return int(self.t.size)

    def scalar(self, name: str) -> float:
        """Return the scalar variable ``name`` of the file (e.g. a gain), or raise DataError."""
        if name not in self.signals:
            raise DataError(f"{self.source}: no variable {name!r} (have: {', '.join(sorted(self.signals))})")
        a = self.signals[name]
        if a.size != 1 or not np.isfinite(a[0]):
            raise DataError(f"{self.source}: variable {name!r} must be one finite number, got shape {a.shape}")
        return float(a[0])

    def signal(self, name: str) -> np.ndarray:
        """Return the vector variable ``name`` (length N), or raise DataError."""
        if name not in self.signals:
            raise DataError(f"{self.source}: no signal {name!r} (have: {', '.join(sorted(self.signals))})")
        a = self.signals[name]
        if a.size != len(self):
            raise DataError(f"{self.source}: signal {name!r} has {a.size} samples, time has {len(self)}")
        return a


#: below these a measurement has no excitation (an actuator force of 1e-12 N, a motion of 1e-12 m)
NO_FORCE_N = 1e-12
NO_MOTION_M = 1e-12


def validate_signals(source: str, sig: dict) -> None:
    """Check that time / position / force are finite, of equal length, and time is uniform.

    Raises
    ------
    DataError
        Naming ``source`` and the first problem found.
    """
    n = None
    for name, a in sig.items():
        a = np.asarray(a)
        if a.ndim != 1:
            raise DataError(f"{source}: signal {name!r} must be a vector, got shape {a.shape}")
        if n is None:
            n = a.size
        elif a.size != n:
            raise DataError(f"{source}: signal {name!r} has {a.size} samples, {next(iter(sig))!r} has {n}")
        bad = ~np.isfinite(a)
        if bad.any():
            raise DataError(f"{source}: signal {name!r} has {int(bad.sum())} NaN/inf values (first at sample {int(np.flatnonzero(bad)[0])})")
    if n is None or n < 16:
        raise DataError(f"{source}: need at least 16 samples, got {n}")
    t = np.asarray(sig["t"], dtype=float)
    # no excitation: nothing to identify (a least-squares fit would print 0 ± 0)
    if "force" in sig and float(np.max(np.abs(sig["force"]))) <= NO_FORCE_N:
        raise DataError(f"{source}: the force signal is zero on every sample (|force| <= {NO_FORCE_N:g} N): "
                        f"no excitation, nothing to identify")
    if "q" in sig and float(np.ptp(sig["q"])) <= NO_MOTION_M:
        raise DataError(f"{source}: the position is constant (peak-to-peak {float(np.ptp(sig['q'])):.3g} m): "
                        f"the mass never moves, so friction cannot be identified")
    d = np.diff(t)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise DataError(f"{source}: time is not strictly increasing at sample {k + 1} (t={t[k]!r} then {t[k + 1]!r})")
    h = np.median(d)
    dev = np.abs(d - h) / h
    if dev.max() > UNIFORM_TOL:
        k = int(np.argmax(dev))
        raise DataError(
            f"{source}: time is not uniformly sampled: interval {d[k]:.6g} s at sample {k + 1} "
            f"deviates {100 * dev[k]:.3g} % from the median {h:.6g} s (tolerance {100 * UNIFORM_TOL:g} %)"
        )


def resolve_mapping(preset: str | None = None, mapping: dict | None = None) -> dict[str, str]:
    """Combine a preset (or the default mapping) with explicit overrides; unknown keys are errors."""
    if preset is not None and preset not in PRESETS:
        raise DataError(f"unknown data preset {preset!r} (known: {', '.join(PRESETS)})")
    m = dict(PRESETS[preset] if preset else DEFAULT_MAPPING)
    for k, v in (mapping or {}).items():
        if k not in REQUIRED:
            raise DataError(f"unknown mapping key {k!r} (known: {', '.join(REQUIRED)})")
        if v is not None:
            m[k] = v
    return m


def load_measurement(path, preset: str | None = None, mapping: dict | None = None) -> Measurement:
    """Load a measurement file and map its variables to time, position and force.

    Parameters
    ----------
    path : str or Path
        ``.mat`` (MATLAB 5, read with :func:`scipy.io.loadmat`) or ``.csv`` with a header row.
    preset : str, optional
        Name in :data:`PRESETS` (``"emps"``: ``t``, ``qm`` and force = ``gtau*vir``).
    mapping : dict, optional
        Overrides for the keys ``t`` (s), ``q`` (m), ``force`` (N): expressions over the
        file's variables, see :func:`evaluate`.

    Returns
    -------
    Measurement

    Raises
    ------
    DataError
        Unreadable or corrupt file, missing signal, mismatched lengths, NaN/inf, time not
        strictly increasing or not uniformly sampled.

    Examples
    --------
    >>> m = load_measurement("DATA_EMPS.mat", preset="emps")      # doctest: +SKIP
    >>> m = load_measurement("run.csv", mapping={"t": "time", "q": "pos", "force": "0.8*current"})  # doctest: +SKIP
    """
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise DataError(f"a measurement is a .mat or .csv path, got {path!r}")
    path = Path(path)
    src = str(path)
    m = resolve_mapping(preset, mapping)
    variables = read_variables(path)
    sig = {k: evaluate(m[k], variables, src) for k in REQUIRED}
    validate_signals(src, sig)
    signals = {k: v for k, v in variables.items() if v is not None}
    return Measurement(sig["t"], sig["q"], sig["force"], source=path.name, signals=signals, mapping=m,
                       hold=PRESET_HOLD.get(preset))
