"""The reference implementation behind the Engine protocol (trailing underscore: does not
shadow the ``refmodel`` package). Dynamic quantities come with the dynamics issue."""

from __future__ import annotations

import numpy as np

from refmodel import jacobians, kinematics, statics
from refmodel.robot import Robot


class RefmodelEngine:
    """refmodel, one configuration at a time (the batched functions with no batch axis)."""

    name = "refmodel"

    def __init__(self, robot: Robot) -> None:
        self.robot = robot

    def fk(self, q: np.ndarray) -> np.ndarray:
        return kinematics.fk(self.robot, q)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return jacobians.jacobian(self.robot, q)

    def static_torque(self, q: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        return statics.static_torque(self.robot, q, wrench)

    def _dynamics(self, *_: object) -> np.ndarray:
        raise NotImplementedError("refmodel dynamics are not built yet (dynamics issue)")

    mass_matrix = bias = gravity = coriolis_matrix = _dynamics
    inverse_dynamics = forward_dynamics = kinetic_energy = potential_energy = _dynamics
