"""Step 3 of the localisation, end-effector pose and Jacobian, when every link frame agrees.

- fk: the end-effector transform in the last body (tool) differs, or the orientation was
  rebuilt from a quaternion with its components reordered (w, x, y, z vs x, y, z, w).
- J: the linear rows are the velocity of another point p_e + r (v = v_e + omega x r,
  solved for r by least squares): the world origin (Pinocchio's WORLD instead of
  LOCAL_WORLD_ALIGNED), the flange (the tool offset missing from J while fk has it), or
  any other offset; J in the end-effector axes (LOCAL: diag(R_e^T, R_e^T) J); columns
  permuted.
"""

from __future__ import annotations

import itertools
from typing import Any, cast

import numpy as np

from refmodel.kinematics import chain_poses
from refmodel.quaternion import matrix_to_quat, quat_to_matrix
from refmodel.robot import Robot
from refmodel.rotations import skew
from refmodel.transforms import inverse
from reports.localise.common import close, finding

_COMPONENTS = ("w", "x", "y", "z")


def fk_finding(robot: Robot, q: np.ndarray, T_ref: np.ndarray, T_eng: np.ndarray) -> dict[str, Any]:
    """Why the end-effector pose differs while every link frame agrees."""
    last = chain_poses(robot, q).body[-1]
    if close(T_eng[:3, 3], T_ref[:3, 3], 1e-9) and not close(T_eng[:3, :3], T_ref[:3, :3], 1e-9):
        Q = matrix_to_quat(T_ref[:3, :3])
        for perm in itertools.permutations(range(4)):
            if perm != (0, 1, 2, 3) and close(quat_to_matrix(Q[list(perm)]), T_eng[:3, :3], 1e-9):
                order = ", ".join(_COMPONENTS[p] for p in perm)
                return finding("fk", "end-effector orientation: quaternion components reordered",
                               f"the engine's rotation is the reference's quaternion (w, x, y, z) read as ({order})",
                               None, "quaternion")
    X = inverse(last) @ T_eng  # the engine's end-effector in the last body
    missing = " (the tool transform is missing: the end-effector is the last link frame)" \
        if close(X, robot.links[-1].frame, 1e-9) or close(X, np.eye(4), 1e-9) else ""
    return finding("fk", "end-effector (tool) transform", f"every link frame agrees, the end-effector does not: the "
                   f"engine's end-effector is at {np.round(X[:3, 3], 9).tolist()} m in the last body, the robot's at "
                   f"{np.round(robot.ee[:3, 3], 9).tolist()} m{missing}", robot.n, "ee")


def _point_offset(Jr: np.ndarray, Je: np.ndarray) -> np.ndarray | None:
    """r with Je_P = Jr_P + omega x r column by column (Je_O = Jr_O), or None."""
    n = Jr.shape[1]
    if not close(Je[3:], Jr[3:], 1e-9):
        return None
    A = np.concatenate([skew(Jr[3:, c]) for c in range(n)])  # d_c = omega_c x r = skew(omega_c) r
    b = np.concatenate([Je[:3, c] - Jr[:3, c] for c in range(n)])
    r, *_ = np.linalg.lstsq(A, b, rcond=None)
    return r if close(A @ r, b, 1e-8) else None


def jacobian_finding(robot: Robot, q: np.ndarray, Jr: np.ndarray, Je: np.ndarray, T_e: np.ndarray) -> dict[str, Any]:
    """Why J differs while the end-effector pose agrees (module docstring)."""
    if Je.shape != Jr.shape:
        return finding("J", "Jacobian shape", f"shape {Je.shape}, expected {Jr.shape}"
                       + (" (transposed)" if Je.shape == Jr.shape[::-1] else ""), None, "J")
    R, p_e = T_e[:3, :3], T_e[:3, 3]
    if close(Je[:3], R.T @ Jr[:3], 1e-9) and close(Je[3:], R.T @ Jr[3:], 1e-9):
        return finding("J", "Jacobian expressed in the end-effector frame (LOCAL) instead of base axes",
                       "J = diag(R_e^T, R_e^T) J_ref (Pinocchio's LOCAL instead of LOCAL_WORLD_ALIGNED)", None, "frame")
    r = _point_offset(Jr, Je)
    if r is not None:
        scale = max(float(np.linalg.norm(p_e)), 1e-9)
        if np.allclose(r, -p_e, atol=1e-8 * scale):
            return finding("J", "Jacobian reference frame", "linear rows are the velocity of the point at the world "
                           "origin (WORLD) instead of p_e (LOCAL_WORLD_ALIGNED)", None, "frame")
        p_f = chain_poses(robot, q).body[-1][:3, 3]
        r_e = np.round(R.T @ r, 9).tolist()
        if np.allclose(r, p_f - p_e, atol=1e-8 * scale):
            return finding("J", "Jacobian of the flange, not the end-effector point",
                           f"linear rows are the velocity of the last joint's frame origin (the flange), offset "
                           f"{r_e} m from p_e in end-effector axes: the tool offset is missing from J while fk has it",
                           robot.n, "ee")
        return finding("J", "Jacobian reference point", f"linear rows are the velocity of a point offset {r_e} m "
                       "from p_e (end-effector axes)", None, "frame")
    n = Jr.shape[1]
    scale = max(np.abs(Jr).max(), 1e-300)
    perm = []
    for j in range(n):
        match = [k for k in range(n) if np.allclose(Je[:, j], Jr[:, k], atol=1e-9 * scale)]
        perm.append(match[0] if match else None)
    if None not in perm and sorted(cast(list[int], perm)) == list(range(n)) and perm != list(range(n)):
        moved = [f"{j + 1}<-{k + 1}" for j, k in enumerate(perm) if j != k]  # type: ignore[operator]
        return finding("J", "Jacobian columns reordered", "engine column <- reference column: " + ", ".join(moved),
                       None, "columns")
    bad_cols = [j + 1 for j in range(n) if not np.allclose(Je[:, j], Jr[:, j], atol=1e-9 * scale)]
    return finding("J", "Jacobian columns", f"columns {bad_cols} differ", bad_cols[0] if bad_cols else None, "J")
