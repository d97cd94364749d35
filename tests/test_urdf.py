"""refmodel.urdf and refmodel.inertia: the from-scratch URDF parser.

Expected values come from closed forms written out here (synthetic robot), from an
independent parser and kinematics (Pinocchio, test-only) on example-robot-data's robots,
and from point-mass clouds for the merged inertias (second moments summed directly, no
Steiner formula).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from refmodel.errors import PhysicallyInvalidRobot, RobotFileError
from refmodel.inertia import combine, steiner, transform
from refmodel.kinematics import chain_poses, fk
from refmodel.robot import Inertial
from refmodel.urdf import axis_rotation, example_robot_data_dir, load_urdf

ERD = example_robot_data_dir()
needs_erd = pytest.mark.skipif(ERD is None, reason="example-robot-data is not installed")

# (path under robots/, ee_link or None, expected n, expected end-effector link)
REAL = [
    ("panda_description/urdf/panda.urdf", None, 7, "panda_hand"),
    ("panda_description/urdf/panda.urdf", "panda_hand_tcp", 7, "panda_hand_tcp"),
    ("panda_description/urdf/panda.urdf", "panda_leftfinger", 8, "panda_leftfinger"),
    ("ur_description/urdf/ur5_robot.urdf", None, 6, "wrist_3_link"),
    ("ur_description/urdf/ur5_robot.urdf", "tool0", 6, "tool0"),
    ("kinova_description/robots/kinova.urdf", None, 6, "j2s6s200_link_6"),
    ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector", 6, "j2s6s200_end_effector"),
    ("z1_description/urdf/z1.urdf", None, 7, "gripperMover"),
    ("so_arm_description/urdf/so100.urdf", None, 6, "jaw"),
    ("xarm_description/urdf/xarm7.urdf", None, 7, "link_eef"),
    ("talos_data/robots/talos_left_arm.urdf", None, 7, "gripper_left_motor_double_link"),
]


# ----------------------------------------------------------------------- helpers


def _R(axis: int, t: float) -> np.ndarray:
    """Elementary rotation written out (Siciliano 2.2.1), independent of refmodel."""
    c, s = np.cos(t), np.sin(t)
    if axis == 0:
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == 1:
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _T(R: np.ndarray | None = None, p: tuple[float, float, float] = (0, 0, 0)) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def _cloud(m: float, com: np.ndarray, I: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Six point masses m/6 with mass m, centre of mass com and tensor I about com.

    Covariance Sigma = tr(I)/(2m) 1 - I/m; points at com +- sqrt(3 lambda_k) u_k.
    """
    Sigma = np.trace(I) / (2 * m) * np.eye(3) - I / m
    lam, U = np.linalg.eigh(Sigma)
    offs = [s * np.sqrt(3 * max(lk, 0.0)) * U[:, k] for k, lk in enumerate(lam) for s in (1, -1)]
    return np.full(6, m / 6), com + np.array(offs)


def _cloud_inertial(masses: np.ndarray, pts: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and tensor about it, summed point by point."""
    M = masses.sum()
    c = masses @ pts / M
    d = pts - c
    I = sum(mk * (dk @ dk * np.eye(3) - np.outer(dk, dk)) for mk, dk in zip(masses, d))
    return M, c, I


def _pin_q(model, robot, q: np.ndarray) -> np.ndarray:
    """Our q (n,) as a Pinocchio configuration (continuous joints: cos, sin)."""
    import pinocchio as pin

    qp = pin.neutral(model)
    for k, joint in enumerate(robot.joints):
        jid = model.getJointId(joint.name)
        i = model.idx_qs[jid]
        if model.nqs[jid] == 2:
            qp[i : i + 2] = [np.cos(q[k]), np.sin(q[k])]
        else:
            qp[i] = q[k]
    return qp


def _random_q(robot, rng: np.random.Generator, count: int) -> np.ndarray:
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return rng.uniform(lo, hi, size=(count, robot.n))


def _compare_with_pinocchio(path: str, robot, ee: str, rng: np.random.Generator) -> None:
    """FK of the ee link and world-frame inertial data of every body, 50 random q."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    fid = model.getFrameId(ee)
    assert fid < model.nframes, f"Pinocchio has no frame {ee}"
    qs = _random_q(robot, rng, 50)
    P = chain_poses(robot, qs)
    for s, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, _pin_q(model, robot, q))
        np.testing.assert_allclose(P.ee[s], data.oMf[fid].homogeneous, rtol=0, atol=1e-12)
        for k, joint in enumerate(robot.joints):
            jid = model.getJointId(joint.name)
            Y, M = model.inertias[jid], data.oMi[jid]
            X, inertial = P.link[s, k], robot.links[k].inertial
            R = X[:3, :3]
            np.testing.assert_allclose(inertial.mass, Y.mass, rtol=1e-12, atol=0)
            np.testing.assert_allclose(R @ inertial.com + X[:3, 3], M.act(Y.lever), rtol=0, atol=1e-12)
            np.testing.assert_allclose(
                R @ inertial.inertia @ R.T, M.rotation @ Y.inertia @ M.rotation.T, rtol=0, atol=1e-12
            )
    ours = {j.name for j in robot.joints}
    pin_mass = sum(model.inertias[model.getJointId(n)].mass for n in ours)
    assert sum(lk.inertial.mass for lk in robot.links) == pytest.approx(pin_mass, rel=1e-12)


