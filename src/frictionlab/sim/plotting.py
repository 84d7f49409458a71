"""Figures of one run: position, tracking error, control, friction force and estimates vs time.

Drawn on a bare :class:`matplotlib.figure.Figure` with the Agg canvas (no pyplot, no global
state); every axis label carries its unit.  Used by :meth:`frictionlab.Result.plot`,
``frictionlab plot RUN.npz|RUN_DIR`` and ``frictionlab run … --plot``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigError

#: panel label of the built-in channels (the unit is added from the result's units)
NAMES = {"x": "position x", "xd": "desired x_d", "v": "velocity ẋ", "vd": "desired ẋ_d", "ad": "desired ẍ_d",
         "e": "tracking error e = x − x_d", "ed": "velocity error ė", "r": "filtered error r = ė + λe",
         "u": "control u", "F": "friction force F", "z": "bristle state z", "W_norm": "‖W‖",
         "x_meas": "measured x_m", "v_est": "velocity estimate v̂", "u_cmd": "command u_cmd", "d": "disturbance d"}
#: the sampled loop's channels besides the states (frictionlab.sim.sampled): drawn with x, u and d,
#: not as estimates
SAMPLED = ("x_meas", "v_est", "u_cmd", "d")
MAX_ESTIMATE_PANELS = 6
#: the y label of a panel of several channels, by its first channel
_PANEL = {"x": "position", "u": "control"}


def _estimate_channels(res) -> list[str]:
    """Controller states and derived channels (observers, parameter estimates, ‖W‖), without the
    single NN weights W_i (shown through ‖W‖)."""
    fixed = set(NAMES) - {"W_norm"}
    out = [c for c in res.channels if c not in fixed and not (c.startswith("W_") and c[2:].isdigit())]
    return out


def default_panels(res) -> list[list[str]]:
    """Position (x with x_d), error, control (u, and the sampled loop's u_cmd before the drive's
    limiter), friction force, disturbance, then one panel per estimate; a panel whose channels are
    all zero (no disturbance, say) is left out."""
    panels = [["x", "xd"], ["e"], ["u", "u_cmd"], ["F"], ["d"]]
    panels += [[c] for c in _estimate_channels(res)[:MAX_ESTIMATE_PANELS]]
    panels = [[c for c in p if c in res] for p in panels]
    return [p for p in panels if p and any(np.any(np.asarray(res[c]) != 0.0) for c in p)]


def figure(res, channels=None, title: str | None = None):
    """A :class:`~matplotlib.figure.Figure` of ``res``: one panel per channel (``channels``) or the
    default panels (:func:`default_panels`), time on the shared x axis, units on every y axis."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if channels is None:
        panels = default_panels(res)
    else:
        if isinstance(channels, str):
            channels = [c.strip() for c in channels.split(",") if c.strip()]
        if not channels:
            raise ConfigError("--channels needs at least one channel name")
        unknown = [c for c in channels if c not in res or c == "t"]
        if unknown:
            raise ConfigError(f"unknown channel {unknown[0]!r}; channels: {', '.join(res.channels)}")
        panels = [[c] for c in channels]
    units = res.units
    n = len(panels)
    fig = Figure(figsize=(8.0, 1.6 + 1.55 * n), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    t = np.asarray(res.t)
    for ax, panel in zip(axes, panels):
        for j, c in enumerate(panel):
            ax.plot(t, res[c], lw=1.0 if j == 0 else 0.9, ls="-" if j == 0 else "--",
                    label=NAMES.get(c, c) if len(panel) > 1 else None)
        c0 = panel[0]
        unit = units.get(c0, "")
        label = NAMES.get(c0, c0) if len(panel) == 1 else _PANEL.get(c0, NAMES.get(c0, c0).split(" ")[0])
        ax.set_ylabel(f"{label} ({unit or '–'})", fontsize="small")
        if len(panel) > 1:
            ax.legend(fontsize="x-small", loc="upper right", framealpha=0.7)
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
    axes[-1].set_xlabel("time t (s)")
    info = res.info or {}
    fig.suptitle(title or f"{info.get('scenario', 'run')} — {info.get('controller', '')} on "
                          f"{info.get('friction', '')} friction", fontsize="medium")
    return fig


#: the figure formats a plot is written in
FORMATS = ("png", "svg", "pdf")


def figure_path(path, fmt: str | None = None) -> Path:
    """``path`` in the figure format ``fmt`` (png, svg, pdf): the suffix is added when ``path`` has
    none; a different figure suffix is a ConfigError.  Without ``fmt``, the suffix decides."""
    path = Path(path)
    suffix = path.suffix.lower().lstrip(".")
    if fmt is not None:
        if fmt not in FORMATS:
            raise ConfigError(f"unknown figure format {fmt!r}; use {', '.join(FORMATS)}")
        if suffix in FORMATS and suffix != fmt:
            raise ConfigError(f"{path}: its suffix .{suffix} is not the format {fmt!r} asked for")
        return path if suffix == fmt else path.with_name(path.name + "." + fmt)
    if suffix not in FORMATS:
        raise ConfigError(f"{path}: unknown figure format {path.suffix!r}; use .png, .pdf or .svg")
    return path


def save_plot(res, path, channels=None, title=None, dpi: int = 110, fmt: str | None = None) -> Path:
    """Draw :func:`figure` and write it to ``path`` (.png, .pdf or .svg, or the format ``fmt``:
    :func:`figure_path`); returns the path."""
    path = figure_path(path, fmt)
    fig = figure(res, channels, title)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot write the figure ({exc.strerror or exc})") from None
    return path
