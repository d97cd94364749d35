"""DART behind the Engine protocol (trailing underscore: does not shadow ``dartpy``).

The model is a :class:`dartpy.dynamics.Skeleton` built programmatically from the refmodel
:class:`~refmodel.robot.Robot`, mirroring the internal chain
X_b,j = X_b,j-1 placement_j Jz(q_j) (design.md, "Conventions"):

- joint j is ``createRevoluteJointAndBodyNodePair`` / ``createPrismaticJointAndBodyNodePair``
  on body j-1 with ``mT_ParentBodyToJoint = placement_j``, ``mT_ChildBodyToJoint`` the
  identity (body j's frame is the joint frame after the motion) and ``mAxis = z``;
- the first joint is created with parent ``None``: DART then attaches that revolute or
  prismatic joint to the world, so the base is fixed. (DART's URDF loader instead puts a
  6-dof FreeJoint under the root link unless ``DartLoaderOptions.mDefaultRootJointType``
  is FIXED.) Building programmatically rather than through
  :func:`refmodel.urdf_writer.robot_to_urdf` and ``DartLoader`` is the more faithful path:
  placements are passed as matrices (no rpy round trip), there is no massless ``ee`` link
  (DART warns about it and it is not a body of the chain), and no URDF ``<dynamics>``
  damping has to be undone;
- body j carries :func:`refmodel.bodies.augmented_inertials` (link j through
  ``links[j].frame`` plus the point mass of the rotor of joint j+1 at joint j+1's origin),
  set with ``setMass``, ``setLocalCOM`` (COM in body axes) and
  ``setMomentOfInertia(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)`` (tensor about the COM in body axes;
  every body's inertia must be set: a BodyNode defaults to 1 kg and a unit tensor). The
  values are read back after building: DART ignores a non-finite mass with only a console
  warning, which the adapter turns into a :class:`DartBuildError`;
- the end-effector is the point ``robot.ee`` on body n; gravity ``setGravity(g0)``.

Conventions converted and traps met (DART 6.20, each checked in
``tests/test_dart_adapter.py``):

- Jacobian: ``BodyNode.getWorldJacobian(offset)`` (offset = p_e in body n's frame) is
  [omega; v] in world axes; the adapter returns [J_P; J_O] = [v; omega].
- fk: ``getWorldTransform()`` of body n times ``robot.ee``.
- B = ``getMassMatrix``; bias C qd + g = ``getCoriolisAndGravityForces``; g =
  ``getGravityForces`` (the sign of tau, g = dU/dq); C qd = ``getCoriolisForces``, which
  involves no gravity, so the Christoffel C is derived exactly by polarisation of it
  (:mod:`adapters.christoffel`; DART exposes no C matrix).
- Friction: DART's joint damping is *implicit*: tau_d = -d (qd + h qdd) with h the
  skeleton's time step, in ``computeForwardDynamics`` and in ``computeInverseDynamics``
  with ``withDampingForces=True``; its Coulomb friction acts only in the constraint
  solver of a World step. Neither is the textbook F_v qd + F_s sgn(qd), so joint damping
  and friction are left 0 and the adapter adds :meth:`refmodel.robot.Robot.friction` to
  ``computeInverseDynamics(False, False, False)`` and subtracts it from tau before
  ``setForces`` + ``computeForwardDynamics``.
- Statics: ``addExtForce(-f, p_e, isForceLocal=False, isOffsetLocal=True)`` and
  ``addExtTorque(-mu, isLocal=False)`` put the reaction -gamma_e (the force the
  environment exerts on the end-effector) on body n; ``computeInverseDynamics(
  withExternalForces=True)`` at qd = qdd = 0 with gravity switched off gives
  tau = -J^T (-gamma_e) = J^T gamma_e. External forces are cleared afterwards (they
  would enter forward dynamics).
- Energies: ``computeKineticEnergy`` (sum of body energies), ``computePotentialEnergy``
  = -sum m g0^T p_c with the world origin as zero level (the refmodel convention), plus
  the constant potential of the rotor of joint 1 (it sits on the base, not in the
  model: :attr:`refmodel.robot.Robot.base_rotor_potential`).
- Armature: DART 6.20 has no joint armature or rotor inertia (no such property on
  joints or degrees of freedom). For robots with k_r^2 I_m != 0 the quantities it enters
  (B, tau, qdd, T) raise NotImplementedError; bias, g, C and U do not involve a constant
  diagonal term and stay available. ``rotor_model="full"`` is refused.
- Massless bodies (kinematics-only robots): DART accepts mass 0 with a console warning
  and its forward dynamics then silently zeroes the inverse articulated inertia; such
  bodies get a placeholder inertial (1 kg, unit tensor) and only fk, J and statics are
  available, as in the MuJoCo adapter.

Every quantity is a per-sample kernel on the engine's one Skeleton (not thread-safe), run
through :class:`adapters.batching.Rowwise`: with ``batched=True`` every method also
accepts a batch (..., n), looped in Python (dartpy has no batch API).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import dartpy
import numpy as np
from numpy.typing import ArrayLike, NDArray

from adapters.batching import Batchable, Rowwise
from adapters.christoffel import christoffel_from_bias
from adapters.protocol import ARMATURE_METHODS
from adapters.registry import UnsupportedRotorModel
from refmodel._arrays import as_batch
from refmodel.bodies import BodyState, augmented_inertials
from refmodel.errors import RobocheckError, ShapeError
from refmodel.robot import Inertial, Robot

_BOTTOM_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_Z = np.array([0.0, 0.0, 1.0])


class DartBuildError(RobocheckError, ValueError):
    """DART refused (or silently ignored) part of the model built from a robot."""


def _isometry(T: ArrayLike) -> dartpy.math.Isometry3:
    iso = dartpy.math.Isometry3()
    iso.set_matrix(np.asarray(T, dtype=float))
    return iso


def _placeholder(inertial: Inertial) -> Inertial:
    """Stand-in for a massless body (1 kg, 1 kg m^2 about the same centre): kinematics only."""
    return Inertial(1.0, np.asarray(inertial.com, dtype=float), np.eye(3))


def build_skeleton(robot: Robot, inertials: list[Inertial]) -> tuple[dartpy.dynamics.Skeleton,
                                                                    list[dartpy.dynamics.BodyNode]]:
    """The fixed-base Skeleton of ``robot`` and its n body nodes (see the module docstring).

    ``inertials`` (one per body, in body axes) are set as given; DART exceptions and values
    DART did not take are raised as :class:`DartBuildError` naming the robot and the body.
    """
    skel = dartpy.dynamics.Skeleton(robot.name or "robot")
    parent = None
    nodes = []
    try:
        for j, (joint, b) in enumerate(zip(robot.joints, inertials)):
            revolute = joint.kind == "revolute"
            props = (dartpy.dynamics.RevoluteJointProperties() if revolute
                     else dartpy.dynamics.PrismaticJointProperties())
            props.mName = f"joint{j + 1}"
            props.mT_ParentBodyToJoint = _isometry(joint.placement)
            props.mT_ChildBodyToJoint = _isometry(np.eye(4))
            props.mAxis = _Z
            create = (skel.createRevoluteJointAndBodyNodePair if revolute
                      else skel.createPrismaticJointAndBodyNodePair)
            _, node = create(parent, props, dartpy.dynamics.BodyNodeProperties())
            node.setName(f"body{j + 1}")
            I = np.asarray(b.inertia, dtype=float)
            node.setMass(float(b.mass))
            node.setLocalCOM(np.asarray(b.com, dtype=float))
            node.setMomentOfInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
            got = node.getInertia()
            upper = np.triu(I) + np.triu(I, 1).T  # the six values passed
            if not (got.getMass() == float(b.mass) and np.array_equal(got.getLocalCOM(), b.com)
                    and np.array_equal(got.getMoment(), upper)):
                raise DartBuildError(
                    f"{robot.name}: DART did not take the inertial data of body {j + 1} "
                    f"(mass {b.mass}, com {np.asarray(b.com).tolist()}): non-finite values?")
            nodes.append(node)
            parent = node
        skel.setGravity(np.asarray(robot.gravity, dtype=float))
    except (TypeError, ValueError, RuntimeError) as e:
        if isinstance(e, RobocheckError):
            raise
        msg = " ".join(str(e).split())[:300]
        raise DartBuildError(f"{robot.name}: DART rejected the model built from the robot: {msg}") from e
    return skel, nodes


class DartEngine(Batchable):
    """DART 6.x behind the Engine protocol, armature rotor model without k_r^2 I_m (see module docstring).

    Per-link extra for discrepancy localisation: :meth:`body_state`.
    """

    name = "dart"
    rotor_models = ("armature",)
    #: DART 6 has no joint armature: k_r^2 I_m cannot be represented (adapters.protocol).
    models_rotor_inertia = False
    #: Quantities computed by the adapter from DART's outputs rather than read from it.
    derived = frozenset({"coriolis_matrix"})
    #: Methods available for massless links too (they need no inertial data).
    _KINEMATIC = frozenset({"fk", "jacobian", "static_torque"})

    def __init__(self, robot: Robot, rotor_model: str = "armature", *, batched: bool = False) -> None:
        if rotor_model not in self.rotor_models:
            raise UnsupportedRotorModel(
                f"rotor_model: DART cannot represent rotor model {rotor_model!r}: it has no rotor "
                "bodies driven by the joints, nor armature (use 'armature')"
            )
        self.robot = robot
        self.rotor_model = rotor_model
        self.batched = batched
        inertials = augmented_inertials(robot)
        #: links of zero (augmented) mass: placeholder inertials, only fk, J and statics available
        self.massless_links = tuple(lk.name for lk, b in zip(robot.links, inertials) if b.mass == 0)
        inertials = [_placeholder(b) if b.mass == 0 else b for b in inertials]
        #: joints with armature k_r^2 I_m != 0, which DART cannot represent
        self.armature_joints = tuple(j.name for j, a in zip(robot.joints, robot.armature) if a != 0)
        self.skeleton, self.nodes = build_skeleton(robot, inertials)
        self.ee_node = self.nodes[-1]
        self._ee = np.asarray(robot.ee, dtype=float)
        self._p_ee = np.ascontiguousarray(self._ee[:3, 3])
        self._g0 = np.asarray(robot.gravity, dtype=float)
        self._zero = np.zeros(robot.n)
        self._link_frames = np.stack([np.asarray(lk.frame, dtype=float) for lk in robot.links])

    # -- argument checks ----------------------------------------------------------------

    def _one(self, name: str, x: ArrayLike, size: int) -> NDArray:
        arr = as_batch(name, x, (size,))
        if arr.ndim != 1:
            raise ShapeError(f"{name}: expected shape ({size},) (one configuration), got {arr.shape}")
        return arr

    def _available(self, method: str) -> None:
        if self.massless_links and method not in self._KINEMATIC:
            raise NotImplementedError(
                f"{method}: not available in DART for {self.robot.name!r}: massless links "
                f"{', '.join(self.massless_links)} (DART's forward dynamics needs mass > 0 on every body)"
            )
        if self.armature_joints and method in ARMATURE_METHODS:
            raise NotImplementedError(
                f"{method}: not available in DART for {self.robot.name!r}: DART 6 joints have no armature "
                f"(rotor inertia k_r^2 I_m on {', '.join(self.armature_joints)})"
            )

    # -- Engine protocol (per-sample kernels write into ``out``) ------------------------

    def fk(self, q: ArrayLike) -> NDArray:
        """T_e^b (4, 4): body n's world transform times ``robot.ee``."""
        return self._evaluate("fk", Rowwise(self._fk_at, (4, 4)), q)

    def _fk_at(self, q: NDArray, out: NDArray) -> None:
        self.skeleton.setPositions(q)
        out[:] = self.ee_node.getWorldTransform().matrix() @ self._ee
        out[3] = _BOTTOM_ROW

    def jacobian(self, q: ArrayLike) -> NDArray:
        """[J_P; J_O] (6, n) of p_e in base axes: getWorldJacobian(p_e) is [omega; v], reordered."""
        return self._evaluate("jacobian", Rowwise(self._jacobian_at, (6, self.robot.n)), q)

    def _jacobian_at(self, q: NDArray, out: NDArray) -> None:
        self.skeleton.setPositions(q)
        J = self.ee_node.getWorldJacobian(self._p_ee)
        out[:3] = J[3:]
        out[3:] = J[:3]

    def mass_matrix(self, q: ArrayLike) -> NDArray:
        """B(q) (n, n): getMassMatrix."""
        return self._evaluate("mass_matrix", Rowwise(self._mass_matrix_at, (self.robot.n,) * 2), q)

    def _mass_matrix_at(self, q: NDArray, out: NDArray) -> None:
        self.skeleton.setPositions(q)
        out[:] = self.skeleton.getMassMatrix()

    def bias(self, q: ArrayLike, qd: ArrayLike) -> NDArray:
        """C(q, qd) qd + g(q) (n,): getCoriolisAndGravityForces."""
        return self._evaluate("bias", Rowwise(self._bias_at, (self.robot.n,)), q, qd)

    def _bias_at(self, q: NDArray, qd: NDArray, out: NDArray) -> None:
        s = self.skeleton
        s.setPositions(q)
        s.setVelocities(qd)
        out[:] = s.getCoriolisAndGravityForces()

    def gravity(self, q: ArrayLike) -> NDArray:
        """g(q) (n,): getGravityForces (the sign of tau: g = dU/dq)."""
        return self._evaluate("gravity", Rowwise(self._gravity_at, (self.robot.n,)), q)

    def _gravity_at(self, q: NDArray, out: NDArray) -> None:
        self.skeleton.setPositions(q)
        out[:] = self.skeleton.getGravityForces()

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> NDArray:
        """Derived: C[:, j] = (c(q, qd + e_j) - c(q, qd - e_j)) / 4, c = getCoriolisForces = C qd.

        C qd is quadratic in qd with the Christoffel symbols c_ijk symmetric in j, k, so
        the central difference is exact up to rounding (:mod:`adapters.christoffel`).
        """
        return self._evaluate("coriolis_matrix", Rowwise(self._coriolis_at, (self.robot.n,) * 2), q, qd)

    def _coriolis_at(self, q: NDArray, qd: NDArray, out: NDArray) -> None:
        self.skeleton.setPositions(q)
        christoffel_from_bias(self._coriolis_forces, qd, out=out)

    def _coriolis_forces(self, qd: NDArray, out: NDArray) -> None:
        self.skeleton.setVelocities(qd)
        out[:] = self.skeleton.getCoriolisForces()

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray:
        """computeInverseDynamics (no external, damping or spring forces) + F_v qd + F_s sgn(qd)."""
        return self._evaluate("inverse_dynamics", Rowwise(self._inverse_at, (self.robot.n,)), q, qd, qdd)

    def _inverse_at(self, q: NDArray, qd: NDArray, qdd: NDArray, out: NDArray) -> None:
        s = self.skeleton
        s.setPositions(q)
        s.setVelocities(qd)
        s.setAccelerations(qdd)
        s.computeInverseDynamics(False, False, False)
        out[:] = s.getForces() + self.robot.friction(qd)

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray:
        """setForces(tau - F_v qd - F_s sgn(qd)), computeForwardDynamics, getAccelerations."""
        return self._evaluate("forward_dynamics", Rowwise(self._forward_at, (self.robot.n,)), q, qd, tau)

    def _forward_at(self, q: NDArray, qd: NDArray, tau: NDArray, out: NDArray) -> None:
        s = self.skeleton
        s.setPositions(q)
        s.setVelocities(qd)
        s.setForces(tau - self.robot.friction(qd))
        s.computeForwardDynamics()
        out[:] = s.getAccelerations()

    def static_torque(self, q: ArrayLike, wrench: ArrayLike) -> NDArray:
        """J^T gamma_e: the reaction -gamma_e on body n at p_e, computeInverseDynamics(withExternalForces)."""
        return self._evaluate("static_torque", Rowwise(self._static_torque_at, (self.robot.n,),
                                                       guard=self._statics), q, wrench)

    @contextmanager
    def _statics(self) -> Iterator[None]:
        """Gravity off, no motion; gravity restored and external forces cleared afterwards."""
        s = self.skeleton
        s.setGravity(np.zeros(3))
        s.setVelocities(self._zero)
        s.setAccelerations(self._zero)
        try:
            yield
        finally:
            s.clearExternalForces()
            s.setGravity(self._g0)

    def _static_torque_at(self, q: NDArray, gamma: NDArray, out: NDArray) -> None:
        s, node = self.skeleton, self.ee_node
        s.setPositions(q)
        s.clearExternalForces()
        node.addExtForce(-gamma[:3], self._p_ee, False, True)  # force in world axes, point in body axes
        node.addExtTorque(-gamma[3:], False)
        s.computeInverseDynamics(True, False, False)
        out[:] = s.getForces()

    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> float | NDArray:
        """computeKineticEnergy: T = sum of the bodies' 1/2 v^T I v = 1/2 qd^T B qd."""
        return self._evaluate("kinetic_energy", Rowwise(self._kinetic_energy_at, ()), q, qd)

    def _kinetic_energy_at(self, q: NDArray, qd: NDArray, out: NDArray) -> None:
        s = self.skeleton
        s.setPositions(q)
        s.setVelocities(qd)
        out[0] = s.computeKineticEnergy()

    def potential_energy(self, q: ArrayLike) -> float | NDArray:
        """computePotentialEnergy: U = -sum m g0^T p_c (world origin at zero), + the base rotor's constant."""
        return self._evaluate("potential_energy", Rowwise(self._potential_energy_at, ()), q)

    def _potential_energy_at(self, q: NDArray, out: NDArray) -> None:
        self.skeleton.setPositions(q)
        out[0] = self.skeleton.computePotentialEnergy() + self.robot.base_rotor_potential

    # -- per-body quantities (discrepancy localisation) ---------------------------------

    def body_state(self, q: ArrayLike) -> BodyState:
        """DART's bodies in world axes: link frames (body pose @ ``links[i].frame``), augmented
        masses, world centres of mass (getCOM) and tensors R I_c R^T about them (getInertia)."""
        self._available("body_state")
        self.skeleton.setPositions(self._one("q", q, self.robot.n))
        X = np.stack([b.getWorldTransform().matrix() for b in self.nodes])
        R = X[:, :3, :3]
        I_c = np.stack([b.getInertia().getMoment() for b in self.nodes])
        return BodyState(
            link_poses=X @ self._link_frames,
            mass=np.array([b.getMass() for b in self.nodes]),
            com=np.stack([b.getCOM() for b in self.nodes]),
            inertia=R @ I_c @ np.swapaxes(R, -1, -2),
        )
