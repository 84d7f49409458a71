"""Compile an exported controller and replay recorded measurements through it.

Used by ``frictionlab export c … --check RUN.csv``, the tests and ``benchmarks/c_step.py``.
The compiler line is the strict one the export promises to pass:
``cc -std=c99 -Wall -Wextra -Werror -O2 … -lm``.
"""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from ..errors import DataError, short
from ..symbolic.native import find_cc
from .c import CFLAGS, ExportError

__all__ = ["compile_replay", "find_cc", "read_run_csv", "relative_error", "replay"]


def compile_replay(directory, cc: str | None = None, exe: str = "fl_replay") -> Path:
    """Build ``fl_replay`` from the exported files in ``directory``; returns the program's path.

    Raises
    ------
    ExportError
        No C compiler, or the compiler rejected the code (its first message is quoted).
    """
    d = Path(directory)
    cc = cc or find_cc()
    if cc is None:
        raise ExportError("no C compiler found (set CC or install cc/gcc/clang) to build fl_replay")
    out = d / exe
    cmd = [cc, *CFLAGS, "-o", str(out), str(d / "fl_replay.c"), str(d / "fl_controller.c"), "-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 or r.stderr.strip():
        first = (r.stderr.strip().splitlines() or ["(no message)"])[0]
        raise ExportError(f"{' '.join(cmd)} failed: {first}")
    return out


def replay(program, *columns, applied: bool = False):
    """u_cmd (N) of the compiled ``fl_replay`` for the samples given as ``columns`` — t (s),
    x_meas (m), v_est (m/s) for the ``compiled`` reference; x_meas, v_est, x_d (m), v_d (m/s),
    a_d (m/s²) for ``input``.  ``applied``: also return what fl_step returned (the applied
    command u_lim, N), as (u_cmd, u_lim)."""
    cols = [np.asarray(a, dtype=np.float64) for a in columns]
    text = "".join(" ".join(repr(v) for v in row) + "\n" for row in zip(*(c.tolist() for c in cols)))
    r = subprocess.run([str(program)], input=text, capture_output=True, text=True)
    if r.returncode != 0:
        raise ExportError(f"{program} failed: {r.stderr.strip()}")
    vals = np.array([float(s) for s in r.stdout.split()])
    n = cols[0].size
    if vals.size != 2 * n:
        raise ExportError(f"{program} printed {vals.size // 2} rows for {n} samples")
    u_cmd, u_lim = vals[0::2].copy(), vals[1::2].copy()
    return (u_cmd, u_lim) if applied else u_cmd


def read_run_csv(path, Ts: float | None = None, reference: bool = False):
    """(t, x_meas, v_est, u_cmd) of a CSV written by ``frictionlab run … --out DIR``; with
    ``reference``, (t, x_meas, v_est, u_cmd, xd, vd, ad) — the reference an ``input`` build takes.

    With ``Ts`` given, checks that every sample is recorded (t_k = k Ts): the controller's
    states evolve every sample, so a replay needs all of them (``--set simulation.dt_out=Ts``).
    """
    import pandas as pd

    try:
        df = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise DataError(f"{path}: cannot read ({' '.join(str(exc).split())})") from None
    need = ("t", "x_meas", "v_est", "u_cmd") + (("xd", "vd", "ad") if reference else ())
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise DataError(f"{path}: no column {missing[0]!r} (a run of the sampled loop records t, x_meas, v_est, "
                        f"u_cmd: --set simulation.loop=sampled)")
    cols = []
    for c in need:
        col = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=np.float64)
        bad = np.flatnonzero(~np.isfinite(col))
        if bad.size:
            raise DataError(f"{path}: row {int(bad[0]) + 2}: column {c!r} is {short(df[c].iloc[bad[0]])}, not a finite "
                            f"number (a ragged or damaged file?)")
        cols.append(col)
    t = cols[0]
    if t.size < 2:
        raise DataError(f"{path}: {t.size} sample{'s' if t.size != 1 else ''}: nothing to replay (a run records "
                        "one row per sample)")
    if Ts is not None and t.size > 1:
        k = np.arange(t.size)
        if not np.allclose(t, k * Ts, rtol=0, atol=1e-9 * Ts):
            dt = float(t[1] - t[0])
            raise DataError(f"{path}: samples every {dt:g} s, not every Ts = {Ts:g} s: record every sample "
                            f"(--set simulation.dt_out={Ts!r})")
    return tuple(cols)


def relative_error(u, u_ref) -> np.ndarray:
    """|u − u_ref| / |u_ref| per sample (0 where both are 0)."""
    u, u_ref = np.asarray(u, dtype=np.float64), np.asarray(u_ref, dtype=np.float64)
    num = np.abs(u - u_ref)
    den = np.abs(u_ref)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(num == 0.0, 0.0, num / den)
