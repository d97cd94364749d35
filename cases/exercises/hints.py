"""Hints for wrong answers: what a typical mistake looks like, named in the slides' notation.

Numeric hints (from the values at the random samples):

- **factor**: yours / reference is the same constant k at every sample: "differs by a
  factor 2", "opposite sign" (k = -1); "should be 0" when the reference vanishes;
- **matrix**: yours equals the reference transposed ("transposed"), or with two entries,
  two rows or two columns exchanged ("entries [1,2] and [2,1] swapped").

Symbolic hints (from yours - reference, tidied, in the vocabulary of the answer, e.g. in
the coefficients a_1..a_5 when the answer uses them):

- the difference is one term t of the reference with the opposite sign: "missing term t"
  ("missing parallel-axis term m2 d2^2" when t = m_k x y, a mass times two lengths);
- one term t of the answer that the reference does not have: "extra term t";
- -2 t for a term t of the reference: "sign of the term t";
- otherwise, if short, the difference itself: "yours - reference = ...".

Expressions are printed in the notation of the slides (:func:`show`): the shorthand
c1 = cos(q1), s12 = sin(q1 + q2), products by juxtaposition in the slides' order of factors
(``2 m2 l1 d2 c2``, ``-a2 s2 qd2``, ``1/2 m2 l1^2``), ``^`` for powers, terms by joint and
degree (``a1 + 2 a2 c2``); the answer parser reads every printed expression back to the same
expression (tested by round trip). They are printed after :func:`tidy` (expanded, each
trigonometric cofactor gently trigsimp'ed under a time budget, float rounding cleaned),
which also serves ``robocheck exercise derive``.
"""

from __future__ import annotations

import re
import time
from collections.abc import Sequence
from fractions import Fraction
from functools import partial

import numpy as np
import sympy as sp
from numpy.typing import NDArray

from cases.exercises.trig_canonical import budgeted
from refmodel import symbolic as rs

MAX_HINT_TERMS = 6


def _indices(arg: sp.Expr, qs: Sequence[sp.Symbol]) -> str | None:
    pos = {q: i + 1 for i, q in enumerate(qs)}
    terms = sp.Add.make_args(arg)
    if not all(t in pos for t in terms) or len(qs) > 9:
        return None
    idx = sorted(pos[t] for t in terms)
    return "".join(map(str, idx)) if len(set(idx)) == len(idx) else None


# --------------------------------------------------------------------------- the slides' notation

#: factor groups in the order the slides write a product: numeric coefficient (and pi,
#: sqrt(2)), masses m_i, lengths l_i / d_i / a_i, other parameters, inertias I_..., g0, joint
#: variables q_i, the shorthand c1 / s12, other functions, velocities qd_i, parenthesised sums
_NUMBER, _MASS, _LENGTH, _PARAM, _INERTIA, _GRAVITY, _JOINT, _TRIG, _FUNC, _VELOCITY, _SUM = range(11)
_Q_PART = (_JOINT, _TRIG, _FUNC)
_FUNCTION_NAMES: dict[type, str] = {
    sp.sin: "sin", sp.cos: "cos", sp.tan: "tan", sp.asin: "asin", sp.acos: "acos", sp.atan: "atan",
    sp.atan2: "atan2", sp.exp: "exp", sp.log: "log", sp.Abs: "abs",
}
FactorKey = tuple[int, tuple[int, ...], str, float]


def _number_text(x: sp.Number) -> str:
    """An integer, p/q, or a float to 12 significant digits (parseable: 1e-05, 4.8)."""
    if isinstance(x, sp.Rational):
        return str(x.p) if x.q == 1 else f"{x.p}/{x.q}"
    return f"{float(x):.12g}"


