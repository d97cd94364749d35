"""Closed-form dynamic models with SymPy: De Luca's moving-frames algorithm on symbols
(seed 000, "Moving Frames algorithm" and "Dynamic model of a 2R robot"; Siciliano 7.1-7.3).

The recursion is the one of :mod:`refmodel.moving_frames`, on ``sympy.Matrix`` objects:

.. math::

    {}^i\\omega_i = {}^{i-1}R_i^T \\big[ {}^{i-1}\\omega_{i-1} + (1-\\sigma_i) \\dot q_i z_{i-1} \\big], \\quad
    {}^i v_i = {}^{i-1}R_i^T \\big[ {}^{i-1}v_{i-1} + \\sigma_i \\dot q_i z_{i-1}
        + {}^{i-1}\\omega_i \\times {}^{i-1}r_{i-1,i} \\big], \\quad
    {}^i v_{ci} = {}^i v_i + {}^i\\omega_i \\times {}^i r_{ci}

(plus the joint-origin term of :mod:`refmodel.moving_frames` for non-DH chains), then

.. math::

    T = \\sum_i \\tfrac12 m_i |{}^i v_{ci}|^2 + \\tfrac12 {}^i\\omega_i^T {}^iI_{ci} {}^i\\omega_i, \\quad
    B = \\partial^2 T / \\partial \\dot q^2, \\quad
    c_{ijk} = \\tfrac12 (\\partial_k b_{ij} + \\partial_j b_{ik} - \\partial_i b_{jk}), \\quad
    g = (\\partial U / \\partial q)^T, \\quad U = -\\sum_i m_i g_0^T p_{ci}

The Christoffel symbols are returned as the seed's matrices C_i with (C_i)_{jk} = c_ijk,
so that c_i = qd^T C_i qd; the matrix C has c_ij = sum_k c_ijk qd_k.

Simplification is per entry and cheap (``expand`` then ``trigsimp``), never a full
``simplify`` of a large expression: the 2R arm takes about a second, a 3-DOF spatial arm
some seconds. :func:`regroup` rewrites B, C, g in terms of dynamic coefficients such as
De Luca's a_1..a_5 (linear parametrisation, seed 003 "Dynamic parameters").
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import sympy as sp
from numpy.typing import NDArray

from refmodel.kinematics import frame0
from refmodel.lagrange import RotorModel, check_rotor_model
from refmodel.moving_frames import joint_frames_local
from refmodel.robot import JointKind, Robot

Convention = Literal["dh", "mdh"]


# --------------------------------------------------------------------------- elementary transforms


def Rz(t: sp.Expr) -> sp.Matrix:
    """Homogeneous rotation about z by t (4, 4)."""
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def Rx(t: sp.Expr) -> sp.Matrix:
    """Homogeneous rotation about x by t (4, 4)."""
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def Tz(d: sp.Expr) -> sp.Matrix:
    """Homogeneous translation by d along z (4, 4)."""
    return sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d], [0, 0, 0, 1]])


def Tx(a: sp.Expr) -> sp.Matrix:
    """Homogeneous translation by a along x (4, 4)."""
    return sp.Matrix([[1, 0, 0, a], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def joint_motion(kind: JointKind, q: sp.Expr) -> sp.Matrix:
    """Jz(q): Rz(q) for a revolute joint, Tz(q) for a prismatic one."""
    return Rz(q) if kind == "revolute" else Tz(q)


# --------------------------------------------------------------------------- robot description


@dataclass(frozen=True)
class SymJoint:
    """Joint i and link i of a symbolic chain: ^{i-1}T_i(q_i) = P Jz(q_i) F.

    ``P`` (4, 4) frame of joint i in link frame i-1 (identity for standard DH), ``F`` (4, 4)
    link frame i in the body of joint i (B_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) for DH).
    ``mass``, ``com`` (3, 1) in link frame i, ``inertia`` (3, 3) about the centre of mass in
    link-frame axes. ``rotor`` = (I_m, k_r, m_m) of the motor of joint i (on link i-1).
    """

    kind: JointKind
    P: sp.Matrix
    F: sp.Matrix
    mass: sp.Expr
    com: sp.Matrix
    inertia: sp.Matrix
    rotor: tuple[sp.Expr, sp.Expr, sp.Expr] | None = None


@dataclass(frozen=True)
class SymbolicRobot:
    """A serial chain on symbols: joints, joint variables q, qd (n, 1), gravity g_0 (3, 1) in
    base axes, ``base`` (4, 4) link frame 0 in the base frame."""

    joints: tuple[SymJoint, ...]
    q: sp.Matrix
    qd: sp.Matrix
    gravity: sp.Matrix
    base: sp.Matrix = field(default_factory=lambda: sp.eye(4))

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joints)


@dataclass(frozen=True)
class SymLinkSpec:
    """One DH (or MDH) row with the link's inertial data, all entries symbols or numbers.

    The joint variable adds to the row: theta + q_i (revolute) or d + q_i (prismatic).
    """

    kind: JointKind
    a: sp.Expr
    alpha: sp.Expr
    d: sp.Expr
    theta: sp.Expr
    mass: sp.Expr
    com: Sequence[sp.Expr]
    inertia: sp.Matrix | Sequence[Sequence[sp.Expr]]
    rotor: tuple[sp.Expr, sp.Expr, sp.Expr] | None = None


def joint_symbols(n: int) -> tuple[sp.Matrix, sp.Matrix]:
    """q = (q1..qn) and qd = (qd1..qdn) as real column vectors."""
    q = sp.Matrix(sp.symbols(f"q1:{n + 1}", real=True))
    qd = sp.Matrix(sp.symbols(f"qd1:{n + 1}", real=True))
    return q, qd


def link_symbols(i: int) -> tuple[sp.Symbol, sp.Matrix, sp.Matrix]:
    """Fully symbolic inertial data of link i: m_i, com (cx_i, cy_i, cz_i), symmetric tensor."""
    m = sp.Symbol(f"m{i}", positive=True)
    com = sp.Matrix(sp.symbols(f"cx{i} cy{i} cz{i}", real=True))
    xx, yy, zz, xy, xz, yz = sp.symbols(f"I{i}xx I{i}yy I{i}zz I{i}xy I{i}xz I{i}yz", real=True)
    return m, com, sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def symbolic_robot(
    links: Sequence[SymLinkSpec],
    gravity: Sequence[sp.Expr],
    *,
    convention: Convention = "dh",
    base: sp.Matrix | None = None,
) -> SymbolicRobot:
    """Build the chain of a DH table (A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)) or an
    MDH one (Craig: Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)); ``base`` is frame 0
    in the base frame (T_0^b), default identity."""
    q, qd = joint_symbols(len(links))
    joints = []
    for spec in links:
        if convention == "dh":
            P, F = sp.eye(4), Rz(spec.theta) * Tz(spec.d) * Tx(spec.a) * Rx(spec.alpha)
        elif convention == "mdh":
            P, F = Rx(spec.alpha) * Tx(spec.a) * Rz(spec.theta) * Tz(spec.d), sp.eye(4)
        else:
            raise ValueError(f"convention: expected 'dh' or 'mdh', got {convention!r}")
        joints.append(SymJoint(spec.kind, P, F, sp.sympify(spec.mass), sp.Matrix(spec.com),
                               sp.Matrix(spec.inertia), spec.rotor))
    return SymbolicRobot(tuple(joints), q, qd, sp.Matrix(gravity), sp.eye(4) if base is None else sp.Matrix(base))


def from_robot(robot: Robot) -> SymbolicRobot:
    """The numeric :class:`refmodel.robot.Robot` on symbols q, qd (constants as Floats).

    Frame 0 is :func:`refmodel.kinematics.frame0`, the P_i those of
    :func:`refmodel.moving_frames.joint_frames_local`.
    Meant for checking the symbolic path against the numeric one; use ``simplify=False``
    in :func:`dynamic_model` (trigsimp is pointless on floats).
    """
    q, qd = joint_symbols(robot.n)
    M = lambda a: sp.Matrix(np.asarray(a, dtype=float).tolist())  # noqa: E731
    joints = []
    for P, joint, link in zip(joint_frames_local(robot), robot.joints, robot.links):
        r = joint.rotor
        rotor = None if r is None else (sp.Float(r.inertia), sp.Float(r.gear_ratio), sp.Float(r.mass))
        joints.append(SymJoint(joint.kind, M(P), M(link.frame), sp.Float(link.inertial.mass),
                               M(link.inertial.com), M(link.inertial.inertia), rotor))
    return SymbolicRobot(tuple(joints), q, qd, M(robot.gravity), M(frame0(robot)))


# --------------------------------------------------------------------------- the algorithm


def _simp(e: sp.Expr, simplify: bool) -> sp.Expr:
    """Cheap per-entry simplification: expand, then trigsimp (no full simplify).

    trigsimp runs on the trigonometric cofactor of each parameter monomial separately
    (m_2 l_1^2 (cos^2 + sin^2) -> m_2 l_1^2): the same result as on the whole sum for these
    polynomial expressions, on much smaller inputs.
    """
    e = sp.expand(e)
    if not simplify or not e.has(sp.sin, sp.cos):
        return e
    return sp.Add(*(k * sp.trigsimp(g) for k, g in trig_cofactors(e).items()))


def trig_cofactors(e: sp.Expr) -> dict[sp.Expr, sp.Expr]:
    """An expanded sum as {parameter monomial: its trigonometric cofactor}, so that
    e = sum(k * g) (m_2 l_1^2 cos^2 q2 + m_2 l_1^2 sin^2 q2 -> {m_2 l_1^2: cos^2 q2 + sin^2 q2})."""
    groups: dict[sp.Expr, list[sp.Expr]] = {}
    for term in sp.Add.make_args(e):
        num, rest = term.as_coeff_Mul()
        indep, trig = rest.as_independent(sp.sin, sp.cos, as_Add=False)
        groups.setdefault(indep, []).append(num * trig)
    return {k: sp.Add(*v) for k, v in groups.items()}


def _simp_m(M: sp.Matrix, simplify: bool) -> sp.Matrix:
    return M.applyfunc(lambda e: _simp(e, simplify))


@dataclass(frozen=True)
class SymVelocities:
    """Per-link lists (length n) of (3, 1) matrices in the moving frames.

    ``w`` ^i w_i, ``v`` ^i v_i, ``v_c`` ^i v_ci; ``w_prev`` ^{i-1}w_{i-1} and ``v_joint`` the
    velocity of joint i's origin, in link frame i-1 (for the rotors); ``z`` the joint axes.
    """

    w: list[sp.Matrix]
    v: list[sp.Matrix]
    v_c: list[sp.Matrix]
    w_prev: list[sp.Matrix]
    v_joint: list[sp.Matrix]
    z: list[sp.Matrix]


def link_velocities(robot: SymbolicRobot, *, simplify: bool = True) -> SymVelocities:
    """The moving-frames recursion of the module docstring, on symbols."""
    w, v = sp.zeros(3, 1), sp.zeros(3, 1)
    out = SymVelocities([], [], [], [], [], [])
    for i, jt in enumerate(robot.joints):
        A = jt.P * joint_motion(jt.kind, robot.q[i]) * jt.F  # ^{i-1}T_i
        R, r = A[:3, :3], A[:3, 3]
        z, r_j = jt.P[:3, 2], jt.P[:3, 3]
        qdz = robot.qd[i] * z
        out.w_prev.append(w)
        out.v_joint.append(_simp_m(v + w.cross(r_j), simplify))
        out.z.append(z)
        if jt.kind == "revolute":
            w_i = w + qdz
            v_i = v + w_i.cross(r) - qdz.cross(r_j)
        else:
            w_i = w
            v_i = v + qdz + w_i.cross(r)
        w, v = _simp_m(R.T * w_i, simplify), _simp_m(R.T * v_i, simplify)
        out.w.append(w)
        out.v.append(v)
        out.v_c.append(_simp_m(v + w.cross(jt.com), simplify))
    return out


def kinetic_energies(
    robot: SymbolicRobot, rotor_model: RotorModel = "full", *, simplify: bool = True,
    velocities: SymVelocities | None = None,
) -> tuple[list[sp.Expr], list[sp.Expr]]:
    """(T_links, T_rotors): T_i = 1/2 m_i v_ci^T v_ci + 1/2 w_i^T I_ci w_i, and rotor i's
    1/2 I_m (z^T w_{i-1} + k_r qd_i)^2 + 1/2 m_m |v_joint|^2 ("full") or with the spin
    k_r qd_i only ("armature"); zero where there is no rotor."""
    check_rotor_model(rotor_model)
    lv = velocities or link_velocities(robot, simplify=simplify)
    half = sp.Rational(1, 2)
    T_l, T_m = [], []
    for i, jt in enumerate(robot.joints):
        T = half * jt.mass * (lv.v_c[i].T * lv.v_c[i])[0] + half * (lv.w[i].T * jt.inertia * lv.w[i])[0]
        T_l.append(_simp(T, simplify))
        if jt.rotor is None:
            T_m.append(sp.Integer(0))
            continue
        I_m, k_r, m_m = jt.rotor
        spin = k_r * robot.qd[i] + ((lv.z[i].T * lv.w_prev[i])[0] if rotor_model == "full" else 0)
        Tm = half * I_m * spin**2 + half * m_m * (lv.v_joint[i].T * lv.v_joint[i])[0]
        T_m.append(_simp(Tm, simplify))
    return T_l, T_m


def potential_energy(robot: SymbolicRobot, *, simplify: bool = True) -> sp.Expr:
    """U = -sum_i (m_i g_0^T p_ci + m_mi g_0^T p_joint_i), positions in base axes."""
    T = robot.base
    U = sp.Integer(0)
    for i, jt in enumerate(robot.joints):
        if jt.rotor is not None and jt.rotor[2] != 0:
            p_j = (T * jt.P)[:3, 3]
            U -= jt.rotor[2] * (robot.gravity.T * p_j)[0]
        T = _simp_m(T * jt.P * joint_motion(jt.kind, robot.q[i]) * jt.F, simplify)
        p_c = (T * sp.Matrix([*jt.com, 1]))[:3, 0]
        U -= jt.mass * (robot.gravity.T * p_c)[0]
    return _simp(U, simplify)


@dataclass(frozen=True)
class SymbolicModel:
    """Closed-form dynamic model B(q) qdd + C(q, qd) qd + g(q) = tau.

    ``T_links``/``T_rotors`` per-body kinetic energies, ``T`` their sum, ``U`` potential
    energy, ``B`` (n, n), ``christoffel`` the matrices C_i ((C_i)_{jk} = c_ijk), ``C`` (n, n)
    with c_ij = sum_k c_ijk qd_k, ``c`` = C qd (n, 1), ``g`` (n, 1).
    """

    robot: SymbolicRobot
    velocities: SymVelocities
    T_links: list[sp.Expr]
    T_rotors: list[sp.Expr]
    T: sp.Expr
    U: sp.Expr
    B: sp.Matrix
    christoffel: list[sp.Matrix]
    C: sp.Matrix
    c: sp.Matrix
    g: sp.Matrix

    @property
    def q(self) -> sp.Matrix:
        """Joint variables (n, 1)."""
        return self.robot.q

    @property
    def qd(self) -> sp.Matrix:
        """Joint velocities (n, 1)."""
        return self.robot.qd


def christoffel(B: sp.Matrix, q: sp.Matrix, *, simplify: bool = True) -> list[sp.Matrix]:
    """C_i with (C_i)_{jk} = c_ijk = 1/2 (db_ij/dq_k + db_ik/dq_j - db_jk/dq_i) (seed 000)."""
    n = B.shape[0]
    dB = [B.diff(q[k]) for k in range(n)]  # dB[k][i, j] = db_ij / dq_k
    out = []
    for i in range(n):
        Ci = sp.zeros(n, n)
        for j in range(n):
            for k in range(j, n):  # c_ijk = c_ikj
                Ci[j, k] = Ci[k, j] = _simp(sp.Rational(1, 2) * (dB[k][i, j] + dB[j][i, k] - dB[i][j, k]), simplify)
        out.append(Ci)
    return out


def _body_inertia(T: sp.Expr, qd: sp.Matrix, simplify: bool) -> sp.Matrix:
    """Hessian d^2 T / dqd^2 of one body's kinetic energy (symmetric, simplified)."""
    n = qd.shape[0]
    H = sp.zeros(n, n)
    if T == 0:
        return H
    for i in range(n):
        dTi = sp.diff(T, qd[i])
        for j in range(i, n):
            H[i, j] = H[j, i] = _simp(sp.diff(dTi, qd[j]), simplify)
    return H


