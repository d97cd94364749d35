"""Identities of the Lagrangian dynamic model (Siciliano 7.1-7.3) on random DH and MDH robots.

Expected values come from closed forms (the book's planar 2R arm with motors, the seed's
pendulum with a geared motor), from independent computations (kinetic energy from the
link and rotor velocities, complex-step gradients of T and U, central finite differences
of B) or from identities (symmetry, skew-symmetry, q_1 invariance, direct and inverse
dynamics). Tolerances: "rounding" checks use RTOL times the magnitude of the terms being
summed; finite-difference checks use a Richardson estimate of the h^2 truncation error.

``random_robot`` is also used by tests/test_regressor.py and tests/test_simulate.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel.coriolis import coriolis_matrix, coriolis_matrix_h, inertia_matrix_derivative, inertia_matrix_dot
from refmodel.dynamics import forward_dynamics, friction, inverse_dynamics
from refmodel.inertia import combine
from refmodel.kinematics import chain_poses
from refmodel.lagrange import gravity, inertia_matrix, kinetic_energy, potential_energy
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, Rotor, robot_from_dh
from refmodel.rotations import unskew
from refmodel.sampling import sample_configurations

EPS = np.finfo(float).eps
RTOL = 1e-12  # a few thousand ulps: sums of O(n^2) products of rounded kinematics
H_CS = 1e-30  # complex step


# ----------------------------------------------------------------------------- random robots


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """Uniform random rotation (QR of a Gaussian matrix, signs fixed, det +1)."""
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def random_inertial(rng: np.random.Generator, mass: float | None = None) -> Inertial:
    """Physically valid inertial data by construction: second moments s_x, s_y, s_z >= 0 give
    principal moments (s_y + s_z, s_x + s_z, s_x + s_y), which obey the triangle inequality;
    the tensor is rotated by a random rotation; centre of mass within 0.5 m."""
    m = float(rng.uniform(0.2, 5.0)) if mass is None else mass
    s = m * rng.uniform(1e-3, 0.1, size=3)
    R = random_rotation(rng)
    I = R @ np.diag([s[1] + s[2], s[0] + s[2], s[0] + s[1]]) @ R.T
    return Inertial(m, rng.uniform(-0.5, 0.5, size=3), 0.5 * (I + I.T))


def random_robot(
    rng: np.random.Generator,
    n: int | None = None,
    convention: str | None = None,
    *,
    rotors: bool = True,
    friction: bool = True,
    coulomb: bool = True,
    kinds: tuple[str, ...] | None = None,
) -> Robot:
    """A random serial robot with 1..6 revolute/prismatic joints, DH or MDH, random base and
    tool, gravity of 9.81 m/s^2 in a random direction, valid inertias, and (optionally)
    rotors on about half of the joints and viscous (+ Coulomb) friction."""
    if n is None:
        n = len(kinds) if kinds is not None else int(rng.integers(1, 7))
    convention = str(rng.choice(["dh", "mdh"])) if convention is None else convention
    if kinds is None:
        kinds = tuple(str(k) for k in rng.choice(["revolute", "prismatic"], size=n, p=[0.7, 0.3]))
    rows = [
        DHRow(k, rng.uniform(-1, 1), rng.uniform(-np.pi, np.pi), rng.uniform(-1, 1), rng.uniform(-np.pi, np.pi))
        for k in kinds
    ]
    specs = []
    for i in range(n):
        rotor = None
        if rotors and rng.random() < 0.5:
            rotor = Rotor(
                inertia=float(rng.uniform(1e-5, 1e-3)),
                gear_ratio=float(rng.choice([-1, 1]) * rng.uniform(1.0, 50.0)),
                mass=float(rng.uniform(0.0, 1.0)),
            )
        specs.append(
            LinkSpec(
                f"link{i + 1}",
                random_inertial(rng),
                viscous_friction=float(rng.uniform(0.0, 2.0)) if friction else 0.0,
                coulomb_friction=float(rng.uniform(0.0, 1.0)) if friction and coulomb else 0.0,
                rotor=rotor,
            )
        )
    g = rng.normal(size=3)
    pose = (lambda: (tuple(rng.uniform(-0.5, 0.5, 3)), tuple(rng.uniform(-np.pi, np.pi, 3)))) if rng.random() < 0.5 \
        else (lambda: None)
    return robot_from_dh(
        f"random{n}{convention}", rows, specs, convention=convention, gravity=9.81 * g / np.linalg.norm(g),
        base=pose(), tool=pose(),
    )


def robots(seed: int, count: int, **kw) -> list[Robot]:
    rng = np.random.default_rng(seed)
    return [random_robot(rng, **kw) for _ in range(count)]


def state(robot: Robot, rng: np.random.Generator, k: int = 8) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """k random (q, qd, qdd) within limits, velocities and accelerations O(1)."""
    q = sample_configurations(robot, k, rng)
    return q, rng.normal(size=(k, robot.n)), rng.normal(size=(k, robot.n))


ROBOTS = robots(2024, 30)
IDS = [f"{r.name}-{i}" for i, r in enumerate(ROBOTS)]


# ----------------------------------------------------------------------------- independent T


def kinetic_energy_from_velocities(robot: Robot, q: np.ndarray, qd: np.ndarray, rotor_model: str = "full"):
    """T = sum_i 1/2 m_i v_Ci^T v_Ci + 1/2 w_i^T R_i I_i R_i^T w_i + rotor terms, with every velocity
    obtained by a complex step of the poses along qd (v = d/dt p, S(w) = R-dot R^T): no Jacobian.

    Rotor i (design.md "Rotors"): mass m_m at p_{i-1} moving with body i-1, spin inertia I_m about
    z_{i-1} with angular velocity w_{i-1} + k_r qd_i z_{i-1} ("full") or only k_r qd_i ("armature").
    """
    poses = chain_poses(robot, q + 1j * H_CS * qd)
    T = np.zeros(q.shape[:-1])
    for i, link in enumerate(robot.links):
        X = poses.link[..., i, :, :]
        R, Rd = X[..., :3, :3].real, X[..., :3, :3].imag / H_CS
        v = (X[..., :3, :3] @ link.inertial.com + X[..., :3, 3]).imag / H_CS
        w = unskew(Rd @ np.swapaxes(R, -1, -2))
        Iw = R @ link.inertial.inertia @ np.swapaxes(R, -1, -2)
        T += 0.5 * link.inertial.mass * np.sum(v * v, -1) + 0.5 * np.einsum("...a,...ab,...b->...", w, Iw, w)
    for i, joint in enumerate(robot.joints):
        r = joint.rotor
        if r is None:
            continue
        Z = poses.joint[..., i, :, :]  # fixed on body i-1: axis z_{i-1}, origin p_{i-1}
        v = Z[..., :3, 3].imag / H_CS
        w_prev = unskew((Z[..., :3, :3].imag / H_CS) @ np.swapaxes(Z[..., :3, :3].real, -1, -2))
        spin = np.sum(Z[..., :3, 2].real * w_prev, -1) + r.gear_ratio * qd[..., i]
        if rotor_model == "armature":
            spin = r.gear_ratio * qd[..., i]
        T += 0.5 * r.mass * np.sum(v * v, -1) + 0.5 * r.inertia * spin**2
    return T


def complex_step_gradient(fun, q: np.ndarray) -> np.ndarray:
    """(dfun/dq) (..., n) of a scalar function accepting complex q, by complex steps along e_k."""
    n = q.shape[-1]
    return np.stack([fun(q + 1j * H_CS * np.eye(n)[k]).imag / H_CS for k in range(n)], axis=-1)


def scale_of(*arrays) -> float:
    return max(float(np.max(np.abs(a))) for a in arrays)


# ----------------------------------------------------------------------------- B(q)


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_inertia_matrix_symmetric_positive_definite(robot):
    rng = np.random.default_rng(1)
    q = sample_configurations(robot, 50, rng)
    for rotor_model in ("full", "armature"):
        B = inertia_matrix(robot, q, rotor_model)
        assert B.shape == (50, robot.n, robot.n)
        np.testing.assert_array_equal(B, np.swapaxes(B, -1, -2))
        w = np.linalg.eigvalsh(B)
        assert np.all(w > 0), f"B not positive definite: min eigenvalue {w.min()}"
        np.linalg.cholesky(B)


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_inertia_matrix_independent_of_q1(robot):
    """Moving joint 1 moves the whole chain rigidly about/along z_0: T and B do not change."""
    rng = np.random.default_rng(2)
    q = sample_configurations(robot, 20, rng)
    shift = np.zeros(robot.n)
    shift[0] = rng.uniform(-3, 3)
    for rotor_model in ("full", "armature"):
        B0 = inertia_matrix(robot, q, rotor_model)
        B1 = inertia_matrix(robot, q + shift, rotor_model)
        np.testing.assert_allclose(B1, B0, rtol=0, atol=RTOL * scale_of(B0))
        dB = inertia_matrix_derivative(robot, q, rotor_model)[..., 0]
        np.testing.assert_allclose(dB, 0.0, rtol=0, atol=RTOL * scale_of(B0))


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_kinetic_energy_from_link_and_rotor_velocities(robot, rotor_model):
    """1/2 qd^T B qd = kinetic_energy = T computed from the velocities of every body (no Jacobians)."""
    rng = np.random.default_rng(3)
    q, qd, _ = state(robot, rng, 20)
    T_ref = kinetic_energy_from_velocities(robot, q, qd, rotor_model)
    B = inertia_matrix(robot, q, rotor_model)
    T_B = 0.5 * np.einsum("...i,...ij,...j->...", qd, B, qd)
    T = kinetic_energy(robot, q, qd, rotor_model)
    np.testing.assert_allclose(T, T_ref, rtol=RTOL)
    np.testing.assert_allclose(T_B, T_ref, rtol=RTOL)


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_gravity_is_gradient_of_potential_energy(robot):
    rng = np.random.default_rng(4)
    q = sample_configurations(robot, 20, rng)
    g_cs = complex_step_gradient(lambda x: potential_energy(robot, x), q)
    masses = sum(lk.inertial.mass for lk in robot.links) + sum(j.rotor.mass for j in robot.joints if j.rotor)
    np.testing.assert_allclose(gravity(robot, q), g_cs, rtol=0, atol=RTOL * 9.81 * masses * 10)


# ----------------------------------------------------------------------------- C(q, qd)


def bdot_central_difference(robot, q, qd, rotor_model, h):
    """(B(q + h qd) - B(q - h qd)) / 2h: error c h^2 + rounding eps |B| / h."""
    return (inertia_matrix(robot, q + h * qd, rotor_model) - inertia_matrix(robot, q - h * qd, rotor_model)) / (2 * h)


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_bdot_minus_2c_is_skew_symmetric(robot, rotor_model):
    """N = B-dot - 2C = -N^T, with B-dot by central differences of B (independent of C).

    Tolerance: the truncation error of D(h) is ~c h^2, so |D(2h) - D(h)| / 3 estimates it
    (Richardson); 10x that, plus 100 eps |B| / h for rounding, bounds |D(h) - B-dot|.
    """
    rng = np.random.default_rng(5)
    q, qd, _ = state(robot, rng, 10)
    h = 1e-4
    D1 = bdot_central_difference(robot, q, qd, rotor_model, h)
    D2 = bdot_central_difference(robot, q, qd, rotor_model, 2 * h)
    B = inertia_matrix(robot, q, rotor_model)
    tol = 10 * np.max(np.abs(D2 - D1)) / 3 + 100 * EPS * scale_of(B) / h
    C = coriolis_matrix(robot, q, qd, rotor_model)
    N = D1 - 2 * C
    assert np.max(np.abs(N + np.swapaxes(N, -1, -2))) <= 2 * tol + RTOL * scale_of(C)
    # the complex-step B-dot of refmodel.coriolis agrees with the difference quotient
    np.testing.assert_allclose(inertia_matrix_dot(robot, q, qd, rotor_model), D1, rtol=0, atol=tol)
    # and with it, N is skew to rounding
    Nc = inertia_matrix_dot(robot, q, qd, rotor_model) - 2 * C
    np.testing.assert_allclose(Nc + np.swapaxes(Nc, -1, -2), 0.0, rtol=0, atol=RTOL * scale_of(C, B))


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_coriolis_factorisation_h(robot):
    """S'' (h_ijk of the seed) gives the same C qd, and qd^T (B-dot - 2 S'') qd = 0."""
    rng = np.random.default_rng(6)
    q, qd, _ = state(robot, rng, 10)
    C = coriolis_matrix(robot, q, qd)
    S = coriolis_matrix_h(robot, q, qd)
    Bdot = inertia_matrix_dot(robot, q, qd)
    atol = RTOL * scale_of(C, S, Bdot, inertia_matrix(robot, q)) * scale_of(qd) * robot.n
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", S, qd), np.einsum("...ij,...j->...i", C, qd), atol=atol)
    N = Bdot - 2 * S
    np.testing.assert_allclose(np.einsum("...i,...ij,...j->...", qd, N, qd), 0.0, atol=atol * scale_of(qd) * robot.n)


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_lagrange_equations(robot, rotor_model):
    """tau = d/dt (dL/dqd)^T - (dL/dq)^T with L = T - U, computed independently of C:
    d/dt (B qd) = B qdd + B-dot qd (B-dot by a complex step of B along qd), dT/dq and dU/dq
    by complex steps of kinetic_energy and potential_energy; friction added, no contact."""
    rng = np.random.default_rng(7)
    q, qd, qdd = state(robot, rng, 10)
    B = inertia_matrix(robot, q, rotor_model)
    Bdot = inertia_matrix(robot, q + 1j * H_CS * qd, rotor_model).imag / H_CS
    dT_dq = complex_step_gradient(lambda x: kinetic_energy(robot, x, qd, rotor_model), q)
    dU_dq = complex_step_gradient(lambda x: potential_energy(robot, x), q)
    mv = np.einsum("...ij,...j->...i", B, qdd) + np.einsum("...ij,...j->...i", Bdot, qd)
    tau_lagrange = mv - dT_dq + dU_dq + friction(robot, qd)
    tau = inverse_dynamics(robot, q, qd, qdd, rotor_model=rotor_model)
    scale = scale_of(mv, dT_dq, dU_dq, tau)
    np.testing.assert_allclose(tau, tau_lagrange, rtol=0, atol=RTOL * scale * robot.n)


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_forward_dynamics_inverts_inverse_dynamics(robot, rotor_model):
    """qdd -> tau (with friction and a contact wrench h_e) -> qdd. The residual
    tau(qdd_back) - tau is at rounding (backward-stable solve); qdd_back - qdd is bounded
    by cond(B) times rounding."""
    rng = np.random.default_rng(8)
    q, qd, qdd = state(robot, rng, 10)
    h_e = rng.normal(size=(10, 6))
    tau = inverse_dynamics(robot, q, qd, qdd, h_e, rotor_model)
    qdd_back = forward_dynamics(robot, q, qd, tau, h_e, rotor_model)
    tau_back = inverse_dynamics(robot, q, qd, qdd_back, h_e, rotor_model)
    B = inertia_matrix(robot, q, rotor_model)
    np.testing.assert_allclose(tau_back, tau, rtol=0, atol=RTOL * scale_of(tau, B @ qdd[..., None]) * robot.n)
    cond = np.linalg.cond(B)[:, None]
    assert np.all(np.abs(qdd_back - qdd) <= 1e3 * EPS * cond * robot.n * (1 + np.abs(qdd).max()))


# ----------------------------------------------------------------------------- closed forms


def planar_2r(rng, k_r=(30.0, 20.0)):
    """The book's planar 2R arm with motors at the joints (Siciliano 7.3.2), random data."""
    a1, a2 = rng.uniform(0.3, 1.5, 2)
    l1, l2 = a1 * rng.uniform(0.2, 0.8), a2 * rng.uniform(0.2, 0.8)
    links = [random_inertial(rng), random_inertial(rng)]
    links = [Inertial(L.mass, np.array([l - a, 0.0, 0.0]), L.inertia) for L, l, a in zip(links, (l1, l2), (a1, a2))]
    rotors = [Rotor(float(rng.uniform(1e-4, 1e-2)), k, float(rng.uniform(0.1, 2.0))) for k in k_r]
    specs = [LinkSpec(f"link{i + 1}", links[i], rotor=rotors[i]) for i in range(2)]
    rows = [DHRow("revolute", a1, 0.0, 0.0, 0.0), DHRow("revolute", a2, 0.0, 0.0, 0.0)]
    robot = robot_from_dh("planar2r", rows, specs, gravity=(0.0, -9.81, 0.0))
    data = dict(a1=a1, l1=l1, l2=l2, m1=links[0].mass, m2=links[1].mass, I1=links[0].inertia[2, 2],
                I2=links[1].inertia[2, 2], Im1=rotors[0].inertia, Im2=rotors[1].inertia, kr1=k_r[0], kr2=k_r[1],
                mm2=rotors[1].mass)
    return robot, data