class _Slides:
    """The printer behind :func:`show` (see its docstring)."""

    def __init__(self, qs: Sequence[sp.Symbol]) -> None:
        self.qs = list(qs)
        self.pos = {q: i + 1 for i, q in enumerate(self.qs)}

    # ---- ordering
    def factor_key(self, f: sp.Expr) -> FactorKey:
        base, ex = f.as_base_exp() if isinstance(f, sp.Pow) else (f, sp.Integer(1))
        power = -float(ex) if ex.is_Number else 0.0  # higher powers first: qd1^2 + qd1 qd2
        if isinstance(base, sp.Symbol):
            name = base.name
            idx = tuple(int(d) for d in re.findall(r"\d+", name))
            if base in self.pos:
                group = _JOINT
            elif re.fullmatch(r"qd\d+", name):
                group = _VELOCITY
            elif re.fullmatch(r"m\d*", name):
                group = _MASS
            elif re.fullmatch(r"[lda]\d+", name):
                group = _LENGTH
            elif name.startswith("I"):
                group = _INERTIA
            elif re.fullmatch(r"g\d*", name):
                group = _GRAVITY
            else:
                group = _PARAM
            return (group, idx, name, power)
        if base.is_number:
            return (_NUMBER, (), str(base), power)
        if isinstance(base, (sp.sin, sp.cos)):
            idx_text = _indices(base.args[0], self.qs)
            if idx_text:
                return (_TRIG, tuple(int(d) for d in idx_text), "c" if isinstance(base, sp.cos) else "s", power)
        joints = tuple(sorted(self.pos[q] for q in base.free_symbols & set(self.pos)))
        if isinstance(base, sp.Add):
            return (_SUM, joints, self.expr(base), power)
        return (_FUNC, joints, self.factor(base), power)

    def split(self, t: sp.Expr) -> tuple[sp.Number, list[sp.Expr], list[sp.Expr]]:
        """(numeric coefficient, numerator factors, denominator factors) of a term, sorted."""
        coeff, rest = t.as_coeff_Mul()
        num, den = [], []
        for f in sp.Mul.make_args(rest) if rest != 1 else ():
            if isinstance(f, sp.Pow) and f.exp.is_Rational and f.exp.is_negative:
                den.append(f.base if f.exp == -1 else sp.Pow(f.base, -f.exp))
            else:
                num.append(f)
        return coeff, sorted(num, key=self.factor_key), sorted(den, key=self.factor_key)

    def term_key(self, t: sp.Expr) -> tuple[tuple[FactorKey, ...], ...]:
        """Terms free of q first, then by joint (shorthand indices, q_i, degree), velocities,
        parameters: a1 + 2 a2 c2, -a1 s1 - a2 s12 - a3 s123; numbers last: q1 + pi/2."""
        _, num, den = self.split(t)
        keys = [self.factor_key(f) for f in num]
        constant = ((int(self.constant(t)), (), "", 0.0),)
        in_q = [k[0] in _Q_PART or (k[0] == _SUM and bool(k[1])) for k in keys]
        return (constant, tuple(k for k, q in zip(keys, in_q) if q),
                tuple(k for k in keys if k[0] == _VELOCITY),
                tuple(k for k, q in zip(keys, in_q) if not q and k[0] != _VELOCITY),
                tuple(self.factor_key(f) for f in den), ((0, (), sp.sstr(t), 0.0),))

    def constant(self, t: sp.Expr) -> bool:
        """A term that is a number (1, pi/2, sqrt(3)/2)."""
        _, num, den = self.split(t)
        return not den and all(self.factor_key(f)[0] == _NUMBER for f in num)

    # ---- printing
    def expr(self, e: sp.Expr) -> str:
        terms = sorted(e.args, key=self.term_key) if isinstance(e, sp.Add) else [e]
        if len(terms) > 1 and self.constant(terms[-1]) and terms[-1].could_extract_minus_sign() is False \
                and terms[0].could_extract_minus_sign():  # 1 - 2 s4^2, not -2 s4^2 + 1
            terms = [terms[-1], *terms[:-1]]
        out = ""
        for k, t in enumerate(terms):
            negative, text = self.term(t)
            out += ("-" if negative else "") + text if k == 0 else (" - " if negative else " + ") + text
        return out

    def term(self, t: sp.Expr) -> tuple[bool, str]:
        """(negative, text without the sign) of a product: coefficient, factors by group,
        then '/' and the denominator ("1/2 m2 l1^2", "m2 l1/m1", "a2/(2 m1)")."""
        coeff, num, den = self.split(t)
        if not (coeff.is_Rational or coeff.is_Float):  # zoo, nan, complex: not a term of ours
            return False, sp.sstr(t)
        negative, coeff = bool(coeff < 0), abs(coeff)
        factors = [self.factor(f) for f in num]
        if num == [sp.pi] and not den and isinstance(coeff, sp.Rational):  # pi/2, 3 pi/2
            return negative, ("pi" if coeff.p == 1 else f"{coeff.p} pi") + (f"/{coeff.q}" if coeff.q != 1 else "")
        if den:
            p, q = (coeff.p, coeff.q) if isinstance(coeff, sp.Rational) else (coeff, 1)
            top = ([] if p == 1 and factors else [_number_text(sp.sympify(p))]) + factors
            bottom = ([str(q)] if q != 1 else []) + [self.factor(f) for f in den]
            return negative, " ".join(top) + "/" + (bottom[0] if len(bottom) == 1 else f"({' '.join(bottom)})")
        lead = [] if coeff == 1 and factors else [_number_text(coeff)]
        return negative, " ".join(lead + factors)

    def factor(self, f: sp.Expr) -> str:
        """One factor of a product, as the parser's 'power' (never needs parentheses)."""
        if isinstance(f, sp.Symbol):
            return f.name
        if f is sp.pi:
            return "pi"
        if f is sp.E:
            return "exp(1)"
        if isinstance(f, sp.Pow) and f.exp.is_Rational:
            if f.exp == sp.Rational(1, 2):
                return f"sqrt({self.expr(f.base)})"
            ex = f.exp
            return f"{self.base(f.base)}^" + (str(ex) if ex.is_Integer and ex > 0 else f"({_number_text(ex)})")
        if isinstance(f, (sp.sin, sp.cos)):
            idx = _indices(f.args[0], self.qs)
            if idx:
                return ("s" if isinstance(f, sp.sin) else "c") + idx
        name = _FUNCTION_NAMES.get(type(f))
        if name:
            return f"{name}({', '.join(self.expr(a) for a in f.args)})"
        if isinstance(f, (sp.Add, sp.Mul)) or (f.is_Number and (f.is_negative or not f.is_Integer)):
            return f"({self.expr(f)})"
        return sp.sstr(f)

    def base(self, b: sp.Expr) -> str:
        """The base of a power: a name, a call or a positive integer as is, else in parentheses."""
        if isinstance(b, sp.Symbol) or b is sp.pi or (b.is_Integer and b.is_positive):
            return self.factor(b)
        if (isinstance(b, (sp.sin, sp.cos)) and _indices(b.args[0], self.qs)) or type(b) in _FUNCTION_NAMES:
            return self.factor(b)
        return f"({self.expr(b)})"


