"""Simulation results: named channels on the output grid, metrics, DataFrame, save/load."""
from __future__ import annotations

import base64
import html
import io
import json
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError, DataError, DivergenceError, short
from ..outpath import check_output
from ..trajectories import desired_grid
from .metrics import METRIC_UNITS, compute_metrics
from .verdict import DEFAULTS as VERDICT_DEFAULTS, force_need, verdict
from .plotting import figure, save_plot

#: units of the channels every result carries (friction and controller states add theirs in
#: ``Result.info["units"]``)
CHANNEL_UNITS = {"x": "m", "v": "m/s", "xd": "m", "vd": "m/s", "ad": "m/s²", "e": "m", "ed": "m/s", "r": "m/s",
                 "u": "N", "F": "N", "x_meas": "m", "v_est": "m/s", "u_cmd": "N", "d": "N"}


@dataclass
class Result:
    """Output of :func:`frictionlab.simulate`.

    Attributes
    ----------
    t : ndarray
        Output times, s.
    channels : dict of str -> ndarray
        ``x`` (m), ``v`` (m/s), ``z`` (m), ``xd``, ``vd``, ``e`` (m), ``ed``, ``r`` (m/s), ``u`` (N),
        ``F`` (N, friction force) and every controller state by name (``zhat0``, ``m_hat`` …).
    metrics : dict of str -> float
        See :func:`frictionlab.sim.metrics.compute_metrics`; their units are :attr:`metric_units`.
    info : dict
        Scenario name, solver, loop, step settings, compile time, ``status`` and
        ``status_message`` (the verdict, :attr:`status`).

    Notes
    -----
    ``repr(res)`` is one line (scenario, horizon, final-window rms error); in a notebook the result
    shows as its metrics table with units and a small plot of the tracking error
    (:meth:`_repr_html_`).
    """

    t: np.ndarray
    channels: dict
    metrics: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        if not isinstance(name, str):
            raise ConfigError(f"a channel is named by a string, got {type(name).__name__}; channels: t, "
                              f"{', '.join(self.channels)}")
        if name == "t":
            return self.t
        try:
            return self.channels[name]
        except KeyError:
            raise ConfigError(f"unknown channel {name!r}; channels: {', '.join(self.channels)}") from None

    def __contains__(self, name):
        return name == "t" or name in self.channels

    @property
    def names(self) -> list[str]:
        return ["t", *self.channels]

    @property
    def status(self) -> str:
        """The run's verdict, ``ok``, ``unbounded`` or ``saturated`` (:mod:`frictionlab.sim.verdict`);
        ``info["status_message"]`` says why when it is not ``ok``."""
        return self.info.get("status", "ok")

    def to_dataframe(self):
        import pandas as pd

        return pd.DataFrame({"t": self.t, **self.channels})

    @property
    def units(self) -> dict:
        """Channel name → SI unit (``""`` when dimensionless or unknown)."""
        known = {**CHANNEL_UNITS, **{k: u for k, u in (self.info.get("units") or {}).items() if u}}
        return {c: known.get(c, "") for c in self.names if c != "t"}

    @property
    def metric_units(self) -> dict:
        """Metric name → SI unit (``""`` for counts such as ``steps``), in the order of :attr:`metrics`."""
        return {k: METRIC_UNITS.get(k, "") for k in self.metrics}

    def _title(self) -> str:
        i = self.info or {}
        where = f"{i.get('controller', '?')} on {i.get('friction', '?')} friction"
        how = ", ".join(str(i[k]) for k in ("solver", "loop") if i.get(k))
        return f"{i.get('scenario', 'run')}: {where}" + (f" ({how})" if how else "")

    def __repr__(self) -> str:
        span = f"t = {self.t[0]:g}…{self.t[-1]:g} s, {self.t.size} samples" if self.t.size else "no samples"
        rms = self.metrics.get("rms_e_final")
        tail = f", rms_e_final = {rms:.4g} m" if isinstance(rms, (int, float)) else ""
        tail += f", status {self.status}" if self.status != "ok" else ""
        return f"<Result {self._title()}; {span}, {len(self.channels)} channels{tail}>"

    def _repr_html_(self) -> str:
        """The notebook view: title, a metrics table with units and a small plot of e(t) (PNG, inline)."""
        rows = "".join(f"<tr><td><code>{html.escape(k)}</code></td><td style='text-align:right'>{_cell(v)}</td>"
                       f"<td>{html.escape(u) or '–'}</td></tr>" for k, u in self.metric_units.items()
                       for v in (self.metrics[k],))
        img = ""
        if self.t.size > 1 and "e" in self.channels:
            img = (f"<img alt='tracking error e(t)' style='max-width:100%' "
                   f"src='data:image/png;base64,{_error_png(self.t, self.channels['e'])}'>")
        return (f"<div class='frictionlab-result'><p><strong>Result</strong> {html.escape(self._title())}, "
                f"t = {self.t[0]:g}…{self.t[-1]:g} s</p>{img}<table><tr><th>metric</th><th>value</th>"
                f"<th>unit</th></tr>{rows}</table></div>")

    def plot(self, channels=None, path=None, title: str | None = None):
        """Plot the run: position, tracking error, control, friction force and the estimates vs
        time (units on every axis), or one panel per name in ``channels`` (``"x,e,u"`` or a list).

        Returns the :class:`matplotlib.figure.Figure`; with ``path`` (.png/.pdf/.svg) also saves it.
        """
        if path is not None:
            save_plot(self, path, channels, title)
        return figure(self, channels, title)

    def save(self, path) -> Path:
        """Save as NPZ (channels + JSON metadata); returns the file written (``.npz`` added to a
        name without suffix; another suffix is a ConfigError — numpy would append ``.npz`` to it)."""
        path = Path(path)
        check_output(path, "file", "Result.save path", None if path.suffix == "" else (".npz",))
        meta = json.dumps({"metrics": self.metrics, "info": self.info}, default=_json_default)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            np.savez_compressed(path, t=self.t, __meta__=np.array(meta), **self.channels)
        except OSError as exc:
            raise ConfigError(f"{path}: cannot write the result ({exc.strerror or exc})") from None
        return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")

    @classmethod
    def load(cls, path) -> "Result":
        """Read a file written by :meth:`save` (a DataError if it is not one: not an .npz
        archive, no ``t`` or metadata, no channel, or a channel whose shape is not that of ``t``)."""
        if not isinstance(path, (str, os.PathLike)):      # open(5) would read (and close) fd 5
            raise DataError(f"Result.load: a path to a .npz file, got {short(path)}")
        try:
            with open(path, "rb") as f:
                magic = f.read(4)
        except OSError as exc:
            raise DataError(f"{path}: cannot read ({exc.strerror or exc})") from None
        if magic != b"PK\x03\x04":
            raise DataError(f"{path}: not a frictionlab result file (not an .npz archive; a run is saved by "
                            "`frictionlab run NAME --out DIR` or Result.save)")
        try:
            with np.load(path, allow_pickle=False) as d:
                meta = json.loads(str(d["__meta__"]))
                ch = {k: d[k] for k in d.files if k not in ("t", "__meta__")}
                t = d["t"]
                metrics, info = meta["metrics"], meta["info"]
        except (OSError, KeyError, ValueError, EOFError, TypeError, zipfile.BadZipFile) as exc:
            raise DataError(f"{path}: not a frictionlab result file ({exc})") from None
        _check_channels(path, t, ch)
        return cls(t=t, channels=ch, metrics=metrics, info=info)


