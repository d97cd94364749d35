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
a_1..a_5). :func:`derive` prints the closed forms of a bundled robot or an exercise model.
"""

from __future__ import annotations

import dataclasses
import time
from functools import cached_property, partial
from typing import cast

import sympy as sp

from cases.answer_eval import to_sympy
from cases.answer_parser import Parsed
from cases.exercises import EntrySpec, Exercise, ExerciseError
from cases.trig_canonical import budgeted, canonical, canonical_expr
from refmodel import symbolic as rs
from refmodel.robot import JointKind, Robot

MAX_DERIVE_JOINTS = 4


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
            from cases.catalog import resolve_robot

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
            except ValueError as err:
                raise ExerciseError(str(self.ex.path), f"entries.{spec.key}",
                                    f"cannot rewrite in coefficients: {err}") from None
        if spec.subs:
            M = M.xreplace({self.symbols[k]: self.sym(v) for k, v in spec.subs.items()})
        return M

    def matrix(self, spec: EntrySpec) -> sp.Matrix:
        """The reference of a matrix entry: quantity, selected rows/cols, space, subs."""
        if spec.quantity is None:
            raise ExerciseError(str(self.ex.path), f"entries.{spec.key}", "a matrix entry needs a quantity")
        r, c = _shape_of(spec.quantity, self.n)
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


def _shape_of(quantity: str, n: int) -> tuple[int, int]:
    return {"fk": (4, 4), "J": (6, n), "B": (n, n), "B_link": (n, n), "C": (n, n), "c": (n, 1), "g": (n, 1),
            "T": (1, 1), "U": (1, 1)}[quantity]


# --------------------------------------------------------------------------- printing closed forms


TIDY_MAX_TERMS = 400
TIDY_SECONDS = 1.0


def tidy(expr: sp.Expr) -> sp.Expr:
    """Expand, then trigsimp the trigonometric cofactor of each parameter monomial
    (cheap, and enough to turn c1^2 + s1^2 into 1 and products into c12); tiny floats
    (|x| < 1e-12, rounding of cos(pi/2)) are dropped, floats rounded to 12 digits and
    integral ones made integers.
    Expressions of more than TIDY_MAX_TERMS terms, and groups of more than 12, are only
    expanded (trigsimp is slow on large sums); trigsimp gets TIDY_SECONDS in all."""
    e = _clean_floats(sp.expand(_clean_floats(expr)))
    if not e.has(sp.sin, sp.cos) or len(sp.Add.make_args(e)) > TIDY_MAX_TERMS:
        return e
    deadline = time.perf_counter() + TIDY_SECONDS
    out = []
    for k, g in rs.trig_cofactors(e).items():
        left = deadline - time.perf_counter()
        out.append(k * (budgeted(partial(_trigsimp_gently, g), left, g) if left > 0.01 else g))
    return _clean_floats(sp.Add(*out))


def _clean_floats(e: sp.Expr) -> sp.Expr:
    floats = e.atoms(sp.Float)
    return e.xreplace({f: _clean_float(float(f)) for f in floats}) if floats else e


def _clean_float(x: float) -> sp.Expr:
    """0 for |x| < 1e-12, an Integer for integral values, else x rounded to 12 digits."""
    if abs(x) < 1e-12:
        return sp.Integer(0)
    r = float(f"{x:.12g}")
    return sp.Integer(int(r)) if r == int(r) else sp.Float(r)


def _trigsimp_gently(e: sp.Expr) -> sp.Expr:
    """trigsimp of a small sum, unless it introduces phase shifts (sqrt(2) sin(q + pi/4)) or
    multiple angles (cos(2 q2)), which read worse than the products they replace."""
    if len(sp.Add.make_args(e)) > 12:
        return e
    t = sp.trigsimp(e)
    if (t.has(sp.pi) and not e.has(sp.pi)) or (sp.sqrt(2) in t.atoms(sp.Pow) and sp.sqrt(2) not in e.atoms(sp.Pow)):
        return e
    for f in t.atoms(sp.sin, sp.cos):
        if any(c not in (1, -1) for c in (term.as_coeff_Mul()[0] for term in sp.Add.make_args(f.args[0]))):
            return e
    return t


def _reduced_numeric(e: sp.Expr, qs: list[sp.Symbol]) -> sp.Expr:
    """Canonical form of a closed form with float coefficients; coefficients below 1e-12 of
    the largest (rounding, e.g. of cos(pi/2) = 6e-17) are dropped."""
    form = canonical(e, qs)
    if not form:
        return e if form is None else sp.Integer(0)
    nums = [abs(complex(c)) for c in form.values() if c.is_number]
    big = max(nums, default=0.0)
    kept = {m: c for m, c in form.items() if not (c.is_number and abs(complex(c)) <= 1e-12 * big)}
    return canonical_expr(kept, qs)


def _numeric_frames(robot: Robot, q: sp.Matrix) -> tuple[list[sp.Matrix], sp.Matrix]:
    """The chain of :func:`refmodel.kinematics.chain_poses` on symbols (joint frames, T_e^b)."""
    M = lambda a: sp.Matrix(a.tolist())  # noqa: E731
    X = sp.eye(4)
    Z = []
    for j, joint in enumerate(robot.joints):
        Zj = X * M(joint.placement)
        Z.append(Zj)
        X = Zj * rs.joint_motion(joint.kind, q[j])
    return Z, X * M(robot.ee)


def derive(target: str, quantity: str, *, coefficients: bool = False) -> tuple[sp.Matrix, int]:
    """The reference closed form of ``quantity`` (B, C, g, T, U, J, fk) for a bundled robot,
    a robot file or an exercise model; returns (matrix, n). Raises ExerciseError for robots
    with more than :data:`MAX_DERIVE_JOINTS` joints or unknown quantities."""
    from cases.catalog import resolve_robot
    from cases.exercises import load_exercise

    if quantity not in ("B", "C", "g", "T", "U", "J", "fk"):
        raise ExerciseError(target, "--quantity", f"expected one of B, C, g, T, U, J, fk, got {quantity!r}")
    if not is_exercise(target):
        robot = resolve_robot(target)
        if robot.n > MAX_DERIVE_JOINTS:
            raise ExerciseError(target, "robot", f"{robot.n} joints: closed forms are printed for n <= "
                                f"{MAX_DERIVE_JOINTS} only (the expressions grow too large)")
        if coefficients:
            raise ExerciseError(target, "--coefficients", "needs an exercise model with coefficients")
        sr = rs.from_robot(robot)
        if quantity in ("fk", "J"):
            Z, T = _numeric_frames(robot, sr.q)
            M = T if quantity == "fk" else geometric_jacobian(list(robot.kinds), Z, T)
        else:
            mdl = rs.dynamic_model(sr, simplify=False)
            M = {"B": mdl.B, "C": mdl.C, "g": mdl.g, "T": sp.Matrix([[mdl.T]]), "U": sp.Matrix([[mdl.U]])}[quantity]
        qs = list(sr.q)
        return M.applyfunc(lambda e: tidy(_reduced_numeric(e, qs))), robot.n
    ex = load_exercise(target)
    ref = Reference(ex)
    if ref.robot is None:
        raise ExerciseError(target, "model", "this exercise uses a bundled robot; derive that robot instead")
    if ref.n > MAX_DERIVE_JOINTS:
        raise ExerciseError(target, "model", f"{ref.n} joints: closed forms are printed for n <= {MAX_DERIVE_JOINTS}")
    if quantity not in ("fk", "J") and not ex.model.dynamic:
        raise ExerciseError(target, "--quantity", f"{quantity} needs inertial data in the exercise model")
    M = ref.full(quantity).applyfunc(ref.reduced)
    if coefficients:
        if not ref.coefficients:
            raise ExerciseError(target, "--coefficients", "this exercise defines no coefficients")
        M = M.applyfunc(lambda e: rs.regroup_expr(ref.reduced(e), ref.coefficients))
    return M.applyfunc(tidy), ref.n


def is_exercise(target: str) -> bool:
    """True for a bundled exercise name or an exercise file (a TOML file with [model] or [[entries]])."""
    import tomllib
    from pathlib import Path

    from cases.catalog import case_names
    from cases.exercises import exercise_names

    if target in exercise_names():
        return True
    if target in case_names():
        return False
    path = Path(target)
    if path.suffix.lower() != ".toml" or not path.is_file():
        return False
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8")[:256_000])
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError):
        return False
    return "model" in data or "entries" in data
