"""Analytical Jacobian J_A = T_A(phi_e)^-1 J (Siciliano 3.6; seed "Analytical Jacobian").

Expected values: the identity J = T_A(phi) J_A, central finite differences of
x_e(q) = [p_e(q); phi_e(q)] with phi_e from the inverse Euler formulas, and the seed's
closed-form kinematics of the three-link planar arm (where ZYZ is singular everywhere and
RPY gives phi-dot = q1-dot + q2-dot + q3-dot).
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel.analytical_jacobian import (
    T_A,
    RepresentationSingularity,
    analytical_jacobian,
    euler_angles_of,
)
from refmodel.euler import OptionError, matrix_to_rpy, matrix_to_zyz, rpy_rate_matrix, zyz_rate_matrix
from refmodel.jacobians import jacobian
from refmodel.kinematics import fk
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, robot_from_dh

H = 1e-6  # central-difference step (rad or m)


def spec(i: int) -> LinkSpec:
    return LinkSpec(f"link{i}", Inertial(1.0, np.zeros(3), 0.1 * np.eye(3)))


def random_dh_robot(seed: int, kinds: str = "RRRRRR") -> Robot:
    rng = np.random.default_rng(seed)
    rows = [
        DHRow(
            "revolute" if k == "R" else "prismatic",
            a=float(rng.uniform(-1, 1)),
            alpha=float(rng.uniform(-np.pi, np.pi)),
            d=float(rng.uniform(-1, 1)),
            theta=float(rng.uniform(-np.pi, np.pi)),
        )
        for k in kinds
    ]
    return robot_from_dh(
        f"random{seed}",
        rows,
        [spec(i) for i in range(len(rows))],
        base=((0.1, -0.2, 0.3), (0.2, -0.1, 0.4)),
        tool=((0.0, 0.05, 0.1), (0.3, 0.0, -0.2)),
    )


def wrap(a: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * a))


def configurations(robot: Robot, representation: str, seed: int, count: int = 20, margin: float = 0.2):
    """Random q whose end-effector orientation is at least ``margin`` away from det T = 0."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (5 * count, robot.n))
    R = fk(robot, q)[..., :3, :3]
    i, j = (0, 2), (1, 2)  # |sin vartheta| = hypot(r13, r23) (ZYZ)
    if representation == "rpy":
        i, j = (0, 0), (1, 0)  # |cos vartheta| = hypot(r11, r21)
    d = np.hypot(R[(..., *i)], R[(..., *j)])
    q = q[d > margin][:count]
    assert len(q) == count
    return q


def x_e(robot: Robot, q: np.ndarray, representation: str, branch: int) -> np.ndarray:
    T = fk(robot, q)
    f = matrix_to_zyz if representation == "zyz" else matrix_to_rpy
    return np.concatenate([T[..., :3, 3], f(T[..., :3, :3], branch)], axis=-1)


def fd_analytical_jacobian(robot: Robot, q: np.ndarray, representation: str, branch: int) -> np.ndarray:
    cols = []
    for j in range(robot.n):
        e = np.zeros(robot.n)
        e[j] = H
        d = x_e(robot, q + e, representation, branch) - x_e(robot, q - e, representation, branch)
        d[..., 3:] = wrap(d[..., 3:])  # angles may jump by 2 pi between the two sides
        cols.append(d / (2 * H))
    return np.stack(cols, axis=-1)


CASES = [(rep, b) for rep in ("zyz", "rpy") for b in (1, -1)]


@pytest.mark.parametrize("kinds", ["RRRRRR", "RPRRPR"])
@pytest.mark.parametrize("representation, branch", CASES)
def test_geometric_equals_TA_times_analytical(kinds, representation, branch):
    robot = random_dh_robot(1, kinds)
    q = configurations(robot, representation, seed=2)
    JA = analytical_jacobian(robot, q, representation, branch)
    assert JA.shape == (20, 6, 6)
    phi = euler_angles_of(fk(robot, q)[..., :3, :3], representation, branch)
    np.testing.assert_allclose(T_A(phi, representation) @ JA, jacobian(robot, q), atol=1e-12)


