"""Statics tau = J^T gamma and the null space of J^T (Siciliano 3.8).

Expected values: the principle of virtual work with finite displacements of the direct
kinematics, and the seed's null space at the anthropomorphic arm's shoulder singularity.
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel.errors import ShapeError
from refmodel.kinematics import fk
from refmodel.robot import DHRow, Inertial, LinkSpec, robot_from_dh
from refmodel.rotations import unskew
from refmodel.statics import static_torque, wrench_null_space

A2, A3, D4, D6 = 0.7, 0.5, 0.6, 0.2


def arm(rows):
    """DH arm from rows (joint, a, alpha, d); unit mass at the frame origin, inertia eye(3)."""
    specs = [LinkSpec(f"link{i + 1}", Inertial(1.0, np.zeros(3), np.eye(3))) for i in range(len(rows))]
    return robot_from_dh("arm", [DHRow(k, a, al, d, 0.0) for k, a, al, d in rows], specs)


def anthropomorphic():
    return arm([("revolute", 0.0, np.pi / 2, 0.0), ("revolute", A2, 0.0, 0.0), ("revolute", A3, 0.0, 0.0)])


def six_dof():
    return arm(
        [
            ("revolute", 0.0, np.pi / 2, 0.0),
            ("revolute", A2, 0.0, 0.0),
            ("revolute", 0.0, np.pi / 2, 0.0),
            ("revolute", 0.0, -np.pi / 2, D4),
            ("revolute", 0.0, np.pi / 2, 0.0),
            ("revolute", 0.0, 0.0, D6),
        ]
    )


def scara():
    return arm([("revolute", 0.8, 0.0, 0.3), ("revolute", 0.6, np.pi, 0.0), ("prismatic", 0.0, 0.0, 0.1)])


@pytest.mark.parametrize("make", [anthropomorphic, six_dof, scara])
def test_virtual_work(make):
    """tau^T dq = f^T dp_e + mu^T dphi for small dq, from finite displacements of fk."""
    robot = make()
    rng = np.random.default_rng(10)
    q = rng.uniform(-np.pi, np.pi, (20, robot.n))
    dq = rng.normal(size=(20, robot.n))
    gamma = rng.normal(size=(20, 6))
    h = 1e-5
    Tp, Tm = fk(robot, q + h * dq), fk(robot, q - h * dq)
    dp = Tp[..., :3, 3] - Tm[..., :3, 3]  # displacement over 2h, error O(h^3)
    dphi = unskew(Tp[..., :3, :3] @ np.swapaxes(Tm[..., :3, :3], -1, -2))  # sin(angle) axis, O(h^3)
    work_gamma = np.sum(gamma[..., :3] * dp + gamma[..., 3:] * dphi, axis=-1)
    work_tau = 2 * h * np.sum(static_torque(robot, q, gamma) * dq, axis=-1)
    np.testing.assert_allclose(work_tau, work_gamma, rtol=1e-7, atol=1e-13)


def shoulder_singular_q(theta1, theta2):
    """theta3 with a2 c2 + a3 c23 = 0: the wrist point on the z0 axis (p_x = p_y = 0)."""
    return np.array([theta1, theta2, np.arccos(-A2 * np.cos(theta2) / A3) - theta2])


@pytest.mark.parametrize("theta1, theta2", [(0.4, 1.2), (-2.0, 1.0), (2.5, 1.4)])
def test_null_space_shoulder_singularity(theta1, theta2):
    robot = anthropomorphic()
    q = shoulder_singular_q(theta1, theta2)
    p = fk(robot, q)[:3, 3]
    np.testing.assert_allclose(p[:2], 0.0, atol=1e-15)
    # seed: nu_y / nu_x = -1/tan(theta1), nu_z = 0 spans N(J_P^T)
    nu = np.array([1.0, -1.0 / np.tan(theta1), 0.0])
    nu /= np.linalg.norm(nu)
    tau = static_torque(robot, q, np.concatenate([nu, np.zeros(3)]))
    np.testing.assert_allclose(tau, 0.0, atol=1e-15)
    N_P = wrench_null_space(robot, q, tol=1e-10, rows=(0, 1, 2))
    assert N_P.shape == (3, 1)
    np.testing.assert_allclose(abs(N_P[:, 0] @ nu), 1.0, atol=1e-12)
    # full J: N(J^T) is orthonormal, needs no torque, and contains [nu; 0]
    N = wrench_null_space(robot, q, tol=1e-10)
    assert N.shape == (6, 3)
    np.testing.assert_allclose(N.T @ N, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(static_torque(robot, q, N.T), 0.0, atol=1e-14)
    g = np.concatenate([nu, np.zeros(3)])
    np.testing.assert_allclose(N @ (N.T @ g), g, atol=1e-12)


def test_null_space_away_from_singularity():
    robot = six_dof()
    q = np.array([0.1, 0.5, -0.3, 0.4, 0.9, -0.2])
    assert wrench_null_space(robot, q).shape == (6, 0)
    assert wrench_null_space(robot, q, rows=(0, 1, 2)).shape == (3, 0)
    # wrist singularity theta5 = 0: z3 parallel to z5, one wrench needs no torque
    q[4] = 0.0
    N = wrench_null_space(robot, q, tol=1e-10)
    assert N.shape == (6, 1)
    np.testing.assert_allclose(static_torque(robot, q, N[:, 0]), 0.0, atol=1e-14)


def test_static_torque_shape_errors():
    with pytest.raises(ShapeError, match="gamma"):
        static_torque(anthropomorphic(), np.zeros(3), np.zeros(3))
    with pytest.raises(ShapeError, match="q"):
        static_torque(anthropomorphic(), np.zeros(2), np.zeros(6))
