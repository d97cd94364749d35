"""Unit quaternions Q = {eta, eps}, scalar first (Siciliano 2.6; seed "Unit quaternion").

.. math::

    \\eta = \\cos\\frac{\\vartheta}{2}, \\quad \\epsilon = \\sin\\frac{\\vartheta}{2} r, \\quad
    \\eta^2 + \\epsilon^T \\epsilon = 1, \\qquad
    Q_1 * Q_2 = \\{\\eta_1\\eta_2 - \\epsilon_1^T\\epsilon_2,\\;
    \\eta_1\\epsilon_2 + \\eta_2\\epsilon_1 + \\epsilon_1 \\times \\epsilon_2\\}

Arrays have shape (..., 4) = (eta, eps_x, eps_y, eps_z); every function is batched over
leading axes. Q and -Q describe the same rotation; :func:`matrix_to_quat` returns the one
with eta >= 0 (the seed's choice).

Extraction: the seed's eps_i = sgn(.) sqrt(.)/2 formula loses precision when a radicand
is small (each sqrt of a difference of entries near cancellation) and has no usable sign
at vartheta = pi, where r32 - r23 etc. vanish. :func:`matrix_to_quat` uses Shepperd's
method (1978): of 4 eta^2 = 1 + tr R and 4 eps_i^2 = 1 + 2 r_ii - tr R it takes the
largest, which is >= 1/4 of their sum 4, computes that component by its square root and
the other three from the off-diagonal sums and differences divided by it, e.g. for eps_x:
eta = (r32 - r23)/(4 eps_x), eps_y = (r12 + r21)/(4 eps_x), eps_z = (r13 + r31)/(4 eps_x).
Every component is then accurate to rounding error relative to 1 at any angle.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.errors import RobocheckError

#: Allowed deviation | ||v|| - 1 | of an argument that must be a unit vector or quaternion.
UNIT_TOL = 1e-9


def _join(h: NDArray, e: NDArray) -> NDArray:
    """Concatenate scalar part (..., 1) and vector part (..., 3), broadcasting leading axes only."""
    lead = np.broadcast_shapes(h.shape[:-1], e.shape[:-1])
    return np.concatenate([np.broadcast_to(h, (*lead, 1)), np.broadcast_to(e, (*lead, 3))], axis=-1)


class NotUnitError(RobocheckError, ValueError):
    """An argument that must have unit norm (axis r, quaternion Q) does not."""


def check_unit(name: str, v: NDArray) -> None:
    """Raise :class:`NotUnitError` naming ``name`` if any ||v[..., :]|| differs from 1 by > UNIT_TOL."""
    norm = np.linalg.norm(v, axis=-1)
    bad = ~(np.abs(norm - 1.0) <= UNIT_TOL)  # NaN counts as bad
    if np.any(bad):
        first = np.asarray(norm)[bad].ravel()[0]
        raise NotUnitError(f"{name}: expected unit norm (within {UNIT_TOL:g}), got norm {first!r}")


def quat_to_matrix(Q: ArrayLike) -> NDArray:
    """Rotation matrix R(eta, eps) of a unit quaternion (book 2.33; seed).

    R = [[2(eta^2 + ex^2) - 1, 2(ex ey - eta ez), 2(ex ez + eta ey)],
    [2(ex ey + eta ez), 2(eta^2 + ey^2) - 1, 2(ey ez - eta ex)],
    [2(ex ez - eta ey), 2(ey ez + eta ex), 2(eta^2 + ez^2) - 1]].
    ``Q`` (..., 4) unit (raises :class:`NotUnitError` otherwise); returns (..., 3, 3).
    """
    Q = as_batch("Q", Q, (4,))
    check_unit("Q", Q)
    h, x, y, z = Q[..., 0], Q[..., 1], Q[..., 2], Q[..., 3]
    rows = [
        [2 * (h * h + x * x) - 1, 2 * (x * y - h * z), 2 * (x * z + h * y)],
        [2 * (x * y + h * z), 2 * (h * h + y * y) - 1, 2 * (y * z - h * x)],
        [2 * (x * z - h * y), 2 * (y * z + h * x), 2 * (h * h + z * z) - 1],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def matrix_to_quat(R: ArrayLike) -> NDArray:
    """Unit quaternion of a rotation matrix by Shepperd's method, normalised to eta >= 0.

    Solves the seed's inverse problem (eta = sqrt(1 + tr R)/2, eps from the skew part)
    robustly; see the module docstring. The result is divided by its norm (so a slightly
    non-orthonormal R still gives a unit Q) and its sign chosen so that eta >= 0. At
    vartheta = pi exactly (eta = 0) the sign is such that the component of largest
    magnitude (largest r_ii) is positive. ``R`` (..., 3, 3), assumed a rotation matrix;
    returns (..., 4).
    """
    R = as_batch("R", R, (3, 3))
    r = lambda i, j: R[..., i - 1, j - 1]  # noqa: E731 - book indices r_ij
    tr = r(1, 1) + r(2, 2) + r(3, 3)
    # 4 eta^2, 4 eps_x^2, 4 eps_y^2, 4 eps_z^2
    d = np.stack([1 + tr, 1 + 2 * r(1, 1) - tr, 1 + 2 * r(2, 2) - tr, 1 + 2 * r(3, 3) - tr], axis=-1)
    k = np.argmax(d, axis=-1)
    w = 0.5 * np.sqrt(np.take_along_axis(d, k[..., None], axis=-1)[..., 0])  # pivot component
    f = 0.25 / w
    a32, a13, a21 = r(3, 2) - r(2, 3), r(1, 3) - r(3, 1), r(2, 1) - r(1, 2)
    s12, s13, s23 = r(1, 2) + r(2, 1), r(1, 3) + r(3, 1), r(2, 3) + r(3, 2)
    cand = np.stack(
        [
            np.stack([w, a32 * f, a13 * f, a21 * f], axis=-1),  # eta pivot
            np.stack([a32 * f, w, s12 * f, s13 * f], axis=-1),  # eps_x pivot
            np.stack([a13 * f, s12 * f, w, s23 * f], axis=-1),  # eps_y pivot
            np.stack([a21 * f, s13 * f, s23 * f, w], axis=-1),  # eps_z pivot
        ],
        axis=-2,
    )
    Q = np.take_along_axis(cand, k[..., None, None], axis=-2)[..., 0, :]
    Q = Q / np.linalg.norm(Q, axis=-1, keepdims=True)
    Q = np.where(Q[..., :1] < 0.0, -Q, Q)
    Q[..., 0] += 0.0  # -0.0 -> +0.0
    return Q


def quat_product(Q1: ArrayLike, Q2: ArrayLike) -> NDArray:
    """Quaternion product Q1 * Q2 = {eta1 eta2 - eps1^T eps2, eta1 eps2 + eta2 eps1 + eps1 x eps2}.

    Seed "Unit quaternion"; R(Q1 * Q2) = R(Q1) R(Q2). ``Q1``, ``Q2`` (..., 4), broadcast;
    returns (..., 4). No normalisation, no sign change.
    """
    Q1 = as_batch("Q1", Q1, (4,))
    Q2 = as_batch("Q2", Q2, (4,))
    h1, e1, h2, e2 = Q1[..., :1], Q1[..., 1:], Q2[..., :1], Q2[..., 1:]
    h = h1 * h2 - np.sum(e1 * e2, axis=-1, keepdims=True)
    e = h1 * e2 + h2 * e1 + np.cross(e1, e2)
    return _join(h, e)


def quat_inverse(Q: ArrayLike) -> NDArray:
    """Inverse of a unit quaternion, Q^-1 = {eta, -eps}: the quaternion of R^T (seed). (..., 4)."""
    Q = as_batch("Q", Q, (4,))
    return np.concatenate([Q[..., :1], -Q[..., 1:]], axis=-1)


def quat_from_axis_angle(theta: ArrayLike, r: ArrayLike) -> NDArray:
    """Q = {cos(theta/2), sin(theta/2) r} (book 2.30-2.31); theta (...) rad, r (..., 3) unit.

    Raises :class:`NotUnitError` naming ``r`` if r is not unit. Returns (..., 4); eta < 0
    for theta outside [-pi, pi] (not renormalised: Q and -Q are the same rotation).
    """
    theta = np.asarray(as_batch("theta", theta, ()))
    r = as_batch("r", r, (3,))
    check_unit("r", r)
    h = np.cos(0.5 * theta)[..., None]
    e = np.sin(0.5 * theta)[..., None] * r
    return _join(h, e)


def quat_to_axis_angle(Q: ArrayLike) -> tuple[NDArray, NDArray]:
    """Axis-angle (theta, r) of a unit quaternion, theta in [0, pi] (book 2.2-2.6 relations).

    Q is first taken with eta >= 0 (Q and -Q are the same rotation), then
    theta = 2 Atan2(||eps||, eta) (accurate at every angle, unlike acos(eta)) and
    r = eps / ||eps||. Conventions: theta = 0 (eps = 0) gives r = (0, 0, 1); theta = pi
    (eta = 0) keeps the sign of eps as given (R(pi, r) = R(pi, -r)). ``Q`` (..., 4) unit
    (raises :class:`NotUnitError`); returns theta (...) and r (..., 3).
    """
    Q = as_batch("Q", Q, (4,))
    check_unit("Q", Q)
    Q = np.where(Q[..., :1] < 0.0, -Q, Q)
    e = Q[..., 1:]
    n = np.linalg.norm(e, axis=-1)
    theta = 2.0 * np.arctan2(n, Q[..., 0])
    zero = n == 0.0
    r = np.where(zero[..., None], np.array([0.0, 0.0, 1.0]), e / np.where(zero, 1.0, n)[..., None])
    return theta, r


def quat_error(Qd: ArrayLike, Qe: ArrayLike) -> NDArray:
    """Orientation error e_O = Delta eps = eta_e eps_d - eta_d eps_e - S(eps_d) eps_e (seed, CLIK).

    The vector part of Delta Q = Q_d * Q_e^-1 (book 3.91); zero iff R_d = R_e. For
    Delta Q = {cos(theta/2), sin(theta/2) r} (the axis-angle of R_d R_e^T) it is
    sin(theta/2) r. ``Qd``, ``Qe`` (..., 4), broadcast; returns (..., 3).
    """
    Qd = as_batch("Qd", Qd, (4,))
    Qe = as_batch("Qe", Qe, (4,))
    hd, ed, he, ee = Qd[..., :1], Qd[..., 1:], Qe[..., :1], Qe[..., 1:]
    return he * ed - hd * ee - np.cross(ed, ee)
