"""The reference implementation behind the Engine protocol (trailing underscore: does not
shadow the ``refmodel`` package). One configuration at a time: the batched refmodel
functions called without a batch axis."""

from __future__ import annotations

import numpy as np

from refmodel import bodies, coriolis, dynamics, jacobians, kinematics, lagrange, statics
from refmodel.lagrange import RotorModel
from refmodel.robot import Robot


class RefmodelEngine:
    """refmodel behind the Engine protocol; ``rotor_model`` "full" (textbook) or "armature".

    Every method also accepts a batch (leading axes), which the cross-check uses.
    """

    batched = True

    name = "refmodel"
    rotor_models = ("full", "armature")

    def __init__(self, robot: Robot, rotor_model: RotorModel = "full") -> None:
        self.robot = robot
        self.rotor_model: RotorModel = rotor_model
        self._inertials = bodies.augmented_inertials(robot)

    def fk(self, q: np.ndarray) -> np.ndarray:
        return kinematics.fk(self.robot, q)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return jacobians.jacobian(self.robot, q)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        return lagrange.inertia_matrix(self.robot, q, self.rotor_model)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return dynamics.bias(self.robot, q, qd, self.rotor_model)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return lagrange.gravity(self.robot, q)

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return coriolis.coriolis_matrix(self.robot, q, qd, self.rotor_model)

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return dynamics.inverse_dynamics(self.robot, q, qd, qdd, rotor_model=self.rotor_model)

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return dynamics.forward_dynamics(self.robot, q, qd, tau, rotor_model=self.rotor_model)

    def static_torque(self, q: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        return statics.static_torque(self.robot, q, wrench)

    def kinetic_energy(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return lagrange.kinetic_energy(self.robot, q, qd, self.rotor_model)

    def potential_energy(self, q: np.ndarray) -> np.ndarray:
        return lagrange.potential_energy(self.robot, q)

    def body_state(self, q: np.ndarray) -> bodies.BodyState:
        """Per-body world quantities (link poses, augmented masses, COMs, tensors)."""
        return bodies.body_state(self.robot, q, self._inertials)
