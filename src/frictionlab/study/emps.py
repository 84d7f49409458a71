"""The EMPS digital twin: the identified axis of the EMPS benchmark (Janot, Gautier & Brunot
2019, ``../shared/data/emps/``) as sampled-loop scenarios, validated against the measurement,
and every chapter controller and baseline run on it, nominally and over a Monte Carlo.

The twin (built-in scenarios ``emps/…``; :func:`scenario_data` writes them, a test checks the
shipped files against it)
    plant       m ẍ + F = u + d: M, Fv, Fc and the offset from IDIM-LS on DATA_EMPS.mat (exactly
                ``frictionlab identify DATA_EMPS.mat --preset emps``); d = −offset, a constant
                disturbance (τ = M q̈ + Fv q̇ + Fc sgn q̇ + offset ⇒ M q̈ = τ − F − offset).
    friction    LuGre (2.26)–(2.28) with fc = fs = Fc (the data cannot identify a Stribeck dip:
                EMPS never moves slowly at constant speed), σ2 = Fv, and the presliding part σ0,
                σ1 fitted by ``frictionlab.identify.lugre_fit.fit_lugre`` in force mode (the
                measured velocity drives the bristle state, the simulated force is compared with
                τ − M q̈ − offset — the fit of ``identify --method lugre``, with fc = fs = Fc
                held): σ0 ≈ 3.0e6 N/m (presliding displacement Fc/σ0 ≈ 7 µm, typical of a
                preloaded ball screw), σ1 ≈ 8e2 N·s/m (a lightly damped presliding mode at
                √(σ0/M)/2π ≈ 28 Hz, damping ratio (σ1 + σ2)/(2√(σ0 M)) ≈ 0.03).  The twin's
                validation error changes by < 1 µm for σ0 between 1e6 and 1e7 N/m (a stiff
                σ0 = 1e8, i.e. no presliding, adds 2 µm): the data determine σ0 only loosely;
                the fitted value is a stated, not a measured, property.  ẋs is irrelevant with
                fc = fs (0.01 m/s is written).
    sampling    T_s = the data's mean sample interval (1 ms); the sensor chain: encoder
                resolution = the smallest non-zero step of qm (5e-8 m), backward-difference
                velocity (what the drive's law uses); no computation delay (the recorded vir_k
                acts on qm_k: one sample of delay raises the replay error by 30 %); force limit
                u_max = the largest |gtau·vir| in the two files (317.6 N, reached with the
                pulses of DATA_EMPS_PULSES.mat: the drive delivers at least that).
    reference   ``[trajectory] kind = "file"``: qg of DATA_EMPS.mat, interpolated by the cubic
                spline (x_d(t_k) = qg_k), 24.84 s.  Initial state of ``emps/cascade``: x = qm_0,
                ẋ = (qm_1 − qm_0)/T_s (the record starts 16 ms into a move, 100 µm behind qg),
                z = 0; of the designs: on the reference, x = x_d(0), ẋ = ẋ_d(0), so that every
                error is the design's own.

Validation (:func:`validate`): ``emps/cascade`` runs the drive's own P/P cascade
(:class:`frictionlab.controllers.emps.EMPSCascade`, gains kp, kv, gtau from the file) on the
twin; its encoder reading and controller output are compared with the measured qm and vir —
the check :func:`frictionlab.identify.validate.simulate_cascade_loop` makes with a
hand-written loop (34 µm on DATA_EMPS, 35 µm on DATA_EMPS_PULSES), here through the scenario
machinery.

The tuning rule (:func:`tuned_controller`): each design starts from its chapter scenario
(``paper/…``, ``baseline/…``; tuned there for m = 1 kg, fc = 1 N, a 0.5 m, 1 Hz sine) and every
parameter is mapped by its role, with no per-design choice:

* feedback — λ = kp (the drive's position-loop rate, 160.18 1/s) and k1 = c1 = gtau·kv
  (8557 N·s/m, its velocity-loop gain): every design gets the feedback the real axis runs (the
  cascade is the PD u = −k1 r − k1 ẋ_d on r = ė + λe), so the designs differ only in their
  compensation;
* masses (m_ff, m_n, m_nominal) — × M/m; friction values a design takes as known (the
  feed-forward's model, lugre-known, lugre-1's α, lugre-2's σ's) — the identified ones;
* force bounds in N (lip k2, lugre-3 k) — × Fc/fc (the same multiple of the Coulomb level);
  the output limit of pid-aw — the drive's u_max; dimensionless gains (L, lugre-2's k) — kept;
* integral gains k_i (N/m) — × (k1 λ)_EMPS/(k1 λ)_chapter (the same ratio to the proportional
  gain k1 λ);
* rates in Hz (the DOB's Q filter) — × (k1/m)_EMPS/(k1/m)_chapter, the velocity-loop rate;
* adaptation gains η of a law θ̂' = −η ψ r: the adaptation loop m ṙ = −k1 r − ψ θ̃, θ̃' = η ψ r
  has ω_a² = η ψ²/m against the loop rate k1/m; the rule keeps (ω_a m/k1)² = η ψ² m/k1² of the
  chapter, η_EMPS = η_ch (ψ_ch/ψ_EMPS)² (k1_EMPS/k1_ch)² (m_ch/M), with ψ the rms along each
  desired trajectory (e = 0) of the regressor the gain multiplies: ẍ_d (m̂), ẋ_d (σ̂1, σ̂2,
  θ̂), the steady bristle deflection z_ss(ẋ_d) (σ̂0), ‖S(x_d, ẋ_d)‖ (LIP basis, RBF network),
  ‖S‖ σ1 |ẋ_d| |z_ss| (lugre-2's α̂ weights);
* RBF networks — the centres mapped affinely from the chapter's motion box (x_d × ẋ_d) onto
  the EMPS one, σ² × s_x s_v (the product of the two axis scale factors);
* discretization — the one the design's ``servo/1khz`` scenario uses (set-valued sgn for the
  sliding-mode designs, implicit otherwise); initial estimates 0, as in the chapter.

The Monte Carlo (:func:`monte_carlo`): M, Fv, Fc (= fs), the offset, σ0, σ1 of the *plant* each
multiplied by an independent uniform factor in [0.8, 1.2] (``numpy.random.default_rng(seed)``,
the same draws for every design), while every controller keeps the identified (nominal)
values it was tuned with (:class:`NominalPlant`).  A failure is a run that diverges, whose
solver fails, or whose command sits at the force limit on more than half of the samples (the
loop is then held by the limiter, chattering bang-bang, whatever its tracking error).  A run
keeps its row of metrics only (never its channels): the study's memory is its processes' plus
about :data:`ROW_BYTES` per run; :func:`estimate` gives its time and memory before any work and
:func:`run_study` refuses (unless ``force``) a study beyond the limits of
:mod:`frictionlab.sim.budget`.  ``frictionlab study emps`` writes ``emps.md`` (validation, rule, ranking),
``emps.json``, ``emps_runs.csv`` (every run), ``emps_validation.png``, ``emps_ranking.png``,
``emps_errors.png``; :func:`to_html` turns the folder into a report section.
"""
from __future__ import annotations

import csv
import html
import json
import os
import time
from pathlib import Path

import numpy as np

