"""Singularities, redundancy and inversion of the differential kinematics (Siciliano 3.3-3.5).

.. math::

    w(q) = \\sqrt{\\det(J J^T)}, \\qquad J^\\dagger = J^T (J J^T)^{-1}, \\qquad
    J^* = J^T (J J^T + k^2 I)^{-1}

    \\dot q = J^\\dagger v_e + (I_n - J^\\dagger J)\\, \\dot q_0, \\qquad
    \\dot q_0 = k_0 \\left(\\frac{\\partial w(q)}{\\partial q}\\right)^T

Matrix functions take ``J`` of shape (..., m, n); robot functions take ``q`` of shape
(..., n). ``rows`` selects the task rows of the geometric Jacobian J = [J_P; J_O]
(0, 1, 2 = linear velocity x, y, z; 3, 4, 5 = angular velocity), e.g. ``rows=(0, 1)`` for
a planar arm positioned in the xy plane (m = 2).

Rank decisions use one tolerance everywhere: a singular value counts when it exceeds
``tol``, by default ``max(m, n) * eps * sigma_max`` (the same default as
``numpy.linalg.matrix_rank``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.errors import ShapeError
from refmodel.jacobians import jacobian
from refmodel.kinematics import check_q
from refmodel.robot import Robot

Rows = Sequence[int] | None
Objective = Literal["manipulability", "joint_limits"]

_COMPLEX_STEP = 1e-20


def as_matrix(name: str, J: ArrayLike, *, complex_ok: bool = False) -> NDArray:
    """Validate a batch of matrices of shape (..., m, n); raises :class:`ShapeError`."""
    shape = np.shape(J)
    if len(shape) < 2:
        raise ShapeError(f"{name}: expected shape (..., m, n), got {shape}")
    return as_batch(name, J, tuple(shape[-2:]), complex_ok=complex_ok)


def _cutoff(s: NDArray, m: int, n: int, tol: float | None) -> NDArray:
    """Singular-value threshold (...,) for rank decisions (see the module docstring)."""
    if tol is not None:
        return np.full(s.shape[:-1], float(tol))
    smax = s[..., 0] if s.shape[-1] else np.zeros(s.shape[:-1])
    return max(m, n) * np.finfo(float).eps * smax


def rank(J: ArrayLike, tol: float | None = None) -> NDArray:
    """Rank rho(J) (..., ) int: number of singular values above ``tol`` (Siciliano 3.4).

    dim R(J) = rho(J), dim N(J) = n - rho(J). Default ``tol``: see the module docstring.
    """
    J = as_matrix("J", J)
    s = np.linalg.svd(J, compute_uv=False)
    return np.sum(s > _cutoff(s, J.shape[-2], J.shape[-1], tol)[..., None], axis=-1)


def manipulability(J: ArrayLike) -> NDArray:
    """Manipulability measure w = sqrt(det(J J^T)) (Siciliano 3.5, seed), shape (...,).

    Defined for m <= n (for m > n, det(J J^T) vanishes identically: pass the task rows).
    For real ``J`` it is evaluated as the product of the singular values of J (the same
    number, but accurate to round-off near singularities, where sqrt(det) would only be
    accurate to sqrt(eps)). Complex ``J`` is accepted for complex-step differentiation: then
    the formula sqrt(det(J J^T)) itself is used (plain transpose, principal square root),
    which is analytic where det(J J^T) > 0.
    """
    J = as_matrix("J", J, complex_ok=True)
    m, n = J.shape[-2:]
    if m > n:
        raise ShapeError(f"J: manipulability needs m <= n, got shape {J.shape}; select the task rows")
    if J.dtype.kind == "c":
        return np.sqrt(np.linalg.det(J @ np.swapaxes(J, -1, -2)))
    return np.prod(np.linalg.svd(J, compute_uv=False), axis=-1)


def _svd_pinv(J: NDArray, tol: float | None) -> NDArray:
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    keep = s > _cutoff(s, J.shape[-2], J.shape[-1], tol)[..., None]
    s_inv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
    return np.swapaxes(Vt, -1, -2) @ (s_inv[..., :, None] * np.swapaxes(U, -1, -2))


def pinv(J: ArrayLike, tol: float | None = None) -> NDArray:
    """Pseudo-inverse J^dagger (..., n, m) (Siciliano 3.5).

    Full row rank (m <= n, rho = m): the right pseudo-inverse J^T (J J^T)^-1 of the seed,
    with J J^dagger = I_m. Full column rank (m > n, rho = n): the left pseudo-inverse
    (J^T J)^-1 J^T. Rank-deficient J (a singularity, decided with ``tol``): the
    Moore-Penrose inverse from the SVD, V diag(1/sigma_i, sigma_i > tol) U^T, which is the
    minimum-norm least-squares inverse and equals the formulas above wherever they apply.
    """
    J = as_matrix("J", J)
    m, n = J.shape[-2:]
    lead = J.shape[:-2]
    Jf = J.reshape((-1, m, n))
    Jt = np.swapaxes(Jf, -1, -2)
    full = rank(Jf, tol) == min(m, n)
    out = np.empty((Jf.shape[0], n, m))
    if np.any(full):
        Jk, Jtk = Jf[full], Jt[full]
        if m <= n:
            out[full] = np.swapaxes(np.linalg.solve(Jk @ Jtk, Jk), -1, -2)
        else:
            out[full] = np.linalg.solve(Jtk @ Jk, Jtk)
    if not np.all(full):
        out[~full] = _svd_pinv(Jf[~full], tol)
    return out.reshape((*lead, n, m))


def dls_inverse(J: ArrayLike, k: ArrayLike) -> NDArray:
    """Damped least-squares inverse J* = J^T (J J^T + k^2 I)^-1 (Siciliano 3.5, seed).

    ``J`` (..., m, n), damping factor ``k`` >= 0 (scalar or (...,), in the units of J);
    returns (..., n, m). Well defined at singularities for k > 0; tends to J^dagger as
    k -> 0 where J has full row rank.
    """
    J = as_matrix("J", J)
    k = np.asarray(k, dtype=float)
    if np.any(k < 0) or not np.all(np.isfinite(k)):
        raise ValueError(f"k: damping factor must be finite and >= 0, got {k.tolist()}")
    m = J.shape[-2]
    A = J @ np.swapaxes(J, -1, -2) + (k**2)[..., None, None] * np.eye(m)
    # J^T A^-1 = (A^-1 J)^T because A is symmetric
    return np.swapaxes(np.linalg.solve(A, J), -1, -2)


def null_projector(J: ArrayLike, tol: float | None = None) -> NDArray:
    """Projector P = I_n - J^dagger J onto N(J) (Siciliano 3.4), shape (..., n, n).

    P is symmetric, P^2 = P and J P = 0; P qd_0 generates internal motions.
    """
    J = as_matrix("J", J)
    return np.eye(J.shape[-1]) - pinv(J, tol) @ J


def task_jacobian(robot: Robot, q: ArrayLike, rows: Rows = None) -> NDArray:
    """Rows ``rows`` of the geometric Jacobian J(q) (all six if None), shape (..., m, n)."""
    J = jacobian(robot, q)
    if rows is None:
        return J
    rows = list(rows)
    if not rows or any(not 0 <= r < 6 for r in rows):
        raise ValueError(f"rows: expected indices in 0..5, got {rows}")
    return J[..., rows, :]


def manipulability_measure(robot: Robot, q: ArrayLike, rows: Rows = None) -> NDArray:
    """w(q) = sqrt(det(J(q) J^T(q))) with J the task rows of the geometric Jacobian, (...,)."""
    return manipulability(task_jacobian(robot, q, rows))


def manipulability_gradient(robot: Robot, q: ArrayLike, rows: Rows = None) -> NDArray:
    """Gradient (dw/dq)^T (..., n) of :func:`manipulability_measure` by complex step.

    dw/dq_i = Im w(q + i h e_i) / h with h = 1e-20: exact to round-off (no subtractive
    cancellation) because w is real-analytic where det(J J^T) > 0. Undefined at
    singularities (w is not differentiable where it vanishes): there the result is not
    finite.
    """
    q = check_q(robot, q)
    if q.dtype.kind == "c":
        raise ValueError("q: expected real joint values for the complex-step gradient")
    n = robot.n
    qc = q[..., None, :] + 1j * _COMPLEX_STEP * np.eye(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = manipulability_measure(robot, qc, rows)
    return w.imag / _COMPLEX_STEP


def _limits(robot: Robot) -> tuple[NDArray, NDArray]:
    lo, hi = robot.lower, robot.upper
    for j, a, b in zip(robot.joints, lo, hi, strict=True):
        if not (np.isfinite(a) and np.isfinite(b) and b > a):
            raise ValueError(f"{j.name}: joint-limit distance needs finite limits q_m < q_M")
    return lo.astype(float), hi.astype(float)


def joint_limit_distance(robot: Robot, q: ArrayLike) -> NDArray:
    """Distance from the mechanical joint limits (Siciliano 3.5, seed), shape (...,).

    w(q) = -1/(2n) sum_i ((q_i - qbar_i) / (q_iM - q_im))^2 with qbar_i = (q_iM + q_im)/2
    the middle of the joint range; maximal (0) at the middle. Every joint needs limits.
    """
    q = check_q(robot, q)
    lo, hi = _limits(robot)
    x = (q - 0.5 * (lo + hi)) / (hi - lo)
    return -np.sum(x**2, axis=-1) / (2 * robot.n)


def joint_limit_gradient(robot: Robot, q: ArrayLike) -> NDArray:
    """Analytic gradient of :func:`joint_limit_distance`, shape (..., n).

    dw/dq_i = -(q_i - qbar_i) / (n (q_iM - q_im)^2).
    """
    q = check_q(robot, q)
    lo, hi = _limits(robot)
    return -(q - 0.5 * (lo + hi)) / (robot.n * (hi - lo) ** 2)


def _default_rows(m: int, rows: Rows) -> Rows:
    if rows is not None:
        if len(list(rows)) != m:
            raise ShapeError(f"v_e: expected {len(list(rows))} components (one per row), got {m}")
        return rows
    if m == 6:
        return None
    if m == 3:
        return (0, 1, 2)
    raise ShapeError(f"v_e: with {m} components pass rows= to say which rows of J they are")


def redundancy_resolution(
    robot: Robot,
    q: ArrayLike,
    v_e: ArrayLike,
    k0: float,
    objective: Objective = "manipulability",
    *,
    rows: Rows = None,
    tol: float | None = None,
) -> NDArray:
    """Locally optimal joint velocity qd = J^dagger v_e + (I_n - J^dagger J) qd_0 (Siciliano 3.5).

    qd_0 = k0 (dw/dq)^T climbs w(q): ``"manipulability"`` (w = sqrt(det(J J^T)), gradient
    by complex step) or ``"joint_limits"`` (distance from the joint limits). ``q`` (..., n),
    ``v_e`` (..., m): the task velocity, m = 6 (all of J), 3 (linear velocity) or any m with
    ``rows``; ``k0`` > 0 is the step size of the internal motion. Returns qd (..., n) with
    J qd = v_e where J has full row rank, and dw/dt = (dw/dq) P qd_0 = k0 |P (dw/dq)^T|^2
    >= 0 for the null-space term.
    """
    q = check_q(robot, q)
    v_e = np.asarray(v_e, dtype=float)
    if v_e.ndim < 1:
        raise ShapeError(f"v_e: expected shape (..., m), got {v_e.shape}")
    rows = _default_rows(v_e.shape[-1], rows)
    J = task_jacobian(robot, q, rows)
    if objective == "manipulability":
        grad = manipulability_gradient(robot, q, rows)
    elif objective == "joint_limits":
        grad = joint_limit_gradient(robot, q)
    else:
        raise ValueError(f"objective: expected 'manipulability' or 'joint_limits', got {objective!r}")
    Jp = pinv(J, tol)
    qd0 = k0 * grad
    P = np.eye(robot.n) - Jp @ J
    return np.einsum("...ij,...j->...i", Jp, v_e) + np.einsum("...ij,...j->...i", P, qd0)
