"""Reading measurement files: every numeric variable of a ``.mat`` file or column of a CSV, and
product expressions over them (``"gtau*vir"``).

The lowest layer of the data path (numpy; scipy.io and pandas imported only when a file of that
format is read): identification (:mod:`frictionlab.identify.data`) and ``file`` trajectories
(:mod:`frictionlab.trajectories`) read through it, and a file problem is one
:class:`~frictionlab.errors.DataError` line naming the file.
"""
from __future__ import annotations

from pathlib import Path
import re

import numpy as np

from .errors import DataError, reason

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def _read_mat(path: Path) -> dict[str, np.ndarray]:
    import scipy.io

    try:
        raw = scipy.io.loadmat(str(path), squeeze_me=False)
    except NotImplementedError:
        raise DataError(f"{path}: MATLAB v7.3 (HDF5) files are not supported; save with -v7") from None
    except Exception as exc:  # scipy raises ValueError, TypeError, OSError... on corrupt files
        raise DataError(f"{path}: cannot read MAT file ({reason(exc, 1000)})") from None
    out = {}
    for k, v in raw.items():
        if k.startswith("__"):
            continue
        a = np.asarray(v)
        if a.dtype.kind in "biuf":
            a = a.astype(float)
            # a vector (N, 1 x N, N x 1) or a scalar is flattened; a matrix stays one, and is an error
            # if a signal uses it (never silently read column after column)
            out[k] = a.ravel() if sum(d > 1 for d in a.shape) <= 1 else a
    if not out:
        raise DataError(f"{path}: MAT file holds no numeric variables")
    return out


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    import pandas as pd

    with path.open("rb") as fh:
        head = fh.read(4096)
    if b"\x00" in head:
        raise DataError(f"{path}: cannot read CSV file (binary content, NUL bytes in the first 4 kB)")
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except Exception as exc:  # EmptyDataError, ParserError, UnicodeDecodeError, OSError
        raise DataError(f"{path}: cannot read CSV file ({reason(exc, 1000)})") from None
    if df.shape[1] == 0 or df.shape[0] == 0:
        raise DataError(f"{path}: CSV file has no data rows")
    out = {}
    for c in df.columns:
        col = pd.to_numeric(df[c], errors="coerce")
        bad = col.isna() & df[c].notna()
        if bad.any():
            out[str(c).strip()] = None  # non-numeric: reported only if the mapping uses it
            continue
        out[str(c).strip()] = col.to_numpy(dtype=float)
    return out


def read_variables(path) -> dict[str, np.ndarray]:
    """Read every numeric variable (``.mat``) or column (``.csv``, ``.txt``) of a file.

    Parameters
    ----------
    path : str or Path
        File name; the format follows the suffix.

    Returns
    -------
    dict of str to ndarray
        Flattened float arrays (CSV columns holding text map to ``None``).
    """
    path = Path(path)
    if path.is_dir():
        raise DataError(f"{path} is a folder, not a measurement file (.mat or .csv)")
    if not path.is_file():
        raise DataError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".mat":
        return _read_mat(path)
    if suffix in (".csv", ".txt"):
        return _read_csv(path)
    raise DataError(f"{path}: unknown data format {suffix!r} (expected .mat or .csv)")


def evaluate(expr: str, variables: dict, source: str = "<memory>") -> np.ndarray:
    """Evaluate a product expression such as ``"gtau*vir"`` over the variables of a file.

    Parameters
    ----------
    expr : str
        Factors separated by ``*``; each a variable name or a number, optionally negated.
    variables : dict of str to ndarray
        As returned by :func:`read_variables`.
    source : str
        File name for messages.

    Returns
    -------
    ndarray
        The product (scalars broadcast over vectors).
    """
    if not isinstance(expr, str) or not expr.strip():
        raise DataError(f"{source}: empty signal expression {expr!r}")
    out = None
    for raw in expr.split("*"):
        f = raw.strip()
        sign = 1.0
        while f.startswith("-"):
            sign, f = -sign, f[1:].strip()
        try:
            val = np.array([float(f)])
        except ValueError:
            if not _NAME.match(f):
                raise DataError(f"{source}: cannot parse factor {raw.strip()!r} of expression {expr!r}") from None
            if f not in variables:
                raise DataError(f"{source}: missing signal {f!r} (have: {', '.join(sorted(variables))})")
            val = variables[f]
            if val is None:
                raise DataError(f"{source}: column {f!r} is not numeric")
            if np.ndim(val) > 1:
                raise DataError(f"{source}: {f!r} is a {'×'.join(map(str, np.shape(val)))} matrix, not a signal "
                                f"(a vector of samples); save the one column you mean as its own variable")
        val = sign * val
        if out is None:
            out = val
        else:
            if out.size != val.size and 1 not in (out.size, val.size):
                raise DataError(f"{source}: factors of {expr!r} have mismatched lengths {out.size} and {val.size}")
            out = out * val
    return np.asarray(out, dtype=float).ravel()
