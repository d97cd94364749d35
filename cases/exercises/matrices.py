"""Checking matrix, DH-table and factorisation entries, expression by expression.

Every expression of the answer is compared with the reference closed form of
:mod:`cases.exercises.reference` in two ways:

- **symbolically** where SymPy can decide: for trigonometric polynomials (almost every
  textbook closed form) the difference is put in the canonical form of
  :mod:`cases.exercises.trig_canonical`, which is empty exactly when the two agree
  identically; outside that class ``sympy.simplify`` is tried under a time budget, which
  can prove agreement only ("numeric only" when it cannot);
- **numerically** at the random samples of :class:`~cases.exercises.context.Context`.
  Agreement means |yours - reference| <= 1e-9 (1 + max |reference|) at every sample:
  rounding of float64 evaluation of these expressions is of order 1e-15 relative, a real
  mistake of order 1e-1.

A symbolic decision is final; otherwise the numeric verdict stands. A wrong expression
comes with a counterexample (the sample with the largest difference: both values and the
names the element depends on -- those of the reference element's canonical form, in the
answer's vocabulary a_1..a_5 when the answer uses it, and those the answer's element uses,
through its definitions) and, where one applies, a hint of :mod:`cases.exercises.hints`.

- matrix entries (fk, J, B, C, g, ...): element by element, then whole-matrix hints
  (transposed, swapped rows, R^T in a pose, a C that factorises c but is not Christoffel's);
- DH tables: row by row through A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (Siciliano
  2.8, seed 003 "Denavit-Hartenberg"), a row being right when its A_i is; an alpha (or a
  constant offset of theta) equal to the reference's in degrees, 90 for pi/2, is named so;
- factorisations S(q, qd) of the velocity terms (De Luca Q4, seed 000; Siciliano 7.3):
  S qd = c(q, qd), and B-dot - 2S skew-symmetric or not as the entry asks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import partial
from typing import Any

import numpy as np
import sympy as sp
from numpy.typing import NDArray

from cases.exercises import hints
from cases.exercises.context import Context
from cases.exercises.evaluation import to_sympy
from cases.exercises.hints import tidy
from cases.exercises.loading import EntrySpec
from cases.exercises.parser import Call, Node, Parsed, Prod, Sum
from cases.exercises.reference import dh_matrix
from cases.exercises.results import CORRECT, NUMERIC, SYMBOLIC, WRONG, EntryResult, Finding, method_of
from cases.exercises.trig_canonical import canonical, canonical_expr, simplify_is_zero
from refmodel.symbolic import regroup_expr

REL_TOL = 1e-9
SIMPLIFY_SECONDS = 2.0
#: symbolic hints are looked for only when yours - reference has at most this many terms
HINT_TERMS = 200


def _decide(diff: sp.Expr, qs: Sequence[sp.Symbol], numerically_equal: bool) -> tuple[bool | None, Any]:
    """(True / False / None, canonical form or None) for diff == 0."""
    form = canonical(diff, qs)
    if form is not None:
        return (not form), form
    if numerically_equal and simplify_is_zero(diff, SIMPLIFY_SECONDS):
        return True, None
    return None, None


def _in_vocabulary(ctx: Context, expr: sp.Expr, used_coefficients: bool, spec: EntrySpec) -> sp.Expr:
    """``expr`` written in the coefficients when the answer uses them (physical space)."""
    if spec.space == "physical" and used_coefficients and ctx.ref.coefficients:
        try:
            return regroup_expr(ctx.ref.reduced(expr), ctx.ref.coefficients)
        except (ValueError, sp.PolynomialError):  # not a polynomial combination of the coefficients
            return expr
    return expr


def _depends_on(ctx: Context, spec: EntrySpec, p: Parsed, ref: sp.Expr) -> set[str]:
    """The names a wrong element depends on, for its counterexample: those of the reference
    element (in the answer's vocabulary: a1, a2 when the answer uses the coefficients, see
    :meth:`Context.depends_on`) and those the answer's element uses, through its definitions."""
    yours = ctx.names_of(p.node)
    uses_coef = spec.space == "physical" and bool(yours & {str(c) for c in ctx.ref.coefficients})
    ref_v = ctx.symbolic(lambda: _in_vocabulary(ctx, ref, True, spec), ref) if uses_coef else ref
    return ctx.depends_on(ref_v) | yours


