"""The identities of the seeds as checks on one engine, one robot, one state.

Each check takes a :class:`Context` (the engine factory, the robot, the state and the
property's extra draws) and returns the list of :class:`Comparison` it made; the
harness (:mod:`cases.properties.harness`) fails the property when one is not within its
tolerance. A method the engine does not provide raises ``NotImplementedError``, which
the harness turns into a skip of that property for that engine. Tolerances:
:mod:`cases.properties.tolerances`. Book sections: Siciliano, Sciavicco, Villani, Oriolo
(2009); seed slides: De Luca, "Dynamic model of robots: Lagrangian approach".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cases.properties.finite_differences import central_difference, fk_jacobian, gradient
from cases.properties.integrate import energy_residual
from cases.properties.tolerances import FD_SAFETY, H, Scales, amax, rounding, scales
from cases.properties.variants import rotated_about_gravity, with_gravity
from refmodel.dynamics import friction
from refmodel.robot import Robot
from refmodel.state import State


@dataclass(frozen=True)
class Comparison:
    """One comparison: ``error`` = |a - b|_max against ``tolerance`` (NaN fails)."""

    what: str
    error: float
    tolerance: float

    @property
    def ok(self) -> bool:
        return bool(self.error <= self.tolerance)

    def __str__(self) -> str:
        if np.isnan(self.error) and self.tolerance == 0.0:
            return self.what
        return f"{self.what}: error {self.error:.3e} > tolerance {self.tolerance:.3e}"


#: Engine protocol: output shape of each method for a robot with n joints.
SHAPES: dict[str, Callable[[int], tuple[int, ...]]] = {
    "fk": lambda n: (4, 4), "jacobian": lambda n: (6, n), "mass_matrix": lambda n: (n, n),
    "bias": lambda n: (n,), "gravity": lambda n: (n,), "coriolis_matrix": lambda n: (n, n),
    "inverse_dynamics": lambda n: (n,), "forward_dynamics": lambda n: (n,), "static_torque": lambda n: (n,),
    "kinetic_energy": lambda n: (), "potential_energy": lambda n: (),
}


class ProtocolViolation(Exception):
    """An engine method returned an array of the wrong shape (adapters/protocol.py), or an
    engine (its construction or a method) raised on a valid robot: a failure of the property."""


def _one_line(e: BaseException, limit: int = 300) -> str:
    text = " ".join(str(e).split()) or type(e).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


class Checked:
    """The engine with every protocol method's output checked for shape and returned as float arrays."""

    def __init__(self, engine: Any, n: int) -> None:
        self.engine = engine
        self.n = n

    def __getattr__(self, name: str) -> Any:
        fn = getattr(self.engine, name)
        if name not in SHAPES:
            return fn
        want = SHAPES[name](self.n)

        def call(*args: Any) -> NDArray:
            try:
                out = np.asarray(fn(*args), dtype=float)
            except NotImplementedError:
                raise
            except Exception as e:
                raise ProtocolViolation(f"engine raised {type(e).__name__} in {name}: {_one_line(e)}") from e
            if out.shape != want:
                raise ProtocolViolation(f"{name} returned shape {out.shape}, expected {want} for n = {self.n} "
                                        "(Engine protocol, adapters/protocol.py)")
            return out
        return call


@dataclass
class Context:
    """What a check works on: ``make(robot)`` builds the engine under test; ``extras`` holds
    the property's own draws (gravity scale, rotation angle, second value of q_1). For the
    counterexample, checks record the inputs they computed (``inputs``, e.g. tau) and the
    other robots or states they evaluated (``variants``: label -> (robot or None, inputs))."""

    make: Callable[[Robot], Any]
    robot: Robot
    state: State
    extras: dict[str, float] = field(default_factory=dict)
    inputs: dict[str, NDArray] = field(default_factory=dict)
    variants: dict[str, tuple[Robot | None, dict[str, NDArray]]] = field(default_factory=dict)
    _engine: Any = None

    @property
    def engine(self) -> Any:
        if self._engine is None:
            self._engine = self._build(self.robot)
        return self._engine

    def variant(self, label: str, robot: Robot) -> Any:
        """Build the engine for a derived robot (recorded for the counterexample)."""
        self.variants[label] = (robot, {})
        return self._build(robot)

    def _build(self, robot: Robot) -> Checked:
        try:
            return Checked(self.make(robot), robot.n)
        except NotImplementedError:
            raise
        except Exception as e:
            raise ProtocolViolation(f"engine raised {type(e).__name__} when built for the robot: {_one_line(e)}") \
                from e

    @property
    def scales(self) -> Scales:
        return scales(self.robot, self.state.q)