# -------------------------------------------------------------------- inertia.py


def test_axis_rotation_takes_z_to_axis() -> None:
    rng = np.random.default_rng(1)
    axes = list(rng.normal(size=(50, 3))) + [np.array([0, 0, -1.0]), np.array([0, 0, 1.0]),
                                              np.array([1e-9, 0, -1.0]), np.array([0, 1.0, 0])]
    for a in axes:
        a = a / np.linalg.norm(a)
        R = axis_rotation(a)
        np.testing.assert_allclose(R @ [0, 0, 1], a, atol=1e-15)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_array_equal(axis_rotation(np.array([0, 0, 1.0])), np.eye(3))
    np.testing.assert_array_equal(axis_rotation(np.array([0, 0, -1.0])), np.diag([1.0, -1, -1]))
    np.testing.assert_allclose(axis_rotation(np.array([0, 1.0, 0])), _R(0, -np.pi / 2), atol=1e-16)


def test_combine_matches_point_mass_clouds() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        parts, masses, points = [], [], []
        for _ in range(3):
            m = rng.uniform(0.1, 3)
            w = rng.uniform(0.1, 1, size=3)  # second moments per axis -> valid principal moments
            Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            I = m * Q @ np.diag([w[1] + w[2], w[0] + w[2], w[0] + w[1]]) @ Q.T
            com = rng.normal(size=3)
            Rk, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            Rk *= np.sign(np.linalg.det(Rk))
            T = _T(Rk, tuple(rng.normal(size=3)))
            parts.append((Inertial(m, com, I), T))
            mk, pk = _cloud(m, com, I)
            masses.append(mk)
            points.append((T[:3, :3] @ pk.T).T + T[:3, 3])
        M, c, I = _cloud_inertial(np.concatenate(masses), np.concatenate(points))
        got = combine(parts)
        assert got.mass == pytest.approx(M, rel=1e-13)
        np.testing.assert_allclose(got.com, c, atol=1e-12)
        np.testing.assert_allclose(got.inertia, I, atol=1e-11 * np.abs(I).max())


def test_inertia_helpers_edge_cases() -> None:
    assert combine([]).mass == 0.0
    massless = combine([(Inertial.zero(), np.eye(4))])
    assert massless.mass == 0.0
    np.testing.assert_array_equal(massless.com, np.zeros(3))
    # Point mass 2 kg at d = (0, 0, 1): I = m (|d|^2 1 - d d^T) = diag(2, 2, 0)
    np.testing.assert_allclose(steiner(2.0, [0, 0, 1.0]), np.diag([2.0, 2.0, 0.0]))
    assert steiner([1.0, 2.0], np.ones((2, 3))).shape == (2, 3, 3)
    moved = transform(Inertial(1.0, np.array([1.0, 0, 0]), np.diag([1.0, 2, 3])), _T(_R(2, np.pi / 2), (0, 0, 1)))
    np.testing.assert_allclose(moved.com, [0, 1, 1], atol=1e-15)
    np.testing.assert_allclose(moved.inertia, np.diag([2.0, 1, 3]), atol=1e-15)