def _form_terms(form: dict[tuple[int, ...], sp.Expr]) -> int:
    """Terms of a canonical form, its coefficients counted term by term (numerator and,
    when it is a sum, denominator)."""
    total = 0
    for c in form.values():
        num, den = sp.fraction(c)
        d = len(sp.Add.make_args(den))
        total += len(sp.Add.make_args(num)) + (d if d > 1 else 0)
    return total


def _has_sum_denominator(form: dict[tuple[int, ...], sp.Expr]) -> bool:
    """True when a coefficient is a rational function with a sum in the denominator (the
    term hints are about polynomials; expanding such a difference is slow)."""
    return any(len(sp.Add.make_args(sp.fraction(c)[1])) > 1 for c in form.values())


def _symbolic_hint(ctx: Context, spec: EntrySpec, p: Parsed, yours: sp.Expr, ref: sp.Expr,
                   form: dict[tuple[int, ...], sp.Expr]) -> str:
    """"missing term t", "extra term t", ... from the canonical form of yours - reference."""
    uses_coef = bool(to_sympy(p.node, ctx.table).free_symbols & set(ctx.ref.coefficients))
    d = tidy(_in_vocabulary(ctx, canonical_expr(form, ctx.qs), uses_coef, spec))
    return hints.term_hint(d, tidy(_in_vocabulary(ctx, ref, uses_coef, spec)),
                           tidy(_in_vocabulary(ctx, yours, uses_coef, spec)), ctx.qs) or ""


def compare(ctx: Context, spec: EntrySpec, where: str, p: Parsed, ref: sp.Expr, y: NDArray, r: NDArray,
            tol: float, env: Mapping[str, NDArray]) -> Finding:
    """One expression against the reference: verdict, method, hint and counterexample.

    The symbolic decision and hints are skipped (numeric verdict, with a note) for an
    expression over the symbolic budget of :mod:`cases.exercises.budget`, or once the
    answer's CPU budget is spent."""
    bad = ~(np.abs(y - r) <= tol)
    numeric_why = ctx.numeric_only([p.node], spec)
    decided: bool | None = None
    form: dict[tuple[int, ...], sp.Expr] | None = None
    yours: sp.Expr | None = None
    if not numeric_why:
        yours = ctx.student(p, spec)
        diff = yours - ref
        none: tuple[bool | None, Any] = (None, None)
        decided, form = ctx.symbolic(partial(_decide, diff, ctx.qs, not bad.any()), none)
        numeric_why = ctx.budget_note() if decided is None else ""
    ok = decided if decided is not None else not bad.any()
    method = SYMBOLIC if decided is not None else NUMERIC
    if ok:
        note = numeric_why if decided is None else "" if not bad.any() else \
            "agrees symbolically; not finite at some samples"
        return Finding(where, True, method, note)
    message = ""
    if yours is not None and yours.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
        message = f"undefined: it simplifies to {_short(hints.show(yours, ctx.qs))} (a division by zero?)"
    elif np.any(np.isnan(y)):
        message = "not a real number at some samples (e.g. sqrt of a negative)"
    elif np.any(np.isinf(y)):
        message = "infinite at some samples (a division by zero, or a number beyond the float range)"
    else:
        message = hints.factor_hint(y, r, tol) or ""
    if not message and form is not None and yours is not None and len(form) <= 3 * hints.MAX_HINT_TERMS \
            and _form_terms(form) <= HINT_TERMS and not _has_sum_denominator(form):
        f_yours, f_form = yours, form
        message = ctx.symbolic(lambda: _symbolic_hint(ctx, spec, p, f_yours, ref, f_form), "")
    if not message and form is not None:
        products = f"{len(form)} distinct products" if len(form) != 1 else "1 product"
        message = (f"differs: yours - reference has {_form_terms(form)} terms in {products} of s_i, c_i "
                   "(too long to show)")
    if not message and numeric_why:
        message = f"differs ({numeric_why})"
    if bad.any():
        j = int(np.nanargmax(np.where(np.isfinite(y), np.abs(y - r), np.inf)))
        names = sorted(_depends_on(ctx, spec, p, ref))
        cex = f"at {ctx.sample_text(env, j, names)}: yours {hints.number(y[j])}, reference {hints.number(r[j])}"
    else:
        assert yours is not None  # decided False symbolically
        cex = f"the difference is below the numeric tolerance at every sample; it is {hints.show(yours - ref, ctx.qs)}"
    return Finding(where, False, method, message, cex)