def dynamic_model(robot: SymbolicRobot, rotor_model: RotorModel = "full", *, simplify: bool = True) -> SymbolicModel:
    """T, U, B, Christoffel C_i, C, c = C qd and g of ``robot`` in closed form."""
    lv = link_velocities(robot, simplify=simplify)
    T_l, T_m = kinetic_energies(robot, rotor_model, simplify=False, velocities=lv)
    qd, q = robot.qd, robot.q
    n = robot.n
    # B_b = d^2 T_b / dqd^2 per body (cheap on the expanded T_b), simplified entry by entry;
    # then T_b = 1/2 qd^T B_b qd is T_b with simplified coefficients, and B = sum_b B_b.
    B_bodies = [_body_inertia(Tb, qd, simplify) for Tb in (*T_l, *T_m)]
    T_bodies = [sp.expand(sp.Rational(1, 2) * (qd.T * Bb * qd)[0]) for Bb in B_bodies]
    T_l, T_m = T_bodies[:n], T_bodies[n:]
    T = sp.Add(*T_bodies)
    B = _simp_m(sum(B_bodies, sp.zeros(n, n)), simplify)
    Cs = christoffel(B, q, simplify=simplify)
    C = sp.Matrix(n, n, lambda i, j: sp.expand(sum(Cs[i][j, k] * qd[k] for k in range(n))))
    c = sp.Matrix(n, 1, lambda i, _: sp.expand((qd.T * Cs[i] * qd)[0]))
    U = potential_energy(robot, simplify=simplify)
    g = sp.Matrix(n, 1, lambda i, _: _simp(sp.diff(U, q[i]), simplify))
    return SymbolicModel(robot, lv, T_l, T_m, T, U, B, Cs, C, c, g)


