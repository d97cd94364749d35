"""Simulation by direct dynamics (Siciliano 7.5): given q(t0), qd(t0), tau(t) and h_e(t),
integrate qdd = B^-1(q) (tau - tau'(q, qd)) with a fixed step dt.

Methods (:mod:`refmodel.integrators`):

- ``"euler"`` and ``"rk4"`` integrate the state x = (q, qd) with
  x' = (qd, :func:`refmodel.dynamics.forward_dynamics`).
- ``"midpoint"`` integrates Hamilton's equations in canonical coordinates
  x = (q, p), p = dT/dqd = B(q) qd, with the implicit midpoint rule (symplectic: bounded
  energy error, no drift, for a conservative robot)::

      q' = B^-1(q) p = qd,
      p' = (dT/dq)^T - g(q) + tau - F_v qd - F_s sgn(qd) - J^T(q) h_e,
      (dT/dq_k) = 1/2 qd^T (dB/dq_k) qd

  which is the same motion: p' = B qdd + B-dot qd and B-dot qd - (dT/dq)^T = C qd
  (Lagrange's equations, seed "Taking various derivatives").

Energy: T + U is conserved when tau = 0, h_e = 0 and there is no friction; otherwise
d(T + U)/dt = qd^T (tau - F_v qd - F_s sgn(qd) - J^T h_e) (power balance, from
qd^T (B-dot - 2C) qd = 0). Units: s, rad or m, J.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel.coriolis import inertia_matrix_derivative
from refmodel.dynamics import forward_dynamics, friction
from refmodel.errors import ShapeError
from refmodel.integrators import STEPPERS
from refmodel.kinematics import check_q
from refmodel.lagrange import RotorModel, check_rotor_model, gravity, inertia_matrix, kinetic_energy, potential_energy
from refmodel.robot import Robot
from refmodel.statics import static_torque

#: tau(t, q, qd) -> (..., n) or h_e(t, q, qd) -> (..., 6)
InputFn = Callable[[float, NDArray, NDArray], ArrayLike]
METHODS = tuple(STEPPERS)


@dataclass(frozen=True)
class Trajectory:
    """A simulated motion, time first: ``t`` (steps+1,) in s; ``q``, ``qd`` (steps+1, ..., n);
    ``kinetic`` T and ``potential`` U (steps+1, ...) in J, with the robot's rotor model."""

    t: NDArray
    q: NDArray
    qd: NDArray
    kinetic: NDArray
    potential: NDArray
    method: str
    rotor_model: str

    @property
    def energy(self) -> NDArray:
        """Total mechanical energy T + U along the motion, shape (steps+1, ...)."""
        return self.kinetic + self.potential


@dataclass(frozen=True)
class _System:
    """The motion as x' = f(t, x), with x built from (q, qd) and qd read back from x."""

    f: Callable[[float, NDArray], NDArray]
    to_state: Callable[[NDArray, NDArray], NDArray]
    velocities: Callable[[NDArray], NDArray]


def _input(fn: InputFn | ArrayLike | None, name: str, tail: int, t: float, q: NDArray, qd: NDArray) -> NDArray | None:
    if fn is None:
        return None
    value = fn(t, q, qd) if callable(fn) else fn
    arr = np.asarray(value, dtype=float)
    if arr.shape[-1:] != (tail,):
        raise ShapeError(f"{name}: expected shape (..., {tail}), got {arr.shape}")
    return arr


def _check_options(method: str, rotor_model: str, dt: float, steps: int) -> int:
    """Validate the integration settings; returns ``steps`` as an int."""
    if method not in STEPPERS:
        raise ValueError(f"method: expected one of {METHODS}, got {method!r}")
    check_rotor_model(rotor_model)
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: expected a positive step in s, got {dt!r}")
    if int(steps) != steps or steps < 0:
        raise ValueError(f"steps: expected a non-negative integer, got {steps!r}")
    return int(steps)


def _state_space(
    robot: Robot, rotor_model: RotorModel, tau_fn: InputFn | ArrayLike | None, h_e_fn: InputFn | ArrayLike | None
) -> _System:
    """x = (q, qd), x' = (qd, qdd) with qdd from :func:`refmodel.dynamics.forward_dynamics`."""
    n = robot.n

    def f(t: float, x: NDArray) -> NDArray:
        q, qd = x[..., :n], x[..., n:]
        tau = _input(tau_fn, "tau", n, t, q, qd)
        tau = np.zeros_like(qd) if tau is None else tau
        h_e = _input(h_e_fn, "h_e", 6, t, q, qd)  # friction and J^T h_e: inside forward_dynamics
        return np.concatenate([qd, forward_dynamics(robot, q, qd, tau, h_e, rotor_model)], axis=-1)

    def to_state(q: NDArray, qd: NDArray) -> NDArray:
        return np.concatenate([q, qd], axis=-1)

    def velocities(x: NDArray) -> NDArray:
        return x[..., n:]

    return _System(f, to_state, velocities)


