"""Singularities, pseudo-inverse, DLS and redundancy resolution (Siciliano 3.3-3.5).

Expected values: the seed's closed-form determinants, matrix identities, central finite
differences. Fixed seeds.
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel.errors import ShapeError
from refmodel.jacobians import jacobian
from refmodel.redundancy import (
    dls_inverse,
    joint_limit_distance,
    joint_limit_gradient,
    manipulability,
    manipulability_gradient,
    manipulability_measure,
    null_projector,
    pinv,
    rank,
    redundancy_resolution,
)
from refmodel.robot import DHRow, Inertial, LinkSpec, robot_from_dh

A1, A2, A3 = 0.9, 0.7, 0.5
XY = (0, 1)


def arm(rows, limits=None):
    """Revolute DH arm, rows (a, alpha, d); unit mass at the frame origin, inertia eye(3)."""
    limits = limits or [None] * len(rows)
    unit = Inertial(1.0, np.zeros(3), np.eye(3))
    specs = [LinkSpec(f"link{i + 1}", unit, limits=limits[i]) for i in range(len(rows))]
    return robot_from_dh("arm", [DHRow("revolute", a, al, d, 0.0) for a, al, d in rows], specs)


def two_link():
    return arm([(A1, 0.0, 0.0), (A2, 0.0, 0.0)])


def three_link(limits=None):
    return arm([(A1, 0.0, 0.0), (A2, 0.0, 0.0), (A3, 0.0, 0.0)], limits)


def anthropomorphic():
    return arm([(0.0, np.pi / 2, 0.0), (A2, 0.0, 0.0), (A3, 0.0, 0.0)])


def central_gradient(f, q, h=1e-6):
    """Central finite differences (f(q + h e_i) - f(q - h e_i)) / 2h, shape (..., n)."""
    return np.stack([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(q.shape[-1])], axis=-1)


Q2 = np.random.default_rng(1).uniform(-np.pi, np.pi, (100, 2))
Q3 = np.random.default_rng(2).uniform(-np.pi, np.pi, (100, 3))


def test_two_link_det_and_manipulability():
    J = jacobian(two_link(), Q2)[..., :2, :]
    s2 = np.sin(Q2[:, 1])
    np.testing.assert_allclose(np.linalg.det(J), A1 * A2 * s2, atol=1e-14)
    np.testing.assert_allclose(manipulability(J), np.abs(A1 * A2 * s2), atol=1e-14)
    w = manipulability_measure(two_link(), Q2, rows=XY)
    np.testing.assert_allclose(w, np.abs(A1 * A2 * s2), atol=1e-14)


def test_two_link_elbow_singularity_rank():
    q = np.array([[0.3, 0.0], [0.3, np.pi], [0.3, 1.0]])
    J = jacobian(two_link(), q)[..., :2, :]
    np.testing.assert_array_equal(rank(J), [1, 1, 2])
    assert manipulability(J)[0] < 1e-15


def test_anthropomorphic_det_JP():
    J = jacobian(anthropomorphic(), Q3)[..., :3, :]
    c2, s3, c23 = np.cos(Q3[:, 1]), np.sin(Q3[:, 2]), np.cos(Q3[:, 1] + Q3[:, 2])
    np.testing.assert_allclose(np.linalg.det(J), -A2 * A3 * s3 * (A2 * c2 + A3 * c23), atol=1e-14)
    np.testing.assert_allclose(manipulability(J), np.abs(A2 * A3 * s3 * (A2 * c2 + A3 * c23)), atol=1e-14)


def test_pinv_right_inverse_and_dls_limit():
    J = jacobian(three_link(), Q3)[..., :2, :]  # m = 2 < n = 3
    Jp = pinv(J)
    assert Jp.shape == (100, 3, 2)
    np.testing.assert_allclose(J @ Jp, np.broadcast_to(np.eye(2), (100, 2, 2)), atol=1e-9)
    np.testing.assert_allclose(Jp, np.linalg.pinv(J), atol=1e-8)
    # DLS -> pinv as k -> 0, with error O(k^2) where J has full row rank
    w = manipulability(J)
    ok = w > 0.05
    for k in (1e-2, 1e-3, 1e-4):
        err = np.max(np.abs(dls_inverse(J, k) - Jp)[ok])
        assert err < 1e4 * k**2
    # DLS is finite at a singularity where the pseudo-inverse formula fails
    Js = jacobian(three_link(), np.array([0.2, 0.0, 0.0]))[:2]
    assert np.all(np.isfinite(dls_inverse(Js, 0.1)))


def test_pinv_rank_deficient_falls_back_to_svd():
    Js = jacobian(three_link(), np.array([[0.2, 0.0, 0.0], [0.1, np.pi, 0.0]]))[..., :2, :]
    np.testing.assert_array_equal(rank(Js), [1, 1])
    np.testing.assert_allclose(pinv(Js), np.linalg.pinv(Js), atol=1e-12)
    # left pseudo-inverse for m > n with full column rank: J^+ J = I
    J6 = jacobian(three_link(), Q3[:5])
    np.testing.assert_allclose(pinv(J6) @ J6, np.broadcast_to(np.eye(3), (5, 3, 3)), atol=1e-12)


def test_null_projector():
    J = jacobian(three_link(), Q3)[..., :2, :]
    P = null_projector(J)
    np.testing.assert_allclose(J @ P, 0.0, atol=1e-12)
    np.testing.assert_allclose(P @ P, P, atol=1e-12)
    np.testing.assert_allclose(P, np.swapaxes(P, -1, -2), atol=1e-12)
    np.testing.assert_allclose(np.trace(P, axis1=-2, axis2=-1), 1.0, atol=1e-12)  # dim N(J) = n - m


def test_manipulability_gradient_vs_central_differences():
    robot = three_link()
    q = Q3[np.abs(np.sin(Q3[:, 1])) + np.abs(np.sin(Q3[:, 2])) > 0.5][:20]
    g = manipulability_gradient(robot, q, rows=XY)
    fd = central_gradient(lambda x: manipulability_measure(robot, x, XY), q)
    np.testing.assert_allclose(g, fd, atol=1e-8)


def test_joint_limit_distance_and_gradient():
    lim = [(-1.0, 2.0), (-2.0, 0.5), (-0.5, 0.5)]
    robot = three_link(lim)
    lo, hi = np.array(lim).T
    q = np.random.default_rng(3).uniform(lo, hi, (50, 3))
    expected = -np.sum(((q - (lo + hi) / 2) / (hi - lo)) ** 2, axis=-1) / 6
    np.testing.assert_allclose(joint_limit_distance(robot, q), expected, atol=1e-15)
    assert joint_limit_distance(robot, (lo + hi) / 2) == 0.0
    fd = central_gradient(lambda x: joint_limit_distance(robot, x), q)
    np.testing.assert_allclose(joint_limit_gradient(robot, q), fd, atol=1e-9)
    with pytest.raises(ValueError, match="joint1"):
        joint_limit_distance(three_link(), q)


@pytest.mark.parametrize("objective", ["manipulability", "joint_limits"])
def test_redundancy_resolution_tracks_and_climbs(objective):
    lim = [(-2.0, 2.0), (-2.5, 2.5), (-2.0, 2.0)]
    robot = three_link(lim)
    rng = np.random.default_rng(4)
    q = rng.uniform(-1.5, 1.5, (30, 3))
    q = q[manipulability_measure(robot, q, XY) > 0.05]
    v_e = rng.normal(size=(len(q), 2))
    k0 = 0.5
    qd = redundancy_resolution(robot, q, v_e, k0, objective, rows=XY)
    J = jacobian(robot, q)[..., :2, :]
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", J, qd), v_e, atol=1e-10)
    # the null-space term alone: no end-effector motion, and w grows (central differences of w)
    qn = redundancy_resolution(robot, q, np.zeros_like(v_e), k0, objective, rows=XY)
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", J, qn), 0.0, atol=1e-12)

    def w(x):
        if objective == "manipulability":
            return manipulability_measure(robot, x, XY)
        return joint_limit_distance(robot, x)

    h = 1e-6
    dw_dt = (w(q + h * qn) - w(q - h * qn)) / (2 * h)
    assert np.all(dw_dt > 0)
    # and dw/dt = k0 |P grad w|^2 (the gradient from central differences)
    grad = central_gradient(w, q, h)
    P = null_projector(J)
    Pg = np.einsum("...ij,...j->...i", P, grad)
    np.testing.assert_allclose(dw_dt, k0 * np.sum(Pg**2, axis=-1), rtol=1e-5, atol=1e-10)  # FD noise ~ eps/h


def test_redundancy_resolution_rows_required():
    with pytest.raises(ShapeError, match="rows"):
        redundancy_resolution(three_link(), np.zeros(3), np.zeros(2), 1.0)
    with pytest.raises(ShapeError, match="J"):
        manipulability(np.zeros(3))
    with pytest.raises(ShapeError, match="m <= n"):
        manipulability(np.zeros((6, 3)))
