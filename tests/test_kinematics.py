"""Chain kinematics and the geometric Jacobian against independent computations.

Expected values: the seed's DH matrix typed out (Siciliano 2.8.2), complex-step
derivatives of the forward kinematics (exact to rounding), and identities.
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel.errors import ShapeError
from refmodel.jacobians import jacobian, jacobian_dot
from refmodel.kinematics import chain_poses, fk, link_frames
from refmodel.robot import DHRow, Inertial, LinkSpec, robot_from_dh
from refmodel.rotations import unskew
from refmodel.transforms import dh_transform, homogeneous, inverse, mdh_transform, xyz_rpy

H = 1e-20


def _spec(i: int) -> LinkSpec:
    return LinkSpec(f"l{i}", Inertial(1.0, np.zeros(3), np.eye(3)))


def random_robot(rng: np.random.Generator, n: int, convention: str = "dh"):
    kinds = rng.choice(["revolute", "prismatic"], size=n)
    rows = [DHRow(str(k), *rng.uniform(-1, 1, 4)) for k in kinds]
    base = (tuple(rng.uniform(-1, 1, 3)), tuple(rng.uniform(-3, 3, 3)))
    tool = (tuple(rng.uniform(-1, 1, 3)), tuple(rng.uniform(-3, 3, 3)))
    return robot_from_dh("rand", rows, [_spec(i) for i in range(n)], convention=convention,
                         base=base, tool=tool)


def seed_dh_matrix(a, alpha, d, theta):
    """A_i^{i-1} as printed in the seed (DH convention slide)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d], [0, 0, 0, 1]])


def test_dh_transform_equals_seed_closed_form():
    rng = np.random.default_rng(1)
    for a, alpha, d, theta in rng.uniform(-3, 3, (100, 4)):
        np.testing.assert_allclose(dh_transform(a, alpha, d, theta), seed_dh_matrix(a, alpha, d, theta),
                                   rtol=0, atol=1e-14)


def test_mdh_transform_closed_form():
    # Craig (3.6): [[ct, -st, 0, a], [st ca, ct ca, -sa, -sa d], [st sa, ct sa, ca, ca d], [0,0,0,1]]
    rng = np.random.default_rng(2)
    for a, alpha, d, theta in rng.uniform(-3, 3, (100, 4)):
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        want = np.array([[ct, -st, 0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d],
                         [0, 0, 0, 1]])
        np.testing.assert_allclose(mdh_transform(a, alpha, d, theta), want, rtol=0, atol=1e-14)


def test_inverse_transform():
    rng = np.random.default_rng(3)
    T = xyz_rpy(rng.uniform(-1, 1, (50, 3)), rng.uniform(-3, 3, (50, 3)))
    np.testing.assert_allclose(inverse(T) @ T, np.broadcast_to(np.eye(4), T.shape), atol=1e-14)
    np.testing.assert_allclose(inverse(T), np.linalg.inv(T), atol=1e-13)


def test_fk_is_product_of_dh_matrices_with_base_and_tool():
    """T_e^b = T_0^b A_1^0(q_1) ... A_n^{n-1}(q_n) T_e^n with theta_i = theta + q_i or d_i = d + q_i."""
    rng = np.random.default_rng(4)
    robot = random_robot(rng, 5)
    for q in rng.uniform(-3, 3, (50, 5)):
        T = robot.base.copy()
        for row, qi in zip(robot.dh, q):
            rev = row.joint == "revolute"
            T = T @ seed_dh_matrix(row.a, row.alpha, row.d + (0 if rev else qi), row.theta + (qi if rev else 0))
        np.testing.assert_allclose(fk(robot, q), T @ robot.tool, atol=1e-13)


def test_mdh_fk_is_product_of_craig_matrices():
    rng = np.random.default_rng(5)
    robot = random_robot(rng, 4, "mdh")
    for q in rng.uniform(-3, 3, (50, 4)):
        T = robot.base.copy()
        for row, qi in zip(robot.dh, q):
            rev = row.joint == "revolute"
            T = T @ mdh_transform(row.a, row.alpha, row.d + (0 if rev else qi), row.theta + (qi if rev else 0))
        np.testing.assert_allclose(fk(robot, q), T @ robot.tool, atol=1e-13)