from ..controllers.api import Controller
from ..errors import DataError, short
from ..identify.data import load_measurement
from ..trajectories import desired
from ..trajectories import spline_block
from ..identify.idim import IdimOptions
from ..identify.idim import build_rows
from ..identify.idim import idim_ls
from ..identify.lugre_fit import fit_lugre
from ..models.lugre import LuGre
from ..trajectories import desired_grid
from ..scenarios.loader import compile_scenario
from ..scenarios.loader import Scenario
from ..errors import ConfigError
from ..controllers.registry import resolve
from ..symbolic.builder import PlantInfo
from ..sim import budget
from .tuned import pool_map, tuned_gains
import frictionlab as fl

DATA_FILE, PULSES_FILE = "DATA_EMPS.mat", "DATA_EMPS_PULSES.mat"
CASCADE_TYPE = "frictionlab.controllers.emps:EMPSCascade"
#: design name → the chapter scenario it is tuned from
DESIGNS = {
    "pd": "baseline/pd", "pid": "baseline/pid", "pid-aw": "baseline/pid-aw", "dob": "baseline/dob",
    "feedforward": "baseline/feedforward", "lugre-known": "baseline/lugre-known",
    "lip-1": "paper/lip-1", "lip-2": "paper/lip-2", "lip-3": "paper/lip-3", "lip-4": "paper/lip-4",
    "nn-lip": "paper/nn-lip", "lugre-1": "paper/lugre-1", "lugre-2": "paper/lugre-2", "lugre-3": "paper/lugre-3",
}
#: the identified parameters the Monte Carlo varies, and by how much (uniform, relative)
MC_PARAMS = ("M", "Fv", "Fc", "offset", "sigma0", "sigma1")
MC_SPREAD = 0.2
#: a run whose command is at the force limit on more than this share of the samples (%) fails:
#: the loop is held by the limiter (bang-bang), whatever its tracking error
SATURATED_PERCENT = 50.0
#: with ``--tuned``: each gain is searched within this factor of the tuning rule's value
TUNE_SPAN = 10.0
#: the Stribeck velocity written for the twin's LuGre (irrelevant: fc = fs)
VS_TWIN = 0.01
#: adaptation gains: (controller type, key) → the regressor the gain multiplies
REGRESSOR = {
    ("lip", "gamma"): "lip-basis", ("lip", "gamma_m"): "acc",
    ("nn-lip", "gamma"): "rbf", ("nn-lip", "gamma_m"): "acc",
    ("lugre-1", "eta0"): "z", ("lugre-1", "eta1"): "vel", ("lugre-1", "eta2"): "vel", ("lugre-1", "etam"): "acc",
    ("lugre-2", "gamma"): "rbf-alpha",
    ("lugre-3", "gamma"): "rbf", ("lugre-3", "eta_theta"): "vel", ("lugre-3", "etam"): "acc",
}
#: keys whose value is a force bound (N), per controller type
FORCE_BOUNDS = {("lip", "k2"), ("nn-lip", "k2"), ("lugre-3", "k")}
_KEEP = {"type", "basis", "robust", "variant", "model", "ff_velocity", "L", "grid", "eps_r"}


# ---------------------------------------------------------------------------- the data
def find_data(data_dir=None) -> Path:
    """The folder holding DATA_EMPS.mat: ``data_dir``, else the first of ``$FRICTIONLAB_DATA``'s
    folders, ``../shared/data/emps`` and the working directory that has it."""
    if data_dir is not None:
        cands = [Path(data_dir)]
    else:
        cands = [Path(d) for d in os.environ.get("FRICTIONLAB_DATA", "").split(os.pathsep) if d]
        cands += [Path("..") / "shared" / "data" / "emps", Path(".")]
    for c in cands:
        if (c / DATA_FILE).is_file():
            return c.resolve()
    raise DataError(f"{DATA_FILE} not found in {', '.join(str(c) for c in cands)}; pass --data DIR (the folder of "
                    "the EMPS files) or set FRICTIONLAB_DATA")


def _load(path: Path):

    return load_measurement(path, preset="emps")


def data_facts(data_dir=None) -> dict:
    """What the twin reads off the data (SI units): gains ``kp`` (1/s), ``kv`` (V·s/m), ``gtau``
    (N/V); ``Ts`` (s, mean interval), ``t_end`` (s), ``resolution`` (m, smallest non-zero
    |Δqm|, to 10 digits: 4.9999999998e-8 in the file's doubles), ``u_max`` (N, largest |gtau·vir| of both files), ``x0`` (m), ``v0`` (m/s, forward
    difference), the reference's start ``xd0`` (m), ``vd0`` (m/s) and box ``x_range`` (m),
    ``v_max`` (m/s)."""
    d = find_data(data_dir)
    m = _load(d / DATA_FILE)
    qm = m.q
    dq = np.abs(np.diff(qm))
    umax = float(np.max(np.abs(m.force)))
    if (d / PULSES_FILE).is_file():
        umax = max(umax, float(np.max(np.abs(_load(d / PULSES_FILE).force))))
    qg = m.signal("qg")

    xd0, vd0, _ = desired(5, spline_block(m.t, qg), 0.0)
    return {"data_dir": str(d), "xd0": float(xd0), "vd0": float(vd0), "kp": m.scalar("kp"), "kv": m.scalar("kv"), "gtau": m.scalar("gtau"),
            "Ts": m.dt, "t_end": float(m.t[-1] - m.t[0]), "resolution": float(f"{np.min(dq[dq > 0]):.10g}"), "u_max": umax,
            "x0": float(qm[0]), "v0": float((qm[1] - qm[0]) / m.dt), "x_range": [float(qg.min()), float(qg.max())],
            "v_max": float(np.max(np.abs(np.diff(qg))) / m.dt)}


def identify_twin(data_dir=None) -> dict:
    """M (kg), Fv (N·s/m), Fc (N), offset (N) by IDIM-LS (the ``identify`` defaults) and σ0 (N/m),
    σ1 (N·s/m) by the LuGre force fit with fc = fs = Fc, σ2 = Fv held (module docstring);
    standard deviations of the IDIM-LS estimates under ``std``, 95 % intervals of σ0, σ1 under
    ``ci95``."""
    from dataclasses import replace


    meas = _load(find_data(data_dir) / DATA_FILE)
    opts = IdimOptions()
    idim = idim_ls(meas, "coulomb-viscous-offset", opts)
    p = idim.parameters
    full = build_rows(meas, idim.regressor, replace(opts, decimation=1))
    target = full.y - p["M"] * full.ddq - p["offset"]
    init = LuGre(sigma0=p["Fc"] / 2e-5, sigma1=float(np.sqrt(p["Fc"] / 2e-5 * p["M"])), sigma2=p["Fv"],
                 fc=p["Fc"], fs=p["Fc"], vs=VS_TWIN)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_lugre(full.t, target, full.dq, mode="force", free=("sigma0", "sigma1"), initial=init)
    summary = idim.to_dict()
    return {**{k: float(v) for k, v in p.items()}, **fit.parameters,
            "std": {k: float(v) for k, v in summary["std"].items()},
            "ci95": {n: [float(a), float(b)] for n, (a, b) in zip(fit.names, fit.ci95)},
            "lugre_force_fit_relative_error_percent": fit.relative_error_percent,
            "idim_relative_error_percent": summary["relative_error_percent"]}


