"""The geometric Jacobian is the derivative of the forward kinematics."""

from hypothesis import given

from cases.properties.harness import cases, run, suite_settings


@suite_settings
@given(case=cases("J_is_dFK_dq"))
def test_jacobian_is_derivative_of_fk(robocheck_engine_spec, case):
    run("J_is_dFK_dq", robocheck_engine_spec, case)
