"""Validation helpers for data-driven configuration (scenarios, sweeps).

Every failure is a :class:`~frictionlab.errors.ConfigError` naming the dotted key and the value
in one short line.  Unknown keys are errors — never silently ignored.  This is the one layer
every configuration value passes through (scenario sections, overrides, the parameters and
options of friction models and controllers, sweep specs), so a wrong *type* is caught here
whatever the key:

* a number: an ``int``/``float`` or a numpy scalar (or 0-d array) — not a bool, a string, a list
  or a table; finite; representable as a float (``10**400`` is not); an integer option must fit
  an int64;
* ``None`` (Python only — TOML has no null) is never a silent default: leave the key out instead;
* a list of numbers is a flat list (or 1-D array): a matrix where a vector is expected is an error;
* keys are strings.

Values shown in messages are shortened (:func:`short`): no 1 MB line for a long list, no
``np.float64(...)`` reprs.
"""
from __future__ import annotations

import math
import numbers

from .errors import ConfigError, FrictionlabError, reason, short

#: largest integer an integer option may take (int64)
INT64_MAX = 2 ** 63 - 1

#: set by :mod:`frictionlab.docs` to record every key the validation reads (the key reference
#: is generated from these calls, so it cannot drift from the code)
RECORDER = None


def finite_float(key: str, num) -> float:
    """``float(num)`` for the value of ``key`` (a dotted key, or ``grid.name[i]``), refusing a number
    too large for a float and a non-finite one with one line naming the key (ConfigError)."""
    try:
        f = float(num)
    except OverflowError:
        raise ConfigError(f"{key} = {short(num)} is too large for a float") from None
    if not math.isfinite(f):
        raise ConfigError(f"{key} must be finite, got {short(num)}")
    return f


def kind_of(v) -> str:
    """A plain-words name of a value's type (``a list``, ``a table``, ``a string``…)."""
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, (list, tuple)):
        return "a list"
    if isinstance(v, str):
        return "a string"
    if v is None:
        return "None"
    return type(v).__name__


def plain(value, key: str = "value"):
    """Convert a Python configuration value to plain TOML-like data, or raise ConfigError.

    numpy scalars → ``int``/``float``/``bool``; 0-d arrays → their item; 1-D arrays → lists;
    tuples → lists; tables keep string keys only.  ``None``, 2-D arrays and other objects are
    errors naming ``key``.
    """
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if np is not None:
        if isinstance(value, np.ndarray):
            if value.ndim == 0:
                value = value.item()
            elif value.ndim == 1:
                value = value.tolist()
            else:
                raise ConfigError(f"{key} must be a number or a flat list, got an array of shape {tuple(value.shape)}")
        elif isinstance(value, np.generic):
            value = value.item()
    if value is None:
        raise ConfigError(f"{key} = None: give a value or leave the key out (None is never a default)")
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [plain(x, f"{key}[{i}]") for i, x in enumerate(value)]
    if isinstance(value, dict):
        out = {}
        for k, x in value.items():
            if not isinstance(k, str):
                raise ConfigError(f"{key}: keys must be strings, got {short(k)}")
            out[k] = plain(x, f"{key}.{k}")
        return out
    if isinstance(value, numbers.Real):  # fractions, decimals …
        return float(value)
    raise ConfigError(f"{key} must be a number, string, boolean, list or table, got a {type(value).__name__}")


def _number_value(v):
    """``v`` as a Python int/float if it is a real number (not a bool), else None."""
    try:
        import numpy as np

        if isinstance(v, np.ndarray) and v.ndim == 0:
            v = v.item()
        elif isinstance(v, np.generic):
            v = v.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return v