# --------------------------------------------------------------------------- dynamic coefficients


def regroup_expr(expr: sp.Expr, coefficients: Mapping[sp.Symbol, sp.Expr]) -> sp.Expr:
    """Write ``expr`` as sum_k f_k(q, qd) a_k with a_k = coefficients[a_k] (physical params).

    ``expr`` and every definition are read as polynomials in the physical parameters (the
    free symbols of the definitions); matching the coefficient of each monomial gives a
    linear system for the f_k. Raises ``ValueError`` if ``expr`` is not a combination of
    the coefficients.
    """
    a_syms = list(coefficients)
    params = sorted(set().union(*(sp.sympify(d).free_symbols for d in coefficients.values())), key=str)
    expr = sp.expand(expr)
    if expr == 0:
        return sp.Integer(0)
    polys = [sp.Poly(sp.expand(coefficients[a]), *params) for a in a_syms]
    p_expr = sp.Poly(expr, *params)
    monoms = sorted(set().union(*(set(p.monoms()) for p in polys)))
    extra = set(p_expr.monoms()) - set(monoms)
    if extra:
        raise ValueError(f"regroup: {expr} has terms in {sorted(extra)} (powers of {params}) "
                         "that no coefficient contains")
    A = sp.Matrix(len(monoms), len(a_syms), lambda r, k: polys[k].coeff_monomial(monoms[r]))
    b = sp.Matrix(len(monoms), 1, lambda r, _: p_expr.coeff_monomial(monoms[r]))
    try:
        f, free = A.gauss_jordan_solve(b)
    except ValueError as e:
        raise ValueError(f"regroup: {expr} is not a combination of {a_syms}") from e
    f = f.subs({t: 0 for t in free})
    return sp.Add(*(_simp(f[k], True) * a for k, a in enumerate(a_syms)))


