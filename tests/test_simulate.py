"""Direct dynamics and simulation (Siciliano 7.5) with the integrators of refmodel.integrators.

Expected values: closed-form motions (free fall and viscously damped fall along a vertical
prismatic joint, with a geared motor; scalar linear ODEs), the order of each method (error
ratios when halving dt), conservation of T + U for a conservative robot, and the power
balance d(T + U)/dt = qd^T (tau - F_v qd - J^T h_e) integrated with the trapezoid rule.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_dynamics_identities import planar_2r, random_robot, robots

from refmodel.errors import ShapeError
from refmodel.integrators import NoConvergence, euler_step, implicit_midpoint_step, rk4_step
from refmodel.lagrange import kinetic_energy, potential_energy
from refmodel.robot import DHRow, Inertial, LinkSpec, Rotor, robot_from_dh
from refmodel.sampling import sample_configurations
from refmodel.simulate import simulate
from refmodel.statics import static_torque

EPS = np.finfo(float).eps


# ----------------------------------------------------------------------------- integrators alone


def test_integrator_orders_on_linear_ode():
    """x' = x, x(0) = 1 over [0, 1]: global errors O(dt) (Euler), O(dt^4) (RK4), O(dt^2) (midpoint)."""
    f = lambda t, x: x  # noqa: E731

    def error(step, dt):
        x = np.array([1.0])
        for k in range(round(1 / dt)):
            x = step(f, k * dt, x, dt)
        return abs(x[0] - np.e)

    for step, order in ((euler_step, 1), (rk4_step, 4), (implicit_midpoint_step, 2)):
        ratio = error(step, 0.02) / error(step, 0.01)
        assert 0.8 * 2**order < ratio < 1.2 * 2**order, (step.__name__, ratio)


def test_implicit_midpoint_conserves_quadratic_invariant():
    """Harmonic oscillator x'' = -w^2 x: the midpoint rule keeps w^2 x^2 + v^2 exactly (quadratic
    invariant, Hairer-Lubich-Wanner IV.2) up to the iteration tolerance; RK4 does not."""
    w = 3.0
    f = lambda t, s: np.stack([s[..., 1], -(w**2) * s[..., 0]], -1)  # noqa: E731
    E = lambda s: w**2 * s[..., 0] ** 2 + s[..., 1] ** 2  # noqa: E731
    s_mid = s_rk = np.array([1.0, 0.5])
    for k in range(2000):
        s_mid = implicit_midpoint_step(f, k * 0.05, s_mid, 0.05)
        s_rk = rk4_step(f, k * 0.05, s_rk, 0.05)
    # bound: 2000 steps, each converged to 1e-13 relative to |s| ~ 3, times |dE/ds| ~ 2 w^2 |s|
    assert abs(E(s_mid) - E(np.array([1.0, 0.5]))) < 2000 * 1e-13 * 3 * 2 * w**2 * 3
    assert abs(E(s_rk) - E(np.array([1.0, 0.5]))) > 1e-6


def test_implicit_midpoint_reports_no_convergence():
    """Fixed-point iteration for x' = -100 x with dt = 0.1 has factor |dt lambda / 2| = 5 > 1."""
    with pytest.raises(NoConvergence, match="reduce dt"):
        implicit_midpoint_step(lambda t, x: -100.0 * x, 0.0, np.array([1.0]), 0.1)


# ----------------------------------------------------------------------------- closed-form motions


def vertical_slider(m=2.0, I_m=2e-4, k_r=40.0, F=0.0):
    """One prismatic joint along z_0 (vertical), gravity -9.81 z, a geared motor on the base:
    (m + k_r^2 I_m) qdd + F qd + m g = tau (seed: the motor adds k_r^2 I_m to the inertia)."""
    spec = LinkSpec("slider", Inertial(m, np.array([0.1, 0.0, 0.0]), np.diag([0.1, 0.2, 0.15])), viscous_friction=F,
                    rotor=Rotor(I_m, k_r, 0.3))
    robot = robot_from_dh("slider", [DHRow("prismatic", 0.0, 0.0, 0.0, 0.0)], [spec], gravity=(0.0, 0.0, -9.81))
    return robot, m + k_r**2 * I_m, m * 9.81


@pytest.mark.parametrize("method", ["euler", "rk4", "midpoint"])
def test_free_fall_of_vertical_prismatic_joint(method):
    """Constant acceleration a = -m g / (m + k_r^2 I_m): RK4 and the midpoint rule are exact for
    the quadratic q(t) = q0 + v0 t + a t^2 / 2; explicit Euler gives q_k = q0 + v0 t_k + a dt^2 k (k-1) / 2."""
    robot, M, mg = vertical_slider()
    a = -mg / M
    q0, v0, dt, steps = 0.3, 1.5, 0.01, 200
    tr = simulate(robot, [q0], [v0], dt=dt, steps=steps, method=method)
    t, k = tr.t, np.arange(steps + 1)
    q_exact = q0 + v0 * t + (0.5 * a * t**2 if method != "euler" else a * dt**2 * k * (k - 1) / 2)
    np.testing.assert_allclose(tr.q[:, 0], q_exact, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.qd[:, 0], v0 + a * t, rtol=0, atol=1e-12)
    assert tr.q.shape == (steps + 1, 1) and tr.energy.shape == (steps + 1,)