def _f(x: Any) -> NDArray:
    return np.asarray(x, dtype=float)


def friction_torque(robot: Robot, qd: NDArray) -> NDArray:
    """F_v qd + F_s sgn(qd) from the robot description (sgn(0) = 0), (n,): refmodel.dynamics.friction."""
    return np.asarray(friction(robot, qd), dtype=float)


def _inertia_scale(ctx: Context, *Bs: NDArray) -> float:
    """Magnitude of the terms summed into B: max(|B|_max, the description's inertia scale)."""
    return max([ctx.scales.inertia] + [amax(B) for B in Bs])


def _compare(what: str, a: NDArray, b: NDArray, tol: float) -> Comparison:
    return Comparison(what, amax(_f(a) - _f(b)), float(tol))


# ----------------------------------------------------------------------------- inertia matrix


def mass_matrix_spd(ctx: Context) -> list[Comparison]:
    """B(q) symmetric positive definite (Siciliano 7.2; seed: "B(q) is symmetric, positive definite").

    Symmetry: |B - B^T|_max <= rounding(S_B), S_B the magnitude of the terms summed into B
    (:func:`_inertia_scale`). Definiteness in floating point: the smallest eigenvalue of
    (B + B^T)/2 is not below -rounding(S_B) (eigvalsh is accurate to eps |B|; a physically
    valid robot may have lambda_min/lambda_max down to ~1e-12 with thin rods about their
    axis, which is positive but not distinguishable from 0 with more confidence).
    """
    B = _f(ctx.engine.mass_matrix(ctx.state.q))
    tol = rounding(_inertia_scale(ctx, B))
    lam = np.linalg.eigvalsh(0.5 * (B + B.T)) if np.all(np.isfinite(B)) else np.array([np.nan])
    return [
        _compare("B - B^T (symmetry)", B, B.T, tol),
        Comparison(f"-lambda_min(B) (positive definiteness; eigenvalues {np.array2string(lam, precision=3)})",
                   max(-float(lam[0]), 0.0) if np.isfinite(lam[0]) else np.nan, tol),
    ]


def _bdot(ctx: Context) -> tuple[NDArray, NDArray, float]:
    """(B-dot, its error bound, S_B): central difference of the engine's B along qd."""
    q, qd = ctx.state.q, ctx.state.qd
    B = _f(ctx.engine.mass_matrix(q))
    s = amax(qd)
    S_B = _inertia_scale(ctx, B)
    if s == 0.0:
        return np.zeros_like(B), np.zeros_like(B), S_B
    v = qd / s
    D, err = central_difference(lambda x: ctx.engine.mass_matrix(x), q, v, H)
    # d/dt B = s dB/dq v; error: FD_SAFETY Richardson + rounding of B over the step
    return s * D, s * (FD_SAFETY * err + rounding(S_B) / H), S_B


def mass_matrix_dot_skew(ctx: Context) -> list[Comparison]:
    """B-dot - 2C skew-symmetric, i.e. B-dot = C + C^T (Siciliano 7.3, property (7.49)).

    B-dot is independent of the engine's C: a central finite difference of the engine's
    own B(q) along qd (tolerance from the step, see tolerances). C is the engine's
    Christoffel matrix.
    """
    C = _f(ctx.engine.coriolis_matrix(ctx.state.q, ctx.state.qd))
    Bdot, err, S_B = _bdot(ctx)
    N = Bdot - 2 * C
    return [Comparison("N + N^T with N = B-dot - 2C (B-dot by finite differences of B along qd)",
                       amax(N + N.T), 2 * (amax(err) + 2 * rounding(_coriolis_scale(C, S_B, ctx.state.qd))))]


