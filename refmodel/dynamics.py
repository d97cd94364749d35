"""Equations of motion, inverse and direct dynamics (Siciliano 7.3-7.5).

.. math::

    B(q) \\ddot q + C(q, \\dot q) \\dot q + F_v \\dot q + F_s \\operatorname{sgn}(\\dot q) + g(q)
        = \\tau - J^T(q) h_e

so the torque needed is tau = B qdd + tau' with
tau' = C qd + F_v qd + F_s sgn(qd) + g + J^T h_e, and the direct dynamics is
qdd = B^-1 (tau - tau'). h_e is the wrench [f; mu] the end-effector exerts on the
environment (base axes, moment about p_e): the joints must supply J^T h_e for it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.coriolis import coriolis_matrix
from refmodel.kinematics import check_q
from refmodel.lagrange import RotorModel, gravity, inertia_matrix
from refmodel.robot import Robot
from refmodel.statics import static_torque


def friction(robot: Robot, qd: ArrayLike) -> NDArray:
    """F_v qd + F_s sgn(qd), diagonal viscous and Coulomb coefficients (seed 003, "Equations
    of motion"), shape (..., n).

    ``qd`` (..., n) in rad/s or m/s; N m or N out (:meth:`refmodel.robot.Robot.friction`).
    """
    qd = check_q(robot, qd, "qd")
    return robot.friction(qd)


def bias(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """C(q, qd) qd + g(q) (no friction, no contact), shape (..., n)."""
    qd = check_q(robot, qd, "qd")
    C = coriolis_matrix(robot, q, qd, rotor_model)
    return np.einsum("...ij,...j->...i", C, qd) + gravity(robot, q)


def nonlinear_torque(
    robot: Robot, q: ArrayLike, qd: ArrayLike, h_e: ArrayLike | None = None, rotor_model: RotorModel = "full"
) -> NDArray:
    """tau' = C qd + F_v qd + F_s sgn(qd) + g + J^T h_e, shape (..., n).

    ``h_e`` (..., 6) the end-effector wrench on the environment (None: no contact); the
    contact term J^T h_e is :func:`refmodel.statics.static_torque`.
    """
    t = bias(robot, q, qd, rotor_model) + friction(robot, qd)
    if h_e is not None:
        t = t + static_torque(robot, q, as_batch("h_e", h_e, (6,)))
    return t


def inverse_dynamics(
    robot: Robot,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    h_e: ArrayLike | None = None,
    rotor_model: RotorModel = "full",
) -> NDArray:
    """tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g + J^T h_e (seed 003, "Inverse dynamics"),
    shape (..., n)."""
    qdd = check_q(robot, qdd, "qdd")
    B = inertia_matrix(robot, q, rotor_model)
    return np.einsum("...ij,...j->...i", B, qdd) + nonlinear_torque(robot, q, qd, h_e, rotor_model)


def forward_dynamics(
    robot: Robot,
    q: ArrayLike,
    qd: ArrayLike,
    tau: ArrayLike,
    h_e: ArrayLike | None = None,
    rotor_model: RotorModel = "full",
) -> NDArray:
    """qdd = B^-1(q) (tau - tau'(q, qd)) (seed 003, "Direct dynamics"), by an LU solve per
    sample, shape (..., n)."""
    tau = check_q(robot, tau, "tau")
    B = inertia_matrix(robot, q, rotor_model)
    rhs = tau - nonlinear_torque(robot, q, qd, h_e, rotor_model)
    return np.linalg.solve(B, rhs[..., None])[..., 0]