# ---------------------------------------------------------------------------- scenarios
def twin_sections(fx: dict, ident: dict) -> dict:
    """The twin's sections (everything but [meta] and [controller])."""
    return {
        "plant": {"m": ident["M"]},
        "friction": {"model": "lugre", "sigma0": ident["sigma0"], "sigma1": ident["sigma1"], "sigma2": ident["Fv"],
                     "fc": ident["Fc"], "fs": ident["Fc"], "vs": VS_TWIN},
        "trajectory": {"kind": "file", "path": DATA_FILE, "time": "t", "position": "qg"},
        "initial": {"x": fx["x0"], "v": fx["v0"], "z": 0.0},
        "simulation": {"t_end": round(fx["t_end"], 9), "dt_out": round(fx["Ts"], 12), "loop": "sampled",
                       "Ts": round(fx["Ts"], 12), "step": "adaptive", "rtol": 1e-8, "atol": 1e-10},
        "sensor": {"resolution": fx["resolution"], "velocity": "difference"},
        "actuator": {"u_max": fx["u_max"], "delay_samples": 0},
        "disturbance": {"kind": "constant", "amplitude": -ident["offset"]},
    }


def _traj(setup, t_end):

    t = np.arange(0.0, t_end + 1e-12, 1e-3)
    D = desired_grid(setup.traj_kind, setup.traj_params, t)
    return D[:, 0], D[:, 1], D[:, 2]


def _rbf_norm2(x, v, cx, cv, s2):
    S = np.exp(-((x[:, None] - cx[None, :]) ** 2 + (v[:, None] - cv[None, :]) ** 2) / s2)
    return np.sum(S * S, axis=1)


def _zss(v, fr):
    g = fr["fc"] + (fr["fs"] - fr["fc"]) * np.exp(-(v / fr["vs"]) ** 2)
    return np.sign(v) * g / fr["sigma0"]


def _psi_rms(kind, traj, fr, ctl):
    """rms of the regressor ``kind`` along a desired trajectory (x_d, ẋ_d, ẍ_d) with e = 0."""
    x, v, a = traj
    if kind == "acc":
        q = a * a
    elif kind == "vel":
        q = v * v
    elif kind == "z":
        q = _zss(v, fr) ** 2
    elif kind == "lip-basis":
        from ..models.lip import BASES, LIPModel

        basis = BASES.get(ctl["basis"], ctl["basis"]) if isinstance(ctl["basis"], str) else tuple(ctl["basis"])
        basis = (basis,) if isinstance(basis, str) else tuple(basis)
        lip = LIPModel(basis=basis, P=(0.0,) * len(basis), dv=ctl.get("dv", 1e-4), vs=ctl.get("vs", fr["vs"]),
                       delta=ctl.get("delta", 2.0))
        q = np.sum(lip.regressor(x, v) ** 2, axis=-1)
    elif kind in ("rbf", "rbf-alpha"):
        q = _rbf_norm2(x, v, np.asarray(ctl["centres_x"]), np.asarray(ctl["centres_v"]), ctl["sigma2"])
        if kind == "rbf-alpha":
            q = q * (fr["sigma1"] * np.abs(v) * np.abs(_zss(v, fr))) ** 2
    else:  # pragma: no cover - REGRESSOR holds only the kinds above
        raise ValueError(kind)
    return float(np.sqrt(np.mean(q)))


def tuned_controller(design: str, fx: dict, ident: dict) -> tuple[dict, list]:
    """The [controller] section of ``emps/<design>`` by the tuning rule (module docstring), and
    one line per parameter saying how it was obtained."""

    chapter = DESIGNS[design]
    sc = fl.scenario(chapter)
    setup = compile_scenario(sc)
    ctl = dict(sc.data["controller"])
    ctype = ctl["type"]
    vals = setup.controller.values_by_name()
    m_ch = setup.m
    fr_ch = setup.friction.values_by_name()
    lam_e, k1_e = fx["kp"], fx["gtau"] * fx["kv"]
    M, Fc = ident["M"], ident["Fc"]
    lam_ch = vals["lambda"]
    k1_ch = vals.get("k1", vals.get("c1"))
    fr_e = {"sigma0": ident["sigma0"], "sigma1": ident["sigma1"], "fc": Fc, "fs": Fc, "vs": VS_TWIN}
    twin = twin_sections(fx, ident)
    traj_ch = _traj(setup, setup.sim["t_end"])

    tw_setup = compile_scenario(Scenario("emps-twin", {**twin, "trajectory": {**twin["trajectory"],
                                                                            "path": str(Path(fx["data_dir"]) / DATA_FILE)},
                                                       "controller": {"type": "pd"}}))
    traj_e = _traj(tw_setup, fx["t_end"])
    box = lambda tr: ((tr[0].min(), tr[0].max()), (tr[1].min(), tr[1].max()))  # noqa: E731
    (xa, xb), (va, vb) = box(traj_ch)
    (Xa, Xb), (Va, Vb) = box(traj_e)
    sx, sv = (Xb - Xa) / (xb - xa), (Vb - Va) / (vb - va)
    mapx = lambda c: [round(float((Xa + Xb) / 2 + (ci - (xa + xb) / 2) * sx), 9) + 0.0 for ci in c]  # noqa: E731
    mapv = lambda c: [round(float((Va + Vb) / 2 + (ci - (va + vb) / 2) * sv), 9) + 0.0 for ci in c]  # noqa: E731

    out, notes = {"type": ctype}, []
    ctl_e = {}  # the EMPS design's values the regressors need (RBF centres, width)
    if "centres_x" in vals:
        ctl_e = {"centres_x": mapx(vals["centres_x"]), "centres_v": mapv(vals["centres_v"]),
                 "sigma2": float(vals["sigma2"] * sx * sv)}
    ctl_ch = {"centres_x": vals.get("centres_x"), "centres_v": vals.get("centres_v"), "sigma2": vals.get("sigma2"),
              "basis": ctl.get("basis")}
    if ctype in ("lip", "nn-lip") and "gamma_m" not in ctl:
        ctl["gamma_m"] = vals["gamma_m"]          # the chapter's default (= gamma), made explicit
    for key, val in ctl.items():
        if key == "type":
            continue
        if key in _KEEP:
            out[key] = val
            if key != "grid":
                notes.append(f"{key} = {val!r}: kept")
            continue
        if key == "lambda":
            out[key] = lam_e
            notes.append(f"lambda = kp = {lam_e:.6g} 1/s (the drive's position loop)")
        elif key in ("k1", "c1"):
            out[key] = k1_e
            notes.append(f"{key} = gtau kv = {k1_e:.6g} N·s/m (the drive's velocity loop)")
        elif key in ("m_ff", "m_n"):
            out[key] = val * M / m_ch
            notes.append(f"{key} = {val:g} kg x M/m = {out[key]:.6g} kg")
        elif (ctype, key) in FORCE_BOUNDS:
            out[key] = val * Fc / fr_ch["fc"]
            notes.append(f"{key} = {val:g} N x Fc/fc = {out[key]:.6g} N")
        elif key == "k":           # lugre-2: dimensionless robust gain
            out[key] = val
            notes.append(f"k = {val:g}: dimensionless, kept")
        elif key == "u_max":
            out[key] = fx["u_max"]
            notes.append(f"u_max = the drive's force limit {fx['u_max']:.6g} N")
        elif key == "ki":
            out[key] = val * (k1_e * lam_e) / (k1_ch * lam_ch) if val else 0.0
            notes.append(f"ki = {val:g} N/m x (k1 lambda)_EMPS/(k1 lambda)_chapter = {out[key]:.6g} N/m")
        elif key == "q_hz":
            out[key] = val * (k1_e / M) / (k1_ch / m_ch)
            notes.append(f"q_hz = {val:g} Hz x (k1/m)_EMPS/(k1/m)_chapter = {out[key]:.6g} Hz")
        elif key in ("fs", "fc"):          # the feed-forward's model: the identified values
            out[key] = Fc
            notes.append(f"{key} = Fc = {Fc:.6g} N (identified)")
        elif key == "fv":
            out[key] = ident["Fv"]
            notes.append(f"fv = Fv = {ident['Fv']:.6g} N·s/m (identified)")
        elif key in ("grid_x_range", "grid_v_range"):
            out[key] = mapx(val) if key == "grid_x_range" else mapv(val)
            notes.append(f"{key} = {val} mapped onto the EMPS motion box: {[round(c, 6) for c in out[key]]}")
        elif key == "sigma2" and "centres_x" in vals:
            out[key] = ctl_e["sigma2"]
            notes.append(f"sigma2 (RBF width) = {val:g} x s_x s_v = {out[key]:.6g}")
        elif (ctype, key) in REGRESSOR:
            kind = REGRESSOR[(ctype, key)]
            pch = _psi_rms(kind, traj_ch, fr_ch, ctl_ch)
            pe = _psi_rms(kind, traj_e, fr_e, {**ctl_ch, **ctl_e})
            out[key] = float(val * (pch / pe) ** 2 * (k1_e / k1_ch) ** 2 * (m_ch / M))
            notes.append(f"{key} = {val:g} x (psi_ch/psi_EMPS)^2 (k1_EMPS/k1_ch)^2 (m/M), psi = rms {kind}: "
                         f"{pch:.4g} / {pe:.4g} -> {out[key]:.6g}")
        else:
            raise DataError(f"the EMPS tuning rule has no role for {chapter}'s controller.{key} = {val!r}")
    if ctype in ("lugre-2", "lugre-3"):   # their centres are axis lists, not a grid option
        cx = sorted(set(np.round(vals["centres_x"], 12)))
        cv = sorted(set(np.round(vals["centres_v"], 12)))
        out["centers_x"], out["centers_v"] = mapx(cx), mapv(cv)
        notes.append(f"RBF centres: the chapter's {len(cx)} x {len(cv)} grid mapped onto the EMPS motion box")
    servo = fl.scenario(f"servo/1khz/{design}")
    disc = servo.data["controller"].get("discretization", "implicit")
    out["discretization"] = disc
    notes.append(f"discretization = {disc!r} (as servo/1khz/{design})")
    if disc == "set-valued":
        out["m_nominal"] = M
        notes.append(f"m_nominal = M = {M:.6g} kg")
    return out, notes


