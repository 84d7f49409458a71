"""The EMPS drive's own controller: a proportional position loop around a proportional
velocity loop (Janot, Gautier & Brunot 2019, the EMPS benchmark), as recorded in the data:

    vir = kv (kp (x_d − x) − ẋ)         (V)          the controller output
    u   = gtau · vir                     (N)          the motor force, drive gain gtau

with x the encoder position and ẋ its backward difference over the 1 kHz sample (the sampled
loop's ``sensor.velocity = "difference"``); ``frictionlab.identify.validate.check_cascade_loop``
shows that this law reproduces the recorded vir of DATA_EMPS.mat to 3.3 %.  In the chapter's
notation it is a PD on r = ė + λe (3.4) with λ = kp and k1 = gtau·kv, less the velocity
feed-forward: u = −k1 r − k1 ẋ_d.  Units: kp 1/s, kv V·s/m, gtau N/V.

A scenario names it ``[controller] type = "frictionlab.controllers.emps:EMPSCascade"``; the
result gets the channel ``vir`` (V) = u_cmd / gtau (sampled loop) or u / gtau.
"""
from __future__ import annotations

from .api import Controller

#: the gains recorded in DATA_EMPS.mat (and DATA_EMPS_PULSES.mat)
EMPS_KP, EMPS_KV, EMPS_GTAU = 160.18, 243.45, 35.15065188248547


class EMPSCascade(Controller):
    """vir = kv (kp (x_d − x) − ẋ), u = gtau vir (module docstring)."""

    type = "emps-cascade"
    equations = "EMPS P/P cascade (Janot, Gautier & Brunot 2019); = PD on r (3.4) with λ = kp, k1 = gtau kv, no ẋ_d"
    description = "the EMPS drive's position/velocity cascade, force = gtau x controller output"
    derived = "emps_vir"

    def define(self, b):
        kp = b.param("kp", EMPS_KP, "1/s", positive=True, doc="position-loop gain: velocity demand per metre of error")
        kv = b.param("kv", EMPS_KV, "V·s/m", positive=True, doc="velocity-loop gain: volts per m/s of velocity error")
        gtau = b.param("gtau", EMPS_GTAU, "N/V", positive=True, doc="drive gain: motor force per volt")
        b.output(gtau * kv * (kp * (b.xd - b.x) - b.v))

