"""Properties of the inertia matrix: B symmetric positive definite, independent of q_1, T = 1/2 qd^T B qd."""

from hypothesis import given

from cases.properties.harness import cases, run, suite_settings


@suite_settings
@given(case=cases("B_symmetric_positive_definite"))
def test_mass_matrix_symmetric_positive_definite(robocheck_engine_spec, case):
    run("B_symmetric_positive_definite", robocheck_engine_spec, case)


@suite_settings
@given(case=cases("B_independent_of_q1"))
def test_mass_matrix_independent_of_q1(robocheck_engine_spec, case):
    run("B_independent_of_q1", robocheck_engine_spec, case)


@suite_settings
@given(case=cases("T_half_qd_B_qd"))
def test_kinetic_energy_is_half_qd_B_qd(robocheck_engine_spec, case):
    run("T_half_qd_B_qd", robocheck_engine_spec, case)