def _regroup_matrix(M: sp.Matrix, coefficients: Mapping[sp.Symbol, sp.Expr]) -> sp.Matrix:
    return M.applyfunc(lambda e: regroup_expr(e, coefficients))


def regroup(
    B: sp.Matrix, C: sp.Matrix | Iterable[sp.Matrix], g: sp.Matrix, coefficients: Mapping[sp.Symbol, sp.Expr]
) -> tuple[sp.Matrix, sp.Matrix | list[sp.Matrix], sp.Matrix]:
    """B, C (a matrix, or the list of Christoffel matrices C_i) and g in terms of dynamic
    coefficients, e.g. De Luca's {a1: I_c1zz + m1 d1^2 + ..., ..., a5: g0 m2 d2}."""
    C_out = _regroup_matrix(C, coefficients) if isinstance(C, sp.MatrixBase) else [
        _regroup_matrix(Ci, coefficients) for Ci in C]
    return _regroup_matrix(B, coefficients), C_out, _regroup_matrix(g, coefficients)


@dataclass(frozen=True)
class RegroupedModel:
    """B, Christoffel matrices C_i, C, c = C qd and g written in dynamic coefficients."""

    coefficients: dict[sp.Symbol, sp.Expr]
    B: sp.Matrix
    christoffel: list[sp.Matrix]
    C: sp.Matrix
    c: sp.Matrix
    g: sp.Matrix


