"""A deliberately faulty engine (test-only): a real adapter with one planted bug.

Each bug is of a kind real engines and URDF importers have had. Building bugs corrupt
the robot description before the wrapped engine is built (as a buggy importer would);
output bugs alter one quantity of the wrapped engine. The harness must detect every one
and localise it (tests/test_detection.py). Use from the command line as
``module:attribute``, e.g. ``--engine tests.faulty_engine:GravitySign``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from adapters.registry import make_engine
from refmodel.coriolis import christoffel
from refmodel.kinematics import chain_poses
from refmodel.quaternion import matrix_to_quat, quat_to_matrix
from refmodel.robot import Inertial, Joint, Link, Robot
from refmodel.rotations import Rx, skew
from refmodel.transforms import inverse, rot4
from reports.localise import rebuilt_in_convention

BASE_ENGINE = "pinocchio"


def _replace_link(robot: Robot, i: int, **changes: Any) -> Robot:
    links = list(robot.links)
    links[i] = dataclasses.replace(links[i], **changes)
    return dataclasses.replace(robot, links=tuple(links))


def _heaviest_anisotropic(robot: Robot) -> int:
    """The link whose tensor is the most anisotropic, weighted by size (where a bug shows most)."""
    def score(lk: Link) -> float:
        w = np.linalg.eigvalsh(lk.inertial.inertia)
        return float(w[-1] - w[0])
    return int(np.argmax([score(lk) for lk in robot.links]))


def _offset_link(robot: Robot) -> int:
    """The heaviest link whose COM is away from its frame origin."""
    return int(np.argmax([lk.inertial.mass * np.linalg.norm(lk.inertial.com) for lk in robot.links]))


# ----------------------------------------------------------------- building bugs (robot -> robot)

def inertia_wrong_frame(robot: Robot) -> Robot:
    """Tensor given in the wrong axes (e.g. y-up vs z-up importer): I' = Rx(pi/2) I Rx(pi/2)^T."""
    i = _heaviest_anisotropic(robot)
    R = Rx(np.pi / 2)
    I = robot.links[i].inertial
    return _replace_link(robot, i, inertial=Inertial(I.mass, I.com, R @ I.inertia @ R.T))


def missing_parallel_axis(robot: Robot) -> Robot:
    """Tensor about the link-frame origin taken as about the COM: I' = I + m (c^T c 1 - c c^T)."""
    i = _offset_link(robot)
    I = robot.links[i].inertial
    c = np.asarray(I.com)
    steiner = I.mass * (c @ c * np.eye(3) - np.outer(c, c))
    return _replace_link(robot, i, inertial=Inertial(I.mass, c, I.inertia + steiner))


def com_at_body_origin(robot: Robot) -> Robot:
    """COM offset not applied (the MuJoCo ipos trap): the COM lands at the body origin."""
    i = _offset_link(robot)
    lk = robot.links[i]
    com_link = -lk.frame[:3, :3].T @ lk.frame[:3, 3]  # the body origin in link coordinates
    return _replace_link(robot, i, inertial=Inertial(lk.inertial.mass, com_link, lk.inertial.inertia))


def gravity_sign(robot: Robot) -> Robot:
    """g0 with the wrong sign."""
    return dataclasses.replace(robot, gravity=-robot.gravity)


def gravity_axis(robot: Robot) -> Robot:
    """g0 along the wrong axis (y-up vs z-up): components cycled."""
    return dataclasses.replace(robot, gravity=np.roll(robot.gravity, 1))


def armature_missing(robot: Robot) -> Robot:
    """Rotor inertia dropped (armature not set); rotor masses kept."""
    joints = tuple(dataclasses.replace(j, rotor=dataclasses.replace(j.rotor, inertia=0.0)) if j.rotor else j
                   for j in robot.joints)
    return dataclasses.replace(robot, joints=joints)


