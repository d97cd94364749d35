"""Closed-loop inverse kinematics (CLIK) algorithms (Siciliano 3.7; seed "Inverse kinematics").

Operational-space error e = x_d - x_e, Euler integration q_{k+1} = q_k + qd_k dt:

.. math::

    \\text{Jacobian inverse:}\\quad \\dot q = J_A^{-1}(q)(\\dot x_d + K e)
    \\implies \\dot e + K e = 0, \\qquad
    \\text{Jacobian transpose:}\\quad \\dot q = J_A^T(q) K e

For a non-square J (redundant arm, or a position-only task on a 6-DOF arm) J^-1 is the
pseudo-inverse J^dagger of :func:`refmodel.redundancy.pinv` (the seed's redundant law with
qd_0 = 0). Orientation errors (``orientation``), with R_e = [n_e s_e a_e]:

- ``"none"``: position only, e = e_P = p_d - p_e (m = 3), J = J_P.
- ``"euler"``: e_O = phi_d - phi_e (Euler angles of R_d and R_e, ZYZ by default, each
  component wrapped to (-pi, pi]), J = J_A the analytical Jacobian, x_d-dot =
  [p_d-dot; phi_d-dot].
- ``"axis_angle"``: e_O = r sin(theta) = 1/2 (n_e x n_d + s_e x s_d + a_e x a_d) of
  R_d R_e^T (valid for |theta| < pi/2), e_O-dot = L^T omega_d - L omega_e with
  L = -1/2 (S(n_d) S(n_e) + S(s_d) S(s_e) + S(a_d) S(a_e)); inverse law
  qd = J^-1 [p_d-dot + K_P e_P; L^-1 (L^T omega_d + K_O e_O)] (geometric J), so
  e-dot = -K e exactly. x_d-dot = [p_d-dot; omega_d].
- ``"quaternion"``: e_O = Delta eps, the vector part of Delta Q = Q_d * Q_e^-1 =
  eta_e eps_d - eta_d eps_e - S(eps_d) eps_e; qd = J^-1 [p_d-dot + K_P e_P; omega_d +
  K_O e_O], so omega_d - omega_e + K_O e_O = 0. Q_e's sign is chosen at every step so that
  Delta eta = Q_d^T Q_e >= 0 (the shorter way round). Note that then |Delta eps| decays at
  the rate K_O Delta eta / 2, not K_O: from the seed's quaternion propagation applied to
  Delta Q (body angular velocity -omega_e), Delta eps-dot = -1/2 (Delta eta I +
  S(Delta eps)) K_O Delta eps = -(K_O/2) Delta eta Delta eps for scalar K_O.

Transpose scheme (no feed-forward, as in the seed): ``"none"`` J_P^T K e, ``"euler"``
J_A^T K e, ``"quaternion"`` J^T K e (V = 1/2 e_P^T K_P e_P + K_O V_Q with V_Q =
(eta_d - eta_e)^2 + |eps_d - eps_e|^2 = 2 - 2 Delta eta the seed's quaternion V: V_Q-dot =
-e_O^T omega_e, so V-dot = -|J^T K e|^2 for scalar K_O); ``"axis_angle"`` J^T [K_P e_P; L^T K_O e_O], the
choice that gives V-dot = -|qd|^2 <= 0 for V = 1/2 e^T K e with e_O-dot = -L omega_e (for
scalar K_O; L -> I as e_O -> 0, so near the goal it is J^T K e). It gets stuck (qd = 0,
e != 0) when K e is in N(J^T), e.g. at the anthropomorphic arm's shoulder singularity.

Gains ``K`` (and ``K_P``, ``K_D``): a scalar, a vector of the m diagonal entries, or an
(m, m) matrix, 1/s (1/s^2 for K_P of the second-order scheme). A ``target`` is the
desired pose T_d (4, 4) or position p_d (3,), or a callable t -> one of them for a moving
target (then give ``xd_dot`` too). These algorithms integrate one trajectory: ``q0`` has
shape (n,) (not batched).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from refmodel._arrays import as_batch
from refmodel.analytical_jacobian import Representation, analytical_jacobian, euler_angles_of
from refmodel.errors import ShapeError
from refmodel.jacobians import jacobian_dot, jacobian_from_poses
from refmodel.kinematics import chain_poses
from refmodel.quaternion import matrix_to_quat, quat_error
from refmodel.redundancy import pinv
from refmodel.robot import Robot
from refmodel.rotations import skew

Scheme = Literal["inverse", "transpose"]
Orientation = Literal["none", "euler", "axis_angle", "quaternion"]
Target = ArrayLike | Callable[[float], ArrayLike]
Rate = ArrayLike | Callable[[float], ArrayLike] | None

_ORIENTATIONS = ("none", "euler", "axis_angle", "quaternion")


@dataclass(frozen=True)
class ClikResult:
    """Trajectory of a CLIK run with k steps.

    ``t`` (k+1,) s; ``q`` (k+1, n) joint positions q_0..q_k; ``e`` (k+1, m) operational
    error at each q (m = 3 position only, else 6 = [e_P; e_O]); ``qd`` (k+1, n) the joint
    velocity commanded at each q (the last one is not integrated); ``converged``: the
    final error norm is at most ``tol``.
    """

    t: NDArray
    q: NDArray
    e: NDArray
    converged: bool
    qd: NDArray | None = None

    @property
    def e_norm(self) -> NDArray:
        """Error norms ||e_k|| (k+1,)."""
        return np.linalg.norm(self.e, axis=-1)


def _wrap(a: NDArray) -> NDArray:
    """Angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - a, 2 * np.pi)


