"""The reference implementation behind the Engine protocol (trailing underscore: does not
shadow the ``refmodel`` package). Every method takes one configuration (n,) or a batch
(..., n): the batched refmodel functions.

``method`` selects the implementation: ``"fast"`` (default) the recursive algorithms of
:mod:`refmodel.fast` (CRBA, RNEA, the Christoffel-consistent Coriolis factorisation; exact
in both rotor models), ``"literal"`` the textbook formulas of :mod:`refmodel.lagrange`,
:mod:`refmodel.coriolis` and :mod:`refmodel.dynamics` that the fast path is tested against.
Per-link quantities (``body_state``) and the energies' definitions are shared.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from refmodel import bodies, coriolis, dynamics, fast, jacobians, kinematics, lagrange, statics
from refmodel.lagrange import RotorModel
from refmodel.robot import Robot

Method = Literal["fast", "literal"]
METHODS = ("fast", "literal")


class RefmodelEngine:
    """refmodel behind the Engine protocol; ``rotor_model`` "full" (textbook) or "armature";
    ``method`` "fast" (recursive, default) or "literal" (the textbook formulas).

    Every method also accepts a batch (leading axes), which the cross-check uses.
    """

    batched = True

    name = "refmodel"
    rotor_models = ("full", "armature")

    def __init__(self, robot: Robot, rotor_model: RotorModel = "full", method: Method = "fast") -> None:
        if method not in METHODS:
            raise ValueError(f"method: expected 'fast' or 'literal', got {method!r}")
        self.robot = robot
        self.rotor_model: RotorModel = rotor_model
        self.method: Method = method
        self._inertials = bodies.augmented_inertials(robot)
        self._fast = method == "fast"

    def fk(self, q: np.ndarray) -> np.ndarray:
        return fast.fk(self.robot, q) if self._fast else kinematics.fk(self.robot, q)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return fast.jacobian(self.robot, q) if self._fast else jacobians.jacobian(self.robot, q)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        f = fast.inertia_matrix if self._fast else lagrange.inertia_matrix
        return f(self.robot, q, self.rotor_model)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return (fast.bias if self._fast else dynamics.bias)(self.robot, q, qd, self.rotor_model)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return (fast.gravity if self._fast else lagrange.gravity)(self.robot, q)

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        f = fast.coriolis_matrix if self._fast else coriolis.coriolis_matrix
        return f(self.robot, q, qd, self.rotor_model)

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        f = fast.inverse_dynamics if self._fast else dynamics.inverse_dynamics
        return f(self.robot, q, qd, qdd, rotor_model=self.rotor_model)

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        f = fast.forward_dynamics if self._fast else dynamics.forward_dynamics
        return f(self.robot, q, qd, tau, rotor_model=self.rotor_model)

    def static_torque(self, q: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        return (fast.static_torque if self._fast else statics.static_torque)(self.robot, q, wrench)

    def kinetic_energy(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        f = fast.kinetic_energy if self._fast else lagrange.kinetic_energy
        return f(self.robot, q, qd, self.rotor_model)

    def potential_energy(self, q: np.ndarray) -> np.ndarray:
        return (fast.potential_energy if self._fast else lagrange.potential_energy)(self.robot, q)

    def body_state(self, q: np.ndarray) -> bodies.BodyState:
        """Per-body world quantities (link poses, augmented masses, COMs, tensors)."""
        return bodies.body_state(self.robot, q, self._inertials)
