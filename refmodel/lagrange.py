"""Inertia matrix, kinetic and potential energy and gravity by the Lagrange formulation
(Siciliano 7.1-7.2: "augmented links" with rotors).

.. math::

    B(q) = \\sum_{i=1}^n \\Big( m_{\\ell_i} J_P^{(\\ell_i)T} J_P^{(\\ell_i)}
        + J_O^{(\\ell_i)T} R_i I_{\\ell_i} R_i^T J_O^{(\\ell_i)}
        + m_{m_i} J_P^{(m_i)T} J_P^{(m_i)}
        + J_O^{(m_i)T} R_{m_i} I_{m_i} R_{m_i}^T J_O^{(m_i)} \\Big)

    U(q) = -\\sum_i \\big( m_{\\ell_i} g_0^T p_{\\ell_i} + m_{m_i} g_0^T p_{m_i} \\big), \\qquad
    g(q) = (\\partial U / \\partial q)^T = -\\sum_i \\big(m_{\\ell_i} J_P^{(\\ell_i)T}
        + m_{m_i} J_P^{(m_i)T}\\big) g_0

Partial Jacobians: link i's centre of mass p_{l_i} moves with joints 1..i; column j <= i
is [z_{j-1} x (p_{l_i} - p_{j-1}); z_{j-1}] (revolute) or [z_{j-1}; 0] (prismatic).
Rotor i (motor of joint i, on link i-1 at p_{i-1}, spinning about z_{i-1} with gear ratio
k_ri, design.md "Rotors"): J_P^(m_i) columns j < i as for a point of link i-1 at p_{i-1};
J_O^(m_i) columns j < i as link i-1's, column i = k_ri z_{i-1}. The rotor's tensor is
I_m z_{i-1} z_{i-1}^T: its transversal inertia belongs to link i-1's data (augmented link).

``rotor_model``: ``"full"`` is the textbook model above (coupling terms such as k_r2 I_m2
in b_12 of a planar 2R arm); ``"armature"`` keeps only diag(k_ri^2 I_mi) (what Pinocchio
and MuJoCo model), rotor masses included in both.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel.kinematics import ChainPoses, chain_poses, check_q
from refmodel.robot import Robot

RotorModel = Literal["full", "armature"]
ROTOR_MODELS = ("full", "armature")


@dataclass(frozen=True)
class LinkJacobians:
    """Per-link kinematic data for a batch of configurations.

    ``p_c`` (..., n, 3) centres of mass; ``R`` (..., n, 3, 3) link rotations R_i;
    ``J`` (..., n, 6, n) partial Jacobians [J_P^(l_i); J_O^(l_i)] of the centres of mass.
    """

    p_c: NDArray
    R: NDArray
    J: NDArray


def _point_jacobian(robot: Robot, poses: ChainPoses, point: NDArray, upto: int) -> NDArray:
    """[J_P; J_O] (..., 6, n) of ``point`` rigidly attached to body ``upto`` (1-based)."""
    z, p = poses.z, poses.p
    rev = robot.is_revolute
    JP = np.where(rev[:, None], np.cross(z, point[..., None, :] - p), z)
    JO = np.where(rev[:, None], z, 0.0)
    J = np.swapaxes(np.concatenate([JP, JO], axis=-1), -1, -2).copy()
    J[..., :, upto:] = 0.0
    return J


def link_jacobians(robot: Robot, q: ArrayLike, poses: ChainPoses | None = None) -> LinkJacobians:
    """Centres of mass, rotations and partial Jacobians of every link (Siciliano 7.1.1)."""
    if poses is None:
        poses = chain_poses(robot, q)
    com = np.stack([lk.frame[:3, :3] @ lk.inertial.com + lk.frame[:3, 3] for lk in robot.links])
    p_c = np.einsum("...ij,...j->...i", poses.body[..., :3, :3], com) + poses.body[..., :3, 3]
    R = poses.link[..., :3, :3]
    J = np.stack([_point_jacobian(robot, poses, p_c[..., i, :], i + 1) for i in range(robot.n)], axis=-3)
    return LinkJacobians(p_c=p_c, R=R, J=J)


def _rotor_terms(robot: Robot, poses: ChainPoses, rotor_model: RotorModel) -> NDArray:
    """Rotor contributions to B (spin inertia and rotor mass), shape (..., n, n)."""
    n = robot.n
    lead = poses.ee.shape[:-2]
    B = np.zeros(lead + (n, n), dtype=poses.ee.dtype)
    for i, joint in enumerate(robot.joints):
        r = joint.rotor
        if r is None:
            continue
        if rotor_model == "armature":
            B[..., i, i] += r.gear_ratio**2 * r.inertia
        else:
            JO = _point_jacobian(robot, poses, poses.p[..., i, :], i)[..., 3:, :]
            JO[..., :, i] = r.gear_ratio * poses.z[..., i, :]
            zJ = np.einsum("...k,...kj->...j", poses.z[..., i, :], JO)  # z_m^T J_O^(m_i)
            B += r.inertia * zJ[..., :, None] * zJ[..., None, :]
        if r.mass:
            JP = _point_jacobian(robot, poses, poses.p[..., i, :], i)[..., :3, :]
            B += r.mass * np.swapaxes(JP, -1, -2) @ JP
    return B


def inertia_matrix(robot: Robot, q: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """B(q) of the seed's formula over links and rotors, shape (..., n, n)."""
    _check_rotor_model(rotor_model)
    poses = chain_poses(robot, q)
    lj = link_jacobians(robot, q, poses)
    m = np.array([lk.inertial.mass for lk in robot.links])
    I_c = np.stack([lk.inertial.inertia for lk in robot.links])  # in link-frame axes
    I_w = lj.R @ I_c @ np.swapaxes(lj.R, -1, -2)  # R_i I_i R_i^T
    JP, JO = lj.J[..., :3, :], lj.J[..., 3:, :]
    B = np.einsum("i,...iaj,...iak->...jk", m, JP, JP) + np.einsum("...iaj,...iab,...ibk->...jk", JO, I_w, JO)
    B = B + _rotor_terms(robot, poses, rotor_model)
    return 0.5 * (B + np.swapaxes(B, -1, -2))


