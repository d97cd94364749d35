"""The fast batched reference: the quantities of :mod:`refmodel.lagrange`, :mod:`refmodel.coriolis`,
:mod:`refmodel.dynamics`, :mod:`refmodel.kinematics` and :mod:`refmodel.jacobians` by the
recursive algorithms of :mod:`refmodel.recursive`, vectorised over the batch.

Same signatures, conventions, units and shapes as the literal functions (``q`` of shape
(..., n) gives B of shape (..., n, n)), same rotor models (``"full"`` and ``"armature"``,
both exact here), and the same results to rounding (tests/test_fast_reference.py checks
every function against the literal one to 1e-12 relative on random and bundled robots).
The literal functions stay the textbook reference; these are what a large cross-check
runs on. Complexity per sample: O(n) for fk, g, bias and tau; O(n^2) for J, B and C
(against O(n^3) for the literal B and O(n^4) for the literal C).

Batches are processed in chunks of :func:`chunk_size` samples (:data:`CHUNK` for a 7-joint
robot; loops over joints, never over samples), which bounds the working memory to a few MB
per chunk whatever the batch size. A chunk's arrays live in a per-thread
:class:`refmodel.recursive.Workspace` (:func:`workspace`) reused from chunk to chunk and
call to call, so that the bench figures need no process-wide allocator setting
(docs/performance.md, "The library path"); results are always fresh arrays.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel import recursive as rc
from refmodel import statics
from refmodel._arrays import as_batch
from refmodel.dynamics import friction
from refmodel.kinematics import check_q
from refmodel.lagrange import RotorModel, check_rotor_model
from refmodel.robot import Robot

#: Samples per chunk for a 7-joint robot; n joints get CHUNK * 7 // n (:func:`chunk_size`), so
#: that a chunk's (n, N) arrays have the same size whatever n: large enough that numpy's
#: per-call overhead is amortised, small enough that the working set stays a few MB.
CHUNK = 1024


def chunk_size(n: int) -> int:
    """Samples per chunk for a robot of n joints (n = 2: 3584, 7: 1024, 32: 224)."""
    return max(1, CHUNK * 7 // max(n, 1))


_CACHE: dict[tuple[int, str], tuple[Robot, rc.Chain]] = {}


def chain_of(robot: Robot, rotor_model: RotorModel = "full") -> rc.Chain:
    """The constants of ``robot`` for the recursive algorithms (cached per robot object)."""
    check_rotor_model(rotor_model)
    key = (id(robot), rotor_model)
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is robot:
        return hit[1]
    if len(_CACHE) >= 64:
        _CACHE.pop(next(iter(_CACHE)))
    ch = rc.chain(robot, rotor_model)
    _CACHE[key] = (robot, ch)  # the robot is kept alive, so its id is not reused meanwhile
    return ch


_LOCAL = threading.local()


def workspace() -> rc.Workspace:
    """This thread's workspace (threads each get their own: a Dask worker may run tasks in threads)."""
    ws: rc.Workspace | None = getattr(_LOCAL, "ws", None)
    if ws is None:
        ws = _LOCAL.ws = rc.Workspace()
    return ws


def release_workspace() -> None:
    """Free this thread's workspace (a few MB for the Panda; it is rebuilt on the next call)."""
    _LOCAL.ws = None


def _run(arrays: list[NDArray], tail: tuple[int, ...], fn: Callable[..., None]) -> NDArray:
    """``fn(ws, dst, *chunks)`` over the flattened, broadcast batch, chunk by chunk; each chunk is
    transposed to (n, N) (batch last); ``fn`` writes its (N, *tail) result into ``dst`` (a
    C-contiguous slice of the result); result (..., *tail)."""
    lead = np.broadcast_shapes(*(a.shape[:-1] for a in arrays))
    flat = [np.broadcast_to(a, lead + a.shape[-1:]).reshape(-1, a.shape[-1]) for a in arrays]
    total = flat[0].shape[0]
    dtype = np.result_type(*flat, float)
    out = np.empty((total,) + tail, dtype=dtype)
    ws = workspace()
    step = chunk_size(flat[0].shape[-1])
    for start in range(0, total, step):
        stop = min(start + step, total)
        chunks = []
        for i, a in enumerate(flat):
            c = ws.get(f"input{i}", (a.shape[1], stop - start), a.dtype)
            np.copyto(c, a[start:stop].T)
            chunks.append(c)
        fn(ws, out[start:stop], *chunks)
    return out.reshape(lead + tail)


def fk(robot: Robot, q: ArrayLike) -> NDArray:
    """End-effector pose T_e^b(q), shape (..., 4, 4) (as :func:`refmodel.kinematics.fk`)."""
    q = check_q(robot, q)
    ch = chain_of(robot)

    def one(ws: rc.Workspace, T: NDArray, qT: NDArray) -> None:
        ee = rc.frames(ch, qT, ws).ee  # (4, 3, N)
        assert ee is not None
        T[:, :3, :] = np.moveaxis(ee, -1, 0).swapaxes(-1, -2)
        T[:, 3, :3] = 0.0
        T[:, 3, 3] = 1.0

    return _run([q], (4, 4), one)


def jacobian(robot: Robot, q: ArrayLike) -> NDArray:
    """Geometric Jacobian J(q) of p_e in base axes, shape (..., 6, n) (as :func:`refmodel.jacobians.jacobian`)."""
    q = check_q(robot, q)
    ch = chain_of(robot)
    def one(ws: rc.Workspace, J: NDArray, qT: NDArray) -> None:
        rc.jacobian_columns(ch, rc.frames(ch, qT, ws), ws, J)

    return _run([q], (6, robot.n), one)