def scenario_data(name: str, fx: dict, ident: dict) -> dict:
    """The data of built-in scenario ``emps/<name>`` (``cascade`` or a design of :data:`DESIGNS`)."""
    tw = twin_sections(fx, ident)
    if name == "cascade":
        meta = ("EMPS digital twin (identified axis of DATA_EMPS.mat: mass, viscous, Coulomb, offset, LuGre "
                "presliding; 1 kHz, 5e-8 m encoder, difference velocity, measured force limit) under the drive's own "
                "P/P cascade, following the measured reference qg: the validation against the measured qm and vir.")
        ctl = {"type": CASCADE_TYPE, "kp": fx["kp"], "kv": fx["kv"], "gtau": fx["gtau"]}
    else:   # a design starts on the reference (e = ė = 0): its errors are its own
        tw["initial"] = {"x": fx["xd0"], "v": fx["vd0"], "z": 0.0}
        ctl, _ = tuned_controller(name, fx, ident)
        meta = (f"EMPS digital twin following the measured reference qg, controlled by {DESIGNS[name]} tuned by the "
                "EMPS rule (frictionlab.study.emps): feedback of the drive (lambda = kp, k1 = gtau kv), masses and "
                "friction from the identification, force bounds x Fc, adaptation gains keeping the chapter's "
                "adaptation-to-loop rate ratio. Starts on the reference.")
    return {"meta": {"description": meta, "figure": ""}, **{k: tw[k] for k in ("plant", "friction", "trajectory",
                                                                                "initial")},
            "controller": ctl, **{k: tw[k] for k in ("simulation", "sensor", "actuator", "disturbance")}}


def render_scenarios(data_dir=None) -> dict:
    """name → TOML text of every ``emps/`` scenario, from the data (what ships in the package)."""

    fx, ident = data_facts(data_dir), identify_twin(data_dir)
    head = ("# Generated by frictionlab.study.emps.write_scenarios from the EMPS data (DATA_EMPS.mat); do not edit —\n"
            "# regenerate. Trajectory file: DATA_EMPS.mat, found next to this file, in the working directory or in\n"
            "# $FRICTIONLAB_DATA (frictionlab study emps --data DIR sets it).\n\n")
    return {n: head + Scenario(f"emps/{n}", scenario_data(n, fx, ident)).to_toml()
            for n in ("cascade", *DESIGNS)}


