"""The compiled fixed-period replay of a servo log (bam's scheme, ``docs/servo.md`` §2).

At each log sample k the firmware (F1, with bam 1.0.2's current-limit window) reads the simulated
angle q_k and holds V_k = duty_k · V_s,k (F2) over [t_k, t_k+1); the period is split into
``substeps`` steps of length h of bam's scheme:

    τ_stop = J q̇/h + τ_m + τ_e,   τ_f = −sign(τ_stop) · min(|τ_stop|, τ_fm(τ_m, τ_e, q̇)),
    a = (τ_m + τ_e + τ_f)/J,       q̇ ← clip(q̇ + a h, ±100 rad/s),   q ← q + q̇ h + a h²/2

(friction as a clipped stopping torque: the joint sticks when the budget exceeds τ_stop; q is
advanced with the updated q̇, as bam does).  The state is recorded before each sample's step, so
q_sim[0] is the log's measured first angle.  One substep is bam's ``Simulator.rollout_log``; the
scheme is first order in h.
"""
from __future__ import annotations

import math

from .. import _numba_cache  # noqa: F401 - before numba: the package-wide stamp of its cache
import numba as nb
import numpy as np

from ..identify.servo_logs import ServoLog
from .model import G, ServoModel, model_id

#: bam's velocity clip, rad/s
QD_MAX = 100.0


@nb.njit(cache=True)
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@nb.njit(cache=True)
def friction_budget(model, p, tau_m, tau_e, qd):
    """bam's friction budget τ_fm ≥ 0, N·m, of form ``model`` (1…6) with parameter vector ``p``
    (:data:`~frictionlab.servo.model.VECTOR` order); the viscous part K_v |q̇| included."""
    budget = p[4] + p[5] * abs(qd)
    s = 0.0
    if model == 2 or model >= 4:
        s = math.exp(-abs(qd / p[7]) ** p[8])
        budget += s * p[6]
    if model == 3 or model == 4:
        load = abs(tau_e - tau_m)
        budget += p[9] * load
        if model == 4:
            budget += s * p[10] * load
    elif model >= 5:
        budget += abs(p[12] * tau_e - p[11] * tau_m)
        budget += s * abs(p[14] * tau_e - p[13] * tau_m)
        if model == 6 and _sign(tau_e) != _sign(tau_m):
            if abs(tau_e) < abs(tau_m):
                budget += s * p[16] * tau_e ** 2
            elif abs(tau_e) > abs(tau_m):
                budget += s * p[15] * tau_m ** 2
    return budget


@nb.njit(cache=True, inline="always")
def firmware_duty(goal, q, qd, vin, kp, gain, kt, R, max_current):
    """The Dynamixel firmware's duty at one sample (docs/servo.md (F1)): kp·gain·(goal − q),
    held inside the current-limit window kt q̇/V ± R i_max/V when ``max_current`` > 0 (A),
    then clipped to ±1; angles rad, V_s = ``vin`` V, kt N·m/A, R Ω."""
    duty = kp * gain * (goal - q)
    if max_current > 0.0:
        centre, span = kt * qd / vin, R * max_current / vin
        duty = min(max(duty, centre - span), centre + span)
    return min(max(duty, -1.0), 1.0)


@nb.njit(cache=True)
def rollout(goal, enable, supply, q0, qd0, dt, kp, mass, length, arm_mass, p, model, gain, max_current,
            substeps, q_out, qd_out):
    """Replay one log into ``q_out``, ``qd_out`` (rad, rad/s at each sample, before its step).

    ``supply`` is V_s per sample, V; ``max_current`` ≤ 0 disables the current-limit window;
    ``gain`` is the firmware's duty per rad per unit of kp.
    """
    kt, R, armature, q_offset = p[0], p[1], p[2], p[3]
    J = mass * length ** 2 + arm_mass * length ** 2 / 3 + armature
    h = dt / substeps
    grav = (mass + arm_mass / 2) * G * length
    q, qd = q0, qd0
    for k in range(goal.size):
        q_out[k] = q
        qd_out[k] = qd
        vin = supply[k]
        duty = firmware_duty(goal[k], q, qd, vin, kp, gain, kt, R, max_current)
        volts = duty * vin
        on = enable[k]
        for _ in range(substeps):
            tau_e = -grav * math.sin(q + q_offset)
            tau_m = kt * (volts - kt * qd) / R if on else 0.0
            net = tau_m + tau_e
            stop = J / h * qd + net
            tau_f = 0.0
            if stop != 0.0:
                tau_f = -math.copysign(min(abs(stop), friction_budget(model, p, tau_m, tau_e, qd)), stop)
            a = (net + tau_f) / J
            qd = min(max(qd + a * h, -QD_MAX), QD_MAX)
            q = q + qd * h + 0.5 * a * h * h


@nb.njit(cache=True)
def _sliding(q, qd, sdir, volts, on, p, model, J, grav):
    """q̈ while sliding in direction ``sdir``: (τ_m + τ_e − sdir·τ_fm)/J, rad/s²."""
    tau_e = -grav * math.sin(q + p[3])
    tau_m = p[0] * (volts - p[0] * qd) / p[1] if on else 0.0
    return (tau_m + tau_e - sdir * friction_budget(model, p, tau_m, tau_e, qd)) / J


