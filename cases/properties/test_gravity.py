"""Gravity: g = dU/dq, linear in g0, and invariant under a rotation of the base about g0."""

from hypothesis import given

from cases.properties.harness import cases, run, suite_settings


@suite_settings
@given(case=cases("g_is_dU_dq"))
def test_gravity_is_gradient_of_potential_energy(robocheck_engine_spec, case):
    run("g_is_dU_dq", robocheck_engine_spec, case)


@suite_settings
@given(case=cases("g_linear_in_g0"))
def test_gravity_is_linear_in_g0(robocheck_engine_spec, case):
    run("g_linear_in_g0", robocheck_engine_spec, case)


@suite_settings
@given(case=cases("base_rotation_invariance"))
def test_joint_space_quantities_invariant_under_rotation_about_gravity(robocheck_engine_spec, case):
    run("base_rotation_invariance", robocheck_engine_spec, case)
