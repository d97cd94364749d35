"""Step 3 of the localisation, dynamics, when every per-link datum agrees.

- g: the gravity vector the engine behaves as if it had (g(q) = G(q) g0 is linear in g0:
  least squares over the samples); a fit returning the reference's own g0 explains nothing.
- C: scaled (a sign error is the factor -1); the Coriolis cross terms c_ijk qd_j qd_k, j != k,
  dropped (only the centrifugal c_ijj qd_j^2 kept); or, when C qd agrees, another
  factorisation: B-dot - 2C is checked (skew-symmetric: a valid one, not Christoffel's; not
  skew: the passivity property fails). B-dot by complex step (refmodel.coriolis).
- bias: velocity terms scaled or without cross terms.
- static torque: tau = alpha J^T gamma (a sign error is -1).
- M: a diagonal difference is the armature k_r^2 I_m: missing, or k_r I_m (gear ratio not squared).
- T: the rotor term 1/2 sum k_r^2 I_m qd_i^2 missing; T != 1/2 qd^T B qd of the engine's own B.
- tau: friction; qdd: forward dynamics.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from refmodel.coriolis import inertia_matrix_dot
from refmodel.lagrange import RotorModel, gravity
from refmodel.robot import Robot
from refmodel.state import State
from reports.localise.common import FIT_TOL, close, factor, finding


def gravity_finding(robot: Robot, engine: Any, states: State, idx: list[int]) -> dict[str, Any]:
    g_eng = np.stack([np.asarray(engine.gravity(states.q[i]), dtype=float) for i in idx])
    cols = [gravity(dataclasses.replace(robot, gravity=e), states.q[idx]) for e in np.eye(3)]
    G = np.stack(cols, axis=-1).reshape(-1, 3)
    g0, *_ = np.linalg.lstsq(G, g_eng.reshape(-1), rcond=None)
    ref_g0 = robot.gravity
    fit = np.abs(gravity(dataclasses.replace(robot, gravity=g0), states.q[idx]) - g_eng).max()
    own = np.allclose(g0, ref_g0, rtol=0, atol=1e-9 * max(float(np.linalg.norm(ref_g0)), 1e-300))
    if fit <= FIT_TOL * max(np.abs(g_eng).max(), 1e-12) and not own:
        cause = "gravity sign" if np.allclose(g0, -ref_g0, atol=1e-6 * np.linalg.norm(ref_g0)) else "gravity vector"
        return finding("g", cause, f"the engine behaves as if g0 = {np.round(g0, 6).tolist()} "
                       f"(reference {ref_g0.tolist()})", None, "gravity")
    why = "the best-fitting g0 is the reference's own" if own else "no gravity vector explains it"
    return finding("g", "gravity torque", f"g differs and {why}: a link's mass or centre of mass as the engine "
                   "computes gravity", None, "gravity")


def centrifugal_only(engine: Any, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """sum_j C(q, qd_j e_j) e_j e_j^T: C without the cross terms qd_j qd_k, j != k."""
    n = len(qd)
    C = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = qd[j]
        C[:, j] = np.asarray(engine.coriolis_matrix(q, e))[:, j]
    return C


def coriolis_findings(robot: Robot, ref_engine: Any, engine: Any, q: np.ndarray, qd: np.ndarray, bad: set[str],
                      rotor_model: RotorModel) -> list[dict[str, Any]]:
    out = []
    Cr = np.asarray(ref_engine.coriolis_matrix(q, qd))
    C_cf = centrifugal_only(ref_engine, q, qd)
    if "C" in bad:
        Ce = np.asarray(engine.coriolis_matrix(q, qd), dtype=float)
        alpha, res = factor(Ce, Cr)
        if res < FIT_TOL:
            out.append(finding("C", "Coriolis/centrifugal terms scaled", f"C = {alpha:.6g} x reference C"
                               + (" (sign error)" if np.isclose(alpha, -1) else ""), None, "C"))
        elif close(Ce, C_cf):
            out.append(finding("C", "Coriolis cross terms dropped", "C = sum_j C(q, qd_j e_j) e_j e_j^T: only the "
                               "centrifugal terms c_ijj qd_j^2 are kept, the cross terms c_ijk qd_j qd_k (j != k) are "
                               "missing", None, "C"))
        elif "bias" not in bad and close(Ce @ qd, Cr @ qd):
            N = inertia_matrix_dot(robot, q, qd, rotor_model) - 2 * Ce
            skew_res = float(np.abs(N + N.T).max() / max(np.abs(N).max(), 1e-300))
            verdict = ("B-dot - 2C is skew-symmetric: a valid factorisation, but not Christoffel's (C is not unique; "
                       "compare C qd)" if skew_res < FIT_TOL else
                       f"B-dot - 2C is not skew-symmetric (|N + N^T| / |N| = {skew_res:.3g}): the passivity "
                       "property fails")
            out.append(finding("C", "C factorisation", f"C qd agrees with the reference but C does not; {verdict}",
                               None, "C"))
    if "bias" in bad and "g" not in bad:
        h_e = np.asarray(engine.bias(q, qd), dtype=float) - np.asarray(ref_engine.gravity(q))
        alpha, res = factor(h_e, Cr @ qd)
        if res < FIT_TOL:
            out.append(finding("bias", "velocity terms scaled", f"bias - g = {alpha:.6g} x reference C qd", None, "C"))
        elif close(h_e, C_cf @ qd):
            out.append(finding("bias", "Coriolis cross terms dropped", "bias - g has only the centrifugal terms "
                               "c_ijj qd_j^2", None, "C"))
    return out


def _armature(robot: Robot) -> np.ndarray:
    return np.array([j.rotor.gear_ratio**2 * j.rotor.inertia if j.rotor else 0.0 for j in robot.joints])


def mass_matrix_finding(robot: Robot, D: np.ndarray) -> dict[str, Any] | None:
    """M - M_ref = D diagonal: the armature (module docstring); None when D is not diagonal."""
    off = D - np.diag(np.diag(D))
    if np.abs(off).max() > 1e-9 * max(np.abs(D).max(), 1e-300):
        return None
    joints = [int(i) + 1 for i in np.flatnonzero(np.abs(np.diag(D)) > 1e-9 * np.abs(D).max())]
    arm = _armature(robot)
    eng = arm + np.diag(D)
    detail = f"M - M_ref is diagonal on joints {joints}: {np.round(np.diag(D), 9).tolist()} " \
             f"(reference armature k_r^2 I_m = {np.round(arm, 9).tolist()})"
    has = arm != 0
    once = np.array([abs(j.rotor.gear_ratio) * j.rotor.inertia if j.rotor else 0.0 for j in robot.joints])
    if has.any() and np.allclose(eng[has], 0, atol=1e-9 * arm.max()):
        detail += ": the engine has no armature"
    elif has.any() and np.allclose(eng[has], once[has], rtol=1e-6):
        detail += ": the engine's armature is k_r I_m (gear ratio not squared)"
    return finding("M", "armature (rotor inertia on the diagonal)", detail, joints[0] if joints else None, "rotor")


def kinetic_energy_finding(robot: Robot, ref_engine: Any, engine: Any, states: State, idx: list[int]
                           ) -> dict[str, Any]:
    q, qd = states.q[idx], states.qd[idx]
    T_e = np.array([float(engine.kinetic_energy(a, b)) for a, b in zip(q, qd)])
    T_r = np.array([float(ref_engine.kinetic_energy(a, b)) for a, b in zip(q, qd)])
    rotor = 0.5 * (qd**2) @ _armature(robot)
    if np.any(rotor) and close(T_e, T_r - rotor):
        return finding("T", "kinetic energy without the rotor (armature) term", "T = T_ref - 1/2 sum k_r^2 I_m qd_i^2:"
                       " the armature is in M but not in the energy", None, "rotor")
    own = np.array([0.5 * b @ np.asarray(engine.mass_matrix(a), dtype=float) @ b for a, b in zip(q, qd)])
    if not close(T_e, own):
        return finding("T", "kinetic energy", "T != 1/2 qd^T B(q) qd of the engine's own B(q): the energy and the "
                       "inertia matrix disagree inside the engine", None, "T")
    return finding("T", "kinetic energy", "T differs while M agrees", None, "T")


def statics_finding(ref_engine: Any, engine: Any, q: np.ndarray, w: np.ndarray) -> dict[str, Any]:
    ts = np.asarray(engine.static_torque(q, w), dtype=float)
    alpha, res = factor(ts, np.asarray(ref_engine.static_torque(q, w)))
    detail = (f"static torque = {alpha:.6g} x J^T gamma" + (": wrench sign (reaction taken for action)"
              if np.isclose(alpha, -1) else "")) if res < FIT_TOL else "static torque differs although J agrees"
    return finding("static_torque", "statics wrench convention", detail, None, "wrench")