def _coriolis_scale(C: NDArray, S_B: float, qd: NDArray) -> float:
    """Magnitude of the terms of C: |C| and |B| (1 + |qd|)^2 (an engine may obtain C by
    polarising its bias with unit velocity steps, whose rounding does not vanish with qd)."""
    return amax(C) + S_B * (1.0 + amax(qd)) ** 2


def power_identity(ctx: Context) -> list[Comparison]:
    """qd^T (B-dot - 2C) qd = 0 with C qd = h(q, qd) - h(q, 0) from the bias h = C qd + g
    (Siciliano 7.3 (7.50): holds for every factorisation of C; needs no C matrix)."""
    q, qd = ctx.state.q, ctx.state.qd
    h = _f(ctx.engine.bias(q, qd))
    h0 = _f(ctx.engine.bias(q, np.zeros_like(qd)))
    Bdot, err, S_B = _bdot(ctx)
    Cqd = h - h0
    a = float(qd @ Bdot @ qd)
    b = 2.0 * float(qd @ Cqd)
    q1 = float(np.abs(qd).sum())
    S_h = amax(h) + amax(h0) + ctx.scales.torque + S_B * amax(qd) ** 2
    tol = q1 * q1 * amax(err) + 2 * q1 * rounding(S_h)
    return [Comparison("qd^T B-dot qd - 2 qd^T (h(q, qd) - h(q, 0))", abs(a - b), tol)]


# ----------------------------------------------------------------------------- statics and kinematics


def _statics_scale(ctx: Context, J: NDArray | None = None) -> float:
    """|J|^T |gamma| and the gravity torque scale (an engine may obtain J^T gamma from its
    recursive dynamics as (g + J^T gamma) - g, whose rounding is that of g)."""
    f, mu = ctx.state.wrench[:3], ctx.state.wrench[3:]
    S = ctx.scales.reach * float(np.abs(f).sum()) + float(np.abs(mu).sum()) + ctx.scales.torque
    if J is not None:
        S += amax(np.abs(J).T @ np.abs(ctx.state.wrench))
    return S


def static_torque_duality(ctx: Context) -> list[Comparison]:
    """Statics duality tau = J^T(q) gamma_e (Siciliano 3.8.1 (3.111)): the engine's static
    torque against its own Jacobian."""
    q, gamma = ctx.state.q, ctx.state.wrench
    tau = _f(ctx.engine.static_torque(q, gamma))
    J = _f(ctx.engine.jacobian(q))
    return [_compare("static_torque(q, gamma) - J^T gamma", tau, J.T @ gamma, rounding(_statics_scale(ctx, J)))]


def virtual_work(ctx: Context) -> list[Comparison]:
    """Virtual work tau^T dq = gamma^T [dp; dphi] (Siciliano 3.8.1) for the displacements
    dq = h e_k, with dp and dphi from finite displacements of the engine's fk (not its J)."""
    q, gamma = ctx.state.q, ctx.state.wrench
    tau = _f(ctx.engine.static_torque(q, gamma))
    J_fd, err = fk_jacobian(ctx.engine.fk, q, H)
    sc = ctx.scales
    err[:3] = FD_SAFETY * err[:3] + rounding(sc.reach) / H
    err[3:] = FD_SAFETY * err[3:] + rounding(1.0) / H
    tol = amax(err.T @ np.abs(gamma)) + rounding(_statics_scale(ctx, J_fd))
    return [_compare("tau_k - gamma^T [dp; dphi]/dq_k (finite displacements of fk)", tau, J_fd.T @ gamma, tol)]


def jacobian_fk(ctx: Context) -> list[Comparison]:
    """J(q) = [dp_e/dq; omega columns] (Siciliano 3.1): the engine's J against central
    differences of its own fk (positions and rotation log, base axes)."""
    q = ctx.state.q
    J = _f(ctx.engine.jacobian(q))
    J_fd, err = fk_jacobian(ctx.engine.fk, q, H)
    L = ctx.scales.reach
    return [
        _compare("J_P - dp_e/dq (central differences of fk)", J[:3], J_fd[:3],
                 FD_SAFETY * amax(err[:3]) + rounding(L) / H + rounding(L)),
        _compare("J_O - omega from log(R(q + h e_k) R(q - h e_k)^T) / 2h", J[3:], J_fd[3:],
                 FD_SAFETY * amax(err[3:]) + rounding(1.0) / H + rounding(1.0)),
    ]


