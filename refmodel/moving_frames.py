"""Kinetic energy by De Luca's recursive moving-frames algorithm (seed 000, "Moving Frames
algorithm"; Siciliano 7.1 for the rotors).

Every vector of link i is expressed in its own ("moving") link frame i, with
sigma_i = 0 (revolute) or 1 (prismatic), ^0w_0 = ^0v_0 = 0:

.. math::

    {}^i\\omega_i = {}^{i-1}R_i^T \\big[ {}^{i-1}\\omega_{i-1} + (1-\\sigma_i) \\dot q_i z_{i-1} \\big]
        = {}^{i-1}R_i^T \\, {}^{i-1}\\omega_i

    {}^i v_i = {}^{i-1}R_i^T \\big[ {}^{i-1}v_{i-1} + \\sigma_i \\dot q_i z_{i-1}
        + {}^{i-1}\\omega_i \\times {}^{i-1}r_{i-1,i}
        - (1-\\sigma_i) \\dot q_i z_{i-1} \\times {}^{i-1}r_{i-1,j_i} \\big]

    {}^i v_{ci} = {}^i v_i + {}^i\\omega_i \\times {}^i r_{ci}, \\qquad
    T_i = \\tfrac12 m_i |{}^i v_{ci}|^2 + \\tfrac12 {}^i\\omega_i^T \\, {}^iI_{ci} \\, {}^i\\omega_i

Generic chains. ^{i-1}T_i = P_i Jz(q_i) F_i, where P_i is the frame of joint i in link frame
i-1 and F_i link frame i in the body of joint i (:mod:`refmodel.robot`). The joint axis
z_{i-1} in the formulas is the z axis of P_i (for MDH/URDF it is not the z axis of link
frame i-1) and r_{i-1,j_i} is the origin of P_i: the joint axis passes through it, not
through O_{i-1}. The last term makes the recursion exact for any chain; for standard DH,
P_i = I (joint i's frame *is* DH frame i-1), z_{i-1} = (0, 0, 1), r_{i-1,j_i} = 0 and the
recursion is the seed's letter for letter. Frame 0 is DH frame 0 (T_0^b) for DH robots
and the base frame otherwise (:func:`refmodel.kinematics.frame0`).

Rotors (design.md, "Rotors"): rotor i sits on link i-1 at the origin of P_i, spins about
z_{i-1} with angular velocity ^{i-1}w_{i-1} + k_ri qd_i z_{i-1} and carries mass m_mi:

.. math::

    T_{m_i} = \\tfrac12 I_{m_i} \\big( z_{i-1}^T {}^{i-1}\\omega_{i-1} + k_{ri} \\dot q_i \\big)^2
        + \\tfrac12 m_{m_i} |v_{j_i}|^2 \\quad (\\text{"full"}), \\qquad
    T_{m_i} = \\tfrac12 k_{ri}^2 I_{m_i} \\dot q_i^2 + \\tfrac12 m_{m_i} |v_{j_i}|^2 \\quad (\\text{"armature"})

with v_{j_i} = ^{i-1}v_{i-1} + ^{i-1}w_{i-1} x r_{i-1,j_i} the velocity of the joint origin.

B(q) is recovered from T alone by polarisation of the quadratic form T = 1/2 qd^T B qd:
b_ii = 2 T(e_i), b_ij = T(e_i + e_j) - T(e_i) - T(e_j), exact (to rounding) and
independent of the Jacobians of :mod:`refmodel.lagrange`.

Shapes: q, qd (..., n) (leading axes broadcast); lengths in m, velocities in m/s and
rad/s, energies in J, B in kg m^2 / kg. Complex input is accepted (complex step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.kinematics import frame0
from refmodel.lagrange import RotorModel, check_rotor_model
from refmodel.robot import Robot
from refmodel.transforms import inverse, joint_motion


@dataclass(frozen=True)
class LinkVelocities:
    """Velocities in the moving frames, each (..., n, 3): row i is link i+1.

    ``w`` = ^i w_i, ``v`` = ^i v_i (origin O_i of link frame i), ``v_c`` = ^i v_ci (centre of
    mass). ``w_prev`` and ``v_joint`` are, in link frame i-1, ^{i-1}w_{i-1} and the
    velocity of joint i's origin (where rotor i sits); ``z_joint`` (n, 3) is the joint axis
    z_{i-1} in link frame i-1 (constant).
    """

    w: NDArray
    v: NDArray
    v_c: NDArray
    w_prev: NDArray
    v_joint: NDArray
    z_joint: NDArray


@dataclass(frozen=True)
class KineticEnergies:
    """Kinetic energy split by body, each (..., n) in J.

    ``links[..., i]`` is T_i of link i+1; ``rotors[..., i]`` is T_m of rotor i+1 (the motor of
    joint i+1, mounted on link i), zero where a joint has no rotor.
    """

    links: NDArray
    rotors: NDArray

    @property
    def total(self) -> NDArray:
        """T = sum_i (T_li + T_mi), shape (...)."""
        return self.links.sum(axis=-1) + self.rotors.sum(axis=-1)


def joint_frames_local(robot: Robot) -> list[NDArray]:
    """P_i: frame of joint i in link frame i-1, i = 1..n (constant, each (4, 4)).

    Identity for every joint of a standard DH robot.
    """
    prev = [frame0(robot)] + [lk.frame for lk in robot.links[:-1]]
    return [inverse(F) @ joint.placement for F, joint in zip(prev, robot.joints)]


def _dotT(R: NDArray, x: NDArray) -> NDArray:
    return np.einsum("...ji,...j->...i", R, x)


def link_velocities(robot: Robot, q: ArrayLike, qd: ArrayLike) -> LinkVelocities:
    """^i w_i, ^i v_i, ^i v_ci for i = 1..n by the moving-frames recursion (module docstring)."""
    q = as_batch("q", q, (robot.n,), complex_ok=True)
    qd = as_batch("qd", qd, (robot.n,), complex_ok=True)
    lead = np.broadcast_shapes(q.shape[:-1], qd.shape[:-1])
    q = np.broadcast_to(q, lead + (robot.n,))
    qd = np.broadcast_to(qd, lead + (robot.n,))
    dtype = np.result_type(q, qd, np.float64)
    P = joint_frames_local(robot)
    w = np.zeros(lead + (3,), dtype=dtype)  # ^0 w_0
    v = np.zeros(lead + (3,), dtype=dtype)  # ^0 v_0
    ws, vs, vcs, wps, vjs, zs = [], [], [], [], [], []
    for i, (joint, link) in enumerate(zip(robot.joints, robot.links)):
        A = P[i] @ joint_motion(joint.kind, q[..., i]) @ link.frame  # ^{i-1}T_i(q_i)
        R, r = A[..., :3, :3], A[..., :3, 3]  # ^{i-1}R_i, ^{i-1}r_{i-1,i}
        z, r_j = P[i][:3, 2], P[i][:3, 3]  # joint axis z_{i-1} and its origin, in frame i-1
        sigma = 0.0 if joint.kind == "revolute" else 1.0
        qdz = qd[..., i, None] * z
        wps.append(w)
        vjs.append(v + np.cross(w, r_j))
        w_i = w + (1.0 - sigma) * qdz  # ^{i-1} w_i
        v_i = v + sigma * qdz + np.cross(w_i, r) - (1.0 - sigma) * np.cross(qdz, r_j)
        w, v = _dotT(R, w_i), _dotT(R, v_i)  # ^i w_i, ^i v_i
        ws.append(w)
        vs.append(v)
        vcs.append(v + np.cross(w, link.inertial.com))
        zs.append(z)
    stack = lambda xs: np.stack(xs, axis=-2)  # noqa: E731
    return LinkVelocities(stack(ws), stack(vs), stack(vcs), stack(wps), stack(vjs), np.stack(zs))


def kinetic_energies(
    robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full"
) -> KineticEnergies:
    """T_i = 1/2 m_i |^i v_ci|^2 + 1/2 ^i w_i^T I_ci ^i w_i per link, and T_mi per rotor."""
    check_rotor_model(rotor_model)
    lv = link_velocities(robot, q, qd)
    qd = np.broadcast_to(as_batch("qd", qd, (robot.n,), complex_ok=True), lv.w.shape[:-1])
    m = np.array([lk.inertial.mass for lk in robot.links])
    I_c = np.stack([lk.inertial.inertia for lk in robot.links])
    # Products without conjugation so that complex-step derivatives stay exact.
    T_l = 0.5 * m * np.einsum("...ia,...ia->...i", lv.v_c, lv.v_c)
    T_l = T_l + 0.5 * np.einsum("...ia,iab,...ib->...i", lv.w, I_c, lv.w)
    T_m = np.zeros_like(T_l)
    for i, joint in enumerate(robot.joints):
        rot = joint.rotor
        if rot is None:
            continue
        if rotor_model == "full":
            spin = np.einsum("a,...a->...", lv.z_joint[i], lv.w_prev[..., i, :]) + rot.gear_ratio * qd[..., i]
        else:
            spin = rot.gear_ratio * qd[..., i]
        vj = lv.v_joint[..., i, :]
        T_m[..., i] = 0.5 * rot.inertia * spin * spin + 0.5 * rot.mass * np.einsum("...a,...a->...", vj, vj)
    return KineticEnergies(links=T_l, rotors=T_m)


def kinetic_energy(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """Total kinetic energy T(q, qd) = sum_i (T_li + T_mi) in J, shape (...)."""
    return kinetic_energies(robot, q, qd, rotor_model).total


def inertia_matrix_mf(robot: Robot, q: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """B(q) from the moving-frames T by polarisation, shape (..., n, n).

    b_ii = 2 T(q, e_i), b_ij = T(q, e_i + e_j) - T(q, e_i) - T(q, e_j) (i != j): exact for
    the quadratic form T = 1/2 qd^T B(q) qd.
    """
    q = as_batch("q", q, (robot.n,), complex_ok=True)
    n = robot.n
    E = np.eye(n)
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    qds = np.vstack([E] + [E[i] + E[j] for i, j in pairs])
    T = kinetic_energy(robot, q[..., None, :], qds, rotor_model)  # (..., n + len(pairs))
    B = np.zeros(q.shape[:-1] + (n, n), dtype=T.dtype)
    idx = np.arange(n)
    B[..., idx, idx] = 2.0 * T[..., :n]
    for k, (i, j) in enumerate(pairs):
        b = T[..., n + k] - T[..., i] - T[..., j]
        B[..., i, j] = b
        B[..., j, i] = b
    return B
