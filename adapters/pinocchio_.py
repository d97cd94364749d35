"""Pinocchio behind the Engine protocol (trailing underscore: does not shadow ``pinocchio``).

The model is built programmatically from a :class:`refmodel.robot.Robot` (never from a
file), one joint per joint of the internal chain (design.md, "Conventions")::

    X_b,j(q) = X_b,j-1(q) placement_j Jz(q_j)  ->  model.addJoint(j-1, JointModelRZ | JointModelPZ,
                                                                 SE3(placement_j), name)

- Body j carries link j's inertial data re-expressed in the body frame through
  ``link.frame`` (c_B = R c + p, I_B = R I R^T, Siciliano 7.2.1) as
  ``pin.Inertia(m, c_B, I_B)``; the mass m_m of the rotor of joint j+1 (mounted on body j
  at joint j+1's frame origin, design.md "Rotors") is folded in with
  :func:`refmodel.inertia.combine`. The rotor of joint 1 sits on the fixed base: its mass
  never moves and is left out of the model; only its constant potential energy
  -m_m1 g0^T p_0 is added back in :meth:`PinocchioEngine.potential_energy`, so that
  U matches refmodel's U(q) = -sum (m_l g0^T p_l + m_m g0^T p_m).
- Gravity: ``model.gravity = Motion(g0, 0)``; the end-effector is an operational frame
  on the last joint with placement ``robot.ee``, and link frame i an operational frame on
  joint i with placement ``links[i].frame``.
- Rotor models (``rotor_model``): ``"armature"`` (default) sets
  ``model.armature[i] = k_ri^2 I_mi``, the diagonal model Pinocchio's crba/rnea/aba know;
  ``"full"`` is the exact textbook model (Siciliano 7.1.2): rotor i is a body with tensor
  I_mi z z^T on body i-1 at joint i's frame, turned by a revolute joint that
  ``pin.transformJointIntoMimic`` makes mimic joint i with scaling k_ri (rotor angle
  k_ri q_i), which gives the coupling terms such as k_r2 I_m2 in b_12.

Convention conversions done here (Pinocchio 4.1 facts checked by experiment and by the
tests in ``tests/test_pinocchio_adapter.py``):

- J = [J_P; J_O] of the end-effector origin in base axes is ``computeFrameJacobian`` in
  ``LOCAL_WORLD_ALIGNED`` (linear part first, as in Pinocchio's Motion).
- B from crba is rebuilt from its upper triangle (defensively: crba guarantees only that
  triangle; pin 4.1 happens to fill both).
- Friction: Pinocchio stores ``model.damping``/``model.friction`` but its algorithms
  ignore them, so the adapter adds F_v qd + F_s sgn(qd) to rnea's torque and removes it
  from tau before aba (the Engine protocol's tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g).
- Statics: ``computeStaticTorque(q, fext) = g(q) - sum_k J_k^T f_k`` with f_k the forces
  *on* the bodies, in joint-local axes about the joint origin. The wrench gamma_e is the
  one exerted *by* the end-effector (base axes, moment about p_e), so the force on the
  last body is the reaction -gamma_e: rotated into end-effector axes (R_e^T f, R_e^T mu,
  same point p_e), moved to the joint with ``frame.placement.act``; g(q) is subtracted.
- Energies: ``computeKineticEnergy`` of Pinocchio 4.1 already includes the armature
  (T = 1/2 qd^T B qd with B from crba, armature included; checked by the tests), so
  nothing is added. ``computePotentialEnergy`` is U = -sum m_i g0^T c_i, the same sign
  convention as refmodel.
- In the ``"full"`` rotor model Pinocchio 4.1's aba, computeMinverse,
  computeKineticEnergy and computePotentialEnergy refuse mimic joints ("This algorithm
  does not support Joint Mimic type in the model"). There: forward dynamics solves
  B qdd = tau - F - h with Pinocchio's own B (crba) and h (nonLinearEffects) by a
  Cholesky factorisation; T = sum_k 1/2 v_k^T I_k v_k over all bodies with Pinocchio's
  body velocities (forwardKinematics) and ``Inertia.vtiv``; U comes from the same model
  without the rotor bodies (they are massless: their mass is folded into the parent).
- Also in the ``"full"`` model, Pinocchio 4.1's computeCoriolisMatrix accepts mimic
  joints but returns a wrong C as soon as a rotor sits on a body with two or more moving
  ancestors with non-parallel axes (C qd != nonLinearEffects - g inside Pinocchio,
  Mdot != C + C^T; about 1e-3 relative on puma560). There the adapter builds the
  Christoffel C from Pinocchio's own nonLinearEffects by polarisation (exact, see
  :meth:`PinocchioEngine.coriolis_matrix`).

One configuration per call (arrays of shape (n,)); the engine owns one ``pin.Data`` and is
therefore not thread-safe. With ``batched=True`` every method also accepts a batch (..., n)
(``batched`` is then True, and the cross-check hands it whole batches): see
:mod:`adapters.pinocchio_batch` (rneaInParallel / abaInParallel with a ModelPool, bare
per-sample calls otherwise).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from adapters.registry import UnsupportedRotorModel
from refmodel._arrays import as_batch
from refmodel.bodies import BodyState
from refmodel.errors import RobocheckError, ShapeError
from refmodel.inertia import combine, transform
from refmodel.robot import Inertial, Robot

PinRotorModel = Literal["armature", "full"]


class PinocchioError(RobocheckError, RuntimeError):
    """Pinocchio refused to build the model or to evaluate a quantity (message names which)."""


def _one_line(e: BaseException, limit: int = 300) -> str:
    """Pinocchio's multi-line message ("From file: ... message: ... hint: ...") on one line."""
    lines = [ln.strip() for ln in str(e).strip().splitlines() if ln.strip()]
    for k, ln in enumerate(lines):
        if ln.startswith("message:"):
            lines = lines[k:]
            lines[0] = ln[len("message:"):].strip()
            break
    text = " ".join(ln for ln in lines if ln) or type(e).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