def joint_axis_flipped(robot: Robot) -> Robot:
    """The axis of the middle joint points the other way (URDF axis sign lost): motion reversed."""
    k = robot.n // 2
    F = rot4(Rx(np.pi))
    joints, links = list(robot.joints), list(robot.links)
    joints[k] = dataclasses.replace(joints[k], placement=joints[k].placement @ F)
    links[k] = dataclasses.replace(links[k], frame=inverse(F) @ links[k].frame)
    ee = robot.ee
    if k + 1 < robot.n:
        joints[k + 1] = dataclasses.replace(joints[k + 1], placement=inverse(F) @ joints[k + 1].placement)
    else:
        ee = inverse(F) @ ee
    return dataclasses.replace(robot, joints=tuple(joints), links=tuple(links), ee=ee)


def prismatic_as_revolute(robot: Robot) -> Robot:
    """The first prismatic joint imported as revolute."""
    k = next(i for i, j in enumerate(robot.joints) if j.kind == "prismatic")
    joints = list(robot.joints)
    joints[k] = Joint(**{**dataclasses.asdict(joints[k]), "kind": "revolute", "rotor": joints[k].rotor})
    return dataclasses.replace(robot, joints=tuple(joints))


def off_by_one_link(robot: Robot) -> Robot:
    """Inertial data hung one body too far: body i carries link i-1's data (body 1 keeps its own)."""
    links = list(robot.links)
    shifted = [links[0].inertial] + [lk.inertial for lk in links[:-1]]
    return dataclasses.replace(robot, links=tuple(dataclasses.replace(lk, inertial=s)
                                                  for lk, s in zip(links, shifted, strict=True)))


def friction_missing(robot: Robot) -> Robot:
    """Viscous friction dropped."""
    return dataclasses.replace(robot, joints=tuple(dataclasses.replace(j, viscous_friction=0.0)
                                                   for j in robot.joints))


# ----------------------------------------------------------------- output bugs (engine -> engine)

class _Wrapped:
    """An engine whose methods are those of ``inner`` except the ones overridden."""

    batched = False  # the overridden methods take one configuration

    def __init__(self, inner: Any) -> None:
        self._inner = inner
        self.robot = inner.robot

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


class _JacobianColumnsSwapped(_Wrapped):
    def jacobian(self, q: np.ndarray) -> np.ndarray:
        J = np.asarray(self._inner.jacobian(q))
        return J[:, [1, 0, *range(2, J.shape[1])]]


class _JacobianWorldFrame(_Wrapped):
    def jacobian(self, q: np.ndarray) -> np.ndarray:
        J = np.array(self._inner.jacobian(q))
        p_e = np.asarray(self._inner.fk(q))[:3, 3]
        J[:3] = J[:3] + skew(p_e) @ J[3:]  # velocity of the point at the world origin (WORLD)
        return J


class _CoriolisSign(_Wrapped):
    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return -np.asarray(self._inner.coriolis_matrix(q, qd))


