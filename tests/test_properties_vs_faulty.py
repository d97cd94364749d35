"""The property suite alone (no cross-check against a reference) against the faulty engine.

A planted bug is visible to an identity only if it breaks the engine's *internal*
consistency, or its consistency with the data the identity takes from the robot
description (the friction coefficients in tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g,
the vertical gravity of the base-rotation invariance). The faulty engine has two kinds of
bugs (tests/faulty_engine.py):

- output bugs alter one quantity of a correct engine: they break an identity that links
  that quantity to another one (J against FK, C against B, bias against C, static torque
  against J), so the suite must catch them;
- building bugs corrupt the robot before a correct engine is built: the engine is then a
  correct engine of *another* robot, self-consistent, and no identity between its own
  quantities can see it (a tensor in the wrong axes, a missing parallel-axis term, a COM
  at the body origin, an off-by-one link, a dropped armature, a flipped axis, a prismatic
  joint turned revolute, a flipped gravity sign). Only the cross-check against the
  reference finds those (tests/test_detection.py). So can output bugs that keep every
  identity: a joint offset applied to every quantity, U from another datum, C changed by a
  skew K with K qd = 0 (a valid factorisation, not Christoffel's). Two building bugs do show: dropped
  viscous friction (the equation of motion uses the described F_v) and gravity along the
  wrong axis (gravity is no longer vertical, so a rotation about z_0 changes g).

``test_identity_violating_bug_is_caught`` runs each catching property's own test body
(cases/properties) under the ``ci`` profile against the faulty engine (base: Pinocchio),
expects the failure, reads the shrunk counterexample the suite wrote (it must have at
most 3 joints: no bug here needs more than 2) and runs its reproducing ``robocheck eval``
command. ``test_self_consistent_bugs_pass_every_property`` documents the other side.
Two planted bugs only apply to some robots (swapping J's first two columns needs two
joints, a prismatic joint turned revolute needs a prismatic joint; the planted code
raises elsewhere, which the suite would report as "engine raised IndexError" on a
1-joint robot): there the engine under test is the correct base engine (APPLIES).
"""

from __future__ import annotations

import importlib
import json
import re
import shlex
from collections.abc import Callable
from typing import Any

import faulty_engine as fe
import pytest
from hypothesis import HealthCheck, Phase, given, settings

from adapters.registry import make_engine
from cases.properties import counterexamples, harness
from cases.pytest_plugin import register_profiles
from refmodel.robot import Robot
from refmodel.robot_toml import load_robot_toml
from reports.cli import main as cli_main

#: property name -> (test module in cases/properties, test function)
SUITE = {
    "B_symmetric_positive_definite": ("test_inertia", "test_mass_matrix_symmetric_positive_definite"),
    "B_independent_of_q1": ("test_inertia", "test_mass_matrix_independent_of_q1"),
    "T_half_qd_B_qd": ("test_inertia", "test_kinetic_energy_is_half_qd_B_qd"),
    "Bdot_minus_2C_skew": ("test_coriolis", "test_mass_matrix_dot_minus_2C_is_skew_symmetric"),
    "qd_N_qd_zero": ("test_coriolis", "test_qd_transpose_N_qd_is_zero"),
    "static_torque_JT_gamma": ("test_statics", "test_static_torque_is_J_transpose_gamma"),
    "virtual_work": ("test_statics", "test_virtual_work_of_static_torque"),
    "J_is_dFK_dq": ("test_kinematics", "test_jacobian_is_derivative_of_fk"),
    "tau_B_qdd_C_qd_g": ("test_equations_of_motion", "test_inverse_dynamics_is_B_qdd_plus_C_qd_plus_g"),
    "forward_inverts_inverse": ("test_equations_of_motion", "test_forward_dynamics_inverts_inverse_dynamics"),
    "g_is_dU_dq": ("test_gravity", "test_gravity_is_gradient_of_potential_energy"),
    "g_linear_in_g0": ("test_gravity", "test_gravity_is_linear_in_g0"),
    "base_rotation_invariance": ("test_gravity", "test_joint_space_quantities_invariant_under_rotation_about_gravity"),
    "energy_balance": ("test_energy", "test_energy_balance_along_simulated_motion"),
}

