"""Checking "all solutions of the inverse kinematics" answers (Siciliano 2.12; seed 003,
"Solution of spherical wrist").

The answer lists solutions, each a list of n joint values written in the target's entries
(``r11..r33`` of the desired rotation, for the wrist R_6^3) or, for a numeric target, as
numbers. The check is numeric (angles are compared modulo 2 pi, atan2 branches make a
symbolic comparison pointless):

- targets: ``samples`` random generic configurations q of the exercise's robot (seeded),
  R = rotation of FK(q); configurations where two reference solutions come closer than
  1e-3 rad (singular, e.g. s_5 = 0) are skipped; or the exercise's fixed ``target.R``
  (written with rounded numbers: replaced by the nearest rotation matrix, U V^T of its SVD);
- each solution must *reach* the target: the residual of
  :func:`refmodel.ik.controlled_residual` (the components the structure controls) <= tol;
- together they must *cover* every solution of the reference :func:`refmodel.ik.solve`
  (some solution of the answer equal to it modulo 2 pi within 10 tol rad at every target).

tol is the exercise's ``target.tolerance``: 1e-8 by default (closed forms evaluated in
float64), larger for answers written as rounded numbers (e.g. 1e-3 for 4 decimals).

A wrong solution is compared with the nearest reference solution component by component:
"theta_6: opposite sign", "theta_4: off by pi", "theta_5: given in degrees?"; a solution
whose values are a reference solution in degrees (yours x pi/180 equal to it, modulo 2 pi,
within the matching tolerance, at every target) is named as such: "given in degrees? angles
are in radians".
"""

from __future__ import annotations

import re

import numpy as np
from numpy.typing import NDArray

from cases.exercises import hints
from cases.exercises.context import Context
from cases.exercises.evaluation import numeric_values
from cases.exercises.loading import EntrySpec, ExerciseError
from cases.exercises.parser import Parsed
from cases.exercises.results import CORRECT, NUMERIC, WRONG, EntryResult, Finding
from refmodel.ik import controlled_residual, solve
from refmodel.kinematics import fk

DISTINCT = 1e-3


def _wrap(x: NDArray) -> NDArray:
    return np.remainder(x + np.pi, 2 * np.pi) - np.pi


def _joint_names(ctx: Context) -> list[str]:
    out = []
    for i, link in enumerate(ctx.ref.numeric_robot.links):
        m = re.fullmatch(r"link(\d+)", link.name)
        out.append(f"theta_{m.group(1)}" if m else f"q{i + 1}")
    return out


def _targets(ctx: Context) -> tuple[NDArray, NDArray]:
    """Target poses T (N, 4, 4) and reference solutions (N, k, n)."""
    robot = ctx.ref.numeric_robot
    if ctx.ex.target_rotation is not None:  # rounded numbers: the nearest rotation (SVD projection)
        R = np.array(ctx.ex.target_rotation)
        U, _, Vt = np.linalg.svd(R)
        Rp = U @ Vt
        if np.linalg.det(Rp) < 0 or np.abs(Rp - R).max() > 1e-4:
            raise ExerciseError(str(ctx.ex.path), "target.R", "not a rotation matrix to 1e-4")
        T = np.eye(4)[None].copy()
        T[0, :3, :3] = Rp
        return T, solve(robot, T)
    kept_T, kept_S = [], []
    for _ in range(20):
        q = ctx.rng.uniform(-np.pi, np.pi, (4 * ctx.N, robot.n))
        T = fk(robot, q)
        S = solve(robot, T)
        d = np.abs(_wrap(S[:, :, None, :] - S[:, None, :, :])).max(axis=-1)
        k = S.shape[1]
        d[:, np.arange(k), np.arange(k)] = np.inf
        good = d.min(axis=(1, 2)) > DISTINCT
        kept_T.append(T[good])
        kept_S.append(S[good])
        if sum(len(t) for t in kept_T) >= ctx.N:
            break
    return np.concatenate(kept_T)[: ctx.N], np.concatenate(kept_S)[: ctx.N]


def _rotation_text(T: NDArray) -> str:
    R = T[:3, :3]
    return "R = [" + "; ".join(" ".join(f"{x:.4g}" for x in row) for row in R) + "]"


def _in_degrees(y: NDArray, ref: NDArray, match_tol: float) -> bool:
    """True when the values y are the reference angles ref in degrees: y pi/180 = ref (modulo
    2 pi, within the matching tolerance) at every target, and not already ref in radians."""
    rad = y * (np.pi / 180.0)
    return bool(np.all(np.abs(_wrap(rad - ref)) <= match_tol) and not np.all(np.abs(_wrap(y - ref)) <= match_tol))


def _component_hints(y: NDArray, S_near: NDArray, names: list[str], match_tol: float) -> list[str]:
    """How the solution values y (N, n) differ from the nearest reference solution (N, n):
    per component "opposite sign", "off by pi" or "differs", then pairs of swapped components."""
    n = y.shape[-1]
    parts = []
    for c in range(n):
        yc, rc = y[:, c], S_near[:, c]
        if np.all(np.abs(_wrap(yc - rc)) <= match_tol):
            continue
        if np.all(np.abs(_wrap(yc + rc)) <= match_tol):
            parts.append(f"{names[c]}: opposite sign")
        elif _in_degrees(yc, rc, match_tol):
            parts.append(f"{names[c]}: given in degrees? angles are in radians")
        elif np.all(np.abs(np.abs(_wrap(yc - rc)) - np.pi) <= match_tol):
            parts.append(f"{names[c]}: off by pi")
        else:
            parts.append(f"{names[c]}: differs")
    for c1 in range(n):
        for c2 in range(c1 + 1, n):
            if np.all(np.abs(_wrap(y[:, c1] - S_near[:, c2])) <= match_tol) \
                    and np.all(np.abs(_wrap(y[:, c2] - S_near[:, c1])) <= match_tol):
                parts.append(f"{names[c1]} and {names[c2]} swapped")
    return parts


