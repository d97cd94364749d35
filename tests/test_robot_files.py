"""The TOML robot-file loader (refmodel.robot_toml): one test per kind of bad file, the
kinematics-only and massless escapes, and exact round trips of every bundled file.

Every bad file is written to ``tmp_path`` and must raise :class:`RobotFileError` whose
message (``FILE: FIELD: problem``, design.md "CLI") names the file and the field at fault.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from cases.catalog import ROBOTS_DIR
from refmodel.errors import PhysicallyInvalidRobot, RobotFileError
from refmodel.kinematics import fk
from refmodel.robot import Inertial
from refmodel.robot_toml import dump_robot_toml, load_robot_toml, parse_robot, robot_to_dict, save_robot_toml
from refmodel.validation import check_inertial

BUNDLED = sorted(ROBOTS_DIR.glob("*.toml"))

HEADER = """\
name = "two_link"
source = "test"
convention = "dh"
gravity = [0.0, -9.81, 0.0]
"""

LINK = """
[[links]]
joint = "revolute"
a = 1.0
alpha = 0.0
d = 0.0
theta = 0.0
mass = 1.0
com = [-0.5, 0.0, 0.0]
inertia = { xx = 0.01, yy = 0.1, zz = 0.1, xy = 0.0, xz = 0.0, yz = 0.0 }
"""

GOOD = HEADER + LINK + LINK


def write(tmp_path: Path, text: str, name: str = "arm.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def with_link(link: int, old: str, new: str) -> str:
    """GOOD with ``old`` replaced by ``new`` in links[link] only."""
    assert old in LINK, old
    links = [LINK, LINK]
    links[link] = LINK.replace(old, new)
    return HEADER + "".join(links)


def expect_error(tmp_path: Path, text: str, field: str, cls: type[RobotFileError] = RobotFileError,
                 **kw: bool) -> RobotFileError:
    path = write(tmp_path, text)
    with pytest.raises(cls) as info:
        load_robot_toml(path, **kw)
    msg = str(info.value)
    assert path.name in msg, msg
    assert field in msg, msg
    assert msg.startswith(str(path)), msg
    assert "\n" not in msg, msg
    return info.value


def test_good_file_loads(tmp_path: Path) -> None:
    robot = load_robot_toml(write(tmp_path, GOOD))
    assert robot.n == 2 and robot.name == "two_link"
    assert [lk.name for lk in robot.links] == ["link1", "link2"]


# --------------------------------------------------------------------------- structure and types


def test_unknown_top_level_key(tmp_path: Path) -> None:
    expect_error(tmp_path, 'colour = "red"\n' + GOOD, "colour")


def test_unknown_link_key(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, "a = 1.0", "a = 1.0\nlenght = 1.0"), "links[1].lenght")


def test_unknown_inertia_key(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(0, "yz = 0.0", "yz = 0.0, zx = 0.0"), "links[0].inertia.zx")


def test_unknown_rotor_key(tmp_path: Path) -> None:
    text = with_link(0, "d = 0.0", "d = 0.0\nrotor = { inertia = 1e-4, gear_ratio = 50.0, ratio = 2.0 }")
    expect_error(tmp_path, text, "links[0].rotor.ratio")


def test_unknown_pose_key(tmp_path: Path) -> None:
    text = GOOD.replace('source = "test"', 'source = "test"\ntool = { xyz = [0, 0, 0], rot = 1 }')
    expect_error(tmp_path, text, "tool.rot")


def test_wrong_type_string_for_a(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, "a = 1.0", 'a = "1.0"'), "links[1].a")


def test_wrong_type_bool_for_mass(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(0, "mass = 1.0", "mass = true"), "links[0].mass")


def test_wrong_type_string_in_vector(tmp_path: Path) -> None:
    text = with_link(0, "com = [-0.5, 0.0, 0.0]", 'com = [-0.5, "0", 0.0]')
    expect_error(tmp_path, text, "links[0].com[1]")


def test_wrong_type_inertia_not_a_table(tmp_path: Path) -> None:
    text = with_link(0, "inertia = { xx = 0.01, yy = 0.1, zz = 0.1, xy = 0.0, xz = 0.0, yz = 0.0 }",
                     "inertia = 0.1")
    expect_error(tmp_path, text, "links[0].inertia")


def test_wrong_type_kinematics_only(tmp_path: Path) -> None:
    expect_error(tmp_path, GOOD.replace('source = "test"', 'source = "test"\nkinematics_only = "yes"'),
                 "kinematics_only")


def test_wrong_type_name(tmp_path: Path) -> None:
    expect_error(tmp_path, GOOD.replace('name = "two_link"', "name = 3"), "name")


def test_wrong_length_com(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, "com = [-0.5, 0.0, 0.0]", "com = [-0.5, 0.0]"), "links[1].com")


def test_wrong_length_gravity(tmp_path: Path) -> None:
    expect_error(tmp_path, GOOD.replace("gravity = [0.0, -9.81, 0.0]", "gravity = [0.0, -9.81]"), "gravity")


def test_wrong_length_limits(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(0, "d = 0.0", "d = 0.0\nlimits = [-1.0, 0.0, 1.0]"), "links[0].limits")


def test_wrong_length_tool_rpy(tmp_path: Path) -> None:
    tool = 'tool = { xyz = [0.0, 0.0, 0.1], rpy = [0.0, 0.0] }'
    text = GOOD.replace('source = "test"', 'source = "test"\n' + tool)
    expect_error(tmp_path, text, "tool.rpy")


def test_missing_required_number(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, "theta = 0.0\n", ""), "links[1].theta")


def test_missing_name(tmp_path: Path) -> None:
    expect_error(tmp_path, GOOD.replace('name = "two_link"\n', ""), "name")


def test_missing_inertia(tmp_path: Path) -> None:
    text = with_link(1, "inertia = { xx = 0.01, yy = 0.1, zz = 0.1, xy = 0.0, xz = 0.0, yz = 0.0 }\n", "")
    expect_error(tmp_path, text, "links[1].inertia")


def test_missing_inertia_entry(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(0, ", yz = 0.0", ""), "links[0].inertia.yz")


# --------------------------------------------------------------------------- non-finite values


@pytest.mark.parametrize("old, new, field", [
    ("mass = 1.0", "mass = nan", "links[0].mass"),
    ("a = 1.0", "a = inf", "links[0].a"),
    ("alpha = 0.0", "alpha = -inf", "links[0].alpha"),
    ("com = [-0.5, 0.0, 0.0]", "com = [nan, 0.0, 0.0]", "links[0].com"),
    ("xx = 0.01", "xx = +inf", "links[0].inertia.xx"),
])
def test_non_finite_link_value(tmp_path: Path, old: str, new: str, field: str) -> None:
    expect_error(tmp_path, with_link(0, old, new), field)


def test_non_finite_gravity(tmp_path: Path) -> None:
    text = GOOD.replace("gravity = [0.0, -9.81, 0.0]", "gravity = [0.0, -inf, 0.0]")
    expect_error(tmp_path, text, "gravity")


def test_non_finite_limit(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, "d = 0.0", "d = 0.0\nlimits = [-1.0, nan]"), "links[1].limits")


def test_integer_too_large_for_float(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(0, "a = 1.0", "a = 1" + "0" * 400), "links[0].a")


# --------------------------------------------------------------------------- physical validity


def test_zero_mass(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, "mass = 1.0", "mass = 0.0"), "links[1].mass", PhysicallyInvalidRobot)


def test_negative_mass(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, "mass = 1.0", "mass = -1.0"), "links[1].mass", PhysicallyInvalidRobot)


def test_negative_mass_even_kinematics_only(tmp_path: Path) -> None:
    ko = 'source = "test"\nkinematics_only = true'
    text = GOOD.replace('source = "test"', ko)
    bad = with_link(0, "mass = 1.0", "mass = -1.0").replace('source = "test"', ko)
    expect_error(tmp_path, bad, "links[0].mass", PhysicallyInvalidRobot)
    assert load_robot_toml(write(tmp_path, text, "ok.toml")).kinematics_only


def test_inertia_not_symmetric_via_check_inertial() -> None:
    """The file format has six entries (always symmetric), so the check is exercised directly."""
    I = np.array([[0.1, 0.01, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]])
    with pytest.raises(PhysicallyInvalidRobot) as info:
        check_inertial("arm.toml", "links[0]", Inertial(1.0, np.zeros(3), I))
    assert "arm.toml" in str(info.value) and "links[0].inertia" in str(info.value)


def test_inertia_not_positive_definite(tmp_path: Path) -> None:
    # eigenvalues of [[0.1, 0.2, 0], [0.2, 0.1, 0], [0, 0, 0.1]]: -0.1, 0.1, 0.3
    text = with_link(0, "xx = 0.01, yy = 0.1, zz = 0.1, xy = 0.0", "xx = 0.1, yy = 0.1, zz = 0.1, xy = 0.2")
    expect_error(tmp_path, text, "links[0].inertia", PhysicallyInvalidRobot)


def test_inertia_negative_diagonal(tmp_path: Path) -> None:
    text = with_link(1, "xx = 0.01", "xx = -0.01")
    expect_error(tmp_path, text, "links[1].inertia", PhysicallyInvalidRobot)


def test_inertia_triangle_inequality(tmp_path: Path) -> None:
    # positive definite, but 0.01 + 0.02 < 0.1: no rigid body has these principal moments
    text = with_link(1, "xx = 0.01, yy = 0.1, zz = 0.1", "xx = 0.01, yy = 0.02, zz = 0.1")
    err = expect_error(tmp_path, text, "links[1].inertia", PhysicallyInvalidRobot)
    assert "triangle" in str(err)


def test_inertia_triangle_limit_accepted(tmp_path: Path) -> None:
    """A flat plate sits exactly on the limit (I_zz = I_xx + I_yy) and must be accepted."""
    text = with_link(1, "xx = 0.01, yy = 0.1, zz = 0.1", "xx = 0.03, yy = 0.07, zz = 0.1")
    assert load_robot_toml(write(tmp_path, text)).n == 2


# --------------------------------------------------------------------------- enumerations and ranges


def test_unknown_joint_type(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(1, 'joint = "revolute"', 'joint = "spherical"'), "links[1].joint")


def test_unknown_convention(tmp_path: Path) -> None:
    expect_error(tmp_path, GOOD.replace('convention = "dh"', 'convention = "craig"'), "convention")


@pytest.mark.parametrize("limits", ["[1.0, 1.0]", "[2.0, -2.0]"])
def test_limits_lower_not_below_upper(tmp_path: Path, limits: str) -> None:
    expect_error(tmp_path, with_link(0, "d = 0.0", f"d = 0.0\nlimits = {limits}"), "links[0].limits")


@pytest.mark.parametrize("key", ["viscous_friction", "coulomb_friction"])
def test_negative_friction(tmp_path: Path, key: str) -> None:
    expect_error(tmp_path, with_link(1, "d = 0.0", f"d = 0.0\n{key} = -0.1"), f"links[1].{key}")


@pytest.mark.parametrize("entry, field", [
    ("inertia = -1e-4, gear_ratio = 50.0", "links[0].rotor.inertia"),
    ("inertia = 1e-4, gear_ratio = 50.0, mass = -0.5", "links[0].rotor.mass"),
    ("inertia = 1e-4", "links[0].rotor.gear_ratio"),
])
def test_bad_rotor(tmp_path: Path, entry: str, field: str) -> None:
    expect_error(tmp_path, with_link(0, "d = 0.0", f"d = 0.0\nrotor = {{ {entry} }}"), field)


def test_invalid_toml_syntax(tmp_path: Path) -> None:
    expect_error(tmp_path, GOOD.replace("a = 1.0", "a = = 1.0", 1), "toml")


def test_duplicate_key_is_invalid_toml(tmp_path: Path) -> None:
    expect_error(tmp_path, with_link(0, "a = 1.0", "a = 1.0\na = 2.0"), "toml")


def test_empty_links_list(tmp_path: Path) -> None:
    expect_error(tmp_path, HEADER + "links = []\n", "links")


def test_no_links_at_all(tmp_path: Path) -> None:
    expect_error(tmp_path, HEADER, "links")


def test_links_not_tables(tmp_path: Path) -> None:
    expect_error(tmp_path, HEADER + "links = [1, 2]\n", "links[0]")


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.toml"
    with pytest.raises(RobotFileError) as info:
        load_robot_toml(path)
    assert "nowhere.toml" in str(info.value)


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(GOOD.replace("test", "caf\u00e9").encode("latin-1"))
    with pytest.raises(RobotFileError) as info:
        load_robot_toml(path)
    assert "latin1.toml" in str(info.value)


# --------------------------------------------------------------------------- escapes for inertial data

BARE = """
[[links]]
joint = "revolute"
a = 1.0
alpha = 0.0
d = 0.0
theta = 0.0
"""


def test_kinematics_only_allows_missing_inertials(tmp_path: Path) -> None:
    path = write(tmp_path, HEADER + "kinematics_only = true\n" + BARE + BARE)
    robot = load_robot_toml(path)
    assert robot.kinematics_only and robot.n == 2
    for link in robot.links:
        assert link.inertial.mass == 0.0
        np.testing.assert_array_equal(link.inertial.com, np.zeros(3))
        np.testing.assert_array_equal(link.inertial.inertia, np.zeros((3, 3)))


def test_missing_inertials_rejected_without_kinematics_only(tmp_path: Path) -> None:
    expect_error(tmp_path, HEADER + BARE + BARE, "links[0].mass")


def test_kinematics_only_rejects_massless_link_with_inertia(tmp_path: Path) -> None:
    inertia = "inertia = { xx = 0.1, yy = 0.1, zz = 0.1, xy = 0.0, xz = 0.0, yz = 0.0 }\n"
    text = HEADER + "kinematics_only = true\n" + BARE + inertia
    expect_error(tmp_path, text, "links[0].inertia", PhysicallyInvalidRobot)


def test_allow_massless(tmp_path: Path) -> None:
    zero = ("mass = 0.0\ncom = [0.0, 0.0, 0.0]\n"
            "inertia = { xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0, xz = 0.0, yz = 0.0 }\n")
    text = HEADER + LINK + BARE + zero
    path = write(tmp_path, text)
    with pytest.raises(PhysicallyInvalidRobot):
        load_robot_toml(path)
    robot = load_robot_toml(path, allow_massless=True)
    assert robot.links[1].inertial.mass == 0.0 and robot.links[0].inertial.mass == 1.0
    assert not robot.kinematics_only


def test_allow_massless_allows_missing_inertials(tmp_path: Path) -> None:
    robot = load_robot_toml(write(tmp_path, HEADER + BARE + BARE), allow_massless=True)
    assert all(link.inertial.mass == 0.0 for link in robot.links)


# --------------------------------------------------------------------------- exact round trips


def random_q(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, (50, n))


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_round_trip_bundled(path: Path) -> None:
    r1 = load_robot_toml(path)
    text = dump_robot_toml(r1)
    r2 = parse_robot(tomllib.loads(text), "dumped.toml")
    assert robot_to_dict(r2) == robot_to_dict(r1)
    assert robot_to_dict(r1) == robot_to_dict(parse_robot(tomllib.loads(path.read_text("utf-8"))))
    q = random_q(r1.n, 21)
    assert np.array_equal(fk(r2, q), fk(r1, q))
    assert dump_robot_toml(r2) == text
    for a, b in zip(r1.joints, r2.joints):
        assert a.limits == b.limits and a.rotor == b.rotor
        assert a.viscous_friction == b.viscous_friction and a.coulomb_friction == b.coulomb_friction


def test_round_trip_base_tool_friction_mdh_kinematics_only(tmp_path: Path) -> None:
    text = (HEADER.replace('"dh"', '"mdh"') + "kinematics_only = true\n"
            "base = { xyz = [0.1, 0.2, 0.30000000000000004], rpy = [0.1, -0.2, 1e-17] }\n"
            "tool = { xyz = [0.0, 0.0, 0.1] }\n"
            + BARE + "viscous_friction = 0.7\ncoulomb_friction = 0.05\nlimits = [-3.0, 2.5]\n"
            + BARE.replace('"revolute"', '"prismatic"') + 'name = "sl\u00efde \\"x\\""\n')
    path = write(tmp_path, text)
    r1 = load_robot_toml(path)
    out = tmp_path / "saved.toml"
    save_robot_toml(r1, out)
    r2 = load_robot_toml(out)
    assert robot_to_dict(r2) == robot_to_dict(r1)
    assert r2.links[1].name == 'sl\u00efde "x"'
    assert r2.base_xyz_rpy == ((0.1, 0.2, 0.30000000000000004), (0.1, -0.2, 1e-17))
    q = random_q(2, 22)
    assert np.array_equal(fk(r2, q), fk(r1, q))
    assert not list(tmp_path.glob("*.tmp"))


def test_round_trip_name_with_control_character(tmp_path: Path) -> None:
    robot = load_robot_toml(write(tmp_path, GOOD.replace('name = "two_link"', 'name = "two\\u007flink"')))
    assert robot_to_dict(parse_robot(tomllib.loads(dump_robot_toml(robot)))) == robot_to_dict(robot)
