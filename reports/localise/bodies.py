"""Step 2 of the localisation: per-body inertial data (augmented mass, world centre of mass,
world-axes tensor about it, from the engine's ``body_state``), when every link frame agrees.

The first body that differs names the link and the parameter. Hypotheses tested: data
shifted by one body, rotor masses dropped (body i carries the motor of joint i+1, Siciliano
7.2.4), COM at the body origin, a missing/extra parallel-axis term, products of inertia with
the wrong sign, a tensor in the wrong axes (same principal moments).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from refmodel.kinematics import chain_poses
from refmodel.robot import Robot
from reports import tolerances as tp
from reports.localise.common import LOC_TOL, finding


def _mass_tol(m: np.ndarray, scales: tp.RobotScales) -> np.ndarray:
    """Per-body mass threshold: LOC_TOL of the body's own mass (a light link is judged by its mass)."""
    return LOC_TOL * np.maximum(np.abs(m), 1e-12 * max(scales.mass, 1e-12))


def _mass_finding(robot: Robot, m_ref: np.ndarray, m_eng: np.ndarray, scales: tp.RobotScales
                  ) -> list[dict[str, Any]]:
    mtol = _mass_tol(m_ref, scales)
    wrong = np.abs(m_eng - m_ref) > mtol
    if not wrong.any():
        return []
    n = robot.n
    if n > 1 and np.all(np.abs(m_eng[1:] - m_ref[:-1]) <= mtol[:-1]):
        return [finding("M", "link inertial data shifted by one body (off-by-one link)",
                        f"engine body k+1 carries the mass of reference link k: {m_eng.tolist()} vs "
                        f"{m_ref.tolist()} kg", 2, "mass")]
    carried = np.append(robot.rotor_masses[1:], 0.0)  # body i carries the motor of joint i+1
    missing = m_ref - m_eng
    if np.all(np.abs(missing - np.where(wrong, carried, 0.0)) <= mtol) and (carried[wrong] > 0).all():
        bodies = [int(i) + 1 for i in np.flatnonzero(wrong)]
        rotors = [b + 1 for b in bodies]
        what = f"rotor of joint {rotors[0]} mass" if len(rotors) == 1 else f"rotor masses of joints {rotors}"
        return [finding("M", f"{what} dropped", f"bodies {bodies} lack exactly the masses m_m of the motors they "
                        f"carry ({np.round(carried[wrong], 9).tolist()} kg; the motor of joint i+1 sits on link i)",
                        bodies[0], "rotor mass")]
    i = int(np.flatnonzero(wrong)[0])
    rel = (m_eng[i] - m_ref[i]) / m_ref[i] if m_ref[i] else np.inf
    return [finding("M", f"link {i + 1} mass", f"{m_eng[i]:.12g} kg vs reference {m_ref[i]:.12g} kg "
                    f"(relative {rel:.3g})", i + 1, "mass")]


def bodies_finding(robot: Robot, ref_state: Any, eng_state: Any, q: np.ndarray, scales: tp.RobotScales
                   ) -> list[dict[str, Any]]:
    """The first body whose inertial data differ, with the hypotheses of the module docstring."""
    found = _mass_finding(robot, np.asarray(ref_state.mass), np.asarray(eng_state.mass), scales)
    if found:
        return found
    body_origins = chain_poses(robot, q).body[:, :3, 3]
    for i in range(robot.n):
        j = i + 1
        dc = float(np.linalg.norm(eng_state.com[i] - ref_state.com[i]))
        if dc > LOC_TOL * scales.L:
            origins = (body_origins[i], ref_state.link_poses[i][:3, 3])
            hyp = ""
            if any(np.linalg.norm(eng_state.com[i] - o) < 1e-9 * scales.L for o in origins):
                hyp = "; the engine's COM sits at the body origin (COM offset not applied: the ipos trap)"
            return [finding("M", f"link {j} centre of mass", f"world COM differs by {dc:.3g} m{hyp}", j, "com")]
        Ir = ref_state.inertia[i]
        dI = float(np.abs(eng_state.inertia[i] - Ir).max())
        I_scale = max(float(np.abs(Ir).max()), 1e-12 * max(scales.mass * scales.L**2, 1e-12))
        if dI > LOC_TOL * I_scale:
            return [finding("M", f"link {j} inertia tensor", _tensor_hypothesis(i, ref_state, eng_state, dI),
                            j, "inertia")]
    return []


def _tensor_hypothesis(i: int, ref_state: Any, eng_state: Any, dI: float) -> str:
    Ir, Ie = ref_state.inertia[i], eng_state.inertia[i]
    m = ref_state.mass[i]
    detail = f"world-axes tensor about the COM differs by {dI:.3g} kg m^2 ({dI / max(np.abs(Ir).max(), 1e-300):.3g} " \
             "relative)"
    # parallel-axis term: about the link-frame origin instead of about the COM
    d = ref_state.com[i] - ref_state.link_poses[i][:3, 3]
    steiner = m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    scale = max(np.abs(Ir).max(), 1e-300)
    if np.allclose(Ie, Ir + steiner, atol=1e-8 * scale) or np.allclose(Ie, Ir - steiner, atol=1e-8 * scale):
        return detail + "; the difference is the parallel-axis term m (d^T d I - d d^T): tensor about the frame " \
                        "origin taken as about the COM (or the reverse)"
    R = ref_state.link_poses[i][:3, :3]  # the tensors in the link's own axes, as a file gives them
    Ir_link, Ie_link = R.T @ Ir @ R, R.T @ Ie @ R
    if np.allclose(Ie_link, 2 * np.diag(np.diag(Ir_link)) - Ir_link, atol=1e-8 * scale):
        return detail + "; products of inertia with the wrong sign (ixy, ixz, iyz negated in the link axes: " \
                        "+int xy dm taken for -int xy dm)"
    if np.allclose(np.linalg.eigvalsh(Ie), np.linalg.eigvalsh(Ir), atol=1e-8 * scale):
        return detail + "; same principal moments, different axes: tensor expressed in the wrong frame"
    return detail