def inertia_matrix(robot: Robot, q: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """B(q) by the composite-rigid-body algorithm, shape (..., n, n) (as :func:`refmodel.lagrange.inertia_matrix`)."""
    q = check_q(robot, q)
    ch = chain_of(robot, rotor_model)

    def one(ws: rc.Workspace, B: NDArray, qT: NDArray) -> None:
        F = rc.frames(ch, qT, ws, ee=False)
        rc.inertia_matrix(ch, F, rc.motion_subspaces(ch, F, ws), rc.inertias(ch, F, ws), ws, B)

    return _run([q], (robot.n, robot.n), one)


def coriolis_matrix(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """Christoffel C(q, qd), shape (..., n, n) (as :func:`refmodel.coriolis.coriolis_matrix`)."""
    q, qd = check_q(robot, q), check_q(robot, qd, "qd")
    ch = chain_of(robot, rotor_model)

    def one(ws: rc.Workspace, C: NDArray, qT: NDArray, qdT: NDArray) -> None:
        F = rc.frames(ch, qT, ws, ee=False)
        rc.coriolis_matrix(ch, F, rc.motion_subspaces(ch, F, ws), rc.inertias(ch, F, ws), qdT, ws, C)

    return _run([q, qd], (robot.n, robot.n), one)


def gravity(robot: Robot, q: ArrayLike) -> NDArray:
    """g(q) = (dU/dq)^T, shape (..., n) (as :func:`refmodel.lagrange.gravity`)."""
    q = check_q(robot, q)
    ch = chain_of(robot)
    def one(ws: rc.Workspace, g: NDArray, qT: NDArray) -> None:
        g[...] = rc.gravity(ch, rc.frames(ch, qT, ws, ee=False), ws=ws)

    return _run([q], (robot.n,), one)


def _rnea(robot: Robot, rotor_model: RotorModel, arrays: list[NDArray]) -> NDArray:
    """RNEA on (q, qd) or (q, qd, qdd) batches (qdd missing: 0), shape (..., n)."""
    ch = chain_of(robot, rotor_model)

    def one(ws: rc.Workspace, tau: NDArray, qT: NDArray, qdT: NDArray, qddT: NDArray | None = None) -> None:
        F = rc.frames(ch, qT, ws, ee=False)
        tau[...] = rc.rnea(ch, F, rc.motion_subspaces(ch, F, ws), rc.inertias(ch, F, ws), qdT, qddT, ws)

    return _run(arrays, (robot.n,), one)


def bias(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """C(q, qd) qd + g(q) by RNEA with qdd = 0, shape (..., n) (as :func:`refmodel.dynamics.bias`)."""
    q, qd = check_q(robot, q), check_q(robot, qd, "qd")
    return _rnea(robot, rotor_model, [q, qd])


def static_torque(robot: Robot, q: ArrayLike, gamma: ArrayLike) -> NDArray:
    """tau = J^T(q) gamma_e with the recursive J, shape (..., n): :func:`refmodel.statics.static_torque`."""
    return statics.static_torque(robot, q, gamma, jacobian=jacobian)


def nonlinear_torque(robot: Robot, q: ArrayLike, qd: ArrayLike, h_e: ArrayLike | None = None,
                     rotor_model: RotorModel = "full") -> NDArray:
    """tau' = C qd + F_v qd + F_s sgn(qd) + g + J^T h_e, shape (..., n)."""
    t = bias(robot, q, qd, rotor_model) + friction(robot, qd)
    if h_e is not None:
        t = t + static_torque(robot, q, as_batch("h_e", h_e, (6,)))
    return t


def inverse_dynamics(robot: Robot, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, h_e: ArrayLike | None = None,
                     rotor_model: RotorModel = "full") -> NDArray:
    """tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g + J^T h_e by RNEA, shape (..., n)."""
    q, qd, qdd = check_q(robot, q), check_q(robot, qd, "qd"), check_q(robot, qdd, "qdd")
    tau = _rnea(robot, rotor_model, [q, qd, qdd]) + friction(robot, qd)
    if h_e is not None:
        tau = tau + static_torque(robot, q, as_batch("h_e", h_e, (6,)))
    return tau


def forward_dynamics(robot: Robot, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, h_e: ArrayLike | None = None,
                     rotor_model: RotorModel = "full") -> NDArray:
    """qdd = B^-1 (tau - tau'), B by CRBA and tau' by RNEA, solved per sample, shape (..., n)."""
    tau = check_q(robot, tau, "tau")
    B = inertia_matrix(robot, q, rotor_model)
    rhs = tau - nonlinear_torque(robot, q, qd, h_e, rotor_model)
    return np.linalg.solve(B, rhs[..., None])[..., 0]


def kinetic_energy(robot: Robot, q: ArrayLike, qd: ArrayLike, rotor_model: RotorModel = "full") -> NDArray:
    """T = 1/2 qd^T B(q) qd, shape (...)."""
    qd = check_q(robot, qd, "qd")
    return 0.5 * np.einsum("...i,...ij,...j->...", qd, inertia_matrix(robot, q, rotor_model), qd)


def potential_energy(robot: Robot, q: ArrayLike) -> NDArray:
    """U(q) = -sum (m_l g0^T p_l + m_m g0^T p_m), shape (...) (as :func:`refmodel.lagrange.potential_energy`)."""
    q = check_q(robot, q)
    ch = chain_of(robot)
    U0 = robot.base_rotor_potential  # rotor 1 is on the fixed base, in none of the augmented bodies

    def one(ws: rc.Workspace, U: NDArray, qT: NDArray) -> None:
        c = rc.centres_of_mass(ch, rc.frames(ch, qT, ws, ee=False), ws)  # (3, n, N)
        U[...] = -np.einsum("k,akN,a->N", ch.mass, c, ch.gravity) + U0

    return _run([q], (), one)
