"""Angle and axis representation R(theta, r) (Siciliano 2.5; seed "Angle and axis").

.. math::

    R(\\vartheta, r) = c_\\vartheta I + (1 - c_\\vartheta) r r^T + s_\\vartheta S(r),
    \\qquad R(\\vartheta, r) = R(-\\vartheta, -r)

(entrywise the seed's matrix, e.g. r11 = r_x^2 (1 - c) + c, r12 = r_x r_y (1 - c) - r_z s).

Inverse: the seed's theta = acos((r11 + r22 + r33 - 1)/2), r = (r32 - r23, r13 - r31,
r21 - r12) / (2 sin theta) needs sin theta != 0 and loses precision near theta = 0 (acos
of a number near 1) and theta = pi (division by a small sine). :func:`matrix_to_axis_angle`
goes through the unit quaternion extracted by Shepperd's method
(:func:`refmodel.quaternion.matrix_to_quat`), theta = 2 Atan2(||eps||, eta), r = eps/||eps||,
which is accurate to rounding error at every angle, theta = pi included, where
R = 2 r r^T - I and r is read from the column of the largest diagonal element.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.quaternion import check_unit, matrix_to_quat, quat_to_axis_angle
from refmodel.rotations import skew


def axis_angle_to_matrix(theta: ArrayLike, r: ArrayLike) -> NDArray:
    """R(theta, r) = c I + (1 - c) r r^T + s S(r), rotation by theta (rad) about unit r (book 2.25).

    ``theta`` (...), ``r`` (..., 3), broadcast; ``r`` must have unit norm (within
    :data:`refmodel.quaternion.UNIT_TOL`, else :class:`refmodel.quaternion.NotUnitError`,
    a ``ValueError``, naming ``r``). Returns (..., 3, 3).
    """
    theta = as_batch("theta", theta, ())
    r = as_batch("r", r, (3,))
    check_unit("r", r)
    c = np.cos(theta)[..., None, None]
    s = np.sin(theta)[..., None, None]
    rrT = r[..., :, None] * r[..., None, :]
    return c * np.eye(3) + (1.0 - c) * rrT + s * skew(r)


def matrix_to_axis_angle(R: ArrayLike) -> tuple[NDArray, NDArray]:
    """Angle theta in [0, pi] and unit axis r of a rotation matrix (book 2.27-2.28, robust form).

    Computed from Q = matrix_to_quat(R) (eta >= 0): theta = 2 Atan2(||eps||, eta),
    r = eps / ||eps||. Conventions:

    - theta = 0 (R = I, eps = 0 exactly): r is arbitrary; r = (0, 0, 1) is returned.
    - theta = pi (R = 2 r r^T - I, symmetric, eta = 0 exactly): r and -r give the same R;
      the sign is chosen so that the component of r of largest magnitude (the one with the
      largest r_ii) is positive (first such on ties).
    - near pi, eta > 0 decides the sign, so r is the axis of the rotation by theta < pi.

    ``R`` (..., 3, 3), assumed orthonormal with det 1 (not checked). Returns theta (...)
    in rad and r (..., 3).
    """
    R = as_batch("R", R, (3, 3))
    return quat_to_axis_angle(matrix_to_quat(R))
