"""Checking conditions on the parameters: De Luca's questions Q1..Q3 (seed 000, "Dynamic
model of a 2R robot").

``check = "vanish"`` (Q1: when is a_2 = 0 possible? Q2: a_4 = a_5 = 0?). The answer is a
condition on the physical parameters, alternatives joined by ``or``, each a conjunction
of relations. In each alternative the equations are solved one by one for a parameter in
which they are linear (``d2 = 0``, ``m1 d1 + m2 l1 = 0`` -> d1 = -m2 l1 / m1; a bare
name on the left is solved for first, then real-valued parameters before positive ones),
the inequalities are kept as side conditions. Sufficiency is decided first:

- **insufficient** if a target (e.g. a_2 = m_2 l_1 d_2) does not vanish after the
  substitution (canonical form, :mod:`cases.exercises.trig_canonical`, and numerically at
  the admissible samples, or at all samples when none is admissible): ``l2 = 0`` does not
  make a_2 vanish, a_2 does not depend on l_2, whatever l_2 > 0 says; a counterexample
  shows parameter values satisfying the alternative with a target != 0;
- **degenerate** if it is sufficient but no admissible parameter values satisfy it: a
  solved parameter leaves its declared domain at every sample (``m2 = 0`` with m_2 > 0
  declared: a link without mass; ``l1 = 0``: no first link; ``g0 = 0``: no gravity) or the
  inequalities never hold;
- **valid** otherwise.

Decision (documented choice): the entry is correct when at least one alternative is valid
and none is insufficient; degenerate alternatives are reported as notes. An answer made of
degenerate alternatives only is wrong: the question asks when the coefficient vanishes
for a real arm.

Necessity is reported in a note, apart from the verdict: the points where every target
vanishes are parametrised (one irreducible factor of each target set to 0, factors that are
a positive parameter left out: a_2 = 0 exactly where d_2 = 0), sampled within the declared
domains, and the condition must hold at each ("necessary as well", or "not necessary: a2 = 0
also at ..." with such a point).

``check = "positive_definite"`` / ``"diagonal_positive"`` (Q3). The answer is a condition
on the dynamic coefficients (e.g. ``a3 > 0 and a1*a3 - a3^2 - a2^2 > 0``); the truth is
min over q of the smallest eigenvalue of B(q) (resp. of the diagonal elements b_ii(q)) > 0,
computed from the reference B on a grid of q (361 points, one per degree, for the joint
variable B depends on, q = 0 and pi included; 4000 random points if it depends on more).
Coefficient values are drawn in the entry's ``box`` (2000 uniform samples, plus 900 within
about 4e-3, 2e-5 and 6e-8 of the true boundary, found by bisection between samples of
different truth). ``require = "equivalent"``: the condition must hold exactly
where B is positive definite for all q; ``"sufficient"``: it must imply it, and hold at some
sample (a condition that never holds is degenerate, as above). Samples within 1e-9 of either
boundary are skipped. This check is numeric only: implications between
polynomial inequalities are not decided symbolically here.
"""

from __future__ import annotations

import itertools
import math
from functools import partial

import numpy as np
import sympy as sp
from numpy.typing import NDArray

from cases.exercises import hints
from cases.exercises.context import Context
from cases.exercises.evaluation import numeric_values, to_sympy
from cases.exercises.loading import EntrySpec
from cases.exercises.parser import Condition, Parsed, Relation, Size, Sum, Sym, free_names, relations
from cases.exercises.results import CORRECT, NUMERIC, SYMBOLIC, WRONG, EntryResult, Finding, method_of
from cases.exercises.trig_canonical import canonical

ADMISSIBLE_SAMPLES = 400
BOX_SAMPLES = 2000
BOUNDARY_PAIRS = 150
GRID = 361
MARGIN = 1e-9


def _text(ctx: Context, branch: tuple[Relation, ...]) -> str:
    def one(r: Relation) -> str:
        lhs, rhs = (hints.show(to_sympy(x, ctx.table), ctx.qs) for x in (r.lhs, r.rhs))
        return f"{lhs} {r.op} {rhs}"

    text = " and ".join(one(r) for r in branch)
    return text if len(text) <= 300 else text[:300] + "..."


_DOMAIN_TEXT = {"positive": "> 0 (declared positive)", "nonnegative": ">= 0 (declared nonnegative)",
                "real": "(real)"}


