"""Hints for wrong answers: what a typical mistake looks like, named in the slides' notation.

Numeric hints (from the values at the random samples):

- **factor**: yours / reference is the same constant k at every sample: "differs by a
  factor 2", "opposite sign" (k = -1); "should be 0" when the reference vanishes;
- **matrix**: yours equals the reference transposed ("transposed"), or with two entries,
  two rows or two columns exchanged ("entries [1,2] and [2,1] swapped").

Symbolic hints (from yours - reference, tidied, in the vocabulary of the answer, e.g. in
the coefficients a_1..a_5 when the answer uses them):

- the difference is one term t of the reference with the opposite sign: "missing term t"
  ("missing parallel-axis term m2*d2**2" when t = m_k x y, a mass times two lengths);
- one term t of the answer that the reference does not have: "extra term t";
- -2 t for a term t of the reference: "sign of the term t";
- otherwise, if short, the difference itself: "yours - reference = ...".

Expressions are printed with the slides' shorthand: c1 = cos(q1), s12 = sin(q1 + q2)
(:func:`show`), after :func:`tidy` (expanded, each trigonometric cofactor gently
trigsimp'ed under a time budget, float rounding cleaned), which also serves
``robocheck exercise derive``.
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


def show(expr: sp.Basic, qs: Sequence[sp.Symbol]) -> str:
    """Plain text with the shorthand c1, s12, ... for sin/cos of sums of joint variables."""
    rep = {}
    for f in sp.sympify(expr).atoms(sp.sin, sp.cos):
        idx = _indices(f.args[0], qs)
        if idx:
            rep[f] = sp.Symbol(("s" if isinstance(f, sp.sin) else "c") + idx)
    return sp.sstr(sp.sympify(expr).xreplace(rep))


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