def show(expr: sp.Basic, qs: Sequence[sp.Symbol]) -> str:
    """An expression in the notation of the slides, which the answer parser reads back:
    products by juxtaposition with single spaces, ``^`` for powers, the shorthand c1 = cos(q1),
    s12 = sin(q1 + q2), factors in the slides' order (number, masses, lengths, other
    parameters, inertias, g0, q_i, c_i / s_i, velocities: ``2 m2 l1 d2 c2``, ``-a2 s2 qd2``,
    ``1/2 m2 l1^2``), terms free of q first, then by joint and degree (``a1 + 2 a2 c2``),
    parentheses only where the parser needs them (``-a2 s2 (qd1 + qd2)``, ``m2 l1/m1``)."""
    e = sp.sympify(expr)
    if not isinstance(e, sp.Expr):
        return sp.sstr(e)
    return _Slides(qs).expr(e)


def number(x: float) -> str:
    return f"{x:.6g}"


def factor_hint(yours: NDArray, ref: NDArray, tol: float) -> str | None:
    """"opposite sign" / "differs by a factor k" / "should be 0" from sample values (N,)."""
    if not (np.all(np.isfinite(yours)) and np.all(np.isfinite(ref))):
        return None
    if np.all(np.abs(ref) <= tol):
        return "should be 0" if np.any(np.abs(yours) > tol) else None
    mask = np.abs(ref) > 100 * tol
    if mask.sum() < 2:
        return None
    k = yours[mask] / ref[mask]
    k0 = float(np.median(k))
    if not np.allclose(k, k0, rtol=1e-8, atol=1e-12) or abs(k0 - 1.0) < 1e-8:
        return None
    frac = Fraction(k0).limit_denominator(24)
    text = str(frac) if abs(float(frac) - k0) <= 1e-8 * max(1.0, abs(k0)) else number(k0)
    if text == "-1":
        return "opposite sign"
    if text == "0":
        return "yours is 0, the reference is not"
    return f"differs by a factor {text} (yours = {text} x reference)"