def planar_2r_B(d, q2, rotor_model="full"):
    """Siciliano (7.83): b11, b12, b22 of the planar 2R arm with motors; "armature" keeps only
    k_r^2 I_m of each rotor (drops I_m2 from b11 and k_r2 I_m2 from b12)."""
    c2 = np.cos(q2)
    full = rotor_model == "full"
    b11 = (d["I1"] + d["m1"] * d["l1"] ** 2 + d["kr1"] ** 2 * d["Im1"] + d["I2"]
           + d["m2"] * (d["a1"] ** 2 + d["l2"] ** 2 + 2 * d["a1"] * d["l2"] * c2) + full * d["Im2"]
           + d["mm2"] * d["a1"] ** 2)
    b12 = d["I2"] + d["m2"] * (d["l2"] ** 2 + d["a1"] * d["l2"] * c2) + full * d["kr2"] * d["Im2"]
    b22 = np.broadcast_to(d["I2"] + d["m2"] * d["l2"] ** 2 + d["kr2"] ** 2 * d["Im2"], np.shape(q2))
    return np.stack([np.stack([b11, b12], -1), np.stack([b12, b22], -1)], -2)


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
def test_planar_2r_with_motors_closed_form(rotor_model):
    rng = np.random.default_rng(9)
    robot, d = planar_2r(rng)
    q = rng.uniform(-np.pi, np.pi, (100, 2))
    B = inertia_matrix(robot, q, rotor_model)
    np.testing.assert_allclose(B, planar_2r_B(d, q[:, 1], rotor_model), rtol=RTOL)