def regroup_model(model: SymbolicModel, coefficients: Mapping[sp.Symbol, sp.Expr]) -> RegroupedModel:
    """:func:`regroup` applied to every term of ``model``."""
    B, Cs, g = regroup(model.B, model.christoffel, model.g, coefficients)
    qd, n = model.qd, model.robot.n
    C = sp.Matrix(n, n, lambda i, j: sp.expand(sum(Cs[i][j, k] * qd[k] for k in range(n))))
    c = sp.Matrix(n, 1, lambda i, _: sp.expand((qd.T * Cs[i] * qd)[0]))
    return RegroupedModel(dict(coefficients), B, Cs, C, c, g)


# --------------------------------------------------------------------------- De Luca's 2R arm


@dataclass(frozen=True)
class DeLuca2R:
    """The seed's planar 2R arm in the vertical plane: physical model, coefficients a_1..a_5
    and the model rewritten in them. ``symbols`` maps names (l1, l2, d1, d2, m1, m2, I_c1zz,
    I_c2zz, g0, a1..a5, ...) to the SymPy symbols used."""

    model: SymbolicModel
    symbols: dict[str, sp.Symbol]
    coefficients: dict[sp.Symbol, sp.Expr]
    regrouped: RegroupedModel


def deluca_2r() -> DeLuca2R:
    """De Luca's 2R arm: DH rows (a_i = l_i, alpha = d = theta = 0), ^i r_ci = (-l_i + d_i, 0, 0),
    I_ci = diag(I_ci,xx, I_ci,yy, I_ci,zz), gravity (0, -g0, 0) in base axes, and

    a1 = I_c1zz + m1 d1^2 + I_c2zz + m2 d2^2 + m2 l1^2, a2 = m2 l1 d2, a3 = I_c2zz + m2 d2^2,
    a4 = g0 (m1 d1 + m2 l1), a5 = g0 m2 d2.
    """
    names = "l1 l2 d1 d2 m1 m2 I_c1xx I_c1yy I_c1zz I_c2xx I_c2yy I_c2zz g0"
    sym = dict(zip(names.split(), sp.symbols(names, positive=True)))
    links = [
        SymLinkSpec("revolute", sym[f"l{i}"], 0, 0, 0, sym[f"m{i}"], (-sym[f"l{i}"] + sym[f"d{i}"], 0, 0),
                    sp.diag(sym[f"I_c{i}xx"], sym[f"I_c{i}yy"], sym[f"I_c{i}zz"]))
        for i in (1, 2)
    ]
    robot = symbolic_robot(links, (0, -sym["g0"], 0))
    model = dynamic_model(robot)
    a = sp.symbols("a1:6", real=True)
    s = sym
    coefficients = {
        a[0]: s["I_c1zz"] + s["m1"] * s["d1"] ** 2 + s["I_c2zz"] + s["m2"] * s["d2"] ** 2 + s["m2"] * s["l1"] ** 2,
        a[1]: s["m2"] * s["l1"] * s["d2"],
        a[2]: s["I_c2zz"] + s["m2"] * s["d2"] ** 2,
        a[3]: s["g0"] * (s["m1"] * s["d1"] + s["m2"] * s["l1"]),
        a[4]: s["g0"] * s["m2"] * s["d2"],
    }
    sym.update({f"a{k + 1}": a[k] for k in range(5)})
    sym.update({str(x): x for x in (*robot.q, *robot.qd)})
    return DeLuca2R(model, sym, coefficients, regroup_model(model, coefficients))


