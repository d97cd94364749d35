"""Step 1 of the localisation: the link frames (world poses from the engine's ``body_state``).

The first link whose frame differs names joint j. What is wrong with it is told by the
value of joint j that would put link j where the engine has it (the effective joint value
q_e, from M = Z_j^-1 T_j F_j^-1 = Rz(q_e) or Tz(q_e), Z_j the joint frame before motion and
F_j the link frame in the body, chain_poses): if M is a pure joint motion, only the joint's
*value* is wrong, and over the disagreeing samples

- q_e = -q: the motion is reversed (axis flipped);
- q_e = k q: the motion is scaled (a non-unit axis used without normalising it);
- q_e = q + c: the zero position is offset by c (a DH theta offset or URDF origin lost);
- q_e = clip(q, a, b): the position is clamped to [a, b] (limits read in another unit);

else the placement (origin offset) or the axis/orientation is wrong. Before that, a DH/MDH
robot is rebuilt in the other convention: a table read in the wrong convention moves every
frame at once, and is named as such. A prismatic joint is also tried as revolute.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from refmodel.bodies import body_state
from refmodel.kinematics import chain_poses
from refmodel.robot import LinkSpec, Robot, robot_from_dh
from refmodel.transforms import inverse, joint_motion
from reports import tolerances as tp
from reports.localise.common import LOC_TOL, finding, rot_angle

CONVENTION_NAMES = {"dh": "standard DH", "mdh": "modified DH (Craig)"}


def first_bad_link(ref_state: Any, eng_state: Any, scales: tp.RobotScales) -> int | None:
    """The 0-based index of the first link frame that differs (None when all agree)."""
    for i, (Tr, Te) in enumerate(zip(ref_state.link_poses, eng_state.link_poses)):
        if np.linalg.norm(Te[:3, 3] - Tr[:3, 3]) > LOC_TOL * scales.L or rot_angle(Tr[:3, :3], Te[:3, :3]) > LOC_TOL:
            return i
    return None


def rebuilt_in_convention(robot: Robot, convention: str) -> Robot:
    """The robot's DH table and link data read in ``convention`` ("dh" or "mdh") instead."""
    assert robot.dh is not None
    specs = [LinkSpec(lk.name, lk.inertial, j.limits, j.viscous_friction, j.coulomb_friction, j.rotor)
             for lk, j in zip(robot.links, robot.joints)]
    return robot_from_dh(robot.name, robot.dh, specs, convention=convention,  # type: ignore[arg-type]
                         gravity=robot.gravity, base=robot.base_xyz_rpy, tool=robot.tool_xyz_rpy,
                         source=robot.source, kinematics_only=robot.kinematics_only)


def _convention(robot: Robot, q: np.ndarray, eng_state: Any, scales: tp.RobotScales) -> list[dict[str, Any]]:
    if robot.dh is None or robot.convention not in CONVENTION_NAMES:
        return []
    other = "dh" if robot.convention == "mdh" else "mdh"
    try:
        poses = body_state(rebuilt_in_convention(robot, other), q).link_poses
    except ValueError:
        return []
    if np.allclose(poses, eng_state.link_poses, atol=1e-9 * scales.L):
        return [finding("fk", f"DH convention: the {CONVENTION_NAMES[robot.convention]} table read as "
                        f"{CONVENTION_NAMES[other]}", f"every link frame of the engine is where the robot's table "
                        f"puts it in the {CONVENTION_NAMES[other]} convention", 1, "convention")]
    return []


def joint_value(robot: Robot, q: np.ndarray, i: int, Te: np.ndarray, scales: tp.RobotScales) -> float | None:
    """The value of joint i that puts link i at ``Te`` when the rest of the chain is the
    reference's, or None when no value does (the placement or the axis differs)."""
    Z = chain_poses(robot, q).joint[i]
    M = inverse(Z) @ Te @ inverse(robot.links[i].frame)
    kind = robot.joints[i].kind
    v = float(np.arctan2(M[1, 0], M[0, 0])) if kind == "revolute" else float(M[2, 3])
    ok = np.allclose(M, joint_motion(kind, v), atol=1e-9 * max(scales.L, 1.0))
    return v if ok else None


def _wrap(x: np.ndarray, kind: str) -> np.ndarray:
    return (x + np.pi) % (2 * np.pi) - np.pi if kind == "revolute" else x


