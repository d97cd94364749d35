"""Skew-symmetry of B-dot - 2C (B-dot by finite differences of B along qd) and the power identity."""

from hypothesis import given

from cases.properties.harness import cases, run, suite_settings


@suite_settings
@given(case=cases("Bdot_minus_2C_skew"))
def test_mass_matrix_dot_minus_2C_is_skew_symmetric(robocheck_engine_spec, case):
    run("Bdot_minus_2C_skew", robocheck_engine_spec, case)


@suite_settings
@given(case=cases("qd_N_qd_zero"))
def test_qd_transpose_N_qd_is_zero(robocheck_engine_spec, case):
    run("qd_N_qd_zero", robocheck_engine_spec, case)