def test_planar_2r_rotor_coupling_figures():
    """full - armature = I_m2 [[1, k_r2], [k_r2, 0]]: non-zero off the diagonal (k_r2 I_m2 in
    b_12) and I_m2 in b_11 (rotor 2 turns with link 1); rotor 1 on the base adds none."""
    rng = np.random.default_rng(10)
    robot, d = planar_2r(rng)
    q = rng.uniform(-np.pi, np.pi, (100, 2))
    diff = inertia_matrix(robot, q, "full") - inertia_matrix(robot, q, "armature")
    expected = d["Im2"] * np.array([[1.0, d["kr2"]], [d["kr2"], 0.0]])
    np.testing.assert_allclose(diff, np.broadcast_to(expected, diff.shape), rtol=1e-9, atol=RTOL * d["Im2"])
    assert abs(diff[0, 0, 1]) > 1e-3 * abs(d["kr2"]) * d["Im2"]


def test_planar_2r_coriolis_and_gravity_closed_form():
    """Siciliano 7.3.2: h = -m_l2 a1 l2 s2, C = [[h qd2, h (qd1 + qd2)], [-h qd1, 0]];
    S'' from h_ijk = db_ij/dq_k - 1/2 db_jk/dq_i: [[2h qd2, h qd2], [-h qd1 + h qd2/2, -h qd1/2]]
    whose N'' = B-dot - 2 S'' is not skew; g with g0 = [0, -g, 0]."""
    rng = np.random.default_rng(11)
    robot, d = planar_2r(rng)
    q, qd = rng.uniform(-np.pi, np.pi, (50, 2)), rng.normal(size=(50, 2))
    h = -d["m2"] * d["a1"] * d["l2"] * np.sin(q[:, 1])
    z = np.zeros_like(h)
    C = np.stack([np.stack([h * qd[:, 1], h * (qd[:, 0] + qd[:, 1])], -1), np.stack([-h * qd[:, 0], z], -1)], -2)
    S = np.stack([np.stack([2 * h * qd[:, 1], h * qd[:, 1]], -1),
                  np.stack([-h * qd[:, 0] + h * qd[:, 1] / 2, -h * qd[:, 0] / 2], -1)], -2)
    atol = RTOL * d["m2"] * d["a1"] * d["l2"] * 10
    np.testing.assert_allclose(coriolis_matrix(robot, q, qd), C, rtol=0, atol=atol)
    np.testing.assert_allclose(coriolis_matrix_h(robot, q, qd), S, rtol=0, atol=atol)
    N = inertia_matrix_dot(robot, q, qd) - 2 * coriolis_matrix_h(robot, q, qd)
    asym = np.abs(N + np.swapaxes(N, -1, -2)).max(axis=(-1, -2))
    big = np.abs(h) * np.abs(qd).max(axis=-1) > 1e-2
    assert np.all(asym[big] > 1e-3), "B-dot - 2 S'' should not be skew-symmetric for the planar 2R arm"
    g0 = 9.81
    c1, c12 = np.cos(q[:, 0]), np.cos(q[:, 0] + q[:, 1])
    g2 = d["m2"] * d["l2"] * g0 * c12
    g1 = (d["m1"] * d["l1"] + d["mm2"] * d["a1"] + d["m2"] * d["a1"]) * g0 * c1 + g2
    np.testing.assert_allclose(gravity(robot, q), np.stack([g1, g2], -1), rtol=0, atol=RTOL * 100)


