"""Energy balance along a short motion integrated with the engine's own forward dynamics.

State x = (q, qd, W, W_abs) with W' = qd^T (tau - F_v qd - F_s sgn(qd)) the work of the
joint torques and friction and W_abs' = |qd|^T (|tau| + |F|) its magnitude (for the
rounding scale); x' = (qd, FD(q, qd, tau), ...) by classical RK4
(:func:`refmodel.integrators.rk4_step`; Siciliano 7.5). The power balance
d(T + U)/dt = qd^T (tau - F_v qd - F_s sgn(qd)) (from qd^T (B-dot - 2C) qd = 0) gives the
residual r = E(t_f) - E(0) - W(t_f), E = T + U from the engine.

Step: dt = min(1 ms, 0.05 / rate), rate the fastest time scale at the start: |qd_i| / l_i
(l_i = 1 rad for a revolute joint, the robot's reach for a prismatic one), sqrt(|qdd_i| / l_i)
for the acceleration qdd = FD(q, qd, tau) the torques cause (a light link driven hard
turns a radian in 1/sqrt(|qdd|) seconds), the spectral radius of B^-1 F_v (damping), sqrt
of that of B^-1 dg/dq (gravity "stiffness") and that of B^-1 C (velocity coupling), so that
RK4 runs in its asymptotic regime; 20 steps.
Tolerance by step doubling: the residual r_dt of 20 steps of dt and r_2dt of 10 steps of
2 dt. An integration error of order p gives r_2dt ~ 2^p r_dt, so |r_2dt - r_dt| >= |r_dt|
for any p >= 1 (p = 4 for smooth motion: |r_dt| = |r_2dt - r_dt| / 15, the ratio measured
on the correct engines), while a bug (energy not conserved by the engine) gives the same
residual at both steps. Tolerance: 2 |r_2dt - r_dt| + rounding of the energies.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cases.properties.tolerances import H, Scales, amax, rounding
from refmodel.dynamics import friction
from refmodel.integrators import rk4_step
from refmodel.robot import Robot
from refmodel.state import State

STEPS = 20
DT_MAX = 1e-3
RATE_FRACTION = 0.05
#: Factor over the step-doubling difference |r_2dt - r_dt| (>= |r_dt| for any order p >= 1;
#: 15 |r_dt| for smooth motion, p = 4).
STEP_SAFETY = 2.0


@dataclass(frozen=True)
class EnergyResidual:
    """Residual r (J) at step ``dt`` (s) over ``steps`` steps, residual at 2 dt, and the tolerance."""

    residual: float
    residual_2dt: float
    tolerance: float
    dt: float
    steps: int


def _gravity(engine: Any, q: NDArray) -> NDArray:
    try:
        return np.asarray(engine.gravity(q), dtype=float)
    except NotImplementedError:
        return np.asarray(engine.bias(q, np.zeros_like(q)), dtype=float)


def _spectral_radius(B: NDArray, A: NDArray) -> float:
    try:
        return float(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(B, A)))))
    except np.linalg.LinAlgError:
        return np.inf


def time_scale(engine: Any, robot: Robot, state: State, reach: float) -> float:
    """The fastest rate (1/s) of the motion at the start (see the module docstring)."""
    q, qd = state.q, state.qd
    n = robot.n
    length = np.array([reach if j.kind == "prismatic" else 1.0 for j in robot.joints])
    qdd = np.asarray(engine.forward_dynamics(q, qd, state.tau), dtype=float)
    B = np.asarray(engine.mass_matrix(q), dtype=float)
    Fv = np.diag([j.viscous_friction for j in robot.joints]).astype(float)
    K = np.zeros((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = H
        K[:, k] = (_gravity(engine, q + e) - _gravity(engine, q - e)) / (2 * H)
    rates = [amax(qd / length), np.sqrt(amax(qdd / length)), _spectral_radius(B, Fv), np.sqrt(_spectral_radius(B, K))]
    with contextlib.suppress(NotImplementedError):
        rates.append(_spectral_radius(B, np.asarray(engine.coriolis_matrix(q, qd), dtype=float)))
    return float(max(rates))


def _run(engine: Any, robot: Robot, state: State, dt: float, steps: int) -> tuple[float, float, NDArray, NDArray]:
    """(W, W_abs, q, qd) at t = steps * dt."""
    n, tau = robot.n, state.tau

    def f(t: float, x: NDArray) -> NDArray:
        q, qd = x[:n], x[n:2 * n]
        F = np.asarray(friction(robot, qd), dtype=float)
        qdd = np.asarray(engine.forward_dynamics(q, qd, tau), dtype=float)
        return np.concatenate([qd, qdd, [qd @ (tau - F), np.abs(qd) @ (np.abs(tau) + np.abs(F))]])

    x = np.concatenate([state.q, state.qd, [0.0, 0.0]])
    for k in range(steps):
        x = rk4_step(f, k * dt, x, dt)
    return float(x[2 * n]), float(x[2 * n + 1]), x[:n], x[n:2 * n]


def energy_residual(engine: Any, robot: Robot, state: State, sc: Scales) -> EnergyResidual:
    """Residual of the power balance after :data:`STEPS` RK4 steps, with its tolerance."""
    rate = time_scale(engine, robot, state, sc.reach)
    dt = DT_MAX if not np.isfinite(rate) or rate * DT_MAX <= RATE_FRACTION else RATE_FRACTION / rate
    if not np.isfinite(rate):
        dt = 0.0
    E0 = float(engine.kinetic_energy(state.q, state.qd)) + float(engine.potential_energy(state.q))
    residuals, scale = [], abs(E0) + sc.torque + sc.inertia * amax(state.qd) ** 2
    for h, steps in ((dt, STEPS), (2 * dt, STEPS // 2)):
        W, W_abs, q, qd = _run(engine, robot, state, h, steps)
        T, U = float(engine.kinetic_energy(q, qd)), float(engine.potential_energy(q))
        residuals.append(T + U - E0 - W)
        scale = max(scale, abs(E0) + abs(T) + abs(U) + sc.torque + W_abs
                    + sc.inertia * max(amax(state.qd), amax(qd)) ** 2)
    r1, r2 = residuals
    return EnergyResidual(residual=r1, residual_2dt=r2, tolerance=STEP_SAFETY * abs(r2 - r1) + rounding(scale), dt=dt,
                          steps=STEPS)
