"""Direct kinematics and Jacobian determinants of the bundled textbook robots against closed forms.

Expected values are typed from the seed (Siciliano, Robot Modelling, 003_79ebb9d5da87926f.txt:
DH matrix, three-link planar arm, anthropomorphic arm, spherical wrist, anthropomorphic arm
with spherical wrist, det J of the two-link arm and det J_P of the anthropomorphic arm) or
derived by hand from the book (Stanford manipulator, Siciliano 2.9.6: T_3^0 times the seed's
T_6^3, multiplied out; SCARA, Spong, Hutchinson, Vidyasagar 2006, Sec. 3.3: T_4^0), never from
refmodel's output. The robots come from the files in ``cases/robots`` (so the tests check the
files' DH tables as well as the code); lengths are read from each file's DH table. 100 random
configurations per test, fixed seeds, tolerance 1e-12 (lengths are below 3 m).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy import cos, sin

from cases.catalog import ROBOTS_DIR, case_names
from refmodel.jacobians import jacobian
from refmodel.kinematics import fk, link_frames
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, robot_from_dh
from refmodel.robot_toml import load_robot_toml
from refmodel.transforms import dh_transform, xyz_rpy

TOL = 1e-12
N = 100
BUNDLED = sorted(ROBOTS_DIR.glob("*.toml"))


def load(name: str) -> Robot:
    return load_robot_toml(ROBOTS_DIR / f"{name}.toml")


def random_q(robot: Robot, seed: int) -> np.ndarray:
    """N configurations: revolute joints uniform in [-pi, pi], prismatic ones within their limits."""
    rng = np.random.default_rng(seed)
    lo = np.where(robot.is_revolute, -np.pi, np.where(np.isfinite(robot.lower), robot.lower, 0.0))
    hi = np.where(robot.is_revolute, np.pi, np.where(np.isfinite(robot.upper), robot.upper, 1.0))
    return rng.uniform(lo, hi, size=(N, robot.n))


def close(actual: np.ndarray, expected: np.ndarray) -> None:
    np.testing.assert_allclose(actual, expected, rtol=0.0, atol=TOL)


def mat(rows: list[list[object]], like: np.ndarray) -> np.ndarray:
    """Stack a 3x4 (or 4x4) nested list of scalars/arrays into shape like.shape + (r, c)."""
    return np.stack([np.stack([np.broadcast_to(x, like.shape) for x in r], axis=-1) for r in rows], axis=-2)


def hom(rows3: list[list[object]], like: np.ndarray) -> np.ndarray:
    return mat(rows3 + [[0.0, 0.0, 0.0, 1.0]], like)


# --------------------------------------------------------------------------- DH matrix


def test_dh_matrix_elementwise_seed() -> None:
    """Seed (Siciliano 2.8.2): A_i^{i-1} = [[c_t, -s_t c_a, s_t s_a, a c_t], [s_t, c_t c_a, -c_t s_a, a s_t],
    [0, s_a, c_a, d], [0, 0, 0, 1]]."""
    rng = np.random.default_rng(1)
    a, d = rng.uniform(-2, 2, (2, N))
    al, th = rng.uniform(-np.pi, np.pi, (2, N))
    ct, st, ca, sa = cos(th), sin(th), cos(al), sin(al)
    A = hom([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0.0, sa, ca, d]], a)
    close(dh_transform(a, al, d, th), A)


# --------------------------------------------------------------------------- three-link planar arm


def test_three_link_planar_T30() -> None:
    """Seed (Siciliano 2.9.1): T_3^0 = [[c123, -s123, 0, a1 c1 + a2 c12 + a3 c123], [s123, c123, 0, ...]]."""
    robot = load("planar_3r")
    a1, a2, a3 = (row.a for row in robot.dh)
    q = random_q(robot, 2)
    t1, t12, t123 = q[:, 0], q[:, 0] + q[:, 1], q.sum(axis=1)
    T = hom([[cos(t123), -sin(t123), 0.0, a1 * cos(t1) + a2 * cos(t12) + a3 * cos(t123)],
             [sin(t123), cos(t123), 0.0, a1 * sin(t1) + a2 * sin(t12) + a3 * sin(t123)],
             [0.0, 0.0, 1.0, 0.0]], t1)
    close(fk(robot, q), T)


# --------------------------------------------------------------------------- two-link planar arm


def test_two_link_jacobian_and_det() -> None:
    """Seed (Siciliano 3.3): J = [[-a1 s1 - a2 s12, -a2 s12], [a1 c1 + a2 c12, a2 c12]], det J = a1 a2 s2."""
    robot = load("planar_2r")
    a1, a2 = (row.a for row in robot.dh)
    q = random_q(robot, 3)
    s1, c1, s12, c12 = sin(q[:, 0]), cos(q[:, 0]), sin(q.sum(1)), cos(q.sum(1))
    J = jacobian(robot, q)[:, :2, :]  # planar block of J_P: rows x, y
    close(J, mat([[-a1 * s1 - a2 * s12, -a2 * s12], [a1 * c1 + a2 * c12, a2 * c12]], s1))
    close(np.linalg.det(J), a1 * a2 * sin(q[:, 1]))


def test_two_link_seed_end_effector_frame() -> None:
    """Seed (Siciliano 2.8): T_e^b = [[0, s12, c12, a1 c1 + a2 c12], [0, -c12, s12, a1 s1 + a2 s12],
    [1, 0, 0, 0], [0, 0, 0, 1]].

    The end-effector frame has n_e = z_2, s_e = -y_2, a_e = x_2: T_e^2 = Rz(pi) Ry(-pi/2), i.e. a tool
    with rpy = (0, -pi/2, pi) (URDF order R = Rz(yaw) Ry(pitch) Rx(roll)).
    """
    a1, a2 = 0.9, 0.6
    spec = LinkSpec("l", Inertial(1.0, np.zeros(3), np.eye(3)))
    robot = robot_from_dh("2r", [DHRow("revolute", a1, 0.0, 0.0, 0.0), DHRow("revolute", a2, 0.0, 0.0, 0.0)],
                          [spec, spec], tool=((0.0, 0.0, 0.0), (0.0, -np.pi / 2, np.pi)))
    q = np.random.default_rng(4).uniform(-np.pi, np.pi, (N, 2))
    c1, s1, c12, s12 = cos(q[:, 0]), sin(q[:, 0]), cos(q.sum(1)), sin(q.sum(1))
    T = hom([[0.0, s12, c12, a1 * c1 + a2 * c12],
             [0.0, -c12, s12, a1 * s1 + a2 * s12],
             [1.0, 0.0, 0.0, 0.0]], c1)
    close(fk(robot, q), T)


# --------------------------------------------------------------------------- anthropomorphic arm


def test_anthropomorphic_arm_T30() -> None:
    """Seed (Siciliano 2.9.4): T_3^0 = [[c1 c23, -c1 s23, s1, c1 (a2 c2 + a3 c23)], ...]."""
    robot = load("anthropomorphic_arm")
    a2, a3 = robot.dh[1].a, robot.dh[2].a
    q = random_q(robot, 5)
    c1, s1, c2, s2 = cos(q[:, 0]), sin(q[:, 0]), cos(q[:, 1]), sin(q[:, 1])
    c23, s23 = cos(q[:, 1] + q[:, 2]), sin(q[:, 1] + q[:, 2])
    r = a2 * c2 + a3 * c23
    T = hom([[c1 * c23, -c1 * s23, s1, c1 * r],
             [s1 * c23, -s1 * s23, -c1, s1 * r],
             [s23, c23, 0.0, a2 * s2 + a3 * s23]], c1)
    close(fk(robot, q), T)


def test_anthropomorphic_arm_det_JP() -> None:
    """Seed (Siciliano 3.3): det J_P = -a2 a3 s3 (a2 c2 + a3 c23)."""
    robot = load("anthropomorphic_arm")
    a2, a3 = robot.dh[1].a, robot.dh[2].a
    q = random_q(robot, 6)
    c2, s3, c23 = cos(q[:, 1]), sin(q[:, 2]), cos(q[:, 1] + q[:, 2])
    close(np.linalg.det(jacobian(robot, q)[:, :3, :]), -a2 * a3 * s3 * (a2 * c2 + a3 * c23))


# --------------------------------------------------------------------------- spherical wrist


def wrist_T63(q4: np.ndarray, q5: np.ndarray, q6: np.ndarray, d6: float) -> np.ndarray:
    """Seed (Siciliano 2.9.5): T_6^3 of the spherical wrist."""
    c4, s4, c5, s5, c6, s6 = cos(q4), sin(q4), cos(q5), sin(q5), cos(q6), sin(q6)
    return hom([[c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5, c4 * s5 * d6],
                [s4 * c5 * c6 + c4 * s6, -s4 * c5 * s6 + c4 * c6, s4 * s5, s4 * s5 * d6],
                [-s5 * c6, s5 * s6, c5, c5 * d6]], c4)


def test_spherical_wrist_T63() -> None:
    robot = load("spherical_wrist")
    d6 = robot.dh[2].d
    q = random_q(robot, 7)
    close(fk(robot, q), wrist_T63(q[:, 0], q[:, 1], q[:, 2], d6))


# --------------------------------------------------------------------------- arm with spherical wrist


def test_anthropomorphic_arm_with_wrist_p_n_s_a() -> None:
    """Seed (Siciliano 2.9.7): p_6^0, n_6^0, s_6^0, a_6^0 of the anthropomorphic arm with spherical wrist."""
    robot = load("anthropomorphic_arm_wrist")
    a2, d4, d6 = robot.dh[1].a, robot.dh[3].d, robot.dh[5].d
    q = random_q(robot, 8)
    c1, c2, c4, c5, c6 = (cos(q[:, i]) for i in (0, 1, 3, 4, 5))
    s1, s2, s4, s5, s6 = (sin(q[:, i]) for i in (0, 1, 3, 4, 5))
    c23, s23 = cos(q[:, 1] + q[:, 2]), sin(q[:, 1] + q[:, 2])
    p = np.stack([a2 * c1 * c2 + d4 * c1 * s23 + d6 * (c1 * (c23 * c4 * s5 + s23 * c5) + s1 * s4 * s5),
                  a2 * s1 * c2 + d4 * s1 * s23 + d6 * (s1 * (c23 * c4 * s5 + s23 * c5) - c1 * s4 * s5),
                  a2 * s2 - d4 * c23 + d6 * (s23 * c4 * s5 - c23 * c5)], axis=-1)
    n = np.stack([c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) + s1 * (s4 * c5 * c6 + c4 * s6),
                  s1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - c1 * (s4 * c5 * c6 + c4 * s6),
                  s23 * (c4 * c5 * c6 - s4 * s6) + c23 * s5 * c6], axis=-1)
    s = np.stack([c1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) + s1 * (-s4 * c5 * s6 + c4 * c6),
                  s1 * (-c23 * (c4 * c5 * s6 + s4 * c6) + s23 * s5 * s6) - c1 * (-s4 * c5 * s6 + c4 * c6),
                  -s23 * (c4 * c5 * s6 + s4 * c6) - c23 * s5 * s6], axis=-1)
    a = np.stack([c1 * (c23 * c4 * s5 + s23 * c5) + s1 * s4 * s5,
                  s1 * (c23 * c4 * s5 + s23 * c5) - c1 * s4 * s5,
                  s23 * c4 * s5 - c23 * c5], axis=-1)
    T = fk(robot, q)
    close(T[:, :3, 3], p)
    close(T[:, :3, 0], n)
    close(T[:, :3, 1], s)
    close(T[:, :3, 2], a)
    close(T[:, 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (N, 4)))


# --------------------------------------------------------------------------- Stanford manipulator


def test_stanford_arm_fk() -> None:
    """Stanford manipulator (Siciliano 2.9.6), derived by hand.

    T_3^0 = A_1^0 A_2^1 A_3^2 = [[c1 c2, -s1, c1 s2, c1 s2 d3 - s1 d2], [s1 c2, c1, s1 s2, s1 s2 d3 + c1 d2],
    [-s2, 0, c2, c2 d3]]; T_6^0 = T_3^0 T_6^3 with the seed's T_6^3, multiplied out (book eq. for the
    Stanford manipulator): the expressions below.
    """
    robot = load("stanford_arm")
    d2, d6 = robot.dh[1].d, robot.dh[5].d
    q = random_q(robot, 9)
    d3 = q[:, 2]
    c1, c2, c4, c5, c6 = (cos(q[:, i]) for i in (0, 1, 3, 4, 5))
    s1, s2, s4, s5, s6 = (sin(q[:, i]) for i in (0, 1, 3, 4, 5))
    p = np.stack([c1 * s2 * d3 - s1 * d2 + (c1 * (c2 * c4 * s5 + s2 * c5) - s1 * s4 * s5) * d6,
                  s1 * s2 * d3 + c1 * d2 + (s1 * (c2 * c4 * s5 + s2 * c5) + c1 * s4 * s5) * d6,
                  c2 * d3 + (-s2 * c4 * s5 + c2 * c5) * d6], axis=-1)
    n = np.stack([c1 * (c2 * (c4 * c5 * c6 - s4 * s6) - s2 * s5 * c6) - s1 * (s4 * c5 * c6 + c4 * s6),
                  s1 * (c2 * (c4 * c5 * c6 - s4 * s6) - s2 * s5 * c6) + c1 * (s4 * c5 * c6 + c4 * s6),
                  -s2 * (c4 * c5 * c6 - s4 * s6) - c2 * s5 * c6], axis=-1)
    s = np.stack([c1 * (-c2 * (c4 * c5 * s6 + s4 * c6) + s2 * s5 * s6) - s1 * (-s4 * c5 * s6 + c4 * c6),
                  s1 * (-c2 * (c4 * c5 * s6 + s4 * c6) + s2 * s5 * s6) + c1 * (-s4 * c5 * s6 + c4 * c6),
                  s2 * (c4 * c5 * s6 + s4 * c6) + c2 * s5 * s6], axis=-1)
    a = np.stack([c1 * (c2 * c4 * s5 + s2 * c5) - s1 * s4 * s5,
                  s1 * (c2 * c4 * s5 + s2 * c5) + c1 * s4 * s5,
                  -s2 * c4 * s5 + c2 * c5], axis=-1)
    T = fk(robot, q)
    close(T[:, :3, 3], p)
    close(T[:, :3, 0], n)
    close(T[:, :3, 1], s)
    close(T[:, :3, 2], a)
    # wrist decoupling: the wrist centre p_W = p_e - d6 a_e is the origin of T_3^0
    pW = np.stack([c1 * s2 * d3 - s1 * d2, s1 * s2 * d3 + c1 * d2, c2 * d3], -1)
    close(link_frames(robot, q)[:, 3, :3, 3], pW)
    close(T[:, :3, 3] - d6 * T[:, :3, 2], pW)


def test_stanford_arm_prismatic_column_is_z2() -> None:
    """Prismatic joint 3 (Siciliano 3.1.1): J_P3 = z_2 = [c1 s2, s1 s2, c2], J_O3 = 0."""
    robot = load("stanford_arm")
    q = random_q(robot, 10)
    c1, s1, c2, s2 = cos(q[:, 0]), sin(q[:, 0]), cos(q[:, 1]), sin(q[:, 1])
    J = jacobian(robot, q)
    close(J[:, :3, 2], np.stack([c1 * s2, s1 * s2, c2], -1))
    close(J[:, 3:, 2], np.zeros((N, 3)))


# --------------------------------------------------------------------------- SCARA


def test_scara_fk() -> None:
    """SCARA (Spong et al. 2006, Sec. 3.3), by hand from rows (a1, 0, 0), (a2, pi, 0), (0, 0, d3), (0, 0, d4).

    T_4^0 = [[c12 c4 + s12 s4, -c12 s4 + s12 c4, 0, a1 c1 + a2 c12], [s12 c4 - c12 s4, -s12 s4 - c12 c4, 0,
    a1 s1 + a2 s12], [0, 0, -1, -d3 - d4]]: the tool z axis points down, along gravity.
    """
    robot = load("scara")
    a1, a2, d4 = robot.dh[0].a, robot.dh[1].a, robot.dh[3].d
    q = random_q(robot, 11)
    c1, s1, c4, s4 = cos(q[:, 0]), sin(q[:, 0]), cos(q[:, 3]), sin(q[:, 3])
    c12, s12, d3 = cos(q[:, 0] + q[:, 1]), sin(q[:, 0] + q[:, 1]), q[:, 2]
    T = hom([[c12 * c4 + s12 * s4, -c12 * s4 + s12 * c4, 0.0, a1 * c1 + a2 * c12],
             [s12 * c4 - c12 * s4, -s12 * s4 - c12 * c4, 0.0, a1 * s1 + a2 * s12],
             [0.0, 0.0, -1.0, -d3 - d4]], c1)
    close(fk(robot, q), T)
    g = robot.gravity / np.linalg.norm(robot.gravity)
    close(fk(robot, q)[:, :3, 2], np.broadcast_to(g, (N, 3)))


# --------------------------------------------------------------------------- every bundled robot


def test_bundled_robots_present() -> None:
    names = {p.stem for p in BUNDLED}
    assert {"planar_2r", "planar_3r", "anthropomorphic_arm", "spherical_wrist", "anthropomorphic_arm_wrist",
            "stanford_arm", "scara", "puma560"} <= names
    assert names <= set(case_names())


H = np.pi / 2
R, P = "revolute", "prismatic"
#: DH tables (joint, a, alpha, d, theta) as documented in each file's header and source: the book's
#: structure (seed / Siciliano 2.9, Spong 3.3) with the stated dimensions; Puma 560 as in Corke and
#: Armstrong-Helouvry 1994 (Robotics Toolbox mdl_puma560); Stanford d2, d6 from Stanford AIM-177.
DH_TABLES = {
    "planar_2r": [(R, 1.0, 0.0, 0.0, 0.0), (R, 1.0, 0.0, 0.0, 0.0)],
    "planar_3r": [(R, 1.0, 0.0, 0.0, 0.0), (R, 0.8, 0.0, 0.0, 0.0), (R, 0.6, 0.0, 0.0, 0.0)],
    "anthropomorphic_arm": [(R, 0.0, H, 0.0, 0.0), (R, 0.5, 0.0, 0.0, 0.0), (R, 0.4, 0.0, 0.0, 0.0)],
    "spherical_wrist": [(R, 0.0, -H, 0.0, 0.0), (R, 0.0, H, 0.0, 0.0), (R, 0.0, 0.0, 0.1, 0.0)],
    "anthropomorphic_arm_wrist": [(R, 0.0, H, 0.0, 0.0), (R, 0.5, 0.0, 0.0, 0.0), (R, 0.0, H, 0.0, 0.0),
                                  (R, 0.0, -H, 0.4, 0.0), (R, 0.0, H, 0.0, 0.0), (R, 0.0, 0.0, 0.1, 0.0)],
    "stanford_arm": [(R, 0.0, -H, 0.0, 0.0), (R, 0.0, H, 0.154, 0.0), (P, 0.0, 0.0, 0.0, 0.0),
                     (R, 0.0, -H, 0.0, 0.0), (R, 0.0, H, 0.0, 0.0), (R, 0.0, 0.0, 0.263, 0.0)],
    "scara": [(R, 0.4, 0.0, 0.0, 0.0), (R, 0.3, np.pi, 0.0, 0.0), (P, 0.0, 0.0, 0.0, 0.0),
              (R, 0.0, 0.0, 0.1, 0.0)],
    "puma560": [(R, 0.0, H, 0.0, 0.0), (R, 0.4318, 0.0, 0.0, 0.0), (R, 0.0203, -H, 0.15005, 0.0),
                (R, 0.0, H, 0.4318, 0.0), (R, 0.0, -H, 0.0, 0.0), (R, 0.0, 0.0, 0.0, 0.0)],
}


@pytest.mark.parametrize("name", sorted(DH_TABLES))
def test_dh_table_as_documented(name: str) -> None:
    robot = load(name)
    assert [(r.joint, r.a, r.alpha, r.d, r.theta) for r in robot.dh] == DH_TABLES[name]


def test_puma560_published_parameters() -> None:
    """Corke and Armstrong-Helouvry 1994 (Robotics Toolbox mdl_puma560), except the two documented changes."""
    robot = load("puma560")
    assert [lk.inertial.mass for lk in robot.links] == [0.001, 17.4, 4.8, 0.82, 0.34, 0.09]
    G = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686]
    assert [j.rotor.gear_ratio for j in robot.joints if j.rotor] == G
    assert [j.rotor.inertia for j in robot.joints if j.rotor] == [200e-6] * 3 + [33e-6] * 3
    np.testing.assert_array_equal(robot.links[1].inertial.com, [-0.3638, 0.006, 0.2275])
    np.testing.assert_array_equal(robot.links[2].inertial.com, [-0.0203, -0.0141, 0.070])
    np.testing.assert_array_equal(np.diag(robot.links[1].inertial.inertia), [0.13, 0.524, 0.539])
    np.testing.assert_array_equal(np.diag(robot.links[2].inertial.inertia), [0.066, 0.086, 0.021])
    assert robot.links[0].inertial.inertia[1, 1] == 0.35
    deg = np.pi / 180
    lims = [(-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266)]
    assert [j.limits for j in robot.joints] == [(lo * deg, hi * deg) for lo, hi in lims]


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_bundled_robot_loads(path: Path) -> None:
    """Every bundled file loads, is named after its file, cites a source, and has inertial data."""
    robot = load_robot_toml(path)
    assert robot.name == path.stem
    assert robot.source
    assert robot.kinematics_only or all(link.inertial.mass > 0 for link in robot.links)


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_last_link_frame_is_fk_without_tool(path: Path) -> None:
    """T_e^b = T_0^b T_n^0 T_e^n (seed): the last link frame times the tool is the end-effector frame,
    and with T_e^n = I (every textbook file of this set) the last link frame is T_e^b itself."""
    robot = load_robot_toml(path)
    q = random_q(robot, 12)
    F = link_frames(robot, q)
    assert F.shape == (N, robot.n + 1, 4, 4)
    close(F[:, -1] @ robot.tool, fk(robot, q))
    close(F[:, 0], np.broadcast_to(robot.base, (N, 4, 4)))
    if robot.tool_xyz_rpy is None:
        np.testing.assert_array_equal(robot.tool, np.eye(4))
        close(F[:, -1], fk(robot, q))
    if path.stem in DH_TABLES:
        assert robot.tool_xyz_rpy is None and robot.base_xyz_rpy is None


def test_link_frames_with_base_and_tool() -> None:
    """link_frames[0] = T_0^b, link_frames[-1] T_e^n = T_e^b for a non-trivial base and tool."""
    base = ((0.1, -0.2, 0.3), (0.2, -0.4, 0.6))
    tool = ((0.0, 0.05, 0.12), (-0.3, 0.1, 0.5))
    plain = load("puma560")
    robot = robot_from_dh("puma_bt", plain.dh, [LinkSpec(lk.name, lk.inertial) for lk in plain.links],
                          base=base, tool=tool)
    q = random_q(robot, 13)
    F = link_frames(robot, q)
    Tb, Tt = xyz_rpy(*base), xyz_rpy(*tool)
    close(F[:, 0], np.broadcast_to(Tb, (N, 4, 4)))
    close(F[:, -1] @ Tt, fk(robot, q))
    close(fk(robot, q), Tb @ fk(plain, q) @ Tt)