# --------------------------------------------------------------- synthetic robot

SYNTH = """\
<?xml version="1.0"?>
<robot name="synth">
  <link name="base">
    <inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="l1">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.2 0 0" rpy="0 0.4 0"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
  </link>
  <link name="lm">
    <inertial><origin xyz="0 0 0.05" rpy="0.3 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0025"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0 0.01 0"/><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
    <dynamics damping="0.7" friction="0.2"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="f" type="fixed">
    <parent link="l2"/><child link="lm"/>
    <origin xyz="0.3 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="lm"/><child link="l3"/>
    <origin xyz="0.1 0 0"/><axis xyz="2 0 0"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <joint name="tool" type="fixed">
    <parent link="l3"/><child link="tip"/>
    <origin xyz="0 0 0.05"/>
  </joint>
</robot>
"""


def _synth_closed_form(q: np.ndarray) -> dict[str, np.ndarray]:
    """URDF frames of the synthetic robot, written out joint by joint."""
    q1, q2, q3 = q
    T = {"l1": _T(None, (0, 0, 0.5)) @ _T(_R(2, -q1))}  # rotation q1 about -z
    T["l2"] = T["l1"] @ _T(_R(0, 0.1), (0.4, 0, 0)) @ _T(_R(1, q2))
    T["lm"] = T["l2"] @ _T(_R(2, np.pi / 2), (0.3, 0, 0))
    T["l3"] = T["lm"] @ _T(None, (0.1 + q3, 0, 0))  # axis (2, 0, 0) normalised to x
    T["tip"] = T["l3"] @ _T(None, (0, 0, 0.05))
    return T


@pytest.fixture
def synth(tmp_path: Path) -> Path:
    path = tmp_path / "synth.urdf"
    path.write_text(SYNTH)
    return path


def test_synthetic_structure(synth: Path) -> None:
    robot = load_urdf(synth)
    assert robot.name == "synth" and robot.convention == "urdf" and robot.source == str(synth)
    assert [j.name for j in robot.joints] == ["j1", "j2", "j3"]
    assert [lk.name for lk in robot.links] == ["l1", "l2", "l3"]
    assert robot.kinds == ("revolute", "revolute", "prismatic")
    assert robot.joints[0].limits == (-3.0, 3.0) and robot.joints[1].limits is None
    assert robot.joints[2].limits == (0.0, 0.2)
    assert robot.joints[0].viscous_friction == 0.7 and robot.joints[0].coulomb_friction == 0.2
    np.testing.assert_array_equal(robot.gravity, [0, 0, -9.81])
    np.testing.assert_array_equal(robot.base, np.eye(4))
    notes = " | ".join(robot.notes)
    assert "'j2': links lm" in notes and "fixed to the world): links base (5 kg)" in notes
    assert "axis normalised" in notes and "end-effector link: 'tip'" in notes


def test_synthetic_fk_closed_form(synth: Path) -> None:
    robot = load_urdf(synth)
    qs = _random_q(robot, np.random.default_rng(3), 50)
    P = chain_poses(robot, qs)
    for s, q in enumerate(qs):
        T = _synth_closed_form(q)
        np.testing.assert_allclose(P.ee[s], T["tip"], atol=1e-14)
        for k, name in enumerate(["l1", "l2", "l3"]):
            np.testing.assert_allclose(P.link[s, k], T[name], atol=1e-14)
        # joint axes z_{j-1} in world: -z of l1, y of l2, x of lm
        np.testing.assert_allclose(P.z[s, 0], -T["l1"][:3, 2], atol=1e-14)
        np.testing.assert_allclose(P.z[s, 1], T["l2"][:3, 1], atol=1e-14)
        np.testing.assert_allclose(P.z[s, 2], T["lm"][:3, 0], atol=1e-14)
    np.testing.assert_allclose(fk(robot, qs), P.ee)


