"""Batched evaluation for :class:`adapters.mujoco_.MujocoEngine` (``batched=True``).

Every function takes the engine and arrays of shape (N, n) and returns (N, ...): the same
quantities, conventions and conversions as the per-call methods (see
:mod:`adapters.mujoco_`), with the minimal pipeline per sample and arguments checked once:

- fk: ``mj_kinematics`` only (the site pose needs no centre-of-mass quantities);
- J: ``mj_kinematics``, ``mj_comPos``, ``mj_jacSite`` written straight into the result;
- B: ``mj_kinematics``, ``mj_comPos``, ``mj_makeM``, ``mj_fullM`` into the result;
- bias, g: ``mj_kinematics``, ``mj_comPos``, ``mj_comVel``, ``mj_rne`` (no acceleration);
- C: one position pass, then the 2n bias evaluations of the exact polarisation with
  gravity off (``mj_comVel`` + ``mj_rne`` each);
- tau: ``mj_inverse``; qdd: ``mj_forward`` (as per call), friction added vectorised;
- statics: ``mj_applyFT``; T: ``mj_comVel``, ``mj_makeM``, ``mj_energyVel``; U: ``mj_energyPos``.

MuJoCo 4.0's Python package has no batch API for these quantities: ``mujoco.rollout``
steps trajectories (it integrates; it does not evaluate B, C or J at given states) and
there is no ``mujoco.batch`` module, so the loop over samples stays in Python.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np
from numpy.typing import NDArray

from adapters import batching
from adapters.mujoco_ import MujocoEngine
from refmodel._arrays import as_batch
from refmodel.errors import ShapeError


def _rows(engine: MujocoEngine, name: str, x: NDArray, size: int | None = None) -> NDArray:
    size = engine.robot.n if size is None else size
    arr = as_batch(name, x, (size,))
    if arr.ndim != 2:
        raise ShapeError(f"{name}: expected a batch of shape (N, {size}), got {arr.shape}")
    return np.ascontiguousarray(arr)


def _same_length(*arrays: NDArray) -> None:
    if len({len(a) for a in arrays}) > 1:
        raise ShapeError(f"batch sizes differ: {[a.shape for a in arrays]}")


def fk(engine: MujocoEngine, Q: NDArray) -> NDArray:
    """T_e^b per row from the site pose after mj_kinematics, (N, 4, 4)."""
    Q = _rows(engine, "q", Q)
    m, d, site = engine.model, engine.data, engine.site
    out = np.zeros((len(Q), 4, 4))
    out[:, 3, 3] = 1.0
    d.qvel[:] = 0.0
    for k, q in enumerate(Q):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        out[k, :3, :3] = d.site_xmat[site].reshape(3, 3)
        out[k, :3, 3] = d.site_xpos[site]
    return out


def _position(m: mujoco.MjModel, d: mujoco.MjData, q: NDArray) -> None:
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)


def jacobian(engine: MujocoEngine, Q: NDArray) -> NDArray:
    """[J_P; J_O] per row: mj_jacSite after the position stages, (N, 6, n)."""
    Q = _rows(engine, "q", Q)
    m, d, site = engine.model, engine.data, engine.site
    out = np.empty((len(Q), 6, m.nv))
    d.qvel[:] = 0.0
    for k, q in enumerate(Q):
        _position(m, d, q)
        mujoco.mj_jacSite(m, d, out[k, :3], out[k, 3:], site)
    return out


def mass_matrix(engine: MujocoEngine, Q: NDArray) -> NDArray:
    """B per row: mj_makeM and mj_fullM after the position stages, (N, n, n)."""
    engine._dynamics("mass_matrix")
    Q = _rows(engine, "q", Q)
    m, d = engine.model, engine.data
    out = np.empty((len(Q), m.nv, m.nv))
    d.qvel[:] = 0.0
    for k, q in enumerate(Q):
        _position(m, d, q)
        mujoco.mj_makeM(m, d)
        mujoco.mj_fullM(m, d, out[k])
    return out


def _rne(m: mujoco.MjModel, d: mujoco.MjData, qd: NDArray, out: NDArray) -> None:
    """C qd + g into ``out`` by mj_rne without acceleration (after the position stages)."""
    d.qvel[:] = qd
    mujoco.mj_comVel(m, d)
    mujoco.mj_rne(m, d, 0, out)


def bias(engine: MujocoEngine, Q: NDArray, V: NDArray) -> NDArray:
    """C qd + g per row, (N, n)."""
    engine._dynamics("bias")
    Q, V = _rows(engine, "q", Q), _rows(engine, "qd", V)
    _same_length(Q, V)
    m, d = engine.model, engine.data
    out = np.empty((len(Q), m.nv))
    for k in range(len(Q)):
        _position(m, d, Q[k])
        _rne(m, d, V[k], out[k])
    return out


def gravity(engine: MujocoEngine, Q: NDArray) -> NDArray:
    """g per row: the bias with qd = 0, (N, n)."""
    engine._dynamics("gravity")
    Q = _rows(engine, "q", Q)
    m, d = engine.model, engine.data
    out = np.empty((len(Q), m.nv))
    zero = np.zeros(m.nv)
    for k, q in enumerate(Q):
        _position(m, d, q)
        _rne(m, d, zero, out[k])
    return out


def coriolis_matrix(engine: MujocoEngine, Q: NDArray, V: NDArray) -> NDArray:
    """Derived C per row: C[:, j] = (h(q, qd + e_j) - h(q, qd - e_j)) / 4 with gravity off, (N, n, n)."""
    engine._dynamics("coriolis_matrix")
    Q, V = _rows(engine, "q", Q), _rows(engine, "qd", V)
    _same_length(Q, V)
    m, d = engine.model, engine.data
    n = m.nv
    out = np.empty((len(Q), n, n))
    hp, hm = np.empty(n), np.empty(n)
    flags = m.opt.disableflags
    m.opt.disableflags = flags | int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
    try:
        for k in range(len(Q)):
            _position(m, d, Q[k])
            for j in range(n):
                v = V[k].copy()
                v[j] += 1.0
                _rne(m, d, v, hp)
                v[j] -= 2.0
                _rne(m, d, v, hm)
                out[k, :, j] = (hp - hm) / 4.0
    finally:
        m.opt.disableflags = flags
    return out


def inverse_dynamics(engine: MujocoEngine, Q: NDArray, V: NDArray, A: NDArray) -> NDArray:
    """tau per row: mj_inverse (+ F_v qd through qfrc_passive) + F_s sgn(qd), (N, n)."""
    engine._dynamics("inverse_dynamics")
    Q, V, A = _rows(engine, "q", Q), _rows(engine, "qd", V), _rows(engine, "qdd", A)
    _same_length(Q, V, A)
    m, d = engine.model, engine.data
    out = np.empty((len(Q), m.nv))
    for k in range(len(Q)):
        d.qpos[:] = Q[k]
        d.qvel[:] = V[k]
        d.qacc[:] = A[k]
        mujoco.mj_inverse(m, d)
        out[k] = d.qfrc_inverse
    return out + engine._coulomb(V)


def forward_dynamics(engine: MujocoEngine, Q: NDArray, V: NDArray, T: NDArray) -> NDArray:
    """qdd per row: mj_forward with qfrc_applied = tau - F_s sgn(qd), (N, n)."""
    engine._dynamics("forward_dynamics")
    Q, V, T = _rows(engine, "q", Q), _rows(engine, "qd", V), _rows(engine, "tau", T)
    _same_length(Q, V, T)
    m, d = engine.model, engine.data
    applied = T - engine._coulomb(V)
    out = np.empty((len(Q), m.nv))
    try:
        for k in range(len(Q)):
            d.qpos[:] = Q[k]
            d.qvel[:] = V[k]
            d.qfrc_applied[:] = applied[k]
            mujoco.mj_forward(m, d)
            out[k] = d.qacc
    finally:
        d.qfrc_applied[:] = 0.0
    return out


def static_torque(engine: MujocoEngine, Q: NDArray, W: NDArray) -> NDArray:
    """J^T gamma_e per row: mj_applyFT of f, mu (base axes) at p_e on the last body, (N, n)."""
    Q, W = _rows(engine, "q", Q), _rows(engine, "wrench", W, 6)
    _same_length(Q, W)
    m, d, site, body = engine.model, engine.data, engine.site, engine.ee_body
    out = np.zeros((len(Q), m.nv))
    d.qvel[:] = 0.0
    for k in range(len(Q)):
        _position(m, d, Q[k])
        mujoco.mj_applyFT(m, d, W[k, :3].copy(), W[k, 3:].copy(), d.site_xpos[site].copy(), body, out[k])
    return out


def kinetic_energy(engine: MujocoEngine, Q: NDArray, V: NDArray) -> NDArray:
    """T per row: mj_comVel, mj_makeM, mj_energyVel after the position stages, (N,)."""
    engine._dynamics("kinetic_energy")
    Q, V = _rows(engine, "q", Q), _rows(engine, "qd", V)
    _same_length(Q, V)
    m, d = engine.model, engine.data
    out = np.empty(len(Q))
    for k in range(len(Q)):
        _position(m, d, Q[k])
        d.qvel[:] = V[k]
        mujoco.mj_comVel(m, d)
        mujoco.mj_makeM(m, d)
        mujoco.mj_energyVel(m, d)
        out[k] = d.energy[1]
    return out


def potential_energy(engine: MujocoEngine, Q: NDArray) -> NDArray:
    """U per row: mj_energyPos after the position stages, plus the rotor of joint 1, (N,)."""
    engine._dynamics("potential_energy")
    Q = _rows(engine, "q", Q)
    m, d = engine.model, engine.data
    out = np.empty(len(Q))
    d.qvel[:] = 0.0
    for k, q in enumerate(Q):
        _position(m, d, q)
        mujoco.mj_energyPos(m, d)
        out[k] = d.energy[0]
    return out + engine._U0


#: Protocol method -> batched implementation (the others loop over the per-call method).
BATCHED: dict[str, Callable[..., NDArray]] = {
    "fk": fk, "jacobian": jacobian, "mass_matrix": mass_matrix, "bias": bias, "gravity": gravity,
    "coriolis_matrix": coriolis_matrix, "inverse_dynamics": inverse_dynamics, "forward_dynamics": forward_dynamics,
    "static_torque": static_torque, "kinetic_energy": kinetic_energy, "potential_energy": potential_energy,
}



def call(engine: MujocoEngine, method: str, *arrays: NDArray) -> NDArray:
    """``method`` on a batch (..., k) -> (..., out): :data:`BATCHED` or row by row (:func:`adapters.batching.call`)."""
    return batching.call(engine, method, BATCHED, *arrays)