def _hamiltonian(
    robot: Robot, rotor_model: RotorModel, tau_fn: InputFn | ArrayLike | None, h_e_fn: InputFn | ArrayLike | None
) -> _System:
    """x = (q, p), p = B(q) qd: q' = B^-1(q) p, p' = (dT/dq)^T - g(q) + tau - F_v qd -
    F_s sgn(qd) - J^T(q) h_e, (dT/dq_k) = 1/2 qd^T (dB/dq_k) qd (module docstring)."""
    n = robot.n

    def nonconservative(t: float, q: NDArray, qd: NDArray) -> NDArray:
        """tau - F_v qd - F_s sgn(qd) - J^T h_e."""
        tau = _input(tau_fn, "tau", n, t, q, qd)
        h_e = _input(h_e_fn, "h_e", 6, t, q, qd)
        Q = -friction(robot, qd)
        if tau is not None:
            Q = Q + tau
        if h_e is not None:
            Q = Q - static_torque(robot, q, h_e)
        return Q

    def f(t: float, x: NDArray) -> NDArray:
        q, p = x[..., :n], x[..., n:]
        qd = np.linalg.solve(inertia_matrix(robot, q, rotor_model), p[..., None])[..., 0]
        D = inertia_matrix_derivative(robot, q, rotor_model)  # D_ijk = db_ij/dq_k
        dT_dq = 0.5 * np.einsum("...ijk,...i,...j->...k", D, qd, qd)
        return np.concatenate([qd, dT_dq - gravity(robot, q) + nonconservative(t, q, qd)], axis=-1)

    def to_state(q: NDArray, qd: NDArray) -> NDArray:
        p = np.einsum("...ij,...j->...i", inertia_matrix(robot, q, rotor_model), qd)
        return np.concatenate([q, p], axis=-1)

    def velocities(x: NDArray) -> NDArray:
        B = inertia_matrix(robot, x[..., :n], rotor_model)
        return np.linalg.solve(B, x[..., n:, None])[..., 0]

    return _System(f, to_state, velocities)


def simulate(
    robot: Robot,
    q0: ArrayLike,
    qd0: ArrayLike,
    tau_fn: InputFn | ArrayLike | None = None,
    dt: float = 1e-3,
    steps: int = 1000,
    method: str = "rk4",
    rotor_model: RotorModel = "full",
    h_e_fn: InputFn | ArrayLike | None = None,
    t0: float = 0.0,
) -> Trajectory:
    """Integrate the direct dynamics from (q0, qd0) over ``steps`` steps of ``dt`` seconds.

    ``tau_fn(t, q, qd)`` gives the joint torques/forces (None: zero; an array: constant);
    ``h_e_fn(t, q, qd)`` the end-effector wrench on the environment (None: zero).
    ``method`` is ``"euler"``, ``"rk4"`` or ``"midpoint"`` (see the module docstring).
    q0 and qd0 of shape (..., n) simulate a batch of independent motions.
    """
    n = robot.n
    steps = _check_options(method, rotor_model, dt, steps)
    q0 = check_q(robot, q0, "q0").real
    qd0 = check_q(robot, qd0, "qd0").real
    lead = np.broadcast_shapes(q0.shape[:-1], qd0.shape[:-1])
    q0, qd0 = np.broadcast_to(q0, lead + (n,)), np.broadcast_to(qd0, lead + (n,))
    system = (_hamiltonian if method == "midpoint" else _state_space)(robot, rotor_model, tau_fn, h_e_fn)
    stepper = STEPPERS[method]

    t = t0 + dt * np.arange(steps + 1)
    q_hist = np.empty((steps + 1,) + lead + (n,))
    qd_hist = np.empty_like(q_hist)
    x = system.to_state(q0, qd0)
    q_hist[0], qd_hist[0] = q0, qd0
    for k in range(steps):
        x = stepper(system.f, float(t[k]), x, dt)
        q_hist[k + 1], qd_hist[k + 1] = x[..., :n], system.velocities(x)
    return Trajectory(
        t=t,
        q=q_hist,
        qd=qd_hist,
        kinetic=kinetic_energy(robot, q_hist, qd_hist, rotor_model),
        potential=potential_energy(robot, q_hist),
        method=method,
        rotor_model=rotor_model,
    )
