"""Per-body quantities in base axes, for localising discrepancies between engines.

Each moving body i carries its link's inertial data plus the point masses of the rotors
mounted on it (rotor j+1 sits on body j at joint j+1's frame origin, design.md
"Rotors"): the *augmented link* of Siciliano 7.2.4. A rotor on joint 1 sits on the fixed
base and never moves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel.inertia import combine
from refmodel.kinematics import chain_poses
from refmodel.robot import Inertial, Robot


def augmented_inertials(robot: Robot) -> list[Inertial]:
    """Inertial of each body in its body frame (link inertial through link.frame + rotor masses)."""
    out = []
    for i, link in enumerate(robot.links):
        parts: list[tuple[Inertial, ArrayLike]] = [(link.inertial, link.frame)]
        if i + 1 < robot.n:
            rotor = robot.joints[i + 1].rotor
            if rotor is not None and rotor.mass:
                point = Inertial(rotor.mass, np.zeros(3), np.zeros((3, 3)))
                parts.append((point, robot.joints[i + 1].placement))
        out.append(combine(parts))
    return out


@dataclass(frozen=True)
class BodyState:
    """World quantities of the n bodies at one configuration.

    ``link_poses`` (n, 4, 4): link frames T_i^b; ``mass`` (n,): augmented masses;
    ``com`` (n, 3): world centres of mass; ``inertia`` (n, 3, 3): world-axes tensors about them.
    """

    link_poses: NDArray
    mass: NDArray
    com: NDArray
    inertia: NDArray


def body_state(robot: Robot, q: ArrayLike, inertials: list[Inertial] | None = None) -> BodyState:
    """Per-body world quantities at ``q`` (n,), from the reference kinematics."""
    poses = chain_poses(robot, q)
    inertials = augmented_inertials(robot) if inertials is None else inertials
    R, p = poses.body[:, :3, :3], poses.body[:, :3, 3]
    com_b = np.stack([b.com for b in inertials])
    I_b = np.stack([b.inertia for b in inertials])
    return BodyState(
        link_poses=poses.link,
        mass=np.array([b.mass for b in inertials]),
        com=np.einsum("nij,nj->ni", R, com_b) + p,
        inertia=R @ I_b @ np.swapaxes(R, -1, -2),
    )