def test_damped_fall_rk4_fourth_order():
    """M qdd = -m g - F qd: v = (v0 + mg/F) e^{-F t/M} - mg/F, q = q0 - (mg/F) t + (M/F)(v0 + mg/F)(1 - e^{-F t/M})."""
    robot, M, mg = vertical_slider(F=3.0)
    F, q0, v0, T = 3.0, 0.2, 2.0, 1.0
    errors = []
    for dt in (0.02, 0.01):
        tr = simulate(robot, [q0], [v0], dt=dt, steps=round(T / dt))
        e = np.exp(-F * tr.t / M)
        q = q0 - mg / F * tr.t + M / F * (v0 + mg / F) * (1 - e)
        v = (v0 + mg / F) * e - mg / F
        errors.append(max(np.abs(tr.q[:, 0] - q).max(), np.abs(tr.qd[:, 0] - v).max()))
    assert errors[1] < 1e-8
    assert errors[0] / errors[1] > 10


# ----------------------------------------------------------------------------- energy


CONSERVATIVE = robots(5, 4, friction=False)


@pytest.mark.parametrize("robot", CONSERVATIVE, ids=[r.name for r in CONSERVATIVE])
def test_rk4_energy_error_is_fourth_order(robot):
    """No friction, no input: T + U is conserved by the motion; RK4's energy error shrinks like
    dt^4 (halving dt divides it by ~16: asserted > 10) wherever it is above the rounding floor
    100 eps steps |E| (an exactly integrable motion, e.g. a lone prismatic joint, sits on the floor)."""
    rng = np.random.default_rng(1)
    q0, qd0 = sample_configurations(robot, 2, rng), 0.5 * rng.normal(size=(2, robot.n))
    T, errs = 0.5, []
    for dt in (0.01, 0.005):
        tr = simulate(robot, q0, qd0, dt=dt, steps=round(T / dt), method="rk4")
        errs.append(np.abs(tr.energy - tr.energy[0]).max(axis=0))
    floor = 100 * EPS * (T / 0.005) * np.abs(tr.energy).max(axis=0)
    above = errs[1] > floor
    assert np.all(errs[0][above] / errs[1][above] > 10), (errs, floor)
    assert np.all(errs[0][~above] <= 16 * floor[~above])


def drift_statistics(energy):
    """Energy error e = E - E0 split in halves: max |e| over each half, and the shift of the mean of
    e from the first to the second half relative to max |e| (a linear drift gives 0.5; a bounded
    oscillation gives ~0)."""
    e = energy - energy[0]
    m = len(e) // 2
    amplitude = np.abs(e).max(axis=0)
    return np.abs(e[:m]).max(axis=0), np.abs(e[m:]).max(axis=0), (e[m:].mean(0) - e[:m].mean(0)) / amplitude


def test_implicit_midpoint_energy_bounded_without_drift():
    """Planar 2R arm with motors under gravity, 600 steps (12 s, several swings): the midpoint
    rule's energy error does not grow (max over the second half <= 1.25 x the first half, mean
    shift < 0.25 of the amplitude), while explicit Euler's drifts (mean shift > 0.4: the
    statistic detects drift); and it is second order (halving dt divides the error by ~4:
    asserted > 3)."""
    robot, _ = planar_2r(np.random.default_rng(3))
    q0 = np.array([[0.3, 0.5], [-1.0, 1.0], [2.0, 0.1]])
    qd0 = np.array([[0.5, -0.5], [0.0, 0.0], [1.0, 0.0]])
    mid = simulate(robot, q0, qd0, dt=0.02, steps=600, method="midpoint")
    first, second, shift = drift_statistics(mid.energy)
    assert np.all(second <= 1.25 * first), (first, second)
    assert np.all(np.abs(shift) < 0.25), shift
    assert np.all(first < 1e-3 * np.abs(mid.energy[0]))
    eul = simulate(robot, q0, qd0, dt=0.02, steps=600, method="euler")
    assert np.all(drift_statistics(eul.energy)[2] > 0.4)
    coarse = simulate(robot, q0, qd0, dt=0.04, steps=50, method="midpoint")
    fine = simulate(robot, q0, qd0, dt=0.02, steps=100, method="midpoint")
    ratio = np.abs(coarse.energy - coarse.energy[0]).max(0) / np.abs(fine.energy - fine.energy[0]).max(0)
    assert np.all(ratio > 3), ratio


