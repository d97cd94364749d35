"""Moving-frames kinetic energy (De Luca, seed 000) against the seed's slides, the Lagrange
inertia matrix (Siciliano 7.1) and complex-step velocities.

Expected values: the seed's closed forms for the 2R arm in the vertical plane, the seed's
(003) pendulum-with-rotor energy, the rotor coupling of design.md typed out by hand, the
independent Jacobian formula of :mod:`refmodel.lagrange`, and complex-step derivatives of
the forward kinematics.
"""

from __future__ import annotations

import numpy as np
import pytest

from refmodel import lagrange
from refmodel import moving_frames as mf
from refmodel.errors import ShapeError
from refmodel.kinematics import chain_poses
from refmodel.robot import DHRow, Inertial, Joint, Link, LinkSpec, Robot, Rotor, robot_from_dh
from refmodel.rotations import unskew
from refmodel.transforms import xyz_rpy
from refmodel.urdf import example_robot_data_dir, load_urdf
from refmodel.validation import check_inertial

H = 1e-30


# ----------------------------------------------------------------------------- robots


def deluca_robot(l1=0.9, l2=0.6, d1=0.4, d2=0.35, m1=3.0, m2=2.0, Izz1=0.25, Izz2=0.1):
    """The seed's 2R arm: DH rows (l_i, 0, 0, 0), ^i r_ci = (-l_i + d_i, 0, 0), gravity -g0 y."""
    specs = []
    for i, (l, d, m, Izz) in enumerate([(l1, d1, m1, Izz1), (l2, d2, m2, Izz2)], start=1):
        # thin-rod-like tensor: xx = 0.1 zz, yy = zz satisfies the triangle inequality
        inertial = Inertial(m, np.array([-l + d, 0.0, 0.0]), np.diag([0.1 * Izz, Izz, Izz]))
        check_inertial("test", f"links[{i}]", inertial)
        specs.append(LinkSpec(f"link{i}", inertial))
    rows = [DHRow("revolute", l1, 0.0, 0.0, 0.0), DHRow("revolute", l2, 0.0, 0.0, 0.0)]
    return robot_from_dh("deluca_2r", rows, specs, gravity=(0.0, -9.81, 0.0))


def random_inertial(rng: np.random.Generator) -> Inertial:
    """Valid by construction: principal moments from point-mass-like second moments, rotated."""
    s = rng.uniform(0.01, 0.5, 3)  # second moments int x^2 dm etc. (all positive)
    moments = np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])  # triangle inequality holds
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return Inertial(float(rng.uniform(0.5, 3.0)), rng.uniform(-0.5, 0.5, 3), Q @ np.diag(moments) @ Q.T)


def random_rotor(rng: np.random.Generator) -> Rotor:
    return Rotor(inertia=float(rng.uniform(1e-3, 1e-2)), gear_ratio=float(rng.uniform(1.0, 20.0)),
                 mass=float(rng.uniform(0.0, 1.0)))


def random_dh_robot(rng: np.random.Generator, n: int, convention: str, rotors: bool) -> Robot:
    kinds = rng.choice(["revolute", "prismatic"], size=n)
    rows = [DHRow(str(k), *rng.uniform(-1, 1, 4)) for k in kinds]
    specs = [LinkSpec(f"l{i}", random_inertial(rng), rotor=random_rotor(rng) if rotors else None) for i in range(n)]
    base = (tuple(rng.uniform(-1, 1, 3)), tuple(rng.uniform(-3, 3, 3)))
    return robot_from_dh("rand", rows, specs, convention=convention, base=base,
                         gravity=tuple(rng.uniform(-10, 10, 3)))


def random_generic_robot(rng: np.random.Generator, n: int, rotors: bool) -> Robot:
    """A URDF-like chain: arbitrary joint placements and link frames (axes not DH-aligned)."""
    T = lambda: xyz_rpy(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3))  # noqa: E731
    joints = tuple(Joint(f"j{i}", str(rng.choice(["revolute", "prismatic"])), T(),
                         rotor=random_rotor(rng) if rotors else None) for i in range(n))
    links = tuple(Link(f"l{i}", T(), random_inertial(rng)) for i in range(n))
    return Robot("generic", joints, links, gravity=np.array([0.0, 0.0, -9.81]), ee=T(), convention="urdf")