def _domain_ok(dom: str, v: NDArray) -> NDArray:
    with np.errstate(invalid="ignore"):
        if dom == "positive":
            return np.isfinite(v) & (v > 0)
        if dom == "nonnegative":
            return np.isfinite(v) & (v >= 0)
        return np.isfinite(v)


_ORDER = {"real": 0, "nonnegative": 1, "positive": 2}


def _eliminate(ctx: Context, expr: sp.Expr, sub: dict[sp.Symbol, sp.Expr],
               first: sp.Symbol | None = None) -> dict[sp.Symbol, sp.Expr] | None:
    """``sub`` extended by the solution of expr = 0 for a parameter it is linear in (``first``,
    then real-valued parameters before positive ones), earlier solutions rewritten; ``sub``
    itself when expr = 0 already holds under it; None when no parameter can be solved for."""
    params = ctx.ex.model.parameters
    num = sp.expand(sp.numer(sp.together(expr.xreplace(sub))))
    if num == 0:
        return sub
    cands = sorted((x for x in num.free_symbols if x.name in params), key=lambda x: (_ORDER[params[x.name]], x.name))
    if first is not None:
        cands = [first] + [x for x in cands if x != first]
    for x in cands:
        try:
            poly = sp.Poly(num, x)
        except sp.PolynomialError:
            continue
        if poly.degree() != 1:
            continue
        a, b = poly.all_coeffs()
        if sp.expand(a) == 0:
            continue
        val = sp.cancel(-b / a)
        out = {k: sp.cancel(v.xreplace({x: val})) for k, v in sub.items()}
        out[x] = val
        return out
    return None


def _solve(ctx: Context, branch: tuple[Relation, ...]) -> tuple[dict[sp.Symbol, sp.Expr], str]:
    """Substitutions from the equations of a branch, or an explanation why not."""
    params = ctx.ex.model.parameters
    sub: dict[sp.Symbol, sp.Expr] = {}
    for rel in branch:
        if rel.op != "=":
            continue
        named = ctx.ref.symbols.get(rel.lhs.name) if isinstance(rel.lhs, Sym) and rel.lhs.name in params else None
        first = named if isinstance(named, sp.Symbol) else None
        out = _eliminate(ctx, to_sympy(rel.lhs, ctx.table) - to_sympy(rel.rhs, ctx.table), sub, first)
        if out is None:
            return sub, (f"cannot use the equation '{_text(ctx, (rel,))}': write it solved for one parameter "
                         "(e.g. d2 = 0)")
        sub = out
    return sub, ""


def _set_parameters(ctx: Context, env: dict[str, NDArray], sub: dict[sp.Symbol, sp.Expr]) -> None:
    """The solved parameters put into the samples ``env`` (in place) and the exercise's
    coefficients recomputed from them (a2 = m2 l1 d2 after d2 = 0)."""
    N = len(next(iter(env.values())))
    for x, val in sub.items():
        env[x.name] = ctx.values(val, env)
    for name, p in ctx.ex.model.coefficients.items():
        env[name] = numeric_values(p.node, env, N)


def _in_domains(ctx: Context, env: dict[str, NDArray], sub: dict[sp.Symbol, sp.Expr]) -> tuple[NDArray, str]:
    """Samples where every solved parameter is in its declared domain, and the first solved
    parameter that leaves its domain at every sample ("m2 = 0 contradicts m2 > 0 ...")."""
    params = ctx.ex.model.parameters
    adm = np.ones(len(next(iter(env.values()))), dtype=bool)
    why = ""
    for x, val in sub.items():
        ok = _domain_ok(params[x.name], env[x.name])
        if not ok.any() and not why:
            why = f"{x.name} = {hints.show(val, ctx.qs)} contradicts {x.name} {_DOMAIN_TEXT[params[x.name]]}"
        adm &= ok
    return adm, why


def _admissible(ctx: Context, branch: tuple[Relation, ...],
                sub: dict[sp.Symbol, sp.Expr]) -> tuple[dict[str, NDArray], NDArray, str]:
    """Samples with the solved parameters substituted, which of them are admissible (each
    parameter in its declared domain, the branch's inequalities true), and, when a solved
    parameter leaves its domain at every sample, the first such contradiction."""
    env = ctx.draw(ADMISSIBLE_SAMPLES)
    _set_parameters(ctx, env, sub)
    adm, why = _in_domains(ctx, env, sub)
    full = ctx.with_definitions(env)
    for rel in branch:
        if rel.op == "=":
            continue
        d = numeric_values(rel.lhs, full, ADMISSIBLE_SAMPLES) - numeric_values(rel.rhs, full, ADMISSIBLE_SAMPLES)
        adm &= {"<": d < 0, "<=": d <= 0, ">": d > 0, ">=": d >= 0}[rel.op]
    return env, adm, why


