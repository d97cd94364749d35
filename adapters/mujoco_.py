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

With ``batched=True`` every method also accepts a batch (..., n) (``batched`` is then True
and the cross-check hands it whole batches): the minimal pipeline per sample of
:mod:`adapters.mujoco_batch`.

The full textbook rotor model (coupling terms such as k_r2 I_m2 in b_12 of a planar 2R
arm) cannot be represented: ``rotor_model="full"`` raises
:class:`adapters.registry.UnsupportedRotorModel`. The Christoffel C(q, qd) is not in
MuJoCo: it is derived exactly from bias differences with gravity off (``derived``).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from adapters.registry import UnsupportedRotorModel
from refmodel._arrays import as_batch
from refmodel.bodies import BodyState, augmented_inertials
from refmodel.errors import RobocheckError, ShapeError
from refmodel.inertia import steiner, transform
from refmodel.robot import Inertial, Robot
from refmodel.validation import REL_TOL

#: Flags that keep the model a pure rigid-body chain: no contacts, no limit or friction
#: constraints, no equality constraints, no actuation.
_DISABLED = (
    mujoco.mjtDisableBit.mjDSBL_CONTACT
    | mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS
    | mujoco.mjtDisableBit.mjDSBL_LIMIT
    | mujoco.mjtDisableBit.mjDSBL_EQUALITY
    | mujoco.mjtDisableBit.mjDSBL_ACTUATION
)


class MujocoBuildError(RobocheckError, ValueError):
    """MuJoCo refused the model built from a robot (e.g. zero mass, invalid inertia)."""


def _quat(R: NDArray) -> NDArray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (mju_mat2Quat)."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R, dtype=float).reshape(9))
    return quat


def _rotor_mass(robot: Robot, i: int) -> float:
    """Mass of the rotor of joint i (0-based), 0 if none or past the last joint."""
    r = robot.joints[i].rotor if i < robot.n else None
    return float(r.mass) if r is not None else 0.0


def _placeholder(inertial: Inertial) -> Inertial:
    """Stand-in for a massless body (1 kg, 1 kg m^2 about the same centre): kinematics only."""
    return Inertial(1.0, np.asarray(inertial.com, dtype=float), np.eye(3))


def principal_axes(I: ArrayLike) -> tuple[NDArray, NDArray, float]:
    """Principal moments (3,) and axes R_BI (3, 3), det +1, of a tensor: I = R_BI diag(moments) R_BI^T.

    MuJoCo's compiler checks the triangle inequality A + B >= C without slack, while
    refmodel accepts a relative slack of :data:`refmodel.validation.REL_TOL` (a thin rod or
    flat plate on the limit, rounded in the file or by the eigendecomposition). A largest
    moment exceeding the sum of the other two by at most that slack is set to that sum;
    the third value returned is the relative change (0 almost always). Larger violations
    are left for MuJoCo to reject.
    """
    w, V = np.linalg.eigh(0.5 * (np.asarray(I, dtype=float) + np.asarray(I, dtype=float).T))
    if np.linalg.det(V) < 0:
        V[:, 0] = -V[:, 0]
    # eigh sorts ascending: w[2] is the largest moment, the only one that can break A + B >= C
    s = w[0] + w[1]
    change = 0.0
    if s < w[2] and s >= w[2] * (1 - REL_TOL):  # the slack of refmodel.validation.check_inertial
        change = float((w[2] - s) / w[2])
        w[2] = s
    return w, V, change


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
        r = joint.rotor
        body.add_joint(
            name=f"joint{j + 1}",
            type=jtype,
            pos=[0.0, 0.0, 0.0],
            axis=[0.0, 0.0, 1.0],
            limited=mujoco.mjtLimited.mjLIMITED_FALSE,
            damping=float(joint.viscous_friction),
            frictionloss=0.0,
            armature=float(r.gear_ratio**2 * r.inertia) if r is not None else 0.0,
        )
        parent = body
    ee = np.asarray(robot.ee, dtype=float)
    parent.add_site(name="ee", pos=ee[:3, 3], quat=_quat(ee[:3, :3]))
    return spec