def test_seed_pendulum_with_geared_motor():
    """Seed: (I + I_m k_r^2) theta'' + F theta' + m g l sin(theta) = tau, theta from the
    hanging position. DH link of length l with its centre of mass at the tip, g0 along +x
    (so theta = 0 hangs), the motor on the base."""
    m, l, I_c, I_m, k_r, F = 1.3, 0.7, 0.02, 3e-4, 40.0, 0.15
    I = I_c + m * l**2
    spec = LinkSpec("pendulum", Inertial(m, np.zeros(3), np.diag([0.01, I_c, I_c])), viscous_friction=F,
                    rotor=Rotor(I_m, k_r, 0.5))
    robot = robot_from_dh("pendulum", [DHRow("revolute", l, 0.0, 0.0, 0.0)], [spec], gravity=(9.81, 0.0, 0.0))
    rng = np.random.default_rng(12)
    th, thd, thdd = rng.uniform(-np.pi, np.pi, (3, 40, 1))
    tau = (I + I_m * k_r**2) * thdd + F * thd + m * 9.81 * l * np.sin(th)
    for rotor_model in ("full", "armature"):  # rotor 1 is on the base: both models agree
        np.testing.assert_allclose(inverse_dynamics(robot, th, thd, thdd, rotor_model=rotor_model), tau, rtol=1e-12,
                                   atol=1e-12)
        np.testing.assert_allclose(forward_dynamics(robot, th, thd, tau, rotor_model=rotor_model), thdd, rtol=1e-10,
                                   atol=1e-12)
    # U = m g l (1 - cos theta) up to the constant -m g l
    np.testing.assert_allclose(potential_energy(robot, th), m * 9.81 * l * (1 - np.cos(th[:, 0])) - m * 9.81 * l,
                               rtol=0, atol=1e-12)


