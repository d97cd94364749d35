"""Geometric Jacobian and its time derivative (Siciliano 3.1).

Column i of J = [J_P; J_O] (base axes, velocity of the end-effector origin p_e):

.. math::

    \\begin{bmatrix} J_{P_i} \\\\ J_{O_i} \\end{bmatrix} =
    \\begin{cases}
      [z_{i-1};\\ 0] & \\text{prismatic} \\\\
      [z_{i-1} \\times (p_e - p_{i-1});\\ z_{i-1}] & \\text{revolute}
    \\end{cases}

J-dot is exact, from the derivative of each column along the motion:
z-dot_{i-1} = omega_{i-1} x z_{i-1} and p-dot = J_P(point) q-dot, where omega_{i-1} and the
velocity of p_{i-1} involve only joints 1..i-1.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel.kinematics import ChainPoses, chain_poses, check_q
from refmodel.robot import Robot


def jacobian_from_poses(
    robot: Robot, poses: ChainPoses, point: NDArray | None = None, body: int | None = None
) -> NDArray:
    """Geometric Jacobian (..., 6, n) of ``point`` (..., 3) (default p_e), given chain poses.

    ``body`` (1-based, 0 for the fixed base): the point is carried by that body, so only
    joints 1..body move it and the columns from ``body`` on are zero: the partial Jacobians
    J^(l_i) (body i) and J^(m_i) (body i-1) of Siciliano 7.1.1. Default: all n columns.
    """
    z, p = poses.z, poses.p
    pe = poses.ee[..., :3, 3] if point is None else point
    rev = robot.is_revolute
    JP = np.where(rev[:, None], np.cross(z, pe[..., None, :] - p), z)
    JO = np.where(rev[:, None], z, 0.0)
    J = np.swapaxes(np.concatenate([JP, JO], axis=-1), -1, -2)
    if body is None:
        return J
    J = J.copy()
    J[..., :, body:] = 0.0
    return J


def jacobian(robot: Robot, q: ArrayLike) -> NDArray:
    """Geometric Jacobian J(q) of the end-effector in base axes, shape (..., 6, n)."""
    return jacobian_from_poses(robot, chain_poses(robot, q))


def jacobian_dot(robot: Robot, q: ArrayLike, qd: ArrayLike) -> NDArray:
    """Exact time derivative J-dot(q, qd) of the geometric Jacobian, shape (..., 6, n).

    With omega_k = sum_{j<=k} J_O_j qd_j (angular velocity of body k) and v(p) the velocity
    of a point p: revolute column i: d/dt[z x (p_e - p)] = (w x z) x (p_e - p) +
    z x (v_e - v_{p_{i-1}}), d/dt z = w x z, with w = omega_{i-1}; prismatic: [w x z; 0].
    """
    q = check_q(robot, q)
    qd = check_q(robot, qd, "qd")
    poses = chain_poses(robot, q)
    J = jacobian_from_poses(robot, poses)
    n = robot.n
    z, p = poses.z, poses.p
    pe = poses.ee[..., :3, 3]
    rev = robot.is_revolute
    JO_cols = np.swapaxes(J[..., 3:, :], -1, -2) * qd[..., :, None]  # (..., n, 3)
    # omega of the body carrying axis i (bodies 1..i-1): exclusive cumulative sum
    w = np.cumsum(JO_cols, axis=-2) - JO_cols
    ve = np.einsum("...ij,...j->...i", J[..., :3, :], qd)
    # velocity of joint origin p_{i-1}: Jacobian of that point restricted to joints < i
    vp = np.zeros_like(p)
    for i in range(1, n):
        Ji = jacobian_from_poses(robot, poses, point=p[..., i, :])[..., :3, :i]
        vp[..., i, :] = np.einsum("...ij,...j->...i", Ji, qd[..., :i])
    zdot = np.cross(w, z)
    JPd_rev = np.cross(zdot, pe[..., None, :] - p) + np.cross(z, ve[..., None, :] - vp)
    JPd = np.where(rev[:, None], JPd_rev, zdot)
    JOd = np.where(rev[:, None], zdot, 0.0)
    return np.swapaxes(np.concatenate([JPd, JOd], axis=-1), -1, -2)