def test_link_frames_start_at_base_and_end_at_last_link():
    rng = np.random.default_rng(6)
    robot = random_robot(rng, 3)
    q = rng.uniform(-3, 3, 3)
    F = link_frames(robot, q)
    assert F.shape == (4, 4, 4)
    np.testing.assert_allclose(F[0], robot.base, atol=0)
    np.testing.assert_allclose(F[-1] @ robot.tool, fk(robot, q), atol=1e-14)


@pytest.mark.parametrize("convention", ["dh", "mdh"])
def test_jacobian_equals_complex_step_derivative_of_fk(convention):
    """J_P = dp_e/dq and S(J_O,i) = (dR/dq_i) R^T (Siciliano 3.1), by complex step."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        n = int(rng.integers(1, 8))
        robot = random_robot(rng, n, convention)
        q = rng.uniform(-3, 3, n)
        J = jacobian(robot, q)
        T = fk(robot, q)
        Tc = fk(robot, q + 1j * H * np.eye(n))
        np.testing.assert_allclose(J[:3], (Tc[:, :3, 3].imag / H).T, atol=1e-13)
        np.testing.assert_allclose(J[3:], unskew((Tc[:, :3, :3].imag / H) @ T[:3, :3].T).T, atol=1e-13)


def test_jacobian_dot_equals_derivative_of_jacobian():
    rng = np.random.default_rng(8)
    for _ in range(20):
        n = int(rng.integers(1, 8))
        robot = random_robot(rng, n)
        q, qd = rng.uniform(-3, 3, n), rng.standard_normal(n)
        np.testing.assert_allclose(jacobian_dot(robot, q, qd), jacobian(robot, q + 1j * H * qd).imag / H,
                                   atol=1e-12)
        # and an independent central finite difference (error O(h^2) ~ 1e-10 here)
        h = 1e-5
        fd = (jacobian(robot, q + h * qd) - jacobian(robot, q - h * qd)) / (2 * h)
        np.testing.assert_allclose(jacobian_dot(robot, q, qd), fd, atol=1e-7)


def test_batching_matches_loop():
    rng = np.random.default_rng(9)
    robot = random_robot(rng, 4)
    q = rng.uniform(-3, 3, (3, 5, 4))
    qd = rng.standard_normal((3, 5, 4))
    Jb, Jdb, Tb = jacobian(robot, q), jacobian_dot(robot, q, qd), fk(robot, q)
    assert Jb.shape == (3, 5, 6, 4) and Tb.shape == (3, 5, 4, 4)
    for i in range(3):
        for k in range(5):
            np.testing.assert_allclose(Jb[i, k], jacobian(robot, q[i, k]), atol=0)
            np.testing.assert_allclose(Jdb[i, k], jacobian_dot(robot, q[i, k], qd[i, k]), atol=1e-15)


def test_joint_axes_and_origins_follow_dh_numbering():
    """The z axis of joint i's frame is z_{i-1}; a prismatic column is [z_{i-1}; 0]."""
    rows = [DHRow("revolute", 0.0, np.pi / 2, 0.3, 0.0), DHRow("prismatic", 0.0, 0.0, 0.2, 0.0)]
    robot = robot_from_dh("rp", rows, [_spec(0), _spec(1)])
    poses = chain_poses(robot, np.array([0.0, 0.1]))
    np.testing.assert_allclose(poses.z[0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(poses.z[1], [0, -1, 0], atol=1e-15)  # z_1 = R_x(pi/2) z
    J = jacobian(robot, np.array([0.0, 0.1]))
    np.testing.assert_allclose(J[:, 1], [0, -1, 0, 0, 0, 0], atol=1e-15)


def test_shape_errors_name_the_argument():
    robot = random_robot(np.random.default_rng(0), 3)
    with pytest.raises(ShapeError, match=r"q: expected shape \(\.\.\., 3\), got \(2,\)"):
        fk(robot, np.zeros(2))
    with pytest.raises(ShapeError, match="qd"):
        jacobian_dot(robot, np.zeros(3), np.zeros(4))
    with pytest.raises(ShapeError, match="R"):
        homogeneous(np.eye(2), np.zeros(3))
