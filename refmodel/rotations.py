"""Elementary rotations and the skew-symmetric operator (Siciliano 2.1-2.2).

.. math::

    R_z(\\alpha) = \\begin{bmatrix} c & -s & 0 \\\\ s & c & 0 \\\\ 0 & 0 & 1\\end{bmatrix},
    \\quad S(\\omega) p = \\omega \\times p

Every function is batched: an angle of shape ``(...)`` gives matrices ``(..., 3, 3)``;
complex angles are accepted (complex-step differentiation).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch


def _rot(angle: ArrayLike, axis: int) -> NDArray:
    a = np.asarray(angle)
    if a.dtype.kind not in "c":
        a = a.astype(np.float64)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3), dtype=np.result_type(a, np.float64))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def Rx(gamma: ArrayLike) -> NDArray:
    """Elementary rotation about x by ``gamma`` rad (seed: R_x(gamma)); shape (..., 3, 3)."""
    return _rot(gamma, 0)


def Ry(beta: ArrayLike) -> NDArray:
    """Elementary rotation about y by ``beta`` rad (seed: R_y(beta)); shape (..., 3, 3)."""
    return _rot(beta, 1)


def Rz(alpha: ArrayLike) -> NDArray:
    """Elementary rotation about z by ``alpha`` rad (seed: R_z(alpha)); shape (..., 3, 3)."""
    return _rot(alpha, 2)


def skew(w: ArrayLike) -> NDArray:
    """Skew-symmetric operator S(w) with S(w) p = w x p (seed: S = R-dot R^T).

    ``w`` of shape (..., 3) gives (..., 3, 3).
    """
    w = as_batch("w", w, (3,), complex_ok=True)
    S = np.zeros(w.shape[:-1] + (3, 3), dtype=w.dtype)
    S[..., 0, 1], S[..., 0, 2] = -w[..., 2], w[..., 1]
    S[..., 1, 0], S[..., 1, 2] = w[..., 2], -w[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -w[..., 1], w[..., 0]
    return S


def unskew(S: ArrayLike) -> NDArray:
    """Inverse of :func:`skew`: the vector w of the skew part of S, shape (..., 3)."""
    S = as_batch("S", S, (3, 3), complex_ok=True)
    return 0.5 * np.stack(
        [S[..., 2, 1] - S[..., 1, 2], S[..., 0, 2] - S[..., 2, 0], S[..., 1, 0] - S[..., 0, 1]],
        axis=-1,
    )


def rpy_matrix(rpy: ArrayLike) -> NDArray:
    """URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll) (fixed axes x, y, z)."""
    rpy = as_batch("rpy", rpy, (3,), complex_ok=True)
    return Rz(rpy[..., 2]) @ Ry(rpy[..., 1]) @ Rx(rpy[..., 0])
