"""Statics duality tau = J^T gamma_e and virtual work against finite displacements of FK."""

from hypothesis import given

from cases.properties.harness import cases, run, suite_settings


@suite_settings
@given(case=cases("static_torque_JT_gamma"))
def test_static_torque_is_J_transpose_gamma(robocheck_engine_spec, case):
    run("static_torque_JT_gamma", robocheck_engine_spec, case)


@suite_settings
@given(case=cases("virtual_work"))
def test_virtual_work_of_static_torque(robocheck_engine_spec, case):
    run("virtual_work", robocheck_engine_spec, case)