def _first_nonzero_target(ctx: Context, targets: list[sp.Expr], sub: dict[sp.Symbol, sp.Expr],
                          env: dict[str, NDArray], mask: NDArray) -> tuple[bool, int | None, NDArray]:
    """(every target decided symbolically, the index of the first target that ``sub`` leaves
    nonzero or None, that target's values at the samples)."""
    decided, bad, bad_vals = True, None, np.zeros(0)
    for k, t in enumerate(targets):
        e = t.xreplace(sub)
        form = ctx.symbolic(partial(canonical, e, ctx.qs), None)
        vals = ctx.values(e, env)
        scale = 1.0 + float(np.max(np.abs(ctx.values(t, ctx.env_phys))))
        num_bad = mask & ~(np.abs(vals) <= 1e-9 * scale)
        zero = (not form) if form is not None else not num_bad.any()
        decided = decided and form is not None
        if not zero and bad is None:
            bad, bad_vals = k, vals
    return decided, bad, bad_vals


def _target_why(ctx: Context, spec: EntrySpec, k: int, sub: dict[sp.Symbol, sp.Expr]) -> str:
    """' (a2 = m2 l1 d2, which does not depend on l2)' for a coefficient target."""
    t = to_sympy(spec.targets[k].node, ctx.ref.symbols)
    if t not in ctx.ref.coefficients:
        return ""
    definition = ctx.ref.coefficients[t]
    free = {x.name for x in definition.free_symbols}
    unused = [x.name for x in sub if x.name not in free]
    tail = f", which does not depend on {', '.join(unused)}" if unused and len(unused) == len(sub) else ""
    return f" ({_target_text(ctx, spec.targets[k])} = {hints.show(definition, ctx.qs)}{tail})"


def _vanish(ctx: Context, spec: EntrySpec, cond: Condition) -> EntryResult:
    """``check = "vanish"``: each alternative valid, degenerate or insufficient (module docstring);
    a note says whether the condition is also necessary (:func:`_necessity`)."""
    targets = [ctx.ref.physical(ctx.ref.sym(t)) for t in spec.targets]
    findings, notes = [], []
    n_valid = n_bad = 0
    for k, branch in enumerate(cond.branches):
        where = f"alternative {k + 1} ({_text(ctx, branch)})" if len(cond.branches) > 1 else _text(ctx, branch)
        too_large = ctx.budget.admit(Size(sum(ctx.size(Sum(((1, r.lhs), (-1, r.rhs))), spec).cost
                                              for r in branch if r.op == "=")))
        sub: dict[sp.Symbol, sp.Expr] = {}
        if too_large:
            problem = f"cannot be checked: the equations are too large to solve ({too_large})"
        else:
            sub, problem = ctx.symbolic(partial(_solve, ctx, branch),
                                        (sub, "cannot be checked: the answer's symbolic budget ran out"))
        if problem:
            findings.append(Finding(where, False, NUMERIC if problem.startswith("cannot be checked") else SYMBOLIC,
                                    problem))
            n_bad += 1
            continue
        env, adm, why = _admissible(ctx, branch, sub)
        admissible = bool(adm.any())
        # sufficiency first: at admissible samples, or at all samples when there are none
        mask = adm if admissible else np.ones_like(adm)
        decided, bad, vals = _first_nonzero_target(ctx, targets, sub, env, mask)
        method = SYMBOLIC if decided else NUMERIC
        if bad is not None:
            name = _target_text(ctx, spec.targets[bad])
            j = int(np.argmax(np.where(mask, np.abs(vals), -1)))
            names = ctx.depends_on(targets[bad].xreplace(sub)) | {x.name for x in sub}
            cex = (f"at {ctx.sample_text(env, j, sorted(names))} ({'admissible' if admissible else 'not admissible'})"
                   f": {name} = {hints.number(vals[j])}")
            msg = f"does not make {name} vanish{_target_why(ctx, spec, bad, sub)}"
            if not admissible:
                msg += f"; nor can it hold for admissible parameters ({why or 'the inequalities never hold'})"
            findings.append(Finding(where, False, method, msg, cex))
            n_bad += 1
        elif not admissible:
            notes.append(f"{where}: degenerate, cannot hold for admissible parameters"
                         + (f" ({why})" if why else " (the inequalities never hold)"))
            findings.append(Finding(where, True, method, "degenerate (see note)"))
        else:
            findings.append(Finding(where, True, method,
                                    f"makes {', '.join(_target_text(ctx, t) for t in spec.targets)} vanish"))
            n_valid += 1
    correct = n_valid > 0 and n_bad == 0
    if n_valid == 0 and n_bad == 0:
        findings.append(Finding("condition", False, SYMBOLIC, "every alternative is degenerate: the coefficients "
                                "vanish only for a link without length or mass, or without gravity"))
    necessity = _necessity(ctx, spec, targets, cond)
    if necessity:
        notes.append(necessity)
    return EntryResult(spec.key, spec.title, spec.kind, CORRECT if correct else WRONG, method_of(findings),
                       findings, notes)


