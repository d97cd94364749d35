"""Homogeneous transformations (Siciliano 2.7) and the DH link transforms (2.8.2).

.. math::

    A_1^0 = \\begin{bmatrix} R_1^0 & o_1^0 \\\\ 0^T & 1 \\end{bmatrix}, \\qquad
    (A_1^0)^{-1} = \\begin{bmatrix} R_1^{0T} & -R_1^{0T} o_1^0 \\\\ 0^T & 1 \\end{bmatrix}

Standard DH: ``A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)``; modified DH (Craig):
``A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d)``. All batched over leading axes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.rotations import Rx, Rz, rpy_matrix


def homogeneous(R: ArrayLike, p: ArrayLike) -> NDArray:
    """Build T = [[R, p], [0, 1]] from R (..., 3, 3) and p (..., 3); shape (..., 4, 4)."""
    R = as_batch("R", R, (3, 3), complex_ok=True)
    p = as_batch("p", p, (3,), complex_ok=True)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros(shape + (4, 4), dtype=np.result_type(R, p))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def inverse(T: ArrayLike) -> NDArray:
    """Inverse of a homogeneous transform without a general matrix inverse (A^-1 != A^T)."""
    T = as_batch("T", T, (4, 4), complex_ok=True)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return homogeneous(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def rot4(R: NDArray) -> NDArray:
    """Pure rotation as a homogeneous transform."""
    return homogeneous(R, np.zeros(R.shape[:-2] + (3,), dtype=R.dtype))


def trans(p: ArrayLike) -> NDArray:
    """Pure translation as a homogeneous transform."""
    p = as_batch("p", p, (3,), complex_ok=True)
    return homogeneous(np.broadcast_to(np.eye(3), p.shape[:-1] + (3, 3)), p)


def Tz(d: ArrayLike) -> NDArray:
    """Translation by d along z; shape (..., 4, 4)."""
    d = np.asarray(d)
    z = np.zeros_like(d)
    return trans(np.stack([z, z, d], axis=-1))


def Tx(a: ArrayLike) -> NDArray:
    """Translation by a along x; shape (..., 4, 4)."""
    a = np.asarray(a)
    z = np.zeros_like(a)
    return trans(np.stack([a, z, z], axis=-1))


def dh_transform(a: ArrayLike, alpha: ArrayLike, d: ArrayLike, theta: ArrayLike) -> NDArray:
    """Standard DH link transform A_i^{i-1} = Rz(theta) Tz(d) Tx(a) Rx(alpha) (seed, DH).

    Closed form (seed): [[c_t, -s_t c_a, s_t s_a, a c_t], [s_t, c_t c_a, -c_t s_a, a s_t],
    [0, s_a, c_a, d], [0, 0, 0, 1]].
    """
    return rot4(Rz(theta)) @ Tz(d) @ Tx(a) @ rot4(Rx(alpha))


def mdh_transform(a: ArrayLike, alpha: ArrayLike, d: ArrayLike, theta: ArrayLike) -> NDArray:
    """Modified DH (Craig) link transform Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)."""
    return rot4(Rx(alpha)) @ Tx(a) @ rot4(Rz(theta)) @ Tz(d)


def xyz_rpy(xyz: ArrayLike, rpy: ArrayLike) -> NDArray:
    """Transform of a URDF ``<origin xyz rpy>`` (or a robot file's base/tool)."""
    return homogeneous(rpy_matrix(rpy), xyz)


def joint_motion(kind: str, q: ArrayLike) -> NDArray:
    """Motion of a joint about/along its local z axis: Rz(q) (revolute) or Tz(q) (prismatic)."""
    if kind == "revolute":
        return rot4(Rz(q))
    return Tz(q)
