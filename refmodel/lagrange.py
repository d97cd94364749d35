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

from refmodel.jacobians import jacobian_from_poses
from refmodel.kinematics import ChainPoses, chain_poses, check_q
from refmodel.robot import Robot

RotorModel = Literal["full", "armature"]
ROTOR_MODELS = ("full", "armature")


def check_rotor_model(rotor_model: str) -> None:
    """Raise ``ValueError`` unless ``rotor_model`` is ``"full"`` or ``"armature"``."""
    if rotor_model not in ROTOR_MODELS:
        raise ValueError(f"rotor_model: expected 'full' or 'armature', got {rotor_model!r}")


@dataclass(frozen=True)
class LinkJacobians:
    """Per-link kinematic data for a batch of configurations.

    ``p_c`` (..., n, 3) centres of mass; ``R`` (..., n, 3, 3) link rotations R_i;
    ``J`` (..., n, 6, n) partial Jacobians [J_P^(l_i); J_O^(l_i)] of the centres of mass.
    """

    p_c: NDArray
    R: NDArray
    J: NDArray


def link_jacobians(robot: Robot, q: ArrayLike, poses: ChainPoses | None = None) -> LinkJacobians:
    """Centres of mass p_{l_i}, rotations R_i and partial Jacobians J^(l_i) of every link
    (Siciliano 7.1.1): p_{l_i} is a point of body i, so J^(l_i) has columns 1..i only.

    ``q`` (..., n) in rad or m (ignored when ``poses`` of it are given); lengths in m.
    """
    if poses is None:
        poses = chain_poses(robot, q)
    com = np.stack([lk.frame[:3, :3] @ lk.inertial.com + lk.frame[:3, 3] for lk in robot.links])
    p_c = np.einsum("...ij,...j->...i", poses.body[..., :3, :3], com) + poses.body[..., :3, 3]
    R = poses.link[..., :3, :3]
    J = np.stack([jacobian_from_poses(robot, poses, p_c[..., i, :], body=i + 1) for i in range(robot.n)], axis=-3)
    return LinkJacobians(p_c=p_c, R=R, J=J)


def rotor_jacobian(robot: Robot, poses: ChainPoses, i: int) -> NDArray:
    """[J_P^(m); J_O^(m)] (..., 6, n) of the rotor of joint ``i`` (0-based) (design.md "Rotors").

    The rotor sits on the body before joint ``i`` at its origin p (``poses.p[..., i, :]``,
    the textbook p_{i-1} of joint i = ``i`` + 1): J_P^(m) is that point's partial Jacobian
    (columns of the joints before ``i``), J_O^(m) that body's angular columns plus
    k_r z in column ``i`` (the rotor turns k_r times as fast as the joint), zero after it.
    Raises ``ValueError`` if joint ``i`` has no rotor.
    """
    rotor = robot.joints[i].rotor
    if rotor is None:
        raise ValueError(f"i: joint {robot.joints[i].name} has no rotor")
    J = jacobian_from_poses(robot, poses, poses.p[..., i, :], body=i)
    J[..., 3:, i] = rotor.gear_ratio * poses.z[..., i, :]
    return J


def _T(A: NDArray) -> NDArray:
    """A^T over the last two axes."""
    return np.swapaxes(A, -1, -2)