def test_implicit_midpoint_exact_energy_for_prismatic_chain():
    """A chain of prismatic joints has constant B and linear U: H(q, p) is quadratic, so the
    midpoint rule conserves it up to the iteration tolerance (1e-13 relative per step)."""
    rng = np.random.default_rng(4)
    robot = random_robot(rng, 3, kinds=("prismatic",) * 3, friction=False)
    q0, qd0 = sample_configurations(robot, 2, rng), rng.normal(size=(2, 3))
    tr = simulate(robot, q0, qd0, dt=0.05, steps=100, method="midpoint")
    scale = np.abs(tr.kinetic).max() + np.abs(tr.potential).max()
    np.testing.assert_allclose(tr.energy, np.broadcast_to(tr.energy[0], tr.energy.shape), rtol=0, atol=1e-11 * scale)


def trapezoid(y, t):
    return np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)[:, None], axis=0)


@pytest.mark.parametrize("with_input", [False, True])
def test_power_balance_with_viscous_friction(with_input):
    """dE/dt = -qd^T F_v qd (+ qd^T tau - qd^T J^T h_e with inputs), E = T + U: the energy change
    over 0.3 s equals the trapezoid integral of the power along the RK4 trajectory (dt = 1e-3:
    trapezoid error ~ T dt^2 / 12 |P''|, RK4 error far smaller), relative 1e-4."""
    rng = np.random.default_rng(5 + with_input)
    for robot in [random_robot(rng, n, coulomb=False) for n in (2, 3, 4)]:
        Fv = np.array([j.viscous_friction for j in robot.joints])
        q0, qd0 = sample_configurations(robot, 2, rng), rng.normal(size=(2, robot.n))
        A, w = rng.normal(size=robot.n), rng.uniform(1, 5, robot.n)
        h = rng.normal(size=6)
        tau_fn = (lambda t, q, qd, A=A, w=w: A * np.sin(w * t)) if with_input else None
        tr = simulate(robot, q0, qd0, tau_fn, dt=1e-3, steps=300, h_e_fn=h if with_input else None)
        power = -np.einsum("...i,i,...i->...", tr.qd, Fv, tr.qd)
        if with_input:
            tau = A * np.sin(w * tr.t[:, None, None])
            power = power + np.einsum("...i,...i->...", tr.qd, tau - static_torque(robot, tr.q, h))
        dE = tr.energy[-1] - tr.energy[0]
        work = trapezoid(power, tr.t)
        np.testing.assert_allclose(dE, work, rtol=1e-4, atol=1e-4 * trapezoid(np.abs(power), tr.t).max())


# ----------------------------------------------------------------------------- API


def test_trajectory_contents_batch_and_inputs():
    rng = np.random.default_rng(7)
    robot = random_robot(rng, 3)
    q0, qd0 = sample_configurations(robot, 2, rng), rng.normal(size=(2, 3))
    tau = rng.normal(size=3)
    tr = simulate(robot, q0, qd0, tau, dt=0.01, steps=20, method="rk4", rotor_model="armature")
    assert tr.t.shape == (21,) and tr.q.shape == (21, 2, 3) and tr.qd.shape == (21, 2, 3) and tr.energy.shape == (21, 2)
    np.testing.assert_allclose(tr.t[-1], 0.2)
    np.testing.assert_array_equal(tr.q[0], q0)
    np.testing.assert_allclose(tr.energy[0], kinetic_energy(robot, q0, qd0, "armature") + potential_energy(robot, q0))
    for b in range(2):
        single = simulate(robot, q0[b], qd0[b], lambda t, q, qd: tau, dt=0.01, steps=20, rotor_model="armature")
        np.testing.assert_allclose(single.q, tr.q[:, b], rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(single.qd, tr.qd[:, b], rtol=1e-13, atol=1e-13)
    still = simulate(robot, q0[0], np.zeros(3), dt=0.01, steps=0)
    assert still.q.shape == (1, 3)


def test_argument_errors():
    robot = random_robot(np.random.default_rng(8), 2)
    with pytest.raises(ValueError, match="method"):
        simulate(robot, np.zeros(2), np.zeros(2), method="leapfrog")
    with pytest.raises(ValueError, match="dt"):
        simulate(robot, np.zeros(2), np.zeros(2), dt=0.0)
    with pytest.raises(ValueError, match="steps"):
        simulate(robot, np.zeros(2), np.zeros(2), steps=-1)
    with pytest.raises(ValueError, match="rotor_model"):
        simulate(robot, np.zeros(2), np.zeros(2), rotor_model="none")
    with pytest.raises(ShapeError, match="q0"):
        simulate(robot, np.zeros(3), np.zeros(2))
    with pytest.raises(ShapeError, match="tau"):
        simulate(robot, np.zeros(2), np.zeros(2), lambda t, q, qd: np.zeros(3), steps=1)
