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

**Layout.** Batch LAST, components FIRST inside this module: a 3-vector of every body over
a chunk of N samples is an array (3, n, N), a spatial vector (6, n, N), a 3x3 tensor
(3, 3, n, N); frames are (n, 4, 3, N), the columns [x, y, z, p] of [R | p] (a placement
is then one (4, 4) x (4, 3N) matrix product). Each component of every body is one
contiguous (n, N) block, so every elementwise operation (a cross product is 6 products
and 3 differences) runs on contiguous blocks of n N numbers, about 2.5x faster in numpy
than on the strided (n, N) slices of an (n, 3, N) layout. The O(n^2) contractions are
batched matrix products with the batch axis first, which is also the layout of the
results. Arrays of a chunk come from a :class:`Workspace` reused across chunks. Real or
complex dtype (complex step) alike. Complexity per sample: O(n) for kinematics, g and
RNEA, O(n^2) for J, B and C.

**Rotational inertias** in base axes use the principal axes of each body tensor (constant):
I_c = d_0 1 + sum_{l=1,2} (d_l - d_0) q_l q_l^T with d_0 the smallest principal moment,
so R I_c R^T = d_0 1 + a_1 a_1^T + a_2 a_2^T with a_l = sqrt(d_l - d_0) R q_l, and with
Steiner I_O = (d_0 + m c^T c) 1 + a_1 a_1^T + a_2 a_2^T - m c c^T: the vectors a_1, a_2
and c of every body come from one (3, 4) x (4, 3N) product per body, and each of the six
distinct entries is three products.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import DTypeLike, NDArray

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
    ``axes_h`` (n, 3, 4): rows (a_1, 0), (a_2, 0), (c_b, 1) in body frames, a_l the scaled
    principal axes of ``inertia`` (module docstring) and ``inertia_min`` (n,) its smallest
    principal moment; ``mass`` (n,); ``armature`` (n,) k_r^2 I_m; ``rotor_joint`` (r,)
    joints i >= 1 whose rotor couples in the full model, with ``rotor_beta`` = k_r I_m and
    ``rotor_k`` = k_r.
    """

    n: int
    revolute: NDArray
    PT: NDArray
    PT_ee: NDArray
    com_h: NDArray
    inertia: NDArray
    axes_h: NDArray
    inertia_min: NDArray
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
    inertia = 0.5 * (inertia + np.swapaxes(inertia, -1, -2))
    com_h = np.stack([np.append(np.asarray(b.com, dtype=float), 1.0) for b in bodies])
    d, Q = np.linalg.eigh(inertia)  # ascending principal moments, axes as columns
    axes = Q[:, :, 1:] * np.sqrt(np.maximum(d[:, 1:] - d[:, :1], 0.0))[:, None, :]
    axes_h = np.zeros((n, 3, 4))
    axes_h[:, :2, :3] = np.swapaxes(axes, 1, 2)
    axes_h[:, 2] = com_h
    return Chain(
        n=n,
        revolute=robot.is_revolute,
        PT=np.ascontiguousarray(np.stack([np.asarray(j.placement, dtype=float).T for j in robot.joints])),
        PT_ee=np.ascontiguousarray(np.asarray(robot.ee, dtype=float).T),
        com_h=com_h,
        inertia=inertia,
        axes_h=axes_h,
        inertia_min=d[:, 0].copy(),
        mass=np.array([b.mass for b in bodies], dtype=float),
        gravity=np.asarray(robot.gravity, dtype=float),
        armature=armature,
        rotor_joint=np.array(joints, dtype=int),
        rotor_beta=np.array(beta, dtype=float),
        rotor_k=np.array(k, dtype=float),
        full=rotor_model == "full",
    )


# ----------------------------------------------------------------------------- workspaces


class Workspace:
    """Scratch arrays reused from chunk to chunk: ``get(name, shape, dtype)`` returns the same
    memory for the same name and dtype (uninitialised; grown when a larger shape is asked for).

    A chunk's arrays are 0.1-1 MB; allocated afresh for every chunk, glibc serves them from
    fresh ``mmap`` pages or trims them off the heap when they are freed, and every chunk then
    page-faults its working memory in again (40-70 % of B and C with glibc's default
    settings, docs/performance.md "The library path"). Taking them from a workspace that
    lives across the chunks and calls avoids it without any process-wide setting.
    Names are unique per live array; B and C, never live at once, share theirs (``"IcS"``,
    ``"Scols"``, ``"cols"``, ``"nn"``), and ``"s33"`` (3, 3, n, N) is a transient scratch
    that no function holds across a call. The Panda's workspace is ~6 MB for B, ~15 MB once
    every function ran (:func:`refmodel.fast.release_workspace` frees it). Not thread-safe:
    one workspace per thread (:func:`refmodel.fast.workspace`). Every function here takes
    ``ws=None``: then a fresh one (nothing kept).
    """

    #: Arrays larger than this (bytes) are not kept: allocated per call, as their first-touch
    #: cost is small against the work on them, and a huge robot's n x n arrays do not stay.
    KEEP_MAX = 16 << 20

    def __init__(self) -> None:
        self._buffers: dict[tuple[str, np.dtype], NDArray] = {}

    def get(self, name: str, shape: tuple[int, ...], dtype: DTypeLike = float) -> NDArray:
        """A C-contiguous array of ``shape`` and ``dtype``, the same memory on every call for ``name``
        (valid until the next call for ``name``)."""
        dt = np.dtype(dtype)
        size = math.prod(shape)
        if size * dt.itemsize > self.KEEP_MAX:
            return np.empty(shape, dtype=dt)
        key = (name, dt)
        buf = self._buffers.get(key)
        if buf is None or buf.size < size:
            buf = self._buffers[key] = np.empty(size, dtype=dt)
        return buf[:size].reshape(shape)

    @property
    def nbytes(self) -> int:
        """Memory held, in bytes."""
        return sum(b.nbytes for b in self._buffers.values())


def _ws(ws: Workspace | None) -> Workspace:
    return Workspace() if ws is None else ws


# ----------------------------------------------------------------------------- 3-vector algebra


def cross(a: NDArray, b: NDArray, out: NDArray | None = None, tmp: NDArray | None = None) -> NDArray:
    """a x b for vectors on axis 0 (shape (3, ...)), broadcasting the other axes; into ``out``
    (which must not overlap a or b), with ``tmp`` (the shape of one component) as scratch."""
    if out is None:
        out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=np.result_type(a, b))
    if tmp is None:
        tmp = np.empty(out.shape[1:], dtype=out.dtype)
    for r, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):  # (a x b)_r = a_i b_j - a_j b_i
        o = out[r]
        np.multiply(a[i], b[j], out=o)
        o -= np.multiply(a[j], b[i], out=tmp)
    return out


def dot(a: NDArray, b: NDArray, out: NDArray | None = None, tmp: NDArray | None = None) -> NDArray:
    """a^T b for vectors on axis 0: shape a.shape[1:] (into ``out``, ``tmp`` of that shape as scratch)."""
    out = np.multiply(a[0], b[0], out=out)
    for c in range(1, len(a)):
        out += np.multiply(a[c], b[c], out=tmp)
    return out


def matvec(A: NDArray, x: NDArray, out: NDArray | None = None, tmp: NDArray | None = None) -> NDArray:
    """A x for 3x3 matrices (3, 3, ...) and vectors (3, ...) (into ``out``, ``tmp`` of its shape)."""
    out = np.multiply(A[:, 0], x[0], out=out)
    for c in (1, 2):
        out += np.multiply(A[:, c], x[c], out=tmp)
    return out


@functools.lru_cache(maxsize=64)
def _ones_triangle(n: int, upper: bool) -> NDArray:
    """The (n, n) matrix of ones on and above (``upper``) or on and below the diagonal."""
    T = np.triu(np.ones((n, n))) if upper else np.tril(np.ones((n, n)))
    T.flags.writeable = False
    return T


def suffix_sum(x: NDArray, out: NDArray | None = None) -> NDArray:
    """Composite over bodies: y_i = sum_{k>=i} x_k along the body axis, -2 (axis 0 of an (n,)
    array), into ``out`` (not overlapping x). One matrix product by the triangle of ones: a
    loop over bodies adds strided (c, N) slices, 2-4x slower; np.cumsum along that axis ~5x."""
    if x.ndim == 1:
        return np.cumsum(x[::-1])[::-1].copy()
    return np.matmul(_ones_triangle(x.shape[-2], True), x, out=out)


def prefix_sum(x: NDArray, out: NDArray | None = None) -> NDArray:
    """Along the chain: y_i = sum_{k<=i} x_k along the body axis, -2 (into ``out``, not overlapping x)."""
    return np.matmul(_ones_triangle(x.shape[-2], False), x, out=out)


def rows(x: NDArray, out: NDArray | None = None) -> NDArray:
    """(c, n, N) -> (N, n, c), contiguous: the body quantities as rows of a batched matrix."""
    if out is None:
        return np.ascontiguousarray(x.transpose(2, 1, 0))
    np.copyto(out, x.transpose(2, 1, 0))
    return out


def columns(x: NDArray, out: NDArray | None = None) -> NDArray:
    """(c, n, N) -> (N, c, n), contiguous: the body quantities as columns (matmul is several
    times faster on contiguous operands)."""
    if out is None:
        return np.ascontiguousarray(x.transpose(2, 0, 1))
    np.copyto(out, x.transpose(2, 0, 1))
    return out


# ----------------------------------------------------------------------------- kinematics


@dataclass
class Frames:
    """Poses of a chunk: ``X`` (n, 4, 3, N) body frames (columns x, y, z, p in base axes),
    ``z`` (3, n, N) joint axes z_{j-1} (the z column of body j: a joint moves along its z),
    ``p`` (3, n, N) joint origins p_{j-1}, ``ee`` (4, 3, N) end-effector frame (None when
    not asked for)."""

    X: NDArray
    z: NDArray
    p: NDArray
    ee: NDArray | None


def frames(ch: Chain, qT: NDArray, ws: Workspace | None = None, ee: bool = True) -> Frames:
    """Direct kinematics X_j = X_{j-1} placement_j Jz(q_j) (Siciliano 2.9) for qT (n, N)."""
    ws = _ws(ws)
    n, N = qT.shape
    dt = np.result_type(qT, float)
    X = ws.get("frames.X", (n, 4, 3, N), dt)
    sxy, t1 = ws.get("frames.sxy", (2, 3, N), dt), ws.get("frames.t1", (3, N), dt)
    c, s = np.cos(qT, out=ws.get("frames.cos", (n, N), dt)), np.sin(qT, out=ws.get("frames.sin", (n, N), dt))
    for j in range(n):
        Xj = X[j]
        if j == 0:
            Xj[...] = ch.PT[0][:, :3, None]  # base placement: the same for every sample
        else:  # X_{j-1} placement_j: the columns times placement^T, one matrix product
            np.matmul(ch.PT[j], X[j - 1].reshape(4, 3 * N), out=Xj.reshape(4, 3 * N))
        if ch.revolute[j]:  # columns of R Rz(q): x' = c x + s y, y' = c y - s x
            xy = Xj[:2]  # x and y together: one contiguous (2, 3, N) block
            np.multiply(s[j], xy, out=sxy)
            xy *= c[j]
            xy[0] += sxy[1]
            xy[1] -= sxy[0]
        else:  # Tz(q): p' = p + q z
            Xj[3] += np.multiply(qT[j], Xj[2], out=t1)
    zp = ws.get("frames.zp", (2, 3, n, N), dt)
    np.copyto(zp, X[:, 2:4].transpose(1, 2, 0, 3))
    z, p = zp[0], zp[1]
    for k in np.flatnonzero(~ch.revolute):  # joint origins: the body origins, less the prismatic travel
        p[:, k] -= qT[k] * z[:, k]
    T_ee = (ch.PT_ee @ X[-1].reshape(4, 3 * N)).reshape(4, 3, N) if ee else None
    return Frames(X, z, p, T_ee)


def motion_subspaces(ch: Chain, F: Frames, ws: Workspace | None = None) -> NDArray:
    """S_j = [z_j; p_j x z_j] (revolute) or [0; z_j] (prismatic), shape (6, n, N)."""
    ws = _ws(ws)
    z = F.z
    _, n, N = z.shape
    S = ws.get("S", (6, n, N), z.dtype)
    np.copyto(S[:3], z)
    cross(F.p, z, out=S[3:], tmp=ws.get("S.t", (n, N), z.dtype))
    for k in np.flatnonzero(~ch.revolute):
        S[:3, k] = 0.0
        S[3:, k] = z[:, k]
    return S


def jacobian_columns(ch: Chain, F: Frames, ws: Workspace | None = None, out: NDArray | None = None) -> NDArray:
    """Geometric Jacobian of p_e (Siciliano 3.1), shape (N, 6, n): [z x (p_e - p); z] or [z; 0]
    (into ``out``)."""
    assert F.ee is not None
    ws = _ws(ws)
    z = F.z
    _, n, N = z.shape
    J = ws.get("J", (6, n, N), z.dtype)
    r = np.subtract(F.ee[3][:, None, :], F.p, out=ws.get("J.r", (3, n, N), z.dtype))  # p_e - p
    cross(z, r, out=J[:3], tmp=ws.get("J.t", (n, N), z.dtype))
    np.copyto(J[3:], z)
    for k in np.flatnonzero(~ch.revolute):
        J[:3, k] = z[:, k]
        J[3:, k] = 0.0
    return columns(J, out)


# ----------------------------------------------------------------------------- inertias


@dataclass
class Inertias:
    """Spatial inertias of the bodies about O in base axes: ``m`` (n,), ``h`` (3, n, N) = m c,
    ``I`` (3, 3, n, N) rotational inertia about O."""

    m: NDArray
    h: NDArray
    I: NDArray

    def apply(self, a: NDArray, out: NDArray | None = None, ws: Workspace | None = None) -> NDArray:
        """I a for motions a (6, n, N): [I_O w + h x u; m u - h x w], shape (6, n, N) (into ``out``)."""
        ws = _ws(ws)
        w, u = a[:3], a[3:]
        dt = np.result_type(a, self.h)
        if out is None:
            out = np.empty(a.shape, dtype=dt)
        t3, t1 = ws.get("apply.t3", w.shape, dt), ws.get("apply.t1", w.shape[1:], dt)
        top, bottom = out[:3], out[3:]
        matvec(self.I, w, out=top, tmp=t3)
        top += cross(self.h, u, out=t3, tmp=t1)
        np.multiply(self.m[:, None], u, out=bottom)
        bottom -= cross(self.h, w, out=t3, tmp=t1)
        return out

    def composite(self, ws: Workspace | None = None) -> Inertias:
        """I^c_i = sum_{k>=i} I_k (all in the same frame: plain sums)."""
        ws = _ws(ws)
        return Inertias(suffix_sum(self.m), suffix_sum(self.h, ws.get("comp.h", self.h.shape, self.h.dtype)),
                        suffix_sum(self.I, ws.get("comp.I", self.I.shape, self.I.dtype)))


def centres_of_mass(ch: Chain, F: Frames, ws: Workspace | None = None) -> NDArray:
    """World centres of mass c_k = p_k + R_k c_b (3, n, N)."""
    ws = _ws(ws)
    n, _, _, N = F.X.shape
    c = ws.get("com.nc", (n, 3, N), F.X.dtype)
    np.matmul(ch.com_h[:, None, :], F.X.reshape(n, 4, 3 * N), out=c.reshape(n, 1, 3 * N))
    out = ws.get("com.c", (3, n, N), F.X.dtype)
    np.copyto(out, c.transpose(1, 0, 2))
    return out


def inertias(ch: Chain, F: Frames, ws: Workspace | None = None) -> Inertias:
    """Body spatial inertias about O: I_O = R I_c R^T + m (c^T c 1 - c c^T), h = m c, by the
    principal axes (module docstring)."""
    ws = _ws(ws)
    n, _, _, N = F.X.shape
    dt = F.X.dtype
    G = ws.get("in.G", (n, 3, 3, N), dt)  # a_1, a_2, c of every body
    np.matmul(ch.axes_h, F.X.reshape(n, 4, 3 * N), out=G.reshape(n, 3, 3 * N))
    Gc = ws.get("in.Gc", (3, 3, n, N), dt)
    np.copyto(Gc, G.transpose(1, 2, 0, 3))
    a1, a2, c = Gc
    h = np.multiply(ch.mass[:, None], c, out=ws.get("in.h", (3, n, N), dt))
    I = ws.get("in.I", (3, 3, n, N), dt)
    t1 = ws.get("in.t1", (n, N), dt)
    for a in range(3):
        for b in range(a, 3):
            o = I[a, b]
            np.multiply(a1[a], a1[b], out=o)
            o += np.multiply(a2[a], a2[b], out=t1)
            o -= np.multiply(h[a], c[b], out=t1)  # - m c c^T
    s = dot(h, c, out=ws.get("in.s", (n, N), dt), tmp=t1)
    s += ch.inertia_min[:, None]  # (d_0 + m c^T c) 1
    for a in range(3):
        I[a, a] += s
        for b in range(a + 1, 3):
            np.copyto(I[b, a], I[a, b])
    return Inertias(ch.mass, h, I)


# ----------------------------------------------------------------------------- algorithms


def _symmetric_from_upper(U: NDArray, out: NDArray | None = None) -> NDArray:
    """Matrix (N, n, n) whose upper triangle (diagonal included) is that of U, mirrored (into ``out``,
    which must not overlap U; row by row: a masked copy is ~2.5x slower)."""
    if out is None:
        out = np.empty_like(U)
    np.copyto(out, U)
    for i in range(1, U.shape[-1]):
        out[:, i, :i] = U[:, :i, i]
    return out


def _add_diagonal(M: NDArray, d: NDArray) -> None:
    """M[:, i, i] += d[i] for M (N, n, n) (nothing to do where d_i = 0)."""
    for i in np.flatnonzero(d):
        M[:, i, i] += d[i]


def _gram(L: NDArray, R: NDArray, out: NDArray) -> NDArray:
    """out[s] = L[s]^T R[s] for columns L (N, c, n) and R (N, c, m): one batched product (BLAS takes
    the transposed operand as it is; a transposing copy of L to rows would cost more)."""
    return np.matmul(L.swapaxes(1, 2), R, out=out)


def inertia_matrix(ch: Chain, F: Frames, S: NDArray, Ib: Inertias, ws: Workspace | None = None,
                   out: NDArray | None = None) -> NDArray:
    """CRBA (RBDA 6.2): b_ji = S_j^T I^c_i S_i (j <= i) plus rotor terms, shape (N, n, n) (into
    ``out``, C-contiguous)."""
    ws = _ws(ws)
    _, n, N = S.shape
    dt = np.result_type(S, Ib.h)
    Fc = Ib.composite(ws).apply(S, ws.get("IcS", (6, n, N), dt), ws)  # I^c_i S_i, (6, n, N)
    U = ws.get("nn", (N, n, n), dt)
    _gram(columns(S, ws.get("Scols", (N, 6, n), S.dtype)), columns(Fc, ws.get("cols", (N, 6, n), dt)), U)
    B = _symmetric_from_upper(U, out)
    _add_diagonal(B, ch.armature)
    if ch.full and len(ch.rotor_joint):
        z = F.z
        zang = S[:3]
        for r, i in enumerate(ch.rotor_joint):  # b_ij = b_ji += beta z_i^T z_j, revolute j < i
            col = ch.rotor_beta[r] * dot(z[:, i, None], zang[:, :i])  # (i, N)
            B[:, i, :i] += col.T
            B[:, :i, i] += col.T
    return B


def gravity(ch: Chain, F: Frames, S: NDArray | None = None, h: NDArray | None = None,
            ws: Workspace | None = None) -> NDArray:
    """g_i = S_i^T [-h^c_i x g0; -m^c_i g0] (RNEA with qd = qdd = 0), shape (N, n)."""
    ws = _ws(ws)
    if S is None:
        S = motion_subspaces(ch, F, ws)
    _, n, N = S.shape
    dt = np.result_type(S, F.X)
    if h is None:
        h = np.multiply(ch.mass[:, None], centres_of_mass(ch, F, ws), out=ws.get("g.h", (3, n, N), dt))
    g0 = ch.gravity[:, None, None]
    hc = suffix_sum(h, ws.get("g.hc", (3, n, N), dt))
    t1 = ws.get("g.t1", (n, N), dt)
    g = dot(S[:3], cross(hc, g0, out=ws.get("g.t3", (3, n, N), dt), tmp=t1), out=ws.get("g.g", (n, N), dt), tmp=t1)
    np.negative(g, out=g)
    b = dot(S[3:], g0, out=ws.get("g.b", (n, N), dt), tmp=t1)
    b *= suffix_sum(ch.mass)[:, None]
    g -= b  # -S_ang^T (h^c x g0) - m^c S_lin^T g0
    return np.ascontiguousarray(g.T)


def velocities(S: NDArray, qdT: NDArray, ws: Workspace | None = None) -> tuple[NDArray, NDArray]:
    """Body velocities v_k = sum_{j<=k} S_j qd_j and Psi_j = v_j x S_j, each (6, n, N)."""
    ws = _ws(ws)
    dt = np.result_type(S, qdT)
    v = prefix_sum(np.multiply(S, qdT, out=ws.get("vel.Sqd", S.shape, dt)), ws.get("vel.v", S.shape, dt))
    return v, motion_cross(v, S, ws.get("vel.Psi", S.shape, dt), ws)


def motion_cross(v: NDArray, m: NDArray, out: NDArray | None = None, ws: Workspace | None = None) -> NDArray:
    """v x m = [w x m_w; w x m_u + u x m_w] for motions on axis 0 (size 6) (into ``out``)."""
    ws = _ws(ws)
    w, u = v[:3], v[3:]
    mw, mu = m[:3], m[3:]
    if out is None:
        out = np.empty(np.broadcast_shapes(v.shape, m.shape), dtype=np.result_type(v, m))
    t3, t1 = ws.get("mf.t3", out[3:].shape, out.dtype), ws.get("mf.t1", out.shape[1:], out.dtype)
    cross(w, mw, out=out[:3], tmp=t1)
    lin = cross(w, mu, out=out[3:], tmp=t1)
    lin += cross(u, mw, out=t3, tmp=t1)
    return out


def force_cross(v: NDArray, f: NDArray, out: NDArray | None = None, ws: Workspace | None = None) -> NDArray:
    """v x* f = [w x n + u x f; w x f] for a motion v and a force f = [n; f] (into ``out``)."""
    ws = _ws(ws)
    w, u = v[:3], v[3:]
    fn, ff = f[:3], f[3:]
    if out is None:
        out = np.empty(np.broadcast_shapes(v.shape, f.shape), dtype=np.result_type(v, f))
    t3, t1 = ws.get("mf.t3", out[3:].shape, out.dtype), ws.get("mf.t1", out.shape[1:], out.dtype)
    ang = cross(w, fn, out=out[:3], tmp=t1)
    ang += cross(u, ff, out=t3, tmp=t1)
    cross(w, ff, out=out[3:], tmp=t1)
    return out


def rnea(ch: Chain, F: Frames, S: NDArray, Ib: Inertias, qdT: NDArray, qddT: NDArray | None,
         ws: Workspace | None = None) -> NDArray:
    """tau = B qdd + C qd + g by RNEA (RBDA 5.3), rotors included; ``qddT`` None means 0. (N, n)."""
    ws = _ws(ws)
    v, Psi = velocities(S, qdT, ws)
    dt = np.result_type(v, Ib.h, qddT if qddT is not None else v)
    acc = np.multiply(Psi, qdT, out=ws.get("rnea.acc", S.shape, dt))
    if qddT is not None:
        acc += np.multiply(S, qddT, out=ws.get("rnea.t", S.shape, dt))
    a = prefix_sum(acc, ws.get("rnea.a", S.shape, dt))
    a[3:] -= ch.gravity[:, None, None]  # a_0 = [0; -g0]: gravity as a base acceleration
    f = Ib.apply(a, ws.get("rnea.f", S.shape, dt), ws)
    f += force_cross(v, Ib.apply(v, ws.get("rnea.Iv", S.shape, dt), ws), ws.get("rnea.t", S.shape, dt), ws)
    tau_rotor = None
    if ch.full and len(ch.rotor_joint):
        i = ch.rotor_joint
        beta = ch.rotor_beta[:, None]
        z_i = F.z[:, i]
        w_p = v[:3, i - 1]  # angular velocity of the parent body i-1
        reaction = qdT[i] * cross(w_p, z_i)
        if qddT is not None:
            reaction += qddT[i] * z_i
        f[:3, i - 1] += beta * reaction
        tau_rotor = ch.rotor_beta[:, None] * dot(z_i, a[:3, i - 1])  # k_r qdd_i part: the armature below
    tau = dot(S, suffix_sum(f, ws.get("rnea.fc", S.shape, dt)))  # (n, N)
    if qddT is not None:
        tau += ch.armature[:, None] * qddT
    if tau_rotor is not None:
        tau[ch.rotor_joint] += tau_rotor
    return np.ascontiguousarray(tau.T)


def coriolis_matrix(ch: Chain, F: Frames, S: NDArray, Ib: Inertias, qdT: NDArray, ws: Workspace | None = None,
                    out: NDArray | None = None) -> NDArray:
    """Christoffel-consistent C(q, qd) by the body factorisation (module docstring), (N, n, n)
    (into ``out``, C-contiguous)."""
    ws = _ws(ws)
    v, Psi = velocities(S, qdT, ws)
    _, n, N = S.shape
    dt = np.result_type(v, Ib.h)
    w, u = v[:3], v[3:]
    h, I = Ib.h, Ib.I
    t3, t1 = ws.get("C.t3", (3, n, N), dt), ws.get("C.t1", (n, N), dt)
    # momentum [k; l] = I v and X = W I - I W - (U H + H U) of every body
    k = matvec(I, w, out=ws.get("C.k", (3, n, N), dt), tmp=t3)
    k += cross(h, u, out=t3, tmp=t1)
    l = np.multiply(Ib.m[:, None], u, out=ws.get("C.l", (3, n, N), dt))
    l -= cross(h, w, out=t3, tmp=t1)
    At = cross(w[:, None], I, out=ws.get("C.At", (3, 3, n, N), dt), tmp=ws.get("C.t33", (3, n, N), dt))  # W I
    At -= np.multiply(u[:, None], h[None], out=ws.get("s33", (3, 3, n, N), dt))  # less P, U H + H U = P + P^T
    X = np.add(At, np.swapaxes(At, 0, 1), out=ws.get("C.X", (3, 3, n, N), dt))  # W I - I W = At + At^T
    uh2 = dot(u, h, out=ws.get("C.uh", (n, N), dt), tmp=t1)
    uh2 *= 2.0
    for a in range(3):
        X[a, a] += uh2
    if ch.full and len(ch.rotor_joint):  # rotor momentum beyond the rigid spin tensor
        i = ch.rotor_joint
        k[:, i - 1] += ch.rotor_beta[:, None] * qdT[i] * F.z[:, i]
    Ic = Ib.composite(ws)
    Xc = suffix_sum(X, At)  # At is spent
    kc, lc = suffix_sum(k, ws.get("C.kc", k.shape, dt)), suffix_sum(l, ws.get("C.lc", l.shape, dt))
    zang, slin = S[:3], S[3:]
    Xz = matvec(Xc, zang, out=ws.get("C.Xz", (3, n, N), dt), tmp=t3)
    Xz *= 0.5
    kz = cross(kc, zang, out=ws.get("C.kz", (3, n, N), dt), tmp=t1)
    kz *= 0.5
    f1 = Ic.apply(Psi, ws.get("C.f1", (6, n, N), dt), ws)
    f1[:3] += np.subtract(Xz, kz, out=t3)  # B^c S: [T^c z; -l^c x z], T^c = 1/2 X^c - 1/2 [k^c]x
    f1[3:] -= cross(lc, zang, out=t3, tmp=t1)
    lower_left = ws.get("C.lleft", (N, 9, n), dt)  # columns [I^c_i S_i; angular part of B^cT_i S_i]
    columns(Ic.apply(S, ws.get("IcS", (6, n, N), dt), ws), lower_left[:, :6])
    f3 = np.add(Xz, kz, out=Xz)  # angular part of B^cT S: T^cT z + l^c x s
    f3 += cross(lc, slin, out=t3, tmp=t1)
    columns(f3, lower_left[:, 6:])
    lower_cols = ws.get("C.lcols", (N, 9, n), dt)  # columns [Psi_j; z_j]
    columns(Psi, lower_cols[:, :6])
    columns(zang, lower_cols[:, 6:])
    C = np.empty((N, n, n), dtype=dt) if out is None else out
    _gram(columns(S, ws.get("Scols", (N, 6, n), S.dtype)), columns(f1, ws.get("cols", (N, 6, n), dt)),
          C)  # upper triangle: [j, i] = S_j^T f1_i
    lower = _gram(lower_left, lower_cols, ws.get("nn", (N, n, n), dt))  # [i, j], i > j
    for row in range(1, n):
        C[:, row, :row] = lower[:, row, :row]
    if ch.full and len(ch.rotor_joint):
        z = F.z
        psi_w = Psi[:3]
        for r, i in enumerate(ch.rotor_joint):
            beta = ch.rotor_beta[r]
            t = 0.5 * beta * cross(w[:, i - 1], z[:, i])  # (3, N)
            tz = dot(t[:, None], zang[:, :i])  # (i, N)
            C[:, i, :i] += (beta * dot(z[:, i, None], psi_w[:, :i]) + tz).T
            C[:, :i, i] += tz.T
    return C
