"""External force d(t) on the mass (N): m ẍ + F = u + d (a load disturbance).

Kinds (compiled dispatch on an integer code, parameters in a flat array):

    0 ``none``      d = 0
    1 ``constant``  d = A
    2 ``step``      d = A for t ≥ t_step, else 0
    3 ``sine``      d = A sin(2π f t + φ)
    4 ``random``     band-limited Gaussian noise of standard deviation A: white noise sampled at
                    20·f_band, through a 4th-order Butterworth low-pass at f_band (zero-phase,
                    scipy ``sosfiltfilt``), rescaled to std A, linearly interpolated in time;
                    seeded (``seed``), so a run is reproducible.
Units: N, s, Hz, rad.
"""
from __future__ import annotations

import math

import numpy as np
from . import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from .errors import ConfigError

KINDS = {"none": 0, "constant": 1, "step": 2, "sine": 3, "random": 4}


@njit(cache=True)
def disturbance(kind, dp, t):
    """d(t) in N for disturbance ``kind`` with parameters ``dp``.

    ``dp``: constant [A]; step [A, t_step]; sine [A, f, φ]; random [dt, n, samples…].
    """
    if kind == 0:
        return 0.0
    if kind == 1:
        return dp[0]
    if kind == 2:
        return dp[0] if t >= dp[1] else 0.0
    if kind == 3:
        return dp[0] * np.sin(2.0 * np.pi * dp[1] * t + dp[2])
    if kind == 4:
        dt = dp[0]
        n = int(dp[1])
        s = t / dt
        i = int(s)
        if i >= n - 1:
            return dp[2 + n - 1]
        if i < 0:
            return dp[2]
        f = s - i
        return dp[2 + i] * (1.0 - f) + dp[3 + i] * f
    return 0.0


def from_section(sec, t_end: float) -> tuple[int, np.ndarray]:
    """(kind code, parameter array) from a ``[disturbance]`` section (validated)."""
    kind = sec.choice("kind", set(KINDS), "none")
    if kind == "none":
        return 0, np.zeros(1)
    A = sec.number("amplitude", 0.0 if kind != "random" else None, required=kind == "random",
                   nonneg=kind == "random")
    if kind == "constant":
        return 1, np.array([A])
    if kind == "step":
        return 2, np.array([A, sec.number("time", 0.0, nonneg=True)])
    if kind == "sine":
        return 3, np.array([A, sec.number("frequency_hz", 1.0, positive=True), sec.number("phase_rad", 0.0)])
    fb = sec.number("bandwidth_hz", 50.0, positive=True)
    seed = sec.number("seed", 0, integer=True, nonneg=True)
    return 4, band_limited_noise(A, fb, t_end, seed)


def band_limited_noise(std: float, f_band: float, t_end: float, seed: int) -> np.ndarray:
    """[dt, n, samples…] of seeded band-limited noise (std ``std`` N, band ``f_band`` Hz)."""
    from scipy.signal import butter, sosfiltfilt

    dt = 1.0 / (20.0 * f_band)
    n = int(math.ceil(t_end / dt)) + 2
    if n > 5e7:
        raise ConfigError(f"disturbance.bandwidth_hz = {f_band!r} over t_end = {t_end!r} s needs {n} samples")
    rng = np.random.default_rng(seed)
    white = rng.standard_normal(max(n, 64))
    sos = butter(4, f_band, fs=1.0 / dt, output="sos")
    x = sosfiltfilt(sos, white)[:n]
    s = np.std(x)
    x = x * (std / s) if s > 0 else x
    return np.concatenate([[dt, float(n)], x])