def write_scenarios(folder, data_dir=None) -> list[Path]:
    """Write the ``emps/`` scenarios into ``folder`` (maintainers: ``src/frictionlab/scenarios/emps``)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for n, text in render_scenarios(data_dir).items():
        p = folder / f"{n}.toml"
        p.write_text(text)
        out.append(p)
    return out


def emps_scenario(name: str, data_dir=None, **overrides):
    """Built-in ``emps/<name>`` with its trajectory file taken from ``data_dir`` (:func:`find_data`)."""
    import tomllib
    from importlib import resources


    res = resources.files("frictionlab.scenarios").joinpath("emps", f"{name}.toml")
    if not res.is_file():
        raise ConfigError(f"unknown EMPS scenario {name!r} (known: cascade, {', '.join(DESIGNS)})")
    data = tomllib.loads(res.read_text())
    data["trajectory"]["path"] = str(find_data(data_dir) / DATA_FILE)
    sc = Scenario(f"emps/{name}", data)
    if overrides:
        return sc.with_overrides(overrides)
    compile_scenario(sc)
    return sc


# ---------------------------------------------------------------------------- validation
def _rel(a, b) -> float:
    return 100.0 * float(np.linalg.norm(a - b) / np.linalg.norm(a))


def validate(data_dir=None, result=None) -> dict:
    """``emps/cascade`` against DATA_EMPS.mat: errors of the encoder position (m) and of the
    controller output vir (V), over the whole record and from the second sample on."""

    d = find_data(data_dir)
    meas = _load(d / DATA_FILE)
    r = result if result is not None else fl.simulate(emps_scenario("cascade", d))
    n = min(r.t.size, len(meas))
    qm, qg, vir = meas.q[:n], meas.signal("qg")[:n], meas.signal("vir")[:n]
    x, u = r["x_meas"][:n], r["vir"][:n]
    e, ev = qm - x, vir - u
    return {"samples": int(n), "q_max_error_m": float(np.max(np.abs(e))), "q_rms_error_m": float(np.sqrt(np.mean(e ** 2))),
            "q_relative_error_percent": _rel(qm, x), "tracking_error_relative_error_percent": _rel(qg - qm, qg - x),
            "vir_relative_error_percent": _rel(vir, u), "vir_rms_error_V": float(np.sqrt(np.mean(ev ** 2))),
            "vir_max_error_V": float(np.max(np.abs(ev))), "vir_max_error_after_first_sample_V": float(np.max(np.abs(ev[1:]))),
            "measured_tracking_rms_m": float(np.sqrt(np.mean((qg - qm) ** 2))),
            "series": {"t": r.t[:n], "qm": qm, "x": x, "qg": qg, "vir": vir, "u": u}}


# ---------------------------------------------------------------------------- Monte Carlo
class NominalPlant(Controller):
    """A controller built for the nominal (identified) plant: the plant values it takes as known
    (``known(...)``: m, σ's, α) are the identified ones, whatever plant it runs on."""

    def __init__(self, inner: Controller, plant_info):
        self.inner, self.plant_info = inner, plant_info
        self.type, self.equations, self.description = inner.type, inner.equations, inner.description

    def define(self, b):  # pragma: no cover - build() delegates
        self.inner.define(b)

    def channels(self, ch, d):
        return self.inner.channels(ch, d)

    def build(self, section=None, plant=None, prefix: str = "ct_"):
        return self.inner.build(section, self.plant_info, prefix)


def draw_factors(n: int, seed: int) -> np.ndarray:
    """(n, len(MC_PARAMS)) factors, each uniform in [1 − MC_SPREAD, 1 + MC_SPREAD]."""
    return np.random.default_rng(seed).uniform(1.0 - MC_SPREAD, 1.0 + MC_SPREAD, size=(int(n), len(MC_PARAMS)))


def perturbation(sc, factors) -> dict:
    """Overrides of the twin scenario ``sc`` for one draw of :data:`MC_PARAMS` factors."""
    f = dict(zip(MC_PARAMS, map(float, factors)))
    fc = sc.get("friction.fc") * f["Fc"]
    return {"plant.m": sc.get("plant.m") * f["M"], "friction.sigma2": sc.get("friction.sigma2") * f["Fv"],
            "friction.fc": fc, "friction.fs": fc, "disturbance.amplitude": sc.get("disturbance.amplitude") * f["offset"],
            "friction.sigma0": sc.get("friction.sigma0") * f["sigma0"], "friction.sigma1": sc.get("friction.sigma1") * f["sigma1"]}


def run_design(design: str, data_dir, factors=None, keep=False, gains=None) -> dict:
    """One run of ``emps/<design>`` (nominal, or the plant scaled by ``factors``; at ``gains``,
    controller overrides, when given); never raises for a diverged or failed run (``status``)."""

    sc = emps_scenario(design, data_dir, **(gains or {}))
    nom = compile_scenario(sc)
    ctl = NominalPlant(resolve(sc.get("controller.type")), PlantInfo(nom.m, nom.friction))
    ov = {} if factors is None else perturbation(sc, factors)
    row = {"design": design, "sample": -1, **{f"f_{k}": (1.0 if factors is None else float(f))
                                              for k, f in zip(MC_PARAMS, factors if factors is not None else [1] * 6)}}
    t0 = time.perf_counter()
    try:
        r = fl.simulate(sc, controller=ctl, **ov)
    except fl.DivergenceError as exc:
        row.update(status="diverged", message=str(exc)[:200])
    except fl.SolverError as exc:
        row.update(status="solver_failed", message=str(exc)[:200])
    else:
        u_max = sc.get("actuator.u_max")
        sat = 100.0 * float(np.mean(np.abs(r["u_cmd"]) >= u_max))
        status, message = r.status, r.info.get("status_message", "")      # the verdict of every run
        if status == "ok" and sat > SATURATED_PERCENT:                      # and the study's whole-run rule
            status, message = "saturated", f"the command is at the force limit on {sat:.3g} % of the samples"
        row.update(status=status, rms_e=r.metrics["rms_e"], max_abs_e=r.metrics["max_abs_e"], rms_u=r.metrics["rms_u"],
                   max_abs_u=r.metrics["max_abs_u"], tv_u=r.metrics["tv_u"], saturated_percent=sat, message=message)
        if keep:
            row["result"] = r
    row["wall_s"] = time.perf_counter() - t0
    return row


def _task(args):
    design, data_dir, j, factors, gains, force = args
    with budget.forcing(force):      # a forced study forces its runs, in a worker process too
        row = run_design(design, data_dir, factors, gains=gains)
    row["sample"] = j
    return row


def monte_carlo(designs, n: int, seed: int, data_dir=None, jobs: int = 1, progress=None, gains=None) -> list[dict]:
    """Every design on ``n`` perturbed plants (:func:`draw_factors`, the same for all designs), at
    ``gains[design]`` (controller overrides) when given."""
    d = str(find_data(data_dir))
    F = draw_factors(n, seed)
    tasks = [(des, d, j, F[j], (gains or {}).get(des), budget.forced()) for des in designs for j in range(n)]
    if jobs > 1 and len(tasks) > 1:
        done = {}
        for i, row in pool_map(_task, tasks, jobs):      # workers that leave Ctrl-C to this process
            done[i] = row
            if progress:
                progress(f"{row['design']} #{row['sample']}")
        return [done[i] for i in range(len(tasks))]     # in task order, whatever finished first
    rows = []
    for t in tasks:
        rows.append(_task(t))
        if progress:
            progress(f"{t[0]} #{t[2]}")
    return rows


def rank(nominal: dict, mc_rows: list[dict]) -> list[dict]:
    """The ranking rows: nominal rms/max error and effort, Monte Carlo median and worst (over the
    runs that completed), failures (diverged, solver failed or saturated); sorted by the nominal
    run's failure, the Monte Carlo failures, then the Monte Carlo median rms error (the nominal
    one without a Monte Carlo)."""
    out = []
    for des, nom in nominal.items():
        rs = [r for r in mc_rows if r["design"] == des]
        ok = [r for r in rs if "rms_e" in r]            # completed (ok or saturated)
        rms = np.array([r["rms_e"] for r in ok]) if ok else np.array([])
        kinds = sorted({r["status"] for r in rs if r["status"] != "ok"})
        row = {"design": des, "chapter": DESIGNS[des], "status": nom["status"],
               "rms_e": nom.get("rms_e"), "max_abs_e": nom.get("max_abs_e"), "rms_u": nom.get("rms_u"),
               "tv_u": nom.get("tv_u"), "saturated_percent": nom.get("saturated_percent"), "mc_runs": len(rs),
               "mc_failures": sum(r["status"] != "ok" for r in rs), "mc_failure_kinds": kinds,
               "mc_median_rms_e": float(np.median(rms)) if ok else None,
               "mc_p95_rms_e": float(np.percentile(rms, 95)) if ok else None,
               "mc_worst_max_abs_e": float(max(r["max_abs_e"] for r in ok)) if ok else None,
               "mc_median_rms_u": float(np.median([r["rms_u"] for r in ok])) if ok else None}
        out.append(row)
    inf = float("inf")

    def key(r):
        score = r["mc_median_rms_e"] if r["mc_runs"] else r["rms_e"]
        return (r["status"] != "ok", r["mc_failures"], inf if score is None else score)
    out.sort(key=key)
    for i, r in enumerate(out, 1):
        r["rank"] = i
    return out


# ---------------------------------------------------------------------------- the study
def tune_designs(designs, data_dir, out_dir, trials: int, jobs: int = 1, progress=None) -> dict:
    """design → its tuning entry (:func:`frictionlab.study.tuned.tuned_gains`, cached in ``out_dir``):
    the declared tunable gains of ``emps/<design>`` searched over [rule/``TUNE_SPAN``,
    rule·``TUNE_SPAN``] around the tuning rule's values, objective ``rms_e`` (the ranking's) on the
    nominal twin; the entry's ``source`` is "tuned" or "cache"."""
    items = [(f"emps/{des}", emps_scenario(des, data_dir)) for des in designs]
    entries, stats = tuned_gains(items, out_dir, trials, 0, jobs, progress, objective="rms_e", span=TUNE_SPAN)
    return {des: {**entries[f"emps/{des}"], "source": "tuned" if f"emps/{des}" in stats["tuned"] else "cache"}
            for des in designs}


def _tune_for_study(designs, d, out_dir, trials, jobs, progress):
    """(design → tuned gains, design → what the summary records of its tuning)."""
    if out_dir is None:
        raise ConfigError("a tuned EMPS study needs an output folder (the cache of its tuned gains)")
    gains, info = {}, {}
    for des, e in tune_designs(designs, d, out_dir, trials, jobs, progress).items():
        gains[des] = e["gains"]
        rule = run_design(des, d)
        info[des] = {"gains": e["gains"], "note": e["note"], "source": e["source"], "rule_status": rule["status"],
                     "rule_rms_e": rule.get("rms_e")}
    return gains, info


def run_study(out_dir=None, data_dir=None, n: int = 50, seed: int = 2019, jobs: int = 1, designs=None,
              progress=None, tuned: int | None = None, force: bool = False) -> dict:
    """Validate the twin, run every design nominally and over an ``n``-sample Monte Carlo; write
    the outputs into ``out_dir`` when given (module docstring).  Returns the summary dict.

    A study whose :func:`estimate` exceeds the budget's limits is refused before any work
    (:func:`check`) unless ``force``.

    ``tuned`` (trials): first tune every design on the twin (:func:`tune_designs`, cached in
    ``out_dir``) and rank at the tuned gains; the summary's ``tuned`` holds each design's gains
    and its nominal rms e at the rule's gains."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"seed must be an integer >= 0 (numpy's default_rng), got {short(seed)}")
    d = find_data(data_dir)
    designs = list(designs or DESIGNS)
    for des in designs:
        if des not in DESIGNS:
            raise DataError(f"unknown EMPS design {des!r} (known: {', '.join(DESIGNS)})")
    check(designs, n, jobs, tuned, d, force)
    with budget.forcing(force):
        return _study(out_dir, d, n, seed, jobs, designs, progress, tuned)


def _study(out_dir, d, n, seed, jobs, designs, progress, tuned) -> dict:
    t0 = time.perf_counter()
    fx = data_facts(d)
    ident = identify_twin(d)
    tuning = {des: tuned_controller(des, fx, ident)[1] for des in designs}
    val = validate(d)
    if progress:
        progress("validation")
    gains, tuning_info = _tune_for_study(designs, d, out_dir, tuned, jobs, progress) if tuned else ({}, {})
    nominal, keep = {}, {}
    for des in designs:
        row = run_design(des, d, keep=True, gains=gains.get(des))
        r = row.pop("result", None)
        if r is not None:
            keep[des] = {"t": r.t, "e": r["e"], "u": r["u"]}
        nominal[des] = row
        if progress:
            progress(f"{des} nominal")
    mc = monte_carlo(designs, n, seed, d, jobs, progress, gains) if n > 0 else []
    ranking = rank(nominal, mc)
    summary = {"data_dir": str(d), "facts": fx, "validation": {k: v for k, v in val.items() if k != "series"},
               "n_monte_carlo": int(n), "seed": int(seed), "spread": MC_SPREAD, "parameters": list(MC_PARAMS),
               "ranking": ranking, "nominal": nominal, "wall_s": time.perf_counter() - t0,
               "identified": ident, "tuning": tuning,
               "controllers": {des: emps_scenario(des, d, **gains.get(des, {})).data["controller"] for des in designs},
               "tuned": {"trials": int(tuned), "span": TUNE_SPAN, "designs": tuning_info} if tuned else None}
    if out_dir is not None:
        write_outputs(summary, mc, val, keep, out_dir)
    summary["monte_carlo"] = mc
    return summary


#: memory a Monte Carlo row takes in the study's process: its dict of metrics, factors, status and
#: message with their share of the pool's bookkeeping (docs/engine.md, "Runaway work")
ROW_BYTES = 2.0e3
#: resident memory of the study's own process and of each worker process (numba, the kernels, the
#: data; measured 0.40 GB and 0.33 GB with two designs)
PROCESS_BYTES = 4.5e8
WORKER_BYTES = 3.5e8


def estimate(designs, n: int, jobs: int = 1, tuned: int | None = None, data_dir=None) -> dict:
    """Up-front cost of a study: ``runs`` (nominal, ``n`` Monte Carlo samples and, with ``tuned``
    trials, the tuning runs and the rule's run, per design), ``seconds`` (each design's run by
    :func:`frictionlab.sim.budget.estimate`, the Monte Carlo and the tuning on ``jobs`` workers)
    and ``memory_bytes`` (the processes, one output grid per worker, :data:`ROW_BYTES` per run)."""
    d = find_data(data_dir)
    jobs = max(1, int(jobs))
    runs, seconds, grid = 0, 0.0, 0.0
    per_design = 1 + int(n) + ((int(tuned) + 1) if tuned else 0)
    for des in designs:
        est = budget.estimate(compile_scenario(emps_scenario(des, d)))
        runs += per_design
        seconds += est.seconds * (1 + (per_design - 1) / jobs)
        grid = max(grid, est.memory_bytes)
    memory = PROCESS_BYTES + (jobs * WORKER_BYTES if jobs > 1 else 0.0) + jobs * grid + runs * ROW_BYTES
    return {"runs": runs, "designs": len(designs), "samples": int(n), "jobs": jobs, "seconds": seconds,
            "memory_bytes": memory}


def check(designs, n: int, jobs: int = 1, tuned: int | None = None, data_dir=None, force: bool = False) -> dict:
    """Refuse (ConfigError, one line with the estimate) a study whose :func:`estimate` exceeds
    :data:`~frictionlab.sim.budget.REFUSE_SECONDS` or :data:`~frictionlab.sim.budget.REFUSE_BYTES`,
    unless forced (``force``, ``--force``, :func:`~frictionlab.sim.budget.forcing`)."""
    e = estimate(designs, n, jobs, tuned, data_dir)
    over = []
    if e["seconds"] > budget.REFUSE_SECONDS:
        over.append(f"longer than {budget.human_time(budget.REFUSE_SECONDS)}")
    if e["memory_bytes"] > budget.REFUSE_BYTES:
        over.append(f"more memory than {budget.human_bytes(budget.REFUSE_BYTES)}")
    if over and not (force or budget.forced()):
        raise ConfigError(f"study emps: {e['runs']:,} runs ({e['designs']} designs × (1 + {n:,} samples"
                          f"{' + tuning' if tuned else ''})) ≈ {budget.human_time(e['seconds'])} on {e['jobs']} "
                          f"worker(s), memory ≈ {budget.human_bytes(e['memory_bytes'])} — {' and '.join(over)}: use "
                          f"fewer --samples or designs (--only) or more --jobs; --force (force=True) runs it anyway")
    return e


def _g(v, fmt=".3g"):
    return "—" if v is None else format(v, fmt)


def to_markdown(summary: dict) -> str:
    v, fx = summary["validation"], summary["facts"]
    lines = ["## The EMPS digital twin", "",
             f"Twin of the EMPS axis ({DATA_FILE}): M, Fv, Fc, offset by IDIM-LS, LuGre "
             f"presliding fitted, T_s = {fx['Ts'] * 1e3:.4g} ms, encoder {fx['resolution']:.3g} m, force limit "
             f"{fx['u_max']:.4g} N, reference qg ({fx['t_end']:.4g} s).", ""]
    idn = summary.get("identified")
    if idn:
        ci0, ci1 = idn["ci95"]["sigma0"], idn["ci95"]["sigma1"]
        sd = idn["std"]
        lines += [f"Identified: M = {idn['M']:.5g} ± {sd['M']:.2g} kg, Fv = {idn['Fv']:.5g} ± {sd['Fv']:.2g} N·s/m, "
                  f"Fc = {idn['Fc']:.5g} ± {sd['Fc']:.2g} N, offset = {idn['offset']:.4g} ± {sd['offset']:.2g} N "
                  f"(IDIM-LS, ± one standard deviation); σ0 = {idn['sigma0']:.4g} N/m (95 % CI {ci0[0]:.3g} … "
                  f"{ci0[1]:.3g}), σ1 = {idn['sigma1']:.4g} N·s/m (95 % CI {ci1[0]:.3g} … {ci1[1]:.3g}) by the LuGre "
                  "force fit with fc = fs = Fc, σ2 = Fv.", ""]
    lines += [
             "**Validation** (emps/cascade — the drive's own P/P cascade, kp = "
             f"{fx['kp']:g}, kv = {fx['kv']:g}, gtau = {fx['gtau']:.6g}, against DATA_EMPS.mat, {v['samples']} samples):",
             "",
             "| quantity | error |", "|---|---:|",
             f"| motor position qm: max | {v['q_max_error_m'] * 1e6:.3g} µm |",
             f"| motor position qm: rms | {v['q_rms_error_m'] * 1e6:.3g} µm |",
             f"| tracking error qg − qm (measured rms {v['measured_tracking_rms_m'] * 1e6:.3g} µm): relative | "
             f"{v['tracking_error_relative_error_percent']:.3g} % |",
             f"| controller output vir: relative | {v['vir_relative_error_percent']:.3g} % |",
             f"| controller output vir: rms | {v['vir_rms_error_V']:.3g} V |",
             f"| controller output vir: max (first sample; after it) | {v['vir_max_error_V']:.3g} V; "
             f"{v['vir_max_error_after_first_sample_V']:.3g} V |", "",
             f"**Ranking** on the twin: nominal plant, and a Monte Carlo of {summary['n_monte_carlo']} plants with "
             f"{', '.join(summary['parameters'])} each × U[{1 - summary['spread']:g}, {1 + summary['spread']:g}] "
             f"(seed {summary['seed']}; the controllers keep the identified values). e = x − x_d (m) over the "
             "whole record, each design starting on the reference; effort: rms u and total variation of u (N); sat: "
             f"samples with the command at the force limit. A failure: diverged, solver failed, or saturated (sat > "
             f"{SATURATED_PERCENT:g} %: the loop is held by the limiter). Sorted by failures, then the Monte Carlo "
             "median rms e. For comparison, the drive's own cascade (no velocity feed-forward) tracks qg with rms "
             f"{v['measured_tracking_rms_m'] * 1e6:.3g} µm (measured).", "",
             "| rank | design | rms e (m) | max abs e (m) | rms u (N) | TV u (N) | sat % | MC median rms e (m) | "
             "MC p95 rms e (m) | MC worst max abs e (m) | MC failures |",
             "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in summary["ranking"]:
        nom = "" if r["status"] == "ok" else f" ({r['status']})"
        kinds = f" ({', '.join(r['mc_failure_kinds'])})" if r.get("mc_failure_kinds") else ""
        lines.append(f"| {r['rank']} | {r['design']}{nom} | {_g(r['rms_e'])} | {_g(r['max_abs_e'])} | {_g(r['rms_u'])} | "
                     f"{_g(r['tv_u'])} | {_g(r['saturated_percent'], '.3g')} | {_g(r['mc_median_rms_e'])} | "
                     f"{_g(r['mc_p95_rms_e'])} | {_g(r['mc_worst_max_abs_e'])} | {r['mc_failures']}/{r['mc_runs']}{kinds} |")
    lines += [*_tuned_markdown(summary), "", "Tuning rule: every design starts from its chapter scenario; λ = kp, k1 = c1 = gtau·kv (the drive's "
              "feedback); masses × M/m; friction a design knows = the identified values; force bounds × Fc/fc; k_i × "
              "(k1λ)_EMPS/(k1λ)_chapter; Q-filter rate × (k1/m)_EMPS/(k1/m)_chapter; adaptation gains × (ψ_ch/ψ_EMPS)² "
              "(k1_EMPS/k1_ch)² (m/M), ψ the rms regressor along each desired trajectory (the chapter's "
              "adaptation-to-loop rate ratio kept); RBF centres mapped onto the EMPS motion box, σ² × s_x s_v; the "
              "discretization of servo/1khz (see frictionlab.study.emps).", ""]
    if summary.get("tuning"):
        lines += ["### How each design was tuned", ""]
        for des, notes in summary["tuning"].items():
            lines.append(f"- **{des}** (from {DESIGNS[des]}): " + "; ".join(notes))
        lines.append("")
    return "\n".join(lines) + "\n"


def _tuned_markdown(summary: dict) -> list[str]:
    """The ``--tuned`` section: each design's nominal rms e at the rule's and at the tuned gains."""
    t = summary.get("tuned")
    if not t:
        return []
    nom = summary["nominal"]
    lines = ["", f"**At tuned gains** (the ranking above): every design's declared tunable gains tuned on the nominal "
             f"twin by frictionlab tune ({t['trials']} trials, TPE, the rule's gains as trial 0, each gain within "
             f"×/÷{t['span']:g} of the rule's value, objective rms e over the whole record; a candidate whose run is "
             "not ok scores as failed), cached in tuned_gains.json. Nominal rms e (m) and verdict:", "",
             "| design | at the rule's gains | at tuned gains | tuned gains | |", "|---|---:|---:|---|---|"]
    for des, info in t["designs"].items():
        rule = "—" if info["rule_rms_e"] is None else f"{info['rule_rms_e']:.3g}"
        tun = "—" if nom[des].get("rms_e") is None else f"{nom[des]['rms_e']:.3g}"
        g = ", ".join(f"{k.removeprefix('controller.')} = {v:.4g}" for k, v in info["gains"].items()) or "(rule's)"
        lines.append(f"| {des} | {rule} {info['rule_status']} | {tun} {nom[des]['status']} | {g} | "
                     f"{info['source']}{'; ' + info['note'] if info['note'] else ''} |")
    return lines


def write_outputs(summary, mc_rows, val, keep, out_dir) -> dict:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"md": out / "emps.md", "json": out / "emps.json", "csv": out / "emps_runs.csv"}
    paths["md"].write_text("# EMPS digital twin study\n\n" + to_markdown(summary), encoding="utf-8")
    paths["json"].write_text(json.dumps(summary, indent=1, default=float), encoding="utf-8")
    cols = ["design", "sample", *[f"f_{k}" for k in MC_PARAMS], "status", "rms_e", "max_abs_e", "rms_u", "max_abs_u",
            "tv_u", "saturated_percent", "wall_s", "message"]
    with open(paths["csv"], "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in [*summary["nominal"].values(), *mc_rows]:
            w.writerow(r)
    paths.update(figures(summary, mc_rows, val, keep, out))
    return paths


def figures(summary, mc_rows, val, keep, out: Path) -> dict:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    paths = {}
    s = val["series"]
    fig = Figure(figsize=(10, 8.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 1, sharex=True)
    ax[0].plot(s["t"], s["qg"], "k--", lw=0.8, label="reference qg")
    ax[0].plot(s["t"], s["qm"], lw=1.0, label="measured qm")
    ax[0].plot(s["t"], s["x"], lw=0.8, label="twin")
    ax[0].set_ylabel("position (m)")
    ax[0].legend(fontsize="small")
    ax[1].plot(s["t"], 1e6 * (s["qg"] - s["qm"]), lw=0.8, label="measured qg − qm")
    ax[1].plot(s["t"], 1e6 * (s["qg"] - s["x"]), lw=0.8, label="twin qg − x")
    ax[1].set_ylabel("tracking error (µm)")
    ax[1].legend(fontsize="small")
    ax[2].plot(s["t"], s["vir"], lw=0.8, label="measured vir")
    ax[2].plot(s["t"], s["u"], lw=0.8, label="twin vir")
    ax[2].set_ylabel("controller output (V)")
    ax[2].legend(fontsize="small")
    ax[3].plot(s["t"], 1e6 * (s["qm"] - s["x"]), lw=0.7, color="C3")
    ax[3].set_ylabel("measured − twin (µm)")
    ax[3].set_xlabel("t (s)")
    v = summary["validation"]
    fig.suptitle(f"EMPS twin under the drive's cascade: max |Δqm| {v['q_max_error_m'] * 1e6:.3g} µm, vir error "
                 f"{v['vir_relative_error_percent']:.3g} %")
    paths["validation_png"] = out / "emps_validation.png"
    fig.savefig(paths["validation_png"], dpi=110)

    fig = Figure(figsize=(10, 5.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    order = [r["design"] for r in summary["ranking"]]
    for i, des in enumerate(order):
        for status, color in (("ok", "0.5"), ("saturated", "C1")):
            vals = [r["rms_e"] for r in mc_rows if r["design"] == des and r["status"] == status]
            if vals:
                ax.plot(np.full(len(vals), i) + np.linspace(-0.2, 0.2, len(vals)), vals, ".", ms=3, color=color)
        nom = summary["nominal"][des]
        if "rms_e" in nom:
            ax.plot([i], [nom["rms_e"]], "*", ms=10, color="r" if nom["status"] == "ok" else "C1")
        nf = sum(1 for r in mc_rows if r["design"] == des and r["status"] != "ok")
        if nf:
            ax.annotate(f"{nf} failed", (i, 1), xycoords=("data", "axes fraction"), ha="center", va="top",
                        fontsize="x-small", color="r")
    ax.set_xticks(range(len(order)), order, rotation=45, ha="right")
    ax.set_yscale("log")
    ax.set_ylabel("rms e (m)")
    ax.set_title(f"EMPS twin: rms tracking error, nominal (★) and {summary['n_monte_carlo']} plants ±"
                 f"{100 * summary['spread']:g} % (·); orange: saturated (held by the force limit)")
    ax.grid(True, which="both", alpha=0.3)
    paths["ranking_png"] = out / "emps_ranking.png"
    fig.savefig(paths["ranking_png"], dpi=110)

    fig = Figure(figsize=(10, 5.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for des in order[:6]:
        if des in keep:
            ax.plot(keep[des]["t"], 1e6 * keep[des]["e"], lw=0.7, label=des)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("e = x − x_d (µm)")
    ax.set_title("EMPS twin, nominal plant: tracking error of the six best designs (the drive's own cascade: "
                 f"rms {summary['validation']['measured_tracking_rms_m'] * 1e6:.3g} µm)")
    ax.legend(fontsize="small", ncol=2)
    ax.grid(True, alpha=0.3)
    paths["errors_png"] = out / "emps_errors.png"
    fig.savefig(paths["errors_png"], dpi=110)
    return paths


def to_html(study_dir) -> str:
    """The report section of a ``frictionlab study emps`` folder (figures embedded as base64);
    '' when the folder holds no study."""
    import base64

    study_dir = Path(study_dir)
    js = study_dir / "emps.json"
    if not js.is_file():
        return ""
    summary = json.loads(js.read_text(encoding="utf-8"))
    md = to_markdown(summary)
    parts = ["<h2 id='emps'>The EMPS digital twin</h2>"]
    para, table, items = [], [], []

    def flush():
        if table:
            parts.append(_md_table_html(table))
            table.clear()
        if para:
            parts.append("<p>" + html.escape(" ".join(para)).replace("**", "") + "</p>")
            para.clear()
        if items:
            parts.append("<ul class='small'>" + "".join(f"<li>{html.escape(i).replace('**', '')}</li>" for i in items)
                         + "</ul>")
            items.clear()
    for line in md.splitlines()[2:]:
        if line.startswith("|"):
            table.append(line)
        elif line.startswith("### "):
            flush()
            parts.append(f"<h3>{html.escape(line[4:])}</h3>")
        elif line.startswith("- "):
            items.append(line[2:])
        elif line.strip():
            para.append(line)
        else:
            flush()
    flush()
    for png, cap in (("emps_validation.png", "The twin under the drive's cascade against the measurement"),
                     ("emps_ranking.png", "rms tracking error per design: nominal and Monte Carlo"),
                     ("emps_errors.png", "Tracking error of the best designs, nominal plant")):
        p = study_dir / png
        if p.is_file():
            b64 = base64.b64encode(p.read_bytes()).decode("ascii")
            parts.append(f"<figure><img alt='{html.escape(cap)}' src='data:image/png;base64,{b64}'>"
                         f"<figcaption>{html.escape(cap)}</figcaption></figure>")
    return "\n".join(parts)


def _md_table_html(lines) -> str:
    rows = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines]
    head, body = rows[0], [r for r in rows[2:]]
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in body)
    return f"<table><tr>{h}</tr>{b}</table>"