#: identity-violating bug -> the properties that must catch it (and why)
CAUGHT: dict[str, tuple[str, ...]] = {
    "jacobian_columns_swapped": ("J_is_dFK_dq", "static_torque_JT_gamma"),  # J != dFK/dq; J^T gamma != static torque
    "jacobian_world_frame": ("J_is_dFK_dq", "static_torque_JT_gamma"),  # J_P of the world origin, not of p_e
    "coriolis_sign": ("Bdot_minus_2C_skew", "tau_B_qdd_C_qd_g"),  # -C: B-dot - 2C not skew; C qd + g != bias
    "centrifugal_factor": ("qd_N_qd_zero", "tau_B_qdd_C_qd_g", "energy_balance"),  # 2 C qd: power not balanced
    "wrench_sign": ("static_torque_JT_gamma", "virtual_work"),  # -J^T gamma
    "friction_missing": ("tau_B_qdd_C_qd_g", "energy_balance"),  # F_v of the description not applied
    "gravity_axis": ("base_rotation_invariance",),  # g0 not vertical any more: rotation about z_0 changes g
    "prismatic_motion_scaled": ("J_is_dFK_dq",),  # fk moves the slider 3 q, J along the unit axis
    "joints_clamped": ("J_is_dFK_dq", "g_is_dU_dq"),  # beyond the clamp fk and U are flat, J and g are not
    "float32_engine": ("J_is_dFK_dq", "tau_B_qdd_C_qd_g"),  # identities hold to ~1e-7, tolerances are tighter
    "jacobian_flange": ("J_is_dFK_dq", "static_torque_JT_gamma"),  # J of the flange, fk and statics of the tool
    "jacobian_local_frame": ("J_is_dFK_dq", "static_torque_JT_gamma"),  # J in the end-effector axes
    "quaternion_reordered": ("J_is_dFK_dq",),  # the rotation of fk no longer integrates omega
    "coriolis_cross_terms_dropped": ("Bdot_minus_2C_skew", "energy_balance"),  # C and C qd both wrong
    "kinetic_energy_without_armature": ("T_half_qd_B_qd",),  # T misses 1/2 k_r^2 I_m qd^2 that B has
    "coriolis_nonskew_change": ("Bdot_minus_2C_skew",),  # C + a b^T, b orthogonal to qd: C qd agrees
}

#: building bugs that leave a self-consistent engine (found only by the cross-check)
SELF_CONSISTENT = ("inertia_wrong_frame", "missing_parallel_axis", "com_at_body_origin", "gravity_sign",
                   "armature_missing", "joint_axis_flipped", "prismatic_as_revolute", "off_by_one_link",
                   "link_mass_1e6", "rotor_mass_dropped", "gear_ratio_not_squared", "mdh_read_as_dh",
                   "tool_transform_missing", "products_of_inertia_sign",
                   # output bugs that keep every identity: all quantities at a shifted q; U + a constant;
                   # C + K with K skew and K qd = 0 (another valid factorisation)
                   "joint_offset_dropped", "potential_energy_datum", "coriolis_skew_change")

MAX_JOINTS = 3


def test_every_bug_is_classified():
    assert set(CAUGHT) | set(SELF_CONSISTENT) == set(fe.BUGS)
    assert not set(CAUGHT) & set(SELF_CONSISTENT)
    assert all(p in harness.PROPERTIES for props in CAUGHT.values() for p in props)
    assert set(SUITE) == set(harness.PROPERTIES)


#: bugs that only apply to some robots (the planted code would crash elsewhere): where it does
#: not apply, the faulty engine is the correct base engine
APPLIES: dict[str, Callable[[Robot], bool]] = {
    "jacobian_columns_swapped": lambda robot: robot.n >= 2,  # swapping columns 1 and 2 needs two
    "prismatic_as_revolute": lambda robot: "prismatic" in robot.kinds,
    "prismatic_motion_scaled": lambda robot: "prismatic" in robot.kinds,
}


def _where_applicable(bug: str) -> Callable[[Robot], Any]:
    def build(robot: Robot) -> Any:
        if APPLIES[bug](robot):
            return fe.faulty_engine(bug, robot)
        return make_engine(fe.BASE_ENGINE, robot, "armature")
    return build


