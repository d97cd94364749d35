"""Batched Pinocchio and MuJoCo adapters (``batched=True``) against their own per-call methods.

Expected values: the per-call methods of the same adapter (tested against the reference in
tests/test_pinocchio_adapter.py and tests/test_mujoco_adapter.py), evaluated row by row on
the same states. The batched path may take another route inside the engine (rneaInParallel
instead of nonLinearEffects, mj_kinematics alone for fk), so agreement is to rounding:
1e-12 of the quantity's magnitude over the batch. Also: Pinocchio's parallel-algorithm
convention (one configuration per column of an (n, N) array) checked by experiment, state
not leaking between batched MuJoCo calls, and the cross-check handing batched engines whole
batches.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from adapters.mujoco_ import MujocoEngine
from adapters.pinocchio_ import PinocchioEngine
from adapters.refmodel_ import RefmodelEngine
from adapters.registry import make_engine
from cases.catalog import resolve_robot
from refmodel.errors import ShapeError
from refmodel.sampling import sample_states
from reports.crosscheck import QUANTITIES, engine_values

RTOL = 1e-12
ROBOTS = ["panda", "puma560", "stanford_arm", "planar_2r_rotors", "scara"]
ENGINES = [(PinocchioEngine, "armature"), (PinocchioEngine, "full"), (MujocoEngine, "armature")]
EIDS = ["pinocchio-armature", "pinocchio-full", "mujoco"]


def per_row(engine, method: str, args: list[np.ndarray]) -> np.ndarray:
    return np.stack([np.asarray(getattr(engine, method)(*(a[k] for a in args)), dtype=float)
                     for k in range(len(args[0]))])


@pytest.mark.parametrize(("cls", "rotor_model"), ENGINES, ids=EIDS)
@pytest.mark.parametrize("name", ROBOTS)
def test_batched_methods_equal_per_call_methods(name, cls, rotor_model):
    robot = resolve_robot(name)
    states = sample_states(robot, 9, seed=3)
    single, batched = cls(robot, rotor_model), cls(robot, rotor_model, batched=True)
    assert not single.batched and batched.batched
    for quantity, (method, needs) in QUANTITIES.items():
        args = [getattr(states, f) for f in needs]
        got = np.asarray(getattr(batched, method)(*args), dtype=float)
        want = per_row(single, method, args)
        assert got.shape == want.shape, quantity
        scale = max(float(np.abs(want).max()), 1e-300)
        assert np.abs(got - want).max() <= RTOL * scale, (quantity, np.abs(got - want).max(), scale)


@pytest.mark.parametrize(("cls", "rotor_model"), ENGINES, ids=EIDS)
def test_batched_engine_keeps_single_calls_and_leading_axes(cls, rotor_model):
    robot = resolve_robot("puma560")
    states = sample_states(robot, 6, seed=4)
    single, batched = cls(robot, rotor_model), cls(robot, rotor_model, batched=True)
    q, qd = states.q, states.qd
    np.testing.assert_array_equal(batched.mass_matrix(q[0]), single.mass_matrix(q[0]))  # one configuration: per call
    grid_q, grid_qd = q.reshape(2, 3, robot.n), qd.reshape(2, 3, robot.n)
    C = batched.coriolis_matrix(grid_q, grid_qd)
    assert C.shape == (2, 3, robot.n, robot.n)
    np.testing.assert_allclose(C.reshape(6, robot.n, robot.n), batched.coriolis_matrix(q, qd), rtol=0, atol=0)
    assert np.shape(batched.kinetic_energy(grid_q, grid_qd)) == (2, 3)
    with pytest.raises(ShapeError, match="q"):
        batched.mass_matrix(np.zeros((4, robot.n + 1)))
    with pytest.raises(ShapeError, match="batch sizes differ"):
        batched.bias(q, qd[:3])
    with pytest.raises(ShapeError, match="wrench"):
        batched.static_torque(q, np.zeros((6, 5)))


def test_pinocchio_parallel_algorithms_take_one_configuration_per_column():
    """pin 4.1: rneaInParallel / abaInParallel(num_threads, ModelPool, q, v, a[, out]) on (n, N) arrays."""
    robot = resolve_robot("panda")
    P = PinocchioEngine(robot)
    states = sample_states(robot, 5, seed=5)
    pool = pin.ModelPool(P.model, 2)
    out = np.empty((robot.n, 5), order="F")
    pin.rneaInParallel(2, pool, np.asfortranarray(states.q.T), np.asfortranarray(states.qd.T),
                       np.asfortranarray(states.qdd.T), out)
    for k in range(5):
        np.testing.assert_allclose(out[:, k], pin.rnea(P.model, P.data, states.q[k], states.qd[k], states.qdd[k]),
                                   rtol=1e-13, atol=1e-12)
    qdd = pin.abaInParallel(2, pool, np.asfortranarray(states.q.T), np.asfortranarray(states.qd.T),
                            np.asfortranarray(states.tau.T))
    for k in range(5):
        np.testing.assert_allclose(qdd[:, k], pin.aba(P.model, P.data, states.q[k], states.qd[k], states.tau[k]),
                                   rtol=1e-12, atol=1e-12)


def test_batched_mujoco_leaves_no_state_behind():
    robot = resolve_robot("puma560")
    M = MujocoEngine(robot, batched=True)
    states = sample_states(robot, 4, seed=6)
    g = M.gravity(states.q)
    M.coriolis_matrix(states.q, states.qd)  # toggles gravity off and back on
    M.forward_dynamics(states.q, states.qd, 100 * states.tau)  # sets and clears qfrc_applied
    np.testing.assert_array_equal(M.gravity(states.q), g)
    assert not M.data.qfrc_applied.any()


def test_make_engine_builds_batched_engines_and_engine_values_hands_them_the_batch(monkeypatch):
    robot = resolve_robot("planar_2r_rotors")
    states = sample_states(robot, 5, seed=7)
    for name in ("pinocchio", "mujoco"):
        assert make_engine(name, robot, "armature", batched=True).batched
        assert not make_engine(name, robot, "armature").batched
    assert make_engine("refmodel", robot, "armature", batched=True).batched  # batched anyway
    engine = make_engine("pinocchio", robot, "armature", batched=True)
    calls = []
    original = PinocchioEngine.mass_matrix

    def spy(self, q):
        calls.append(np.shape(q))
        return original(self, q)

    monkeypatch.setattr(PinocchioEngine, "mass_matrix", spy)
    ev = engine_values(engine, "M", states)
    assert calls == [(5, robot.n)] and ev.values.shape == (5, robot.n, robot.n)
    np.testing.assert_allclose(ev.values, RefmodelEngine(robot, "armature").mass_matrix(states.q), rtol=1e-12,
                               atol=1e-12)