def _cell(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else html.escape(str(v))


def _error_png(t, e) -> str:
    """A 5 × 1.6 in plot of the tracking error (m) against time (s), base64 PNG."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0, 1.6), dpi=80, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot(t, e, lw=0.8)
    ax.set_xlabel("time t (s)", fontsize="small")
    ax.set_ylabel("e (m)", fontsize="small")
    ax.tick_params(labelsize="x-small")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
    ax.grid(alpha=0.3)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    try:
        return float(o)
    except (TypeError, ValueError):
        return str(o)


def _check_channels(path, t, channels: dict) -> None:
    """DataError unless ``t`` is a non-empty 1-d numeric array and every channel a numeric array
    with one row per time (a damaged or foreign .npz)."""
    if t.ndim != 1 or t.size == 0 or not np.issubdtype(t.dtype, np.number):
        raise DataError(f"{path}: not a frictionlab result file ('t' has shape {t.shape}, dtype {t.dtype}; "
                        "expected the times of the samples)")
    if not channels:
        raise DataError(f"{path}: the result has no channels besides 't' — nothing to plot")
    for k, v in channels.items():
        if v.ndim == 0 or v.shape[0] != t.size or not np.issubdtype(v.dtype, np.number):
            raise DataError(f"{path}: channel {k!r} has shape {v.shape} ({v.dtype}), 't' has {t.shape}: "
                            "not a frictionlab result file (damaged?)")


def load_run(path) -> Result:
    """A saved run: ``RUN.npz`` or a folder written by ``frictionlab run … --out DIR`` (one .npz)."""
    p = Path(path)
    if p.is_dir():
        found = sorted(p.glob("*.npz"))
        if not found:
            raise DataError(f"{p}: no run file (*.npz) in this folder; write one with `frictionlab run NAME --out {p}`")
        if len(found) > 1:
            raise DataError(f"{p} holds {len(found)} runs ({', '.join(f.name for f in found[:4])}"
                            f"{', …' if len(found) > 4 else ''}); give one .npz file")
        p = found[0]
    elif not p.exists():
        raise DataError(f"{p}: no such run file or folder")
    return Result.load(p)


def error_filter(controller) -> float | None:
    """λ (1/s) of the controller's filtered error r = ė + λe (3.4) — the value of the expression
    it passed to ``b.errors(λ)`` — or None when its law does not filter the error."""
    lam = controller.extras.get("lambda")
    if lam is None:
        return None
    values = dict(zip(controller.param_symbols, controller.param_values))
    if lam in values:
        return float(values[lam])
    return float(lam.subs(values)) if getattr(lam, "free_symbols", None) else float(lam)


def controller_params(d) -> dict:
    """Human-readable parameter values and options of a definition (for reports)."""
    out = {p.name: (p.value[0] if not p.is_vector else len(p.value)) for p in d.params if p.configurable}
    out.update({k: o.value for k, o in d.options.items() if o.value is not None})
    out.update({k: v for k, v in d.info.items() if isinstance(v, (int, float, str))})
    return out


def _metrics_verdict(setup, t, e, xd, U, tv_u, window):
    """The metrics (:func:`~frictionlab.sim.metrics.compute_metrics`) and the verdict of a run."""
    metrics = compute_metrics(t, e, U, final_window=window, tv_u=tv_u)
    status, why = verdict(t, e, xd, U, setup.chain["u_max"], window,
                          **{k: setup.sim.get(k, v) for k, v in VERDICT_DEFAULTS.items()})
    return metrics, status, why


#: the last desired trajectory :func:`run_metrics` evaluated: (kind, tp bytes, t bytes) → read-only array
_DESIRED: dict = {}


def _desired_once(kind, tp, t) -> np.ndarray:
    """:func:`~frictionlab.trajectories.desired_grid` of ``(kind, tp, t)``, kept for the next run
    on the same trajectory and grid (every run of a sweep that varies no trajectory key): the
    same array, bit for bit, without evaluating the trajectory at every output point again.
    Read-only: its users only subtract it."""
    key = (int(kind), np.asarray(tp, dtype=np.float64).tobytes(), t.tobytes())
    D = _DESIRED.get(key)
    if D is None:
        D = desired_grid(kind, tp, t)
        D.flags.writeable = False
        _DESIRED.clear()
        _DESIRED[key] = D
    return D


def run_metrics(setup, t, Y, U, FF, tv_u=None, extra=None) -> tuple[dict, str, str]:
    """``(metrics, status, status_message)`` of a run, as :func:`make_result` gives them, without
    building its channels (a sweep keeps only these): the same arrays reach the same functions,
    so the numbers are the same bit for bit.  A run with a non-finite value, or whose controller
    derives channels of its own, goes through :func:`make_result` (which raises the same
    DivergenceError naming the channel)."""
    arrays = (Y, U, FF, *((extra or {}).values()))
    own = setup.own_channels
    D = None if own else _desired_once(setup.traj_kind, setup.traj_params, np.asarray(t, dtype=np.float64))
    lam = error_filter(setup.controller)
    e = None if D is None else Y[:, 0] - D[:, 0]
    derived = () if D is None else (D, e, Y[:, 1] - D[:, 1]) if lam is None else (D, e, (Y[:, 1] - D[:, 1]) + lam * e)
    if own or not all(np.all(np.isfinite(a)) for a in (*arrays, *derived)):
        res = make_result(setup, t, Y, U, FF, tv_u=tv_u, extra=extra)
        return res.metrics, res.info["status"], res.info["status_message"]
    return _metrics_verdict(setup, t, e, D[:, 0], U, tv_u, setup.sim.get("metric_window", 2.0))


def make_result(setup, t, Y, U, FF, tv_u=None, extra=None) -> Result:
    """The Result of a run of ``setup`` (a validated scenario): the state channels of ``Y``, the
    desired trajectory, e, ė, r (when the controller filters its error, (3.4)), u and F on the
    output grid ``t``, the metrics, units and run information; a non-finite channel is a
    DivergenceError naming it."""
    names = ("x", "v", *setup.friction.state_names, *setup.controller.state_names)
    ch = {nm: Y[:, i].copy() for i, nm in enumerate(names)}
    D = desired_grid(setup.traj_kind, setup.traj_params, np.asarray(t, dtype=np.float64))
    lam = error_filter(setup.controller)
    xd, vd = D[:, 0], D[:, 1]
    e = ch["x"] - xd
    ed = ch["v"] - vd
    ch.update(xd=xd, vd=vd, ad=D[:, 2], e=e, ed=ed)
    if lam is not None:
        ch["r"] = ed + lam * e
    ch.update(u=U.copy(), F=FF.copy())
    if extra is not None:
        ch.update({k: np.asarray(v).copy() for k, v in extra.items()})
    if setup.own_channels:
        ch.update(setup.controller_obj.channels(ch, setup.controller))
    for k, a in ch.items():
        if not np.all(np.isfinite(a)):
            bad = int(np.argmax(~np.isfinite(a)))
            raise DivergenceError(t[bad], bad, k, float(a[bad]))
    window = setup.sim.get("metric_window", 2.0)
    metrics, status, why = _metrics_verdict(setup, t, e, xd, U, tv_u, window)
    units = {**CHANNEL_UNITS, **{st.name: st.unit for st in (*setup.friction.states, *setup.controller.states)}}
    info = {"scenario": setup.name, "controller": setup.controller.type,
            "controller_params": controller_params(setup.controller), "friction": setup.friction.type,
            "t_end": setup.sim["t_end"], "units": {c: units.get(c, "") for c in ch},
            "status": status, "status_message": why}
    need, how = force_need(setup.m, D[:, 2], setup.friction)
    info["force_need"] = need
    u_max = setup.chain["u_max"]
    if u_max < need:
        info.setdefault("notes", []).append(
            f"actuator.u_max = {u_max:g} N is below the trajectory's need {need:.4g} N ({how}): the chain cannot "
            "track it; give it headroom (e.g. 1.5 x)")
    if setup.sim["t_end"] <= window:
        info.setdefault("notes", []).append(
            f"simulation.t_end = {setup.sim['t_end']:g} s <= simulation.metric_window = {window:g} s: "
            "the final-window metrics (rms_e_final, max_abs_e_final, e_ss) cover the whole run")
    return Result(t=np.asarray(t, dtype=float), channels=ch, metrics=metrics, info=info)