class MujocoEngine:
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
    #: True on an engine built with ``batched=True``: every method then accepts a batch.
    batched = False
    #: The constructor takes ``batched`` (see :func:`adapters.registry.make_engine`).
    batch_option = True

    def __init__(self, robot: Robot, rotor_model: str = "armature", *, batched: bool = False) -> None:
        if rotor_model not in self.rotor_models:
            raise UnsupportedRotorModel(
                f"rotor_model: MuJoCo cannot represent rotor model {rotor_model!r}: its joint armature "
                "models only the diagonal k_r^2 I_m, not the full rotor coupling (use 'armature')"
            )
        self.robot = robot
        self.rotor_model = rotor_model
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
        self._Fv = np.array([jt.viscous_friction for jt in robot.joints], dtype=float)
        self._Fs = np.array([jt.coulomb_friction for jt in robot.joints], dtype=float)
        self._link_frames = np.stack([np.asarray(lk.frame, dtype=float) for lk in robot.links])
        #: rotor mass m_r carried by body i (rotor of joint i+1) and its pose in body i
        self._m_r = np.array([_rotor_mass(robot, i + 1) for i in range(robot.n)])
        self._rotor_place = np.stack([np.asarray(robot.joints[i + 1].placement, dtype=float) if i + 1 < robot.n
                                      else np.eye(4) for i in range(robot.n)])
        r1 = robot.joints[0].rotor
        p0 = np.asarray(robot.joints[0].placement, dtype=float)[:3, 3]
        #: potential of the rotor of joint 1 (fixed on the world, not in the MuJoCo model)
        self._U0 = -float(r1.mass) * float(p0 @ robot.gravity) if r1 is not None and r1.mass else 0.0
        if batched:
            from adapters import mujoco_batch

            self.batched = True
            self._batch = mujoco_batch.call

    # -- argument checks and pipeline stages -------------------------------------------

    def _vec(self, name: str, x: ArrayLike, size: int | None = None) -> NDArray:
        size = self.robot.n if size is None else size
        arr = as_batch(name, x, (size,))
        if arr.ndim != 1:
            raise ShapeError(f"{name}: expected shape ({size},) (one configuration), got {arr.shape}")
        return arr

    def _position(self, q: ArrayLike) -> None:
        """qpos = q; then poses (mj_kinematics) and the COM-based quantities (mj_comPos)."""
        d = self.data
        d.qpos[:] = self._vec("q", q)
        d.qvel[:] = 0.0
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)

    def _bias(self, qd: NDArray) -> NDArray:
        """C qd + g by RNE without acceleration (after _position); no passive forces."""
        d = self.data
        d.qvel[:] = qd
        mujoco.mj_comVel(self.model, d)
        h = np.zeros(self.model.nv)
        mujoco.mj_rne(self.model, d, 0, h)
        return h

    def _dynamics(self, what: str) -> None:
        if self.massless_links:
            raise NotImplementedError(
                f"{what}: not available in MuJoCo for {self.robot.name!r}: massless links "
                f"{', '.join(self.massless_links)} (MuJoCo needs mass > 0 on every moving body)"
            )

    def _coulomb(self, qd: NDArray) -> NDArray:
        return self._Fs * np.sign(qd)

    # -- Engine protocol ---------------------------------------------------------------

    def fk(self, q: np.ndarray) -> np.ndarray:
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "fk", q)
        self._position(q)
        T = np.eye(4)
        T[:3, :3] = self.data.site_xmat[self.site].reshape(3, 3)
        T[:3, 3] = self.data.site_xpos[self.site]
        return T

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "jacobian", q)
        self._position(q)
        jacp = np.zeros((3, self.model.nv))
        jacr = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jacp, jacr, self.site)
        return np.vstack([jacp, jacr])

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "mass_matrix", q)
        self._dynamics("mass_matrix")
        self._position(q)
        mujoco.mj_makeM(self.model, self.data)
        M = np.zeros((self.model.nv, self.model.nv))
        mujoco.mj_fullM(self.model, self.data, M)
        return M

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1):
            return self._batch(self, "bias", q, qd)
        self._dynamics("bias")
        qd = self._vec("qd", qd)
        self._position(q)
        return self._bias(qd)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "gravity", q)
        self._dynamics("gravity")
        self._position(q)
        return self._bias(np.zeros(self.robot.n))

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Derived: C[:, j] = (h(q, qd + e_j) - h(q, qd - e_j)) / 4 with gravity off.

        h(q, qd) = C(q, qd) qd is quadratic in qd with the Christoffel symbols c_ijk
        symmetric in j, k, so the central difference is exact (up to rounding).
        """
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1):
            return self._batch(self, "coriolis_matrix", q, qd)
        self._dynamics("coriolis_matrix")
        qd = self._vec("qd", qd)
        self._position(q)
        opt = self.model.opt
        flags = opt.disableflags
        opt.disableflags = flags | int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
        try:
            n = self.robot.n
            C = np.zeros((n, n))
            for j in range(n):
                e = np.zeros(n)
                e[j] = 1.0
                C[:, j] = (self._bias(qd + e) - self._bias(qd - e)) / 4.0
        finally:
            opt.disableflags = flags
        return C

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """mj_inverse: qfrc_inverse = M qacc + qfrc_bias - qfrc_passive (= + F_v qd); + F_s sgn(qd)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1 or np.ndim(qdd) > 1):
            return self._batch(self, "inverse_dynamics", q, qd, qdd)
        self._dynamics("inverse_dynamics")
        d = self.data
        d.qpos[:] = self._vec("q", q)
        qd = self._vec("qd", qd)
        d.qvel[:] = qd
        d.qacc[:] = self._vec("qdd", qdd)
        mujoco.mj_inverse(self.model, d)
        return d.qfrc_inverse.copy() + self._coulomb(qd)

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """mj_forward with qfrc_applied = tau - F_s sgn(qd): qacc = M^-1 (applied + passive - bias)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1 or np.ndim(tau) > 1):
            return self._batch(self, "forward_dynamics", q, qd, tau)
        self._dynamics("forward_dynamics")
        d = self.data
        d.qpos[:] = self._vec("q", q)
        qd = self._vec("qd", qd)
        d.qvel[:] = qd
        d.qfrc_applied[:] = self._vec("tau", tau) - self._coulomb(qd)
        try:
            mujoco.mj_forward(self.model, d)
            return d.qacc.copy()
        finally:
            d.qfrc_applied[:] = 0.0

    def static_torque(self, q: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        """J^T gamma_e by mj_applyFT: force f and moment mu (base axes) at p_e on body n."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(wrench) > 1):
            return self._batch(self, "static_torque", q, wrench)
        gamma = self._vec("wrench", wrench, 6)
        self._position(q)
        p_e = self.data.site_xpos[self.site].copy()
        tau = np.zeros(self.model.nv)
        mujoco.mj_applyFT(self.model, self.data, gamma[:3].copy(), gamma[3:].copy(), p_e, self.ee_body, tau)
        return tau

    def kinetic_energy(self, q: np.ndarray, qd: np.ndarray) -> float | np.ndarray:
        """mj_energyVel: T = 1/2 qd^T M qd (M includes the armature)."""
        if self.batched and (np.ndim(q) > 1 or np.ndim(qd) > 1):
            return self._batch(self, "kinetic_energy", q, qd)
        self._dynamics("kinetic_energy")
        qd = self._vec("qd", qd)
        self._position(q)
        d = self.data
        d.qvel[:] = qd
        mujoco.mj_comVel(self.model, d)
        mujoco.mj_makeM(self.model, d)
        mujoco.mj_energyVel(self.model, d)
        return float(d.energy[1])

    def potential_energy(self, q: np.ndarray) -> float | np.ndarray:
        """mj_energyPos: U = -sum m g0^T p_c over bodies 1..n, plus the rotor of joint 1 (constant)."""
        if self.batched and np.ndim(q) > 1:
            return self._batch(self, "potential_energy", q)
        self._dynamics("potential_energy")
        self._position(q)
        mujoco.mj_energyPos(self.model, self.data)
        return float(self.data.energy[0]) + self._U0

    # -- per-link quantities (discrepancy localisation) ---------------------------------

    def link_poses(self, q: np.ndarray) -> np.ndarray:
        """World poses of the link frames, body pose @ ``links[i].frame``, (n, 4, 4)."""
        self._position(q)
        X = np.tile(np.eye(4), (self.robot.n, 1, 1))
        X[:, :3, :3] = self.data.xmat[1:].reshape(-1, 3, 3)
        X[:, :3, 3] = self.data.xpos[1:]
        return X @ self._link_frames

    def body_state(self, q: np.ndarray) -> BodyState:
        """Per-body world quantities as MuJoCo holds them (for discrepancy localisation).

        ``link_poses`` (n, 4, 4) = body pose @ ``links[i].frame``; ``mass``, ``com``,
        ``inertia`` of MuJoCo's bodies (body_mass, xipos, ximat diag(body_inertia) ximat^T):
        link i plus the rotor mass of joint i+1, the augmented link of
        :func:`refmodel.bodies.body_state`.
        """
        sp = self.link_spatial_inertia(q, include_rotors=True)
        return BodyState(link_poses=self.link_poses(q), mass=sp["mass"], com=sp["com"], inertia=sp["inertia"])

    def link_com(self, q: np.ndarray) -> np.ndarray:
        """World centres of mass of the links (link inertial data only, no rotor masses), (n, 3)."""
        if self.massless_links:  # placeholder bodies sit at the links' (zero-mass) centres
            self._position(q)
            return self.data.xipos[1:].copy()
        return self.link_spatial_inertia(q)["com"]

    def link_spatial_inertia(self, q: np.ndarray, include_rotors: bool = False) -> dict[str, NDArray]:
        """Per-link inertial data in base axes: ``mass`` (n,), ``com`` (n, 3), ``inertia`` (n, 3, 3).

        ``include_rotors=True``: MuJoCo's bodies as integrated, m = body_mass, c = xipos,
        I = ximat diag(body_inertia) ximat^T about c (link i plus the point mass m_r of the
        rotor of joint i+1 at p_r). By default the rotor masses this adapter folded in are
        taken out again (Steiner, Siciliano 7.2.1): m_l = m - m_r,
        c_l = (m c - m_r p_r) / m_l, I_l = I - m_l S(c_l - c) - m_r S(p_r - c) with
        S(d) = d^T d 1_3 - d d^T, p_r from MuJoCo's body pose.
        """
        self._dynamics("link_spatial_inertia")
        self._position(q)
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