def _idx(i: int, j: int, shape: tuple[int, int]) -> str:
    if shape == (1, 1):
        return ""
    return f"[{i + 1}]" if shape[1] == 1 else f"[{i + 1},{j + 1}]"


# --------------------------------------------------------------------------- entry kinds


def check_matrix(ctx: Context, spec: EntrySpec, value: list[list[Parsed]]) -> EntryResult:
    """A matrix, vector or scalar entry (fk, J, B, C, g, ...) element by element."""
    R = ctx.ref.matrix(spec)
    env = ctx.env(spec)
    r, c = spec.shape
    Rv = np.stack([np.stack([ctx.values(R[i, j], env) for j in range(c)]) for i in range(r)])
    Yv = np.stack([np.stack([ctx.yours(value[i][j], env) for j in range(c)]) for i in range(r)])
    tol = REL_TOL * (1.0 + float(np.max(np.abs(Rv))))
    findings = [compare(ctx, spec, f"{spec.key}{_idx(i, j, spec.shape)}", value[i][j], R[i, j], Yv[i, j], Rv[i, j],
                        tol, env) for i in range(r) for j in range(c)]
    ok = np.array([f.ok for f in findings]).reshape(r, c)
    res = EntryResult(spec.key, spec.title, spec.kind, CORRECT if ok.all() else WRONG, method_of(findings), findings)
    h = hints.matrix_hint(Yv, Rv, ok, tol)
    if h:
        res.notes.append(h)
    if not ok.all() and spec.quantity == "fk" and (r, c) == (4, 4) and bool(ok[:3, 3].all()) \
            and np.all(np.abs(Yv[:3, :3] - np.swapaxes(Rv[:3, :3], 0, 1)) <= tol):
        res.notes.append("the rotation part is transposed (R^T in place of R)")
    if not ok.all() and spec.quantity == "C" and (r, c) == (ctx.ref.n, ctx.ref.n):
        cv = ctx.ref.to_space(ctx.ref.full("c"), spec)
        qd = np.stack([env[f"qd{k + 1}"] for k in range(c)])
        Sqd = np.einsum("ijn,jn->in", Yv, qd)
        cref = np.stack([ctx.values(cv[i, 0], env) for i in range(r)])
        if np.all(np.abs(Sqd - cref) <= tol):
            res.notes.append("your matrix satisfies S qd = c(q, qd): a valid factorisation of the velocity terms, "
                             "but not the one of the Christoffel symbols")
    return res


def _dh_numeric(a: NDArray, al: NDArray, d: NDArray, th: NDArray) -> NDArray:
    """A = Rz(theta) Tz(d) Tx(a) Rx(alpha), shape (4, 4, N)."""
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [z, sa, ca, d], [z, z, z, o]])


def _wrapped(x: NDArray) -> NDArray:
    return np.abs(np.remainder(x + np.pi, 2 * np.pi) - np.pi)


def _in_degrees(yours: NDArray, ref: NDArray) -> bool:
    """True when an angle (alpha, or theta's offset from q_i) of the answer is the reference's
    in degrees: yours = ref 180/pi at every sample (90 for pi/2, -90, 180 for pi), ref != 0."""
    deg = ref * (180.0 / np.pi)
    return bool(np.all(np.isfinite(yours)) and np.any(np.abs(ref) > 1e-6)
                and np.all(np.abs(yours - deg) <= 1e-9 * (1.0 + np.abs(deg))))


def _dh_item(row: list[Parsed]) -> Node:
    """A tree as large as the largest elements of A = Rz(theta) Tz(d) Tx(a) Rx(alpha), for the
    size estimate of a DH row: a cos(theta) + cos(theta) sin(alpha) + d."""
    a, alpha, d, theta = (p.node for p in row)
    ct, sa = Call("cos", (theta,)), Call("sin", (alpha,))
    return Sum(((1, Prod(((1, a), (1, ct)))), (1, Prod(((1, ct), (1, sa)))), (1, d)))


def _canonical_all(exprs: Sequence[sp.Expr], qs: Sequence[sp.Symbol]) -> list[Any]:
    return [canonical(e, qs) for e in exprs]


