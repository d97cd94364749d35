"""Proof that the cross-check finds bugs: every planted bug of the faulty engine is
detected and localised to the right quantity (and link, where the bug has one).

The detection table is printed (visible in CI output) and the test fails if any bug
slips through or is localised wrongly.
"""

from __future__ import annotations

import dataclasses

import faulty_engine as fe
import numpy as np
import pytest

from adapters.registry import available_engines, engine_factory
from cases.catalog import resolve_robot
from cases.properties.variants import without_rotor_inertia
from refmodel.robot import Robot
from refmodel.sampling import sample_states
from refmodel.transforms import trans
from reports.crosscheck import crosscheck_robot
from reports.localise import rebuilt_in_convention

BASES = available_engines()


def robot_for(bug: str, base: str) -> Robot:
    """The robot each bug is planted in: the Puma 560 (rotors, offsets, anisotropic inertias), the
    Stanford arm for the prismatic joint, the Puma with viscous friction for friction, with rotor
    masses for the rotor-mass bug, with a tool for the tool bugs, and its table read as modified
    DH for the convention bug. For a base engine without joint armature
    (``models_rotor_inertia = False``) the Puma's rotors keep their masses and gear ratios but no
    inertia, which that engine could not represent."""
    if bug in ("prismatic_as_revolute", "prismatic_motion_scaled"):
        return resolve_robot("stanford_arm")
    if bug == "products_of_inertia_sign":  # the Puma's tensors are diagonal; the Panda's URDF has products
        return resolve_robot("panda")
    robot = resolve_robot("puma560")
    if not getattr(engine_factory(base), "models_rotor_inertia", True):
        robot = without_rotor_inertia(robot)
    if bug == "friction_missing":
        robot = dataclasses.replace(robot, joints=tuple(dataclasses.replace(j, viscous_friction=0.5)
                                                        for j in robot.joints))
    if bug == "rotor_mass_dropped":
        robot = dataclasses.replace(robot, joints=tuple(dataclasses.replace(j, rotor=dataclasses.replace(
            j.rotor, mass=0.8 + 0.1 * i)) for i, j in enumerate(robot.joints)))
    if bug in ("tool_transform_missing", "jacobian_flange"):
        robot = dataclasses.replace(robot, ee=robot.ee @ trans([0.03, -0.02, 0.12]))
    if bug == "mdh_read_as_dh":
        robot = rebuilt_in_convention(robot, "mdh")
    return robot


#: Bugs that need joint armature in the base engine (nothing to get wrong without it).
NEEDS_ARMATURE = {"armature_missing", "gear_ratio_not_squared", "kinetic_energy_without_armature"}
#: Bugs that are modelling differences, not discrepancies: detected and named as such.
MODELLING = {"potential_energy_datum"}


def expected_link(bug: str, robot: Robot) -> int | None:
    """The 1-based link the bug is planted in (as the planting functions choose it)."""
    where = {
        "inertia_wrong_frame": lambda: fe._heaviest_anisotropic(robot) + 1,
        "missing_parallel_axis": lambda: fe._offset_link(robot) + 1,
        "com_at_body_origin": lambda: fe._offset_link(robot) + 1,
        "joint_axis_flipped": lambda: robot.n // 2 + 1,
        "prismatic_as_revolute": lambda: [j.kind for j in robot.joints].index("prismatic") + 1,
        "prismatic_motion_scaled": lambda: [j.kind for j in robot.joints].index("prismatic") + 1,
        "off_by_one_link": lambda: 2,
        "joint_offset_dropped": lambda: 2,
        "joints_clamped": lambda: 1,
        "link_mass_1e6": lambda: int(np.argmax([lk.inertial.mass for lk in robot.links])) + 1,
        "rotor_mass_dropped": lambda: 1,
        "products_of_inertia_sign": lambda: fe._largest_products(robot) + 1,
    }
    return where[bug]() if bug in where else None


def detect(bug: str, base: str) -> tuple[bool, bool, str]:
    robot = robot_for(bug, base)
    engine = fe.faulty_engine(bug, robot, base=base)
    res = crosscheck_robot(robot, robot.name, {"faulty": engine}, sample_states(robot, 30, seed=3), seed=3)
    _, want = fe.BUGS[bug]
    if bug in MODELLING:  # a modelling difference, reported with its cause, never a discrepancy
        rows = res.rows[res.rows.engine == "faulty"]
        named = rows[(rows.verdict == "modelling difference") & rows.message.astype(str).str.contains(want)]
        clean = not (rows.verdict == "discrepancy").any() and not res.localisation
        return bool(len(named)), clean, "; ".join(sorted(set(named.message.astype(str))))
    detected = bool((res.rows.verdict == "discrepancy").any())
    findings = res.localisation.get("faulty", [])
    link = expected_link(bug, robot)
    localised = any(want in (f["cause"] + " " + f["detail"]) and (link is None or f["link"] == link)
                    for f in findings)
    for f in findings:  # a frame finding's parameter says what its cause says
        if "axis or orientation" in f["cause"]:
            assert f["parameter"] == "axis", f
        if "placement" in f["cause"]:
            assert f["parameter"] == "placement", f
    summary = "; ".join(f"{f['cause']} (link {f['link']})" for f in findings)
    return detected, localised, summary


@pytest.mark.parametrize("base", BASES)
def test_every_planted_bug_is_detected_and_localised(base, capsys):
    table = []
    # an engine without joint armature is checked on robots without rotor inertia (robot_for):
    # a bug that drops the armature has nothing to drop there
    has_armature = getattr(engine_factory(base), "models_rotor_inertia", True)
    bugs = [b for b in fe.BUGS if b not in NEEDS_ARMATURE or has_armature]
    for bug in bugs:
        detected, localised, summary = detect(bug, base)
        table.append((bug, detected, localised, summary))
    with capsys.disabled():
        print(f"\nDetection table (faulty engine wrapping {base}):")
        for bug, d, loc, s in table:
            print(f"  {bug:32s} detected={'yes' if d else 'NO '} localised={'yes' if loc else 'NO '}  {s}")
    missed = [b for b, d, loc, _ in table if not (d and loc)]
    assert not missed, f"bugs not detected or not localised: {missed}"
    assert len(table) >= 29 and len(table) >= len(fe.BUGS) - len(NEEDS_ARMATURE)


def test_the_faulty_engine_has_at_least_30_bug_classes():
    assert len(fe.BUGS) >= 30


def test_correct_engine_gives_no_discrepancy_and_no_finding():
    robot = resolve_robot("puma560")
    from adapters.refmodel_ import RefmodelEngine

    res = crosscheck_robot(robot, "puma560", {"same": RefmodelEngine(robot, "armature")},
                           sample_states(robot, 50, seed=4), seed=4)
    assert not (res.rows.verdict == "discrepancy").any()
    assert res.localisation == {}
    # the rotor modelling difference is reported, with its size, as such
    md = res.rows[res.rows.verdict == "modelling difference"]
    assert set(md.quantity) >= {"M", "tau"} and np.nanmax(md.rel_err) > 1e-6
