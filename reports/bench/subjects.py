"""What ``robocheck bench`` times: the same quantities by every implementation, on the same states.

Each implementation is a :class:`Subject`: a name, whether it takes the whole batch or one
configuration per call, and one callable per quantity taking (q, qd, qdd) arrays of shape
(N, n). The quantities are those of the cross-check: fk (end-effector pose), J, M (= B),
C (Christoffel), g, bias (C qd + g) and tau (inverse dynamics), all in the armature rotor
model that the engines represent.

- ``ref fast`` / ``ref literal``: :mod:`refmodel.fast` (recursive) and the textbook
  formulas (:mod:`refmodel.lagrange`, :mod:`refmodel.coriolis`, :mod:`refmodel.dynamics`),
  on the whole batch, or one configuration per call (``1x1``);
- ``pin call``: the bare Pinocchio calls of design.md's "Speeds seen here", one per
  configuration in a Python loop (forwardKinematics + updateFramePlacement, computeFrameJacobian,
  crba, computeCoriolisMatrix, computeGeneralizedGravity, nonLinearEffects, rnea);
  ``pin batch``: the batched adapter (rneaInParallel where it applies);
- ``mj call``: the bare MuJoCo pipelines (mj_kinematics; + mj_comPos + mj_jacSite;
  + mj_makeM + mj_fullM; mj_comVel + mj_rne; mj_inverse; C by 2n bias evaluations),
  ``mj batch``: the batched adapter;
- ``<engine> call`` / ``<engine> batch`` for pybullet, Drake, iDynTree, DART and the
  Robotics Toolbox: their adapters, per call in a loop (the conversions included) and
  batched where the adapter has a batched mode (:func:`adapter_subjects`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from refmodel import coriolis, dynamics, fast, jacobians, kinematics, lagrange
from refmodel.lagrange import RotorModel
from refmodel.robot import DHRow, Inertial, LinkSpec, Robot, robot_from_dh

if TYPE_CHECKING:
    from adapters.mujoco_ import MujocoEngine

QUANTITIES = ("fk", "J", "M", "C", "g", "bias", "tau")
Fn = Callable[[np.ndarray, np.ndarray, np.ndarray], object]


@dataclass(frozen=True)
class Subject:
    """One implementation: ``batched`` callables take all N rows at once, others loop inside.

    ``max_single`` caps the configurations of a one-at-a-time subject (an engine at
    milliseconds per call is timed on fewer).
    """

    name: str
    batched: bool
    calls: dict[str, Fn]
    max_single: int | None = None


def _loop(fn: Callable[..., object], arity: int) -> Fn:
    """A per-call function applied to each row of (q, qd, qdd) in a Python loop."""
    if arity == 1:
        return lambda Q, V, A: [fn(q) for q in Q]
    if arity == 2:
        return lambda Q, V, A: [fn(q, v) for q, v in zip(Q, V)]
    return lambda Q, V, A: [fn(q, v, a) for q, v, a in zip(Q, V, A)]


ARITY = {"fk": 1, "J": 1, "M": 1, "C": 2, "g": 1, "bias": 2, "tau": 3}


def refmodel_subjects(robot: Robot) -> list[Subject]:
    """ref fast / ref literal, batched and one configuration per call."""
    rm: RotorModel = "armature"
    fast_fns: dict[str, Callable[..., object]] = {
        "fk": lambda q: fast.fk(robot, q), "J": lambda q: fast.jacobian(robot, q),
        "M": lambda q: fast.inertia_matrix(robot, q, rm), "C": lambda q, v: fast.coriolis_matrix(robot, q, v, rm),
        "g": lambda q: fast.gravity(robot, q), "bias": lambda q, v: fast.bias(robot, q, v, rm),
        "tau": lambda q, v, a: fast.inverse_dynamics(robot, q, v, a, rotor_model=rm),
    }
    literal_fns: dict[str, Callable[..., object]] = {
        "fk": lambda q: kinematics.fk(robot, q), "J": lambda q: jacobians.jacobian(robot, q),
        "M": lambda q: lagrange.inertia_matrix(robot, q, rm),
        "C": lambda q, v: coriolis.coriolis_matrix(robot, q, v, rm),
        "g": lambda q: lagrange.gravity(robot, q), "bias": lambda q, v: dynamics.bias(robot, q, v, rm),
        "tau": lambda q, v, a: dynamics.inverse_dynamics(robot, q, v, a, rotor_model=rm),
    }

    def batch(fns: dict[str, Callable[..., object]]) -> dict[str, Fn]:
        args: dict[int, Callable[..., tuple[np.ndarray, ...]]] = {
            1: lambda Q, V, A: (Q,), 2: lambda Q, V, A: (Q, V), 3: lambda Q, V, A: (Q, V, A)}

        def bind(f: Callable[..., object], a: Callable[..., tuple[np.ndarray, ...]]) -> Fn:
            return lambda Q, V, A: f(*a(Q, V, A))

        return {k: bind(f, args[ARITY[k]]) for k, f in fns.items()}

    return [
        Subject("ref fast", True, batch(fast_fns)),
        Subject("ref literal", True, batch(literal_fns)),
        Subject("ref fast 1x1", False, {k: _loop(f, ARITY[k]) for k, f in fast_fns.items()}),
        Subject("ref literal 1x1", False, {k: _loop(f, ARITY[k]) for k, f in literal_fns.items()}),
    ]


def pinocchio_subjects(robot: Robot) -> list[Subject]:
    """pin call (bare calls in a loop) and pin batch (the batched adapter)."""
    import pinocchio as pin

    from adapters.pinocchio_ import PinocchioEngine

    e = PinocchioEngine(robot)
    m, d, f, lwa = e.model, e.data, e.ee_frame, pin.LOCAL_WORLD_ALIGNED

    def fk1(q: np.ndarray) -> object:
        pin.forwardKinematics(m, d, q)
        return pin.updateFramePlacement(m, d, f)

    bare: dict[str, Callable[..., object]] = {
        "fk": fk1, "J": lambda q: pin.computeFrameJacobian(m, d, q, f, lwa), "M": lambda q: pin.crba(m, d, q),
        "C": lambda q, v: pin.computeCoriolisMatrix(m, d, q, v), "g": lambda q: pin.computeGeneralizedGravity(m, d, q),
        "bias": lambda q, v: pin.nonLinearEffects(m, d, q, v), "tau": lambda q, v, a: pin.rnea(m, d, q, v, a),
    }
    return [Subject("pin call", False, {k: _loop(fn, ARITY[k]) for k, fn in bare.items()}),
            Subject("pin batch", True, _engine_batch(PinocchioEngine(robot, batched=True)))]


def mujoco_subjects(robot: Robot) -> list[Subject]:
    """mj call (bare pipelines in a loop) and mj batch (the batched adapter)."""
    from adapters.mujoco_ import MujocoEngine

    bare = _mujoco_pipelines(MujocoEngine(robot), robot.n)
    return [Subject("mj call", False, {k: _loop(fn, ARITY[k]) for k, fn in bare.items()}),
            Subject("mj batch", True, _engine_batch(MujocoEngine(robot, batched=True)))]


def _mujoco_pipelines(e: MujocoEngine, n: int) -> dict[str, Callable[..., object]]:
    """The minimal MuJoCo pipeline of each quantity on one configuration, on the model and data
    of the per-call engine ``e`` (results in preallocated arrays)."""
    import mujoco

    m, d, site = e.model, e.data, e.site
    jacp, jacr, M, h = np.zeros((3, n)), np.zeros((3, n)), np.zeros((n, n)), np.zeros(n)
    zero = np.zeros(n)

    def pos(q: np.ndarray) -> None:
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)

    def fk1(q: np.ndarray) -> object:
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        return d.site_xpos[site]

    def jac1(q: np.ndarray) -> object:
        pos(q)
        mujoco.mj_jacSite(m, d, jacp, jacr, site)
        return jacp

    def M1(q: np.ndarray) -> object:
        pos(q)
        mujoco.mj_makeM(m, d)
        mujoco.mj_fullM(m, d, M)
        return M

    def rne(v: np.ndarray, out: np.ndarray) -> np.ndarray:
        d.qvel[:] = v
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, out)
        return out

    def bias1(q: np.ndarray, v: np.ndarray) -> object:
        pos(q)
        return rne(v, h)

    def tau1(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> object:
        d.qpos[:], d.qvel[:], d.qacc[:] = q, v, a
        mujoco.mj_inverse(m, d)
        return d.qfrc_inverse

    return {"fk": fk1, "J": jac1, "M": M1, "C": _mujoco_coriolis(m, n, pos, rne), "g": lambda q: bias1(q, zero),
            "bias": bias1, "tau": tau1}


def _mujoco_coriolis(m: Any, n: int, pos: Callable[[np.ndarray], None],
                     rne: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> Callable[..., object]:
    """C(q, qd) by 2n bias evaluations with gravity off, C[:, j] = (h(qd + e_j) - h(qd - e_j)) / 4
    (exact: h is quadratic in qd; MuJoCo has no C), after one position pass ``pos``."""
    import mujoco

    hp, hm = np.zeros(n), np.zeros(n)
    nograv = m.opt.disableflags | int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)

    def C1(q: np.ndarray, v: np.ndarray) -> object:
        flags = m.opt.disableflags
        m.opt.disableflags = nograv
        pos(q)
        C = np.empty((n, n))
        for j in range(n):
            w = v.copy()
            w[j] += 1.0
            rne(w, hp)
            w[j] -= 2.0
            C[:, j] = (hp - rne(w, hm)) / 4.0
        m.opt.disableflags = flags
        return C

    return C1


#: Protocol method of each timed quantity.
METHODS = {"fk": "fk", "J": "jacobian", "M": "mass_matrix", "C": "coriolis_matrix", "g": "gravity", "bias": "bias",
           "tau": "inverse_dynamics"}


def _engine_batch(engine: object) -> dict[str, Fn]:
    """The protocol methods of a batched engine, each called once on all rows."""
    args: dict[int, Callable[..., tuple[np.ndarray, ...]]] = {
        1: lambda Q, V, A: (Q,), 2: lambda Q, V, A: (Q, V), 3: lambda Q, V, A: (Q, V, A)}

    def bind(method: Callable[..., object], a: Callable[..., tuple[np.ndarray, ...]]) -> Fn:
        return lambda Q, V, A: method(*a(Q, V, A))

    return {k: bind(getattr(engine, m), args[ARITY[k]]) for k, m in METHODS.items()}


#: The engines timed through their adapters (not through bare calls), and the configurations
#: a one-at-a-time timing of each is capped at (None: as many as the other subjects).
ADAPTER_ENGINES: dict[str, int | None] = {"pybullet": None, "drake": None, "idyntree": None, "dart": None,
                                          "rtb": 20}


def adapter_subjects(robot: Robot) -> list[Subject]:
    """``<engine> call`` (the adapter's per-call methods in a loop: conversions included) and,
    where the adapter has a batched mode, ``<engine> batch``, for each installed engine of
    :data:`ADAPTER_ENGINES`. A quantity the engine cannot provide is left out."""
    from adapters.registry import available_engines, engine_factory, make_engine

    out = []
    for name, cap in ADAPTER_ENGINES.items():
        if name not in available_engines():
            continue
        e = make_engine(name, robot)
        calls = {k: _loop(getattr(e, m), ARITY[k]) for k, m in METHODS.items()}
        out.append(Subject(f"{name} call", False, _available(calls, robot.n), cap))
        if getattr(engine_factory(name), "batch_option", False):
            out.append(Subject(f"{name} batch", True, _available(_engine_batch(make_engine(name, robot, batched=True)),
                                                                 robot.n)))
    return out


def _available(calls: dict[str, Fn], n: int) -> dict[str, Fn]:
    """The calls that do not raise NotImplementedError on a zero state."""
    z = np.zeros((1, n))
    out = {}
    for k, fn in calls.items():
        try:
            fn(z, z, z)
        except NotImplementedError:
            continue
        out[k] = fn
    return out


def random_chain(n: int, seed: int = 0) -> Robot:
    """A random all-revolute standard-DH arm with n joints and valid inertias (seeded).

    a in [0.05, 0.3] m, d in [-0.1, 0.3] m, alpha and theta uniform, masses 0.5-5 kg,
    centres of mass within the link, principal moments from non-negative second moments
    (triangle inequality by construction), gravity -9.81 m/s^2 along z_0.
    """
    rng = np.random.default_rng(seed)
    rows, specs = [], []
    for i in range(n):
        rows.append(DHRow("revolute", float(rng.uniform(0.05, 0.3)), float(rng.uniform(-np.pi, np.pi)),
                          float(rng.uniform(-0.1, 0.3)), float(rng.uniform(-np.pi, np.pi))))
        m = float(rng.uniform(0.5, 5.0))
        s = m * rng.uniform(1e-4, 1e-2, size=3)
        I = np.diag([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
        specs.append(LinkSpec(f"link{i + 1}", Inertial(m, rng.uniform(-0.1, 0.1, size=3), I)))
    return robot_from_dh(f"chain{n}", rows, specs, gravity=(0.0, 0.0, -9.81))
