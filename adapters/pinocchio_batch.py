"""Batched evaluation for :class:`adapters.pinocchio_.PinocchioEngine` (``batched=True``).

Every function takes the engine and arrays of shape (N, n) (one configuration per row)
and returns (N, ...). What is evaluated is exactly what the per-call methods evaluate, the
same conventions converted the same way (see :mod:`adapters.pinocchio_`); what changes is
the cost around each call:

- rnea-based quantities (bias = rnea(q, qd, 0), g = rnea(q, 0, 0), tau = rnea + friction)
  and the armature model's forward dynamics go through Pinocchio's thread pool:
  ``pin.rneaInParallel(num_threads, pool, q, v, a, out)`` and ``pin.abaInParallel`` with a
  ``pin.ModelPool``, on (n, N) arrays (one configuration per *column*; checked by
  experiment with pin 4.1, see tests/test_batched_adapters.py);
- the others (crba, computeCoriolisMatrix, computeFrameJacobian, forwardKinematics +
  updateFramePlacement, computeStaticTorque, the energies) are one bare Pinocchio call per
  sample, arguments checked once for the whole batch, results written into one preallocated array, the symmetrisation of
  B done once on the batch.

Pinocchio 4.1's abaInParallel crashes the process on models with mimic joints (the full
rotor model), and its serial aba refuses them; there forward dynamics solves
B qdd = tau - F - h per sample, as the per-call method does.
"""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from adapters import batching
from adapters.pinocchio_ import PinocchioEngine, _translate
from refmodel._arrays import as_batch
from refmodel.errors import ShapeError

#: Threads of the parallel algorithms (the machine's cores).
NUM_THREADS = max(1, min(8, os.cpu_count() or 1))


def _rows(engine: PinocchioEngine, name: str, x: NDArray, size: int | None = None) -> NDArray:
    size = engine.robot.n if size is None else size
    arr = as_batch(name, x, (size,))
    if arr.ndim != 2:
        raise ShapeError(f"{name}: expected a batch of shape (N, {size}), got {arr.shape}")
    return np.ascontiguousarray(arr)


def _same_length(*arrays: NDArray) -> None:
    if len({len(a) for a in arrays}) > 1:
        raise ShapeError(f"batch sizes differ: {[a.shape for a in arrays]}")


def _pool(engine: PinocchioEngine) -> pin.ModelPool:
    pool = getattr(engine, "_model_pool", None)
    if pool is None:
        pool = pin.ModelPool(engine.model, NUM_THREADS)
        engine._model_pool = pool
    return pool


def _rnea(engine: PinocchioEngine, Q: NDArray, V: NDArray, A: NDArray) -> NDArray:
    """rnea(q, v, a) per row, in parallel: (N, n)."""
    out = np.empty((engine.robot.n, len(Q)), order="F")
    with _translate("rneaInParallel"):
        pin.rneaInParallel(NUM_THREADS, _pool(engine), np.asfortranarray(Q.T), np.asfortranarray(V.T),
                           np.asfortranarray(A.T), out)
    return out.T


def fk(engine: PinocchioEngine, Q: NDArray) -> NDArray:
    """T_e^b per row: forwardKinematics + updateFramePlacement of the end-effector, (N, 4, 4)."""
    Q = _rows(engine, "q", Q)
    m, d, f = engine.model, engine.data, engine.ee_frame
    out = np.empty((len(Q), 4, 4))
    with _translate("forwardKinematics"):
        for k, q in enumerate(Q):
            pin.forwardKinematics(m, d, q)
            out[k] = pin.updateFramePlacement(m, d, f).homogeneous
    return out


def jacobian(engine: PinocchioEngine, Q: NDArray) -> NDArray:
    """[J_P; J_O] per row: computeFrameJacobian in LOCAL_WORLD_ALIGNED, (N, 6, n)."""
    Q = _rows(engine, "q", Q)
    m, d, f, frame = engine.model, engine.data, engine.ee_frame, pin.LOCAL_WORLD_ALIGNED
    out = np.empty((len(Q), 6, engine.robot.n))
    with _translate("computeFrameJacobian"):
        for k, q in enumerate(Q):
            out[k] = pin.computeFrameJacobian(m, d, q, f, frame)
    return out


def mass_matrix(engine: PinocchioEngine, Q: NDArray) -> NDArray:
    """B per row from crba, rebuilt symmetric from the upper triangles, (N, n, n)."""
    Q = _rows(engine, "q", Q)
    m, d = engine.model, engine.data
    out = np.empty((len(Q), engine.robot.n, engine.robot.n))
    with _translate("crba"):
        for k, q in enumerate(Q):
            out[k] = pin.crba(m, d, q)
    upper = np.triu(np.ones(out.shape[1:], dtype=bool))
    return np.where(upper, out, np.swapaxes(out, -1, -2))


def bias(engine: PinocchioEngine, Q: NDArray, V: NDArray) -> NDArray:
    """C qd + g per row: rnea(q, qd, 0) in parallel (= nonLinearEffects), (N, n)."""
    Q, V = _rows(engine, "q", Q), _rows(engine, "qd", V)
    _same_length(Q, V)
    return _rnea(engine, Q, V, np.zeros_like(Q))


def gravity(engine: PinocchioEngine, Q: NDArray) -> NDArray:
    """g per row: rnea(q, 0, 0) in parallel (= computeGeneralizedGravity), (N, n)."""
    Q = _rows(engine, "q", Q)
    Z = np.zeros_like(Q)
    return _rnea(engine, Q, Z, Z)


