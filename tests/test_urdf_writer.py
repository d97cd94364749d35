"""robot_to_urdf: every bundled robot written as URDF reads back (refmodel.urdf) to the
same chain. Expected values: the original robot's own fk, B(q) (less the rotor armature,
which URDF cannot say) and g(q) at seeded configurations, 1e-13 relative (rounding of the
rpy angles and the inertial frame's composition), and the friction coefficients exactly."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cases.catalog import case_names, resolve_robot
from refmodel import fast
from refmodel.robot import Robot
from refmodel.sampling import sample_states
from refmodel.urdf import load_urdf
from refmodel.urdf_writer import robot_to_urdf


def _read_back(robot: Robot, tmp_path) -> Robot:
    path = tmp_path / f"{robot.name}.urdf"
    path.write_text(robot_to_urdf(robot), encoding="utf-8")
    return dataclasses.replace(load_urdf(path), gravity=robot.gravity)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(a).max()))


@pytest.mark.parametrize("name", case_names())
def test_a_robot_written_as_urdf_reads_back_to_the_same_chain(name, tmp_path):
    robot = resolve_robot(name)
    back = _read_back(robot, tmp_path)
    assert back.n == robot.n and back.kinds == robot.kinds
    q = sample_states(robot, 20, seed=1).q
    assert _rel(fast.fk(robot, q), fast.fk(back, q)) < 1e-13
    if robot.kinematics_only or not all(lk.has_inertial for lk in robot.links):
        return
    B = fast.inertia_matrix(robot, q, "armature") - np.diag(robot.armature)
    assert _rel(B, fast.inertia_matrix(back, q, "armature")) < 1e-13
    # U and g lose only the constant potential of the rotor of joint 1 (fixed on the base)
    assert _rel(fast.gravity(robot, q), fast.gravity(back, q)) < 1e-13
    np.testing.assert_array_equal(back.F_v, robot.F_v)
    np.testing.assert_array_equal(back.F_s, robot.F_s)


def test_joint_limits_and_names_are_kept(tmp_path):
    robot = resolve_robot("panda")
    back = _read_back(robot, tmp_path)
    assert [j.name for j in back.joints] == [j.name for j in robot.joints]
    assert [j.limits for j in back.joints] == [j.limits for j in robot.joints]