# ----------------------------------------------------------------------------- energy and dynamics


def gravity_gradient(ctx: Context) -> list[Comparison]:
    """g(q) = (dU/dq)^T (Siciliano 7.1.3 (7.39)): the engine's g against central
    differences of its own potential energy U(q)."""
    q = ctx.state.q
    g = _f(ctx.engine.gravity(q))
    grad, err = gradient(ctx.engine.potential_energy, q, H)
    S = ctx.scales.torque
    return [_compare("g - dU/dq (central differences of U)", g, grad,
                     FD_SAFETY * amax(err) + rounding(S) / H + rounding(S + amax(g)))]


def kinetic_energy_form(ctx: Context) -> list[Comparison]:
    """T = 1/2 qd^T B(q) qd (Siciliano 7.1 (7.32))."""
    q, qd = ctx.state.q, ctx.state.qd
    T = float(_f(ctx.engine.kinetic_energy(q, qd)))
    B = _f(ctx.engine.mass_matrix(q))
    ref = 0.5 * float(qd @ B @ qd)
    q1 = float(np.abs(qd).sum())
    return [Comparison("T - 1/2 qd^T B qd", abs(T - ref), rounding(0.5 * _inertia_scale(ctx, B) * q1 * q1 + abs(T)))]


def _dynamic_scale(ctx: Context, B: NDArray, *terms: NDArray | float) -> float:
    st = ctx.state
    return (_inertia_scale(ctx, B) * (float(np.abs(st.qdd).sum()) + amax(st.qd) ** 2) + ctx.scales.torque
            + sum(amax(t) for t in terms))


def inverse_dynamics_equation(ctx: Context) -> list[Comparison]:
    """tau = B(q) qdd + C(q, qd) qd + F_v qd + F_s sgn(qd) + g(q) (Siciliano 7.3 (7.42) with
    friction 7.3.1), friction from the robot description; also against the engine's bias
    h = C qd + g when it has no C matrix."""
    q, qd, qdd = ctx.state.q, ctx.state.qd, ctx.state.qdd
    e = ctx.engine
    tau = _f(e.inverse_dynamics(q, qd, qdd))
    B = _f(e.mass_matrix(q))
    h = _f(e.bias(q, qd))
    F = friction_torque(ctx.robot, qd)
    out = []
    C: NDArray | None
    g: NDArray | None
    try:
        C = _f(e.coriolis_matrix(q, qd))
        g = _f(e.gravity(q))
    except NotImplementedError:
        C = g = None
    if C is not None and g is not None:
        S = _dynamic_scale(ctx, B, tau, _coriolis_scale(C, _inertia_scale(ctx, B), qd) * amax(qd), g, F)
        out.append(_compare("tau - (B qdd + C qd + g + F_v qd + F_s sgn(qd))", tau, B @ qdd + C @ qd + g + F,
                            rounding(S)))
    S = _dynamic_scale(ctx, B, tau, h, F)
    out.append(_compare("tau - (B qdd + bias + F_v qd + F_s sgn(qd))", tau, B @ qdd + h + F, rounding(S)))
    return out


def forward_inverts_inverse(ctx: Context) -> list[Comparison]:
    """Direct dynamics inverts inverse dynamics (Siciliano 7.5): with tau = ID(q, qd, qdd)
    and qdd' = FD(q, qd, tau), the residual ID(q, qd, qdd') - tau = B (qdd' - qdd) is at
    rounding level of |B| |qdd'| (backward error of the solve: independent of cond(B))."""
    q, qd, qdd = ctx.state.q, ctx.state.qd, ctx.state.qdd
    e = ctx.engine
    tau = _f(e.inverse_dynamics(q, qd, qdd))
    ctx.inputs["tau"] = tau
    qdd2 = _f(e.forward_dynamics(q, qd, tau))
    tau2 = _f(e.inverse_dynamics(q, qd, qdd2)) if np.all(np.isfinite(qdd2)) else np.full_like(tau, np.nan)
    B = _f(e.mass_matrix(q))
    S = (_inertia_scale(ctx, B) * (float(np.abs(qdd).sum()) + float(np.abs(qdd2).sum()) + amax(qd) ** 2)
         + ctx.scales.torque + amax(tau) + amax(friction_torque(ctx.robot, qd)))
    cond = float(np.linalg.cond(B)) if np.all(np.isfinite(B)) else np.nan
    return [_compare(f"ID(q, qd, FD(q, qd, tau)) - tau with tau = ID(q, qd, qdd) (cond B = {cond:.2e})",
                     tau2, tau, rounding(S))]


