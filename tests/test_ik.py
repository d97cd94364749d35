"""Closed-form inverse kinematics (refmodel.ik) against direct kinematics.

Expected values come from identities (FK(IK(x)) = x, the drawn q is among the solutions)
and from the seed's closed forms (T_3^0 of the planar and anthropomorphic arms, T_6^3 of
the spherical wrist, p_6^0, n, s, a of the anthropomorphic arm with spherical wrist).
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel import ik
from refmodel.errors import ShapeError, UnreachableTarget
from refmodel.kinematics import fk
from refmodel.robot import DHRow, Inertial, LinkSpec, robot_from_dh

PI2 = np.pi / 2
N = 100
FK_TOL = 1e-12  # pose reproduction, m and rotation-matrix entries (lengths of order 1 m)
Q_TOL = 1e-10  # recovery of the drawn q in the regular region (|sin| >= sin 0.2 there)


def make_robot(name, rows, **kw):
    spec = [LinkSpec(f"link{i + 1}", Inertial(1.0, np.zeros(3), np.eye(3))) for i in range(len(rows))]
    return robot_from_dh(name, [DHRow("revolute", *r) for r in rows], spec, **kw)


A1, A2, A3 = 1.0, 0.7, 0.4  # planar
B2, B3 = 0.8, 0.6  # anthropomorphic arm
W6 = 0.2  # spherical wrist
C2, D4, D6 = 0.6, 0.5, 0.15  # arm with wrist

PLANAR = make_robot("planar", [(A1, 0, 0, 0), (A2, 0, 0, 0), (A3, 0, 0, 0)])
ARM = make_robot("arm", [(0, PI2, 0, 0), (B2, 0, 0, 0), (B3, 0, 0, 0)])
WRIST = make_robot("wrist", [(0, -PI2, 0, 0), (0, PI2, 0, 0), (0, 0, W6, 0)])
ARM6 = make_robot("arm6", [(0, PI2, 0, 0), (C2, 0, 0, 0), (0, PI2, 0, 0), (0, -PI2, D4, 0),
                           (0, PI2, 0, 0), (0, 0, D6, 0)])


def wrap(x):
    return np.remainder(x + np.pi, 2 * np.pi) - np.pi


def away(rng, size, margin=0.2):
    """Angles with |sin| >= sin(margin): uniform in +-[margin, pi - margin]."""
    return rng.choice([-1.0, 1.0], size) * rng.uniform(margin, np.pi - margin, size)


def q_planar(rng):
    return np.stack([rng.uniform(-np.pi, np.pi, N), away(rng, N), rng.uniform(-np.pi, np.pi, N)], -1)


def q_arm(rng, a2, l3, offset3=0.0):
    """Elbow away from s3 = 0 and wrist point at least 0.1 m from the z0 axis."""
    out = []
    while len(out) < N:
        q1, q2 = rng.uniform(-np.pi, np.pi, 2)
        q3 = away(rng, ()) - offset3
        if abs(a2 * np.cos(q2) + l3 * np.cos(q2 + q3 + offset3)) >= 0.1:
            out.append([q1, q2, q3])
    return np.array(out)


def q_wrist(rng):
    return np.stack([rng.uniform(-np.pi, np.pi, N), away(rng, N), rng.uniform(-np.pi, np.pi, N)], -1)


def q_arm6(rng):
    return np.concatenate([q_arm(rng, C2, D4, offset3=-PI2), q_wrist(rng)], -1)


def contains(Q, q, tol=Q_TOL):
    """For each target, is q (N, n) among the solutions Q (N, k, n) modulo 2 pi?"""
    return np.min(np.max(np.abs(wrap(Q - q[:, None, :])), axis=-1), axis=-1) <= tol


def n_distinct(Qi, tol=1e-6):
    reps = []
    for qk in Qi:
        if not any(np.max(np.abs(wrap(qk - r))) <= tol for r in reps):
            reps.append(qk)
    return len(reps)


# ----------------------------------------------------------------- the DH tables are the seed's


def test_dh_tables_match_seed_closed_forms():
    rng = np.random.default_rng(1)
    q = rng.uniform(-np.pi, np.pi, (20, 6))
    c, s = np.cos(q), np.sin(q)
    c1, s1, c2, s2, c4, s4, c5, s5, c6, s6 = c[:, 0], s[:, 0], c[:, 1], s[:, 1], c[:, 3], s[:, 3], \
        c[:, 4], s[:, 4], c[:, 5], s[:, 5]
    c12, s12 = np.cos(q[:, 0] + q[:, 1]), np.sin(q[:, 0] + q[:, 1])
    c123, s123 = np.cos(q[:, :3].sum(-1)), np.sin(q[:, :3].sum(-1))
    c23, s23 = np.cos(q[:, 1] + q[:, 2]), np.sin(q[:, 1] + q[:, 2])
    T = fk(PLANAR, q[:, :3])
    np.testing.assert_allclose(T[:, 0, 3], A1 * c1 + A2 * c12 + A3 * c123, atol=1e-14)
    np.testing.assert_allclose(T[:, 1, 3], A1 * s1 + A2 * s12 + A3 * s123, atol=1e-14)
    np.testing.assert_allclose(T[:, :2, 0], np.stack([c123, s123], -1), atol=1e-14)
    T = fk(ARM, q[:, :3])
    r = B2 * c2 + B3 * c23
    np.testing.assert_allclose(T[:, :3, 3], np.stack([c1 * r, s1 * r, B2 * s2 + B3 * s23], -1), atol=1e-14)
    T = fk(WRIST, q[:, 3:])
    R63 = np.stack([np.stack([c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5], -1),
                    np.stack([s4 * c5 * c6 + c4 * s6, -s4 * c5 * s6 + c4 * c6, s4 * s5], -1),
                    np.stack([-s5 * c6, s5 * s6, c5], -1)], -2)
    np.testing.assert_allclose(T[:, :3, :3], R63, atol=1e-14)
    np.testing.assert_allclose(T[:, :3, 3], W6 * R63[:, :, 2], atol=1e-14)
    T = fk(ARM6, q)
    a = np.stack([c1 * (c23 * c4 * s5 + s23 * c5) + s1 * s4 * s5,
                  s1 * (c23 * c4 * s5 + s23 * c5) - c1 * s4 * s5, s23 * c4 * s5 - c23 * c5], -1)
    n = np.stack([c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) + s1 * (s4 * c5 * c6 + c4 * s6),
                  s1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - c1 * (s4 * c5 * c6 + c4 * s6),
                  s23 * (c4 * c5 * c6 - s4 * s6) + c23 * s5 * c6], -1)
    sv = np.stack([c1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) + s1 * (-s4 * c5 * s6 + c4 * c6),
                   s1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) - c1 * (-s4 * c5 * s6 + c4 * c6),
                   -s23 * (c4 * c5 * s6 + s4 * c6) - c23 * s5 * s6], -1)
    pW = np.stack([C2 * c1 * c2 + D4 * c1 * s23, C2 * s1 * c2 + D4 * s1 * s23, C2 * s2 - D4 * c23], -1)
    p = pW + D6 * a
    np.testing.assert_allclose(T[:, :3, 3], p, atol=1e-14)
    np.testing.assert_allclose(T[:, :3, :3], np.stack([n, sv, a], -1), atol=1e-14)


# ----------------------------------------------------------------- FK(IK(x)) = x, q recovered


def test_three_link_planar_roundtrip():
    q = q_planar(np.random.default_rng(10))
    T = fk(PLANAR, q)
    phi = np.arctan2(T[:, 1, 0], T[:, 0, 0])
    Q = ik.ik_three_link_planar(A1, A2, A3, T[:, 0, 3], T[:, 1, 3], phi)
    assert Q.shape == (N, 2, 3)
    np.testing.assert_allclose(fk(PLANAR, Q), np.broadcast_to(T[:, None], (N, 2, 4, 4)), rtol=0, atol=FK_TOL)
    assert contains(Q, q).all()
    assert all(n_distinct(Qi) == 2 for Qi in Q)
    np.testing.assert_allclose(ik.solve(PLANAR, T), Q, atol=1e-15)


def test_anthropomorphic_arm_roundtrip():
    q = q_arm(np.random.default_rng(11), B2, B3)
    T = fk(ARM, q)
    Q = ik.ik_anthropomorphic_arm(B2, B3, T[:, :3, 3])
    assert Q.shape == (N, 4, 3)
    Tk = fk(ARM, Q)
    p_target = np.broadcast_to(T[:, None, :3, 3], (N, 4, 3))
    np.testing.assert_allclose(Tk[..., :3, 3], p_target, rtol=0, atol=FK_TOL)
    assert contains(Q, q).all()
    assert all(n_distinct(Qi) == 4 for Qi in Q)
    np.testing.assert_allclose(ik.solve(ARM, T), Q, atol=1e-15)


def test_anthropomorphic_arm_solution_order():
    """Row order (sigma_1, sigma_3): shoulder facing the target for rows 0, 1; s3 >= 0 in rows 0, 2."""
    q = q_arm(np.random.default_rng(12), B2, B3)
    p = fk(ARM, q)[:, :3, 3]
    Q = ik.ik_anthropomorphic_arm(B2, B3, p)
    facing = np.cos(Q[..., 0]) * p[:, None, 0] + np.sin(Q[..., 0]) * p[:, None, 1]
    assert (facing[:, :2] > 0).all() and (facing[:, 2:] < 0).all()
    assert (np.sin(Q[:, [0, 2], 2]) > 0).all() and (np.sin(Q[:, [1, 3], 2]) < 0).all()
    # Elbow a2 [c1 c2, s1 c2, s2] above the shoulder-wrist line in the vertical plane: rows 1 and 2.
    az = np.arctan2(p[:, 1], p[:, 0])
    elbow_r = B2 * np.cos(Q[..., 1]) * np.cos(Q[..., 0] - az[:, None])
    elbow_z = B2 * np.sin(Q[..., 1])
    up = np.hypot(p[:, 0], p[:, 1])[:, None] * elbow_z - p[:, None, 2] * elbow_r > 0
    assert (up == [False, True, True, False]).all()


def test_spherical_wrist_roundtrip():
    q = q_wrist(np.random.default_rng(13))
    T = fk(WRIST, q)
    Q = ik.ik_spherical_wrist(T[:, :3, :3])
    assert Q.shape == (N, 2, 3)
    np.testing.assert_allclose(fk(WRIST, Q), np.broadcast_to(T[:, None], (N, 2, 4, 4)), rtol=0, atol=FK_TOL)
    assert contains(Q, q).all()
    assert all(n_distinct(Qi) == 2 for Qi in Q)
    assert (Q[:, 0, 1] > 0).all() and (Q[:, 1, 1] < 0).all()
    assert not ik.wrist_singular(T[:, :3, :3]).any()
    np.testing.assert_allclose(ik.solve(WRIST, T), Q, atol=1e-15)


def test_arm_with_wrist_roundtrip():
    q = q_arm6(np.random.default_rng(14))
    T = fk(ARM6, q)
    Q = ik.ik_anthropomorphic_arm_with_wrist(C2, D4, D6, T)
    assert Q.shape == (N, 8, 6)
    np.testing.assert_allclose(fk(ARM6, Q), np.broadcast_to(T[:, None], (N, 8, 4, 4)), rtol=0, atol=FK_TOL)
    assert contains(Q, q).all()
    assert all(n_distinct(Qi) == 8 for Qi in Q)
    np.testing.assert_allclose(ik.solve(ARM6, T), wrap(Q), atol=1e-15)


def test_batch_axes_and_shapes():
    rng = np.random.default_rng(15)
    q = q_arm6(rng)[:10].reshape(2, 5, 6)
    T = fk(ARM6, q)
    Q = ik.solve(ARM6, T)
    assert Q.shape == (2, 5, 8, 6)
    np.testing.assert_allclose(Q[1, 3], ik.solve(ARM6, T[1, 3]), atol=1e-15)
    assert ik.solve(ARM6, T[0, 0]).shape == (8, 6)
    assert ik.ik_three_link_planar(A1, A2, A3, 1.2, 0.5, 0.1).shape == (2, 3)
    with pytest.raises(ShapeError, match="T"):
        ik.solve(ARM6, np.eye(3))
    with pytest.raises(ShapeError, match="p"):
        ik.ik_anthropomorphic_arm(B2, B3, [1.0, 0.0])


# ----------------------------------------------------------------- solve(): base, tool, offsets


def test_solve_with_base_tool_and_theta_offsets():
    rows = [(0, PI2, 0, 0.3), (C2, 0, 0, -0.2), (0, PI2, 0, PI2), (0, -PI2, D4, 0.0),
            (0, PI2 + 2 * np.pi, 0, 1.0), (0, 0, D6, -0.5)]
    robot = make_robot("arm6_offsets", rows, base=((0.1, -0.2, 0.3), (0.2, -0.1, 0.4)),
                       tool=((0.01, 0.02, 0.05), (0.3, 0.0, -0.2)))
    assert ik.identify_structure(robot).name == "anthropomorphic_arm_with_wrist"
    rng = np.random.default_rng(16)
    q = rng.uniform(-np.pi, np.pi, (N, 6))
    T = fk(robot, q)
    Q = ik.solve(robot, T)
    np.testing.assert_allclose(fk(robot, Q), np.broadcast_to(T[:, None], (N, 8, 4, 4)), rtol=0, atol=FK_TOL)
    assert contains(Q, q, tol=1e-6).all()  # random q: some near singular configurations
    assert (-np.pi <= Q).all()
    assert (np.pi > Q).all()


def test_solve_not_implemented():
    two_r = make_robot("2R", [(1.0, 0, 0, 0), (0.5, 0, 0, 0)])
    with pytest.raises(NotImplementedError, match="2R"):
        ik.solve(two_r, np.eye(4))
    mirrored = make_robot("mirrored", [(0, -PI2, 0, 0), (B2, 0, 0, 0), (B3, 0, 0, 0)])
    with pytest.raises(NotImplementedError, match="no closed-form"):
        ik.solve(mirrored, np.eye(4))
    prismatic = robot_from_dh("P", [DHRow("prismatic", 0, 0, 0, 0)] * 3,
                              [LinkSpec("l", Inertial(1.0, np.zeros(3), np.eye(3)))] * 3)
    with pytest.raises(NotImplementedError, match="revolute"):
        ik.solve(prismatic, np.eye(4))


# ----------------------------------------------------------------- unreachable targets, boundary


def test_planar_unreachable_too_far_and_too_close():
    phi = 0.3
    off = A3 * np.array([np.cos(phi), np.sin(phi)])
    far = off + (A1 + A2) * 1.001 * np.array([0.6, 0.8])
    close = off + abs(A1 - A2) * 0.5 * np.array([0.6, 0.8])
    ok = off + 1.2 * np.array([0.6, 0.8])
    with pytest.raises(UnreachableTarget, match=r"too far.*c2.*exceeds 1"):
        ik.ik_three_link_planar(A1, A2, A3, far[0], far[1], phi)
    with pytest.raises(UnreachableTarget, match=r"batch index \(1,\).*too close.*1 of 3"):
        ik.ik_three_link_planar(A1, A2, A3, [ok[0], close[0], ok[0]], [ok[1], close[1], ok[1]], phi)


def test_arm_unreachable():
    with pytest.raises(UnreachableTarget, match="too far"):
        ik.ik_anthropomorphic_arm(B2, B3, [1.0, 1.0, 1.0])
    with pytest.raises(UnreachableTarget, match="too close"):
        ik.ik_anthropomorphic_arm(B2, B3, [0.05, 0.0, 0.1])
    T = np.eye(4)
    T[:3, 3] = [2.0, 0.0, 0.0]
    with pytest.raises(UnreachableTarget, match=r"wrist point.*too far"):
        ik.ik_anthropomorphic_arm_with_wrist(C2, D4, D6, T)
    T[:3, 3] = [0.0, 0.0, D6 + 0.05]  # wrist point 0.05 from the shoulder, |C2 - D4| = 0.1
    with pytest.raises(UnreachableTarget, match="too close"):
        ik.solve(ARM6, T)
    T[:3, :3] = 1.01 * np.eye(3)
    with pytest.raises(UnreachableTarget, match="not a rotation"):
        ik.solve(ARM6, T)


def test_boundary_targets_are_clamped():
    """Stretched (q2 = 0) and folded (q2 = pi) planar arm: both solutions equal and exact."""
    for q2 in (0.0, np.pi):
        q = np.array([0.7, q2, -0.4])
        T = fk(PLANAR, q)
        Q = ik.solve(PLANAR, T)
        np.testing.assert_allclose(fk(PLANAR, Q), np.broadcast_to(T, (2, 4, 4)), atol=FK_TOL)
        assert n_distinct(Q) == 1
        assert contains(Q[None], q[None], tol=1e-7).all()
    # Stretched anthropomorphic arm, then 1e-9 beyond the reach: clamped vs raised.
    p = (B2 + B3) * np.array([0.6, 0.0, 0.8])
    Q = ik.ik_anthropomorphic_arm(B2, B3, p)
    np.testing.assert_allclose(fk(ARM, Q)[:, :3, 3], np.broadcast_to(p, (4, 3)), atol=FK_TOL)
    assert n_distinct(Q) == 2
    with pytest.raises(UnreachableTarget, match="too far"):
        ik.ik_anthropomorphic_arm(B2, B3, p * (1 + 1e-9))


# ----------------------------------------------------------------- singular wrist s5 = 0


@pytest.mark.parametrize("q5", [0.0, np.pi, -np.pi])
def test_singular_wrist_convention(q5):
    rng = np.random.default_rng(17)
    q4, q6 = rng.uniform(-np.pi, np.pi, (2, 20))
    q = np.stack([q4, np.full(20, q5), q6], -1)
    T = fk(WRIST, q)
    R = T[:, :3, :3]
    assert ik.wrist_singular(R).all()
    Q = ik.ik_spherical_wrist(R)
    np.testing.assert_array_equal(Q[:, 0], Q[:, 1])
    np.testing.assert_array_equal(Q[..., 0], 0.0)
    # c5 = 1: only theta4 + theta6 matters; c5 = -1: only theta6 - theta4.
    expected6 = q4 + q6 if q5 == 0.0 else q6 - q4
    np.testing.assert_allclose(wrap(Q[:, 0, 2] - expected6), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.cos(Q[..., 1]), np.cos(q5), atol=1e-15)
    np.testing.assert_allclose(fk(WRIST, Q), np.broadcast_to(T[:, None], (20, 2, 4, 4)), atol=FK_TOL)


def test_singular_wrist_in_six_dof_arm():
    rng = np.random.default_rng(18)
    q = q_arm6(rng)[:20]
    q[:, 4] = 0.0
    T = fk(ARM6, q)
    Q = ik.solve(ARM6, T)
    np.testing.assert_allclose(fk(ARM6, Q), np.broadcast_to(T[:, None], (20, 8, 4, 4)), atol=FK_TOL)
    # The arm solution q[:3] carries the singular wrist: its two wrist rows coincide, theta4 = 0.
    first = np.argmin(np.max(np.abs(wrap(Q[..., :3] - q[:, None, :3])), -1), -1)
    assert (first % 2 == 0).all()
    rows = Q[np.arange(20), first]
    np.testing.assert_allclose(rows, Q[np.arange(20), first + 1], atol=0)
    np.testing.assert_allclose(rows[:, 3], 0.0, atol=0)
    np.testing.assert_allclose(wrap(rows[:, 5] - q[:, 3] - q[:, 5]), 0.0, atol=1e-12)


def test_near_singular_wrist_is_accurate():
    """FK reproduction does not degrade as s5 -> 0 (theta6 from R_6^5, not from r31, r32)."""
    rng = np.random.default_rng(19)
    for q5 in (1e-6, 1e-9, 1e-12, 3e-13):
        q = np.stack([rng.uniform(-np.pi, np.pi, 20), np.full(20, q5), rng.uniform(-np.pi, np.pi, 20)], -1)
        T = fk(WRIST, q)
        Q = ik.ik_spherical_wrist(T[:, :3, :3])
        np.testing.assert_allclose(fk(WRIST, Q), np.broadcast_to(T[:, None], (20, 2, 4, 4)), atol=FK_TOL)


def test_shoulder_singularity_convention():
    p = np.array([0.0, 0.0, 0.9])
    Q = ik.ik_anthropomorphic_arm(B2, B3, p)
    np.testing.assert_array_equal(Q[:, 0], [0.0, 0.0, -np.pi, -np.pi])
    np.testing.assert_allclose(fk(ARM, Q)[:, :3, 3], np.broadcast_to(p, (4, 3)), atol=FK_TOL)