class Section:
    """Read a config section key by key, validating each, then reject the keys left over."""

    def __init__(self, name: str, data: dict | None):
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise ConfigError(f"[{name}] must be a table of key = value, got {kind_of(data)}: {short(data)}")
        for k in data:
            if not isinstance(k, str):
                raise ConfigError(f"[{name}]: keys must be strings, got {short(k)}")
        self.name, self.data, self.used = name, data, set()
        self.read = set()  # keys read through a validating accessor (the rest of ``used`` were read raw)

    def key(self, k: str) -> str:
        return f"{self.name}.{k}"

    def _record(self, k, kind, default, **rules):
        if RECORDER is not None:
            RECORDER(self.name, k, kind, default, rules)

    def _get(self, k, default, required):
        self.used.add(k)
        self.read.add(k)
        if k in self.data:
            v = self.data[k]
            if v is None:
                raise ConfigError(f"{self.key(k)} = None: give a value or leave the key out")
            return v, True
        if required:
            raise ConfigError(f"{self.key(k)} is required but missing")
        return default, False

    def number(self, k, default=None, *, required=False, positive=False, nonneg=False,
               lo=None, hi=None, integer=False):
        self._record(k, "integer" if integer else "number", default, required=required, positive=positive,
                     nonneg=nonneg, lo=lo, hi=hi)
        v, given = self._get(k, default, required)
        if v is None:
            return None
        num = _number_value(v)
        if num is None:
            raise ConfigError(f"{self.key(k)} must be a number, got {kind_of(v)}: {short(v)}")
        f = finite_float(self.key(k), num)
        if integer:
            if not f.is_integer():
                raise ConfigError(f"{self.key(k)} must be an integer, got {short(num)}")
            iv = int(num) if isinstance(num, int) else int(f)
            if abs(iv) > INT64_MAX:
                raise ConfigError(f"{self.key(k)} = {short(num)} does not fit a 64-bit integer")
            v = iv
        else:
            v = f
        if positive and v <= 0:
            raise ConfigError(f"{self.key(k)} must be > 0, got {short(v)}")
        if nonneg and v < 0:
            raise ConfigError(f"{self.key(k)} must be >= 0, got {short(v)}")
        if lo is not None and v < lo:
            raise ConfigError(f"{self.key(k)} must be >= {lo:g}, got {short(v)}")
        if hi is not None and v > hi:
            raise ConfigError(f"{self.key(k)} must be <= {hi:g}, got {short(v)}")
        return v

    def choice(self, k, choices, default=None, *, required=False):
        self._record(k, "choice", default, choices=sorted(choices, key=str), required=required)
        v, _ = self._get(k, default, required)
        try:
            ok = v in choices
        except TypeError:  # unhashable: a list or a table
            ok = False
        if not ok:
            raise ConfigError(f"{self.key(k)} must be one of {sorted(choices, key=str)}, got {short(v)}")
        return v

    def string(self, k, default=None, *, required=False):
        self._record(k, "string", default, required=required)
        v, _ = self._get(k, default, required)
        if v is not None and not isinstance(v, str):
            raise ConfigError(f"{self.key(k)} must be a string, got {kind_of(v)}: {short(v)}")
        return v

    def boolean(self, k, default=False):
        self._record(k, "boolean", default)
        v, _ = self._get(k, default, False)
        try:
            import numpy as np

            if isinstance(v, np.bool_):
                v = bool(v)
        except ImportError:  # pragma: no cover
            pass
        if not isinstance(v, bool):
            raise ConfigError(f"{self.key(k)} must be true or false, got {short(v)}")
        return v

    def _sequence(self, k, v):
        try:
            import numpy as np

            if isinstance(v, np.ndarray):
                if v.ndim != 1:
                    raise ConfigError(f"{self.key(k)} must be a flat list (a vector), got an array of shape "
                                      f"{tuple(v.shape)}")
                v = v.tolist()
        except ImportError:  # pragma: no cover
            pass
        return v

    def numbers(self, k, default=None, *, required=False, min_len=1):
        self._record(k, "numbers", default, required=required, min_len=min_len)
        v, _ = self._get(k, default, required)
        if v is None:
            return None
        v = self._sequence(k, v)
        if not isinstance(v, (list, tuple)):
            raise ConfigError(f"{self.key(k)} must be a list of numbers, got {kind_of(v)}: {short(v)}")
        if any(isinstance(x, (list, tuple, dict)) or (hasattr(x, "ndim") and getattr(x, "ndim", 0) > 0) for x in v):
            raise ConfigError(f"{self.key(k)} must be a flat list of numbers (a vector), got a nested list "
                              f"(a matrix?): {short(v)}")
        if len(v) < min_len:
            raise ConfigError(f"{self.key(k)} must be a list of >= {min_len} numbers, got {short(v)}")
        out = []
        for i, x in enumerate(v):
            num = _number_value(x)
            try:
                f = float(num) if num is not None else math.nan
            except OverflowError:
                f = math.inf
            if num is None or not math.isfinite(f):
                raise ConfigError(f"{self.key(k)}[{i}] must be a finite number, got {short(x)}")
            out.append(f)
        return out

    def strings(self, k, default=None, *, required=False):
        self._record(k, "strings", default, required=required)
        v, _ = self._get(k, default, required)
        if v is None:
            return None
        v = self._sequence(k, v)
        if not isinstance(v, (list, tuple)) or not all(isinstance(s, str) for s in v):
            raise ConfigError(f"{self.key(k)} must be a list of strings, got {short(v)}")
        return list(v)

    def done(self):
        extra = sorted(set(self.data) - self.used)
        if extra:
            raise ConfigError(f"unknown key {self.key(extra[0])} = {short(self.data[extra[0]])}")


def read_toml(path, what: str = "file") -> dict:
    """Parse the TOML file ``path``; any reason it is not one is a single ConfigError line.

    A missing file, a folder, a file without read permission, bytes that are not UTF-8 (a binary
    or Latin-1 file — TOML is UTF-8) and invalid TOML each say so, naming the path.
    """
    import tomllib
    from pathlib import Path

    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"{what} not found: {p}") from None
    except IsADirectoryError:
        raise ConfigError(f"{what} {p} is a folder, not a TOML file") from None
    except PermissionError:
        raise ConfigError(f"{what} {p}: permission denied") from None
    except OSError as exc:
        raise ConfigError(f"{what} {p}: cannot read ({exc.strerror or exc})") from None
    if b"\x00" in raw[:8192]:
        raise ConfigError(f"{what} {p} is a binary file, not TOML text")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ConfigError(f"{what} {p}: not UTF-8 text (byte 0x{raw[exc.start]:02x} on line {line}; TOML files "
                          f"must be UTF-8 — re-save it as UTF-8)") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: invalid TOML ({exc})") from None


def guarded(section: Section, what: str, build):
    """Run ``build()`` (a model's or controller's ``define``) and turn any unexpected exception
    into one ConfigError line naming the key.

    Values a definition reads without a validating accessor (``b.option(..., kind="any")``) are
    checked by its own code; if that code fails on a value of the wrong type (a number where a
    list is expected …) the error names the key(s) read that way, with the value.
    """
    try:
        return build()
    except FrictionlabError:
        raise
    except RecursionError:
        raise ConfigError(f"[{section.name}]: the definition recursed without end") from None
    except Exception as exc:  # noqa: BLE001 - a definition's failure on a bad value is a config error
        raw = [k for k in section.used if k not in section.read and k in section.data]
        msg = reason(exc, 120)
        if raw:
            k = sorted(raw)[0]
            raise ConfigError(f"{section.key(k)} = {short(section.data[k])} is not valid here ({msg})") from None
        name = section.data.get(what.split(".")[1], "")
        raise ConfigError(f"{what} = {short(name)}: building the definition failed ({msg})") from None
