"""The fast batched reference (refmodel.fast, refmodel.recursive) against the literal textbook one.

Expected values: the literal functions (refmodel.kinematics, jacobians, lagrange, coriolis,
dynamics, statics): the Jacobian formula for B, complex-step Christoffel symbols for C, the
Lagrangian g, tau = B qdd + C qd + g, an independent implementation of every quantity. They
agree to rounding: the tolerance is 1e-12 of the quantity's magnitude over the batch (its
largest |entry|), floored by a physical scale where a quantity can vanish identically (C of
a one-joint robot, g of a horizontal arm). Also an identity that involves no literal
function: B-dot = C + C^T with B-dot by a complex step of the fast B along qd.

Robots: 40 random DH/MDH robots (1-6 revolute/prismatic joints, random base, tool, gravity
direction, rotors on half of the joints, friction; tests/test_dynamics_identities.py) and
every bundled robot (textbook files and the example-robot-data URDFs), in both rotor models.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from test_dynamics_identities import random_robot

from adapters.refmodel_ import RefmodelEngine
from cases.catalog import case_names, resolve_robot
from refmodel import coriolis, dynamics, fast, jacobians, kinematics, lagrange, statics
from refmodel.errors import ShapeError
from refmodel.sampling import sample_configurations

RTOL = 1e-12
H_CS = 1e-30

_rng = np.random.default_rng(808)
RANDOM = [random_robot(_rng) for _ in range(40)]
BUNDLED = [resolve_robot(name) for name in case_names()]
ROBOTS = RANDOM + BUNDLED
IDS = [f"{r.name}-{i}" for i, r in enumerate(RANDOM)] + [r.name for r in BUNDLED]
ROTOR_MODELS = ("full", "armature")


def states(robot, k: int = 12, seed: int = 0):
    rng = np.random.default_rng(seed)
    q = sample_configurations(robot, k, rng)
    return q, rng.normal(size=q.shape), rng.normal(size=q.shape)


def assert_close(actual, expected, floor: float = 0.0) -> None:
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    scale = max(float(np.abs(expected).max(initial=0.0)), floor)
    err = float(np.abs(actual - expected).max(initial=0.0))
    assert err <= RTOL * scale, f"max error {err:.3e} > {RTOL:g} x {scale:.3e}"


def mass_scale(robot, q) -> float:
    """max |B| (literal), the natural unit of C (per unit qd), g and tau."""
    return float(np.abs(lagrange.inertia_matrix(robot, q, "full")).max())


@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_fk_and_jacobian_match_literal(robot):
    q, _, _ = states(robot)
    assert_close(fast.fk(robot, q), kinematics.fk(robot, q))
    assert_close(fast.jacobian(robot, q), jacobians.jacobian(robot, q))


@pytest.mark.parametrize("rotor_model", ROTOR_MODELS)
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_inertia_matrix_matches_literal(robot, rotor_model):
    q, _, _ = states(robot, seed=1)
    assert_close(fast.inertia_matrix(robot, q, rotor_model), lagrange.inertia_matrix(robot, q, rotor_model))


@pytest.mark.parametrize("rotor_model", ROTOR_MODELS)
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_coriolis_matrix_matches_christoffel(robot, rotor_model):
    q, qd, _ = states(robot, seed=2)
    expected = coriolis.coriolis_matrix(robot, q, qd, rotor_model)
    assert_close(fast.coriolis_matrix(robot, q, qd, rotor_model), expected,
                 floor=mass_scale(robot, q) * float(np.abs(qd).max()))


@pytest.mark.parametrize("rotor_model", ROTOR_MODELS)
@pytest.mark.parametrize("robot", ROBOTS, ids=IDS)
def test_gravity_bias_and_inverse_dynamics_match_literal(robot, rotor_model):
    q, qd, qdd = states(robot, seed=3)
    floor = mass_scale(robot, q)
    h_e = np.random.default_rng(4).normal(size=q.shape[:-1] + (6,))
    assert_close(fast.gravity(robot, q), lagrange.gravity(robot, q), floor)
    assert_close(fast.bias(robot, q, qd, rotor_model), dynamics.bias(robot, q, qd, rotor_model), floor)
    assert_close(fast.inverse_dynamics(robot, q, qd, qdd, h_e, rotor_model),
                 dynamics.inverse_dynamics(robot, q, qd, qdd, h_e, rotor_model), floor)
    assert_close(fast.static_torque(robot, q, h_e), statics.static_torque(robot, q, h_e), floor)


@pytest.mark.parametrize("rotor_model", ROTOR_MODELS)
@pytest.mark.parametrize("robot", RANDOM[:15] + BUNDLED, ids=IDS[:15] + [r.name for r in BUNDLED])
def test_forward_dynamics_and_energies_match_literal(robot, rotor_model):
    q, qd, tau = states(robot, seed=5)
    B = lagrange.inertia_matrix(robot, q, rotor_model)
    if (np.linalg.matrix_rank(B) < robot.n).any():  # a joint moving no mass (zoo_no_inertial): no qdd
        for path in (dynamics, fast):
            with pytest.raises(np.linalg.LinAlgError):
                path.forward_dynamics(robot, q, qd, tau, rotor_model=rotor_model)
    else:
        expected = dynamics.forward_dynamics(robot, q, qd, tau, rotor_model=rotor_model)
        cond = float(np.linalg.cond(B).max())
        err = np.abs(fast.forward_dynamics(robot, q, qd, tau, rotor_model=rotor_model) - expected).max()
        assert err <= RTOL * cond * np.abs(expected).max()  # a solve: relative error ~ eps cond(B)
    assert_close(fast.kinetic_energy(robot, q, qd, rotor_model), lagrange.kinetic_energy(robot, q, qd, rotor_model))
    assert_close(fast.potential_energy(robot, q), lagrange.potential_energy(robot, q), mass_scale(robot, q))


@pytest.mark.parametrize("rotor_model", ROTOR_MODELS)
@pytest.mark.parametrize("robot", RANDOM[:20], ids=IDS[:20])
def test_bdot_is_c_plus_c_transpose(robot, rotor_model):
    """B-dot (complex step of the fast B along qd: no subtraction, exact) = C + C^T."""
    q, qd, _ = states(robot, seed=6)
    Bdot = fast.inertia_matrix(robot, q + 1j * H_CS * qd, rotor_model).imag / H_CS
    C = fast.coriolis_matrix(robot, q, qd, rotor_model)
    assert_close(C + np.swapaxes(C, -1, -2), Bdot, floor=mass_scale(robot, q) * float(np.abs(qd).max()))


def test_chunks_leading_axes_and_single_configurations(monkeypatch):
    """Any batch shape, also across several chunks (CHUNK = 7 here) and with a partial last chunk."""
    robot = RANDOM[3]
    q, qd, qdd = states(robot, k=20, seed=7)
    whole = {"M": fast.inertia_matrix(robot, q), "C": fast.coriolis_matrix(robot, q, qd),
             "tau": fast.inverse_dynamics(robot, q, qd, qdd), "fk": fast.fk(robot, q)}
    monkeypatch.setattr(fast, "CHUNK", 7)
    assert_close(fast.inertia_matrix(robot, q), whole["M"])  # BLAS may round differently per size
    assert_close(fast.coriolis_matrix(robot, q, qd), whole["C"])
    grid = q.reshape(4, 5, robot.n)
    assert fast.inertia_matrix(robot, grid).shape == (4, 5, robot.n, robot.n)
    assert_close(fast.inertia_matrix(robot, grid).reshape(20, robot.n, robot.n), whole["M"])
    assert_close(fast.inverse_dynamics(robot, grid, qd.reshape(grid.shape), qdd.reshape(grid.shape)),
                 whole["tau"].reshape(4, 5, robot.n))
    assert fast.potential_energy(robot, grid).shape == (4, 5)
    assert fast.fk(robot, q[0]).shape == (4, 4)
    np.testing.assert_allclose(fast.fk(robot, q[0]), whole["fk"][0], rtol=0, atol=1e-15)
    assert fast.coriolis_matrix(robot, q[0], qd).shape == (20, robot.n, robot.n)  # q broadcast against qd


def test_workspaces_never_leak_into_results_or_across_threads(monkeypatch):
    """Chunks reuse a per-thread workspace: a result is not overwritten by the next call, and
    threads running at once (numpy releases the GIL) each get their own workspace."""
    robot = RANDOM[3]
    batches = [states(robot, k=30, seed=s) for s in range(4)]

    def both(b):
        return fast.inertia_matrix(robot, b[0]), fast.coriolis_matrix(robot, b[0], b[1]), fast.bias(robot, b[0], b[1])

    expected = [both(b) for b in batches]
    first = fast.inertia_matrix(robot, batches[0][0])
    fast.inertia_matrix(robot, batches[1][0])
    np.testing.assert_array_equal(first, expected[0][0])
    monkeypatch.setattr(fast, "CHUNK", 4)  # many chunks: the threads interleave
    with ThreadPoolExecutor(4) as pool:
        for got, want in zip(pool.map(both, batches * 3), expected * 3):
            for g, w in zip(got, want):
                assert_close(g, w)
    assert fast.workspace() is fast.workspace()
    fast.release_workspace()
    assert_close(fast.inertia_matrix(robot, batches[0][0]), expected[0][0])


def test_arguments_are_checked():
    robot = RANDOM[0]
    with pytest.raises(ShapeError, match="q: expected shape"):
        fast.inertia_matrix(robot, np.zeros(robot.n + 1))
    with pytest.raises(ShapeError, match="qd"):
        fast.coriolis_matrix(robot, np.zeros(robot.n), np.zeros(robot.n + 2))
    with pytest.raises(ValueError, match="rotor_model"):
        fast.inertia_matrix(robot, np.zeros(robot.n), "bogus")


def test_engine_methods_select_the_implementation():
    robot = resolve_robot("planar_2r_rotors")
    q, qd, qdd = states(robot, seed=8)
    fast_engine, literal = RefmodelEngine(robot, "full"), RefmodelEngine(robot, "full", method="literal")
    assert fast_engine.method == "fast" and literal.method == "literal"
    for name, args in (("mass_matrix", (q,)), ("coriolis_matrix", (q, qd)), ("inverse_dynamics", (q, qd, qdd)),
                       ("gravity", (q,)), ("kinetic_energy", (q, qd)), ("fk", (q,))):
        assert_close(getattr(fast_engine, name)(*args), getattr(literal, name)(*args), mass_scale(robot, q))
    with pytest.raises(ValueError, match="method"):
        RefmodelEngine(robot, method="quick")