def _solution_finding(ctx: Context, s: int, y: NDArray, T: NDArray, S_ref: NDArray, names: list[str]) -> Finding:
    """Whether solution ``s`` (values y (N, n) at the targets T) reaches every target; if not,
    how it differs from the nearest reference solution at the worst target."""
    robot = ctx.ref.numeric_robot
    reach_tol = ctx.ex.target_tolerance
    match_tol = 10 * reach_tol
    k = S_ref.shape[1]
    with np.errstate(all="ignore"):
        res = np.where(np.all(np.isfinite(y), axis=-1), controlled_residual(robot, np.nan_to_num(y), T), np.inf)
    where = f"solution {s + 1}"
    if np.all(res <= reach_tol):
        return Finding(where, True, NUMERIC, "reaches every target")
    j = int(np.argmax(res))
    degrees = [r for r in range(k) if _in_degrees(y, S_ref[:, r], match_tol)]
    gap = np.abs(_wrap(S_ref[j] - y[j]))  # (k, n)
    near = degrees[0] if degrees else int(min(range(k), key=lambda r: (-(gap[r] <= match_tol).sum(), gap[r].max())))
    parts = _component_hints(y, S_ref[:, near], names, match_tol)
    values = ", ".join(hints.number(float(v)) for v in y[j])
    refv = ", ".join(hints.number(float(v)) for v in S_ref[j, near])
    if degrees:
        msg = (f"does not reach the target: given in degrees? angles are in radians (yours x pi/180 is "
               f"reference solution {near + 1})")
    else:
        msg = "does not reach the target" + (f" (compared with reference solution {near + 1}: " + "; ".join(parts)
                                             + ")" if parts else "")
    res_text = "not a real number" if not np.isfinite(res[j]) else f"residual {hints.number(res[j])}"
    Tt = T.copy()
    Tt[:, :3, :3] = np.swapaxes(T[:, :3, :3], -1, -2)
    with np.errstate(all="ignore"):
        if np.all(controlled_residual(robot, np.nan_to_num(y), Tt) <= reach_tol):
            msg += "; it reaches R^T instead of R (rows and columns of R mixed up)"
    return Finding(where, False, NUMERIC, msg,
                   f"at {_rotation_text(T[j])}: yours ({values}), reference ({refv}), {res_text}")


def _coverage_finding(Y: NDArray, T: NDArray, S_ref: NDArray, match_tol: float) -> Finding:
    """Whether the solutions Y (m, N, n) cover every reference solution S_ref (N, k, n) at every target."""
    k = S_ref.shape[1]
    d = np.abs(_wrap(Y[:, :, None, :] - S_ref[None, :, :, :])).max(axis=-1)  # (m, N, k)
    covered = (d <= match_tol).any(axis=0)  # (N, k)
    if covered.all():
        return Finding("all solutions", True, NUMERIC, f"the {k} reference solutions are all given")
    j, r = (int(x) for x in np.argwhere(~covered)[0])
    refv = ", ".join(hints.number(float(v)) for v in S_ref[j, r])
    return Finding("all solutions", False, NUMERIC,
                   f"missing a reference solution ({int(covered[j].sum())} of {k} given)",
                   f"at {_rotation_text(T[j])}: the solution ({refv}) is not among yours")


def check_ik(ctx: Context, spec: EntrySpec, sols: list[list[Parsed]]) -> EntryResult:
    """All-solutions IK entry (see the module docstring)."""
    match_tol = 10 * ctx.ex.target_tolerance
    T, S_ref = _targets(ctx)
    N = S_ref.shape[0]
    env = {f"r{i + 1}{j + 1}": T[:, i, j] for i in range(3) for j in range(3)}
    full = ctx.with_definitions(env | {name: np.zeros(N) for name in ctx.ex.model.parameters})
    Y = np.stack([np.stack([numeric_values(p.node, full, N) for p in sol], axis=-1) for sol in sols])  # (m, N, n)
    names = _joint_names(ctx)
    findings = [_solution_finding(ctx, s, y, T, S_ref, names) for s, y in enumerate(Y)]
    findings.append(_coverage_finding(Y, T, S_ref, match_tol))
    notes = []
    if len(sols) != spec.count:
        notes.append(f"{len(sols)} solutions given, {spec.count} expected")
    for a in range(len(sols)):
        for b in range(a + 1, len(sols)):
            if np.all(np.abs(_wrap(Y[a] - Y[b])) <= match_tol):
                notes.append(f"solutions {a + 1} and {b + 1} coincide")
    notes.append(f"{N} target{'s' if N > 1 else ''} checked")
    ok = all(f.ok for f in findings) and len(sols) == spec.count
    return EntryResult(spec.key, spec.title, spec.kind, CORRECT if ok else WRONG, NUMERIC, findings, notes)
