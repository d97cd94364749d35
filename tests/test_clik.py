"""Closed-loop inverse kinematics (Siciliano 3.7).

Expected behaviour from the seed's error dynamics: e-dot + K e = 0 for the Jacobian
inverse (per Euler step e_{k+1} = (1 - K dt) e_k + O((K dt)^2)), the Jacobian transpose
stuck where K e is in N(J^T) at the shoulder singularity, e-ddot + K_D e-dot + K_P e = 0
for the second-order scheme. Orientation errors checked against the axis-angle of
R_d R_e^T and finite differences. Fixed seeds.
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel.axis_angle import matrix_to_axis_angle
from refmodel.clik import ClikResult, axis_angle_L, clik, clik_second_order, orientation_error
from refmodel.errors import ShapeError
from refmodel.jacobians import jacobian
from refmodel.kinematics import fk
from refmodel.robot import DHRow, Inertial, LinkSpec, robot_from_dh
from refmodel.rotations import Rx, Ry, Rz, skew

A2, A3, D4, D6 = 0.5, 0.5, 0.5, 0.1


def arm(rows):
    """Revolute DH arm, rows (a, alpha, d); unit mass at the frame origin, inertia eye(3)."""
    unit = Inertial(1.0, np.zeros(3), np.eye(3))
    specs = [LinkSpec(f"link{i + 1}", unit) for i in range(len(rows))]
    return robot_from_dh("arm", [DHRow("revolute", a, al, d, 0.0) for a, al, d in rows], specs)


def six_dof():
    """Anthropomorphic arm with spherical wrist (seed DH table)."""
    return arm(
        [
            (0.0, np.pi / 2, 0.0),
            (A2, 0.0, 0.0),
            (0.0, np.pi / 2, 0.0),
            (0.0, -np.pi / 2, D4),
            (0.0, np.pi / 2, 0.0),
            (0.0, 0.0, D6),
        ]
    )


def anthropomorphic():
    return arm([(0.0, np.pi / 2, 0.0), (A2, 0.0, 0.0), (A3, 0.0, 0.0)])


Q0 = np.array([0.2, 0.4, 0.3, 0.5, 0.8, -0.3])
QT = Q0 + np.array([0.3, -0.2, 0.25, -0.3, 0.3, 0.4])


def rotation_angle(R_d, R_e):
    """Angle theta in [0, pi] of R_d R_e^T from its trace."""
    c = (np.trace(R_d @ np.swapaxes(R_e, -1, -2), axis1=-2, axis2=-1) - 1) / 2
    return np.arccos(np.clip(c, -1.0, 1.0))


# --- orientation errors ---------------------------------------------------------------


def random_rotations(rng, k):
    a = rng.uniform(-np.pi, np.pi, (3, k))
    return Rz(a[0]) @ Ry(a[1]) @ Rx(a[2])


def test_orientation_errors_closed_forms():
    rng = np.random.default_rng(20)
    R_e = random_rotations(rng, 50)
    # R_d = R(theta, r) R_e with |theta| < pi/2
    theta = rng.uniform(0.05, 1.5, 50)
    r = rng.normal(size=(50, 3))
    r /= np.linalg.norm(r, axis=-1, keepdims=True)
    S = skew(r)
    R = np.eye(3) + np.sin(theta)[:, None, None] * S + (1 - np.cos(theta))[:, None, None] * S @ S
    R_d = R @ R_e
    np.testing.assert_allclose(orientation_error(R_d, R_e, "axis_angle"), np.sin(theta)[:, None] * r, atol=1e-13)
    np.testing.assert_allclose(
        orientation_error(R_d, R_e, "quaternion"), np.sin(theta / 2)[:, None] * r, atol=1e-13
    )
    np.testing.assert_allclose(orientation_error(R_e, R_e, "euler"), 0.0, atol=1e-12)
    np.testing.assert_allclose(rotation_angle(R_d, R_e), theta, atol=1e-7)


def test_axis_angle_L_by_finite_differences():
    """e_O-dot = L^T omega_d - L omega_e (seed), with R-dot = S(omega) R."""
    rng = np.random.default_rng(21)
    R_e0 = random_rotations(rng, 20)
    theta = rng.uniform(0.1, 1.2, 20)
    r = rng.normal(size=(20, 3))
    r /= np.linalg.norm(r, axis=-1, keepdims=True)
    S = skew(r)
    R_d0 = (np.eye(3) + np.sin(theta)[:, None, None] * S + (1 - np.cos(theta))[:, None, None] * S @ S) @ R_e0
    w_d, w_e = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    h = 1e-6

    def at(t):
        # rotations about fixed axes at constant rates: R(t) = exp(S(w) t) R0
        return (_expm_so3(w_d * t) @ R_d0, _expm_so3(w_e * t) @ R_e0)

    e_p, e_m = orientation_error(*at(h), "axis_angle"), orientation_error(*at(-h), "axis_angle")
    e_dot = (e_p - e_m) / (2 * h)
    L = axis_angle_L(R_d0, R_e0)
    expected = np.einsum("...ji,...j->...i", L, w_d) - np.einsum("...ij,...j->...i", L, w_e)
    np.testing.assert_allclose(e_dot, expected, atol=1e-8)


def _expm_so3(v):
    """Rodrigues: exp(S(v)), v (..., 3)."""
    th = np.linalg.norm(v, axis=-1)[..., None, None]
    S = skew(v)
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(th > 0, np.sin(th) / th, 1.0)
        b = np.where(th > 0, (1 - np.cos(th)) / th**2, 0.5)
    return np.eye(3) + a * S + b * S @ S


# --- Jacobian inverse -----------------------------------------------------------------

K, DT = 5.0, 1e-3


@pytest.mark.parametrize("orientation", ["euler", "axis_angle"])
def test_inverse_exponential_convergence(orientation):
    """e-dot = -K e: per step ||e_{k+1}|| / ||e_k|| = 1 - K dt up to the O((K dt)^2) Euler term."""
    robot = six_dof()
    res = clik(robot, Q0, fk(robot, QT), orientation=orientation, K=K, dt=DT, steps=3000)
    assert isinstance(res, ClikResult)
    assert res.q.shape == (3001, 6) and res.e.shape == (3001, 6) and res.t.shape == (3001,)
    ratio = res.e_norm[1:51] / res.e_norm[:50]
    np.testing.assert_allclose(ratio, 1 - K * DT, atol=(K * DT) ** 2)
    # the error direction is kept (e_{k+1} parallel to e_k): straight-line convergence
    np.testing.assert_allclose(res.e[50] / res.e_norm[50], res.e[0] / res.e_norm[0], atol=1e-3)
    assert res.converged
    np.testing.assert_allclose(res.e_norm[-1], res.e_norm[0] * (1 - K * DT) ** 3000, rtol=0.05)
    np.testing.assert_allclose(fk(robot, res.q[-1]), fk(robot, QT), atol=1e-6)


def test_inverse_quaternion_rates():
    """Position: rate K. Orientation: |Delta eps| decays at K Delta eta / 2 (module docstring)."""
    robot = six_dof()
    Td = fk(robot, QT)
    res = clik(robot, Q0, Td, orientation="quaternion", K=K, dt=DT, steps=6000)
    nP = np.linalg.norm(res.e[:, :3], axis=-1)
    np.testing.assert_allclose(nP[1:51] / nP[:50], 1 - K * DT, atol=(K * DT) ** 2)
    nO = np.linalg.norm(res.e[:, 3:], axis=-1)
    R_e = fk(robot, res.q[:50])[:, :3, :3]
    d_eta = np.cos(rotation_angle(Td[:3, :3], R_e) / 2)
    np.testing.assert_allclose(nO[1:51] / nO[:50], 1 - K / 2 * d_eta * DT, atol=(K * DT) ** 2)
    # |Delta eps| = sin(theta/2) of R_d R_e^T
    np.testing.assert_allclose(nO[:50], np.sin(rotation_angle(Td[:3, :3], R_e) / 2), atol=1e-12)
    assert res.converged
    np.testing.assert_allclose(fk(robot, res.q[-1]), Td, atol=1e-6)


def test_inverse_position_only_redundant():
    """Position only on the 6-DOF arm: J_P is 3x6, pseudo-inverse; still e-dot = -K e."""
    robot = six_dof()
    p_d = fk(robot, QT)[:3, 3]
    res = clik(robot, Q0, p_d, K=K, dt=DT, steps=3000)
    assert res.e.shape == (3001, 3)
    np.testing.assert_allclose(res.e_norm[1:51] / res.e_norm[:50], 1 - K * DT, atol=(K * DT) ** 2)
    assert res.converged


def test_inverse_tracking_feedforward():
    """Moving target p_d(t) = p_0 + v t: with x_d-dot, e_k = (1 - K dt)^k e_0; without, e -> v/K."""
    robot = anthropomorphic()
    q0 = np.array([0.3, 0.6, -0.9])
    p0 = fk(robot, q0)[:3, 3] + np.array([0.02, -0.01, 0.03])
    v = np.array([-0.05, -0.02, 0.03])  # inwards: the path stays in the workspace
    res = clik(robot, q0, lambda t: p0 + v * t, K=K, dt=DT, steps=2000, xd_dot=v)
    np.testing.assert_allclose(res.e_norm[1:51] / res.e_norm[:50], 1 - K * DT, atol=(K * DT) ** 2)
    assert res.e_norm[-1] < 1e-5
    lag = clik(robot, q0, lambda t: p0 + v * t, K=K, dt=DT, steps=3000)
    np.testing.assert_allclose(lag.e[-1], v / K, rtol=1e-3)


# --- Jacobian transpose ---------------------------------------------------------------


def shoulder_singular_q(theta1, theta2):
    """a2 c2 + a3 c23 = 0: the wrist point on the z0 axis (p_x = p_y = 0)."""
    return np.array([theta1, theta2, np.arccos(-A2 * np.cos(theta2) / A3) - theta2])


def test_transpose_stuck_at_shoulder_singularity():
    """Desired displacement along the normal to the plane of the structure: K e in N(J_P^T)."""
    robot = anthropomorphic()
    theta1 = 0.4
    q = shoulder_singular_q(theta1, 1.0)
    p = fk(robot, q)[:3, 3]
    np.testing.assert_allclose(p[:2], 0.0, atol=1e-15)
    nu = np.array([1.0, -1.0 / np.tan(theta1), 0.0])  # seed: nu_y / nu_x = -1/tan(theta1), nu_z = 0
    nu /= np.linalg.norm(nu)
    res = clik(robot, q, p + 0.1 * nu, scheme="transpose", K=20.0, dt=1e-2, steps=500)
    np.testing.assert_allclose(res.qd, 0.0, atol=1e-14)
    np.testing.assert_allclose(res.q, np.broadcast_to(q, res.q.shape), atol=1e-14)
    np.testing.assert_allclose(res.e, np.broadcast_to(0.1 * nu, res.e.shape), atol=1e-14)
    assert not res.converged


@pytest.mark.parametrize("in_plane", [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])  # radial, z
def test_transpose_converges_with_component_in_plane(in_plane):
    robot = anthropomorphic()
    theta1 = 0.4
    q = shoulder_singular_q(theta1, 1.0)
    p = fk(robot, q)[:3, 3]
    nu = np.array([np.sin(theta1), -np.cos(theta1), 0.0])
    radial, z = np.array([np.cos(theta1), np.sin(theta1), 0.0]), np.array([0.0, 0.0, 1.0])
    d = 0.1 * nu + 0.05 * (in_plane[0] * radial + in_plane[1] * z)
    res = clik(robot, q, p + d, scheme="transpose", K=100.0, dt=1e-2, steps=3000, tol=1e-8)
    assert res.converged
    assert np.all(np.diff(res.e_norm) <= 1e-15)  # V = 1/2 e^T K e never increases
    np.testing.assert_allclose(fk(robot, res.q[-1])[:3, 3], p + d, atol=1e-8)


@pytest.mark.parametrize("orientation", ["euler", "axis_angle", "quaternion"])
def test_transpose_with_orientation_converges(orientation):
    robot = six_dof()
    Td = fk(robot, QT)
    Kt = 20.0
    res = clik(robot, Q0, Td, scheme="transpose", orientation=orientation, K=Kt, dt=1e-2, steps=5000)
    assert res.converged
    # the Lyapunov function of the scheme decreases (module docstring of refmodel.clik)
    if orientation == "quaternion":
        theta = rotation_angle(Td[:3, :3], fk(robot, res.q)[:, :3, :3])
        V = 0.5 * Kt * np.sum(res.e[:, :3] ** 2, axis=-1) + Kt * (2 - 2 * np.cos(theta / 2))
    else:
        V = 0.5 * Kt * res.e_norm**2
    assert np.all(np.diff(V[:300]) < 0)
    np.testing.assert_allclose(fk(robot, res.q[-1]), Td, atol=1e-5)


# --- second order ---------------------------------------------------------------------


def test_second_order_position_matches_closed_form():
    """e-ddot + K_D e-dot + K_P e = 0, critically damped: e(t) = e_0 (1 + w t) exp(-w t)."""
    robot = anthropomorphic()
    q0 = np.array([0.3, 0.6, -0.9])
    p_d = fk(robot, q0 + np.array([0.2, -0.15, 0.25]))[:3, 3]
    w = 5.0
    devs = []
    for dt in (2e-3, 1e-3):
        res = clik_second_order(robot, q0, np.zeros(3), p_d, K_P=w**2, K_D=2 * w, dt=dt, steps=round(3.2 / dt))
        f = (1 + w * res.t) * np.exp(-w * res.t)
        dev = np.max(np.abs(res.e - res.e[0] * f[:, None]))
        assert dev < w * dt * np.max(np.abs(res.e[0]))  # explicit Euler: O(w dt) relative
        devs.append(dev)
        assert res.converged
    np.testing.assert_allclose(devs[0] / devs[1], 2.0, rtol=0.05)  # first-order in dt


def test_second_order_quaternion_converges():
    robot = six_dof()
    Td = fk(robot, QT)
    qd0 = np.random.default_rng(22).normal(scale=0.1, size=6)
    # near the goal Delta eps'' + K_D Delta eps' + (K_P / 2) Delta eps = 0 (quaternion rate
    # 1/2): K_P = 2 w^2, K_D = 2 w is critical damping for the orientation, w^2, 2 w for position
    w = 8.0
    K_P = np.r_[np.full(3, w**2), np.full(3, 2 * w**2)]
    res = clik_second_order(robot, Q0, qd0, Td, K_P=K_P, K_D=2 * w, dt=2e-3, steps=1500)
    assert res.e.shape == (1501, 6)
    assert res.converged
    np.testing.assert_allclose(fk(robot, res.q[-1]), Td, atol=1e-6)
    np.testing.assert_allclose(jacobian(robot, res.q[-1]) @ res.qd[-1], 0.0, atol=1e-5)


# --- argument checking ----------------------------------------------------------------


def test_argument_errors():
    robot = six_dof()
    with pytest.raises(ShapeError, match="target"):
        clik(robot, Q0, np.zeros(4))
    with pytest.raises(ShapeError, match="target"):
        clik(robot, Q0, np.zeros(3), orientation="euler")
    with pytest.raises(ShapeError, match="q0"):
        clik(robot, np.zeros(5), np.zeros(3))
    with pytest.raises(ShapeError, match="K"):
        clik(robot, Q0, np.zeros(3), K=np.ones(6))
    with pytest.raises(ValueError, match="scheme"):
        clik(robot, Q0, np.zeros(3), scheme="newton")
    with pytest.raises(ValueError, match="dt"):
        clik(robot, Q0, np.zeros(3), dt=0.0)
    with pytest.raises(ValueError, match="orientation"):
        clik_second_order(robot, Q0, np.zeros(6), fk(robot, Q0), 1.0, 1.0, 1e-3, 1, orientation="euler")


def test_axis_angle_matches_axis_angle_module():
    """e_O = r sin(theta) with (theta, r) of R_d R_e^T from refmodel.axis_angle."""
    robot = six_dof()
    R_d, R_e = fk(robot, QT)[:3, :3], fk(robot, Q0)[:3, :3]
    theta, r = matrix_to_axis_angle(R_d @ R_e.T)
    np.testing.assert_allclose(orientation_error(R_d, R_e, "axis_angle"), np.sin(theta) * r, atol=1e-14)