# --------------------------------------------------------------------------- numeric evaluation


def lambdify_model(
    model: SymbolicModel, subs: Mapping[sp.Symbol, float] | None = None
) -> dict[str, Callable[..., NDArray | float]]:
    """Numeric functions of one configuration (q, qd of shape (n,)): "B", "C", "c", "g", "T",
    "U" (numpy arrays / floats), after substituting ``subs`` for the parameters. Every
    parameter left symbolic must be given in ``subs``."""
    rep = {k: sp.Float(float(v)) for k, v in (subs or {}).items()}
    q, qd = list(model.q), list(model.qd)
    f = lambda expr, args: sp.lambdify(args, expr.xreplace(rep), "numpy")  # noqa: E731
    B, C, c, g = (f(M, a) for M, a in ((model.B, [q]), (model.C, [q, qd]), (model.c, [q, qd]), (model.g, [q])))
    T, U = f(model.T, [q, qd]), f(model.U, [q])
    arr = lambda x: np.asarray(x, dtype=float)  # noqa: E731
    return {
        "B": lambda qv: arr(B(list(qv))),
        "C": lambda qv, qdv: arr(C(list(qv), list(qdv))),
        "c": lambda qv, qdv: arr(c(list(qv), list(qdv))).reshape(-1),
        "g": lambda qv: arr(g(list(qv))).reshape(-1),
        "T": lambda qv, qdv: float(T(list(qv), list(qdv))),
        "U": lambda qv: float(U(list(qv))),
    }