def test_synthetic_merged_inertia(synth: Path) -> None:
    """Body of j2 = l2 + lm (fixed joint), in l2 axes; from point clouds, not Steiner."""
    robot = load_urdf(synth)
    T_l2_I = _T(_R(1, 0.4), (0.2, 0, 0))
    T_l2_Im = _T(_R(2, np.pi / 2), (0.3, 0, 0)) @ _T(_R(0, 0.3), (0, 0, 0.05))
    m2, p2 = _cloud(2.0, np.zeros(3), np.array([[0.02, 0.001, 0], [0.001, 0.03, 0], [0, 0, 0.04]]))
    mm, pm = _cloud(0.5, np.zeros(3), np.diag([0.001, 0.002, 0.0025]))
    pts = np.concatenate([(T_l2_I[:3, :3] @ p2.T).T + T_l2_I[:3, 3], (T_l2_Im[:3, :3] @ pm.T).T + T_l2_Im[:3, 3]])
    _, c, I = _cloud_inertial(np.concatenate([m2, mm]), pts)
    got = robot.links[1].inertial
    assert got.mass == pytest.approx(2.5)
    np.testing.assert_allclose(c, [0.22, 0, 0.01], atol=1e-15)  # (2 * 0.2 + 0.5 * 0.3) / 2.5, 0.5 * 0.05 / 2.5
    np.testing.assert_allclose(got.com, c, atol=1e-15)
    np.testing.assert_allclose(got.inertia, I, atol=1e-15)
    one = robot.links[0].inertial  # single link: inertial origin xyz, tensor unchanged
    np.testing.assert_allclose(one.com, [0.1, 0, 0])
    np.testing.assert_allclose(one.inertia, np.diag([0.02, 0.03, 0.04]))


def test_synthetic_against_pinocchio(synth: Path) -> None:
    robot = load_urdf(synth)
    _compare_with_pinocchio(str(synth), robot, "tip", np.random.default_rng(4))


def test_ee_link_selects_any_link(synth: Path) -> None:
    robot = load_urdf(synth, ee_link="lm")
    assert robot.n == 2
    q = np.array([0.3, -0.7])
    np.testing.assert_allclose(fk(robot, q), _synth_closed_form(np.r_[q, 0.0])["lm"], atol=1e-14)
    assert any("dropped branch at link 'lm': joints j3" in n for n in robot.notes)
    with pytest.raises(RobotFileError, match=r"ee_link: no link named 'nope'"):
        load_urdf(synth, ee_link="nope")
    with pytest.raises(RobotFileError, match="no moving joint"):
        load_urdf(synth, ee_link="base")


# ----------------------------------------------------------- example-robot-data


@needs_erd
@pytest.mark.parametrize(("rel", "ee_link", "n", "ee"), REAL, ids=[f"{r[0].split('/')[-1]}-{r[3]}" for r in REAL])
def test_real_robot_against_pinocchio(rel: str, ee_link: str | None, n: int, ee: str) -> None:
    path = ERD / rel
    robot = load_urdf(path, ee_link=ee_link)
    assert robot.n == n
    assert robot.notes[-1] == f"end-effector link: '{ee}'"
    _compare_with_pinocchio(str(path), robot, ee, np.random.default_rng(5))


@needs_erd
def test_panda_branches_and_data() -> None:
    robot = load_urdf(ERD / "panda_description/urdf/panda.urdf")
    assert [j.name for j in robot.joints] == [f"panda_joint{i}" for i in range(1, 8)]
    assert robot.joints[0].limits == (-2.8973, 2.8973) and robot.joints[3].limits == (-3.0718, -0.0698)
    assert robot.joints[0].viscous_friction == 0.003 and robot.joints[0].coulomb_friction == 0.0
    notes = " | ".join(robot.notes)
    assert "branches at link 'panda_hand'" in notes
    assert "dropped branch at link 'panda_hand': joints panda_finger_joint1" in notes
    assert "dropped branch at link 'panda_hand': joints panda_finger_joint2" in notes
    assert "links panda_link8, panda_hand, panda_hand_tcp" in notes
    # body 7 = link7 (0.735522 kg) + hand (0.73 kg), link8 and tcp massless (file values)
    assert robot.links[6].inertial.mass == pytest.approx(0.735522 + 0.73, rel=1e-15)
    with pytest.raises(RobotFileError, match=r"joint\[panda_finger_joint2\]\.mimic"):
        load_urdf(ERD / "panda_description/urdf/panda.urdf", ee_link="panda_rightfinger")


