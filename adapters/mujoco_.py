"""MuJoCo behind the Engine protocol (trailing underscore: does not shadow ``mujoco``).

The model is built programmatically with :class:`mujoco.MjSpec` from the refmodel
:class:`~refmodel.robot.Robot` (never from a robot file), mirroring the internal chain
X_b,j = X_b,j-1 placement_j Jz(q_j) (design.md, "Conventions"):

- body j is a child of body j-1 (the world for j = 1) at ``joints[j].placement``
  (``pos``, ``quat`` wxyz by ``mju_mat2Quat``), with a hinge (revolute) or slide
  (prismatic) joint along its local z axis at the body origin;
- explicit inertial data (``compiler.inertiafromgeom`` false, ``explicitinertial``):
  link j's mass, centre of mass in body axes c_j = R_f c + p_f and tensor R_f I R_f^T
  about it, with the link frame (R_f, p_f) = ``links[j].frame``, given as principal
  moments (``inertia``) and axes (``iquat``) computed here (:func:`principal_axes`:
  MuJoCo's triangle-inequality check has no slack, refmodel's has 1e-9 relative);
  ``ipos`` is always set (if left unset the centre of mass lands at the body origin);
- rotors in the armature model (Siciliano 7.1.2 "augmented links" reduced to the
  diagonal): ``armature`` = k_r^2 I_m on joint i, the rotor mass m_m folded with
  :func:`refmodel.bodies.augmented_inertials` into body i-1 as a point mass at joint i's origin;
  the rotor of joint 1 sits on the world and only adds the constant potential
  -m_m1 g0^T p_0, which :meth:`MujocoEngine.potential_energy` adds back;
- friction: ``damping`` = F_v (MuJoCo's qfrc_passive = -F_v qd enters mj_forward and
  mj_inverse); MuJoCo's ``frictionloss`` is a soft constraint, not exactly
  F_s sgn(qd) near qd = 0 (modelling difference), so it is disabled
  (``mjDSBL_FRICTIONLOSS``) and the adapter adds F_s sgn(qd) to inverse dynamics and
  subtracts it from the torque in forward dynamics;
- MuJoCo's compiler snaps inertial and site frames within 1e-6 of the body frame onto
  it (``body_sameframe``, ``site_sameframe``); the adapter clears these flags after
  compiling so that those frames are composed exactly;
- massless links (kinematics-only robots) get a placeholder inertial, since MuJoCo
  refuses massless moving bodies; the dynamics methods then raise NotImplementedError;
- no geoms, contacts disabled, joint limits not enforced (``limited`` false: limit
  constraints would add forces), no actuators; the end-effector is a site on the last
  body at ``robot.ee``.

Every quantity is one per-sample kernel running the minimal pipeline on the engine's one
MjModel/MjData, written into a preallocated result: fk ``mj_kinematics`` only (the site pose
needs no centre-of-mass stage); J, B, bias and g ``mj_kinematics`` + ``mj_comPos``, then
``mj_jacSite``, ``mj_makeM`` + ``mj_fullM``, or ``mj_comVel`` + ``mj_rne`` (no acceleration);
C one position pass, then the 2n bias evaluations of :mod:`adapters.christoffel` with
gravity off; tau ``mj_inverse``, qdd ``mj_forward``; statics ``mj_applyFT``; T ``mj_comVel``,
``mj_makeM``, ``mj_energyVel``; U ``mj_energyPos``. One configuration (n,) is a batch of
one. With ``batched=True`` every method also accepts a batch (..., n) (``batched`` is then
True and the cross-check hands it whole batches; see :mod:`adapters.batching`): arguments
are checked once and the kernel runs per sample. MuJoCo 4.0's Python package has no batch
API for these quantities (``mujoco.rollout`` steps trajectories, it does not evaluate B, C
or J at given states), so the loop over samples stays in Python.

The full textbook rotor model (coupling terms such as k_r2 I_m2 in b_12 of a planar 2R
arm) cannot be represented: ``rotor_model="full"`` raises
:class:`adapters.registry.UnsupportedRotorModel`. The Christoffel C(q, qd) is not in
MuJoCo: it is derived exactly from bias differences with gravity off (``derived``,
:func:`adapters.christoffel.christoffel_from_bias`).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from adapters.batching import Batchable, Rowwise
from adapters.christoffel import christoffel_from_bias
from adapters.registry import UnsupportedRotorModel
from refmodel._arrays import as_batch
from refmodel.bodies import BodyState, augmented_inertials
from refmodel.errors import RobocheckError, ShapeError
from refmodel.inertia import principal_axes, steiner, transform
from refmodel.robot import Inertial, Robot

#: Flags that keep the model a pure rigid-body chain: no contacts, no limit or friction
#: constraints, no equality constraints, no actuation.
_DISABLED = (
    mujoco.mjtDisableBit.mjDSBL_CONTACT
    | mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS
    | mujoco.mjtDisableBit.mjDSBL_LIMIT
    | mujoco.mjtDisableBit.mjDSBL_EQUALITY
    | mujoco.mjtDisableBit.mjDSBL_ACTUATION
)


_BOTTOM_ROW = np.array([0.0, 0.0, 0.0, 1.0])


class MujocoBuildError(RobocheckError, ValueError):
    """MuJoCo refused the model built from a robot (e.g. zero mass, invalid inertia)."""


def _quat(R: NDArray) -> NDArray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (mju_mat2Quat)."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R, dtype=float).reshape(9))
    return quat


def _placeholder(inertial: Inertial) -> Inertial:
    """Stand-in for a massless body (1 kg, 1 kg m^2 about the same centre): kinematics only."""
    return Inertial(1.0, np.asarray(inertial.com, dtype=float), np.eye(3))


def build_spec(robot: Robot, inertials: list[Inertial] | None = None) -> mujoco.MjSpec:
    """The MjSpec of ``robot`` (see the module docstring for the mapping).

    ``inertials`` (one per body, in body axes) default to :func:`refmodel.bodies.augmented_inertials`.
    """
    if inertials is None:
        inertials = augmented_inertials(robot)
    spec = mujoco.MjSpec()
    spec.modelname = robot.name or "robot"
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = False
    spec.option.gravity = np.asarray(robot.gravity, dtype=float)
    spec.option.disableflags = int(_DISABLED)
    spec.option.enableflags = int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    parent = spec.worldbody
    F_v, armature = robot.F_v, robot.armature
    for j, (joint, inertial) in enumerate(zip(robot.joints, inertials)):
        T = np.asarray(joint.placement, dtype=float)
        body = parent.add_body(name=f"body{j + 1}", pos=T[:3, 3], quat=_quat(T[:3, :3]))
        body.explicitinertial = True
        body.mass = float(inertial.mass)
        body.ipos = np.asarray(inertial.com, dtype=float)
        moments, R_BI, _ = principal_axes(inertial.inertia)
        body.inertia = moments  # diaginertia, in the principal axes R_BI (iquat)
        body.iquat = _quat(R_BI)
        jtype = mujoco.mjtJoint.mjJNT_HINGE if joint.kind == "revolute" else mujoco.mjtJoint.mjJNT_SLIDE
        body.add_joint(
            name=f"joint{j + 1}",
            type=jtype,
            pos=[0.0, 0.0, 0.0],
            axis=[0.0, 0.0, 1.0],
            limited=mujoco.mjtLimited.mjLIMITED_FALSE,
            damping=float(F_v[j]),
            frictionloss=0.0,
            armature=float(armature[j]),
        )
        parent = body
    ee = np.asarray(robot.ee, dtype=float)
    parent.add_site(name="ee", pos=ee[:3, 3], quat=_quat(ee[:3, :3]))
    return spec


class MujocoEngine(Batchable):
    """MuJoCo behind the Engine protocol, armature rotor model only.

    One MjModel/MjData per engine; every method sets qpos (and qvel) and runs only the
    pipeline stages it needs. Per-link extras for discrepancy localisation:
    :meth:`body_state` (MuJoCo's bodies: the augmented links), :meth:`link_poses`,
    :meth:`link_com` and :meth:`link_spatial_inertia` (link data, rotor masses taken out).
    """

    name = "mujoco"
    rotor_models = ("armature",)
    #: Quantities computed by the adapter from MuJoCo's outputs rather than read from it.
    derived = frozenset({"coriolis_matrix"})
    #: Methods available for massless links too (they need no inertial data).
    _KINEMATIC = frozenset({"fk", "jacobian", "static_torque"})

    def __init__(self, robot: Robot, rotor_model: str = "armature", *, batched: bool = False) -> None:
        if rotor_model not in self.rotor_models:
            raise UnsupportedRotorModel(
                f"rotor_model: MuJoCo cannot represent rotor model {rotor_model!r}: its joint armature "
                "models only the diagonal k_r^2 I_m, not the full rotor coupling (use 'armature')"
            )
        self.robot = robot
        self.rotor_model = rotor_model
        self.batched = batched
        inertials = augmented_inertials(robot)
        #: links of zero mass (kinematics-only robots, URDF links without <inertial>): MuJoCo
        #: refuses massless moving bodies, so they get a placeholder inertial and only the
        #: kinematic methods (fk, jacobian, static_torque, link_poses, link_com) are available
        self.massless_links = tuple(lk.name for lk, b in zip(robot.links, inertials) if b.mass == 0)
        inertials = [_placeholder(transform(lk.inertial, lk.frame)) if b.mass == 0 else b
                     for lk, b in zip(robot.links, inertials)]
        #: largest relative change of a principal moment made to pass MuJoCo's strict
        #: triangle-inequality check (see :func:`principal_axes`); 0 almost always
        self.inertia_adjustment = max(principal_axes(b.inertia)[2] for b in inertials)
        try:
            self.spec = build_spec(robot, inertials)
            self.model = self.spec.compile()
        except ValueError as e:  # mujoco raises ValueError on compile errors
            msg = " ".join(str(e).split())
            raise MujocoBuildError(f"{robot.name}: MuJoCo rejected the model built from the robot: {msg}") from e
        # MuJoCo's compiler snaps inertial and site frames within kFrameEps = 1e-6 (element-wise
        # on position and quaternion) of their body frame onto it (body_sameframe,
        # site_sameframe): a model change of up to 1e-6, not rounding. Clearing the flags
        # makes mj_kinematics compose these frames exactly (the flags only select shortcuts).
        self.model.body_sameframe[:] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
        self.model.site_sameframe[:] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
        self.data = mujoco.MjData(self.model)
        self.site = self.model.site("ee").id
        self.ee_body = robot.n  # body n (0 is the world)
        self._link_frames = np.stack([np.asarray(lk.frame, dtype=float) for lk in robot.links])
        #: rotor mass m_r carried by body i (the rotor of joint i+1; none on the last body) and its pose in body i
        self._m_r = np.append(robot.rotor_masses[1:], 0.0)
        self._rotor_place = np.stack([np.asarray(robot.joints[i + 1].placement, dtype=float) if i + 1 < robot.n
                                      else np.eye(4) for i in range(robot.n)])

    # -- argument checks and pipeline stages -------------------------------------------

    def _one(self, name: str, x: ArrayLike, size: int) -> NDArray:
        arr = as_batch(name, x, (size,))
        if arr.ndim != 1:
            raise ShapeError(f"{name}: expected shape ({size},) (one configuration), got {arr.shape}")
        return arr

    def _available(self, method: str) -> None:
        if self.massless_links and method not in self._KINEMATIC:
            raise NotImplementedError(
                f"{method}: not available in MuJoCo for {self.robot.name!r}: massless links "
                f"{', '.join(self.massless_links)} (MuJoCo needs mass > 0 on every moving body)"
            )

    def _position(self, q: NDArray) -> None:
        """qpos = q; then poses (mj_kinematics) and the COM-based quantities (mj_comPos)."""
        m, d = self.model, self.data
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)

    def _rne(self, qd: NDArray, h: NDArray) -> None:
        """C qd + g into ``h`` by mj_rne without acceleration (after _position); no passive forces."""
        self.data.qvel[:] = qd
        mujoco.mj_comVel(self.model, self.data)
        mujoco.mj_rne(self.model, self.data, 0, h)

    def _coulomb(self, qd: NDArray) -> NDArray:
        """F_s sgn(qd), added by the adapter: MuJoCo's frictionloss is disabled (damping gives F_v qd)."""
        return self.robot.coulomb_friction(qd)

    # -- Engine protocol (per-sample kernels write into ``out``) ------------------------

    def fk(self, q: ArrayLike) -> NDArray:
        """T_e^b (4, 4): the site pose after mj_kinematics."""
        return self._evaluate("fk", Rowwise(self._fk_at, (4, 4)), q)

    def _fk_at(self, q: NDArray, out: NDArray) -> None:
        d, site = self.data, self.site
        d.qpos[:] = q
        mujoco.mj_kinematics(self.model, d)
        out[:3, :3] = d.site_xmat[site].reshape(3, 3)
        out[:3, 3] = d.site_xpos[site]
        out[3] = _BOTTOM_ROW

    def jacobian(self, q: ArrayLike) -> NDArray:
        """[J_P; J_O] (6, n) of the end-effector origin in base axes: mj_jacSite."""
        return self._evaluate("jacobian", Rowwise(self._jacobian_at, (6, self.model.nv)), q)

    def _jacobian_at(self, q: NDArray, out: NDArray) -> None:
        self._position(q)
        mujoco.mj_jacSite(self.model, self.data, out[:3], out[3:], self.site)

    def mass_matrix(self, q: ArrayLike) -> NDArray:
        """B(q) (n, n), armature included: mj_makeM, mj_fullM."""
        return self._evaluate("mass_matrix", Rowwise(self._mass_matrix_at, (self.model.nv,) * 2), q)

    def _mass_matrix_at(self, q: NDArray, out: NDArray) -> None:
        self._position(q)
        mujoco.mj_makeM(self.model, self.data)
        mujoco.mj_fullM(self.model, self.data, out)

    def bias(self, q: ArrayLike, qd: ArrayLike) -> NDArray:
        """C(q, qd) qd + g(q) (n,): mj_rne without acceleration (no passive forces)."""
        return self._evaluate("bias", Rowwise(self._bias_at, (self.model.nv,)), q, qd)

    def _bias_at(self, q: NDArray, qd: NDArray, out: NDArray) -> None:
        self._position(q)
        self._rne(qd, out)

    def gravity(self, q: ArrayLike) -> NDArray:
        """g(q) (n,): the bias at qd = 0."""
        bias = Rowwise(self._bias_at, (self.model.nv,))
        return self._evaluate("gravity", lambda Q: bias(Q, np.zeros_like(Q)), q)

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> NDArray:
        """Derived: C[:, j] = (h(q, qd + e_j) - h(q, qd - e_j)) / 4, h the bias with gravity off.

        h(q, qd) = C(q, qd) qd is quadratic in qd with the Christoffel symbols c_ijk
        symmetric in j, k, so the central difference is exact (up to rounding;
        :mod:`adapters.christoffel`).
        """
        C = Rowwise(self._coriolis_at, (self.model.nv,) * 2, guard=self._gravity_off)
        return self._evaluate("coriolis_matrix", C, q, qd)

    @contextmanager
    def _gravity_off(self) -> Iterator[None]:
        opt = self.model.opt
        flags = opt.disableflags
        opt.disableflags = flags | int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
        try:
            yield
        finally:
            opt.disableflags = flags

    def _coriolis_at(self, q: NDArray, qd: NDArray, out: NDArray) -> None:
        self._position(q)
        christoffel_from_bias(self._rne, qd, out=out)

    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray:
        """mj_inverse: qfrc_inverse = M qacc + qfrc_bias - qfrc_passive (= + F_v qd); + F_s sgn(qd)."""
        return self._evaluate("inverse_dynamics",
                              lambda Q, V, A: self._dynamics_rows(Q, V, A, inverse=True) + self._coulomb(V),
                              q, qd, qdd)

    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray:
        """mj_forward with qfrc_applied = tau - F_s sgn(qd): qacc = M^-1 (applied + passive - bias)."""
        return self._evaluate("forward_dynamics",
                              lambda Q, V, T: self._dynamics_rows(Q, V, T - self._coulomb(V), inverse=False),
                              q, qd, tau)

    def _dynamics_rows(self, Q: NDArray, V: NDArray, X: NDArray, *, inverse: bool) -> NDArray:
        """Per row: qacc = X -> mj_inverse -> qfrc_inverse, or qfrc_applied = X -> mj_forward -> qacc."""
        m, d = self.model, self.data
        if inverse:
            given, run, result = d.qacc, mujoco.mj_inverse, d.qfrc_inverse
        else:
            given, run, result = d.qfrc_applied, mujoco.mj_forward, d.qacc
        out = np.empty(X.shape)
        try:
            for k in range(len(Q)):
                d.qpos[:] = Q[k]
                d.qvel[:] = V[k]
                given[:] = X[k]
                run(m, d)
                out[k] = result
        finally:
            d.qfrc_applied[:] = 0.0
        return out

    def static_torque(self, q: ArrayLike, wrench: ArrayLike) -> NDArray:
        """J^T gamma_e by mj_applyFT: force f and moment mu (base axes) at p_e on body n."""
        return self._evaluate("static_torque", Rowwise(self._static_torque_at, (self.model.nv,)), q, wrench)

    def _static_torque_at(self, q: NDArray, gamma: NDArray, out: NDArray) -> None:
        self._position(q)
        out[:] = 0.0  # mj_applyFT adds J^T gamma to it
        p_e = self.data.site_xpos[self.site].copy()
        mujoco.mj_applyFT(self.model, self.data, gamma[:3].copy(), gamma[3:].copy(), p_e, self.ee_body, out)

    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> float | NDArray:
        """mj_energyVel: T = 1/2 qd^T M qd (M includes the armature)."""
        return self._evaluate("kinetic_energy", Rowwise(self._kinetic_energy_at, ()), q, qd)

    def _kinetic_energy_at(self, q: NDArray, qd: NDArray, out: NDArray) -> None:
        self._position(q)
        d = self.data
        d.qvel[:] = qd
        mujoco.mj_comVel(self.model, d)
        mujoco.mj_makeM(self.model, d)
        mujoco.mj_energyVel(self.model, d)
        out[0] = d.energy[1]

    def potential_energy(self, q: ArrayLike) -> float | NDArray:
        """mj_energyPos: U = -sum m g0^T p_c over bodies 1..n, plus the rotor of joint 1 (constant)."""
        U = Rowwise(self._potential_energy_at, ())
        return self._evaluate("potential_energy", lambda Q: U(Q) + self.robot.base_rotor_potential, q)

    def _potential_energy_at(self, q: NDArray, out: NDArray) -> None:
        self._position(q)
        mujoco.mj_energyPos(self.model, self.data)
        out[0] = self.data.energy[0]

    # -- per-link quantities (discrepancy localisation) ---------------------------------

    def link_poses(self, q: ArrayLike) -> NDArray:
        """World poses of the link frames, body pose @ ``links[i].frame``, (n, 4, 4)."""
        self._position(self._one("q", q, self.robot.n))
        X = np.tile(np.eye(4), (self.robot.n, 1, 1))
        X[:, :3, :3] = self.data.xmat[1:].reshape(-1, 3, 3)
        X[:, :3, 3] = self.data.xpos[1:]
        return X @ self._link_frames

    def body_state(self, q: ArrayLike) -> BodyState:
        """Per-body world quantities as MuJoCo holds them (for discrepancy localisation).

        ``link_poses`` (n, 4, 4) = body pose @ ``links[i].frame``; ``mass``, ``com``,
        ``inertia`` of MuJoCo's bodies (body_mass, xipos, ximat diag(body_inertia) ximat^T):
        link i plus the rotor mass of joint i+1, the augmented link of
        :func:`refmodel.bodies.body_state`.
        """
        sp = self.link_spatial_inertia(q, include_rotors=True)
        return BodyState(link_poses=self.link_poses(q), mass=sp["mass"], com=sp["com"], inertia=sp["inertia"])

    def link_com(self, q: ArrayLike) -> NDArray:
        """World centres of mass of the links (link inertial data only, no rotor masses), (n, 3)."""
        if self.massless_links:  # placeholder bodies sit at the links' (zero-mass) centres
            self._position(self._one("q", q, self.robot.n))
            return self.data.xipos[1:].copy()
        return self.link_spatial_inertia(q)["com"]

    def link_spatial_inertia(self, q: ArrayLike, include_rotors: bool = False) -> dict[str, NDArray]:
        """Per-link inertial data in base axes: ``mass`` (n,), ``com`` (n, 3), ``inertia`` (n, 3, 3).

        ``include_rotors=True``: MuJoCo's bodies as integrated, m = body_mass, c = xipos,
        I = ximat diag(body_inertia) ximat^T about c (link i plus the point mass m_r of the
        rotor of joint i+1 at p_r). By default the rotor masses this adapter folded in are
        taken out again (Steiner, Siciliano 7.2.1): m_l = m - m_r,
        c_l = (m c - m_r p_r) / m_l, I_l = I - m_l S(c_l - c) - m_r S(p_r - c) with
        S(d) = d^T d 1_3 - d d^T, p_r from MuJoCo's body pose.
        """
        self._available("link_spatial_inertia")
        self._position(self._one("q", q, self.robot.n))
        d, n = self.data, self.robot.n
        m = self.model.body_mass[1:].copy()
        c = d.xipos[1:].copy()
        R = d.ximat[1:].reshape(-1, 3, 3)
        I = np.einsum("iab,ib,icb->iac", R, self.model.body_inertia[1:], R)
        if include_rotors or not self._m_r.any():
            return {"mass": m, "com": c, "inertia": I}
        X_r = np.tile(np.eye(4), (n, 1, 1))
        X_r[:, :3, :3] = d.xmat[1:].reshape(-1, 3, 3)
        X_r[:, :3, 3] = d.xpos[1:]
        p_r = (X_r @ self._rotor_place)[:, :3, 3]
        m_l = m - self._m_r
        c_l = (m[:, None] * c - self._m_r[:, None] * p_r) / m_l[:, None]
        I_l = I - steiner(m_l, c_l - c) - steiner(self._m_r, p_r - c)
        return {"mass": m_l, "com": c_l, "inertia": 0.5 * (I_l + np.swapaxes(I_l, -1, -2))}