def kinetic_energy(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """T = 1/2 qd^T B(q) qd, shape (...)."""
    qd = check_q(robot, qd, "qd")
    return 0.5 * np.einsum("...i,...ij,...j->...", qd, inertia_matrix(robot, q, rotor_model), qd)


def potential_energy(robot: Robot, q: ArrayLike) -> NDArray:
    """U(q) = -sum (m_l g0^T p_l + m_m g0^T p_m), shape (...); zero at zero height."""
    poses = chain_poses(robot, q)
    p_c = link_jacobians(robot, q, poses).p_c
    m = np.array([lk.inertial.mass for lk in robot.links])
    U = -np.einsum("i,...ia,a->...", m, p_c, robot.gravity)
    for i, joint in enumerate(robot.joints):
        if joint.rotor is not None and joint.rotor.mass:
            U = U - joint.rotor.mass * (poses.p[..., i, :] @ robot.gravity)
    return U


def gravity(robot: Robot, q: ArrayLike) -> NDArray:
    """g(q) = -sum_i (m_l J_P^(l_i)T + m_m J_P^(m_i)T) g0, shape (..., n)."""
    poses = chain_poses(robot, q)
    lj = link_jacobians(robot, q, poses)
    m = np.array([lk.inertial.mass for lk in robot.links])
    g = -np.einsum("i,...iaj,a->...j", m, lj.J[..., :3, :], robot.gravity)
    for i, joint in enumerate(robot.joints):
        if joint.rotor is not None and joint.rotor.mass:
            JP = _point_jacobian(robot, poses, poses.p[..., i, :], i)[..., :3, :]
            g = g - joint.rotor.mass * np.einsum("...aj,a->...j", JP, robot.gravity)
    return g


def _check_rotor_model(rotor_model: str) -> None:
    if rotor_model not in ROTOR_MODELS:
        raise ValueError(f"rotor_model: expected 'full' or 'armature', got {rotor_model!r}")
