"""Linear parametrisation tau = Y(q, qd, qdd) pi (Siciliano 7.2.4, seed "Dynamic parameters").

Y is built by Newton-Euler in the parameters (refmodel.regressor); the expected torques come
from the Lagrangian inverse dynamics (refmodel.dynamics: B from Jacobians, C from
Christoffel symbols), an independent formulation; pi from Steiner's theorem written out by
hand; the rotor columns of the planar 2R arm from the book's B (7.83).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_dynamics_identities import planar_2r, random_inertial, random_robot, robots, state

from refmodel.dynamics import friction, inverse_dynamics
from refmodel.errors import ShapeError
from refmodel.regressor import N_LINK_PARAMETERS, parameter_names, parameters, regressor
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, Rotor, robot_from_dh

K = N_LINK_PARAMETERS
ROBOTS = robots(77, 30)
IDS = [f"{r.name}-{i}" for i, r in enumerate(ROBOTS)]


def magnitude(Y: np.ndarray, pi: np.ndarray) -> np.ndarray:
    """|Y| |pi| per joint: the size of the terms summed into tau (scale for rounding)."""
    return np.abs(Y) @ np.abs(pi)


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_regressor_times_parameters_is_inverse_dynamics(robot, rotor_model):
    rng = np.random.default_rng(1)
    q, qd, qdd = state(robot, rng, 10)
    tau = inverse_dynamics(robot, q, qd, qdd, rotor_model=rotor_model)  # with friction, no contact
    Yf, pif = regressor(robot, q, qd, qdd, rotor_model, include_friction=True), parameters(robot, True)
    assert Yf.shape == (10, robot.n, 13 * robot.n)
    np.testing.assert_allclose(Yf @ pif, tau, rtol=0, atol=1e-10 * magnitude(Yf, pif).max())
    Y, pi = regressor(robot, q, qd, qdd, rotor_model), parameters(robot)
    assert Y.shape == (10, robot.n, K * robot.n)
    np.testing.assert_allclose(Y @ pi, tau - friction(robot, qd), rtol=0, atol=1e-10 * magnitude(Yf, pif).max())


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_regressor_is_upper_block_triangular(robot):
    """Seed: y_ij = 0 for i > j (joint i does not feel the parameters of links before it)."""
    rng = np.random.default_rng(2)
    Y = regressor(robot, *state(robot, rng, 5))
    for i in range(robot.n):
        for j in range(i):
            assert np.all(Y[..., i, K * j : K * (j + 1)] == 0.0)


def with_new_dynamics(robot: Robot, rng) -> Robot:
    """Same kinematics and gear ratios, new masses, inertias, rotor inertias and masses, friction."""
    def rotor(j):
        return Rotor(float(rng.uniform(1e-5, 1e-3)), j.rotor.gear_ratio, float(rng.uniform(0, 1))) if j.rotor else None

    joints = tuple(
        type(j)(j.name, j.kind, j.placement, j.limits, float(rng.uniform(0, 2)), float(rng.uniform(0, 1)), rotor(j))
        for j in robot.joints
    )
    links = tuple(type(lk)(lk.name, lk.frame, random_inertial(rng)) for lk in robot.links)
    return Robot(robot.name, joints, links, robot.gravity, robot.ee, convention=robot.convention)


@pytest.mark.parametrize("robot", ROBOTS[:15], ids=IDS[:15])
def test_regressor_depends_on_kinematics_only(robot):
    """Y is a function of q, qd, qdd, the geometry and the gear ratios: another robot with the
    same kinematics but different dynamic parameters has the same Y and tau = Y pi'."""
    rng = np.random.default_rng(3)
    other = with_new_dynamics(robot, rng)
    q, qd, qdd = state(robot, rng, 6)
    for rotor_model in ("full", "armature"):
        Y = regressor(robot, q, qd, qdd, rotor_model, include_friction=True)
        np.testing.assert_array_equal(regressor(other, q, qd, qdd, rotor_model, include_friction=True), Y)
        pi = parameters(other, True)
        tau = inverse_dynamics(other, q, qd, qdd, rotor_model=rotor_model)
        np.testing.assert_allclose(Y @ pi, tau, rtol=0, atol=1e-10 * magnitude(Y, pi).max())


def steiner_by_hand(m, c, I):
    """I + m (c^T c 1 - c c^T): inertia about the origin (parallel-axis theorem)."""
    return I + m * (c @ c * np.eye(3) - np.outer(c, c))


