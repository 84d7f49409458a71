"""Signal processing for inverse-model identification: zero-phase low-pass, central
differences and Gautier's parallel (anti-alias) decimation of the regression rows."""
from __future__ import annotations

import numpy as np
from scipy.signal import butter, decimate, sosfiltfilt

from ..errors import ParameterError, reason

#: scipy recommends IIR decimation stages of at most this factor
_MAX_STAGE = 13


def lowpass_zero_phase(x, fs: float, cutoff_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass (forward-backward, so the effective order is 2·order).

    Parameters
    ----------
    x : array_like, shape (N,) or (N, k)
        Samples along axis 0.
    fs : float
        Sampling frequency, Hz.
    cutoff_hz : float
        Cut-off frequency, Hz, 0 < cutoff_hz < fs/2.
    order : int
        Order of the Butterworth prototype.
    """
    if not 0 < cutoff_hz < fs / 2:
        raise ParameterError(f"cutoff_hz must be in (0, fs/2 = {fs / 2:g}) Hz, got {cutoff_hz!r}")
    if int(order) != order or order < 1:
        raise ParameterError(f"filter order must be a positive integer, got {order!r}")
    span = f"{np.asarray(x).shape[0] / fs:.3g} s"
    try:
        sos = butter(int(order), cutoff_hz, fs=fs, output="sos")
        out = sosfiltfilt(sos, np.asarray(x, dtype=float), axis=0)
    except (np.linalg.LinAlgError, ValueError) as exc:
        out, why = None, reason(exc, 100)
    else:
        why = "its output is not finite"
    if out is None or not np.all(np.isfinite(out)):
        raise ParameterError(f"the {cutoff_hz:g} Hz low-pass cannot be applied to samples {1.0 / fs:.3g} s apart "
                             f"(a log of {span}; cut-off {2.0 * cutoff_hz / fs:.3g} of the Nyquist frequency; {why}): "
                             f"is the time column in seconds? otherwise choose cutoff_hz nearer fs/2 = {fs / 2:.3g} Hz")
    return out


def central_derivatives(q, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (m/s) and acceleration (m/s²) of a position (m) by central differences.

    Uses :func:`numpy.gradient` (second-order central differences inside, one-sided at the two
    ends — trim those samples).
    """
    dq = np.gradient(q, dt)
    return dq, np.gradient(dq, dt)


def decimation_stages(factor: int) -> list[int]:
    """Split a decimation factor into stages of at most 13 (scipy's advice for IIR decimation)."""
    if int(factor) != factor or factor < 1:
        raise ParameterError(f"decimation factor must be a positive integer, got {factor!r}")
    factor, stages, p = int(factor), [], 2
    primes = []
    while factor > 1:
        while factor % p == 0:
            primes.append(p)
            factor //= p
        p += 1
    for p in sorted(primes, reverse=True):  # greedy packing of prime factors
        for i, s in enumerate(stages):
            if s * p <= _MAX_STAGE:
                stages[i] = s * p
                break
        else:
            stages.append(p)
    return stages


def decimate_rows(a, factor: int) -> np.ndarray:
    """Anti-alias low-pass and down-sample every column of ``a`` with the same filter.

    This is Gautier's *parallel filtering*: the dependent variable and each regressor column go
    through the same (zero-phase Chebyshev, :func:`scipy.signal.decimate`) filter, so the
    linear relation between them is preserved while the noise above the new Nyquist band is
    removed. Factors above 13 are applied in stages; prime stages above 13 use the FIR filter.
    """
    a = np.asarray(a, dtype=float)
    for s in decimation_stages(factor):
        ftype = "iir" if s <= _MAX_STAGE else "fir"
        a = decimate(a, s, ftype=ftype, axis=0, zero_phase=True)
    return a