@nb.njit(cache=True)
def _rk4(q, qd, h, sdir, volts, on, p, model, J, grav):
    k1 = _sliding(q, qd, sdir, volts, on, p, model, J, grav)
    k2 = _sliding(q + 0.5 * h * qd, qd + 0.5 * h * k1, sdir, volts, on, p, model, J, grav)
    k3 = _sliding(q + 0.5 * h * (qd + 0.5 * h * k1), qd + 0.5 * h * k2, sdir, volts, on, p, model, J, grav)
    k4 = _sliding(q + h * (qd + 0.5 * h * k2), qd + h * k3, sdir, volts, on, p, model, J, grav)
    return (q + h * qd + h * h / 6.0 * (k1 + k2 + k3),
            qd + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


@nb.njit(cache=True)
def _breakaway(q, volts, on, p, model, grav):
    """At q̇ = 0: 0 if the joint sticks (|τ_m + τ_e| ≤ τ_fm), else the direction it slides."""
    tau_e = -grav * math.sin(q + p[3])
    tau_m = p[0] * volts / p[1] if on else 0.0
    net = tau_m + tau_e
    if abs(net) <= friction_budget(model, p, tau_m, tau_e, 0.0):
        return 0.0
    return 1.0 if net > 0.0 else -1.0


@nb.njit(cache=True)
def _located_period(q, qd, period, n, volts, on, p, model, J, grav):
    """One firmware period of the located stick–slip integration (RK4, ``n`` steps, stops located)."""
    h, t = period / n, 0.0
    for _switch in range(64):
        sdir = _sign(qd) if qd != 0.0 else _breakaway(q, volts, on, p, model, grav)
        if sdir == 0.0:
            return q, 0.0              # stuck: the torques are constant until the next sample
        stopped = False
        while period - t > 1e-12:
            step = min(h, period - t)
            q1, qd1 = _rk4(q, qd, step, sdir, volts, on, p, model, J, grav)
            if sdir * qd1 > 0.0:
                q, qd, t = q1, qd1, t + step
                continue
            lo, hi = 0.0, step         # q̇ reaches 0 inside the step: locate it on the RK4 flow
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if sdir * _rk4(q, qd, mid, sdir, volts, on, p, model, J, grav)[1] > 0.0:
                    lo = mid
                else:
                    hi = mid
            q = _rk4(q, qd, hi, sdir, volts, on, p, model, J, grav)[0]
            qd, t, stopped = 0.0, t + hi, True
            break
        if not stopped:
            return q, qd
        if period - t <= 1e-12:
            return q, 0.0
    return q, qd


@nb.njit(cache=True)
def rollout_located(goal, enable, supply, q0, qd0, dt, kp, mass, length, arm_mass, p, model, gain, max_current,
                    substeps, q_out, qd_out):
    """As :func:`rollout`, but the continuous plant between samples: RK4 in ``substeps`` steps per
    period with sliding friction −sign(q̇)·τ_fm, every stop q̇ = 0 located (bisection on the RK4
    step) and the joint stuck while |τ_m + τ_e| ≤ τ_fm(q̇ = 0) (docs/servo.md §4.4)."""
    J = mass * length ** 2 + arm_mass * length ** 2 / 3 + p[2]
    grav = (mass + arm_mass / 2) * G * length
    q, qd = q0, qd0
    for k in range(goal.size):
        q_out[k] = q
        qd_out[k] = qd
        vin = supply[k]
        duty = firmware_duty(goal[k], q, qd, vin, kp, gain, p[0], p[1], max_current)
        q, qd = _located_period(q, qd, dt, substeps, duty * vin, enable[k], p, model, J, grav)


def supply_of(log: ServoLog, mode: str) -> np.ndarray:
    """V_s per sample, V: the header's ``vin`` (nominal), ``input_volts`` (measured) or its mean."""
    if mode == "measured":
        return np.ascontiguousarray(log.volts, float)
    value = float(np.mean(log.volts)) if mode == "mean" else float(log.vin)
    return np.full(len(log), value)


def simulate_log(servo: ServoModel, log: ServoLog, vector: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Replay ``log`` with ``servo`` (free-running from the log's first angle and speed, driven by
    the goal and torque_enable only).

    Returns
    -------
    q, qd : ndarray, shape (N,)
        Simulated angle (rad) and velocity (rad/s) at each log sample.
    """
    n = len(log)
    q, qd = np.empty(n), np.empty(n)
    fw = servo.firmware
    p = servo.vector() if vector is None else vector
    run = rollout if servo.scheme == "bam" else rollout_located
    run(np.ascontiguousarray(log.goal, float), np.ascontiguousarray(log.torque_enable, np.bool_),
            supply_of(log, servo.supply), float(log.q[0]), float(log.qd[0]), float(log.dt), float(log.kp),
            float(log.mass), float(log.length), float(log.arm_mass), np.ascontiguousarray(p, float),
            model_id(servo.model), fw.error_gain, -1.0 if fw.current_limit is None else float(fw.current_limit),
            int(servo.substeps), q, qd)
    return q, qd


def mae(servo: ServoModel, log: ServoLog) -> float:
    """bam's error of one log: mean over its samples of |q_sim − q_measured|, rad."""
    return float(np.mean(np.abs(simulate_log(servo, log)[0] - log.q)))