def coriolis_matrix(engine: PinocchioEngine, Q: NDArray, V: NDArray) -> NDArray:
    """Christoffel C per row: computeCoriolisMatrix (mimic joints: the per-call polarisation)."""
    Q, V = _rows(engine, "q", Q), _rows(engine, "qd", V)
    _same_length(Q, V)
    out = np.empty((len(Q), engine.robot.n, engine.robot.n))
    if engine._mimic:
        for k in range(len(Q)):
            out[k] = engine.coriolis_matrix(Q[k], V[k])
        return out
    m, d = engine.model, engine.data
    with _translate("computeCoriolisMatrix"):
        for k in range(len(Q)):
            out[k] = pin.computeCoriolisMatrix(m, d, Q[k], V[k])
    return out


def inverse_dynamics(engine: PinocchioEngine, Q: NDArray, V: NDArray, A: NDArray) -> NDArray:
    """tau per row: rnea in parallel, plus F_v qd + F_s sgn(qd) added here, (N, n)."""
    Q, V, A = _rows(engine, "q", Q), _rows(engine, "qd", V), _rows(engine, "qdd", A)
    _same_length(Q, V, A)
    return _rnea(engine, Q, V, A) + engine._friction(V)


def forward_dynamics(engine: PinocchioEngine, Q: NDArray, V: NDArray, T: NDArray) -> NDArray:
    """qdd per row: abaInParallel on tau - friction (mimic joints: crba + Cholesky per sample)."""
    Q, V, T = _rows(engine, "q", Q), _rows(engine, "qd", V), _rows(engine, "tau", T)
    _same_length(Q, V, T)
    if engine._mimic:
        out = np.empty(Q.shape)
        for k in range(len(Q)):
            out[k] = engine.forward_dynamics(Q[k], V[k], T[k])
        return out
    rhs = T - engine._friction(V)
    out = np.empty((engine.robot.n, len(Q)), order="F")
    with _translate("abaInParallel"):
        pin.abaInParallel(NUM_THREADS, _pool(engine), np.asfortranarray(Q.T), np.asfortranarray(V.T),
                          np.asfortranarray(rhs.T), out)
    return out.T


def static_torque(engine: PinocchioEngine, Q: NDArray, W: NDArray) -> NDArray:
    """J^T gamma_e per row: computeStaticTorque with the reaction -gamma_e on the end-effector's
    joint (one force vector reused), minus g from rneaInParallel, (N, n)."""
    Q, W = _rows(engine, "q", Q), _rows(engine, "wrench", W, 6)
    _same_length(Q, W)
    m, d, f = engine.model, engine.data, engine.ee_frame
    frame = m.frames[f]
    fext = pin.StdVec_Force()
    for _ in range(m.njoints):
        fext.append(pin.Force.Zero())
    out = np.empty((len(Q), engine.robot.n))
    with _translate("computeStaticTorque"):
        for k in range(len(Q)):
            pin.forwardKinematics(m, d, Q[k])
            R_e = pin.updateFramePlacement(m, d, f).rotation
            f_ee = pin.Force(-(R_e.T @ W[k, :3]), -(R_e.T @ W[k, 3:]))  # on the body, ee axes, about p_e
            fext[frame.parentJoint] = frame.placement.act(f_ee)
            out[k] = pin.computeStaticTorque(m, d, Q[k], fext)
    return out - gravity(engine, Q)


def kinetic_energy(engine: PinocchioEngine, Q: NDArray, V: NDArray) -> NDArray:
    """T per row: computeKineticEnergy (mimic joints: the per-call body sum), (N,)."""
    Q, V = _rows(engine, "q", Q), _rows(engine, "qd", V)
    _same_length(Q, V)
    if engine._mimic:
        return np.array([engine.kinetic_energy(q, v) for q, v in zip(Q, V)], dtype=float)
    m, d = engine.model, engine.data
    out = np.empty(len(Q))
    with _translate("computeKineticEnergy"):
        for k in range(len(Q)):
            out[k] = pin.computeKineticEnergy(m, d, Q[k], V[k])
    return out


def potential_energy(engine: PinocchioEngine, Q: NDArray) -> NDArray:
    """U per row: computePotentialEnergy (model without rotor bodies) + the base rotor's term, (N,)."""
    Q = _rows(engine, "q", Q)
    m, d = engine._base_model, engine._base_data
    out = np.empty(len(Q))
    with _translate("computePotentialEnergy"):
        for k, q in enumerate(Q):
            out[k] = pin.computePotentialEnergy(m, d, q)
    return out + engine._U0


#: Protocol method -> batched implementation (the others loop over the per-call method).
BATCHED: dict[str, Callable[..., NDArray]] = {
    "fk": fk, "jacobian": jacobian, "mass_matrix": mass_matrix, "bias": bias, "gravity": gravity,
    "coriolis_matrix": coriolis_matrix, "inverse_dynamics": inverse_dynamics, "forward_dynamics": forward_dynamics,
    "static_torque": static_torque, "kinetic_energy": kinetic_energy, "potential_energy": potential_energy,
}



def call(engine: PinocchioEngine, method: str, *arrays: NDArray) -> NDArray:
    """``method`` on a batch (..., k) -> (..., out): :data:`BATCHED` or row by row (:func:`adapters.batching.call`)."""
    return batching.call(engine, method, BATCHED, *arrays)