def _close(a: NDArray, b: NDArray, tol: float) -> bool:
    return bool(np.all(np.abs(a - b) <= tol))


def matrix_hint(Y: NDArray, R: NDArray, ok: NDArray, tol: float) -> str | None:
    """Whole-matrix mistakes from values Y, R (r, c, N) and the per-element verdicts ok (r, c)."""
    r, c = ok.shape
    if ok.all():
        return None
    if r == c and r > 1 and not _close(R, np.swapaxes(R, 0, 1), tol) and _close(Y, np.swapaxes(R, 0, 1), tol):
        return "transposed (yours is the transpose of the reference)"
    wrong = [tuple(int(x) for x in w) for w in np.argwhere(~ok)]
    if len(wrong) == 2:
        a, b = wrong
        if _close(Y[a], R[b], tol) and _close(Y[b], R[a], tol):
            return f"entries [{a[0] + 1},{a[1] + 1}] and [{b[0] + 1},{b[1] + 1}] swapped"
    for axis, what in ((0, "rows"), (1, "columns")):
        m = (r, c)[axis]
        for i in range(m):
            for k in range(i + 1, m):
                perm = list(range(m))
                perm[i], perm[k] = k, i
                if _close(Y, np.take(R, perm, axis=axis), tol):
                    return f"{what} {i + 1} and {k + 1} swapped"
    flat_y, flat_r = Y.reshape(-1), R.reshape(-1)
    h = factor_hint(flat_y, flat_r, tol)
    if h and h != "should be 0" and (~ok).sum() > 1:
        return f"the whole matrix: {h}"
    return None


def _mass_times_lengths(t: sp.Expr) -> bool:
    powers = t.as_powers_dict()
    masses = [b for b, e in powers.items() if isinstance(b, sp.Symbol) and re.fullmatch(r"m\d+", b.name) and e == 1]
    rest = sum(int(e) for b, e in powers.items() if isinstance(b, sp.Symbol) and b not in masses and e.is_Integer)
    others = [b for b in powers if not isinstance(b, sp.Symbol) and not b.is_Number]
    return len(masses) == 1 and rest == 2 and not others


def term_hint(diff: sp.Expr, ref: sp.Expr, yours: sp.Expr, qs: Sequence[sp.Symbol]) -> str | None:
    """A hint from the tidied difference ``diff`` = yours - reference (see the module docstring)."""
    d_terms = sp.Add.make_args(diff)
    if diff == 0 or len(d_terms) > MAX_HINT_TERMS:
        return None
    ref_terms = set(sp.Add.make_args(sp.expand(ref)))
    your_terms = set(sp.Add.make_args(sp.expand(yours)))
    if all(-t in ref_terms and -t not in your_terms for t in d_terms):
        names = [show(-t, qs) for t in d_terms]
        if len(names) == 1 and _mass_times_lengths(-d_terms[0]):
            return f"missing parallel-axis term {names[0]}"
        return f"missing term{'s' if len(names) > 1 else ''} {', '.join(names)}"
    if all(t in your_terms and t not in ref_terms for t in d_terms):
        names = [show(t, qs) for t in d_terms]
        return f"extra term{'s' if len(names) > 1 else ''} {', '.join(names)}"
    if all(sp.expand(-t / 2) in ref_terms for t in d_terms):
        names = [show(sp.expand(-t / 2), qs) for t in d_terms]
        return f"sign of the term{'s' if len(names) > 1 else ''} {', '.join(names)}"
    if len(d_terms) == 1:  # a term of the reference with another coefficient
        for t in ref_terms:
            k = t / diff if t != 0 else None
            if k is not None and k.is_Number and k != -1:
                return f"the term {show(t, qs)} is written {show(sp.expand(t + diff), qs)}"
    return f"yours - reference = {show(diff, qs)}"


# --------------------------------------------------------------------------- tidying closed forms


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