def axis_angle_L(R_d: ArrayLike, R_e: ArrayLike) -> NDArray:
    """L = -1/2 (S(n_d) S(n_e) + S(s_d) S(s_e) + S(a_d) S(a_e)), shape (..., 3, 3) (seed).

    With e_O the axis-angle error, e_O-dot = L^T omega_d - L omega_e (omega in base axes).
    """
    R_d = as_batch("R_d", R_d, (3, 3))
    R_e = as_batch("R_e", R_e, (3, 3))
    Sd = skew(np.swapaxes(R_d, -1, -2))  # (..., 3 columns, 3, 3)
    Se = skew(np.swapaxes(R_e, -1, -2))
    return -0.5 * np.sum(Sd @ Se, axis=-3)


def orientation_error(
    R_d: ArrayLike, R_e: ArrayLike, orientation: Orientation, representation: Representation = "zyz"
) -> NDArray:
    """Orientation error e_O (..., 3) between desired R_d and actual R_e (..., 3, 3) (seed).

    ``"euler"``: phi_d - phi_e wrapped to (-pi, pi] (rad, ``representation`` 'zyz' or 'rpy',
    branch +1); ``"axis_angle"``: 1/2 (n_e x n_d + s_e x s_d + a_e x a_d) = r sin(theta) of
    R_d R_e^T; ``"quaternion"``: Delta eps of Q_d * Q_e^-1 with the sign of Q_e giving
    Delta eta >= 0, = r sin(theta/2).
    """
    R_d = as_batch("R_d", R_d, (3, 3))
    R_e = as_batch("R_e", R_e, (3, 3))
    if orientation == "euler":
        return _wrap(euler_angles_of(R_d, representation) - euler_angles_of(R_e, representation))
    if orientation == "axis_angle":
        return 0.5 * np.sum(np.cross(np.swapaxes(R_e, -1, -2), np.swapaxes(R_d, -1, -2)), axis=-2)
    if orientation == "quaternion":
        Qd, Qe = matrix_to_quat(R_d), matrix_to_quat(R_e)
        Qe = np.where(np.sum(Qd * Qe, axis=-1, keepdims=True) < 0.0, -Qe, Qe)
        return quat_error(Qd, Qe)
    raise ValueError(f"orientation: expected 'euler', 'axis_angle' or 'quaternion', got {orientation!r}")


def _gain(name: str, K: ArrayLike, m: int) -> NDArray:
    K = np.asarray(K, dtype=float)
    if K.ndim == 0:
        K = K * np.eye(m)
    elif K.shape == (m,):
        K = np.diag(K)
    elif K.shape != (m, m):
        raise ShapeError(f"{name}: expected a scalar, shape ({m},) or ({m}, {m}), got {K.shape}")
    if not np.all(np.isfinite(K)):
        raise ValueError(f"{name}: gains must be finite")
    return K


def _callable(x: Target | Rate, default_shape: tuple[int, ...] | None) -> Callable[[float], NDArray]:
    if callable(x):
        return lambda t: np.asarray(x(t), dtype=float)
    if x is None:
        zero = np.zeros(default_shape or ())
        return lambda t: zero
    arr = np.asarray(x, dtype=float)
    return lambda t: arr


