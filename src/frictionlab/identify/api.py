"""Friction identification in one call: :func:`identify`, the Python face of ``frictionlab identify``
(``fl.identify``), and the two sliding fits it shares with the command (:func:`stribeck_from_rows`,
:func:`lugre_from_measurement`).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ConfigError, ParameterError
from ..models.lugre import LuGre
from .data import Measurement, load_measurement
from .idim import IdimOptions, IdimResult, build_rows, idim_ls
from .lugre_fit import fit_lugre
from .presliding import fit_presliding
from .stribeck import fit_stribeck, steady_velocity_points

#: the methods of :func:`identify` (``frictionlab identify --method``)
METHODS = ("idim-ls", "stribeck", "lugre", "presliding")
#: the inverse model behind the Stribeck and LuGre fits (mass, offset and sliding levels)
SLIDING_MODEL = "coulomb-viscous-offset"


def stribeck_from_rows(rows, idim: IdimResult, form: str = "gaussian"):
    """Fit a Stribeck curve to the steady-velocity points of the friction force τ − M q̈ (N).

    Returns the :class:`~frictionlab.identify.stribeck.StribeckFit` and the points (v in m/s, F in N).
    """
    f_points = rows.y - idim.parameters["M"] * rows.ddq
    v_pts, F_pts = steady_velocity_points(rows.dq, rows.ddq, f_points)
    return fit_stribeck(v_pts, F_pts, form=form, fit_offset=True), v_pts, F_pts


def lugre_from_measurement(meas: Measurement, idim: IdimResult, opts: IdimOptions, free=("sigma0", "sigma1")):
    """Fit LuGre to the friction force τ − M q̈ − offset (N) along the measured velocity (force mode of
    :func:`~frictionlab.identify.lugre_fit.fit_lugre`), started from the IDIM-LS levels and a 20 µm
    presliding distance.

    Returns the :class:`~frictionlab.identify.lugre_fit.LuGreFit`, the undecimated rows and the target force.
    """
    full = build_rows(meas, idim.regressor, replace(opts, decimation=1))
    p = idim.parameters
    M = p["M"]
    init = LuGre(sigma0=p["Fc"] / 2e-5, sigma1=float(np.sqrt(p["Fc"] / 2e-5 * M)), sigma2=max(p["Fv"], 1e-6),
                 fc=max(p["Fc"], 1e-6), fs=1.2 * max(p["Fc"], 1e-6), vs=0.01)
    target = full.y - M * full.ddq - p.get("offset", 0.0)
    fit = fit_lugre(full.t, target, full.dq, mode="force", free=tuple(free), initial=init)
    return fit, full, target


def identify(data, method: str = "idim-ls", *, preset: str | None = None, mapping: dict | None = None,
             model=None, form: str = "gaussian", free=None, options: IdimOptions | None = None,
             hold: str | None = None, **presliding):
    """Identify friction from a measurement, as ``frictionlab identify DATA --method METHOD`` does.

    Parameters
    ----------
    data : str, Path or Measurement
        A MATLAB ``.mat`` or CSV file (read by :func:`~frictionlab.identify.data.load_measurement`
        with ``preset`` and ``mapping``), or a loaded :class:`~frictionlab.identify.data.Measurement`.
    method : {"idim-ls", "stribeck", "lugre", "presliding"}
        ``idim-ls``: inverse model + least squares, τ = M q̈ + friction (default);
        ``stribeck``: a Stribeck curve (``form``) fitted to the steady-velocity points;
        ``lugre``: LuGre by simulation error of the friction force (``free``, default σ0, σ1);
        ``presliding``: a dynamic model's presliding parameters
        (:func:`~frictionlab.identify.presliding.fit_presliding`).
    preset : {"emps"}, optional
        Signal mapping of a known data set (EMPS: t, q = qm, force = gtau·vir).
    mapping : dict, optional
        Expressions for ``t`` (s), ``q`` (m) and ``force`` (N) over the file's variables.
    model : optional
        ``idim-ls``: the inverse model (``"coulomb-viscous-offset"`` default, ``"asymmetric"``,
        ``"lip:sgn,v,…"``); ``presliding``: the friction model (default ``"lugre"``; a name, a
        parameter object or a definition, with the fixed levels).
    form : {"gaussian", "exponential", "tustin", "lorentzian"}
        Stribeck form of ``method="stribeck"``.
    free : sequence of str, optional
        Fitted parameters of ``lugre`` and ``presliding``.
    options : IdimOptions, optional
        Filtering and decimation of the regression rows (cut-off 50 Hz, order 4, decimation 20).
    hold : {"auto", "zoh", "none"}, optional
        How the force acts between the samples (replaces ``options.hold``): ``zoh`` — a drive's
        command held over each sample, aligned by half a sample; ``none`` — the force at the
        sample instants; ``auto`` (default) — the data set's declared hold (EMPS: ``none``), else
        ``zoh`` for a uniformly sampled log (:func:`~frictionlab.identify.idim.resolve_hold`).
        Not with ``method="presliding"``.
    **presliding
        Further arguments of :func:`~frictionlab.identify.presliding.fit_presliding` (``kind``,
        ``m`` in kg, ``windows``, ``v0``, ``ratio`` …); only with ``method="presliding"``.

    Returns
    -------
    IdimResult, StribeckFit, LuGreFit or PreslidingFit
        The method's fit: ``.parameters`` (SI units), standard deviations, 95 % intervals,
        ``.to_dict()`` (what ``--json`` prints). The Stribeck and LuGre fits subtract M q̈ and the
        offset of IDIM-LS (``identify(data)``) first.

    Raises
    ------
    ConfigError
        An unknown method, or an argument the method does not take.
    DataError
        A file that cannot be read or signals that cannot be used.

    Examples
    --------
    >>> import frictionlab as fl
    >>> fit = fl.identify("DATA_EMPS.mat", preset="emps")            # doctest: +SKIP
    >>> fit.parameters["Fc"]                                           # doctest: +SKIP
    20.44...
    """
    _check_arguments(method, presliding, model=model, free=free, hold=hold, options=options)
    meas = data if isinstance(data, Measurement) else load_measurement(data, preset=preset, mapping=mapping)
    opts = options or IdimOptions()
    if hold is not None:
        opts = replace(opts, hold=hold)
    if method == "presliding":
        return fit_presliding(meas.t, meas.q, meas.force, model=model or "lugre", free=free, **presliding)
    if method == "idim-ls":
        return idim_ls(meas, model or SLIDING_MODEL, opts)
    idim = idim_ls(meas, SLIDING_MODEL, opts)
    if method == "stribeck":
        return stribeck_from_rows(build_rows(meas, idim.regressor, opts), idim, form)[0]
    return lugre_from_measurement(meas, idim, opts, ("sigma0", "sigma1") if free is None else free)[0]


def _check_arguments(method: str, presliding: dict, *, model, free, hold, options) -> None:
    """ConfigError for an unknown method or an argument the method does not take."""
    if method not in METHODS:
        raise ConfigError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if presliding and method != "presliding":
        raise ConfigError(f"{', '.join(sorted(presliding))}: arguments of method='presliding', not {method!r}")
    if model is not None and method in ("stribeck", "lugre"):
        raise ConfigError(f"model applies to method='idim-ls' or 'presliding', not {method!r}")
    if free is not None and method in ("idim-ls", "stribeck"):
        raise ConfigError(f"free applies to method='lugre' or 'presliding', not {method!r}")
    if hold is not None and method == "presliding":
        raise ConfigError("hold applies to the sliding methods (idim-ls, stribeck, lugre), not 'presliding'")
    if options is not None and not isinstance(options, IdimOptions):
        raise ParameterError(f"options must be an IdimOptions, got {type(options).__name__}")
