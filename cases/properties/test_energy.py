"""Energy balance along a short motion integrated with the engine's forward dynamics."""

from hypothesis import given

from cases.properties.harness import cases, run, suite_settings


@suite_settings
@given(case=cases("energy_balance"))
def test_energy_balance_along_simulated_motion(robocheck_engine_spec, case):
    run("energy_balance", robocheck_engine_spec, case)
