"""The Engine protocol (design.md, "Interfaces").

An engine is built from a :class:`refmodel.robot.Robot` and evaluates quantities at one
configuration (arrays of shape (n,)). A method an engine cannot provide raises
``NotImplementedError`` and reports show "not available".

Optional class attributes an engine may declare: ``rotor_models`` (the rotor models it can
represent, default ``("armature",)``), ``derived`` (method names whose value the adapter
computes from the engine's other outputs rather than reads from a native call),
``models_rotor_inertia`` (default True; False for an engine without joint armature
k_r^2 I_m: robots with rotor inertia get "not available" for the quantities it enters, and
the property suite checks such an engine on the same robots with that inertia set to 0). Conventions: J = [J_P; J_O]
of the end-effector origin in base axes; wrench gamma_e = [f_e; mu_e] exerted by the
end-effector on the environment, base axes, moment about p_e.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from refmodel.robot import Robot

#: Each quantity of the protocol -> (engine method, the state fields it takes).
QUANTITY_METHODS: dict[str, tuple[str, tuple[str, ...]]] = {
    "fk": ("fk", ("q",)),
    "J": ("jacobian", ("q",)),
    "M": ("mass_matrix", ("q",)),
    "C": ("coriolis_matrix", ("q", "qd")),
    "bias": ("bias", ("q", "qd")),
    "g": ("gravity", ("q",)),
    "tau": ("inverse_dynamics", ("q", "qd", "qdd")),
    "qdd": ("forward_dynamics", ("q", "qd", "tau")),
    "static_torque": ("static_torque", ("q", "wrench")),
    "T": ("kinetic_energy", ("q", "qd")),
    "U": ("potential_energy", ("q",)),
}


#: Engine methods whose value contains the joint armature diag(k_r^2 I_m) (Siciliano 7.1.2):
#: what an engine with ``models_rotor_inertia = False`` cannot give on a robot with rotor
#: inertia (C, g, bias and U do not contain the constant diagonal term).
ARMATURE_METHODS = frozenset({"mass_matrix", "inverse_dynamics", "forward_dynamics", "kinetic_energy"})


@runtime_checkable
class Engine(Protocol):
    """What every engine adapter provides (shapes for a robot with n joints)."""

    name: str
    robot: Robot

    def fk(self, q: np.ndarray) -> np.ndarray:
        """End-effector pose T_e^b, (4, 4)."""
        ...

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Geometric Jacobian [J_P; J_O] in base axes, (6, n)."""
        ...

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix B(q), (n, n)."""
        ...

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C(q, qd) qd + g(q), (n,)."""
        ...

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g(q) = (dU/dq)^T, (n,)."""
        ...

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Christoffel C(q, qd), (n, n)."""
        ...

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g, (n,)."""
        ...

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """qdd = B^-1 (tau - tau'), (n,)."""
        ...

    def static_torque(self, q: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        """tau = J^T gamma_e (plus nothing else), (n,)."""
        ...

    def kinetic_energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """T = 1/2 qd^T B qd."""
        ...

    def potential_energy(self, q: np.ndarray) -> float:
        """U(q) = -sum m g0^T p_c."""
        ...