def _target_text(ctx: Context, t: object) -> str:
    if isinstance(t, Parsed):
        return hints.show(to_sympy(t.node, ctx.ref.symbols), ctx.qs)
    return str(t)


# --------------------------------------------------------------------------- necessity (Q1, Q2)

MAX_ZERO_SYSTEMS = 16


def _zero_set(ctx: Context, targets: list[sp.Expr]) -> list[dict[sp.Symbol, sp.Expr]] | None:
    """The points where every target vanishes, as solved systems: one irreducible factor of
    each target set to 0 (a factor that is a positive parameter, such as m2 or g0, never
    vanishes), each equation solved for a parameter it is linear in (:func:`_eliminate`).
    a2 = m2 l1 d2 gives [{d2: 0}]; a4 = g0 (m1 d1 + m2 l1), a5 = g0 m2 d2 give
    [{d1: -m2 l1/m1, d2: 0}]. None when a system cannot be solved so (or there are too many)."""
    params = ctx.ex.model.parameters
    per_target = []
    for t in targets:
        if t.free_symbols & set(ctx.qs):
            return None
        _, factors = sp.factor_list(sp.expand(t))
        per_target.append([f for f, _ in factors if f.free_symbols
                           and not (isinstance(f, sp.Symbol) and params.get(f.name) == "positive")])
    if math.prod(len(f) for f in per_target) > MAX_ZERO_SYSTEMS:
        return None
    systems = []
    for choice in itertools.product(*per_target):
        sub: dict[sp.Symbol, sp.Expr] | None = {}
        for f in choice:
            sub = _eliminate(ctx, f, sub) if sub is not None else None
        if sub is None:
            return None
        systems.append(sub)
    return systems


def _necessity(ctx: Context, spec: EntrySpec, targets: list[sp.Expr], cond: Condition) -> str:
    """Whether the condition is also necessary: it holds at every admissible parameter point
    (ADMISSIBLE_SAMPLES per system of :func:`_zero_set`) where all targets vanish. Reported as
    a note; the verdict is about sufficiency only."""
    zero_text = " = ".join(_target_text(ctx, t) for t in spec.targets) + " = 0"
    systems = _zero_set(ctx, targets)
    if systems is None:
        return f"necessity not checked: the points where {zero_text} could not be parametrised"
    checked = 0
    used = set().union(*(ctx.names_of(x) for r in relations(cond) for x in (r.lhs, r.rhs)))
    for sub in systems:
        env = ctx.draw(ADMISSIBLE_SAMPLES)
        _set_parameters(ctx, env, sub)
        adm, _ = _in_domains(ctx, env, sub)
        if not adm.any():
            continue
        holds, _ = _evaluate(cond, ctx.with_definitions(env), ADMISSIBLE_SAMPLES)
        checked += int(adm.sum())
        fails = np.flatnonzero(adm & ~holds)
        if len(fails):
            names = set().union(*(ctx.depends_on(t) for t in targets)) | used
            return (f"not necessary: {zero_text} also at {ctx.sample_text(env, int(fails[0]), sorted(names))} "
                    "(admissible), where your condition does not hold")
    if not checked:
        return f"necessary: {zero_text} holds for no admissible parameters"
    return f"necessary as well: your condition holds at every admissible point with {zero_text} ({checked} sampled)"


