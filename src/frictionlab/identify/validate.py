"""Validation of an identified inverse model on a second data set.

* :func:`validate_inverse` — force predicted by the inverse model on the second set's rows
  (same filtering and decimation), relative error 100 ||y − Xθ|| / ||y|| in %.
* :func:`check_cascade_loop` / :func:`simulate_cascade_loop` — for data recorded under the
  EMPS position controller, whose output is reproduced (checked on the data, see Notes) by

      vir_k = kv · (kp · (qg_k − qm_k) − (qm_k − qm_{k−1}) / h) + d_k               (V)

  with a backward-difference velocity, sample period h, and d_k an additive disturbance
  (the ``pulses_N`` signal of ``DATA_EMPS_PULSES.mat``, in volts despite its name). The
  identified model is then simulated in closed loop from the reference qg alone.

Notes
-----
On ``DATA_EMPS.mat`` the law above reproduces the recorded vir to 3.3 % (relative error); on
``DATA_EMPS_PULSES.mat`` to 4.5 % once d = pulses_N is added (216 % without it): the
"external force pulses" are 5 V steps added to the controller output, so they are part of the
measured motor force gtau·vir and the inverse model sees them.
"""
from __future__ import annotations

import numpy as np
from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
from numba import njit

from ..errors import DataError
from .data import Measurement
from .idim import IdimResult, relative_error_percent

#: largest relative error (%) of the controller law on the data for the forward simulation to run
LOOP_TOLERANCE_PERCENT = 10.0


def validate_inverse(result: IdimResult, meas: Measurement) -> dict:
    """Prediction error of an identified inverse model on another measurement.

    Returns
    -------
    dict
        ``relative_error_percent`` (decimated rows, as in estimation), ``n_rows``, ``data``.
    """
    rows, yhat = result.predict(meas)
    return {"data": meas.source, "relative_error_percent": relative_error_percent(rows.y, yhat), "n_rows": int(rows.y.size)}


def _loop_signals(meas: Measurement):
    need = ("qg", "vir")
    for n in need:
        if n not in meas.signals:
            raise DataError(f"{meas.source}: forward simulation needs signal {n!r} (the controller's reference and output)")
    kp, kv = meas.scalar("kp"), meas.scalar("kv")
    qg, vir = meas.signal("qg"), meas.signal("vir")
    d = meas.signal("pulses_N") if "pulses_N" in meas.signals else np.zeros(len(meas))
    gain = float(np.median(meas.force / np.where(vir == 0, np.nan, vir)[~np.isnan(np.where(vir == 0, np.nan, vir))]))
    return kp, kv, qg, vir, d, gain


def check_cascade_loop(meas: Measurement) -> dict:
    """How well vir = kv(kp(qg − qm) − Δqm/h) + d reproduces the recorded controller output.

    Returns
    -------
    dict
        ``relative_error_percent`` of the law on the measured signals, and the gains.
    """
    kp, kv, qg, vir, d, gain = _loop_signals(meas)
    q = meas.q
    dq = np.r_[0.0, np.diff(q)] / meas.dt
    law = kv * (kp * (qg - q) - dq) + d
    return {"relative_error_percent": relative_error_percent(vir[1:], law[1:]), "kp": kp, "kv": kv,
            "force_gain": gain, "disturbance": "pulses_N" if np.any(d) else None}


@njit(cache=True)
def _loop_sim(qg, d, h, kp, kv, gain, M, fv_pos, fv_neg, fc_pos, fc_neg, offset, q0, substeps):
    n = qg.size
    q = np.empty(n)
    u = np.empty(n)
    x, v, xprev = q0, 0.0, q0
    hs = h / substeps
    for k in range(n):
        q[k] = x
        vir = kv * (kp * (qg[k] - x) - (x - xprev) / h) + d[k]
        u[k] = vir
        tau = gain * vir - offset
        xprev = x
        for _ in range(substeps):
            if v > 0:
                f = fv_pos * v + fc_pos
            elif v < 0:
                f = fv_neg * v - fc_neg
            else:  # stuck: stays unless the drive overcomes the Coulomb level (Karnopp)
                if tau > fc_pos:
                    f = fc_pos
                elif tau < -fc_neg:
                    f = -fc_neg
                else:
                    f = tau
            vn = v + hs * (tau - f) / M
            if v * vn < 0:  # crossed zero within the substep: stop there
                vn = 0.0
            x += hs * vn
            v = vn
    return q, u


def friction_vector(result: IdimResult) -> tuple:
    """(Fv_pos, Fv_neg, Fc_pos, Fc_neg, offset) of a coulomb-viscous-offset or asymmetric result."""
    p = result.parameters
    if result.model == "coulomb-viscous-offset":
        return p["Fv"], p["Fv"], p["Fc"], p["Fc"], p["offset"]
    if result.model == "asymmetric":
        return p["Fv_pos"], p["Fv_neg"], p["Fc_pos"], p["Fc_neg"], 0.0
    raise DataError(f"forward simulation supports the coulomb-viscous-offset and asymmetric models, not {result.model!r}")


def simulate_cascade_loop(result: IdimResult, meas: Measurement, substeps: int = 20) -> dict:
    """Simulate the identified model in the data's closed loop from the reference qg.

    The controller is sampled (zero-order hold, period h of the data); the plant
    M q̈ = gain·vir − F(q̇) − offset is stepped with ``substeps`` semi-implicit Euler steps per
    sample and a Karnopp stick condition at q̇ = 0.

    Returns
    -------
    dict
        ``q_relative_error_percent`` (of the position), ``vir_relative_error_percent``,
        ``q_max_error_m``, ``tracking_error_relative_error_percent`` (of qg − q, the
        demanding comparison: the position itself is dominated by the reference), plus ``t``, ``q``, ``vir`` arrays under ``series``.
    """
    loop = check_cascade_loop(meas)
    if loop["relative_error_percent"] > LOOP_TOLERANCE_PERCENT:
        raise DataError(f"{meas.source}: the cascaded P/P controller law reproduces vir only to "
                        f"{loop['relative_error_percent']:.3g} % (> {LOOP_TOLERANCE_PERCENT:g} %); loop structure not established")
    kp, kv, qg, vir, d, gain = _loop_signals(meas)
    fvp, fvn, fcp, fcn, off = friction_vector(result)
    q, u = _loop_sim(np.ascontiguousarray(qg), np.ascontiguousarray(d, dtype=float), meas.dt, kp, kv, gain,
                     result.parameters["M"], fvp, fvn, fcp, fcn, off, float(meas.q[0]), int(substeps))
    qm = meas.q
    return {
        "data": meas.source,
        "controller_law_relative_error_percent": loop["relative_error_percent"],
        "q_relative_error_percent": relative_error_percent(qm, q),
        "q_max_error_m": float(np.max(np.abs(qm - q))),
        "tracking_error_relative_error_percent": relative_error_percent(qg - qm, qg - q),
        "vir_relative_error_percent": relative_error_percent(vir, u),
        "series": {"t": meas.t, "q": q, "vir": u},
    }
