"""Recursive rigid-body algorithms on a batch of configurations, in base-frame spatial vectors.

Formulas from Featherstone, *Rigid Body Dynamics Algorithms* (RBDA, 2008): spatial
vectors (ch. 2), the recursive Newton-Euler algorithm (5.3, "fixed-frame" form of 5.3.1)
and the composite-rigid-body algorithm (6.2); the Coriolis matrix from the body-level
factorisation of Echeandia & Wensing (2021, "Numerical methods to compute the Coriolis
matrix and Christoffel symbols for rigid-body systems", J. Comput. Nonlinear Dynam. 16).
Nothing here is needed to *define* B, C, g or tau: :mod:`refmodel.lagrange` and
:mod:`refmodel.coriolis` are the textbook reference and these functions are checked
against them (tests/test_fast_reference.py).

**Coordinates.** Every spatial vector is expressed in base axes about the base origin O
(Plücker coordinates, angular part first): a motion m = [w; u] (u the velocity of the
body-fixed point at O), a force f = [n; f] (n the moment about O). Joint j (0-based here)
has motion subspace S_j = [z_j; p_j x z_j] (revolute) or [0; z_j] (prismatic), where z_j
and p_j are the joint axis z_{j-1} and origin p_{j-1} of the textbook. In this frame the
composite inertias are plain sums over bodies, v_k = sum_{j<=k} S_j qd_j and
d/dt S_j = v_j x S_j =: Psi_j, so the recursions of RBDA become cumulative sums.

A spatial inertia is (m, h, I_O): mass, first moment h = m c (c the centre of mass) and
rotational inertia about O, I_O = R I_c R^T + m (c^T c 1 - c c^T) (Steiner):

.. math::

    \\mathcal I \\begin{bmatrix} w \\\\ u \\end{bmatrix} =
        \\begin{bmatrix} I_O w + h \\times u \\\\ m u - h \\times w \\end{bmatrix}

**Algorithms.** With composite inertias I^c_i = sum_{k>=i} I_k (suffix sums):

- CRBA (RBDA 6.2): b_ji = S_j^T I^c_i S_i for j <= i.
- RNEA (RBDA 5.3): a_k = a_0 + sum_{j<=k} (S_j qdd_j + Psi_j qd_j), a_0 = [0; -g0];
  f_k = I_k a_k + v_k x* I_k v_k; tau_i = S_i^T sum_{k>=i} f_k.
- g (RNEA with qd = qdd = 0): g_i = S_i^T [-h^c_i x g0; -m^c_i g0].
- C: with the body factorisation B_k = 1/2 [(v_k x*) I_k - I_k (v_k x) + (I_k v_k) xbar*]
  (B_k + B_k^T = d/dt I_k), C = sum_k J_k^T (I_k Jdot_k + B_k J_k) is the Christoffel C
  of :mod:`refmodel.coriolis`; with composites B^c_i = sum_{k>=i} B_k,
  c_ji = S_j^T (I^c_i Psi_i + B^c_i S_i) for j <= i and
  c_ij = (I^c_i S_i)^T Psi_j + (B^{cT}_i S_i)^T S_j for j < i. In these coordinates
  B_k = [[1/2 (W I_O - I_O W - U H - H U - [k]x), 0], [-[l]x, 0]] with W = [w]x, U = [u]x,
  H = [h]x and the momentum I_k v_k = [k; l]: only 3x3 blocks and 3-vectors are formed.

**Rotors** (design.md "Rotors", Siciliano 7.1.2). Rotor i sits on body i-1 at p_i and
spins about z_i with angular velocity w_{i-1} + k_ri qd_i z_i. Its mass is in the
augmented body i-1 (:func:`refmodel.bodies.augmented_inertials`). In the ``"armature"``
model only b_ii += k_ri^2 I_mi. The ``"full"`` model is exact here too: rotor i is a leaf
body of inertia I_mi z_i z_i^T on body i-1 driven by k_ri q_i, so (beta_i = k_ri I_mi)

- its tensor joins body i-1 (composites of joints j < i), b_ii += k_ri^2 I_mi and
  b_ij = b_ji += beta_i z_i^T z_j for revolute j < i;
- the momentum of body i-1 gains beta_i qd_i z_i, and for revolute j < i
  c_ij += beta_i (z_i^T (w_j x z_j) + 1/2 (w_{i-1} x z_i)^T z_j),
  c_ji += beta_i/2 (w_{i-1} x z_i)^T z_j (the factorisation applied to the rotor body);
- RNEA: body i-1 gains the force [beta_i (qdd_i z_i + qd_i w_{i-1} x z_i); 0] and
  tau_i += beta_i z_i^T alpha_{i-1} + k_ri beta_i qdd_i (alpha the angular acceleration;
  the last term is the armature).

A rotor of joint 1 sits on the fixed base and only adds its armature.

**Layout.** Batch LAST inside this module: a 3-vector of every body over a chunk of N
samples is an array (n, 3, N); frames are (n, 4, 3, N), the columns [x, y, z, p] of
[R | p]. Elementwise work then runs on contiguous length-N rows, a placement is one
(4, 4) x (4, 3N) matrix product, and the O(n^2) contractions are batched matrix products
with the batch axis first, which is also the layout of the results. Real or complex
dtype (complex step) alike. Complexity per sample: O(n) for kinematics, g and RNEA,
O(n^2) for J, B and C.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from refmodel.bodies import augmented_inertials
from refmodel.lagrange import RotorModel
from refmodel.robot import Robot


@dataclass(frozen=True)
class Chain:
    """Constants of a robot for the recursive algorithms (one per robot and rotor model).

    ``PT`` (n, 4, 4): joint placements transposed (a frame's columns times PT give the
    next frame's columns); ``PT_ee`` (4, 4) likewise for the end-effector; ``com_h`` (n, 4):
    centres of mass (c_b, 1) in body frames; ``inertia`` (n, 3, 3): tensors about them in
    body axes (augmented bodies, plus the rotor spin tensors I_m z z^T in the full model);
    ``mass`` (n,); ``armature`` (n,) k_r^2 I_m; ``rotor_joint`` (r,) joints i >= 1 whose
    rotor couples in the full model, with ``rotor_beta`` = k_r I_m and ``rotor_k`` = k_r.
    """

    n: int
    revolute: NDArray
    PT: NDArray
    PT_ee: NDArray
    com_h: NDArray
    inertia: NDArray
    mass: NDArray
    gravity: NDArray
    armature: NDArray
    rotor_joint: NDArray
    rotor_beta: NDArray
    rotor_k: NDArray
    full: bool


def chain(robot: Robot, rotor_model: RotorModel) -> Chain:
    """The :class:`Chain` of ``robot`` in rotor model ``"full"`` or ``"armature"``."""
    n = robot.n
    bodies = augmented_inertials(robot)
    inertia = np.stack([np.asarray(b.inertia, dtype=float) for b in bodies])
    armature = np.zeros(n)
    joints, beta, k = [], [], []
    for i, joint in enumerate(robot.joints):
        r = joint.rotor
        if r is None:
            continue
        armature[i] = r.gear_ratio**2 * r.inertia
        if rotor_model == "full" and i > 0 and r.inertia:
            z_b = np.asarray(joint.placement, dtype=float)[:3, 2]  # z_i in body i-1 axes (constant)
            inertia[i - 1] += r.inertia * np.outer(z_b, z_b)
            joints.append(i)
            beta.append(r.gear_ratio * r.inertia)
            k.append(r.gear_ratio)
    return Chain(
        n=n,
        revolute=robot.is_revolute,
        PT=np.ascontiguousarray(np.stack([np.asarray(j.placement, dtype=float).T for j in robot.joints])),
        PT_ee=np.ascontiguousarray(np.asarray(robot.ee, dtype=float).T),
        com_h=np.stack([np.append(np.asarray(b.com, dtype=float), 1.0) for b in bodies]),
        inertia=0.5 * (inertia + np.swapaxes(inertia, -1, -2)),
        mass=np.array([b.mass for b in bodies], dtype=float),
        gravity=np.asarray(robot.gravity, dtype=float),
        armature=armature,
        rotor_joint=np.array(joints, dtype=int),
        rotor_beta=np.array(beta, dtype=float),
        rotor_k=np.array(k, dtype=float),
        full=rotor_model == "full",
    )


# ----------------------------------------------------------------------------- 3-vector algebra


def cross(a: NDArray, b: NDArray) -> NDArray:
    """a x b for vectors on axis -2 (shape (..., 3, N)), broadcasting the other axes."""
    a0, a1, a2 = a[..., 0, :], a[..., 1, :], a[..., 2, :]
    b0, b1, b2 = b[..., 0, :], b[..., 1, :], b[..., 2, :]
    shape = np.broadcast_shapes(a.shape, b.shape)
    out = np.empty(shape, dtype=np.result_type(a, b))
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0, :])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1, :])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2, :])
    return out


def dot(a: NDArray, b: NDArray) -> NDArray:
    """a^T b for vectors on axis -2: shape (..., N)."""
    return a[..., 0, :] * b[..., 0, :] + a[..., 1, :] * b[..., 1, :] + a[..., 2, :] * b[..., 2, :]


def matvec(A: NDArray, x: NDArray) -> NDArray:
    """A x for 3x3 matrices (..., 3, 3, N) and vectors (..., 3, N)."""
    return A[..., :, 0, :] * x[..., None, 0, :] + A[..., :, 1, :] * x[..., None, 1, :] \
        + A[..., :, 2, :] * x[..., None, 2, :]


def suffix_sum(x: NDArray, inplace: bool = False) -> NDArray:
    """Composite over bodies: y_i = sum_{k>=i} x_k along axis 0 (a loop over bodies:
    np.cumsum along a leading axis is several times slower)."""
    y = x if inplace else x.copy()
    for k in range(len(y) - 2, -1, -1):
        y[k] += y[k + 1]
    return y


def prefix_sum(x: NDArray, inplace: bool = False) -> NDArray:
    """Along the chain: y_i = sum_{k<=i} x_k along axis 0."""
    y = x if inplace else x.copy()
    for k in range(1, len(y)):
        y[k] += y[k - 1]
    return y


def dot6(a: NDArray, b: NDArray) -> NDArray:
    """a^T b for 6-vectors on axis 1 of (n, 6, N) arrays: shape (n, N)."""
    out = a[:, 0] * b[:, 0]
    for c in range(1, 6):
        out += a[:, c] * b[:, c]
    return out


def rows(x: NDArray) -> NDArray:
    """(n, c, N) -> (N, n, c), contiguous: the body quantities as rows of a batched matrix."""
    return np.ascontiguousarray(x.transpose(2, 0, 1))


def columns(x: NDArray) -> NDArray:
    """(n, c, N) -> (N, c, n), contiguous: the body quantities as columns (matmul is several
    times faster on contiguous operands)."""
    return np.ascontiguousarray(x.transpose(2, 1, 0))


# ----------------------------------------------------------------------------- kinematics


@dataclass
class Frames:
    """Poses of a chunk: ``X`` (n, 4, 3, N) body frames (columns x, y, z, p in base axes),
    ``p`` (n, 3, N) joint origins p_{j-1}, ``ee`` (4, 3, N) end-effector frame."""

    X: NDArray
    p: NDArray
    ee: NDArray

    @property
    def z(self) -> NDArray:
        """Joint axes z_{j-1} (n, 3, N): the z column of body j (a joint moves along its z)."""
        return self.X[:, 2]


def frames(ch: Chain, qT: NDArray) -> Frames:
    """Direct kinematics X_j = X_{j-1} placement_j Jz(q_j) (Siciliano 2.9) for qT (n, N)."""
    n, N = qT.shape
    dt = np.result_type(qT, float)
    X = np.empty((n, 4, 3, N), dtype=dt)
    tmp = np.empty((3, N), dtype=dt)
    c, s = np.cos(qT), np.sin(qT)
    for j in range(n):
        Xj = X[j]
        if j == 0:
            Xj[...] = ch.PT[0][:, :3, None]  # base placement: the same for every sample
        else:  # X_{j-1} placement_j: the columns times placement^T, one matrix product
            np.matmul(ch.PT[j], X[j - 1].reshape(4, 3 * N), out=Xj.reshape(4, 3 * N))
        if ch.revolute[j]:  # columns of R Rz(q): x' = c x + s y, y' = c y - s x
            np.copyto(tmp, Xj[0])
            Xj[0] *= c[j]
            Xj[0] += s[j] * Xj[1]
            Xj[1] *= c[j]
            Xj[1] -= np.multiply(s[j], tmp, out=tmp)
        else:  # Tz(q): p' = p + q z
            Xj[3] += qT[j] * Xj[2]
    p = X[:, 3].copy()  # joint origins: the body origins, less the prismatic travel
    for k in np.flatnonzero(~ch.revolute):
        p[k] -= qT[k] * X[k, 2]
    ee = (ch.PT_ee @ X[-1].reshape(4, 3 * N)).reshape(4, 3, N)
    return Frames(X, p, ee)


def motion_subspaces(ch: Chain, F: Frames) -> NDArray:
    """S_j = [z_j; p_j x z_j] (revolute) or [0; z_j] (prismatic), shape (n, 6, N)."""
    z = F.z
    S = np.empty(z.shape[:1] + (6,) + z.shape[2:], dtype=z.dtype)
    if ch.revolute.all():
        S[:, :3] = z
        S[:, 3:] = cross(F.p, z)
        return S
    rev = ch.revolute[:, None, None]
    S[:, :3] = np.where(rev, z, 0.0)
    S[:, 3:] = np.where(rev, cross(F.p, z), z)
    return S


def jacobian_columns(ch: Chain, F: Frames) -> NDArray:
    """Geometric Jacobian of p_e (Siciliano 3.1), shape (N, 6, n): [z x (p_e - p); z] or [z; 0]."""
    z = F.z
    rev = ch.revolute[:, None, None]
    J = np.empty(z.shape[:1] + (6,) + z.shape[2:], dtype=z.dtype)
    J[:, :3] = np.where(rev, cross(z, F.ee[3][None] - F.p), z)
    J[:, 3:] = np.where(rev, z, 0.0)
    return np.ascontiguousarray(np.moveaxis(J, -1, 0).swapaxes(-1, -2))


# ----------------------------------------------------------------------------- inertias


@dataclass
class Inertias:
    """Spatial inertias of the bodies about O in base axes: ``m`` (n,), ``h`` (n, 3, N) = m c,
    ``I`` (n, 3, 3, N) rotational inertia about O."""

    m: NDArray
    h: NDArray
    I: NDArray

    def apply(self, a: NDArray) -> NDArray:
        """I a for motions a (n, 6, N): [I_O w + h x u; m u - h x w], shape (n, 6, N)."""
        w, u = a[:, :3], a[:, 3:]
        out = np.empty_like(a, dtype=np.result_type(a, self.h))
        out[:, :3] = matvec(self.I, w) + cross(self.h, u)
        out[:, 3:] = self.m[:, None, None] * u - cross(self.h, w)
        return out

    def composite(self) -> Inertias:
        """I^c_i = sum_{k>=i} I_k (all in the same frame: plain sums)."""
        return Inertias(suffix_sum(self.m), suffix_sum(self.h), suffix_sum(self.I))


def centres_of_mass(ch: Chain, F: Frames) -> NDArray:
    """World centres of mass c_k = p_k + R_k c_b (n, 3, N)."""
    n, _, _, N = F.X.shape
    return np.matmul(ch.com_h[:, None, :], F.X.reshape(n, 4, 3 * N)).reshape(n, 3, N)


def inertias(ch: Chain, F: Frames) -> Inertias:
    """Body spatial inertias about O: I_O = R I_c R^T + m (c^T c 1 - c c^T), h = m c."""
    n, _, _, N = F.X.shape
    c = centres_of_mass(ch, F)
    ax = F.X[:, :3]  # (n, 3 columns l, 3 components, N)
    A = np.matmul(ch.inertia, ax.reshape(n, 3, 3 * N)).reshape(n, 3, 3, N)  # A[l] = R I_c e_l (col l of R I_c)
    # R I_c R^T = sum_l (R I_c)[:, l] R[:, l]^T
    I = A[:, 0, :, None] * ax[:, 0, None, :]
    tmp = np.empty_like(I)
    for col in (1, 2):
        I += np.multiply(A[:, col, :, None], ax[:, col, None, :], out=tmp)
    h = ch.mass[:, None, None] * c
    I -= np.multiply(h[:, :, None], c[:, None, :], out=tmp)  # - m c c^T
    cc = dot(h, c)
    for a in range(3):
        I[:, a, a] += cc  # + m c^T c 1
    return Inertias(ch.mass, h, I)


# ----------------------------------------------------------------------------- algorithms


def _symmetric_from_upper(U: NDArray) -> NDArray:
    """Matrix (N, n, n) whose upper triangle (diagonal included) is that of U, mirrored."""
    n = U.shape[-1]
    upper = np.triu(np.ones((n, n), dtype=bool))
    return np.where(upper, U, np.swapaxes(U, -1, -2))


def inertia_matrix(ch: Chain, F: Frames, S: NDArray, Ib: Inertias) -> NDArray:
    """CRBA (RBDA 6.2): b_ji = S_j^T I^c_i S_i (j <= i) plus rotor terms, shape (N, n, n)."""
    Fc = Ib.composite().apply(S)  # I^c_i S_i, (n, 6, N)
    B = _symmetric_from_upper(np.matmul(rows(S), columns(Fc)))
    idx = np.arange(ch.n)
    B[:, idx, idx] += ch.armature
    if ch.full and len(ch.rotor_joint):
        z = F.z
        zang = S[:, :3]
        for r, i in enumerate(ch.rotor_joint):  # b_ij = b_ji += beta z_i^T z_j, revolute j < i
            col = ch.rotor_beta[r] * dot(z[i][None], zang[:i])  # (i, N)
            B[:, i, :i] += col.T
            B[:, :i, i] += col.T
    return B


def gravity(ch: Chain, F: Frames, S: NDArray | None = None, h: NDArray | None = None) -> NDArray:
    """g_i = S_i^T [-h^c_i x g0; -m^c_i g0] (RNEA with qd = qdd = 0), shape (N, n)."""
    if S is None:
        S = motion_subspaces(ch, F)
    if h is None:
        h = ch.mass[:, None, None] * centres_of_mass(ch, F)
    g0 = ch.gravity[:, None]
    hc = suffix_sum(h)
    mc = suffix_sum(ch.mass)
    g = -dot(S[:, :3], cross(hc, g0[None])) - mc[:, None] * dot(S[:, 3:], g0[None])
    return np.ascontiguousarray(g.T)


def velocities(S: NDArray, qdT: NDArray) -> tuple[NDArray, NDArray]:
    """Body velocities v_k = sum_{j<=k} S_j qd_j and Psi_j = v_j x S_j, each (n, 6, N)."""
    v = prefix_sum(S * qdT[:, None, :], inplace=True)
    return v, motion_cross(v, S)


def motion_cross(v: NDArray, m: NDArray) -> NDArray:
    """v x m = [w x m_w; w x m_u + u x m_w] for motions on axis -2 (size 6)."""
    w, u = v[..., :3, :], v[..., 3:, :]
    mw, mu = m[..., :3, :], m[..., 3:, :]
    out = np.empty(np.broadcast_shapes(v.shape, m.shape), dtype=np.result_type(v, m))
    out[..., :3, :] = cross(w, mw)
    out[..., 3:, :] = cross(w, mu) + cross(u, mw)
    return out


def force_cross(v: NDArray, f: NDArray) -> NDArray:
    """v x* f = [w x n + u x f; w x f] for a motion v and a force f = [n; f]."""
    w, u = v[..., :3, :], v[..., 3:, :]
    fn, ff = f[..., :3, :], f[..., 3:, :]
    out = np.empty(np.broadcast_shapes(v.shape, f.shape), dtype=np.result_type(v, f))
    out[..., :3, :] = cross(w, fn) + cross(u, ff)
    out[..., 3:, :] = cross(w, ff)
    return out


def rnea(ch: Chain, F: Frames, S: NDArray, Ib: Inertias, qdT: NDArray, qddT: NDArray | None) -> NDArray:
    """tau = B qdd + C qd + g by RNEA (RBDA 5.3), rotors included; ``qddT`` None means 0. (N, n)."""
    v, Psi = velocities(S, qdT)
    acc = Psi * qdT[:, None, :]
    if qddT is not None:
        acc += S * qddT[:, None, :]
    a = prefix_sum(acc, inplace=True)
    a[:, 3:] -= ch.gravity[None, :, None]  # a_0 = [0; -g0]: gravity as a base acceleration
    f = Ib.apply(a) + force_cross(v, Ib.apply(v))
    tau_rotor = None
    if ch.full and len(ch.rotor_joint):
        i = ch.rotor_joint
        beta = ch.rotor_beta[:, None, None]
        z_i = F.z[i]
        w_p = v[i - 1, :3]  # angular velocity of the parent body i-1
        reaction = qdT[i][:, None, :] * cross(w_p, z_i)
        if qddT is not None:
            reaction += qddT[i][:, None, :] * z_i
        f[i - 1, :3] += beta * reaction
        tau_rotor = ch.rotor_beta[:, None] * dot(z_i, a[i - 1, :3])  # k_r qdd_i part: the armature below
    tau = dot6(S, suffix_sum(f, inplace=True))  # (n, N)
    if qddT is not None:
        tau += ch.armature[:, None] * qddT
    if tau_rotor is not None:
        tau[ch.rotor_joint] += tau_rotor
    return np.ascontiguousarray(tau.T)


def coriolis_matrix(ch: Chain, F: Frames, S: NDArray, Ib: Inertias, qdT: NDArray) -> NDArray:
    """Christoffel-consistent C(q, qd) by the body factorisation (module docstring), (N, n, n)."""
    v, Psi = velocities(S, qdT)
    w, u = v[:, :3], v[:, 3:]
    h, I = Ib.h, Ib.I
    # momentum [k; l] = I v and X = W I - I W - (U H + H U) of every body
    k = matvec(I, w) + cross(h, u)
    l = Ib.m[:, None, None] * u - cross(h, w)
    At = cross(w[:, None], I)  # At[:, s] = w x I[:, s] = column s of W I (I symmetric)
    X = At + np.swapaxes(At, 1, 2)  # W I - I W = A + A^T
    X -= u[:, :, None] * h[:, None, :] + h[:, :, None] * u[:, None, :]
    uh2 = 2.0 * dot(u, h)
    for a in range(3):
        X[:, a, a] += uh2
    if ch.full and len(ch.rotor_joint):  # rotor momentum beyond the rigid spin tensor
        i = ch.rotor_joint
        k[i - 1] += ch.rotor_beta[:, None, None] * qdT[i][:, None, :] * F.z[i]
    Ic = Ib.composite()
    Xc, kc, lc = suffix_sum(X, True), suffix_sum(k, True), suffix_sum(l, True)
    zang, slin = S[:, :3], S[:, 3:]
    Xz = 0.5 * matvec(Xc, zang)
    kz = 0.5 * cross(kc, zang)
    f1 = Ic.apply(Psi)
    f1[:, :3] += Xz - kz  # B^c S: [T^c z; -l^c x z], T^c = 1/2 X^c - 1/2 [k^c]x
    f1[:, 3:] -= cross(lc, zang)
    f2 = Ic.apply(S)
    f3 = Xz + kz + cross(lc, slin)  # angular part of B^cT S: T^cT z + l^c x s
    upper: NDArray = np.matmul(rows(S), columns(f1))  # [j, i] = S_j^T f1_i
    lower_rows = np.concatenate([f2, f3], axis=1)  # (n, 9, N)
    lower_cols = np.concatenate([Psi, zang], axis=1)
    lower: NDArray = np.matmul(rows(lower_rows), columns(lower_cols))  # [i, j]
    n = ch.n
    C: NDArray = np.where(np.triu(np.ones((n, n), dtype=bool)), upper, lower)
    if ch.full and len(ch.rotor_joint):
        z = F.z
        psi_w = Psi[:, :3]
        for r, i in enumerate(ch.rotor_joint):
            beta = ch.rotor_beta[r]
            t = 0.5 * beta * cross(w[i - 1], z[i])  # (3, N)
            tz = dot(t[None], zang[:i])  # (i, N)
            C[:, i, :i] += (beta * dot(z[i][None], psi_w[:i]) + tz).T
            C[:, :i, i] += tz.T
    return C