def classify_joint_values(kind: str, q: np.ndarray, qe: np.ndarray, limits: tuple[float, float] | None
                          ) -> tuple[str, str] | None:
    """(cause, hypothesis) for effective joint values ``qe`` at the reference's ``q`` (module
    docstring), or None when no single rule explains every sample."""
    unit = "rad" if kind == "revolute" else "m"
    atol = 1e-7 * max(1.0, float(np.abs(q).max()))
    if np.allclose(_wrap(qe + q, kind), 0, atol=atol):
        return "axis or orientation", "its motion is reversed: joint axis flipped"
    if len(q) < 2:  # one sample: an offset, a scale and a clamp all fit
        return None
    c = float(np.median(_wrap(qe - q, kind)))
    if np.allclose(_wrap(qe - q - c, kind), 0, atol=atol):
        return ("zero position", f"its zero position is offset by {c:.6g} {unit} (q_e = q + {c:.6g}: a DH theta "
                "offset or an origin rotation lost)")
    k0 = int(np.argmin(np.abs(q)))
    if abs(q[k0]) > 1e-6:
        k = float(qe[k0] / q[k0]) if kind == "prismatic" else float(_wrap(qe[k0], kind) / q[k0])
        if np.allclose(_wrap(k * q - qe, kind), 0, atol=atol):
            return ("axis length (motion scaled)", f"its motion is scaled by {k:.6g} (an axis of length {abs(k):.6g} "
                    "used without normalising it?)")
    a, b = float(qe.min()), float(qe.max())
    lo = a if np.any(q < a - atol) else -np.inf
    hi = b if np.any(q > b + atol) else np.inf
    if (np.isfinite(lo) or np.isfinite(hi)) and np.allclose(np.clip(q, lo, hi), qe, atol=atol):
        seen = f"[{lo:.6g}, {hi:.6g}]" if np.isfinite(lo) and np.isfinite(hi) else \
            (f">= {lo:.6g}" if np.isfinite(lo) else f"<= {hi:.6g}")
        ref = f" (its limits are [{limits[0]:.6g}, {limits[1]:.6g}] {unit}" if limits else " (it has no limits"
        ratio = f": x {hi / limits[1]:.6g}, read in another unit?)" if limits and np.isfinite(hi) and limits[1] else ")"
        return "position clamped", f"its position is clamped to {seen} {unit}{ref}{ratio}"
    return None


def frames_finding(robot: Robot, q_all: np.ndarray, ref_states: list[Any], eng_states: list[Any],
                   scales: tp.RobotScales) -> list[dict[str, Any]]:
    """The link-frame finding over the samples (``q_all`` (k, n) and their body states), [] when
    every link frame agrees on every sample (module docstring)."""
    firsts = [(s, first_bad_link(r, e, scales)) for s, (r, e) in enumerate(zip(ref_states, eng_states))]
    bad = [(s, i) for s, i in firsts if i is not None]
    if not bad:
        return []
    s0, i = bad[0]
    q, Tr, Te = q_all[s0], ref_states[s0].link_poses[i], eng_states[s0].link_poses[i]
    conv = _convention(robot, q, eng_states[s0], scales)
    if conv:
        return conv
    j = i + 1
    dp, da = float(np.linalg.norm(Te[:3, 3] - Tr[:3, 3])), rot_angle(Tr[:3, :3], Te[:3, :3])
    detail = f"link {j} frame differs by {dp:.3g} m and {da:.3g} rad"
    joint = robot.joints[i]
    if joint.kind == "prismatic":
        other = dataclasses.replace(robot, joints=tuple(dataclasses.replace(jt, kind="revolute") if n == i else jt
                                                        for n, jt in enumerate(robot.joints)))
        if np.allclose(body_state(other, q).link_poses[i], Te, atol=1e-9 * scales.L):
            return [finding("fk", f"joint {j} type", detail + "; prismatic joint treated as revolute", j, "joint type")]
    # the samples on which link i is the first to differ tell the joint's effective value
    same = [s for s, k in bad if k == i]
    values = [joint_value(robot, q_all[s], i, eng_states[s].link_poses[i], scales) for s in same]
    if all(v is not None for v in values):
        qe = np.array(values, dtype=float)
        rule = classify_joint_values(joint.kind, q_all[same, i], qe, joint.limits)
        if rule is not None:
            what, hypothesis = rule
            return [finding("fk", f"joint {j} {what}", f"{detail}; {hypothesis}", j, "joint value"
                            if what != "axis or orientation" else "axis")]
        detail += "; link frame is that of another joint value, no single rule over the samples"
        return [finding("fk", f"joint {j} value", detail, j, "joint value")]
    if da > LOC_TOL:
        return [finding("fk", f"joint {j} axis or orientation", detail, j, "axis")]
    return [finding("fk", f"joint {j} placement (origin offset)", detail, j, "placement")]
