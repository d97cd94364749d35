"""Printing reference closed forms (robocheck exercise derive).

:func:`derive` gives B(q), C(q, qd), g(q), T, U, the geometric Jacobian J(q) or the pose
T_e^b(q) of a small robot (at most :data:`MAX_DERIVE_JOINTS` joints) in closed form:

- for a bundled robot or a robot file (numbers): the chain of
  :func:`refmodel.kinematics.chain_poses` on symbols, J with columns
  [z_{i-1} x (p_e - p_{i-1}); z_{i-1}] (revolute) or [z_{i-1}; 0] (prismatic), Siciliano 3.1,
  and :func:`refmodel.symbolic.dynamic_model`; coefficients below 1e-12 of the largest
  (float rounding) are dropped from the trigonometric canonical form;
- for an exercise (symbols): the closed forms of :class:`~cases.exercises.reference.Reference`,
  optionally rewritten in the exercise's dynamic coefficients (e.g. De Luca's a_1..a_5).

Every element is tidied for reading (:func:`cases.exercises.hints.tidy`).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sp

from cases.catalog import case_names, resolve_robot
from cases.exercises.hints import tidy
from cases.exercises.loading import MAX_DYNAMICS_JOINTS, MAX_FILE_BYTES, ExerciseError, exercise_names, load_exercise
from cases.exercises.reference import Reference, geometric_jacobian
from cases.exercises.trig_canonical import canonical, canonical_expr
from refmodel import symbolic as rs
from refmodel.file_reading import brief
from refmodel.robot import Robot

MAX_DERIVE_JOINTS = MAX_DYNAMICS_JOINTS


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
        try:
            M = M.applyfunc(lambda e: rs.regroup_expr(ref.reduced(e), ref.coefficients))
        except (ValueError, sp.PolynomialError) as err:
            raise ExerciseError(target, "--coefficients", f"{quantity} is not a combination of the exercise's "
                                f"coefficients ({', '.join(map(str, ref.coefficients))}): {brief(err, 160)}") from None
    return M.applyfunc(tidy), ref.n


def is_exercise(target: str) -> bool:
    """True for a bundled exercise name or an exercise file (a TOML file with [model] or [[entries]])."""
    if target in exercise_names():
        return True
    if target in case_names():
        return False
    path = Path(target)
    if path.suffix.lower() != ".toml" or not path.is_file():
        return False
    try:
        with open(path, "rb") as fh:  # a peek: the loader reports what is wrong with the file
            data = tomllib.loads(fh.read(MAX_FILE_BYTES).decode("utf-8-sig"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError):
        return False
    return "model" in data or "entries" in data