@contextmanager
def _translate(what: str) -> Iterator[None]:
    """Turn Pinocchio's exceptions (RuntimeError, ValueError, Boost ArgumentError) into PinocchioError."""
    try:
        yield
    except RobocheckError:
        raise
    except (RuntimeError, ValueError, TypeError, IndexError) as e:
        raise PinocchioError(f"pinocchio: {what}: {_one_line(e)}") from e


def _se3(T: NDArray) -> pin.SE3:
    T = np.asarray(T, dtype=float)
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _pin_inertia(inertial: Inertial) -> pin.Inertia:
    """pin.Inertia(mass, lever = centre of mass, tensor about the centre of mass)."""
    return pin.Inertia(float(inertial.mass), np.asarray(inertial.com, dtype=float),
                       np.asarray(inertial.inertia, dtype=float))


class PinocchioEngine:
    """Pinocchio 4.x behind the Engine protocol; ``rotor_model`` "armature" (default) or "full".

    Attributes: ``model``/``data`` (the Pinocchio model and its workspace), ``ee_frame``
    (frame id of the end-effector), ``link_frames`` (frame ids of the link frames),
    ``joint_ids`` (joint ids 1..n of the chain).
    """

    name = "pinocchio"
    rotor_models = ("armature", "full")
    #: True on an engine built with ``batched=True``: every method then accepts a batch.
    batched = False
    #: The constructor takes ``batched`` (see :func:`adapters.registry.make_engine`).
    batch_option = True
    #: Set by the constructor when ``batched``: :func:`adapters.pinocchio_batch.call` (takes array-likes).
    _batch: Callable[..., NDArray]
    #: Created on first use by :func:`adapters.pinocchio_batch._pool`.
    _model_pool: pin.ModelPool

    def __init__(self, robot: Robot, rotor_model: PinRotorModel = "armature", *, batched: bool = False) -> None:
        if rotor_model not in self.rotor_models:
            raise UnsupportedRotorModel(
                f"rotor_model: engine 'pinocchio' supports {', '.join(self.rotor_models)}, got {rotor_model!r}"
            )
        self.robot = robot
        self.rotor_model: PinRotorModel = rotor_model
        n = robot.n
        self._Fv = np.array([j.viscous_friction for j in robot.joints], dtype=float)
        self._Fs = np.array([j.coulomb_friction for j in robot.joints], dtype=float)
        r1 = robot.joints[0].rotor
        # U of the rotor on the fixed base (never moves): -m_m1 g0^T p_0.
        self._U0 = -(r1.mass if r1 else 0.0) * float(robot.joints[0].placement[:3, 3] @ robot.gravity)
        with _translate(f"building the model of robot {robot.name!r}"):
            model = pin.Model()
            model.name = robot.name
            model.gravity = pin.Motion(np.asarray(robot.gravity, dtype=float), np.zeros(3))
            self.joint_ids: list[int] = []
            self._link_inertias: list[pin.Inertia] = []
            parent = 0
            for i, (joint, link) in enumerate(zip(robot.joints, robot.links)):
                jm = pin.JointModelRZ() if joint.kind == "revolute" else pin.JointModelPZ()
                jid = model.addJoint(parent, jm, _se3(joint.placement), joint.name or f"joint{i + 1}")
                parts = [(link.inertial, link.frame)]
                nxt = robot.joints[i + 1].rotor if i + 1 < n else None
                if nxt is not None and nxt.mass:
                    parts.append((Inertial(float(nxt.mass), np.zeros(3), np.zeros((3, 3))),
                                  robot.joints[i + 1].placement))
                body = combine(parts) if len(parts) > 1 else transform(link.inertial, link.frame)
                self._link_inertias.append(_pin_inertia(transform(link.inertial, link.frame)))
                model.appendBodyToJoint(jid, _pin_inertia(body), pin.SE3.Identity())
                self.joint_ids.append(jid)
                parent = jid
            self.link_frames = [
                model.addFrame(pin.Frame(f"link:{link.name}", jid, _se3(link.frame), pin.FrameType.OP_FRAME))
                for jid, link in zip(self.joint_ids, robot.links)
            ]
            self.ee_frame = model.addFrame(pin.Frame("ee", self.joint_ids[-1], _se3(robot.ee), pin.FrameType.OP_FRAME))
            # Model without rotor bodies (used for U in the full model; identical U).
            self._base_model = model.copy()
            self._mimic = False  # True once rotor bodies driven by mimic joints are added
            if rotor_model == "armature":
                model.armature = np.array(
                    [j.rotor.gear_ratio**2 * j.rotor.inertia if j.rotor else 0.0 for j in robot.joints]
                )
            else:
                model = self._add_rotor_bodies(model)
            self.model = model
            self.data = model.createData()
            self._base_data = self._base_model.createData()
        if batched:
            from adapters import pinocchio_batch

            self.batched = True
            self._batch = pinocchio_batch.call

    def _add_rotor_bodies(self, model: pin.Model) -> pin.Model:
        """Full rotor model: rotor i = body I_m z z^T on body i-1 at joint i, mimicking joint i by k_r."""
        rotors = []
        for i, joint in enumerate(self.robot.joints):
            r = joint.rotor
            if r is None or r.inertia == 0.0:
                continue
            parent = self.joint_ids[i - 1] if i > 0 else 0
            rid = model.addJoint(parent, pin.JointModelRZ(), _se3(joint.placement), f"rotor{i + 1}")
            model.appendBodyToJoint(rid, pin.Inertia(0.0, np.zeros(3), np.diag([0.0, 0.0, float(r.inertia)])),
                                    pin.SE3.Identity())
            rotors.append((self.joint_ids[i], rid, float(r.gear_ratio)))
        for jid, rid, k in rotors:
            model = pin.transformJointIntoMimic(model, jid, rid, k, 0.0)
        self._mimic = bool(rotors)
        return model

    # ------------------------------------------------------------------ helpers
    def _vec(self, name: str, x: ArrayLike) -> NDArray:
        arr = as_batch(name, x, (self.robot.n,))
        if arr.ndim != 1:
            raise ShapeError(f"{name}: expected one configuration of shape ({self.robot.n},), got {arr.shape}")
        return np.ascontiguousarray(arr)

    def _friction(self, qd: NDArray) -> NDArray:
        """F_v qd + F_s sgn(qd): not modelled by Pinocchio's algorithms, added by the adapter."""
        return self._Fv * qd + self._Fs * np.sign(qd)

    # ------------------------------------------------------------------ kinematics
    def fk(self, q: ArrayLike) -> NDArray:
        """End-effector pose T_e^b (4, 4): ``data.oMf[ee]`` after framesForwardKinematics."""
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "fk", q)
        q = self._vec("q", q)
        with _translate("framesForwardKinematics"):
            pin.framesForwardKinematics(self.model, self.data, q)
            return np.array(self.data.oMf[self.ee_frame].homogeneous)

    def jacobian(self, q: ArrayLike) -> NDArray:
        """[J_P; J_O] (6, n) of the end-effector origin in base axes (LOCAL_WORLD_ALIGNED)."""
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "jacobian", q)
        q = self._vec("q", q)
        with _translate("computeFrameJacobian"):
            J = pin.computeFrameJacobian(self.model, self.data, q, self.ee_frame, pin.LOCAL_WORLD_ALIGNED)
        # eigenpy turns a 6x1 matrix into a vector of shape (6,): keep (6, n) for n = 1 too
        return np.array(J).reshape(6, self.robot.n)

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, q: ArrayLike) -> NDArray:
        """B(q) (n, n) from crba, rebuilt symmetric from its upper triangle."""
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "mass_matrix", q)
        q = self._vec("q", q)
        with _translate("crba"):
            M = np.array(pin.crba(self.model, self.data, q))
        return np.triu(M) + np.triu(M, 1).T

    def bias(self, q: ArrayLike, qd: ArrayLike) -> NDArray:
        """C(q, qd) qd + g(q) (n,): nonLinearEffects (no friction)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1):
            return self._batch(self, "bias", q, qd)
        q, qd = self._vec("q", q), self._vec("qd", qd)
        with _translate("nonLinearEffects"):
            return np.array(pin.nonLinearEffects(self.model, self.data, q, qd))

    def gravity(self, q: ArrayLike) -> NDArray:
        """g(q) = (dU/dq)^T (n,): computeGeneralizedGravity."""
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "gravity", q)
        q = self._vec("q", q)
        with _translate("computeGeneralizedGravity"):
            return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> NDArray:
        """Christoffel C(q, qd) (n, n): computeCoriolisMatrix (full rotor model: polarisation of h).

        With mimic joints (full rotor model) computeCoriolisMatrix of Pinocchio 4.1 is wrong
        (see the module docstring); there the columns come from nonLinearEffects,
        h(q, qd) = C(q, qd) qd + g with C qd = Gamma(qd, qd) quadratic and symmetric, so

            C[:, j] = (h(q, qd + s e_j) - h(q, qd - s e_j)) / (4 s)

        exactly (up to rounding; s = max(1, |qd|_inf)).
        """
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1):
            return self._batch(self, "coriolis_matrix", q, qd)
        q, qd = self._vec("q", q), self._vec("qd", qd)
        if not self._mimic:
            with _translate("computeCoriolisMatrix"):
                return np.array(pin.computeCoriolisMatrix(self.model, self.data, q, qd))
        n = self.robot.n
        s = max(1.0, float(np.max(np.abs(qd))))
        C = np.empty((n, n))
        with _translate("nonLinearEffects (Coriolis matrix of the full rotor model)"):
            for j in range(n):
                e = np.zeros(n)
                e[j] = s
                hp = np.array(pin.nonLinearEffects(self.model, self.data, q, qd + e))
                hm = np.array(pin.nonLinearEffects(self.model, self.data, q, qd - e))
                C[:, j] = (hp - hm) / (4.0 * s)
        return C

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray:
        """tau = B qdd + C qd + g (rnea) + F_v qd + F_s sgn(qd) (added here), (n,)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1 or np.ndim(qdd) > 1):
            return self._batch(self, "inverse_dynamics", q, qd, qdd)
        q, qd, qdd = self._vec("q", q), self._vec("qd", qd), self._vec("qdd", qdd)
        with _translate("rnea"):
            tau = np.array(pin.rnea(self.model, self.data, q, qd, qdd))
        return tau + self._friction(qd)

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray:
        """qdd = B^-1 (tau - F_v qd - F_s sgn(qd) - C qd - g): aba (full rotor model: crba + solve)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1 or np.ndim(tau) > 1):
            return self._batch(self, "forward_dynamics", q, qd, tau)
        q, qd, tau = self._vec("q", q), self._vec("qd", qd), self._vec("tau", tau)
        rhs = tau - self._friction(qd)
        if not self._mimic:
            with _translate("aba"):
                return np.array(pin.aba(self.model, self.data, q, qd, rhs))
        B = self.mass_matrix(q)
        h = self.bias(q, qd)
        try:
            L = np.linalg.cholesky(B)
        except np.linalg.LinAlgError as e:
            raise PinocchioError(f"pinocchio: forward_dynamics: B(q) from crba is not positive definite: {e}") from e
        return np.linalg.solve(L.T, np.linalg.solve(L, rhs - h))

    def static_torque(self, q: ArrayLike, wrench: ArrayLike) -> NDArray:
        """tau = J^T gamma_e (n,): computeStaticTorque with the reaction -gamma_e, minus g(q)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(wrench) > 1):
            return self._batch(self, "static_torque", q, wrench)
        q = self._vec("q", q)
        gamma = as_batch("wrench", wrench, (6,))
        if gamma.ndim != 1:
            raise ShapeError(f"wrench: expected one wrench of shape (6,), got {gamma.shape}")
        with _translate("computeStaticTorque"):
            pin.framesForwardKinematics(self.model, self.data, q)
            R_e = self.data.oMf[self.ee_frame].rotation
            frame = self.model.frames[self.ee_frame]
            f_ee = pin.Force(-(R_e.T @ gamma[:3]), -(R_e.T @ gamma[3:]))  # on the body, ee axes, about p_e
            fext = pin.StdVec_Force()
            for _ in range(self.model.njoints):
                fext.append(pin.Force.Zero())
            fext[frame.parentJoint] = frame.placement.act(f_ee)
            tau = np.array(pin.computeStaticTorque(self.model, self.data, q, fext))
            return tau - np.array(pin.computeGeneralizedGravity(self.model, self.data, q))

    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> float | NDArray:
        """T = 1/2 qd^T B qd: computeKineticEnergy (armature included by Pinocchio 4.1)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1):
            return self._batch(self, "kinetic_energy", q, qd)
        q, qd = self._vec("q", q), self._vec("qd", qd)
        if not self._mimic:
            with _translate("computeKineticEnergy"):
                return float(pin.computeKineticEnergy(self.model, self.data, q, qd))
        with _translate("forwardKinematics (kinetic energy of the full rotor model)"):
            pin.forwardKinematics(self.model, self.data, q, qd)
            return float(sum(0.5 * self.model.inertias[k].vtiv(self.data.v[k]) for k in range(1, self.model.njoints)))

    def potential_energy(self, q: ArrayLike) -> float | NDArray:
        """U(q) = -sum m g0^T p_c: computePotentialEnergy, plus the base rotor's constant term."""
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "potential_energy", q)
        q = self._vec("q", q)
        with _translate("computePotentialEnergy"):
            return float(pin.computePotentialEnergy(self._base_model, self._base_data, q)) + self._U0

    # ------------------------------------------------------------------ per-link quantities
    def link_poses(self, q: ArrayLike) -> NDArray:
        """World poses T_i^b of the link frames, (n, 4, 4)."""
        q = self._vec("q", q)
        with _translate("framesForwardKinematics"):
            pin.framesForwardKinematics(self.model, self.data, q)
            return np.stack([self.data.oMf[f].homogeneous for f in self.link_frames])

    def body_state(self, q: ArrayLike) -> BodyState:
        """Per-body world quantities as Pinocchio holds them (for discrepancy localisation).

        ``link_poses`` (n, 4, 4) from the link frames (``data.oMf``); ``mass``, ``com``,
        ``inertia`` of the bodies Pinocchio integrates (``model.inertias`` moved to the
        world with ``data.oMi``): link i plus the rotor mass of joint i+1, the augmented
        link of :func:`refmodel.bodies.body_state`.
        """
        poses = self.link_poses(q)
        sp = self.link_spatial_inertia(q, include_rotors=True)
        return BodyState(link_poses=poses, mass=sp["mass"], com=sp["com"], inertia=sp["inertia"])

    def link_com(self, q: ArrayLike) -> NDArray:
        """World centres of mass of the links (link inertial data only, no rotor masses), (n, 3)."""
        return self.link_spatial_inertia(q)["com"]

    def link_spatial_inertia(self, q: ArrayLike, include_rotors: bool = False) -> dict[str, NDArray]:
        """Per-link inertial data in base axes: ``mass`` (n,), ``com`` (n, 3), ``inertia`` (n, 3, 3).

        ``inertia`` is about the centre of mass, in base axes (R I R^T). By default the
        link's own data (comparable with the robot description); ``include_rotors=True``
        gives the bodies Pinocchio actually integrates (link i plus the mass of the rotor
        of joint i+1; rotor spin bodies of the full model not included).
        """
        q = self._vec("q", q)
        with _translate("forwardKinematics"):
            pin.forwardKinematics(self.model, self.data, q)
            local = [self.model.inertias[j] for j in self.joint_ids] if include_rotors else self._link_inertias
            world = [self.data.oMi[j].act(I) for j, I in zip(self.joint_ids, local)]
            return {
                "mass": np.array([I.mass for I in world]),
                "com": np.stack([np.array(I.lever) for I in world]),
                "inertia": np.stack([np.array(I.inertia) for I in world]),
            }
