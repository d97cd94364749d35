"""tau = B qdd + C qd + F(qd) + g, and forward dynamics inverts inverse dynamics."""

from hypothesis import given

from cases.properties.harness import cases, run, suite_settings


@suite_settings
@given(case=cases("tau_B_qdd_C_qd_g"))
def test_inverse_dynamics_is_B_qdd_plus_C_qd_plus_g(robocheck_engine_spec, case):
    run("tau_B_qdd_C_qd_g", robocheck_engine_spec, case)


@suite_settings
@given(case=cases("forward_inverts_inverse"))
def test_forward_dynamics_inverts_inverse_dynamics(robocheck_engine_spec, case):
    run("forward_inverts_inverse", robocheck_engine_spec, case)