# --------------------------------------------------------------------------- positive definiteness


def _coefficients_used(ctx: Context, B: sp.Matrix, cond: Condition) -> list[str]:
    """The exercise's coefficients that B, the condition or the definitions it uses depend on."""
    used = {s.name for s in B.free_symbols}
    for rel in relations(cond):
        used |= {n for x in (rel.lhs, rel.rhs) for n in free_names(x)}
    for name, p in ctx.answer.definitions.items():
        if name in used:
            used |= free_names(p.node)
    return [c for c in ctx.ex.model.coefficients if c in used]


class _MinOverQ:
    """min over q of the smallest eigenvalue of B(q) (or of its diagonal elements b_ii(q)),
    for samples of the coefficients: on GRID points, one per degree with q = 0 and pi
    included, when B depends on one joint variable; on 4000 random points (the first few at
    q = 0) when it depends on more."""

    def __init__(self, ctx: Context, B: sp.Matrix, coef: list[str], diagonal: bool) -> None:
        self.coef, self.diagonal, self.n = coef, diagonal, B.shape[0]
        self.qsyms = sorted((s for s in B.free_symbols if s in set(ctx.qs)), key=lambda s: s.name)
        if len(self.qsyms) <= 1:
            self.grid = {s.name: np.linspace(-np.pi, np.pi, GRID) for s in self.qsyms}
            self.G = GRID if self.qsyms else 1
        else:
            self.G = 4000
            self.grid = {s.name: ctx.rng.uniform(-np.pi, np.pi, self.G) for s in self.qsyms}
            for s in self.qsyms:
                self.grid[s.name][: 2 * len(self.qsyms)] = 0.0
        args = [ctx.ref.symbols[c] for c in coef] + self.qsyms
        self.fs = [[sp.lambdify(args, B[i, j], "numpy") for j in range(self.n)] for i in range(self.n)]
        self.qvals = [self.grid[s.name] for s in self.qsyms]

    def __call__(self, A: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
        """Smallest eigenvalue (or diagonal element) over the q grid, and where (grid index)."""
        M, G, n = len(next(iter(A.values()))), self.G, self.n
        a = [A[c][:, None] for c in self.coef]
        Bv = np.empty((M, G, n, n))
        for i in range(n):
            for j in range(n):
                Bv[:, :, i, j] = np.broadcast_to(self.fs[i][j](*a, *(q[None, :] for q in self.qvals)), (M, G))
        lam = np.diagonal(Bv, axis1=2, axis2=3).min(axis=2) if self.diagonal else np.linalg.eigvalsh(Bv)[..., 0]
        k = np.argmin(lam, axis=1)
        return lam[np.arange(M), k], k


def _coefficient_samples(ctx: Context, box: dict[str, tuple[float, float]], truth: _MinOverQ) -> dict[str, NDArray]:
    """BOX_SAMPLES uniform samples in ``box``, then BOUNDARY_PAIRS pairs of samples of different
    truth bisected towards the boundary, kept after 8, 16 and 24 halvings."""
    coef = list(box)
    A = {c: ctx.rng.uniform(lo, hi, BOX_SAMPLES) for c, (lo, hi) in box.items()}
    lam, _ = truth(A)
    good, badv = np.flatnonzero(lam > MARGIN), np.flatnonzero(lam < -MARGIN)
    extra = []
    if len(good) and len(badv):
        i = ctx.rng.choice(good, BOUNDARY_PAIRS)
        j = ctx.rng.choice(badv, BOUNDARY_PAIRS)
        lo = {c: A[c][i] for c in coef}
        hi = {c: A[c][j] for c in coef}
        for step in range(1, 25):
            mid = {c: 0.5 * (lo[c] + hi[c]) for c in coef}
            t, _ = truth(mid)
            inside = t > 0
            lo = {c: np.where(inside, mid[c], lo[c]) for c in coef}
            hi = {c: np.where(inside, hi[c], mid[c]) for c in coef}
            if step in (8, 16, 24):
                extra += [dict(lo), dict(hi)]
    for e in extra:
        for c in coef:
            A[c] = np.concatenate([A[c], e[c]])
    return A


def _evaluate(cond: Condition, env: dict[str, NDArray], M: int) -> tuple[NDArray, NDArray]:
    """Where a condition holds at the samples ``env`` (definitions included; '=' within MARGIN,
    relative), and which samples lie within MARGIN of the boundary of one of its relations."""
    holds = np.zeros(M, dtype=bool)
    border = np.zeros(M, dtype=bool)
    for branch in cond.branches:
        h = np.ones(M, dtype=bool)
        for rel in branch:
            d = numeric_values(rel.lhs, env, M) - numeric_values(rel.rhs, env, M)
            scale = 1.0 + np.abs(numeric_values(rel.lhs, env, M)) + np.abs(numeric_values(rel.rhs, env, M))
            border |= np.abs(d) <= MARGIN * scale
            h &= {"<": d < 0, "<=": d <= 0, ">": d > 0, ">=": d >= 0, "=": np.abs(d) <= MARGIN * scale}[rel.op]
        holds |= h
    return holds, border


def _condition_holds(ctx: Context, cond: Condition, A: dict[str, NDArray]) -> tuple[NDArray, NDArray]:
    """Where the answer's condition holds at the coefficient samples ``A``, and which samples lie
    within MARGIN (relative) of the boundary of one of its relations."""
    M = len(next(iter(A.values())))
    base = ctx.draw(M)
    base.update(A)
    return _evaluate(cond, ctx.with_definitions(base), M)


def _definite(ctx: Context, spec: EntrySpec, cond: Condition) -> EntryResult:
    """``check = "positive_definite"`` / ``"diagonal_positive"``: the condition against the truth
    at coefficient samples, sufficient and (``require = "equivalent"``) necessary."""
    B = ctx.ref.to_space(ctx.ref.full("B"), spec)
    coef = _coefficients_used(ctx, B, cond)
    diagonal = spec.check == "diagonal_positive"
    truth = _MinOverQ(ctx, B, coef, diagonal)
    box = {c: spec.box.get(c, (-2.0, 2.0)) for c in coef}
    A = _coefficient_samples(ctx, box, truth)
    lam, where_q = truth(A)
    holds, border = _condition_holds(ctx, cond, A)
    usable = ~border & (np.abs(lam) > MARGIN)
    what = "b_ii(q) > 0 for all q" if diagonal else "B(q) positive definite for all q"

    def at(j: int) -> str:
        vals = ", ".join(f"{c}={hints.number(float(A[c][j]))}" for c in coef)
        qtxt = ", ".join(f"{s.name}={hints.number(float(truth.grid[s.name][where_q[j]]))}" for s in truth.qsyms)
        return vals + (f" (worst at {qtxt})" if qtxt else "")

    not_sufficient = np.flatnonzero(usable & holds & (lam < 0))
    not_necessary = np.flatnonzero(usable & ~holds & (lam > 0))
    findings = []
    if not (holds & usable).any():  # vacuously sufficient, as a degenerate alternative of Q1 is
        findings.append(Finding("sufficient", False, NUMERIC, f"degenerate: your condition holds at none of the "
                                f"{int(usable.sum())} coefficient samples (a condition that never holds implies "
                                f"{what} only vacuously)"))
    elif len(not_sufficient):
        k0 = int(not_sufficient[0])
        quantity = "a diagonal element" if diagonal else "the smallest eigenvalue"
        findings.append(Finding("sufficient", False, NUMERIC, f"your condition does not imply {what}",
                                f"at {at(k0)}: your condition holds but {quantity} of B is {hints.number(lam[k0])}"))
    else:
        findings.append(Finding("sufficient", True, NUMERIC, f"implies {what}"))
    if spec.require == "equivalent":
        if len(not_necessary):
            k1 = int(not_necessary[0])
            findings.append(Finding("necessary", False, NUMERIC, f"your condition is stronger than {what}",
                                    f"at {at(k1)}: {what} (min {hints.number(lam[k1])}) but your condition fails"))
        else:
            findings.append(Finding("necessary", True, NUMERIC, f"implied by {what}"))
    ok = all(f.ok for f in findings)
    notes = [f"{int(usable.sum())} coefficient samples in {box} ({len(A[coef[0]]) - BOX_SAMPLES} near the "
             "boundary) compared"]
    return EntryResult(spec.key, spec.title, spec.kind, CORRECT if ok else WRONG, NUMERIC, findings, notes)


def check_condition(ctx: Context, spec: EntrySpec, cond: Condition) -> EntryResult:
    """Dispatch on ``spec.check`` (see the module docstring)."""
    return _vanish(ctx, spec, cond) if spec.check == "vanish" else _definite(ctx, spec, cond)