# --------------------------------------------------------------------------- printing


def _symbol_names(exprs: Iterable[sp.Basic]) -> dict[sp.Symbol, str]:
    """LaTeX names: qd_i as \\dot q_i, q_i as q_i, I_c1zz as I_{c1,zz}."""
    names = {}
    for x in set().union(*(sp.sympify(e).free_symbols for e in exprs)):
        s = str(x)
        if s.startswith("qd") and s[2:].isdigit():
            names[x] = rf"\dot{{q}}_{{{s[2:]}}}"
        elif s.startswith("q") and s[1:].isdigit():
            names[x] = rf"q_{{{s[1:]}}}"
        elif s.startswith("I_c") and len(s) > 5:
            names[x] = rf"I_{{c{s[3:-2]},{s[-2:]}}}"
    return names


def to_text(expr: sp.Basic, *, pretty: bool = False) -> str:
    """Plain-text form of an expression or matrix (one line, or ASCII art with ``pretty``)."""
    return sp.pretty(expr, use_unicode=False) if pretty else sp.sstr(expr)


def to_latex(expr: sp.Basic) -> str:
    """LaTeX form of an expression or matrix, with \\dot q_i for the joint velocities."""
    return sp.latex(expr, symbol_names=_symbol_names([expr]))


def _terms(model: SymbolicModel | RegroupedModel) -> list[tuple[str, str, sp.Basic]]:
    return [("B(q)", "B(q)", model.B), ("c(q, qd)", r"c(q, \dot q)", model.c), ("g(q)", "g(q)", model.g)]


def model_text(model: SymbolicModel | RegroupedModel) -> str:
    """B, c = C qd and g entry by entry, one line each (``B[1,2] = ...``, 1-based)."""
    lines = []
    for name, _, M in _terms(model):
        short = name.split("(")[0]
        for i in range(M.shape[0]):
            for j in range(M.shape[1]):
                idx = f"{i + 1},{j + 1}" if M.shape[1] > 1 else f"{i + 1}"
                lines.append(f"{short}[{idx}] = {to_text(M[i, j])}")
    return "\n".join(lines)


def model_latex(model: SymbolicModel | RegroupedModel) -> str:
    """B, c = C qd and g as a LaTeX ``align*`` environment."""
    rows = [rf"{tex} &= {to_latex(M)}" for _, tex, M in _terms(model)]
    return "\\begin{align*}\n" + " \\\\\n".join(rows) + "\n\\end{align*}"
