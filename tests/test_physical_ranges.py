"""Physical ranges of robot-file values (refmodel.validation), the state sampler's guard,
overflow-free directions, ``resolve_robot(ee_link=...)`` and deep / long chains.

Each range is checked at its boundary: the largest (or smallest) value in range loads, the
next one out is refused naming the file and the field. Units: m, rad, kg, kg m^2.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from cases.catalog import resolve_robot
from refmodel.errors import PhysicallyInvalidRobot, RobotFileError
from refmodel.loading import load_robot
from refmodel.mjcf import load_mjcf
from refmodel.robot import Joint, Robot
from refmodel.robot_toml import load_robot_toml
from refmodel.sampling import sample_states
from refmodel.urdf import load_urdf, unit_vector
from refmodel.validation import ANGLE_MAX, GEAR_RATIO_MAX, GEAR_RATIO_MIN, LENGTH_MAX, MASS_MAX, MASS_MIN

HEADER = 'name = "arm"\nconvention = "dh"\ngravity = [0.0, 0.0, -9.81]\n'
LINK = {"joint": '"revolute"', "a": "0.5", "alpha": "0.0", "d": "0.0", "theta": "0.0", "mass": "1.0",
        "com": "[-0.25, 0.0, 0.0]", "inertia": "{ xx = 0.001, yy = 0.02, zz = 0.02, xy = 0.0, xz = 0.0, yz = 0.0 }"}


def arm(tmp_path: Path, top: str = "", drop: tuple[str, ...] = (), **over: str) -> Path:
    keys = {**LINK, **over}
    text = HEADER + top + "\n[[links]]\n" + "".join(f"{k} = {v}\n" for k, v in keys.items() if k not in drop)
    path = tmp_path / "arm.toml"
    path.write_text(text)
    return path


def refused(path: Path, field: str, *needles: str, cls: type[RobotFileError] = RobotFileError) -> str:
    with pytest.raises(cls) as info:
        load_robot(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: {field}: "), msg
    for needle in needles:
        assert needle in msg, msg
    assert "\n" not in msg
    return msg


def above(x: float) -> float:
    return float(np.nextafter(x, np.inf))


def below(x: float) -> float:
    return float(np.nextafter(x, -np.inf))


# ----------------------------------------------------------------------------- boundaries


@pytest.mark.parametrize("key", ["a", "d"])
def test_length_boundary(tmp_path: Path, key: str) -> None:
    assert load_robot(arm(tmp_path, **{key: repr(-LENGTH_MAX)})).n == 1
    refused(arm(tmp_path, **{key: repr(above(LENGTH_MAX))}), f"links[0].{key}", "physical range of a length")


@pytest.mark.parametrize("key", ["alpha", "theta"])
def test_angle_boundary(tmp_path: Path, key: str) -> None:
    assert load_robot(arm(tmp_path, **{key: repr(ANGLE_MAX)})).n == 1
    refused(arm(tmp_path, **{key: repr(below(-ANGLE_MAX))}), f"links[0].{key}", "physical range of an angle")


def test_mass_boundaries(tmp_path: Path) -> None:
    tiny = "{ xx = 1e-12, yy = 1e-12, zz = 1e-12, xy = 0.0, xz = 0.0, yz = 0.0 }"
    assert load_robot(arm(tmp_path, mass=repr(MASS_MIN), inertia=tiny)).links[0].inertial.mass == MASS_MIN
    refused(arm(tmp_path, mass=repr(below(MASS_MIN)), inertia=tiny), "links[0].mass",
            "physical range of a link mass (1e-09 kg to 1e+06 kg)", cls=PhysicallyInvalidRobot)
    big = "{ xx = 1e6, yy = 1e6, zz = 1e6, xy = 0.0, xz = 0.0, yz = 0.0 }"
    assert load_robot(arm(tmp_path, mass=repr(MASS_MAX), inertia=big)).links[0].inertial.mass == MASS_MAX
    refused(arm(tmp_path, mass=repr(above(MASS_MAX)), inertia=big), "links[0].mass", "physical range")


def test_radius_of_gyration_boundaries(tmp_path: Path) -> None:
    """m = 1 kg: the largest moment from 1e-18 (r = 1e-9 m) to 1e6 kg m^2 (r = 1e3 m)."""
    def tensor(x: float) -> str:
        return f"{{ xx = {x!r}, yy = {x!r}, zz = {x!r}, xy = 0.0, xz = 0.0, yz = 0.0 }}"
    assert load_robot(arm(tmp_path, inertia=tensor(1e6))).n == 1
    assert load_robot(arm(tmp_path, inertia=tensor(1.01e-18))).n == 1
    refused(arm(tmp_path, inertia=tensor(1.01e6)), "links[0].inertia", "radius of gyration",
            cls=PhysicallyInvalidRobot)
    refused(arm(tmp_path, inertia=tensor(0.99e-18)), "links[0].inertia", "radius of gyration",
            cls=PhysicallyInvalidRobot)


def test_gear_ratio_range_and_sign(tmp_path: Path) -> None:
    """0 is no gear (refused); a negative ratio is a rotor turning the other way (accepted)."""
    for k in (-GEAR_RATIO_MAX, GEAR_RATIO_MIN, -100.0):
        robot = load_robot(arm(tmp_path, rotor=f"{{ inertia = 1e-4, gear_ratio = {k!r} }}"))
        assert robot.joints[0].rotor is not None and robot.joints[0].rotor.gear_ratio == k
    for k in (0.0, below(GEAR_RATIO_MIN), above(GEAR_RATIO_MAX), -1e300):
        refused(arm(tmp_path, rotor=f"{{ inertia = 1e-4, gear_ratio = {k!r} }}"), "links[0].rotor.gear_ratio",
                "physical range of a gear ratio")


def test_limits_boundary_and_advice(tmp_path: Path) -> None:
    assert load_robot(arm(tmp_path, limits=f"[{-ANGLE_MAX!r}, {ANGLE_MAX!r}]")).joints[0].limits == (-1e3, 1e3)
    msg = refused(arm(tmp_path, limits="[-1e308, 1e308]"), "links[0].limits", "-1e+308 rad")
    assert "TOML: no limits" in msg


def test_zero_mass_message_names_the_file_option(tmp_path: Path) -> None:
    """A TOML author is told about kinematics_only (the file's option), not the API's allow_massless."""
    zero = "{ xx = 0.0, yy = 0.0, zz = 0.0, xy = 0.0, xz = 0.0, yz = 0.0 }"
    msg = refused(arm(tmp_path, mass="0.0", inertia=zero), "links[0].mass", "set kinematics_only = true in the file",
                  cls=PhysicallyInvalidRobot)
    assert "allow_massless" not in msg
    assert load_robot(arm(tmp_path, top="kinematics_only = true\n", mass="0.0", inertia=zero)).kinematics_only


def test_zero_mass_message_of_an_api_call(tmp_path: Path) -> None:
    """Where the API refused the massless body (allow_massless=False), the API option is named."""
    path = tmp_path / "arm.urdf"
    path.write_text('<robot name="r"><link name="base"/><link name="l1"/><joint name="j1" type="continuous">'
                    '<parent link="base"/><child link="l1"/></joint></robot>')
    assert load_urdf(path).links[0].inertial.mass == 0.0
    with pytest.raises(PhysicallyInvalidRobot, match=r"allow_massless=True\) accepts massless bodies"):
        load_urdf(path, allow_massless=False)


# ----------------------------------------------------------------------------- sampler


def _api_robot(limits: tuple[float, float] | None) -> Robot:
    from refmodel.robot import Inertial, Link

    joint = Joint("j1", "revolute", np.eye(4), limits)
    link = Link("l1", np.eye(4), Inertial(1.0, np.zeros(3), np.eye(3) * 0.01))
    return Robot("api", (joint,), (link,), np.array([0.0, 0.0, -9.81]), np.eye(4))


def test_sampler_refuses_huge_limits_of_a_robot_built_in_code() -> None:
    with pytest.raises(RobotFileError, match=r"robot 'api': joint\[j1\]\.limits: 1e\+308 rad is outside"):
        sample_states(_api_robot((-1.0, 1e308)), 3, 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow in range
        q = sample_states(_api_robot((-ANGLE_MAX, ANGLE_MAX)), 50, 0).q
    assert np.all(np.abs(q) <= ANGLE_MAX)
    assert np.all(np.abs(sample_states(_api_robot(None), 50, 0).q) <= np.pi)


# ----------------------------------------------------------------------------- directions


def test_unit_vector_without_overflow_or_underflow() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        u, n = unit_vector(np.array([1e300, 1e300, 0.0]))
        np.testing.assert_allclose(u, [2**-0.5, 2**-0.5, 0.0], rtol=1e-15)
        assert n == pytest.approx(2**0.5 * 1e300, rel=1e-15)
        u, n = unit_vector(np.array([0.0, 3e-310, 4e-310]))
        np.testing.assert_allclose(u, [0.0, 0.6, 0.8], rtol=1e-12)
        assert unit_vector(np.zeros(3))[1] == 0.0


def test_huge_mjcf_quaternion_is_its_direction(tmp_path: Path) -> None:
    """quat = (0, 1e300, 0, 0) is a rotation by pi about x (not a zero quaternion read as identity)."""
    def model(quat: str) -> str:
        return ('<mujoco model="m"><compiler angle="radian"/><worldbody>'
                f'<body name="b" quat="{quat}"><joint name="j" axis="0 0 1"/>'
                '<inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/></body></worldbody></mujoco>')
    a, b = tmp_path / "a.xml", tmp_path / "b.xml"
    a.write_text(model("0 1e300 0 0"))
    b.write_text(model("0 1 0 0"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(load_mjcf(a).joints[0].placement, load_mjcf(b).joints[0].placement)


# ----------------------------------------------------------------------------- paths and ee_link


def test_directory_named_like_a_robot_file(tmp_path: Path) -> None:
    (tmp_path / "arm.toml").mkdir()
    refused(tmp_path / "arm.toml", "file", "is a directory, not a robot file")
    with pytest.raises(RobotFileError, match="is a directory"):
        load_robot_toml(tmp_path / "arm.toml")


def test_resolve_robot_ee_link() -> None:
    default = resolve_robot("zoo_fixed_children")
    assert default.ee_link == "wrist"
    assert any("choose another with --ee-link NAME" in note for note in default.notes)
    assert not any("pass ee_link" in note for note in default.notes)
    other = resolve_robot("zoo_fixed_children", ee_link="tool")
    assert other.ee_link == "tool" and other.n == default.n
    assert resolve_robot("zoo_fixed_children_mjcf", ee_link="tool").ee_link == "tool"
    with pytest.raises(RobotFileError, match=r": ee_link: no link named 'nowhere'"):
        resolve_robot("zoo_fixed_children", ee_link="nowhere")
    with pytest.raises(RobotFileError, match=r"planar_2r: ee_link: only URDF and MJCF robots"):
        resolve_robot("planar_2r", ee_link="link2")


def test_resolve_robot_ee_link_of_a_path(tmp_path: Path) -> None:
    from cases.catalog import ZOO_DIR

    path = tmp_path / "fixed_children.urdf"
    path.write_text((ZOO_DIR / "fixed_children.urdf").read_text())
    assert resolve_robot(str(path), ee_link="hand").ee_link == "hand"


# ----------------------------------------------------------------------------- long chains


def test_mjcf_chain_deeper_than_the_recursion_limit(tmp_path: Path) -> None:
    """3,000 nested bodies (deeper than Python's recursion limit): read without recursion."""
    n = 3000
    body = "".join(f'<body name="b{i}" pos="0 0 0.1"><joint name="j{i}" axis="0 {i % 2} {(i + 1) % 2}"/>'
                   '<inertial pos="0 0 0.05" mass="1" diaginertia="0.01 0.01 0.01"/>' for i in range(n))
    path = tmp_path / "chain.xml"
    path.write_text(f'<mujoco model="chain"><worldbody>{body}{"</body>" * n}</worldbody></mujoco>')
    robot = load_mjcf(path)
    assert robot.n == n and robot.ee_link == f"b{n - 1}"
    np.testing.assert_allclose(robot.joints[1].placement[:3, 3], [0.0, 0.0, 0.1], atol=1e-15)
