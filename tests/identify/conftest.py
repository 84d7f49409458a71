"""Shared fixtures of the identification tests: the real EMPS files and a synthetic mass."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from frictionlab.identify import Measurement

EMPS_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "emps"

#: true parameters of the synthetic mass: kg, N·s/m, N, N
TRUE = {"M": 10.0, "Fv": 15.0, "Fc": 5.0, "offset": 0.5}
#: encoder resolution (m) and force-noise standard deviation (N) of the synthetic data
QUANT, FORCE_NOISE = 1e-6, 0.5
#: width of the tanh that stands in for sgn in the simulation, m/s
EPS_V = 1e-4


def synthetic_mass(seed: int = 0, duration: float = 20.0, fs: float = 1000.0, stribeck=None) -> Measurement:
    """Mass with Coulomb + viscous (+ optional Gaussian Stribeck) friction and an offset, driven
    open-loop by a two-tone force; position quantized like an encoder, force with white noise."""
    p = TRUE
    t = np.arange(0.0, duration, 1.0 / fs)

    def u(tt):
        return 40.0 * np.sin(2 * np.pi * 0.5 * tt) + 25.0 * np.sin(2 * np.pi * 1.7 * tt + 0.3)

    def friction(v):
        f = p["Fv"] * v + p["Fc"] * np.tanh(v / EPS_V) + p["offset"]
        if stribeck is not None:
            fs_, vs = stribeck
            f = f + (fs_ - p["Fc"]) * np.tanh(v / EPS_V) * np.exp(-(v / vs) ** 2)
        return f

    sol = solve_ivp(lambda tt, y: [y[1], (u(tt) - friction(y[1])) / p["M"]], (t[0], t[-1]), [0.0, 0.0],
                    method="Radau", t_eval=t, rtol=1e-9, atol=[1e-10, 1e-10])
    rng = np.random.default_rng(seed)
    q = np.round(sol.y[0] / QUANT) * QUANT
    force = u(t) + FORCE_NOISE * rng.standard_normal(t.size)
    # the force is sampled from a continuous u(t) (a force sensor, not a held command): hold none
    return Measurement(t, q, force, source=f"synthetic-{seed}", hold="none")


@pytest.fixture(scope="session")
def emps_paths():
    est, val = EMPS_DIR / "DATA_EMPS.mat", EMPS_DIR / "DATA_EMPS_PULSES.mat"
    if not (est.is_file() and val.is_file()):
        pytest.skip(f"EMPS data not found in {EMPS_DIR}")
    return est, val


@pytest.fixture(scope="session")
def synthetic():
    return synthetic_mass(0), synthetic_mass(1)


def _xl330_dir() -> Path:
    """``../shared/data/xl330`` beside the repository (main), or beside the worktree folder."""
    root = Path(__file__).resolve().parents[2]
    for base in (root.parent, root.parent.parent):
        d = base / "shared" / "data" / "xl330"
        if (d / "processed").is_dir() and (d / "raw").is_dir():
            return d
    return root.parent / "shared" / "data" / "xl330"


#: the ten measured XL-330 logs (bam's, Apache-2.0; see its README)
XL330_DIR = _xl330_dir()


@pytest.fixture(scope="session")
def xl330_dir():
    if not (XL330_DIR / "processed").is_dir():
        pytest.skip(f"XL-330 logs not found in {XL330_DIR}")
    return XL330_DIR
