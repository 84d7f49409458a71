"""Desired trajectories x_d(t) with their first and second derivatives (Assumption 3.2).

Kinds (compiled dispatch on an integer code; parameters in one flat block ``tp``):

    0 ``sine``      x_d = offset + A sin(2π f t + φ)           (section 4: A = 0.5 m, f = 1 Hz)
                    tp = [offset, A, f, φ]
    1 ``constant``  x_d = offset (set-point regulation)        tp = [offset]
    2 ``multisine`` x_d = offset + Σ_i A_i sin(2π f_i t + φ_i), any number of tones
                    tp = [offset, n, A_1, f_1, φ_1, …, A_n, f_n, φ_n]
    3 ``ramp``      x_d = offset + rate t + accel t²/2 (a spring pulled at constant speed;
                    at t = 0 it gives any (x_d, ẋ_d, ẍ_d) — used to evaluate laws at a point)
                    tp = [offset, rate, accel]
    4 ``chirp``     x_d = offset + A sin(φ(t) + φ0), instantaneous frequency f(t) = φ'/2π from
                    f0 to f1 over [0, T], linear f = f0 + (f1 − f0) t/T or logarithmic
                    f = f0 (f1/f0)^(t/T) (scipy.signal.chirp's two methods); after T the phase
                    runs on at f1.  tp = [offset, A, f0, f1, T, φ0, method (0 linear, 1 log)]
    5 ``file``      x_d = offset + s(t): a piecewise polynomial through measured positions
                    (:func:`spline_block`; the file's first time is t = 0; before it and after
                    the last time x_d holds the end value with ẋ_d = ẍ_d = 0).
                    tp = [offset, n, k+1, t_0 … t_n, c_0,0 … c_0,k, …, c_n−1,k]: the n + 1
                    breakpoints and, per interval, its k + 1 coefficients, highest power first,
                    in the local coordinate s = t − t_i (scipy ``PPoly`` order)

The block travels at the end of the engine's parameter vector (:mod:`frictionlab.system`),
so a new file, tone list or chirp never recompiles a kernel.  Units: m, m/s, m/s², Hz, rad, s.

The ``file`` spline (why a cubic): the controllers feed ẍ_d forward through the (estimated)
mass, so ẍ_d must exist and be continuous — a cubic spline is the lowest order that is C², and
among C² interpolants of the samples the cubic spline minimises ∫ẍ² dt, i.e. it adds the least
spurious acceleration.  By default it *interpolates* (scipy ``CubicSpline``, not-a-knot ends —
no false ẍ = 0 at the ends, unlike a natural spline; error O(h⁴) in x_d, O(h²) in ẍ_d):
x_d(t_i) is the recorded reference exactly, as the drive saw it.  For noisy positions
``smoothing_hz = f_c`` fits scipy's cubic *smoothing* spline (``make_smoothing_spline``) with
λ = 1/(h̄ (2π f_c)⁴), h̄ the mean sample interval: on a uniform grid it acts as the zero-phase
low-pass 1/(1 + (f/f_c)⁴), half amplitude at f_c (tests/test_trajectories.py measures it).
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
from . import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from .errors import ConfigError
from .errors import DataError
from .errors import reason
from .datafiles import evaluate, read_variables

KINDS = {"sine": 0, "constant": 1, "multisine": 2, "ramp": 3, "chirp": 4, "file": 5}
#: the least number of samples a ``file`` trajectory needs (a not-a-knot cubic)
MIN_FILE_POINTS = 4
#: environment variable: folders (os.pathsep-separated) searched for relative ``trajectory.path``
DATA_PATH_ENV = "FRICTIONLAB_DATA"


@njit(cache=True)
def _spline(tp, t):
    off = tp[0]
    n = int(tp[1])
    k1 = int(tp[2])
    b0 = 3
    c0 = 3 + n + 1
    if t < tp[b0] or t > tp[b0 + n]:   # outside the data: hold the end value, at rest
        j = 0 if t < tp[b0] else n - 1
        s = 0.0 if t < tp[b0] else tp[b0 + n] - tp[b0 + n - 1]
        x = 0.0
        for q in range(k1):
            x = x * s + tp[c0 + j * k1 + q]
        return off + x, 0.0, 0.0
    lo, hi = 0, n - 1                 # the interval i with t_i <= t < t_i+1 (the last one closed)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if tp[b0 + mid] <= t:
            lo = mid
        else:
            hi = mid - 1
    s = t - tp[b0 + lo]
    base = c0 + lo * k1
    x = tp[base]
    d1 = 0.0
    d2 = 0.0                          # Horner for p, p' and p''/2 together
    for q in range(1, k1):
        d2 = d2 * s + d1
        d1 = d1 * s + x
        x = x * s + tp[base + q]
    return off + x, d1, 2.0 * d2


@njit(cache=True)
def _chirp_phase(tp, t):
    """(φ, φ', φ'') of the chirp at t (rad, rad/s, rad/s²)."""
    f0, f1, T = tp[2], tp[3], tp[4]
    tt = t if t < T else T
    if tp[6] > 0.5 and f0 > 0.0 and f1 > 0.0 and f0 != f1:
        lr = np.log(f1 / f0)
        g = np.exp(lr * tt / T)
        ph = 2.0 * np.pi * f0 * T * (g - 1.0) / lr
        w = 2.0 * np.pi * f0 * g
        dw = w * lr / T
    else:
        ph = 2.0 * np.pi * (f0 * tt + 0.5 * (f1 - f0) * tt * tt / T)
        w = 2.0 * np.pi * (f0 + (f1 - f0) * tt / T)
        dw = 2.0 * np.pi * (f1 - f0) / T
    if t > T:
        ph += 2.0 * np.pi * f1 * (t - T)
        w = 2.0 * np.pi * f1
        dw = 0.0
    return ph + tp[5], w, dw


@njit(cache=True)
def desired(kind, tp, t):
    """Return (x_d, ẋ_d, ẍ_d) at time t (s) for trajectory ``kind`` with parameters ``tp``.

    ``tp``: the block of the module docstring for each kind.
    """
    off = tp[0]
    if kind == 1:
        return off, 0.0, 0.0
    if kind == 3:
        return off + tp[1] * t + 0.5 * tp[2] * t * t, tp[1] + tp[2] * t, tp[2]
    if kind == 5:
        return _spline(tp, t)
    if kind == 4:
        ph, w, dw = _chirp_phase(tp, t)
        s = np.sin(ph)
        c = np.cos(ph)
        return off + tp[1] * s, tp[1] * w * c, tp[1] * (dw * c - w * w * s)
    if kind == 2:
        xd, vd, ad = off, 0.0, 0.0
        for i in range(int(tp[1])):
            A = tp[2 + 3 * i]
            w = 2.0 * np.pi * tp[3 + 3 * i]
            s = np.sin(w * t + tp[4 + 3 * i])
            c = np.cos(w * t + tp[4 + 3 * i])
            xd += A * s
            vd += A * w * c
            ad -= A * w * w * s
        return xd, vd, ad
    w = 2.0 * np.pi * tp[2]
    s = np.sin(w * t + tp[3])
    c = np.cos(w * t + tp[3])
    return off + tp[1] * s, tp[1] * w * c, -tp[1] * w * w * s


@njit(cache=True)
def desired_grid(kind, tp, t):
    """(x_d, ẋ_d, ẍ_d) on an array of times: an (len(t), 3) array."""
    out = np.empty((t.shape[0], 3))
    for i in range(t.shape[0]):
        a, b, c = desired(kind, tp, t[i])
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
    return out


# ---------------------------------------------------------------------------- blocks
def multisine_block(amplitudes, frequencies_hz, phases_rad=None, offset: float = 0.0) -> np.ndarray:
    """tp of a multisine: tones (A_i m, f_i Hz, φ_i rad) of equal-length sequences."""
    A = np.asarray(amplitudes, dtype=float).ravel()
    f = np.asarray(frequencies_hz, dtype=float).ravel()
    ph = np.zeros_like(A) if phases_rad is None else np.asarray(phases_rad, dtype=float).ravel()
    if not (A.size == f.size == ph.size) or A.size == 0:
        raise ConfigError(f"multisine tones need equal, non-empty lists of amplitudes, frequencies and phases, "
                          f"got {A.size}, {f.size}, {ph.size}")
    return np.concatenate([[float(offset), float(A.size)], np.column_stack([A, f, ph]).ravel()])


def chirp_block(amplitude: float, f0_hz: float, f1_hz: float, duration_s: float, phase_rad: float = 0.0,
                method: str = "linear", offset: float = 0.0) -> np.ndarray:
    """tp of a chirp from f0 to f1 (Hz) over ``duration_s`` (s), ``method`` linear | logarithmic."""
    return np.array([offset, amplitude, f0_hz, f1_hz, duration_s, phase_rad, 1.0 if method == "logarithmic" else 0.0])


def spline_block(t, x, smoothing_hz: float | None = None, offset: float = 0.0, source: str = "samples") -> np.ndarray:
    """tp of a ``file`` trajectory: the cubic spline through (or, with ``smoothing_hz``, the
    cubic smoothing spline of) positions ``x`` (m) at times ``t`` (s), shifted so t[0] → 0.

    Parameters
    ----------
    t, x : array_like, shape (N,)
        Sample times (s, finite, strictly increasing) and positions (m, finite), N ≥ 4.
    smoothing_hz : float, optional
        None: interpolate (scipy ``CubicSpline``, not-a-knot).  f_c > 0: scipy's
        ``make_smoothing_spline`` with λ = 1/(h̄ (2π f_c)⁴) — the low-pass 1/(1 + (f/f_c)⁴).
    offset : float
        Added to x_d, m.
    source : str
        Named in error messages.

    Raises
    ------
    ConfigError
        Too few samples, NaN/inf, unequal lengths, time not strictly increasing.
    """
    from scipy.interpolate import CubicSpline, make_smoothing_spline

    t = np.asarray(t, dtype=float).ravel()
    x = np.asarray(x, dtype=float).ravel()
    if t.size != x.size:
        raise ConfigError(f"{source}: time has {t.size} samples, position has {x.size}")
    if t.size < MIN_FILE_POINTS:
        raise ConfigError(f"{source}: a spline trajectory needs at least {MIN_FILE_POINTS} samples, got {t.size}")
    for name, a in (("time", t), ("position", x)):
        bad = ~np.isfinite(a)
        if bad.any():
            raise ConfigError(f"{source}: {name} has {int(bad.sum())} NaN/inf values (first at sample "
                              f"{int(np.flatnonzero(bad)[0])})")
    d = np.diff(t)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise ConfigError(f"{source}: time is not strictly increasing at sample {k + 1} (t = {t[k]!r} then {t[k + 1]!r})")
    t = t - t[0]
    if smoothing_hz is None:
        c = CubicSpline(t, x, bc_type="not-a-knot").c.T            # (n, 4), highest power first
    else:
        h = t[-1] / (t.size - 1)
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            lam = float(1.0 / (h * np.float64(2.0 * np.pi * float(smoothing_hz)) ** 4))
        nyquist = 0.5 / h
        if not (math.isfinite(lam) and lam > 0.0):
            raise ConfigError(f"{source}: trajectory.smoothing_hz = {smoothing_hz!r} is out of range for samples "
                              f"{h:.3g} s apart (its smoothing weight λ = 1/(h̄ (2π f_c)⁴) is {lam:g}); give a "
                              f"cut-off between {1.0 / t[-1]:.3g} Hz and the Nyquist frequency {nyquist:.3g} Hz")
        try:
            with np.errstate(over="raise", invalid="raise"):
                g = make_smoothing_spline(t, x, lam=lam)
                mid = 0.5 * (t[:-1] + t[1:])
                c = np.column_stack([g(mid, 3) / 6.0, g(t[:-1], 2) / 2.0, g(t[:-1], 1), g(t[:-1])])
        except (FloatingPointError, ValueError, OverflowError, np.linalg.LinAlgError) as exc:
            c, why = None, reason(exc, 120)
        else:
            why = "its coefficients are not finite"
        if c is None or not np.all(np.isfinite(c)):
            raise ConfigError(f"{source}: the smoothing spline with trajectory.smoothing_hz = {smoothing_hz!r} "
                              f"cannot be computed ({why}); give a cut-off between {1.0 / t[-1]:.3g} Hz and the "
                              f"Nyquist frequency {nyquist:.3g} Hz")
    n = t.size - 1
    return np.concatenate([[float(offset), float(n), 4.0], t, np.ascontiguousarray(c).ravel()])


def spline_span(tp) -> float:
    """Duration (s) covered by a ``file`` block (its last breakpoint; the first is 0)."""
    return float(tp[3 + int(tp[1])])


# ---------------------------------------------------------------------------- [trajectory]
_FILE_CACHE: dict = {}


def resolve_data_path(path: str, key: str, root: Path | None = None) -> Path:
    """A data file named in a scenario: absolute, else relative to the scenario's folder
    (``root``), the working directory, then each folder of ``$FRICTIONLAB_DATA``."""
    p = Path(path).expanduser()
    if p.is_absolute():
        cands = [p]
    else:
        cands = ([root / p] if root is not None else []) + [Path.cwd() / p]
        cands += [Path(d).expanduser() / p for d in os.environ.get(DATA_PATH_ENV, "").split(os.pathsep) if d]
    for c in cands:
        if c.is_file():
            return c.resolve()
    where = ", ".join(str(c.parent) for c in cands)
    raise ConfigError(f"{key} = {path!r}: file not found (looked in {where}); give an absolute path or set "
                      f"{DATA_PATH_ENV} to the folder that holds it")


def file_block(path, time: str = "t", position: str = "x", smoothing_hz=None, offset: float = 0.0,
               key: str = "trajectory.path", root: Path | None = None) -> np.ndarray:
    """tp of a ``file`` trajectory read from a CSV or MAT file (as ``frictionlab identify`` reads
    them, :func:`frictionlab.identify.data.read_variables`); ``time`` and ``position`` are
    expressions over its columns / variables (``"qg"``, ``"1e-3*pos_mm"``).  Cached per file
    version (path, size, modification time) and settings."""

    p = resolve_data_path(str(path), key, root)
    st = p.stat()
    ck = (str(p), st.st_size, st.st_mtime_ns, time, position, smoothing_hz, offset)
    tp = _FILE_CACHE.get(ck)
    if tp is None:
        src = f"{key} = {str(path)!r} ({p.name})"
        try:
            var = read_variables(p)
            tt = evaluate(time, var, p.name)
            xx = evaluate(position, var, p.name)
        except DataError as exc:
            raise ConfigError(f"{key} = {str(path)!r}: {exc}") from None
        tp = spline_block(tt, xx, smoothing_hz, offset, source=src)
        if len(_FILE_CACHE) > 16:
            _FILE_CACHE.clear()
        _FILE_CACHE[ck] = tp
    return tp


def from_section(sec, root: Path | None = None) -> tuple[int, np.ndarray]:
    """(kind code, tp) from a ``[trajectory]`` section (validated; see the module docstring).

    Keys — ``sine``: ``offset``, ``amplitude``, ``frequency_hz``, ``phase_rad``; ``constant``:
    ``offset``; ``ramp``: ``offset``, ``rate``, ``accel``; ``multisine``: ``offset`` and either
    ``amplitudes``, ``frequencies_hz`` (equal-length lists), ``phases_rad`` (optional), or the
    two-tone keys ``amplitude``, ``frequency_hz``, ``phase_rad`` + ``amplitude2``,
    ``frequency2_hz`` (the second tone's two keys come together); ``chirp``: ``offset``,
    ``amplitude``, ``f0_hz``, ``f1_hz``, ``duration_s``, ``phase_rad``, ``method`` (``linear``
    | ``logarithmic``); ``file``: ``path``, ``time`` (default ``"t"``), ``position``,
    ``offset``, ``smoothing_hz``.
    """
    kind = sec.choice("kind", set(KINDS), "sine")
    off = sec.number("offset", 0.0)
    if kind == "constant":
        return 1, np.array([off])
    if kind == "ramp":
        return 3, np.array([off, sec.number("rate", 0.0), sec.number("accel", 0.0)])
    if kind == "sine":
        return 0, np.array([off, sec.number("amplitude", 0.5), sec.number("frequency_hz", 1.0, nonneg=True),
                            sec.number("phase_rad", 0.0)])
    if kind == "multisine":
        lists = [k for k in ("amplitudes", "frequencies_hz", "phases_rad") if k in sec.data]
        pairs = [k for k in ("amplitude", "frequency_hz", "phase_rad", "amplitude2", "frequency2_hz") if k in sec.data]
        if lists and pairs:
            raise ConfigError(f"{sec.key(pairs[0])} and {sec.key(lists[0])}: give the tones either as lists "
                              "(amplitudes, frequencies_hz, phases_rad) or as the two-tone keys, not both")
        if lists:
            A = sec.numbers("amplitudes", required=True)
            f = sec.numbers("frequencies_hz", required=True)
            ph = sec.numbers("phases_rad", [0.0] * len(A))
            if len(f) != len(A) or len(ph) != len(A):
                raise ConfigError(f"trajectory.amplitudes, frequencies_hz and phases_rad must have equal lengths, "
                                  f"got {len(A)}, {len(f)}, {len(ph)}")
            for i, fi in enumerate(f):
                if fi < 0:
                    raise ConfigError(f"trajectory.frequencies_hz[{i}] must be >= 0, got {fi!r}")
            return 2, multisine_block(A, f, ph, off)
        A = [sec.number("amplitude", 0.5)]
        f = [sec.number("frequency_hz", 1.0, nonneg=True)]
        ph = [sec.number("phase_rad", 0.0)]
        second = [k for k in ("amplitude2", "frequency2_hz") if k in sec.data]
        if not second:   # the two-tone keys without a second tone: an error, never a silent sine
            raise ConfigError(f"{sec.key('amplitude2')} is required for kind = 'multisine' with the two-tone keys "
                              "(amplitude, frequency_hz and amplitude2, frequency2_hz); use kind = 'sine' for one "
                              "tone, or the lists amplitudes, frequencies_hz for any number")
        if len(second) == 1:
            other = "frequency2_hz" if second[0] == "amplitude2" else "amplitude2"
            raise ConfigError(f"{sec.key(second[0])} = {sec.data[second[0]]!r} needs {sec.key(other)} (the second "
                              "tone's amplitude and frequency come together)")
        if second:
            A.append(sec.number("amplitude2"))
            f.append(sec.number("frequency2_hz", nonneg=True))
            ph.append(0.0)
        return 2, multisine_block(A, f, ph, off)
    if kind == "chirp":
        A = sec.number("amplitude", 0.5)
        method = sec.choice("method", {"linear", "logarithmic"}, "linear")
        pos = method == "logarithmic"
        f0 = sec.number("f0_hz", required=True, positive=pos, nonneg=True)
        f1 = sec.number("f1_hz", required=True, positive=pos, nonneg=True)
        T = sec.number("duration_s", required=True, positive=True)
        return 4, chirp_block(A, f0, f1, T, sec.number("phase_rad", 0.0), method, off)
    path = sec.string("path", required=True)
    time = sec.string("time", "t")
    position = sec.string("position", required=True)
    fc = sec.number("smoothing_hz", None, positive=True)
    return 5, file_block(path, time, position, fc, off, sec.key("path"), root)


def span(kind: int, tp) -> float:
    """The time (s) a trajectory is defined over: a ``file`` block's data span, else ∞."""
    return spline_span(tp) if kind == KINDS["file"] else math.inf
