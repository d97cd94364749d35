"""The localisation names a parameter error down to 1e-6 of its size (docs/tolerances.md,
"Sensitivity"), on a real engine built on the perturbed robot: the mass of the heaviest and
of the lightest observable link, the centre of mass and tensor of the heaviest, a link length."""

from __future__ import annotations

import pytest

from cases.catalog import resolve_robot
from reports.bench.sensitivity import PARAMETERS, probe


@pytest.mark.parametrize("parameter", sorted(PARAMETERS))
@pytest.mark.parametrize("eps", [1e-4, 1e-6])
def test_a_relative_parameter_error_is_detected_and_named(parameter, eps):
    robot = resolve_robot("puma560")
    detected, named = probe(robot, PARAMETERS[parameter], eps, "pinocchio", 100)
    assert detected and named, (parameter, eps, detected, named)


def test_an_error_below_rounding_is_neither_detected_nor_named():
    robot = resolve_robot("puma560")
    for parameter, perturb in PARAMETERS.items():
        assert probe(robot, perturb, 1e-12, "pinocchio", 100) == (False, False), parameter