def inertia_matrix(robot: Robot, q: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """B(q), the sum over links and rotors of Siciliano eq. 7.32 (seed 003, "Inertia matrix"),
    shape (..., n, n).

    B(q) = sum_i [ m_li J_P^(li)T J_P^(li) + J_O^(li)T R_i I_li^i R_i^T J_O^(li)
                 + m_mi J_P^(mi)T J_P^(mi) + J_O^(mi)T R_mi I_mi^mi R_mi^T J_O^(mi) ]

    with the rotor tensor R_mi I_mi^mi R_mi^T = I_mi z_{i-1} z_{i-1}^T (its spin inertia;
    the transversal part is in link i-1's data). ``rotor_model="armature"`` replaces the
    rotor rotation term by k_ri^2 I_mi in b_ii. ``q`` (..., n) in rad or m (complex
    accepted: complex step); B in kg m^2 (revolute rows/columns) or kg (prismatic).
    """
    check_rotor_model(rotor_model)
    poses = chain_poses(robot, q)
    lj = link_jacobians(robot, q, poses)
    n = robot.n
    B = np.zeros(poses.ee.shape[:-2] + (n, n), dtype=poses.ee.dtype)
    for i, (link, joint) in enumerate(zip(robot.links, robot.joints)):
        JP_l, JO_l = lj.J[..., i, :3, :], lj.J[..., i, 3:, :]
        I_l = lj.R[..., i, :, :] @ link.inertial.inertia @ _T(lj.R[..., i, :, :])  # R_i I_li^i R_i^T
        link_translation = link.inertial.mass * _T(JP_l) @ JP_l
        link_rotation = _T(JO_l) @ I_l @ JO_l
        rotor_translation = rotor_rotation = np.zeros((n, n))
        r = joint.rotor
        if r is not None:
            J_m = rotor_jacobian(robot, poses, i)
            JP_m, JO_m = J_m[..., :3, :], J_m[..., 3:, :]
            z_m = poses.z[..., i, :]
            I_m = r.inertia * z_m[..., :, None] * z_m[..., None, :]  # R_mi I_mi^mi R_mi^T
            rotor_translation = r.mass * _T(JP_m) @ JP_m
            if rotor_model == "full":
                rotor_rotation = _T(JO_m) @ I_m @ JO_m
            else:
                rotor_rotation = r.gear_ratio**2 * r.inertia * _unit(n, i)
        B = B + link_translation + link_rotation + rotor_translation + rotor_rotation
    return 0.5 * (B + _T(B))  # symmetric to the last bit


def _unit(n: int, i: int) -> NDArray:
    """E_ii (n, n): one in entry (i, i), zero elsewhere."""
    E = np.zeros((n, n))
    E[i, i] = 1.0
    return E


def kinetic_energy(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """T = 1/2 qd^T B(q) qd (seed 003, "Lagrangian"), shape (...), J."""
    qd = check_q(robot, qd, "qd")
    return 0.5 * np.einsum("...i,...ij,...j->...", qd, inertia_matrix(robot, q, rotor_model), qd)


def potential_energy(robot: Robot, q: ArrayLike) -> NDArray:
    """U(q) = -sum_i (m_li g0^T p_li + m_mi g0^T p_mi) (seed 003, "Lagrangian"), shape (...), J.

    Zero at zero height; rotor i sits at p_mi = p_{i-1} (the rotor of joint 1 on the fixed
    base gives the constant :attr:`refmodel.robot.Robot.base_rotor_potential`).
    """
    poses = chain_poses(robot, q)
    p_c = link_jacobians(robot, q, poses).p_c
    m = np.array([lk.inertial.mass for lk in robot.links])
    U = -np.einsum("i,...ia,a->...", m, p_c, robot.gravity)
    for i, m_m in enumerate(robot.rotor_masses):
        if m_m:
            U = U - m_m * (poses.p[..., i, :] @ robot.gravity)
    return U


def gravity(robot: Robot, q: ArrayLike) -> NDArray:
    """g(q) = -sum_i (m_li J_P^(li)T + m_mi J_P^(mi)T) g0 (seed 003, "Taking various
    derivatives"), shape (..., n).

    N m (revolute) or N (prismatic).
    """
    poses = chain_poses(robot, q)
    lj = link_jacobians(robot, q, poses)
    m = np.array([lk.inertial.mass for lk in robot.links])
    g = -np.einsum("i,...iaj,a->...j", m, lj.J[..., :3, :], robot.gravity)
    for i, m_m in enumerate(robot.rotor_masses):
        if m_m:
            JP = rotor_jacobian(robot, poses, i)[..., :3, :]
            g = g - m_m * np.einsum("...aj,a->...j", JP, robot.gravity)
    return g