@needs_erd
def test_ur5_and_kinova_structure() -> None:
    ur5 = load_urdf(ERD / "ur_description/urdf/ur5_robot.urdf")
    assert ur5.n == 6 and ur5.name == "ur5"
    assert any("branches at link 'wrist_3_link' into 2 fixed joints (ee_fixed_joint" in n for n in ur5.notes)
    kinova = load_urdf(ERD / "kinova_description/robots/kinova.urdf")
    assert kinova.joints[0].limits is None  # continuous joint: no limits
    assert kinova.joints[1].limits == (0.820304748437, 5.46288055874)


@needs_erd
def test_legged_robot_refused_with_hint() -> None:
    with pytest.raises(RobotFileError, match=r"robot: no moving joint.*branches at link 'base_link'"):
        load_urdf(ERD / "solo_description/robots/solo12.urdf")


# ------------------------------------------------------------------- bad files

GOOD_LINK = '<link name="{n}"><inertial><mass value="1"/>' \
            '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>'


def _robot(joint_type="revolute", axis="0 0 1", mass="1", inertia=(0.1, 0.1, 0.1, 0, 0, 0),
           xyz="0 0 0.1", child="l1", extra="", limit='<limit lower="-1" upper="1"/>') -> str:
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return textwrap.dedent(f"""\
        <robot name="bad">
          <link name="base"/>
          <link name="l1"><inertial><mass value="{mass}"/>
            <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial></link>
          <joint name="j1" type="{joint_type}">
            <parent link="base"/><child link="{child}"/><origin xyz="{xyz}"/><axis xyz="{axis}"/>{limit}
          </joint>
          {extra}
        </robot>""")