@pytest.mark.parametrize("kinds", ["RRRRRR", "RPRRPR"])
@pytest.mark.parametrize("representation, branch", CASES)
def test_analytical_jacobian_is_derivative_of_x_e(kinds, representation, branch):
    # error budget: truncation H^2 |x'''| / 6 and rounding eps |x| / H, both < 1e-9 here
    # for |sin| (ZYZ) or |cos| (RPY) of vartheta >= 0.2; 1e-6 leaves a wide margin
    robot = random_dh_robot(3, kinds)
    q = configurations(robot, representation, seed=4)
    JA = analytical_jacobian(robot, q, representation, branch)
    JA_fd = fd_analytical_jacobian(robot, q, representation, branch)
    scale = np.abs(JA).max(axis=(-2, -1), keepdims=True)
    assert np.all(np.abs(JA - JA_fd) <= 1e-6 * np.maximum(scale, 1.0))


def test_TA_block_structure():
    phi = np.random.default_rng(5).uniform(-np.pi, np.pi, (4, 3))
    for rep, T in (("zyz", zyz_rate_matrix(phi)), ("rpy", rpy_rate_matrix(phi))):
        A = T_A(phi, rep)
        assert A.shape == (4, 6, 6)
        np.testing.assert_array_equal(A[:, :3, :3], np.broadcast_to(np.eye(3), (4, 3, 3)))
        np.testing.assert_array_equal(A[:, :3, 3:], 0)
        np.testing.assert_array_equal(A[:, 3:, :3], 0)
        np.testing.assert_array_equal(A[:, 3:, 3:], T)


def planar_3r(a=(1.0, 0.7, 0.4)) -> Robot:
    rows = [DHRow("revolute", a=ai, alpha=0.0, d=0.0, theta=0.0) for ai in a]
    return robot_from_dh("planar3r", rows, [spec(i) for i in range(3)])


def test_planar_arm_zyz_is_singular():
    # R_e = Rz(q1 + q2 + q3): vartheta = 0 for every q (seed: singularity at vartheta = 0, pi)
    robot = planar_3r()
    q = np.array([[0.1, 0.2, 0.3], [0.4, -0.5, 0.6]])
    with pytest.raises(RepresentationSingularity, match=r"zyz.*batch index \(0,\)"):
        analytical_jacobian(robot, q, "zyz")
    with pytest.raises(ValueError):
        analytical_jacobian(robot, q[0], "zyz")


def test_planar_arm_rpy_closed_form():
    a1, a2, a3 = a = (1.0, 0.7, 0.4)
    robot = planar_3r(a)
    q = np.random.default_rng(6).uniform(-np.pi, np.pi, (10, 3))
    JA = analytical_jacobian(robot, q, "rpy")
    s1, s12, s123 = np.sin(q[:, 0]), np.sin(q[:, :2].sum(-1)), np.sin(q.sum(-1))
    c1, c12, c123 = np.cos(q[:, 0]), np.cos(q[:, :2].sum(-1)), np.cos(q.sum(-1))
    # seed: p = [a1 c1 + a2 c12 + a3 c123, a1 s1 + a2 s12 + a3 s123, 0]
    JP = np.stack(
        [
            np.stack([-a1 * s1 - a2 * s12 - a3 * s123, -a2 * s12 - a3 * s123, -a3 * s123], -1),
            np.stack([a1 * c1 + a2 * c12 + a3 * c123, a2 * c12 + a3 * c123, a3 * c123], -1),
            np.zeros((10, 3)),
        ],
        -2,
    )
    np.testing.assert_allclose(JA[:, :3], JP, atol=1e-14)
    # phi_e = (q1 + q2 + q3, 0, 0): only varphi moves, at rate q1d + q2d + q3d
    np.testing.assert_allclose(
        JA[:, 3:], np.broadcast_to([[1, 1, 1], [0, 0, 0], [0, 0, 0]], (10, 3, 3)), atol=1e-14
    )


def test_option_errors():
    robot = planar_3r()
    with pytest.raises(OptionError, match="representation"):
        analytical_jacobian(robot, np.zeros(3), "xyz")
    with pytest.raises(OptionError, match="branch"):
        analytical_jacobian(robot, np.zeros(3), "rpy", branch=2)
    with pytest.raises(ValueError, match="q"):
        analytical_jacobian(robot, np.zeros(4), "rpy")
