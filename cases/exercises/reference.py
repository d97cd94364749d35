"""The reference side of an exercise: closed forms from :mod:`refmodel.symbolic`.

For a symbolic exercise model (a DH table with named parameters) the reference is built
on SymPy symbols with the declared domains (positive / nonnegative / real):

- ``fk``: T_n^0(q) = A_1^0(q_1) ... A_n^{n-1}(q_n), A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
  (Siciliano 2.8, seed 003 "Denavit-Hartenberg");
- ``J``: geometric Jacobian, columns [z_{i-1} x (p_e - p_{i-1}); z_{i-1}] (revolute) or
  [z_{i-1}; 0] (prismatic), base axes (Siciliano 3.1);
- ``B``, ``B_link``: polarisation of the moving-frames kinetic energy (De Luca, seed 000):
  b_ii = 2 T(e_i), b_ij = T(e_i + e_j) - T(e_i) - T(e_j), T evaluated with qd = e_i by
  :func:`refmodel.symbolic.link_velocities` (one cheap recursion per element, so a single
  element of a 6-DOF arm such as the Stanford arm's m_11 is affordable); ``B_link`` keeps
  link k's kinetic energy only;
- ``C`` (Christoffel, c_ij = sum_k c_ijk qd_k), ``c`` = C qd, ``g`` = (dU/dq)^T, ``T``, ``U``:
  :func:`refmodel.symbolic.dynamic_model`;
- B-dot = sum_k dB/dq_k qd_k, for the skew-symmetry of B-dot - 2S (Siciliano 7.3).

In coefficient space (``space = "coefficients"``) the reference is rewritten in the
exercise's dynamic coefficients with :func:`refmodel.symbolic.regroup_expr` (e.g. De Luca's
a_1..a_5). :mod:`cases.exercises.derive` prints these closed forms.
"""

from __future__ import annotations

import dataclasses
from functools import cached_property
from typing import cast

import sympy as sp

from cases.catalog import resolve_robot
from cases.exercises.evaluation import to_sympy
from cases.exercises.loading import EntrySpec, Exercise, ExerciseError, entry_shape
from cases.exercises.parser import Parsed
from cases.exercises.trig_canonical import canonical, canonical_expr
from refmodel import symbolic as rs
from refmodel.file_reading import brief
from refmodel.robot import JointKind, Robot


def _assumptions(domain: str) -> dict[str, bool]:
    return {"positive": {"positive": True}, "nonnegative": {"nonnegative": True}}.get(domain, {"real": True})


def dh_matrix(a: sp.Expr, alpha: sp.Expr, d: sp.Expr, theta: sp.Expr) -> sp.Matrix:
    """A = Rz(theta) Tz(d) Tx(a) Rx(alpha) (seed 003, "Denavit-Hartenberg")."""
    return rs.Rz(theta) * rs.Tz(d) * rs.Tx(a) * rs.Rx(alpha)


def chain_frames(robot: rs.SymbolicRobot) -> tuple[list[sp.Matrix], sp.Matrix]:
    """Joint frames Z_i (axis z_{i-1}, origin p_{i-1}) and the last link frame, base axes."""
    X = robot.base
    Z = []
    for i, jt in enumerate(robot.joints):
        Zi = X * jt.P
        Z.append(Zi)
        X = Zi * rs.joint_motion(jt.kind, robot.q[i]) * jt.F
    return Z, X


def geometric_jacobian(kinds: list[str], Z: list[sp.Matrix], T: sp.Matrix) -> sp.Matrix:
    """[J_P; J_O] (6, n) of the origin of T from the joint frames Z (Siciliano 3.1)."""
    pe = T[:3, 3]
    cols = []
    for kind, Zi in zip(kinds, Z):
        z, p = Zi[:3, 2], Zi[:3, 3]
        cols.append(sp.Matrix([*z.cross(pe - p), *z]) if kind == "revolute" else sp.Matrix([*z, 0, 0, 0]))
    return sp.Matrix.hstack(*cols)