@pytest.mark.parametrize("convention", ["dh", "mdh"])
def test_parameters_of_augmented_links(convention):
    """pi_i = [m_i, m_i l_Ci, Ihat_i (xx xy xz yy yz zz), I_mi] with rotor i+1's mass lumped in link i
    at p_i: the origin of DH frame i (r = 0), or the MDH placement's origin
    Rx(alpha) Tx(a) Rz(theta) Tz(d) -> r = (a, -d sin(alpha), d cos(alpha)) in link frame i."""
    a, alpha, d, theta = 0.4, 0.7, 0.3, -0.2
    I1 = np.array([[0.3, 0.01, -0.02], [0.01, 0.25, 0.03], [-0.02, 0.03, 0.2]])
    I2 = np.diag([0.1, 0.12, 0.15])
    c1, c2 = np.array([0.1, -0.2, 0.05]), np.array([-0.3, 0.0, 0.1])
    specs = [
        LinkSpec("l1", Inertial(2.0, c1, I1), rotor=Rotor(1e-3, 50.0, 0.7)),
        LinkSpec("l2", Inertial(1.5, c2, I2), rotor=Rotor(2e-4, -30.0, 0.4)),
    ]
    rows = [DHRow("revolute", 0.2, 0.3, 0.1, 0.0), DHRow("revolute", a, alpha, d, theta)]
    robot = robot_from_dh("two", rows, specs, convention=convention)
    pi = parameters(robot).reshape(2, K)
    r = np.zeros(3) if convention == "dh" else np.array([a, -d * np.sin(alpha), d * np.cos(alpha)])
    m1 = 2.0 + 0.4
    first = 2.0 * c1 + 0.4 * r
    Ihat = steiner_by_hand(2.0, c1, I1) + steiner_by_hand(0.4, r, np.zeros((3, 3)))
    expected1 = [m1, *first, Ihat[0, 0], Ihat[0, 1], Ihat[0, 2], Ihat[1, 1], Ihat[1, 2], Ihat[2, 2], 1e-3]
    np.testing.assert_allclose(pi[0], expected1, rtol=1e-14, atol=1e-15)
    Ihat2 = steiner_by_hand(1.5, c2, I2)
    expected2 = [1.5, *(1.5 * c2), Ihat2[0, 0], Ihat2[0, 1], Ihat2[0, 2], Ihat2[1, 1], Ihat2[1, 2], Ihat2[2, 2], 2e-4]
    np.testing.assert_allclose(pi[1], expected2, rtol=1e-14, atol=1e-15)
    names = parameter_names(robot, include_friction=True)
    assert len(names) == 26
    assert (names[0], names[10], names[21], names[23], names[-1]) == ("m_1", "Im_1", "Im_2", "Fv_2", "Fs_2")


def test_rotor_columns_planar_2r():
    """Rotor 2 of the planar 2R arm enters B (7.83) as I_m2 [[1, k_r2], [k_r2, k_r2^2]] and no C
    (constant entries): its column is I_m2-free [qdd1 + k qdd2, k qdd1 + k^2 qdd2]; rotor 1 (base):
    [k_r1^2 qdd1, 0]. Armature: [0, k^2 qdd2] and [k_r1^2 qdd1, 0]."""
    rng = np.random.default_rng(4)
    robot, d = planar_2r(rng)
    q, qd, qdd = rng.normal(size=(3, 20, 2))
    Y = regressor(robot, q, qd, qdd, "full")
    k1, k2 = d["kr1"], d["kr2"]
    col2 = np.stack([qdd[:, 0] + k2 * qdd[:, 1], k2 * qdd[:, 0] + k2**2 * qdd[:, 1]], -1)
    np.testing.assert_allclose(Y[..., :, K + 10], col2, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(Y[..., :, 10], np.stack([k1**2 * qdd[:, 0], 0 * qdd[:, 0]], -1), rtol=1e-14)
    Ya = regressor(robot, q, qd, qdd, "armature")
    np.testing.assert_allclose(Ya[..., :, K + 10], np.stack([0 * qdd[:, 0], k2**2 * qdd[:, 1]], -1), rtol=1e-14)
    np.testing.assert_allclose(Ya[..., :, 10], Y[..., :, 10], rtol=1e-14)
    # everything but the I_m columns is the same in both rotor models
    mask = np.ones(2 * K, bool)
    mask[[10, K + 10]] = False
    np.testing.assert_array_equal(Y[..., mask], Ya[..., mask])


def test_friction_columns_and_no_rotor_column():
    rng = np.random.default_rng(5)
    robot = random_robot(rng, 3, rotors=False)
    q, qd, qdd = state(robot, rng, 4)
    Y = regressor(robot, q, qd, qdd, include_friction=True)
    n = robot.n
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        np.testing.assert_array_equal(Y[..., K * n + j], qd[:, j : j + 1] * e)
        np.testing.assert_array_equal(Y[..., K * n + n + j], np.sign(qd[:, j : j + 1]) * e)
        np.testing.assert_array_equal(Y[..., K * j + 10], 0.0)  # no rotor: zero column, I_m = 0 in pi
    assert np.all(parameters(robot)[10::K] == 0.0)


def test_batching_and_broadcasting():
    rng = np.random.default_rng(6)
    robot = random_robot(rng, 4)
    q = rng.normal(size=(2, 3, 4))
    qd, qdd = rng.normal(size=(3, 4)), rng.normal(size=4)
    Y = regressor(robot, q, qd, qdd)
    assert Y.shape == (2, 3, 4, 44)
    for a in range(2):
        for b in range(3):
            np.testing.assert_array_equal(Y[a, b], regressor(robot, q[a, b], qd[b], qdd))


def test_argument_errors():
    robot = random_robot(np.random.default_rng(7), 3)
    with pytest.raises(ShapeError, match="qd"):
        regressor(robot, np.zeros(3), np.zeros(2), np.zeros(3))
    with pytest.raises(ValueError, match="rotor_model"):
        regressor(robot, np.zeros(3), np.zeros(3), np.zeros(3), rotor_model="ideal")
