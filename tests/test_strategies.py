"""The Hypothesis strategies of cases.strategies: valid by construction, accepted by every
engine, exactly written as robot files, shrinking to the documented simplest robot, and
validating their arguments."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from adapters.registry import available_engines, engine_factory, make_engine
from cases import strategies as cs
from cases.properties.variants import without_rotor_inertia
from refmodel.robot import DHRow, LinkSpec, robot_from_dh
from refmodel.robot_toml import dump_robot_toml, parse_robot
from refmodel.validation import REL_TOL, check_inertial

FEW = settings(max_examples=60, deadline=None, derandomize=True, database=None,
               suppress_health_check=[HealthCheck.too_slow])


def draw_one(strategy):
    return find(strategy, lambda _: True, settings=settings(database=None, max_examples=10))


# ----------------------------------------------------------------------------- validity


@FEW
@given(robot=cs.robots())
def test_robots_are_physically_valid_and_round_trip_through_toml(robot):
    assert 1 <= robot.n <= 8
    for i, link in enumerate(robot.links):
        check_inertial("<hypothesis>", f"links[{i}]", link.inertial)  # raises if invalid
        w = np.linalg.eigvalsh(link.inertial.inertia)
        assert w[0] + w[1] >= w[2] * (1 + 1e-7)  # strictly inside the limit: MuJoCo accepts it
    back = parse_robot(tomllib.loads(dump_robot_toml(robot)))
    for a, b in zip(robot.joints, back.joints):
        np.testing.assert_array_equal(a.placement, b.placement)
    for a, b in zip(robot.links, back.links):
        np.testing.assert_array_equal(a.inertial.inertia, b.inertial.inertia)
    np.testing.assert_array_equal(robot.ee, back.ee)


@settings(FEW, max_examples=30)
@given(robot=cs.robots())
def test_every_engine_accepts_the_robots(robot):
    """Every engine builds every generated robot; one without joint armature
    (``models_rotor_inertia = False``) the robot with its rotor inertia set to 0, as the
    property suite checks it."""
    q = np.zeros(robot.n)
    for name in available_engines():
        model = robot if getattr(engine_factory(name), "models_rotor_inertia", True) else without_rotor_inertia(robot)
        B = np.asarray(make_engine(name, model).mass_matrix(q))
        assert np.all(np.isfinite(B))


@FEW
@given(data=st.data())
def test_states_lie_within_limits(data):
    robot = data.draw(cs.robots())
    for state in (data.draw(cs.states(robot)), data.draw(cs.robots_with_states())[1]):
        assert state.wrench.shape == (6,)
    state = data.draw(cs.states(robot))
    lo = np.array([j.limits[0] if j.limits else -cs.UNLIMITED[j.kind] for j in robot.joints])
    hi = np.array([j.limits[1] if j.limits else cs.UNLIMITED[j.kind] for j in robot.joints])
    assert np.all(lo <= state.q) and np.all(state.q <= hi)
    for arr in (state.qd, state.qdd, state.tau):
        assert arr.shape == (robot.n,) and np.all(np.isfinite(arr))
    robot2, state2 = data.draw(cs.robots_with_states())
    assert state2.q.shape == (robot2.n,)


def test_plates_and_rods_sit_near_the_triangle_inequality_limit():
    plate = draw_one(cs.inertials(shape="plate"))
    w = np.linalg.eigvalsh(plate.inertia)
    slack = (w[0] + w[1] - w[2]) / w[2]
    assert REL_TOL < slack <= 2e-6  # I_3 = (I_1 + I_2)(1 - ~1e-6): valid, and on the edge
    rod = draw_one(cs.inertials(shape="rod"))
    w = np.linalg.eigvalsh(rod.inertia)
    assert w[0] / w[2] <= 3e-6


def test_near_singular_configurations_reach_singularities():
    """A planar 3R arm: the strategy reaches a stretched or folded arm (J_P rank < 2) on purpose."""
    rows = [DHRow("revolute", 1.0, 0.0, 0.0, 0.0)] * 3
    specs = [LinkSpec(f"l{i}", draw_one(cs.inertials())) for i in range(3)]
    robot = robot_from_dh("planar3r", rows, specs)
    from refmodel.jacobians import jacobian

    q = find(cs.near_singular_configurations(robot),
             lambda q: np.linalg.svd(jacobian(robot, q)[:2, :2], compute_uv=False)[-1] < 1e-5,
             settings=settings(database=None, max_examples=200))
    assert np.allclose(np.sin(q[1:]), 0.0, atol=1e-5)  # theta_2 or theta_3 at 0 or pi: links collinear


# ----------------------------------------------------------------------------- shrinking


def test_robots_shrink_to_the_simplest_robot():
    robot = draw_one(cs.robots())
    assert robot.n == 1 and robot.kinds == ("revolute",) and robot.convention == "dh"
    assert robot.dh == (DHRow("revolute", 0.0, 0.0, 0.0, 0.0),)
    assert robot.base_xyz_rpy is None and robot.tool_xyz_rpy is None
    np.testing.assert_array_equal(robot.gravity, [0.0, 0.0, -9.81])
    link, joint = robot.links[0], robot.joints[0]
    assert link.inertial.mass == 1.0
    np.testing.assert_array_equal(link.inertial.com, np.zeros(3))
    np.testing.assert_array_equal(link.inertial.inertia, 2.0 * np.eye(3))  # unit radius, isotropic, aligned
    assert joint.rotor is None and joint.limits is None
    assert joint.viscous_friction == 0.0 and joint.coulomb_friction == 0.0


def test_robots_shrink_towards_few_joints():
    robot = find(cs.robots(), lambda r: r.n >= 3 and "prismatic" in r.kinds, settings=settings(database=None))
    assert robot.n == 3
    assert robot.kinds.count("prismatic") == 1


def test_states_shrink_to_zero():
    robot = draw_one(cs.robots())
    state = draw_one(cs.states(robot))
    for arr in (state.q, state.qd, state.qdd, state.tau, state.wrench):
        np.testing.assert_array_equal(arr, 0.0)


# ----------------------------------------------------------------------------- arguments


@pytest.mark.parametrize(("strategy", "message"), [
    (lambda: cs.robots(min_joints=0), "min_joints"),
    (lambda: cs.robots(min_joints=3, max_joints=2), "max_joints"),
    (lambda: cs.robots(max_joints=2.5), "max_joints"),
    (lambda: cs.robots(conventions=()), "conventions"),
    (lambda: cs.robots(conventions=("urdf",)), "conventions"),
    (lambda: cs.robots(joint_kinds="revolute"), "joint_kinds"),
    (lambda: cs.robots(joint_kinds=("spherical",)), "joint_kinds"),
    (lambda: cs.robots(rotors="yes"), "rotors"),
    (lambda: cs.robots(friction="coulomb"), "friction"),
    (lambda: cs.robots(gravity=(0.0, 9.81)), "gravity"),
    (lambda: cs.robots(link_inertials=3), "link_inertials"),
    (lambda: cs.robots_with_states(min_joints=0), "min_joints"),
    (lambda: cs.inertials(mass=-1.0), "mass"),
    (lambda: cs.inertials(mass=math.nan), "mass"),
    (lambda: cs.inertials(com=(0.0, 0.0)), "com"),
    (lambda: cs.inertials(rotation=np.diag([1.0, 1.0, -1.0])), "rotation"),
    (lambda: cs.inertials(shape="sphere"), "shape"),
    (lambda: cs.inertials(limit_slack=0.5), "limit_slack"),
    (lambda: cs.rotors(inertia=0.0), "inertia"),
    (lambda: cs.dh_rows(a=math.inf), "a"),
    (lambda: cs.states("puma"), "robot"),
    (lambda: cs.near_singular_configurations(draw_one(cs.robots()), perturbation=-1.0), "perturbation"),
])
def test_bad_arguments_are_rejected_naming_the_argument(strategy, message):
    with pytest.raises(InvalidArgument, match=message):
        draw_one(strategy())


def test_arguments_accept_values_or_strategies():
    inertial = draw_one(cs.inertials(mass=2.5, com=st.just((0.1, 0.0, 0.0)), rotation=np.eye(3), shape="solid"))
    assert inertial.mass == 2.5
    np.testing.assert_array_equal(inertial.com, [0.1, 0.0, 0.0])
    robot = draw_one(cs.robots(min_joints=2, max_joints=2, joint_kinds=("prismatic",), conventions=("mdh",),
                               gravity=st.just((0.0, -9.81, 0.0))))
    assert robot.n == 2 and robot.kinds == ("prismatic", "prismatic") and robot.convention == "mdh"
    np.testing.assert_array_equal(robot.gravity, [0.0, -9.81, 0.0])
