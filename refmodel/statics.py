"""Statics and kineto-statics duality (Siciliano 3.8).

.. math::

    \\delta W_\\tau = \\tau^T \\delta q = \\gamma_e^T J(q)\\, \\delta q = \\delta W_\\gamma
    \\quad \\forall \\delta q \\implies \\tau = J^T(q)\\, \\gamma_e

    \\mathcal{N}(J) \\equiv \\mathcal{R}^\\perp(J^T), \\qquad
    \\mathcal{R}(J) \\equiv \\mathcal{N}^\\perp(J^T)

The wrench gamma_e = [f_e; mu_e] (N, N m) is the one exerted by the end-effector on the
environment, in base axes, with the moment about the end-effector origin p_e (design.md,
"Conventions"); tau (N m for revolute, N for prismatic joints) are the joint torques
that balance it at static equilibrium. Wrenches in N(J^T) need no balancing torque.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel import jacobians
from refmodel._arrays import as_batch
from refmodel.kinematics import check_q
from refmodel.redundancy import Rows, rank, task_jacobian
from refmodel.robot import Robot


def static_torque(
    robot: Robot,
    q: ArrayLike,
    gamma: ArrayLike,
    *,
    jacobian: Callable[[Robot, ArrayLike], NDArray] = jacobians.jacobian,
) -> NDArray:
    """Joint torques tau = J^T(q) gamma_e balancing the end-effector wrench (Siciliano 3.8).

    ``q`` (..., n), ``gamma`` (..., 6) = [f_e; mu_e] in base axes, moment about p_e (N, N m);
    returns tau (..., n) in N m / N. Gravity is not included (see the dynamics for g(q)).
    This is also the contact term J^T h_e of the equations of motion (:mod:`refmodel.dynamics`).
    ``jacobian(robot, q)`` gives J(q): the literal :func:`refmodel.jacobians.jacobian` by
    default, the recursive :func:`refmodel.fast.jacobian` for the fast reference.
    """
    q = check_q(robot, q)
    gamma = as_batch("gamma", gamma, (6,))
    return np.einsum("...ij,...i->...j", jacobian(robot, q), gamma)


def wrench_null_space(robot: Robot, q: ArrayLike, tol: float | None = None, *, rows: Rows = None) -> NDArray:
    """Orthonormal basis of N(J^T) at one configuration, shape (m, m - r) (Siciliano 3.8).

    Its columns are the end-effector wrenches (restricted to ``rows`` of J, all six by
    default: shape (6, 6 - r)) that require no balancing joint torque, r = rho(J). They are
    the left singular vectors of J for the singular values at or below ``tol`` (default as
    in :func:`refmodel.redundancy.rank`), and span R^perp(J). ``q`` has shape (n,); the
    dimension depends on q, so this function is not batched.
    """
    q = check_q(robot, q)
    if q.ndim != 1:
        raise ValueError(f"q: wrench_null_space takes one configuration (n,), got shape {q.shape}")
    J = task_jacobian(robot, q, rows)
    r = int(rank(J, tol))
    U = np.linalg.svd(J, full_matrices=True)[0]
    return U[:, r:]
