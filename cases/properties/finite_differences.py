"""Central finite differences with a Richardson error estimate, and the rotation log for
differences of orientations (independent checks of the engines' derivatives).

.. math::

    D_h = \\frac{f(x + h v) - f(x - h v)}{2h} = \\frac{\\partial f}{\\partial x} v + c h^2 + O(h^4),
    \\qquad |D_h - D_{2h}| \\approx 3 |c| h^2

Orientation: R(q + h e_k) R(q - h e_k)^T = exp(S(omega_k) 2h) + O(h^3) with omega_k the k-th
column of J_O (base axes), so omega_k ~ log(R_+ R_-^T) / (2h) (Siciliano 3.1, 2.4).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray


def central_difference(f: Callable[[NDArray], NDArray], x: NDArray, v: NDArray, h: float) -> tuple[NDArray, NDArray]:
    """(D_h, |D_h - D_2h|): derivative of ``f`` at ``x`` along ``v`` and its error estimate."""
    fp, fm = np.asarray(f(x + h * v), dtype=float), np.asarray(f(x - h * v), dtype=float)
    f2p, f2m = np.asarray(f(x + 2 * h * v), dtype=float), np.asarray(f(x - 2 * h * v), dtype=float)
    d1 = (fp - fm) / (2 * h)
    d2 = (f2p - f2m) / (4 * h)
    return d1, np.abs(d1 - d2)


def rotation_log(R: NDArray) -> NDArray:
    """theta r (3,) of a rotation matrix with angle theta < pi/2 (accurate for small angles).

    From the skew part: (R - R^T)/2 = sin(theta) S(r), cos(theta) = (tr R - 1)/2.
    """
    w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = float(np.linalg.norm(w))
    c = 0.5 * (float(np.trace(R)) - 1.0)
    if s == 0.0:
        return w
    return w * (math.atan2(s, c) / s)


def fk_jacobian(fk: Callable[[NDArray], NDArray], q: NDArray, h: float) -> tuple[NDArray, NDArray]:
    """(J_fd, error estimate), both (6, n): columns [dp/dq_k; omega_k] by central differences of ``fk``."""
    n = q.shape[0]
    J = np.zeros((6, n))
    err = np.zeros((6, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        cols = []
        for step in (h, 2 * h):
            Tp, Tm = np.asarray(fk(q + step * e), dtype=float), np.asarray(fk(q - step * e), dtype=float)
            dp = (Tp[:3, 3] - Tm[:3, 3]) / (2 * step)
            w = rotation_log(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * step)
            cols.append(np.concatenate([dp, w]))
        J[:, k] = cols[0]
        err[:, k] = np.abs(cols[0] - cols[1])
    return J, err


def gradient(f: Callable[[NDArray], float], q: NDArray, h: float) -> tuple[NDArray, NDArray]:
    """(grad f, error estimate), both (n,): central differences of a scalar function."""
    n = q.shape[0]
    g = np.zeros(n)
    err = np.zeros(n)
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        d, de = central_difference(lambda x: np.asarray(f(x), dtype=float), q, e, h)
        g[k], err[k] = float(d), float(de)
    return g, err
