"""Typed exceptions of frictionlab, all in one place.

Every error names the offending field (dotted key for scenarios) and its value in one line.
The CLI turns any :class:`FrictionlabError` into that line on stderr and exit code 2.
"""
from __future__ import annotations


class FrictionlabError(Exception):
    """Base class of every error frictionlab raises on purpose."""


class ParameterError(FrictionlabError, ValueError):
    """A model or controller parameter is missing, non-finite or out of range."""


class ConfigError(FrictionlabError, ValueError):
    """A scenario / sweep specification has an unknown key, a wrong type or a bad value."""


class DataError(FrictionlabError, ValueError):
    """A measurement file is unreadable, inconsistent or lacks a signal."""


class PluginError(FrictionlabError, RuntimeError):
    """A user's controller or friction model failed in its own code: on import, in ``__init__``
    or ``define``, or its definition could not be compiled or evaluated.

    The message is one line naming the user's file, line and function and the original error
    (``ctl.py:14 in define: KeyError: 'missing'``); the original exception is ``__cause__``
    (the CLI shows its traceback with ``--debug`` or ``FRICTIONLAB_DEBUG=1``).

    Attributes
    ----------
    file : str
        The user's file (full path), or ``""`` when unknown.
    line : int
        Line number in it (0 when unknown).
    where : str
        The function (``"define"``, ``"__init__"``, ``"import"``…).
    error : BaseException or None
        The original exception.
    """

    def __init__(self, message: str, file: str = "", line: int = 0, where: str = "", error=None):
        self.file, self.line, self.where, self.error = str(file), int(line), where, error
        super().__init__(message)


class DivergenceError(FrictionlabError, RuntimeError):
    """A simulation produced a non-finite or exploding state.

    Attributes
    ----------
    t : float
        Time (s) of the last step at which the state was still valid.
    step : int
        Index of the step that failed.
    channel : str
        Name of the state that became non-finite / exceeded the bound.
    value : float
        Its value.
    """

    def __init__(self, t: float, step: int, channel: str, value: float, state: dict | None = None):
        self.t, self.step, self.channel, self.value = float(t), int(step), channel, float(value)
        self.state = dict(state or {})
        shown = ", ".join(f"{k}={v:.4g}" for k, v in list(self.state.items())[:6])
        super().__init__(
            f"simulation diverged at t={self.t:.6g} s (step {self.step}): {channel}={self.value:.4g}"
            + (f" [{shown}]" if shown else "")
        )


class SolverError(FrictionlabError, RuntimeError):
    """The integrator could not continue although the state is finite: step-size underflow,
    an exhausted step budget, or a Newton iteration that never converges.

    Unlike :class:`DivergenceError` (the *solution* blew up) this says the *method* failed;
    the message names the likely cause and the remedy (e.g. ``simulation.step = "fixed"``
    for discontinuous sgn control on the adaptive stepper).

    Attributes
    ----------
    t : float
        Time (s) reached.
    step : int
        Accepted steps so far.
    reason : str
        ``"step size underflow"``, ``"step budget exhausted"`` …
    """

    def __init__(self, t: float, step: int, reason: str, hint: str = ""):
        self.t, self.step, self.reason, self.hint = float(t), int(step), reason, hint
        super().__init__(f"solver failed at t={self.t:.6g} s (step {self.step}): {reason}"
                         + (f" — {hint}" if hint else ""))


class RunawayError(SolverError):
    """A run stopped while stepping because its steps, projected to the horizon at the pace of its
    last steps, exceed the run's allowance (the step budget, or the steps of the refusal time):
    it would run for hours or end in an exhausted step budget after minutes.  ``force=True``
    (``--force``) lifts the projection.  Besides :class:`SolverError`'s attributes it has:

    Attributes
    ----------
    projected_steps : float
        Steps projected to the horizon.
    projected_seconds : float
        Their wall time at the run's measured pace (s).
    step_size : float
        Mean step over the last window (s).
    state : dict
        State name → value where the run stopped.
    """

    def __init__(self, t: float, step: int, reason: str, hint: str = "", *, projected_steps: float = 0.0,
                 projected_seconds: float = 0.0, step_size: float = 0.0, state: dict | None = None):
        self.projected_steps, self.projected_seconds = float(projected_steps), float(projected_seconds)
        self.step_size, self.state = float(step_size), dict(state or {})
        super().__init__(t, step, reason, hint)


