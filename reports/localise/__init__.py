"""Discrepancy localisation: from "M disagrees" to "link 3's centre of mass".

When an engine disagrees with the reference, the cause is looked for in this order (each
step only when the previous explains nothing), on a few of the disagreeing samples:

0. **Precision** (:mod:`.precision`): every number the engine returns is a float32 value.
1. **Link frames** (:mod:`.frames`): the first link whose frame differs names joint j, and the
   engine's effective value of joint j tells what is wrong with it (reversed, scaled, offset,
   clamped), else its placement or axis; a DH table read in the other convention.
2. **Per-body inertial data** (:mod:`.bodies`): mass, centre of mass, tensor of the first
   body that differs (shifted by one body, rotor masses dropped, COM at the origin, parallel
   axis, wrong axes).
3. **Quantity-level structure** when all per-link data agree: end-effector transform and
   Jacobian (:mod:`.pose`), gravity vector, C and bias, statics, armature, energies
   (:mod:`.dynamics`).

Each finding is a dict: quantity, cause, link (1-based or None), parameter, detail, and the
disagreeing quantities it explains. Thresholds: :data:`.common.LOC_TOL` for per-link data
(docs/tolerances.md, "Sensitivity").
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from refmodel.lagrange import RotorModel
from refmodel.robot import Robot
from refmodel.state import State
from reports import tolerances as tp
from reports.localise.bodies import bodies_finding
from reports.localise.common import MAX_SAMPLES, finding
from reports.localise.dynamics import (
    coriolis_findings,
    gravity_finding,
    kinetic_energy_finding,
    mass_matrix_finding,
    statics_finding,
)
from reports.localise.frames import frames_finding, rebuilt_in_convention
from reports.localise.pose import fk_finding, jacobian_finding
from reports.localise.precision import precision_finding

__all__ = ["localise_engine", "rebuilt_in_convention"]


def _per_link(robot: Robot, ref_engine: Any, engine: Any, states: State, idx: list[int],
              scales: tp.RobotScales) -> list[dict[str, Any]]:
    """Steps 1 and 2 on the samples ``idx`` ([] when the engine has no body_state)."""
    if not hasattr(engine, "body_state"):
        return []
    try:
        eng = [engine.body_state(states.q[k]) for k in idx]
    except NotImplementedError:
        return []
    ref = [ref_engine.body_state(states.q[k]) for k in idx]
    found = frames_finding(robot, states.q[idx], ref, eng, scales)
    for k, r, e in zip(idx, ref, eng):
        if found:
            break
        found = bodies_finding(robot, r, e, states.q[k], scales)
    return found


def _quantity_level(robot: Robot, ref_engine: Any, engine: Any, states: State, idx: list[int],
                    bad: set[str], rotor_model: RotorModel) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    k = idx[0]
    q, qd = states.q[k], states.qd[k]
    T_ref = np.asarray(ref_engine.fk(q))
    if bad & {"fk_pos", "fk_rot"}:
        out.append(fk_finding(robot, q, T_ref, np.asarray(engine.fk(q), dtype=float)))
    if "g" in bad:
        out.append(gravity_finding(robot, engine, states, idx))
    if "J" in bad and not bad & {"fk_pos", "fk_rot"}:
        out.append(jacobian_finding(robot, q, np.asarray(ref_engine.jacobian(q)),
                                    np.asarray(engine.jacobian(q), dtype=float), T_ref))
    if bad & {"C", "bias"}:
        out += coriolis_findings(robot, ref_engine, engine, q, qd, bad, rotor_model)
    if "static_torque" in bad and "J" not in bad:
        out.append(statics_finding(ref_engine, engine, q, states.wrench[k]))
    if "M" in bad:
        D = np.asarray(engine.mass_matrix(q), dtype=float) - np.asarray(ref_engine.mass_matrix(q))
        m = mass_matrix_finding(robot, D)
        if m is not None:
            out.append(m)
    if "T" in bad and "M" not in bad:
        out.append(kinetic_energy_finding(robot, ref_engine, engine, states, idx))
    if "tau" in bad and not bad & {"M", "bias", "C", "g"}:
        has_friction = any(j.viscous_friction or j.coulomb_friction for j in robot.joints)
        out.append(finding("tau", "friction" if has_friction else "inverse dynamics",
                           "tau differs while M, C and g agree" + (": friction torque F_v qd + F_s sgn(qd)"
                                                                   if has_friction else ""), None, "friction"))
    if "qdd" in bad and "tau" not in bad and not bad & {"M", "bias"}:
        out.append(finding("qdd", "forward dynamics", "qdd differs while M, bias and tau agree", None, ""))
    return out


def localise_engine(robot: Robot, ref_engine: Any, engine: Any, states: State, bad_rows: pd.DataFrame,
                    rotor_model: RotorModel) -> list[dict[str, Any]]:
    """Findings explaining the discrepancies of one engine (see the module docstring)."""
    bad = set(bad_rows.quantity)
    idx = sorted(set(int(s) for s in bad_rows["sample"] if s >= 0))[:MAX_SAMPLES] or [0]
    scales = tp.robot_scales(robot)
    worst = float(np.nanmax(bad_rows.rel_err)) if len(bad_rows) else np.nan
    findings = precision_finding(ref_engine, engine, states, idx[0], bad, worst)
    if not findings:
        findings = _per_link(robot, ref_engine, engine, states, idx, scales)
    if not findings:
        findings = _quantity_level(robot, ref_engine, engine, states, idx, bad, rotor_model)
    if not findings:
        findings = [finding(sorted(bad)[0], "unexplained", f"quantities {sorted(bad)} differ; per-link data agree")]
    for f in findings:  # name every disagreeing quantity the findings explain (for reports and JUnit)
        f["quantities"] = sorted(bad)
    return findings