class _ExtraVelocityTorque(_Wrapped):
    """A wrong velocity term: ``_extra(q, qd)`` added to the bias and inverse dynamics (and
    taken off the torque of forward dynamics), consistently."""

    def _extra(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return np.asarray(self._inner.bias(q, qd)) + self._extra(q, qd)

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return np.asarray(self._inner.inverse_dynamics(q, qd, qdd)) + self._extra(q, qd)

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return np.asarray(self._inner.forward_dynamics(q, qd, np.asarray(tau) - self._extra(q, qd)))


class _CentrifugalFactor(_ExtraVelocityTorque):
    """Velocity terms doubled in the recursive algorithm: bias = g + 2 C qd (and tau, qdd)."""

    def _extra(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return np.asarray(self._inner.bias(q, qd)) - np.asarray(self._inner.gravity(q))


class _PrismaticMotionScaled(_Wrapped):
    """An importer keeping a non-unit prismatic axis (axis="0 0 3") in the forward kinematics
    while its Jacobian and dynamics normalise it (pybullet 3.2.7, docs/findings.md): the pose of
    every link from the first prismatic joint on is computed at q_i -> 3 q_i."""

    def _scaled(self, q: np.ndarray) -> np.ndarray:
        q = np.array(q, dtype=float)
        i = list(self.robot.kinds).index("prismatic")
        q[..., i] *= 3.0
        return q

    def fk(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(self._inner.fk(self._scaled(q)))

    def body_state(self, q: np.ndarray) -> Any:
        return self._inner.body_state(self._scaled(q))


class _WrenchSign(_Wrapped):
    def static_torque(self, q: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        return -np.asarray(self._inner.static_torque(q, wrench))


class _QMapped(_Wrapped):
    """Every quantity of the inner engine evaluated at a mapped configuration q -> _map(q) (the
    engine reads the joint positions wrongly, everywhere)."""

    def _map(self, q: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def __getattr__(self, name: str) -> Any:
        fn = getattr(self._inner, name)
        if name not in _Q_METHODS:
            return fn

        def mapped(q: np.ndarray, *rest: Any) -> Any:
            return fn(self._map(np.array(q, dtype=float)), *rest)
        return mapped


_Q_METHODS = {"fk", "jacobian", "mass_matrix", "bias", "gravity", "coriolis_matrix", "inverse_dynamics",
              "forward_dynamics", "static_torque", "kinetic_energy", "potential_energy", "body_state"}


class _JointOffsetDropped(_QMapped):
    """A DH theta offset (joint zero position) lost by the importer: joint 2 (joint 1 of a 1-joint
    robot) is read 0.3 rad (m) off everywhere (q_2 -> q_2 + 0.3)."""

    OFFSET = 0.3

    def _map(self, q: np.ndarray) -> np.ndarray:
        q[..., min(1, q.shape[-1] - 1)] += self.OFFSET
        return q


class _JointsClamped(_QMapped):
    """Joint positions clamped to limits read in the wrong unit: the file's radians taken for
    degrees (limit x pi/180), so every joint is clamped to a sliver of its range."""

    def _map(self, q: np.ndarray) -> np.ndarray:
        lo = np.array([j.limits[0] if j.limits else -np.inf for j in self.robot.joints]) * np.pi / 180
        hi = np.array([j.limits[1] if j.limits else np.inf for j in self.robot.joints]) * np.pi / 180
        return np.clip(q, lo, hi)


def _float32(x: Any) -> Any:
    return np.asarray(x, dtype=np.float32).astype(float)


class _Float32(_Wrapped):
    """An engine computing in single precision: inputs and every output rounded to float32
    (relative errors ~1e-7 everywhere, no parameter wrong)."""

    def __getattr__(self, name: str) -> Any:
        fn = getattr(self._inner, name)
        if name not in _Q_METHODS:
            return fn

        def single(*args: Any) -> Any:
            out = fn(*(_float32(a) for a in args))
            if name == "body_state":
                return type(out)(*(_float32(getattr(out, f.name)) for f in dataclasses.fields(out)))
            return _float32(out)
        return single


class _JacobianFlange(_Wrapped):
    """The Jacobian of the flange (the last joint's body origin) while fk has the tool: the
    linear rows are the velocity of the flange, v_f = v_e + omega x (p_f - p_e)."""

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        J = np.array(self._inner.jacobian(q))
        p_f = chain_poses(self.robot, q).body[-1][:3, 3]
        p_e = np.asarray(self._inner.fk(q))[:3, 3]
        J[:3] = J[:3] - skew(p_f - p_e) @ J[3:]
        return J


class _JacobianLocalFrame(_Wrapped):
    """The Jacobian in the end-effector frame (Pinocchio's LOCAL) instead of base axes:
    J' = diag(R_e^T, R_e^T) J."""

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        J = np.asarray(self._inner.jacobian(q))
        Rt = np.asarray(self._inner.fk(q))[:3, :3].T
        return np.vstack([Rt @ J[:3], Rt @ J[3:]])


class _QuaternionReordered(_Wrapped):
    """fk's orientation rebuilt from a quaternion whose components are read in the wrong order:
    (x, y, z, w) taken for (w, x, y, z)."""

    def fk(self, q: np.ndarray) -> np.ndarray:
        T = np.array(self._inner.fk(q))
        w, x, y, z = matrix_to_quat(T[:3, :3])
        T[:3, :3] = quat_to_matrix(np.array([x, y, z, w]))
        return T


def _centrifugal_only(robot: Robot, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C without the cross terms: c_ij = c_ijj qd_j, from the Christoffel symbols c_ijk of B
    (refmodel.coriolis; the armature is constant, so they are those of either rotor model)."""
    c = christoffel(robot, q, "armature")
    return np.einsum("ijj->ij", c) * np.asarray(qd, dtype=float)


class _CoriolisCrossTermsDropped(_ExtraVelocityTorque):
    """Only the centrifugal terms c_ijj qd_j^2 are kept; the Coriolis cross terms
    2 c_ijk qd_j qd_k (j != k) are dropped, in C, the bias and everything after them."""

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return _centrifugal_only(self.robot, q, qd)

    def _extra(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return (_centrifugal_only(self.robot, q, qd) - np.asarray(self._inner.coriolis_matrix(q, qd))) @ qd


class _KineticEnergyWithoutArmature(_Wrapped):
    """T computed from the links alone: the rotor term 1/2 sum k_r^2 I_m qd_i^2 of the armature
    model is missing (the armature is in M, not in the energy; cf. Pinocchio's MJCF finding)."""

    def kinetic_energy(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        arm = np.array([j.rotor.gear_ratio**2 * j.rotor.inertia if j.rotor else 0.0 for j in self.robot.joints])
        qd = np.asarray(qd, dtype=float)
        return np.asarray(self._inner.kinetic_energy(q, qd)) - 0.5 * float(arm @ qd**2)


class _PotentialEnergyDatum(_Wrapped):
    """U measured from another datum (a base 1 m lower): U + m_tot g 1 m, a constant."""

    def potential_energy(self, q: np.ndarray) -> np.ndarray:
        m_tot = sum(lk.inertial.mass for lk in self.robot.links) + sum(self.robot.rotor_masses)
        return np.asarray(self._inner.potential_energy(q)) + m_tot * float(np.linalg.norm(self.robot.gravity))


def _orthonormal_to(v: np.ndarray, k: int) -> list[np.ndarray]:
    """``k`` orthonormal vectors orthogonal to ``v`` (Gram-Schmidt on the coordinate axes)."""
    basis = [v / np.linalg.norm(v)] if np.linalg.norm(v) > 0 else []
    out: list[np.ndarray] = []
    for e in np.eye(len(v)):
        w = e - sum((e @ b) * b for b in basis + out)
        if np.linalg.norm(w) > 1e-6 and len(out) < k:
            out.append(w / np.linalg.norm(w))
    return out


class _CoriolisSkewChange(_Wrapped):
    """Another valid factorisation: C' = C + K with K skew-symmetric and K qd = 0, so C' qd and
    everything downstream agree and B-dot - 2C' stays skew-symmetric (not Christoffel's C)."""

    def _K(self, qd: np.ndarray) -> np.ndarray:
        qd = np.asarray(qd, dtype=float)
        basis = _orthonormal_to(qd, 2)
        if len(basis) < 2:  # n < 3: the only skew K with K qd = 0 is 0
            return np.zeros((len(qd), len(qd)))
        a, b = basis
        return float(np.linalg.norm(qd)) * (np.outer(a, b) - np.outer(b, a))

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return np.asarray(self._inner.coriolis_matrix(q, qd)) + self._K(qd)


class _CoriolisNonSkewChange(_CoriolisSkewChange):
    """C' = C + a b^T with b orthogonal to qd: C' qd agrees, but B-dot - 2C' is not skew."""

    def _K(self, qd: np.ndarray) -> np.ndarray:
        qd = np.asarray(qd, dtype=float)
        basis = _orthonormal_to(qd, 2)
        if not basis:  # n = 1: nothing is orthogonal to qd
            return np.zeros((len(qd), len(qd)))
        a, b = (basis * 2)[:2]  # n = 2: a = b, K = b b^T (symmetric, K qd = 0)
        return float(np.linalg.norm(qd)) * np.outer(a, b)


# ----------------------------------------------------------------- more building bugs


def link_mass_1e6(robot: Robot) -> Robot:
    """One link's mass off by a relative 1e-6 (a rounded value in a file): the heaviest link."""
    i = int(np.argmax([lk.inertial.mass for lk in robot.links]))
    I = robot.links[i].inertial
    return _replace_link(robot, i, inertial=Inertial(I.mass * (1 + 1e-6), I.com, I.inertia * (1 + 1e-6)))


def rotor_mass_dropped(robot: Robot) -> Robot:
    """Rotor masses m_m dropped (the importer has nowhere to put a motor's mass); inertias kept."""
    joints = tuple(dataclasses.replace(j, rotor=dataclasses.replace(j.rotor, mass=0.0)) if j.rotor else j
                   for j in robot.joints)
    return dataclasses.replace(robot, joints=joints)


def gear_ratio_not_squared(robot: Robot) -> Robot:
    """Armature k_r I_m instead of k_r^2 I_m (the gear ratio applied once)."""
    joints = tuple(dataclasses.replace(j, rotor=dataclasses.replace(j.rotor, inertia=j.rotor.inertia / abs(
        j.rotor.gear_ratio))) if j.rotor else j for j in robot.joints)
    return dataclasses.replace(robot, joints=joints)


def mdh_read_as_dh(robot: Robot) -> Robot:
    """A modified-DH (Craig) table read as standard DH (and a standard one as modified): same rows
    and link data, the other convention. A robot without a DH table is left as it is."""
    if robot.dh is None or robot.convention not in ("dh", "mdh"):
        return robot
    return rebuilt_in_convention(robot, "dh" if robot.convention == "mdh" else "mdh")


def tool_transform_missing(robot: Robot) -> Robot:
    """The tool (end-effector) transform dropped: the end-effector is the last link frame."""
    return dataclasses.replace(robot, ee=robot.links[-1].frame)


def _products_flipped(I: np.ndarray) -> np.ndarray:
    I = np.asarray(I, dtype=float)
    return 2 * np.diag(np.diag(I)) - I


def _physical(I: np.ndarray) -> bool:
    """Positive principal moments satisfying the triangle inequality (what an engine accepts)."""
    w = np.linalg.eigvalsh(I)
    return bool(w[0] > 0 and w[2] <= w[0] + w[1])


def _largest_products(robot: Robot) -> int:
    """The link after the first with the largest products of inertia whose flipped tensor is still
    physical (the wrong sign that no validity check catches; link 1 turns about the fixed axis 1:
    of its tensor only the moment about that axis enters the dynamics)."""
    first = 1 if robot.n > 1 else 0
    score = [np.abs(lk.inertial.inertia - np.diag(np.diag(lk.inertial.inertia))).max()
             if _physical(_products_flipped(lk.inertial.inertia)) else -1.0 for lk in robot.links[first:]]
    return first + int(np.argmax(score))


def products_of_inertia_sign(robot: Robot) -> Robot:
    """Products of inertia with the wrong sign (ixy = +int xy dm taken for -int xy dm, a
    convention mix between file formats and CAD exports): I' = 2 diag(I) - I."""
    i = _largest_products(robot)
    I = robot.links[i].inertial
    if not _physical(_products_flipped(I.inertia)):
        return robot  # no link where the wrong sign gives a tensor an engine would accept
    return _replace_link(robot, i, inertial=Inertial(I.mass, I.com, _products_flipped(I.inertia)))


BuildBug = Callable[[Robot], Robot]

#: bug name -> (how it is planted, the quantity and link it must be localised to)
BUGS: dict[str, tuple[BuildBug | type[_Wrapped], str]] = {
    "inertia_wrong_frame": (inertia_wrong_frame, "inertia tensor"),
    "missing_parallel_axis": (missing_parallel_axis, "inertia tensor"),
    "com_at_body_origin": (com_at_body_origin, "centre of mass"),
    "gravity_sign": (gravity_sign, "gravity sign"),
    "gravity_axis": (gravity_axis, "gravity vector"),
    "armature_missing": (armature_missing, "armature"),
    "joint_axis_flipped": (joint_axis_flipped, "axis"),
    "prismatic_as_revolute": (prismatic_as_revolute, "prismatic joint treated as revolute"),
    "off_by_one_link": (off_by_one_link, "off-by-one"),
    "friction_missing": (friction_missing, "friction"),
    "jacobian_columns_swapped": (_JacobianColumnsSwapped, "columns reordered"),
    "jacobian_world_frame": (_JacobianWorldFrame, "reference frame"),
    "coriolis_sign": (_CoriolisSign, "sign error"),
    "centrifugal_factor": (_CentrifugalFactor, "velocity terms scaled"),
    "wrench_sign": (_WrenchSign, "wrench sign"),
    "prismatic_motion_scaled": (_PrismaticMotionScaled, "motion is scaled by 3"),
    "joint_offset_dropped": (_JointOffsetDropped, "zero position is offset by 0.3 rad"),
    "joints_clamped": (_JointsClamped, "position is clamped to [-0.0487"),
    "float32_engine": (_Float32, "single precision"),
    "link_mass_1e6": (link_mass_1e6, "mass"),
    "rotor_mass_dropped": (rotor_mass_dropped, "rotor masses"),
    "gear_ratio_not_squared": (gear_ratio_not_squared, "k_r I_m (gear ratio not squared)"),
    "mdh_read_as_dh": (mdh_read_as_dh, "modified DH (Craig) table read as standard DH"),
    "tool_transform_missing": (tool_transform_missing, "end-effector (tool) transform"),
    "jacobian_flange": (_JacobianFlange, "flange"),
    "jacobian_local_frame": (_JacobianLocalFrame, "end-effector frame (LOCAL)"),
    "quaternion_reordered": (_QuaternionReordered, "quaternion components reordered"),
    "coriolis_cross_terms_dropped": (_CoriolisCrossTermsDropped, "cross terms"),
    "kinetic_energy_without_armature": (_KineticEnergyWithoutArmature, "kinetic energy without the rotor"),
    "potential_energy_datum": (_PotentialEnergyDatum, "datum"),
    "coriolis_skew_change": (_CoriolisSkewChange, "B-dot - 2C is skew-symmetric"),
    "coriolis_nonskew_change": (_CoriolisNonSkewChange, "B-dot - 2C is not skew-symmetric"),
    "products_of_inertia_sign": (products_of_inertia_sign, "products of inertia with the wrong sign"),
}


def faulty_engine(bug: str, robot: Robot, base: str = BASE_ENGINE) -> Any:
    """The ``base`` engine for ``robot`` with ``bug`` planted."""
    plant, _ = BUGS[bug]
    if isinstance(plant, type):
        return plant(make_engine(base, robot, "armature"))
    return make_engine(base, plant(robot), "armature")


def _factory(bug: str) -> Callable[[Robot], Any]:
    def build(robot: Robot) -> Any:
        return faulty_engine(bug, robot)
    build.__name__ = "".join(p.title() for p in bug.split("_"))
    return build


for _bug in BUGS:
    globals()[_factory(_bug).__name__] = _factory(_bug)
