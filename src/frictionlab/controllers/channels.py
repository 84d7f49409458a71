"""The result channels the built-in controllers derive from the recorded ones (numpy only).

A controller's :meth:`~frictionlab.controllers.api.Controller.channels` adds channels computed
after the run from the recorded states and the definition's values.  The built-ins declare theirs
by name (``derived = "norm_w"``): the function here, called with the channels and the values by
name, so that a run of a scenario validated before (:mod:`frictionlab.sim.warm`) computes them
without the controller's module (nor sympy).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def norm_w(ch: dict, values: dict) -> dict:
    """‖W‖ (N) of the NN weights ``W_0 … W_{n-1}`` (3.63), when the run has them."""
    ws = [v for k, v in ch.items() if k.startswith("W_") and k[2:].isdigit()]
    return {"W_norm": np.sqrt(np.sum(np.square(ws), axis=0))} if ws else {}


def lugre_case2(ch: dict, values: dict) -> dict:
    """‖W‖ and δ = z + (m/σ1) r (m), the bristle-state error of case 2 (Section 3.3.2)."""
    out = norm_w(ch, values)
    if "z" in ch:
        out["delta"] = ch["z"] + (values["plant_m"] / values["plant_sigma1"]) * ch["r"]
    return out


def dob(ch: dict, values: dict) -> dict:
    """The disturbance observer's estimate d̂ = Q u − m_n ω_q (ẋ − Q ẋ) (N)."""
    if "q_u" in ch:
        return {"d_hat": ch["q_u"] - values["m_n"] * 2 * math.pi * values["q_hz"] * (ch["v"] - ch["q_v"])}
    return {}


def emps_vir(ch: dict, values: dict) -> dict:
    """The EMPS drive's voltage vir = u / gtau (V), of the commanded force in the sampled loop."""
    return {"vir": (ch["u_cmd"] if "u_cmd" in ch else ch["u"]) / values["gtau"]}


#: the derived channels by the name a controller declares
DERIVED = {"norm_w": norm_w, "lugre_case2": lugre_case2, "dob": dob, "emps_vir": emps_vir}


@dataclass(frozen=True)
class DerivedChannels:
    """A built-in controller's derived channels by name, standing in for the controller object
    in a stored scenario: :meth:`channels` as the controller's own."""

    name: str

    def channels(self, ch: dict, d) -> dict:
        return DERIVED[self.name](ch, d.values_by_name())
