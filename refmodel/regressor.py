"""Linear parametrisation of the dynamic model, tau = Y(q, qd, qdd) pi (Siciliano 7.2.4).

Parameters of augmented link i (seed, "Dynamic parameters"), 11 per link, in this order::

    pi_i = [m_i, m_i l_Cix, m_i l_Ciy, m_i l_Ciz,
            Ihat_ixx, Ihat_ixy, Ihat_ixz, Ihat_iyy, Ihat_iyz, Ihat_izz, I_mi]

- **Augmented link i** = link i + the rotor of motor i+1, which is mounted on link i at
  p_i (design.md, "Rotors"). m_i = m_li + m_m(i+1); m_i l_Ci = m_li c_li + m_m(i+1) r_m(i+1)
  is the first moment in the axes of link frame i about its origin (c_li the centre of mass
  of link i, r_m(i+1) the position of p_i, both in link frame i); Ihat_i is the inertia
  tensor of the augmented link about the **origin** of link frame i, axes of frame i::

      Ihat_i = I_li + m_li S(c_li)^T S(c_li) + m_m(i+1) S(r_m(i+1))^T S(r_m(i+1))

  (Steiner, Siciliano 7.2.1). Its six entries are the tensor's own entries
  (``Ihat[0, 1]`` for xy, ...), the sign convention of the robot files' ``inertia.xy``;
  the book writes the tensor with -I_xy off the diagonal, so its I_xy is our -Ihat_xy.
  The mass of rotor 1 sits on the fixed base: it never enters the dynamics and is not in pi.
- **I_mi** is the spin inertia of rotor i (motor of joint i, on link i-1, axis z_{i-1},
  gear ratio k_ri). The rotor is modelled as its mass (a point at p_{i-1}, lumped above
  into augmented link i-1) plus the tensor I_mi z_{i-1} z_{i-1}^T (refmodel.lagrange).
  The whole spin contribution of rotor i, with "full" rotor model
  T_mi = 1/2 I_mi (z_{i-1}^T omega_mi)^2, omega_mi = omega_{i-1} + k_ri qd_i z_{i-1},
  is carried by the I_mi column (also its part 1/2 I_mi (z_{i-1}^T omega_{i-1})^2 that
  moves rigidly with link i-1), so pi is the same for both rotor models and only the I_mi
  columns of Y change. The gear ratios k_ri are known constants of the structure, not
  parameters. With ``rotor_model="armature"`` (diag(k_ri^2 I_mi) only) the column is
  k_ri^2 qdd_i e_i. A joint without a rotor has a zero I_mi column and I_mi = 0 in pi.
- **Friction** (``include_friction=True``): 2n more columns after the 11 n above, first
  F_v1..F_vn (column j = qd_j e_j), then F_s1..F_sn (column j = sgn(qd_j) e_j).
- The contact term J^T h_e is an input, not a parameter: it is not part of Y.

Construction (exact, no differentiation): Newton-Euler in terms of the parameters. For
body i, with omega_i, omega-dot_i and a_i (acceleration of the origin of link frame i
minus g0: gravity enters as an acceleration of the base) all in link frame i axes, the
wrench the joints must supply to body i, about the origin of frame i, is linear in pi_i:

.. math::

    f_i = m_i a_i + \\dot\\omega_i \\times m_i l_{Ci} + \\omega_i \\times (\\omega_i \\times m_i l_{Ci}),
    \\qquad
    \\mu_i = \\hat I_i \\dot\\omega_i + \\omega_i \\times \\hat I_i \\omega_i + m_i l_{Ci} \\times a_i

and joint j <= i balances it through the column of the geometric Jacobian of the origin
o_i: tau_j += [z_{j-1} x (o_i - p_{j-1}); z_{j-1}]^T [f_i; mu_i] (revolute) or
z_{j-1}^T f_i (prismatic), giving the seed's upper block-triangular Y. Rotor i contributes
tau = J_O^(mi)T d/dt (I_mi (z_{i-1}^T omega_mi) z_{i-1}) with, since z^T z-dot = 0 and
omega_mi^T (omega_{i-1} x z) = 0::

    d/dt L_mi = I_mi [(z^T omega-dot_{i-1} + k_ri qdd_i) z + (z^T omega_mi) (omega_{i-1} x z)]

All quantities in SI units (kg, kg m, kg m^2, N m or N).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.inertia import steiner
from refmodel.jacobians import jacobian_from_poses
from refmodel.kinematics import ChainPoses, chain_poses
from refmodel.lagrange import RotorModel, check_rotor_model
from refmodel.robot import Robot, Rotor

#: Number of parameters per augmented link.
N_LINK_PARAMETERS = 11
LINK_PARAMETER_NAMES = ("m", "mlx", "mly", "mlz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "Im")
_TENSOR_INDEX = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def parameter_names(robot: Robot, include_friction: bool = False) -> list[str]:
    """Names of the entries of pi, e.g. ``"m_1"``, ``"Ixy_3"``, ``"Im_2"``, ``"Fv_1"``, ``"Fs_1"``."""
    names = [f"{p}_{i + 1}" for i in range(robot.n) for p in LINK_PARAMETER_NAMES]
    if include_friction:
        names += [f"Fv_{i + 1}" for i in range(robot.n)] + [f"Fs_{i + 1}" for i in range(robot.n)]
    return names


def parameters(robot: Robot, include_friction: bool = False) -> NDArray:
    """pi = [pi_1; ...; pi_n] of the augmented links (see the module docstring), shape (11 n,).

    With ``include_friction`` the 2 n friction coefficients [F_v1..F_vn, F_s1..F_sn] follow.
    """
    n = robot.n
    pi = np.zeros((n, N_LINK_PARAMETERS))
    for i, (link, joint) in enumerate(zip(robot.links, robot.joints)):
        m, c, I_c = link.inertial.mass, np.asarray(link.inertial.com, float), np.asarray(link.inertial.inertia, float)
        mass, first, I_o = m, m * c, I_c + steiner(m, c)
        nxt = robot.joints[i + 1] if i + 1 < n else None
        if nxt is not None and nxt.rotor is not None and nxt.rotor.mass:
            # p_i in link frame i: joint i+1's origin (in body i) seen from link frame i
            F = link.frame
            r = F[:3, :3].T @ (nxt.placement[:3, 3] - F[:3, 3])
            mm = nxt.rotor.mass
            mass, first, I_o = mass + mm, first + mm * r, I_o + steiner(mm, r)
        pi[i, 0] = mass
        pi[i, 1:4] = first
        pi[i, 4:10] = [I_o[a, b] for a, b in _TENSOR_INDEX]
        pi[i, 10] = joint.rotor.inertia if joint.rotor is not None else 0.0
    out = pi.reshape(-1)
    if include_friction:
        out = np.concatenate([out, robot.F_v, robot.F_s])
    return out


def _inertia_columns(w: NDArray) -> NDArray:
    """L(w) (..., 3, 6) with Ihat w = L(w) [Ixx, Ixy, Ixz, Iyy, Iyz, Izz]."""
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    o = np.zeros_like(x)
    return np.stack(
        [np.stack([x, y, z, o, o, o], -1), np.stack([o, x, o, y, z, o], -1), np.stack([o, o, x, o, y, z], -1)],
        axis=-2,
    )


def _skew(w: NDArray) -> NDArray:
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1), np.stack([-y, x, o], -1)], axis=-2)


def _body_regressor(w: NDArray, wd: NDArray, a: NDArray) -> NDArray:
    """A (..., 6, 10) with [f; mu] = A [m, m l_C, Ihat] (Newton-Euler about the frame origin)."""
    lead = w.shape[:-1]
    A = np.zeros(lead + (6, 10))
    Sw, Swd, Sa = _skew(w), _skew(wd), _skew(a)
    A[..., :3, 0] = a
    A[..., :3, 1:4] = Swd + Sw @ Sw
    A[..., 3:, 1:4] = -Sa  # m l_C x a = -a x m l_C
    A[..., 3:, 4:10] = _inertia_columns(wd) + Sw @ _inertia_columns(w)
    return A


Accelerations = tuple[NDArray, NDArray, NDArray, NDArray, NDArray]


def _forward_recursion(robot: Robot, poses: ChainPoses, qd: NDArray, qdd: NDArray) -> Iterator[Accelerations]:
    """Newton-Euler forward recursion in base axes, the base accelerating by -g0 (gravity).

    Yields, for body j = 1..n: (w_p, wd_p) angular velocity and acceleration of body j-1,
    (w, wd) those of body j, and a, the acceleration of the origin o_j of link frame j
    minus g0; each (..., 3), rad/s, rad/s^2, m/s^2.
    """
    lead = qd.shape[:-1]
    z, p = poses.z, poses.p
    o = poses.link[..., :3, 3]
    rev = robot.is_revolute
    w = np.zeros(lead + (3,))
    wd = np.zeros(lead + (3,))
    o_prev = np.zeros(lead + (3,))
    a_prev = np.broadcast_to(-robot.gravity, lead + (3,))
    for j in range(robot.n):
        zj, pj = z[..., j, :], p[..., j, :]
        qdj, qddj = qd[..., j, None], qdd[..., j, None]
        r = pj - o_prev
        a_p = a_prev + np.cross(wd, r) + np.cross(w, np.cross(w, r))  # p_{j-1} as a point of body j-1
        w_p, wd_p = w, wd
        if rev[j]:
            wd = wd + qddj * zj + qdj * np.cross(w, zj)
            w = w + qdj * zj
        else:
            a_p = a_p + qddj * zj + 2.0 * qdj * np.cross(w, zj)
        rr = o[..., j, :] - pj
        a = a_p + np.cross(wd, rr) + np.cross(w, np.cross(w, rr))
        yield w_p, wd_p, w, wd, a
        o_prev, a_prev = o[..., j, :], a


def _rotor_column(
    robot: Robot, poses: ChainPoses, j: int, rotor: Rotor, rotor_model: RotorModel, w: NDArray, wd: NDArray,
    qd: NDArray, qdd: NDArray,
) -> NDArray:
    """The I_m column (..., n) of ``rotor``, the motor of joint j (0-based), which spins on
    body j-1 (angular velocity w, acceleration wd).

    "armature": k_r^2 qdd_j e_j; "full": tau = J_O^(m)T d/dt L_m / I_m with
    d/dt L_m / I_m = (z^T wd + k_r qdd_j) z + (z^T w + k_r qd_j) (w x z) (module docstring).
    """
    k = rotor.gear_ratio
    col = np.zeros(qd.shape[:-1] + (robot.n,))
    if rotor_model == "armature":
        col[..., j] = k**2 * qdd[..., j]
        return col
    z = poses.z
    zj = z[..., j, :]
    s = np.einsum("...a,...a->...", zj, w) + k * qd[..., j]
    sd = np.einsum("...a,...a->...", zj, wd) + k * qdd[..., j]
    Ld = sd[..., None] * zj + s[..., None] * np.cross(w, zj)  # d/dt L_m / I_m
    col[..., :j] = np.where(robot.is_revolute[:j], np.einsum("...ka,...a->...k", z[..., :j, :], Ld), 0.0)
    col[..., j] = k * np.einsum("...a,...a->...", zj, Ld)
    return col


def _link_block(robot: Robot, poses: ChainPoses, j: int, w: NDArray, wd: NDArray, a: NDArray) -> NDArray:
    """The 10 columns (..., n, 10) of [m, m l_C, Ihat] of body j (0-based).

    Body j's wrench [f; mu] about o_j = A pi_j (:func:`_body_regressor`, link-frame axes,
    rotated to base axes); joint k balances it through the Jacobian column of o_j:
    tau_k = J_k(o_j)^T [f; mu] for k <= j, zero after (the upper block-triangular Y).
    """
    R = poses.link[..., j, :3, :3]
    Rt = np.swapaxes(R, -1, -2)
    A = _body_regressor(*(np.einsum("...ab,...b->...a", Rt, v) for v in (w, wd, a)))  # link-frame axes
    A = np.concatenate([R @ A[..., :3, :], R @ A[..., 3:, :]], axis=-2)
    J = jacobian_from_poses(robot, poses, point=poses.link[..., j, :3, 3])  # (..., 6, n)
    block = np.einsum("...ak,...ac->...kc", J, A)
    block[..., j + 1 :, :] = 0.0
    return block


def regressor(
    robot: Robot,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    rotor_model: RotorModel = "full",
    include_friction: bool = False,
) -> NDArray:
    """Y(q, qd, qdd) with tau = Y pi (pi from :func:`parameters`), shape (..., n, 11 n).

    tau = B qdd + C qd + g (+ F_v qd + F_s sgn(qd) with ``include_friction``, shape
    (..., n, 13 n)), no contact term; rad, m, s in, N m / N per unit parameter out.
    Leading axes of q, qd, qdd broadcast. Built body by body (module docstring).
    """
    check_rotor_model(rotor_model)
    n = robot.n
    q = as_batch("q", q, (n,))
    qd = as_batch("qd", qd, (n,))
    qdd = as_batch("qdd", qdd, (n,))
    lead = np.broadcast_shapes(q.shape[:-1], qd.shape[:-1], qdd.shape[:-1])
    q, qd, qdd = (np.broadcast_to(x, lead + (n,)) for x in (q, qd, qdd))
    poses = chain_poses(robot, q)
    K = N_LINK_PARAMETERS
    Y = np.zeros(lead + (n, K * n + (2 * n if include_friction else 0)))
    for j, (w_p, wd_p, w, wd, a) in enumerate(_forward_recursion(robot, poses, qd, qdd)):
        rotor = robot.joints[j].rotor
        if rotor is not None:
            Y[..., :, K * j + 10] = _rotor_column(robot, poses, j, rotor, rotor_model, w_p, wd_p, qd, qdd)
        Y[..., :, K * j : K * j + 10] = _link_block(robot, poses, j, w, wd, a)
    if include_friction:
        idx = np.arange(n)
        Y[..., idx, K * n + idx] = qd
        Y[..., idx, K * n + n + idx] = np.sign(qd)
    return Y
