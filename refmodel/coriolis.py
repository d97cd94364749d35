"""Centrifugal and Coriolis terms from the Christoffel symbols (Siciliano 7.3).

.. math::

    c_{ijk} = \\tfrac12 \\Big( \\frac{\\partial b_{ij}}{\\partial q_k}
              + \\frac{\\partial b_{ik}}{\\partial q_j} - \\frac{\\partial b_{jk}}{\\partial q_i} \\Big),
    \\qquad c_{ij} = \\sum_k c_{ijk} \\dot q_k

With this C, N = B-dot - 2C is skew-symmetric. The seed's other factorisation
(De Luca Q4, S''): c''_ij = sum_k h_ijk qd_k with h_ijk = db_ij/dq_k - 1/2 db_jk/dq_i gives
the same C qd but N'' = B-dot - 2C'' is not skew in general (only qd^T N'' qd = 0).

The derivatives of B are exact: complex-step, dB/dq_k = Im B(q + i h e_k) / h with
h = 1e-30 (no subtraction, so no cancellation: accurate to rounding).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel.kinematics import check_q
from refmodel.lagrange import RotorModel, inertia_matrix
from refmodel.robot import Robot

H = 1e-30


def inertia_matrix_derivative(robot: Robot, q: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """dB/dq as an array D[..., i, j, k] = d b_ij / d q_k, shape (..., n, n, n)."""
    q = check_q(robot, q).real
    n = robot.n
    qc = q[..., None, :] + 1j * H * np.eye(n)  # (..., k, n)
    dB = inertia_matrix(robot, qc, rotor_model).imag / H  # (..., k, i, j)
    return np.moveaxis(dB, -3, -1)


def inertia_matrix_dot(
    robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full"
) -> NDArray:
    """B-dot(q, qd) = sum_k dB/dq_k qd_k, by one complex step along qd, shape (..., n, n)."""
    q = check_q(robot, q).real
    qd = check_q(robot, qd, "qd")
    return inertia_matrix(robot, q + 1j * H * qd, rotor_model).imag / H


def christoffel(robot: Robot, q: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """Christoffel symbols of the first kind c[..., i, j, k] (seed 003, "Elements of C"), shape (..., n, n, n).

    c_ijk = 1/2 (db_ij/dq_k + db_ik/dq_j - db_jk/dq_i): i the row of C (the joint whose
    torque it is), j its column, k the velocity qd_k it multiplies (c_ij = sum_k c_ijk qd_k).
    """
    D = inertia_matrix_derivative(robot, q, rotor_model)  # D_ijk = db_ij/dq_k
    # c_ijk = 1/2 (D_ijk + D_ikj - D_jki): swapaxes gives [i, j, k] -> D_ikj, moveaxis D_jki
    return 0.5 * (D + np.swapaxes(D, -1, -2) - np.moveaxis(D, -1, -3))


def coriolis_matrix(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """C(q, qd) with c_ij = sum_k c_ijk qd_k (B-dot - 2C skew-symmetric), shape (..., n, n)."""
    qd = check_q(robot, qd, "qd")
    return np.einsum("...ijk,...k->...ij", christoffel(robot, q, rotor_model), qd)


def coriolis_matrix_h(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """The factorisation S'' with c''_ij = sum_k h_ijk qd_k, h_ijk = db_ij/dq_k - 1/2 db_jk/dq_i.

    Same C qd as :func:`coriolis_matrix`; B-dot - 2 S'' is not skew-symmetric in general.
    """
    qd = check_q(robot, qd, "qd")
    D = inertia_matrix_derivative(robot, q, rotor_model)
    h = D - 0.5 * np.moveaxis(D, -1, -3)  # h_ijk = D_ijk - 1/2 D_jki
    return np.einsum("...ijk,...k->...ij", h, qd)