def reason(exc: BaseException, limit: int = 160) -> str:
    """``"TypeName: first line of the message"`` of an exception, at most ``limit`` characters —
    the cause a one-line error quotes from a library (scipy, numpy, pandas, the user's code)."""
    text = str(exc)
    return f"{type(exc).__name__}: {text.splitlines()[0] if text else ''}"[:limit]


def short(v, limit: int = 60) -> str:
    """A short, plain repr of a configuration value for messages.

    numpy scalars print as plain numbers, arrays and long lists by their shape/length and
    first items, long strings cut with an ellipsis.
    """
    try:
        import numpy as np
    except ImportError:  # pragma: no cover - numpy is a dependency
        np = None
    if np is not None:
        if isinstance(v, np.ndarray):
            if v.ndim == 0:
                return short(v.item(), limit)
            if v.size <= 6:
                return "array(" + short(v.tolist(), limit) + ")"
            return f"array of shape {tuple(v.shape)}"
        if isinstance(v, np.generic):
            return short(v.item(), limit)
    if isinstance(v, (list, tuple)):
        parts, n = [], 0
        for x in v:
            s = short(x, limit)
            n += len(s) + 2
            if n > limit:
                break
            parts.append(s)
        open_, close = ("[", "]") if isinstance(v, list) else ("(", ")")
        if len(parts) < len(v):
            return f"{open_}{', '.join(parts)}{', ' if parts else ''}… ({len(v)} items){close}"
        return f"{open_}{', '.join(parts)}{close}"
    if isinstance(v, dict):
        s = "{" + ", ".join(f"{short(k, 20)}: {short(x, 20)}" for k, x in list(v.items())[:4]) \
            + (", …" if len(v) > 4 else "") + "}"
        return s if len(s) <= limit + 20 else f"a table of {len(v)} keys"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int) and not isinstance(v, bool):
        s = str(v) if abs(v) < 10 ** 30 else f"an integer of {len(str(abs(v)))} digits"
        return s
    s = repr(v)
    return s if len(s) <= limit else s[: limit - 1] + "…'"


def check_finite(name: str, value, error=ParameterError) -> float:
    """Return ``float(value)`` or raise ``error`` naming ``name`` if it is not a finite number.

    numpy scalars and 0-d arrays count as numbers; bools, strings, lists and arrays do not.
    """
    item = getattr(value, "item", None)
    if callable(item) and getattr(value, "ndim", None) == 0:
        value = value.item()
    if isinstance(value, bool) or isinstance(value, (str, bytes, list, tuple, dict)) or hasattr(value, "__len__"):
        raise error(f"{name} must be a number, got {short(value)}")
    try:
        v = float(value)
    except OverflowError:
        raise error(f"{name} = {short(value)} is too large for a float") from None
    except (TypeError, ValueError):
        raise error(f"{name} must be a number, got {short(value)}") from None
    if v != v or v in (float("inf"), float("-inf")):
        raise error(f"{name} must be a finite number, got {short(value)}")
    return v


def check_positive(name: str, value, error=ParameterError) -> float:
    v = check_finite(name, value, error)
    if v <= 0:
        raise error(f"{name} must be > 0, got {short(value)}")
    return v


def check_nonneg(name: str, value, error=ParameterError) -> float:
    v = check_finite(name, value, error)
    if v < 0:
        raise error(f"{name} must be >= 0, got {short(value)}")
    return v
