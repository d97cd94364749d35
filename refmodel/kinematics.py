"""Direct kinematics of a serial chain (Siciliano 2.8-2.9).

.. math::

    T_n^0(q) = A_1^0(q_1) A_2^1(q_2) \\cdots A_n^{n-1}(q_n), \\qquad
    T_e^b(q) = T_0^b \\, T_n^0(q) \\, T_e^n

In the internal chain (see :mod:`refmodel.robot`) body j has pose
X_b,j = X_b,j-1 placement_j Jz(q_j). The frame of joint j *before* its motion,
Z_j = X_b,j-1 placement_j, has the joint axis z_{j-1} as its z axis and p_{j-1} as its
origin (DH numbering); link frame i is X_b,i frame_i.

All functions take ``q`` of shape (..., n) (real or complex, for complex-step
differentiation) and return arrays with the same leading axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.robot import Robot
from refmodel.transforms import joint_motion


@dataclass(frozen=True)
class ChainPoses:
    """World (base-axes) poses along the chain for a batch of configurations.

    ``joint`` (..., n, 4, 4): joint frames Z_j before motion (axis z_{j-1}, origin p_{j-1});
    ``body`` (..., n, 4, 4): body frames after motion; ``link`` (..., n, 4, 4): DH link
    frames T_i^b, i = 1..n; ``ee`` (..., 4, 4): end-effector T_e^b.
    """

    joint: NDArray
    body: NDArray
    link: NDArray
    ee: NDArray

    @property
    def z(self) -> NDArray:
        """Joint axes z_{j-1} in base axes, shape (..., n, 3)."""
        return self.joint[..., :3, 2]

    @property
    def p(self) -> NDArray:
        """Joint origins p_{j-1} in base axes, shape (..., n, 3)."""
        return self.joint[..., :3, 3]


def check_q(robot: Robot, q: ArrayLike, name: str = "q") -> NDArray:
    """Validate a batch of joint vectors against the robot's n; returns an array."""
    return as_batch(name, q, (robot.n,), complex_ok=True)


def chain_poses(robot: Robot, q: ArrayLike) -> ChainPoses:
    """All joint, body, link and end-effector frames T^b(q); q of shape (..., n)."""
    q = check_q(robot, q)
    lead = q.shape[:-1]
    X = np.broadcast_to(np.eye(4, dtype=q.dtype), lead + (4, 4))
    joints, bodies, links = [], [], []
    for j, (joint, link) in enumerate(zip(robot.joints, robot.links)):
        Z = X @ joint.placement
        X = Z @ joint_motion(joint.kind, q[..., j])
        joints.append(Z)
        bodies.append(X)
        links.append(X @ link.frame)
    return ChainPoses(
        joint=np.stack(joints, axis=-3),
        body=np.stack(bodies, axis=-3),
        link=np.stack(links, axis=-3),
        ee=X @ robot.ee,
    )


def fk(robot: Robot, q: ArrayLike) -> NDArray:
    """End-effector pose T_e^b(q) = T_0^b T_n^0(q) T_e^n, shape (..., 4, 4)."""
    return chain_poses(robot, q).ee


def frame0(robot: Robot) -> NDArray:
    """Link frame 0 in the base frame, constant (4, 4).

    DH robots: DH frame 0, T_0^b (the placement of joint 1, whose axis is z_0; Siciliano
    2.8.2); MDH and URDF robots: the base frame itself.
    """
    return robot.joints[0].placement if robot.convention == "dh" else robot.base


def link_frames(robot: Robot, q: ArrayLike) -> NDArray:
    """Link frames T_i^b(q) for i = 0..n (frame 0: :func:`frame0`), shape (..., n+1, 4, 4).

    For a DH robot these are the seed's frames: T_i^0 = A_1^0 ... A_i^{i-1}, premultiplied
    by the base transform T_0^b.
    """
    poses = chain_poses(robot, q)
    T_0 = np.broadcast_to(frame0(robot), poses.ee.shape).astype(poses.ee.dtype)
    return np.concatenate([T_0[..., None, :, :], poses.link], axis=-3)
