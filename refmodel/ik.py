"""Closed-form inverse kinematics of the seed's structures (Siciliano 2.12).

Structures (standard DH, seed tables; theta_i is the joint variable):

- three-link planar arm (2.12.1): rows (a_i, 0, 0), i = 1, 2, 3;
- anthropomorphic arm (2.12.4): rows (0, pi/2, 0), (a_2, 0, 0), (a_3, 0, 0);
- spherical wrist (2.12.5): rows (0, -pi/2, 0), (0, pi/2, 0), (0, 0, d_6);
- anthropomorphic arm with spherical wrist (2.9.7, 2.12.2): rows (0, pi/2, 0), (a_2, 0, 0),
  (0, pi/2, 0), (0, -pi/2, d_4), (0, pi/2, 0), (0, 0, d_6); its direct kinematics is the
  seed's p_6^0 = [a_2 c_1 c_2 + d_4 c_1 s_23 + d_6 (...), ...] (rows given as (a, alpha, d)).

Every solver returns *all* solutions stacked on the second-to-last axis, in a fixed order
documented per function, with joint angles in rad; angles computed with Atan2 lie in
(-pi, pi], sums/differences are wrapped to [-pi, pi). The arithmetic is vectorised numpy
over the leading axes of the target (no Python loop over the batch).

Tolerances (module constants, keyword arguments of each solver):

- :data:`REACH_TOL` = 1e-12: the cosine of the elbow angle (c_2, c_3) computed by the law of
  cosines may exceed 1 in magnitude by at most this much; such on-boundary targets are
  clamped to |c| = 1 (stretched or folded arm, the two elbow solutions coincide). Rounding
  of a target produced by FK at the boundary gives |c| - 1 of a few 1e-16 for lengths of
  comparable size; the margin also covers link-length ratios up to ~1e3. Beyond it,
  :class:`~refmodel.errors.UnreachableTarget` is raised, naming the target, the excess and
  whether it is too far (|p_W| > |l_1 + l_2|) or too close (|p_W| < |l_1 - l_2|).
- :data:`SINGULAR_TOL` = 1e-13: the wrist is treated as singular (s_5 = 0) when
  sqrt(r_13^2 + r_23^2) <= tol, and the shoulder (wrist point on z_0) when
  sqrt(p_Wx^2 + p_Wy^2) <= tol (|a_2| + |a_3|). There the solutions form a continuum and a
  convention picks one (see :func:`ik_spherical_wrist`, :func:`ik_anthropomorphic_arm`); the
  snap moves the reached pose by at most tol (rad, resp. relative length).
- :data:`ROTATION_TOL` = 1e-9: a target orientation must satisfy ||R^T R - I||_max <= tol and
  det R > 0, otherwise UnreachableTarget is raised (no joint vector reaches a non-rotation).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.errors import UnreachableTarget, check_finite
from refmodel.robot import Robot
from refmodel.transforms import inverse

REACH_TOL = 1e-12
SINGULAR_TOL = 1e-13
ROTATION_TOL = 1e-9
_MATCH_TOL = 1e-12  # for recognising DH parameters (0, +-pi/2) in solve()


def _wrap(theta: NDArray) -> NDArray:
    """Angle wrapped to [-pi, pi)."""
    return np.remainder(theta + np.pi, 2.0 * np.pi) - np.pi


def _length(name: str, value: ArrayLike) -> NDArray:
    """A link length argument: finite, nonzero (the closed forms divide by it)."""
    arr = as_batch(name, value, ())
    check_finite(name, arr)
    if np.any(arr == 0.0):
        raise ValueError(f"{name}: must be nonzero (the closed form divides by it), got {arr.tolist()}")
    return arr


def _target(name: str, value: ArrayLike, tail: tuple[int, ...]) -> NDArray:
    arr = as_batch(name, value, tail)
    check_finite(name, arr)
    return arr


def _index(mask: NDArray) -> tuple[int, ...]:
    return tuple(int(i) for i in np.argwhere(mask)[0])


def _law_of_cosines(
    r2: NDArray, l1: NDArray, l2: NDArray, tol: float, structure: str, cname: str,
    describe: Callable[[tuple[int, ...]], str],
) -> tuple[NDArray, NDArray]:
    """c = (r^2 - l1^2 - l2^2) / (2 l1 l2) and s = sqrt(1 - c^2) >= 0, with the reach check.

    ``describe(index)`` returns a text naming the target at a batch index.
    """
    c = (r2 - l1**2 - l2**2) / (2.0 * l1 * l2)
    bad = np.abs(c) > 1.0 + tol
    if np.any(bad):
        idx = _index(bad)
        ci = float(c[idx])
        r = float(np.sqrt(r2[idx]))
        L1, L2 = float(np.broadcast_to(l1, c.shape)[idx]), float(np.broadcast_to(l2, c.shape)[idx])
        if ci > 0:
            why = f"too far: |p_W| = {r:.6g} > |l1 + l2| = {abs(L1 + L2):.6g}"
        else:
            why = f"too close: |p_W| = {r:.6g} < |l1 - l2| = {abs(L1 - L2):.6g}"
        where = f" at batch index {idx}" if idx else ""
        raise UnreachableTarget(
            f"{structure}: target{where} {describe(idx)} is unreachable ({why}); "
            f"|{cname}| = {abs(ci):.6g} exceeds 1 by {abs(ci) - 1.0:.3g} (tolerance {tol:g}); "
            f"{int(bad.sum())} of {bad.size} targets unreachable"
        )
    c = np.clip(c, -1.0, 1.0)
    return c, np.sqrt(1.0 - c**2)


def _check_rotation(name: str, R: NDArray, structure: str) -> None:
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    bad = (err > ROTATION_TOL) | (np.linalg.det(R) <= 0.0)
    if np.any(bad):
        idx = _index(bad)
        where = f" at batch index {idx}" if idx else ""
        raise UnreachableTarget(
            f"{structure}: {name}{where} is not a rotation matrix (max |R^T R - I| = {float(err[idx]):.3g}, "
            f"det = {float(np.linalg.det(R[idx])):.6g}; tolerance {ROTATION_TOL:g})"
        )


# --------------------------------------------------------------------------- three-link planar arm


def ik_three_link_planar(
    a1: ArrayLike, a2: ArrayLike, a3: ArrayLike, p_x: ArrayLike, p_y: ArrayLike, phi: ArrayLike,
    *, tol: float = REACH_TOL,
) -> NDArray:
    """Both solutions of the three-link planar arm (Siciliano 2.12.1), shape (..., 2, 3).

    .. math::

        p_{Wx} = p_x - a_3 c_\\phi, \\quad p_{Wy} = p_y - a_3 s_\\phi, \\quad
        c_2 = \\frac{p_{Wx}^2 + p_{Wy}^2 - a_1^2 - a_2^2}{2 a_1 a_2}, \\quad
        s_2 = \\pm\\sqrt{1 - c_2^2}, \\quad \\vartheta_2 = \\mathrm{Atan2}(s_2, c_2)

        \\vartheta_1 = \\mathrm{Atan2}\\big((a_1 + a_2 c_2) p_{Wy} - a_2 s_2 p_{Wx},\\,
        (a_1 + a_2 c_2) p_{Wx} + a_2 s_2 p_{Wy}\\big), \\quad
        \\vartheta_3 = \\phi - \\vartheta_1 - \\vartheta_2

    The target is the end-effector position (p_x, p_y) (m) and orientation phi = theta_1 +
    theta_2 + theta_3 (rad) in the plane; all arguments broadcast together (link lengths a_i
    in m, a_1, a_2 nonzero). Row 0 is the solution with s_2 >= 0, row 1 with s_2 <= 0; they
    coincide on the workspace boundary (|c_2| = 1). When p_W = 0 (a_1 = a_2, c_2 = -1)
    theta_1 is arbitrary and Atan2(0, 0) = 0 is returned.

    Raises :class:`~refmodel.errors.UnreachableTarget` when |c_2| > 1 + ``tol``.
    """
    a1, a2 = _length("a1", a1), _length("a2", a2)
    a3 = _target("a3", a3, ())
    p_x, p_y, phi = _target("p_x", p_x, ()), _target("p_y", p_y, ()), _target("phi", phi, ())
    a1, a2, a3, p_x, p_y, phi = np.broadcast_arrays(a1, a2, a3, p_x, p_y, phi)
    pWx = p_x - a3 * np.cos(phi)
    pWy = p_y - a3 * np.sin(phi)

    def describe(i: tuple[int, ...]) -> str:
        return (f"(p_x, p_y, phi) = ({float(p_x[i]):.6g}, {float(p_y[i]):.6g}, {float(cast(NDArray, phi)[i]):.6g}), "
                f"wrist point p_W = ({float(pWx[i]):.6g}, {float(pWy[i]):.6g})")

    c2, s2 = _law_of_cosines(pWx**2 + pWy**2, a1, a2, tol, "three-link planar arm", "c2", describe)
    s2 = np.stack([s2, -s2], axis=-1)  # (..., 2)
    c2, pWx, pWy, a1, a2, phi = (x[..., None] for x in (c2, pWx, pWy, a1, a2, phi))
    theta2 = np.arctan2(s2, c2)
    k = a1 + a2 * c2
    theta1 = np.arctan2(k * pWy - a2 * s2 * pWx, k * pWx + a2 * s2 * pWy)
    theta3 = _wrap(phi - theta1 - theta2)
    return np.stack([theta1, theta2, theta3], axis=-1)


# --------------------------------------------------------------------------- anthropomorphic arm


def _arm_position(a2: NDArray, a3: NDArray, pW: NDArray, tol: float, structure: str, what: str) -> NDArray:
    """The four (theta_1, theta_2, theta_3) of the anthropomorphic arm for wrist point pW (..., 3)."""
    a2, a3 = np.broadcast_arrays(a2, a3)
    shape = np.broadcast_shapes(a2.shape, pW.shape[:-1])
    pW = np.broadcast_to(pW, (*shape, 3))
    a2, a3 = np.broadcast_to(a2, shape), np.broadcast_to(a3, shape)
    pWx, pWy, pWz = pW[..., 0], pW[..., 1], pW[..., 2]

    def describe(i: tuple[int, ...]) -> str:
        return f"{what} = ({float(pWx[i]):.6g}, {float(pWy[i]):.6g}, {float(pWz[i]):.6g})"

    c3, s3 = _law_of_cosines(pWx**2 + pWy**2 + pWz**2, a2, a3, tol, structure, "c3", describe)
    rho = np.hypot(pWx, pWy)
    theta1 = np.where(rho <= SINGULAR_TOL * (np.abs(a2) + np.abs(a3)), 0.0, np.arctan2(pWy, pWx))
    # Solution order (sigma_1, sigma_3): (+, +), (+, -), (-, +), (-, -).
    sigma1 = np.array([1.0, 1.0, -1.0, -1.0])
    sigma3 = np.array([1.0, -1.0, 1.0, -1.0])
    th1 = np.where(sigma1 > 0, theta1[..., None], _wrap(theta1[..., None] + np.pi))
    r = sigma1 * rho[..., None]
    s3k = sigma3 * s3[..., None]
    c3, pWz, a2, a3 = (x[..., None] for x in (c3, pWz, a2, a3))
    k = a2 + a3 * c3
    th2 = np.arctan2(k * pWz - a3 * s3k * r, k * r + a3 * s3k * pWz)
    th3 = np.arctan2(s3k, np.broadcast_to(c3, s3k.shape))
    return np.stack([th1, th2, th3], axis=-1)


def ik_anthropomorphic_arm(a2: ArrayLike, a3: ArrayLike, p: ArrayLike, *, tol: float = REACH_TOL) -> NDArray:
    """All four solutions of the anthropomorphic arm (Siciliano 2.12.4), shape (..., 4, 3).

    DH table of the seed: (a, alpha, d) = (0, pi/2, 0), (a_2, 0, 0), (a_3, 0, 0), so
    p_W = [c_1 (a_2 c_2 + a_3 c_23), s_1 (a_2 c_2 + a_3 c_23), a_2 s_2 + a_3 s_23]. With
    sigma_1, sigma_3 in {+1, -1}:

    .. math::

        c_3 = \\frac{p_{Wx}^2 + p_{Wy}^2 + p_{Wz}^2 - a_2^2 - a_3^2}{2 a_2 a_3}, \\quad
        s_3 = \\sigma_3 \\sqrt{1 - c_3^2}, \\quad \\vartheta_3 = \\mathrm{Atan2}(s_3, c_3)

        \\vartheta_1 = \\mathrm{Atan2}(\\sigma_1 p_{Wy}, \\sigma_1 p_{Wx}), \\quad
        r = \\sigma_1 \\sqrt{p_{Wx}^2 + p_{Wy}^2}

        \\vartheta_2 = \\mathrm{Atan2}\\big((a_2 + a_3 c_3) p_{Wz} - a_3 s_3 r,\\,
        (a_2 + a_3 c_3) r + a_3 s_3 p_{Wz}\\big)

    ``p`` (..., 3) is the position p_W of the end of link 3 (m); a_2, a_3 nonzero (m). Rows in
    the order (sigma_1, sigma_3) = (+, +), (+, -), (-, +), (-, -): sigma_1 = +1 is the
    shoulder facing the target, sigma_1 = -1 the shoulder turned by pi and bent over
    backwards; the elbow is *up* for (+, -) and (-, +), *down* for (+, +) and (-, -) (for
    positive a_2, a_3). Pairs coincide on the workspace boundary (s_3 = 0). On the shoulder
    singularity (p_W on z_0, sqrt(p_Wx^2 + p_Wy^2) <= SINGULAR_TOL (|a_2| + |a_3|)) theta_1 is
    arbitrary; the convention is theta_1 = 0 for sigma_1 = +1 and -pi for sigma_1 = -1. If
    moreover a_2 + a_3 c_3 = 0 (p_W = 0, only for |a_2| = |a_3|) theta_2 is arbitrary and
    Atan2(0, 0) = 0 is returned.

    Raises :class:`~refmodel.errors.UnreachableTarget` when |c_3| > 1 + ``tol``.
    """
    a2, a3 = _length("a2", a2), _length("a3", a3)
    p = _target("p", p, (3,))
    return _arm_position(a2, a3, p, tol, "anthropomorphic arm", "p_W")


# --------------------------------------------------------------------------- spherical wrist


def wrist_singular(R: ArrayLike, *, tol: float = SINGULAR_TOL) -> NDArray:
    """True where R_6^3 (..., 3, 3) is a wrist singularity, s_5 = sqrt(r_13^2 + r_23^2) <= tol."""
    R = _target("R", R, (3, 3))
    return np.hypot(R[..., 0, 2], R[..., 1, 2]) <= tol


def _wrist(R: NDArray, tol: float) -> NDArray:
    r13, r23, r33 = R[..., 0, 2], R[..., 1, 2], R[..., 2, 2]
    r11, r21, r31 = R[..., 0, 0], R[..., 1, 0], R[..., 2, 0]
    s5 = np.hypot(r13, r23)
    singular = (s5 <= tol)[..., None]
    sigma = np.array([1.0, -1.0])
    th4 = np.arctan2(sigma * r23[..., None], sigma * r13[..., None])
    th5 = np.arctan2(sigma * s5[..., None], r33[..., None])
    th4 = np.where(singular, 0.0, th4)
    th5 = np.where(singular, np.where(r33[..., None] >= 0.0, 0.0, np.pi), th5)
    c4, s4, c5, s5k = np.cos(th4), np.sin(th4), np.cos(th5), np.sin(th5)
    n = [x[..., None] for x in (r11, r21, r31)]
    # theta_6 from R_6^5 = (R_5^3)^T R_6^3 = Rz(theta_6): x_5 . n and y_5 . n, with
    # x_5 = [c4 c5, s4 c5, -s5], y_5 = [-s4, c4, 0] the first two columns of R_5^3.
    th6 = np.arctan2(-s4 * n[0] + c4 * n[1], c4 * c5 * n[0] + s4 * c5 * n[1] - s5k * n[2])
    return np.stack([th4, th5, th6], axis=-1)


def ik_spherical_wrist(R: ArrayLike, *, tol: float = SINGULAR_TOL) -> NDArray:
    """Both solutions (theta_4, theta_5, theta_6) of the spherical wrist (Siciliano 2.12.5).

    ``R`` (..., 3, 3) is R_6^3; result shape (..., 2, 3), rad. Seed's T_6^3 gives ZYZ Euler
    angles, R_6^3 = [[c4 c5 c6 - s4 s6, ., c4 s5], [s4 c5 c6 + c4 s6, ., s4 s5], [-s5 c6,
    s5 s6, c5]]:

    .. math::

        \\vartheta_4 = \\mathrm{Atan2}(\\sigma r_{23}, \\sigma r_{13}), \\quad
        \\vartheta_5 = \\mathrm{Atan2}\\big(\\sigma \\sqrt{r_{13}^2 + r_{23}^2}, r_{33}\\big), \\quad
        \\vartheta_6 = \\mathrm{Atan2}(\\sigma r_{32}, -\\sigma r_{31})

    with sigma = +1 (row 0, theta_5 in (0, pi)) and sigma = -1 (row 1, theta_5 in (-pi, 0)).
    theta_6 is computed from the equivalent R_6^5 = R_5^{3T}(theta_4, theta_5) R_6^3 =
    Rz(theta_6), i.e. Atan2(y_5 . n, x_5 . n), which equals the seed's formula in exact
    arithmetic but stays accurate near s_5 = 0.

    Singular case s_5 = sqrt(r_13^2 + r_23^2) <= ``tol``: only theta_4 + theta_6 (c_5 = 1) or
    theta_6 - theta_4 (c_5 = -1) is determined. Convention: theta_4 = 0, theta_5 = 0 if
    r_33 >= 0 else pi, theta_6 = Atan2(r_21, r_22) takes the whole sum (difference); both
    rows are then identical. Detect this case with :func:`wrist_singular`.
    """
    R = _target("R", R, (3, 3))
    _check_rotation("R", R, "spherical wrist")
    return _wrist(R, tol)


# --------------------------------------------------------------------------- arm with spherical wrist


def R_30_arm_with_wrist(theta1: NDArray, theta2: NDArray, theta3: NDArray) -> NDArray:
    """R_3^0 of the anthropomorphic arm with spherical wrist (rows 1-3 of its DH table).

    R_3^0 = [[c1 c23, s1, c1 s23], [s1 c23, -c1, s1 s23], [s23, 0, -c23]], shape (..., 3, 3).
    """
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c23, s23 = np.cos(theta2 + theta3), np.sin(theta2 + theta3)
    z = np.zeros_like(c1)
    return np.stack(
        [np.stack([c1 * c23, s1, c1 * s23], -1),
         np.stack([s1 * c23, -c1, s1 * s23], -1),
         np.stack([s23, z, -c23], -1)],
        axis=-2,
    )


def ik_anthropomorphic_arm_with_wrist(
    a2: ArrayLike, d4: ArrayLike, d6: ArrayLike, T: ArrayLike,
    *, tol: float = REACH_TOL, wrist_tol: float = SINGULAR_TOL,
) -> NDArray:
    """All eight solutions of the anthropomorphic arm with spherical wrist, shape (..., 8, 6).

    Seed's slide "Manipulators with spherical wrist" (Siciliano 2.12.2):

    .. math::

        p_W = p_e - d_6 a_e, \\qquad R_6^3 = R_3^{0T} R

    ``T`` (..., 4, 4) is T_6^0 (m, rotation); a_2, d_4 nonzero, d_6 any (m). The wrist point
    p_W = [c_1 (a_2 c_2 + d_4 s_23), s_1 (a_2 c_2 + d_4 s_23), a_2 s_2 - d_4 c_23] is that
    of the anthropomorphic arm with a_3 = d_4 and theta_3' = theta_3 - pi/2, so
    theta_1..3 come from :func:`ik_anthropomorphic_arm` (its four rows, same order) with
    theta_3 = theta_3' + pi/2; then R_3^0 (:func:`R_30_arm_with_wrist`), R_6^3 = R_3^{0T} R
    and the two wrist solutions of :func:`ik_spherical_wrist` (its convention at s_5 = 0).
    Row 2 i + j combines arm solution i (0..3) with wrist solution j (0, 1).

    Raises :class:`~refmodel.errors.UnreachableTarget` when the wrist point is out of reach
    (|c_3| > 1 + ``tol``) or the rotation part of T is not a rotation matrix.
    """
    a2, d4 = _length("a2", a2), _length("d4", d4)
    d6 = _target("d6", d6, ())
    T = _target("T", T, (4, 4))
    R, p = T[..., :3, :3], T[..., :3, 3]
    structure = "anthropomorphic arm with spherical wrist"
    _check_rotation("rotation part of T", R, structure)
    pW = p - d6[..., None] * R[..., :, 2]
    arm = _arm_position(a2, d4, pW, tol, structure, "wrist point p_W = p_e - d6 a_e")  # (..., 4, 3)
    th1, th2 = arm[..., 0], arm[..., 1]
    th3 = _wrap(arm[..., 2] + np.pi / 2)
    R30 = R_30_arm_with_wrist(th1, th2, th3)  # (..., 4, 3, 3)
    R63 = np.swapaxes(R30, -1, -2) @ R[..., None, :, :]
    wrist = _wrist(R63, wrist_tol)  # (..., 4, 2, 3)
    arm3 = np.stack([th1, th2, th3], axis=-1)
    q = np.concatenate([np.broadcast_to(arm3[..., None, :], wrist.shape), wrist], axis=-1)
    return q.reshape((*q.shape[:-3], 8, 6))


# --------------------------------------------------------------------------- dispatcher


@dataclass(frozen=True)
class Structure:
    """A kinematic structure recognised from a DH table, with its closed-form parameters.

    ``name`` is one of "three_link_planar", "anthropomorphic_arm", "spherical_wrist",
    "anthropomorphic_arm_with_wrist"; ``params`` the lengths the solver takes (m);
    ``k`` the number of solutions returned; ``uses`` the components of the target used.
    """

    name: str
    params: dict[str, float]
    k: int
    uses: str


def _angle_is(x: float, value: float) -> bool:
    return abs(float(_wrap(np.asarray(x - value)))) <= _MATCH_TOL


def _zero(x: float) -> bool:
    return abs(x) <= _MATCH_TOL


def identify_structure(robot: Robot) -> Structure:
    """Recognise which closed form applies to a DH robot (see the module docstring).

    Matching is on the DH table (a, alpha, d; the constant theta offsets are allowed and
    subtracted by :func:`solve`), all joints revolute, alpha compared modulo 2 pi to 1e-12.
    Raises NotImplementedError naming the robot and the reason otherwise.
    """
    if robot.convention != "dh" or robot.dh is None:
        raise NotImplementedError(
            f"robot {robot.name!r}: closed-form IK needs a standard DH table (convention 'dh'), "
            f"got convention {robot.convention!r}"
        )
    rows = robot.dh
    if any(r.joint != "revolute" for r in rows):
        raise NotImplementedError(
            f"robot {robot.name!r}: closed-form IK is implemented for revolute joints only"
        )
    geo = [(r.a, r.alpha, r.d) for r in rows]
    if len(rows) == 3:
        if all(_angle_is(al, 0.0) and _zero(d) for _, al, d in geo) and not _zero(geo[0][0]) \
                and not _zero(geo[1][0]):
            return Structure("three_link_planar", {"a1": geo[0][0], "a2": geo[1][0], "a3": geo[2][0]}, 2,
                             "p_x, p_y and phi = Atan2(r_21, r_11) of T_3^0")
        if (_zero(geo[0][0]) and _angle_is(geo[0][1], np.pi / 2) and _zero(geo[0][2])
                and all(not _zero(a) and _angle_is(al, 0.0) and _zero(d) for a, al, d in geo[1:])):
            return Structure("anthropomorphic_arm", {"a2": geo[1][0], "a3": geo[2][0]}, 4,
                             "position of T_3^0")
        if (all(_zero(a) for a, _, _ in geo) and _zero(geo[0][2]) and _zero(geo[1][2])
                and _angle_is(geo[0][1], -np.pi / 2) and _angle_is(geo[1][1], np.pi / 2)
                and _angle_is(geo[2][1], 0.0)):
            return Structure("spherical_wrist", {"d6": geo[2][2]}, 2, "rotation of T_6^3")
    if len(rows) == 6:
        want = [(0, np.pi / 2, 0), (None, 0, 0), (0, np.pi / 2, 0), (0, -np.pi / 2, None),
                (0, np.pi / 2, 0), (0, 0, None)]
        ok = all(
            (wa is None or _zero(a - wa)) and _angle_is(al, wal) and (wd is None or _zero(d - wd))
            for (a, al, d), (wa, wal, wd) in zip(geo, want, strict=True)
        )
        if ok and not _zero(geo[1][0]) and not _zero(geo[3][2]):
            return Structure("anthropomorphic_arm_with_wrist",
                             {"a2": geo[1][0], "d4": geo[3][2], "d6": geo[5][2]}, 8, "whole pose T_6^0")
    raise NotImplementedError(
        f"robot {robot.name!r}: no closed-form inverse kinematics for this DH table "
        f"(a, alpha, d) = {[tuple(round(float(x), 6) for x in g) for g in geo]}; implemented: three-link "
        "planar arm, anthropomorphic arm, spherical wrist, anthropomorphic arm with spherical wrist "
        "(Siciliano 2.12)"
    )


def solve(robot: Robot, T: ArrayLike, *, tol: float = REACH_TOL) -> NDArray:
    """All closed-form IK solutions q of a recognised DH robot, shape (..., k, n) (rad).

    ``T`` (..., 4, 4) is the desired end-effector pose T_e^b in base axes, as returned by
    :func:`refmodel.kinematics.fk`. Base and tool are removed first, T_n^0 = (T_0^b)^-1 T
    (T_e^n)^-1, then the structure's closed form (see :func:`identify_structure`) is applied
    to the components it controls; the others are *not* checked (the 3-DOF structures
    cannot reach arbitrary poses): the planar arm uses p_x, p_y and phi = Atan2(r_21, r_11),
    the anthropomorphic arm the position, the wrist the rotation, the 6-DOF arm everything.
    For a 3-DOF structure with a tool offset the target's orientation is thus needed to
    remove the tool. Joint variables are q_i = theta_i - theta_offset_i, wrapped to
    [-pi, pi); k = 2, 4, 2, 8 with duplicates at singular or boundary targets.

    Raises NotImplementedError for other structures and
    :class:`~refmodel.errors.UnreachableTarget` for targets out of reach.
    """
    st = identify_structure(robot)
    T = _target("T", T, (4, 4))
    Tn = inverse(robot.base) @ T @ inverse(robot.tool)
    P = st.params
    if st.name == "three_link_planar":
        theta = ik_three_link_planar(P["a1"], P["a2"], P["a3"], Tn[..., 0, 3], Tn[..., 1, 3],
                                     np.arctan2(Tn[..., 1, 0], Tn[..., 0, 0]), tol=tol)
    elif st.name == "anthropomorphic_arm":
        theta = ik_anthropomorphic_arm(P["a2"], P["a3"], Tn[..., :3, 3], tol=tol)
    elif st.name == "spherical_wrist":
        theta = ik_spherical_wrist(Tn[..., :3, :3])
    else:
        theta = ik_anthropomorphic_arm_with_wrist(P["a2"], P["d4"], P["d6"], Tn, tol=tol)
    assert robot.dh is not None  # identify_structure rejects robots without a DH table
    offsets = np.array([r.theta for r in robot.dh])
    return _wrap(theta - offsets)


def controlled_residual(robot: Robot, q: ArrayLike, T: ArrayLike) -> NDArray:
    """Max-abs residual of FK(q) against T over the components the structure controls.

    The components are those :func:`solve` uses (see there): p_x, p_y and phi for the
    planar arm, the position for the anthropomorphic arm, the rotation for the wrist,
    the whole pose otherwise; shape (...) for q (..., n) and T (..., 4, 4).
    """
    from refmodel.kinematics import fk

    st = identify_structure(robot)
    T = _target("T", T, (4, 4))
    Tq = fk(robot, q)
    A = inverse(robot.base) @ Tq @ inverse(robot.tool)
    Bt = inverse(robot.base) @ T @ inverse(robot.tool)
    if st.name == "three_link_planar":
        dphi = _wrap(np.arctan2(A[..., 1, 0], A[..., 0, 0]) - np.arctan2(Bt[..., 1, 0], Bt[..., 0, 0]))
        return np.maximum(np.abs(A[..., :2, 3] - Bt[..., :2, 3]).max(axis=-1), np.abs(dphi))
    if st.name == "anthropomorphic_arm":
        return np.abs(A[..., :3, 3] - Bt[..., :3, 3]).max(axis=-1)
    if st.name == "spherical_wrist":
        return np.abs(A[..., :3, :3] - Bt[..., :3, :3]).max(axis=(-2, -1))
    return np.abs(A - Bt).max(axis=(-2, -1))