def energy_balance(ctx: Context) -> list[Comparison]:
    """Energy balance along a short simulated motion (Siciliano 7.3.1, seed "energy
    conservation"): d(T + U)/dt = qd^T (tau - F_v qd - F_s sgn(qd)), integrated by RK4
    from the engine's forward dynamics over 20 steps, constant tau; tolerance by step
    doubling (see :mod:`cases.properties.integrate`)."""
    r = energy_residual(ctx.engine, ctx.robot, ctx.state, ctx.scales)
    return [Comparison(f"E(t) - E(0) - work of tau and friction over {r.steps} RK4 steps of dt = {r.dt:.2e} s "
                       f"(residual at 2 dt: {r.residual_2dt:.3e})", abs(r.residual), r.tolerance)]


# ----------------------------------------------------------------------------- invariances


def mass_matrix_q1_invariance(ctx: Context) -> list[Comparison]:
    """B does not depend on q_1 (Siciliano 7.2, seed: the first joint moves the whole chain
    rigidly about or along the fixed axis z_0): B(q) = B(q with q_1 replaced)."""
    q = ctx.state.q
    q2 = q.copy()
    q2[0] = ctx.extras["q1"]
    ctx.variants["q1_replaced"] = (None, {"q": q2})
    B1 = _f(ctx.engine.mass_matrix(q))
    B2 = _f(ctx.engine.mass_matrix(q2))
    return [_compare(f"B(q) - B(q with q_1 = {q2[0]!r})", B1, B2, rounding(_inertia_scale(ctx, B1, B2)))]


def gravity_linearity(ctx: Context) -> list[Comparison]:
    """g(q) is linear in g0 (Siciliano 7.1.3 (7.39): g = -sum m J_P^T g0): the engine built
    for gravity s g0 gives s g(q)."""
    q, s = ctx.state.q, ctx.extras["gravity_scale"]
    g = _f(ctx.engine.gravity(q))
    gs = _f(ctx.variant("scaled_gravity", with_gravity(ctx.robot, s * np.asarray(ctx.robot.gravity))).gravity(q))
    S = ctx.scales.torque
    return [_compare(f"g(q; {s!r} g0) - {s!r} g(q; g0)", gs, s * g, rounding(abs(s) * (S + amax(g)) + amax(gs)))]


def base_rotation_invariance(ctx: Context) -> list[Comparison]:
    """Joint-space quantities do not change when the robot is rotated about the gravity
    axis (a rotation of the base about z_0 with g0 along z_0): B(q), g(q), h(q, qd)."""
    q, qd, psi = ctx.state.q, ctx.state.qd, ctx.extras["psi"]
    e = ctx.engine
    er = ctx.variant("rotated_base", rotated_about_gravity(ctx.robot, psi))
    B, Br = _f(e.mass_matrix(q)), _f(er.mass_matrix(q))
    out = [_compare(f"B(q) - B(q) of the robot rotated by {psi!r} rad about g0", B, Br,
                    rounding(2 * _inertia_scale(ctx, B, Br)))]
    S = ctx.scales.torque
    g, gr = _f(e.gravity(q)), _f(er.gravity(q))
    out.append(_compare("g(q) - g(q) of the rotated robot", g, gr, rounding(S + amax(g) + amax(gr))))
    h, hr = _f(e.bias(q, qd)), _f(er.bias(q, qd))
    out.append(_compare("h(q, qd) - h(q, qd) of the rotated robot", h, hr,
                        rounding(S + amax(h) + amax(hr) + _inertia_scale(ctx, B, Br) * amax(qd) ** 2)))
    return out