def robots(rng: np.random.Generator):
    for n in (1, 2, 4, 6):
        for convention in ("dh", "mdh"):
            for rotors in (False, True):
                yield random_dh_robot(rng, n, convention, rotors)
        yield random_generic_robot(rng, n, rotors=True)


# ----------------------------------------------------------------------------- seed 000: 2R arm


def test_deluca_2r_velocities_and_energies_match_the_slides():
    l1, l2, d1, d2, m1, m2, I1, I2 = 0.9, 0.6, 0.4, 0.35, 3.0, 2.0, 0.25, 0.1
    robot = deluca_robot(l1, l2, d1, d2, m1, m2, I1, I2)
    rng = np.random.default_rng(10)
    q, qd = rng.uniform(-np.pi, np.pi, (100, 2)), rng.uniform(-3, 3, (100, 2))
    lv = mf.link_velocities(robot, q, qd)
    qd1, qd2 = qd[:, 0], qd[:, 1]
    c2, s2, z = np.cos(q[:, 1]), np.sin(q[:, 1]), np.zeros(100)
    atol = 1e-13
    np.testing.assert_allclose(lv.w[:, 0], np.stack([z, z, qd1], -1), rtol=0, atol=atol)
    np.testing.assert_allclose(lv.w[:, 1], np.stack([z, z, qd1 + qd2], -1), rtol=0, atol=atol)
    np.testing.assert_allclose(lv.v[:, 0], np.stack([z, l1 * qd1, z], -1), rtol=0, atol=atol)
    np.testing.assert_allclose(lv.v_c[:, 0], np.stack([z, d1 * qd1, z], -1), rtol=0, atol=atol)
    v2 = np.stack([l1 * s2 * qd1, l1 * c2 * qd1 + l2 * (qd1 + qd2), z], -1)
    vc2 = np.stack([l1 * s2 * qd1, l1 * c2 * qd1 + d2 * (qd1 + qd2), z], -1)
    np.testing.assert_allclose(lv.v[:, 1], v2, rtol=0, atol=atol)
    np.testing.assert_allclose(lv.v_c[:, 1], vc2, rtol=0, atol=atol)

    T = mf.kinetic_energies(robot, q, qd)
    T1 = 0.5 * (I1 + m1 * d1**2) * qd1**2
    T2 = (0.5 * m2 * (l1**2 * qd1**2 + d2**2 * (qd1 + qd2) ** 2 + 2 * l1 * d2 * c2 * qd1 * (qd1 + qd2))
          + 0.5 * I2 * (qd1 + qd2) ** 2)
    np.testing.assert_allclose(T.links[:, 0], T1, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(T.links[:, 1], T2, rtol=1e-13, atol=1e-13)
    np.testing.assert_array_equal(T.rotors, 0.0)
    np.testing.assert_allclose(mf.kinetic_energy(robot, q, qd), T1 + T2, rtol=1e-13, atol=1e-13)

    # m_11 = a1 + 2 a2 c2, m_12 = a3 + a2 c2, m_22 = a3 (seed, "Robot inertia matrix")
    a1 = I1 + m1 * d1**2 + I2 + m2 * d2**2 + m2 * l1**2
    a2, a3 = m2 * l1 * d2, I2 + m2 * d2**2
    B = mf.inertia_matrix_mf(robot, q)
    want = np.stack([np.stack([a1 + 2 * a2 * c2, a3 + a2 * c2], -1), np.stack([a3 + a2 * c2, a3 + 0 * c2], -1)], -2)
    np.testing.assert_allclose(B, want, rtol=0, atol=1e-13)


def test_dh_joint_frames_are_identity():
    """For standard DH the joint axis is z_{i-1} = (0, 0, 1) through O_{i-1}: the seed's recursion."""
    robot = random_dh_robot(np.random.default_rng(11), 5, "dh", rotors=False)
    for P in mf.joint_frames_local(robot):
        np.testing.assert_allclose(P, np.eye(4), rtol=0, atol=1e-15)


# ----------------------------------------------------------------------------- rotors (closed forms)


def test_pendulum_with_rotor_energy_seed_003():
    """T = 1/2 I th'^2 + 1/2 I_m k_r^2 th'^2 (Siciliano's pendulum; I about the joint axis)."""
    m, l, Izz, I_m, k_r = 1.5, 0.7, 0.02, 3e-4, 50.0
    spec = LinkSpec("bob", Inertial(m, np.zeros(3), np.diag([0.005, Izz, Izz])),  # COM at the distal end
                    rotor=Rotor(I_m, k_r, mass=0.3))
    robot = robot_from_dh("pendulum", [DHRow("revolute", l, 0.0, 0.0, 0.0)], [spec])
    rng = np.random.default_rng(12)
    q, qd = rng.uniform(-3, 3, (20, 1)), rng.uniform(-3, 3, (20, 1))
    I = Izz + m * l**2
    for model in ("full", "armature"):  # the base rotor does not move: both models agree
        T = mf.kinetic_energies(robot, q, qd, model)
        np.testing.assert_allclose(T.links[:, 0], 0.5 * I * qd[:, 0] ** 2, rtol=1e-13)
        np.testing.assert_allclose(T.rotors[:, 0], 0.5 * I_m * k_r**2 * qd[:, 0] ** 2, rtol=1e-13)


def test_planar_2r_rotor_coupling_design_md():
    """Rotor 2 on link 1 at distance l1 spins at qd1 + k_r2 qd2: b_11 += I_m2 + m_m2 l1^2,
    b_12 += k_r2 I_m2, b_22 += k_r2^2 I_m2 ("full"); "armature" keeps only k_r2^2 I_m2 and the mass."""
    l1, I_m, k_r, m_m = 0.9, 2e-3, 30.0, 0.8
    bare = deluca_robot(l1=l1)
    rows = list(bare.dh)
    specs = [LinkSpec("link1", bare.links[0].inertial), LinkSpec("link2", bare.links[1].inertial,
                                                                 rotor=Rotor(I_m, k_r, m_m))]
    robot = robot_from_dh("2r_rotor", rows, specs, gravity=(0.0, -9.81, 0.0))
    q = np.random.default_rng(13).uniform(-3, 3, (30, 2))
    dB_full = np.array([[I_m + m_m * l1**2, k_r * I_m], [k_r * I_m, k_r**2 * I_m]])
    dB_arm = np.array([[m_m * l1**2, 0.0], [0.0, k_r**2 * I_m]])
    for model, dB in (("full", dB_full), ("armature", dB_arm)):
        got = mf.inertia_matrix_mf(robot, q, model) - mf.inertia_matrix_mf(bare, q, model)
        np.testing.assert_allclose(got, np.broadcast_to(dB, got.shape), rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------- against Lagrange


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
def test_inertia_matrix_equals_lagrange(rotor_model):
    rng = np.random.default_rng(20)
    for robot in robots(rng):
        q = rng.uniform(-np.pi, np.pi, (25, robot.n))
        B_mf = mf.inertia_matrix_mf(robot, q, rotor_model)
        B_l = lagrange.inertia_matrix(robot, q, rotor_model)
        scale = max(1.0, float(np.abs(B_l).max()))
        np.testing.assert_allclose(B_mf, B_l, rtol=0, atol=1e-12 * scale, err_msg=f"{robot.name} n={robot.n}")


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
def test_kinetic_energy_is_the_quadratic_form(rotor_model):
    rng = np.random.default_rng(21)
    for robot in robots(rng):
        q, qd = rng.uniform(-np.pi, np.pi, (2, 25, robot.n))
        T_mf = mf.kinetic_energy(robot, q, qd, rotor_model)
        T_l = lagrange.kinetic_energy(robot, q, qd, rotor_model)
        scale = max(1.0, float(np.abs(T_l).max()))
        np.testing.assert_allclose(T_mf, T_l, rtol=0, atol=1e-12 * scale)
        T = mf.kinetic_energies(robot, q, qd, rotor_model)
        assert np.all(T.links >= -1e-14) and np.all(T.rotors >= -1e-14)


def test_velocities_equal_complex_step_of_forward_kinematics():
    """^i w_i = R_i^T unskew(R_i-dot R_i^T), ^i v_ci = R_i^T p_ci-dot with d/dt by complex step."""
    rng = np.random.default_rng(22)
    for robot in robots(rng):
        q, qd = rng.uniform(-np.pi, np.pi, (2, 10, robot.n))
        L = chain_poses(robot, q).link
        Ld = chain_poses(robot, q + 1j * H * qd).link.imag / H
        R, Rd = L[..., :3, :3], Ld[..., :3, :3]
        com = np.stack([lk.inertial.com for lk in robot.links])
        pc_dot = np.einsum("...ij,...j->...i", Rd, com) + Ld[..., :3, 3]
        w = np.einsum("...ji,...j->...i", R, unskew(Rd @ np.swapaxes(R, -1, -2)))
        v = np.einsum("...ji,...j->...i", R, Ld[..., :3, 3])
        v_c = np.einsum("...ji,...j->...i", R, pc_dot)
        lv = mf.link_velocities(robot, q, qd)
        np.testing.assert_allclose(lv.w, w, rtol=0, atol=1e-12)
        np.testing.assert_allclose(lv.v, v, rtol=0, atol=1e-12)
        np.testing.assert_allclose(lv.v_c, v_c, rtol=0, atol=1e-12)


ERD = example_robot_data_dir()


@pytest.mark.skipif(ERD is None, reason="example-robot-data is not installed")
@pytest.mark.parametrize("rel", ["panda_description/urdf/panda.urdf", "ur_description/urdf/ur5_robot.urdf"])
def test_urdf_robots_equal_lagrange(rel):
    robot = load_urdf(ERD / rel)
    rng = np.random.default_rng(23)
    q, qd = rng.uniform(-np.pi, np.pi, (2, 20, robot.n))
    B_l = lagrange.inertia_matrix(robot, q)
    np.testing.assert_allclose(mf.inertia_matrix_mf(robot, q), B_l, rtol=0, atol=1e-12 * max(1.0, np.abs(B_l).max()))
    np.testing.assert_allclose(mf.kinetic_energy(robot, q, qd), lagrange.kinetic_energy(robot, q, qd),
                               rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------------------- batching and errors


def test_batching_and_broadcasting():
    rng = np.random.default_rng(30)
    robot = random_dh_robot(rng, 3, "dh", rotors=True)
    q = rng.uniform(-3, 3, (4, 5, 3))
    qd = rng.uniform(-3, 3, 3)
    T = mf.kinetic_energy(robot, q, qd)
    assert T.shape == (4, 5)
    assert mf.link_velocities(robot, q, qd).v_c.shape == (4, 5, 3, 3)
    assert mf.inertia_matrix_mf(robot, q).shape == (4, 5, 3, 3)
    np.testing.assert_allclose(T[2, 3], mf.kinetic_energy(robot, q[2, 3], qd), rtol=1e-15)
    assert mf.inertia_matrix_mf(robot, q[0, 0]).shape == (3, 3)


def test_complex_step_of_kinetic_energy_gives_momentum():
    """dT/dqd = B qd (complex step through the recursion: no conjugation inside)."""
    rng = np.random.default_rng(31)
    robot = random_generic_robot(rng, 4, rotors=True)
    q, qd = rng.uniform(-3, 3, (2, 4))
    p = np.array([mf.kinetic_energy(robot, q, qd + 1j * H * e).imag / H for e in np.eye(4)])
    np.testing.assert_allclose(p, lagrange.inertia_matrix(robot, q) @ qd, rtol=1e-12, atol=1e-12)


def test_bad_arguments():
    robot = deluca_robot()
    with pytest.raises(ShapeError, match="qd"):
        mf.kinetic_energy(robot, np.zeros(2), np.zeros(3))
    with pytest.raises(ShapeError, match="q"):
        mf.inertia_matrix_mf(robot, np.zeros((4, 3)))
    with pytest.raises(ValueError, match="rotor_model"):
        mf.kinetic_energies(robot, np.zeros(2), np.zeros(2), "diagonal")
