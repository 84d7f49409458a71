"""A validated scenario: the plain settings and the definitions the engine runs (no sympy here).

:func:`~frictionlab.scenarios.loader.compile_scenario` makes a :class:`Setup` from a scenario's
sections; :mod:`frictionlab.sim.warm` keeps it (its definitions frozen) for the next run.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Setup:
    """Everything the engine needs, validated.

    Attributes
    ----------
    friction : Definition
        The plant friction model's definition (values by name: ``friction.values_by_name()``).
    controller : Definition
        The controller's definition.
    controller_obj : Controller
        The controller object (for its extra result channels).
    y0_plant : ndarray
        [x, ẋ, friction states…] at t = 0.
    chain : dict
        The sampled loop's sensor, actuator and controller-discretization settings
        (:mod:`frictionlab.sim.sampled`); ideal in the continuous loop.
    dist : tuple
        (kind code, parameters) of the disturbance force (:mod:`frictionlab.disturbances`).
    own_channels : bool
        Whether the controller derives result channels of its own (``Controller.channels``).
    """

    name: str
    m: float
    friction: object
    traj_kind: int
    traj_params: np.ndarray
    y0_plant: np.ndarray
    controller: object
    controller_obj: object
    sim: dict
    chain: dict = field(default_factory=dict)
    dist: tuple = (0, np.zeros(1))
    own_channels: bool = False