for _bug in APPLIES:
    globals()[f"{''.join(p.title() for p in _bug.split('_'))}WhereApplicable"] = _where_applicable(_bug)


def _spec(bug: str) -> str:
    """The faulty engine as the suite sees it: a module:attribute engine spec."""
    name = "".join(p.title() for p in bug.split("_"))
    return f"{__name__}:{name}WhereApplicable" if bug in APPLIES else f"faulty_engine:{name}"


def _suite_test(prop: str, profile: settings) -> Any:
    """The suite's own test body for ``prop`` under ``profile`` (the @given of the suite)."""
    module, name = SUITE[prop]
    fn = getattr(importlib.import_module(f"cases.properties.{module}"), name)
    return settings(profile)(given(case=harness.cases(prop))(fn.hypothesis.inner_test))


def _violation(exc: BaseException) -> harness.PropertyViolation | None:
    if isinstance(exc, harness.PropertyViolation):
        return exc
    for sub in getattr(exc, "exceptions", ()):
        found = _violation(sub)
        if found is not None:
            return found
    return None


SIZES: dict[tuple[str, str], int] = {}


@pytest.mark.parametrize(("bug", "prop"), [(b, p) for b, props in CAUGHT.items() for p in props])
def test_identity_violating_bug_is_caught(bug, prop, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(counterexamples, "directory_option", str(tmp_path))
    register_profiles()
    spec = _spec(bug)
    with pytest.raises(BaseException) as info:  # Hypothesis may group several failures
        _suite_test(prop, settings.get_profile("ci"))(robocheck_engine_spec=spec)
    violation = _violation(info.value)
    assert violation is not None, f"{bug}: {prop} did not fail with a property violation: {info.value!r}"
    record = json.loads((tmp_path / f"{prop}-{counterexamples.slug(spec)}.json").read_text())
    robot = load_robot_toml(record["files"]["robot"])
    SIZES[(bug, prop)] = robot.n
    assert robot.n <= MAX_JOINTS, f"{bug}: shrunk counterexample of {prop} has {robot.n} joints"
    # the one-line command in the message reproduces the failing state and prints the quantities
    command = next(line.split("reproduce: ", 1)[1] for line in str(violation).splitlines() if "reproduce: " in line)
    argv = shlex.split(command)
    assert argv[:2] == ["robocheck", "eval"]
    capsys.readouterr()
    crash = re.search(r"engine raised (\w+)", str(violation))
    if crash:  # the planted bug makes the engine raise on this robot (e.g. swapping columns of a 1-joint J)
        with pytest.raises(Exception) as raised:
            cli_main(argv[1:])
        assert type(raised.value).__name__ == crash.group(1)
    else:
        assert cli_main(argv[1:]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["n"] == robot.n
        assert all(q in out for q in harness.PROPERTIES[prop].quantities)
    with capsys.disabled():
        print(f"\n  {bug:26s} caught by {prop:26s} shrunk to {robot.n} joint(s)")


def test_self_consistent_bugs_pass_every_property(tmp_path, monkeypatch, capsys):
    """The building bugs that leave a self-consistent engine pass every identity (50 robots
    per property and bug): documented as detectable only by the cross-check."""
    monkeypatch.setattr(counterexamples, "directory_option", str(tmp_path))
    caught = []
    check = settings(max_examples=50, derandomize=True, database=None, deadline=None,
                     phases=[Phase.explicit, Phase.generate], suppress_health_check=list(HealthCheck))
    for bug in SELF_CONSISTENT:
        spec = _spec(bug)
        for prop in harness.PROPERTIES:
            try:
                _suite_test(prop, check)(robocheck_engine_spec=spec)
            except harness.PropertyViolation as e:
                caught.append((bug, prop, str(e)))
    with capsys.disabled():
        print(f"\n  self-consistent building bugs: {len(SELF_CONSISTENT)} x {len(harness.PROPERTIES)} "
              f"properties, caught: {[c[:2] for c in caught] or 'none'}")
    assert not caught, "a self-consistent building bug violates an identity (reclassify it):\n" + "\n".join(
        c[2] for c in caught)