class _Task:
    """Desired pose, error e and task Jacobian (J_P, J_A or J) of one orientation mode."""

    orientation: Orientation

    def __init__(
        self, robot: Robot, orientation: Orientation | None, target: Target, representation: Representation
    ):
        self.target = _callable(target, None)
        shape = self.target(0.0).shape
        if shape not in ((3,), (4, 4)):
            raise ShapeError(f"target: expected a pose (4, 4) or a position (3,), got {shape}")
        if orientation is None:
            orientation = "none" if shape == (3,) else "quaternion"
        if orientation not in _ORIENTATIONS:
            raise ValueError(f"orientation: expected one of {_ORIENTATIONS}, got {orientation!r}")
        self.robot, self.orientation, self.rep = robot, orientation, representation
        self.pose = shape == (4, 4)
        if shape == (3,) and orientation != "none":
            raise ShapeError(f"target: orientation {orientation!r} needs a pose (4, 4), got a position (3,)")
        self.m = 3 if orientation == "none" else 6

    def desired(self, t: float) -> tuple[NDArray, NDArray]:
        """(p_d, R_d) at time t; R_d = I for a position target (unused then)."""
        x = as_batch("target", self.target(t), (4, 4) if self.pose else (3,))
        return (x, np.eye(3)) if not self.pose else (x[:3, 3], x[:3, :3])

    def at(self, q: NDArray, t: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """(e, J, R_e, R_d) at q: error, task Jacobian (J_P, J_A or J), actual, desired R."""
        poses = chain_poses(self.robot, q)
        T = poses.ee
        p_d, R_d = self.desired(t)
        e_P = p_d - T[:3, 3]
        if self.orientation == "none":
            return e_P, jacobian_from_poses(self.robot, poses)[:3], T[:3, :3], R_d
        e_O = orientation_error(R_d, T[:3, :3], self.orientation, self.rep)
        if self.orientation == "euler":
            J = analytical_jacobian(self.robot, q, self.rep)
        else:
            J = jacobian_from_poses(self.robot, poses)
        return np.concatenate([e_P, e_O]), J, T[:3, :3], R_d


class _History:
    """The samples (t, q, e, qd) of a run, one per step, turned into a :class:`ClikResult`."""

    def __init__(self) -> None:
        self.ts: list[float] = []
        self.qs: list[NDArray] = []
        self.es: list[NDArray] = []
        self.qds: list[NDArray] = []

    def add(self, t: float, q: NDArray, e: NDArray, qd: NDArray) -> None:
        """Record one step (q and qd copied)."""
        self.ts.append(t)
        self.qs.append(q.copy())
        self.es.append(e)
        self.qds.append(qd.copy())

    def result(self, tol: float) -> ClikResult:
        """The run as arrays; converged when the final error norm is at most ``tol``."""
        e = np.array(self.es)
        converged = bool(np.linalg.norm(e[-1]) <= tol)
        return ClikResult(t=np.array(self.ts), q=np.array(self.qs), e=e, converged=converged, qd=np.array(self.qds))


def _check_run(robot: Robot, q0: ArrayLike, dt: float, steps: int) -> NDArray:
    q0 = as_batch("q0", q0, (robot.n,))
    if q0.ndim != 1:
        raise ShapeError(f"q0: expected one configuration ({robot.n},), got {q0.shape}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: expected a time step > 0, got {dt!r}")
    if int(steps) != steps or steps < 0:
        raise ValueError(f"steps: expected an integer >= 0, got {steps!r}")
    return q0


def clik(
    robot: Robot,
    q0: ArrayLike,
    target: Target,
    *,
    scheme: Scheme = "inverse",
    orientation: Orientation | None = None,
    K: ArrayLike = 10.0,
    dt: float = 1e-3,
    steps: int = 1000,
    xd_dot: Rate = None,
    representation: Representation = "zyz",
    tol: float = 1e-6,
) -> ClikResult:
    """First-order CLIK from ``q0`` (n,) towards ``target`` (Siciliano 3.7; module docstring).

    ``scheme`` "inverse" (qd = J_A^-1 (x_d-dot + K e), pseudo-inverse if J is not square)
    or "transpose" (qd = J_A^T K e, ``xd_dot`` ignored); ``orientation`` "none" (position
    only, the only choice for a (3,) target), "euler", "axis_angle" or "quaternion"
    (None: "quaternion" for a pose target, "none" for a position); ``K`` gain
    (1/s); ``dt`` (s) and ``steps`` of the Euler integration q_{k+1} = q_k + qd_k dt;
    ``xd_dot`` desired velocity (m,) or callable t -> (m,) (None: 0): [p_d-dot; phi_d-dot]
    for "euler", [p_d-dot; omega_d] for "axis_angle"/"quaternion"; ``representation``
    of the Euler angles ('zyz' or 'rpy'). Returns :class:`ClikResult`.
    """
    if scheme not in ("inverse", "transpose"):
        raise ValueError(f"scheme: expected 'inverse' or 'transpose', got {scheme!r}")
    q = _check_run(robot, q0, dt, steps).copy()
    task = _Task(robot, orientation, target, representation)
    m = task.m
    Kmat = _gain("K", K, m)
    rate = _callable(xd_dot, (m,))
    history = _History()
    for k in range(int(steps) + 1):
        t = k * dt
        e, J, R_e, R_d = task.at(q, t)
        u = Kmat @ e
        L = axis_angle_L(R_d, R_e) if task.orientation == "axis_angle" else None
        if scheme == "inverse":
            xd = as_batch("xd_dot", rate(t), (m,))
            v = xd + u
            if L is not None:  # L^-1 (L^T omega_d + K_O e_O)
                v[3:] = np.linalg.solve(L, L.T @ xd[3:] + u[3:])
            qd = pinv(J) @ v
        else:
            if L is not None:
                u = np.concatenate([u[:3], L.T @ u[3:]])
            qd = J.T @ u
        history.add(t, q, e, qd)
        q = q + qd * dt
    return history.result(tol)


def clik_second_order(
    robot: Robot,
    q0: ArrayLike,
    qd0: ArrayLike,
    target: Target,
    K_P: ArrayLike,
    K_D: ArrayLike,
    dt: float,
    steps: int,
    *,
    orientation: Literal["none", "quaternion"] | None = None,
    xd_dot: Rate = None,
    xdd_d: Rate = None,
    tol: float = 1e-6,
) -> ClikResult:
    """Second-order CLIK: qdd = J^-1 (x_d-ddot + K_D e-dot + K_P e - J-dot qd) (Siciliano 3.7).

    Position only (``orientation="none"``, the default for a (3,) target; m = 3, J = J_P):
    e = p_d - p_e, e-dot = p_d-dot - J_P qd, hence e-ddot + K_D e-dot + K_P e = 0 exactly
    in continuous time. With ``orientation="quaternion"`` (the default for a (4, 4) target;
    m = 6, geometric J) the orientation rows use e_O = Delta eps and the angular-velocity
    error omega_d - omega_e in place of e_O-dot: omega-dot_d + K_D (omega_d - omega_e) +
    K_P e_O, so that the angular velocity error w~ obeys w~-dot + K_D w~ + K_P e_O = 0
    (``xd_dot`` = [p_d-dot; omega_d], ``xdd_d`` = [p_d-ddot; omega_d-dot]). Since
    Delta eps-dot = 1/2 (Delta eta I + S(Delta eps)) w~, near the goal Delta eps obeys
    Delta eps-ddot + K_D Delta eps-dot + (K_P/2) Delta eps = 0 (scalar gains): double the
    orientation block of K_P for the same poles as the position. Euler and axis-angle
    errors are not offered here.
    J^-1 is the pseudo-inverse for non-square J (no null-space term). Explicit Euler on
    the state: q_{k+1} = q_k + qd_k dt, qd_{k+1} = qd_k + qdd_k dt. ``ClikResult.e``
    holds the pose errors, ``ClikResult.qd`` the joint velocities.
    """
    if orientation not in (None, "none", "quaternion"):
        raise ValueError(f"orientation: expected 'none' or 'quaternion', got {orientation!r}")
    q = _check_run(robot, q0, dt, steps).copy()
    qd = as_batch("qd0", qd0, (robot.n,)).copy()
    if qd.ndim != 1:
        raise ShapeError(f"qd0: expected one joint velocity ({robot.n},), got {qd.shape}")
    task = _Task(robot, orientation, target, "zyz")
    m = task.m
    KP, KD = _gain("K_P", K_P, m), _gain("K_D", K_D, m)
    rate, acc = _callable(xd_dot, (m,)), _callable(xdd_d, (m,))
    history = _History()
    for k in range(int(steps) + 1):
        t = k * dt
        e, J, _, _ = task.at(q, t)
        Jdot = jacobian_dot(robot, q, qd)[:m]
        e_dot = as_batch("xd_dot", rate(t), (m,)) - J @ qd
        a = as_batch("xdd_d", acc(t), (m,)) + KD @ e_dot + KP @ e - Jdot @ qd
        qdd = pinv(J) @ a
        history.add(t, q, e, qd)
        q, qd = q + qd * dt, qd + qdd * dt
    return history.result(tol)