def locked_rotor_robot(robot: Robot, spin: bool) -> Robot:
    """The same robot without rotors: the mass of rotor i (and, if ``spin``, its tensor
    I_m z_{i-1} z_{i-1}^T) folded into link i-1 with refmodel.inertia.combine; rotor 1 (on the
    fixed base) dropped."""
    links = list(robot.links)
    joints = list(robot.joints)
    for i, joint in enumerate(robot.joints):
        r = joint.rotor
        joints[i] = type(joint)(joint.name, joint.kind, joint.placement, joint.limits, joint.viscous_friction,
                                joint.coulomb_friction, None)
        if r is None or i == 0:
            continue
        # in the frame of joint i (origin p_{i-1}, z axis z_{i-1}), placed in body i-1 by joint.placement
        rotor = Inertial(r.mass, np.zeros(3), np.diag([0.0, 0.0, r.inertia if spin else 0.0]))
        lk = links[i - 1]
        F_inv = np.linalg.inv(lk.frame)
        merged = combine([(lk.inertial, np.eye(4)), (rotor, F_inv @ joint.placement)])  # in link frame i-1
        links[i - 1] = type(lk)(lk.name, lk.frame, merged)
    return Robot(robot.name, tuple(joints), tuple(links), robot.gravity, robot.ee, convention=robot.convention)