def _short(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[:limit] + "..."


def check_dh(ctx: Context, spec: EntrySpec, rows: list[list[Parsed]]) -> EntryResult:
    """A DH table (a, alpha, d, theta per row, joint variable included) row by row through
    A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha); a row is right when its A_i is."""
    env = ctx.env(spec)
    names = ("a", "alpha", "d", "theta")
    findings = []
    for i, (ref_row, row) in enumerate(zip(ctx.ref.dh_rows(), rows)):
        pv = [ctx.yours(p, env) for p in row]
        rv = [ctx.values(x, env) for x in ref_row]
        Av, Rv = _dh_numeric(*pv), _dh_numeric(*rv)
        tol = REL_TOL * (1.0 + float(np.max(np.abs(Rv))))
        bad = ~(np.abs(Av - Rv) <= tol)
        numeric_why = ctx.numeric_only([_dh_item(row)], spec)
        decided: bool | None = None
        if not numeric_why:
            A_ref = dh_matrix(*ref_row)
            A_you = dh_matrix(*(ctx.student(p, spec) for p in row))
            diffs_sym = [A_you[a, b] - A_ref[a, b] for a in range(3) for b in range(4)]
            forms = ctx.symbolic(partial(_canonical_all, diffs_sym, ctx.qs), None)
            decided = None if forms is None or any(f is None for f in forms) else not any(forms)
            numeric_why = ctx.budget_note() if forms is None else ""
        ok = decided if decided is not None else not bad.any()
        method = SYMBOLIC if decided is not None else NUMERIC
        if ok:
            findings.append(Finding(f"row {i + 1}", True, method, numeric_why))
            continue
        diffs = []
        if np.all(np.abs(pv[0] - rv[2]) <= tol) and np.all(np.abs(pv[2] - rv[0]) <= tol) \
                and not np.all(np.abs(rv[0] - rv[2]) <= tol):
            diffs.append("a and d swapped")
        joint = env[f"q{i + 1}"] if ctx.kinds[i] == "revolute" else np.zeros_like(pv[3])
        for k, name in enumerate(names):
            delta = _wrapped(pv[k] - rv[k]) if name in ("alpha", "theta") else np.abs(pv[k] - rv[k])
            if np.any(delta > tol):
                yours = _short(hints.show(ctx.student(row[k], spec), ctx.qs))
                expected = hints.show(ref_row[k], ctx.qs)
                offset = joint if name == "theta" else 0.0
                if name in ("alpha", "theta") and _in_degrees(pv[k] - offset, rv[k] - offset):
                    diffs.append(f"{name} is {yours}: in degrees? {name} is in radians ({expected})")
                else:
                    diffs.append(f"{name} is {yours}, expected {expected}")
        if numeric_why:
            diffs.append(numeric_why)
        j = int(np.argmax(np.max(np.abs(Av - Rv), axis=(0, 1))))
        used = sorted(set().union(*(ctx.depends_on(x) for x in ref_row), *(ctx.names_of(p.node) for p in row)))
        gap = hints.number(float(np.max(np.abs(Av - Rv)[..., j])))
        cex = f"A_{i + 1} differs by {gap} at {ctx.sample_text(env, j, used)}"
        findings.append(Finding(f"row {i + 1}", False, method, "; ".join(diffs), cex))
    verdict = CORRECT if all(f.ok for f in findings) else WRONG
    return EntryResult(spec.key, spec.title, spec.kind, verdict, method_of(findings), findings)


def check_factorisation(ctx: Context, spec: EntrySpec, value: list[list[Parsed]]) -> EntryResult:
    """A factorisation S(q, qd) of the velocity terms (De Luca Q4): S qd = c(q, qd) always,
    and B-dot - 2S skew-symmetric (``skew = true``) or not (``skew = false``)."""
    n = ctx.ref.n
    env = ctx.env(spec)
    S_you = sp.Matrix(n, n, lambda i, j: ctx.student(value[i][j], spec))
    c_ref = ctx.ref.to_space(ctx.ref.full("c"), spec)
    Bdot = ctx.ref.to_space(ctx.ref.inertia_dot(), spec)
    Sv = np.stack([np.stack([ctx.yours(value[i][j], env) for j in range(n)]) for i in range(n)])
    qd = np.stack([env[f"qd{k + 1}"] for k in range(n)])
    cv = np.stack([ctx.values(c_ref[i, 0], env) for i in range(n)])
    Bdv = np.stack([np.stack([ctx.values(Bdot[i, j], env) for j in range(n)]) for i in range(n)])
    tol = REL_TOL * (1.0 + float(np.max(np.abs(Bdv))) + float(np.max(np.abs(cv))))
    findings = []

    def row_names(i: int) -> set[str]:  # (S qd)[i] = sum_j S_ij qd_j
        return set().union(*(ctx.names_of(p.node) | ({f"qd{j + 1}"} if p.value != 0 else set())
                             for j, p in enumerate(value[i])))
    # the symbolic decisions (canonical forms of S qd - c and N + N^T), within the budget
    numeric_why = ctx.numeric_only([p.node for row in value for p in row], spec)
    fs: list[Any] | None = None
    fn: list[Any] | None = None
    if not numeric_why:
        Sqd = S_you * ctx.ref.qd
        N = Bdot - 2 * S_you
        fs = ctx.symbolic(partial(_canonical_all, [Sqd[i] - c_ref[i, 0] for i in range(n)], ctx.qs), None)
        fn = ctx.symbolic(partial(_canonical_all, [N[i, j] + N[j, i] for i in range(n) for j in range(i, n)],
                                  ctx.qs), None)
        numeric_why = ctx.budget_note() if fs is None or fn is None else ""
    # 1. S qd = c
    res = np.einsum("ijn,jn->in", Sv, qd) - cv
    decided = None if fs is None or any(f is None for f in fs) else not any(fs)
    ok1 = decided if decided is not None else bool(np.all(np.abs(res) <= tol))
    m1 = SYMBOLIC if decided is not None else NUMERIC
    note1 = numeric_why if decided is None else ""
    if ok1:
        findings.append(Finding("S qd = c(q, qd)", True, m1, note1))
    else:
        i, j = (int(x) for x in np.unravel_index(int(np.nanargmax(np.abs(res))), res.shape))
        names = sorted(row_names(i) | ctx.depends_on(c_ref[i, 0]))
        findings.append(Finding("S qd = c(q, qd)", False, m1, f"(S qd)[{i + 1}] differs from c[{i + 1}]"
                                + (f" ({note1})" if note1 else ""),
                                f"at {ctx.sample_text(env, j, names)}: (S qd)[{i + 1}] = "
                                f"{hints.number(res[i, j] + cv[i, j])}, c[{i + 1}] = {hints.number(cv[i, j])}"))
    # 2. N = B-dot - 2 S skew-symmetric?
    Nv = Bdv - 2 * Sv
    sym = Nv + np.swapaxes(Nv, 0, 1)
    decided = None if fn is None or any(f is None for f in fn) else not any(fn)
    skew = decided if decided is not None else bool(np.all(np.abs(sym) <= tol))
    m2 = SYMBOLIC if decided is not None else NUMERIC
    note2 = numeric_why if decided is None else ""
    want = bool(spec.skew)
    where = "B-dot - 2S skew-symmetric" if want else "B-dot - 2S not skew-symmetric"
    if skew == want:
        findings.append(Finding(where, True, m2, note2))
    elif want:
        i, j, k = (int(x) for x in np.unravel_index(int(np.argmax(np.abs(sym))), sym.shape))
        names = sorted(ctx.names_of(value[i][j].node) | ctx.names_of(value[j][i].node) | ctx.depends_on(Bdot[i, j])
                       | ctx.depends_on(Bdot[j, i]))
        what = (f"N[{i + 1},{i + 1}] = {hints.number(sym[i, j, k] / 2)} (not 0)" if i == j else
                f"N[{i + 1},{j + 1}] + N[{j + 1},{i + 1}] = {hints.number(sym[i, j, k])}")
        findings.append(Finding(where, False, m2, "N = B-dot - 2S is not skew-symmetric"
                                + (f" ({note2})" if note2 else ""),
                                f"at {ctx.sample_text(env, k, names)}: {what}"))
    else:
        findings.append(Finding(where, False, m2, "N = B-dot - 2S is skew-symmetric: this factorisation does "
                                "satisfy the property (the entry asks for one that does not)",
                                "N + N^T = 0 identically" if decided is not None else
                                "N + N^T is below the numeric tolerance at every sample"))
    verdict = CORRECT if all(f.ok for f in findings) else WRONG
    return EntryResult(spec.key, spec.title, spec.kind, verdict, method_of(findings), findings)
