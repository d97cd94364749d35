"""Analytical Jacobian J_A = T_A(phi_e)^-1 J (Siciliano 3.6; seed "Analytical Jacobian").

.. math::

    \\dot x_e = \\begin{bmatrix} \\dot p_e \\\\ \\dot\\phi_e \\end{bmatrix} = J_A(q) \\dot q,
    \\qquad v_e = \\begin{bmatrix} I & O \\\\ O & T(\\phi_e) \\end{bmatrix} \\dot x_e
    = T_A(\\phi_e) \\dot x_e, \\qquad J = T_A(\\phi_e) J_A

phi_e are the Euler angles (ZYZ or roll-pitch-yaw ZYX, see :mod:`refmodel.euler`) of the
end-effector orientation R_e(q) from :func:`refmodel.kinematics.fk`, J the geometric
Jacobian of :func:`refmodel.jacobians.jacobian` (base axes, velocity of p_e). J_A is the
derivative of x_e = [p_e; phi_e(q)] for the chosen branch of the inverse formulas, so it
differs between branches in its orientation rows.

J_A exists only where T(phi_e) is invertible: det T = -sin(vartheta) (ZYZ) or
-cos(vartheta) (RPY). Where |det T| <= tol (default :data:`refmodel.euler.SINGULAR_TOL`,
i.e. the representation singularity within rounding error of a configuration computed in
floating point) :class:`RepresentationSingularity` is raised. Close to it, J_A is finite
but its orientation rows grow like 1/|det T|.
"""

from __future__ import annotations

from typing import Literal, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.errors import RobocheckError
from refmodel.euler import (
    SINGULAR_TOL,
    OptionError,
    matrix_to_rpy,
    matrix_to_zyz,
    rpy_rate_matrix,
    zyz_rate_matrix,
)
from refmodel.jacobians import jacobian_from_poses
from refmodel.kinematics import chain_poses
from refmodel.robot import Robot

Representation = Literal["zyz", "rpy"]


class RepresentationSingularity(RobocheckError, ValueError):
    """T(phi) is singular (det T = 0): the analytical Jacobian does not exist there."""


def _check_representation(representation: str) -> Representation:
    if representation in ("zyz", "rpy"):
        return cast(Representation, representation)
    raise OptionError(f"representation: expected 'zyz' or 'rpy', got {representation!r}")


def euler_angles_of(R: ArrayLike, representation: Representation = "zyz", branch: int = 1) -> NDArray:
    """Euler angles phi (..., 3) of R (..., 3, 3): :func:`~refmodel.euler.matrix_to_zyz` or
    :func:`~refmodel.euler.matrix_to_rpy` with the given ``branch`` (+1 or -1)."""
    rep = _check_representation(representation)
    return (matrix_to_zyz if rep == "zyz" else matrix_to_rpy)(R, branch)


def rate_matrix(phi: ArrayLike, representation: Representation = "zyz") -> NDArray:
    """T(phi) (..., 3, 3) with omega = T(phi) phi-dot, for ``representation`` 'zyz' or 'rpy'."""
    rep = _check_representation(representation)
    return (zyz_rate_matrix if rep == "zyz" else rpy_rate_matrix)(phi)


def T_A(phi: ArrayLike, representation: Representation = "zyz") -> NDArray:
    """T_A(phi) = blockdiag(I_3, T(phi)), shape (..., 6, 6), with v_e = T_A(phi) x_e-dot (seed)."""
    phi = as_batch("phi", phi, (3,), complex_ok=True)
    T = rate_matrix(phi, representation)
    out = np.zeros((*phi.shape[:-1], 6, 6), dtype=T.dtype)
    out[..., :3, :3] = np.eye(3)
    out[..., 3:, 3:] = T
    return out


def det_rate_matrix(phi: ArrayLike, representation: Representation = "zyz") -> NDArray:
    """det T(phi) in closed form: -sin(vartheta) (ZYZ) or -cos(vartheta) (RPY); shape (...)."""
    rep = _check_representation(representation)
    phi = as_batch("phi", phi, (3,), complex_ok=True)
    return -np.sin(phi[..., 1]) if rep == "zyz" else -np.cos(phi[..., 1])


def analytical_jacobian(
    robot: Robot,
    q: ArrayLike,
    representation: Representation = "zyz",
    branch: int = 1,
    *,
    tol: float = SINGULAR_TOL,
) -> NDArray:
    """Analytical Jacobian J_A(q) = T_A(phi_e)^-1 J(q), shape (..., 6, n) (book 3.66).

    Rows 0-2: J_P (base axes, m/rad or m/m); rows 3-5: d phi_e / dq for the Euler angles
    phi_e = euler_angles_of(R_e(q), representation, branch) (rad/rad or rad/m).
    ``q`` (..., n). Raises :class:`RepresentationSingularity` if |det T(phi_e)| <= ``tol``
    for any configuration in the batch (message gives the first such batch index).
    """
    rep = _check_representation(representation)
    q = as_batch("q", q, (robot.n,))
    poses = chain_poses(robot, q)
    phi = euler_angles_of(poses.ee[..., :3, :3], rep, branch)
    J = jacobian_from_poses(robot, poses)
    det = det_rate_matrix(phi, rep)
    singular = np.abs(det) <= tol
    if np.any(singular):
        idx = tuple(int(i) for i in np.argwhere(singular)[0])
        what = "sin" if rep == "zyz" else "cos"
        raise RepresentationSingularity(
            f"representation singularity of {rep} Euler angles at batch index {idx}: "
            f"det T(phi) = -{what}(vartheta) = {float(det[idx]):.3g} "
            f"(phi = {phi[idx].tolist()}); the analytical Jacobian does not exist there"
        )
    T = rate_matrix(phi, rep)
    JA = J.copy()
    JA[..., 3:, :] = np.linalg.solve(T, J[..., 3:, :])
    return JA