@pytest.mark.parametrize("robot", ROBOTS[:15], ids=IDS[:15])
def test_zero_gear_ratio_means_locked_rotor(robot):
    """What "zero gear ratio" means: with k_r = 0 the rotor does not spin relative to link i-1.
    The full model then treats it as a rigid body of link i-1 (its spin inertia I_m z z^T still
    turns with link i-1, so full - armature is NOT zero: I_m (z_{i-1}^T omega_{i-1})^2 remains);
    the armature model drops the inertia altogether (k_r^2 I_m = 0). Both equal B of a robot
    without rotors whose link i-1 carries the rotor's mass (and, for "full", its tensor)."""
    locked = Robot(robot.name, tuple(
        type(j)(j.name, j.kind, j.placement, j.limits, j.viscous_friction, j.coulomb_friction,
                Rotor(j.rotor.inertia, 0.0, j.rotor.mass) if j.rotor else None) for j in robot.joints),
        robot.links, robot.gravity, robot.ee, convention=robot.convention)
    rng = np.random.default_rng(13)
    q = sample_configurations(robot, 20, rng)
    B_full = inertia_matrix(locked, q, "full")
    B_arm = inertia_matrix(locked, q, "armature")
    np.testing.assert_allclose(B_full, inertia_matrix(locked_rotor_robot(robot, True), q), rtol=0,
                               atol=RTOL * scale_of(B_full))
    np.testing.assert_allclose(B_arm, inertia_matrix(locked_rotor_robot(robot, False), q), rtol=0,
                               atol=RTOL * scale_of(B_arm))
