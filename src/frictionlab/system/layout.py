"""Where each named quantity sits in the state y and the parameter vector p of a generated loop."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Layout:
    """Positions of every named quantity in y, p (read-only description)."""

    state_names: tuple          # full y
    n_friction: int
    n_controller: int
    p_friction: slice
    p_controller: slice
    p_traj: int                 # index of the trajectory kind in p
    n_p_fixed: int              # parameters before the trajectory block

    @property
    def n_plant(self) -> int:
        return 2 + self.n_friction

    @property
    def n(self) -> int:
        return self.n_plant + self.n_controller