BAD = {
    "not_xml": ('<robot name="x"><link name="a"></robot', "xml"),
    "empty": ("", "xml"),
    "no_robot": ('<model name="x"><link name="a"/></model>', "robot"),
    "no_robot_name": ('<robot><link name="a"/></robot>', "robot"),
    "unknown_type": (_robot(joint_type="hinge"), "joint[j1].type"),
    "floating": (_robot(joint_type="floating"), "joint[j1].type"),
    "planar": (_robot(joint_type="planar"), "joint[j1].type"),
    "bad_number": (_robot(xyz="0 abc 0.1"), "joint[j1].origin.xyz"),
    "xacro_leftover": (_robot(xyz="0 0 ${d1}"), "joint[j1].origin.xyz"),
    "short_vector": (_robot(xyz="0 0"), "joint[j1].origin.xyz"),
    "overflow": (_robot(xyz="0 0 1e999"), "joint[j1].origin.xyz"),
    "nan_mass": (_robot(mass="NaN"), "link[l1].inertial.mass"),
    "inf_inertia": (_robot(inertia=(0.1, "inf", 0.1, 0, 0, 0)), "link[l1].inertial.inertia.iyy"),
    "negative_mass": (_robot(mass="-1"), "link[l1].inertial.mass"),
    "zero_mass_moving": (_robot(mass="0", inertia=(0, 0, 0, 0, 0, 0)), "link[l1].inertial.mass"),
    "not_spd": (_robot(inertia=(0.01, 0.01, 0.01, 0.02, 0, 0)), "link[l1].inertial.inertia"),
    "triangle": (_robot(inertia=(0.01, 0.01, 0.05, 0, 0, 0)), "link[l1].inertial.inertia"),
    "missing_mass_value": (_robot().replace('<mass value="1"/>', "<mass/>"), "link[l1].inertial.mass"),
    "zero_axis": (_robot(axis="0 0 0"), "joint[j1].axis"),
    "missing_child_link": (_robot(child="nowhere"), "joint[j1].child"),
    "missing_limit": (_robot(limit=""), "joint[j1].limit"),
    "limits_reversed": (_robot(limit='<limit lower="1" upper="-1"/>'), "joint[j1].limit"),
    "negative_damping": (_robot(limit='<limit lower="-1" upper="1"/><dynamics damping="-1"/>'),
                         "joint[j1].dynamics.damping"),
    "mimic_on_chain": (_robot(limit='<limit lower="-1" upper="1"/><mimic joint="j0"/>'), "joint[j1].mimic"),
    "no_moving_joint": (_robot(joint_type="fixed"), "robot"),
    "cycle": (_robot(extra='<joint name="back" type="fixed"><parent link="l1"/><child link="base"/></joint>'),
              "robot"),
    "two_parents": (_robot(extra=GOOD_LINK.format(n="l2")
                          + '<joint name="j2" type="fixed"><parent link="l2"/><child link="l1"/></joint>'),
                    "joint[j2].child"),
    "self_loop": (_robot(extra='<joint name="j2" type="fixed"><parent link="l1"/><child link="l1"/></joint>'),
                  "joint[j2]"),
    "duplicate_link": (_robot(extra=GOOD_LINK.format(n="l1")), "link[l1]"),
    "two_roots": (_robot(extra=GOOD_LINK.format(n="stray")), "robot"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_file_names_file_and_field(tmp_path: Path, case: str) -> None:
    text, field = BAD[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    with pytest.raises(RobotFileError) as info:
        load_urdf(path, allow_massless=False)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and f"{case}.urdf" in message
    assert info.value.field.startswith(field), message
    assert "\n" not in message


def test_physically_invalid_is_its_own_class(tmp_path: Path) -> None:
    path = tmp_path / "neg.urdf"
    path.write_text(_robot(mass="-1"))
    with pytest.raises(PhysicallyInvalidRobot):
        load_urdf(path)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(RobotFileError, match=r"missing\.urdf: file: no such file"):
        load_urdf(tmp_path / "missing.urdf")


def test_directory_named_like_a_file(tmp_path: Path) -> None:
    (tmp_path / "arm.urdf").mkdir()
    with pytest.raises(RobotFileError, match=r"arm\.urdf: file: is a directory"):
        load_urdf(tmp_path / "arm.urdf")


def test_massless_and_point_masses(tmp_path: Path) -> None:
    """Massless bodies pass only with allow_massless; point masses on fixed joints merge."""
    path = tmp_path / "massless.urdf"
    path.write_text(_robot(mass="0", inertia=(0, 0, 0, 0, 0, 0)))
    robot = load_urdf(path)  # allow_massless=True by default
    assert robot.links[0].inertial.mass == 0 and robot.links[0].has_inertial
    point = ('<link name="p"><inertial><origin xyz="0 0 0.2"/><mass value="0.5"/>'
             '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>'
             '<joint name="fp" type="fixed"><parent link="l1"/><child link="p"/></joint>')
    path.write_text(_robot(extra=point))
    body = load_urdf(path, allow_massless=False).links[0].inertial
    assert body.mass == 1.5
    np.testing.assert_allclose(body.com, [0, 0, 0.2 / 3])
    # 0.1 + Steiner: m1 d1^2 + m2 d2^2 about the common com, d1 = 0.2/3, d2 = 0.4/3
    np.testing.assert_allclose(body.inertia, np.diag([0.1, 0.1, 0.1]) + np.diag([1, 1, 0]) * (
        1 * (0.2 / 3) ** 2 + 0.5 * (0.4 / 3) ** 2), atol=1e-15)


@needs_erd
def test_fuzzed_panda_only_raises_robot_file_errors(tmp_path: Path) -> None:
    """Random corruptions of panda.urdf: either it loads or a RobotFileError, never a traceback."""
    import xml.etree.ElementTree as ET

    source = (ERD / "panda_description/urdf/panda.urdf").read_text()
    rng = np.random.default_rng(6)
    junk = ["", "abc", "nan", "-1", "0", "1 2", "${x}", "1e999", "0 0 0", "panda_link3", "fixed", "1e-300"]
    for trial in range(150):
        root = ET.fromstring(source)
        elements = [e for e in root.iter() if e.attrib]
        target = elements[rng.integers(len(elements))]
        if rng.random() < 0.2:
            parent = next(p for p in root.iter() if target in list(p))
            parent.remove(target)
        else:
            key = list(target.attrib)[rng.integers(len(target.attrib))]
            target.set(key, junk[rng.integers(len(junk))])
        path = tmp_path / f"fuzz{trial}.urdf"
        path.write_bytes(ET.tostring(root))
        try:
            load_urdf(path)
        except RobotFileError as e:
            assert str(path) in str(e)