class Reference:
    """Closed forms of one exercise's model, in the symbols the answers are parsed into."""

    def __init__(self, exercise: Exercise) -> None:
        self.ex = exercise
        m = exercise.model
        self.n = m.n
        self.q, self.qd = rs.joint_symbols(self.n)
        sym: dict[str, sp.Basic] = {str(x): x for x in (*self.q, *self.qd)}
        for name, dom in m.parameters.items():
            sym[name] = sp.Symbol(name, **_assumptions(dom))
        for name in (*m.coefficients, *exercise.target_names):
            sym[name] = sp.Symbol(name, real=True)
        self.symbols = sym
        self.coefficients = {sym[k]: self.sym(v) for k, v in m.coefficients.items()}
        self.robot: rs.SymbolicRobot | None = None
        self.numeric: Robot | None = None
        if m.links:
            specs = []
            for lk in m.links:
                com = tuple(self.sym(c) for c in lk.com) if lk.com else (0, 0, 0)
                I = lk.inertia or {}
                v = {k: self.sym(I[k]) if k in I else sp.Integer(0) for k in ("xx", "yy", "zz", "xy", "xz", "yz")}
                inertia = sp.Matrix([[v["xx"], v["xy"], v["xz"]], [v["xy"], v["yy"], v["yz"]],
                                     [v["xz"], v["yz"], v["zz"]]])
                kind = cast(JointKind, lk.joint)
                specs.append(rs.SymLinkSpec(kind, self.sym(lk.a), self.sym(lk.alpha), self.sym(lk.d),
                                           self.sym(lk.theta), self.sym(lk.mass) if lk.mass else sp.Integer(0),
                                           com, inertia))
            gravity = tuple(self.sym(g) for g in m.gravity) if m.gravity else (0, 0, 0)
            self.robot = rs.symbolic_robot(specs, gravity)
        else:
            self.numeric = resolve_robot(str(m.robot))

    @property
    def numeric_robot(self) -> Robot:
        """The bundled robot of a ``model.robot`` exercise (IK)."""
        if self.numeric is None:
            raise ExerciseError(str(self.ex.path), "model.robot", "this entry needs a bundled robot")
        return self.numeric

    def sym(self, p: Parsed) -> sp.Expr:
        return to_sympy(p.node, self.symbols)

    # ------------------------------------------------------------------ kinematics
    @cached_property
    def frames(self) -> tuple[list[sp.Matrix], sp.Matrix]:
        return chain_frames(self._robot())

    def _robot(self) -> rs.SymbolicRobot:
        if self.robot is None:
            raise ExerciseError(str(self.ex.path), "model", "this quantity needs a symbolic model ([[model.links]])")
        return self.robot

    def dh_rows(self) -> list[tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]]:
        """(a, alpha, d, theta) of each row with the joint variable added (theta + q_i or d + q_i)."""
        rows = []
        for i, lk in enumerate(self.ex.model.links):
            a, al, d, th = (self.sym(x) for x in (lk.a, lk.alpha, lk.d, lk.theta))
            if lk.joint == "revolute":
                th = th + self.q[i]
            else:
                d = d + self.q[i]
            rows.append((a, al, d, th))
        return rows

    # ------------------------------------------------------------------ dynamics
    @cached_property
    def model(self) -> rs.SymbolicModel:
        return rs.dynamic_model(self._robot())

    def _kinetic(self, e: tuple[int, ...], link: int | None) -> sp.Expr:
        """T(q, qd = e) of the whole arm or of one link (1-based), expanded; cached per e."""
        cache = self.__dict__.setdefault("_T_cache", {})
        if e not in cache:
            rob = dataclasses.replace(self._robot(), qd=sp.Matrix(e))
            lv = rs.link_velocities(rob, simplify=False)
            cache[e] = rs.kinetic_energies(rob, simplify=False, velocities=lv)
        T_l, T_m = cache[e]
        return sp.expand(sp.Add(*T_l, *T_m) if link is None else T_l[link - 1])

    def inertia_element(self, i: int, j: int, link: int | None = None) -> sp.Expr:
        """b_ij (0-based i, j) by polarisation of T; ``link`` (1-based) keeps that link only."""
        n = self.n
        unit = lambda *k: tuple(1 if m in k else 0 for m in range(n))  # noqa: E731
        if i == j:
            return sp.expand(2 * self._kinetic(unit(i), link))
        return sp.expand(self._kinetic(unit(i, j), link) - self._kinetic(unit(i), link) - self._kinetic(unit(j), link))

    def inertia_matrix(self, link: int | None = None) -> sp.Matrix:
        n = self.n
        B = sp.zeros(n, n)
        for i in range(n):
            for j in range(i, n):
                B[i, j] = B[j, i] = self.inertia_element(i, j, link)
        return B

    def inertia_dot(self) -> sp.Matrix:
        """B-dot(q, qd) = sum_k dB/dq_k qd_k."""
        B = self.inertia_matrix()
        return sp.expand(sum((B.diff(qk) * qdk for qk, qdk in zip(self.q, self.qd)), sp.zeros(self.n, self.n)))

    # ------------------------------------------------------------------ entries
    def full(self, quantity: str, link: int | None = None) -> sp.Matrix:
        """The whole reference matrix of a quantity (physical parameters)."""
        if quantity == "fk":
            return self.frames[1]
        if quantity == "J":
            return geometric_jacobian([lk.joint for lk in self.ex.model.links], *self.frames)
        if quantity in ("B", "B_link"):
            return self.inertia_matrix(link if quantity == "B_link" else None)
        mdl = self.model
        return {"C": mdl.C, "c": mdl.c, "g": mdl.g, "T": sp.Matrix([[mdl.T]]), "U": sp.Matrix([[mdl.U]])}[quantity]

    def to_space(self, M: sp.Matrix, spec: EntrySpec) -> sp.Matrix:
        """``M`` rewritten for the entry's space, with the entry's substitutions applied."""
        if spec.space == "coefficients":
            try:
                M = M.applyfunc(lambda e: rs.regroup_expr(self.reduced(e), self.coefficients))
            except (ValueError, sp.PolynomialError) as err:
                raise ExerciseError(str(self.ex.path), f"entries.{spec.key}",
                                    f"cannot rewrite in coefficients: {brief(err, 160)}") from None
        if spec.subs:
            M = M.xreplace({self.symbols[k]: self.sym(v) for k, v in spec.subs.items()})
        return M

    def matrix(self, spec: EntrySpec) -> sp.Matrix:
        """The reference of a matrix entry: quantity, selected rows/cols, space, subs."""
        if spec.quantity is None:
            raise ExerciseError(str(self.ex.path), f"entries.{spec.key}", "a matrix entry needs a quantity")
        r, c = entry_shape(spec.quantity, self.n)
        rows = [k - 1 for k in spec.rows] if spec.rows else list(range(r))
        cols = [k - 1 for k in spec.cols] if spec.cols else list(range(c))
        if spec.quantity in ("B", "B_link") and (len(rows), len(cols)) != (r, c):
            link = spec.link if spec.quantity == "B_link" else None
            M = sp.Matrix(len(rows), len(cols), lambda a, b: self.inertia_element(rows[a], cols[b], link))
        else:
            M = self.full(spec.quantity, spec.link).extract(rows, cols)
        return self.to_space(M, spec)

    def reduced(self, expr: sp.Expr) -> sp.Expr:
        """The trigonometric canonical form (s_i^2 -> 1 - c_i^2) of ``expr`` as an expression, so
        that identically vanishing coefficients disappear (as :func:`regroup_expr` needs)."""
        form = canonical(expr, list(self.q))
        return sp.expand(canonical_expr(form, list(self.q))) if form is not None else expr

    def physical(self, expr: sp.Expr) -> sp.Expr:
        """Coefficient symbols replaced by their definitions in the physical parameters."""
        return expr.xreplace(self.coefficients) if self.coefficients else expr
