"""Deciding symbolically whether an expression of robot kinematics/dynamics is zero.

Most textbook closed forms (T(q), J(q), B(q), C(q, qd) qd, g(q), m_11 of the Stanford arm)
are *trigonometric polynomials*: polynomials in the parameters, the velocities, prismatic
joint variables and sin/cos of integer combinations of the revolute joint variables. For
those a canonical form exists and equality is decidable (no heuristics, no ``simplify``):

1. ``expand_trig`` turns sin/cos of sums and multiples into products of s_i = sin(q_i),
   c_i = cos(q_i) (constant offsets k pi/m with m in {1, 2, 3, 4, 6} have exact values);
2. the expression is expanded into monomials s^a c^b x (x the other symbols);
3. every s_i^a is reduced modulo s_i^2 + c_i^2 - 1: s_i^a = s_i^(a mod 2) (1 - c_i^2)^(a div 2).

The result -- a polynomial of degree <= 1 in each s_i, whose coefficients are rational
functions of the other symbols, each put in lowest terms -- is unique, so an expression is
identically zero if and only if its canonical form is empty (the s_i^2 + c_i^2 - 1 form a
Groebner basis of the relations between the s_i, c_i, and the q_i are otherwise independent).

Anything else (atan2, sqrt or division by q-dependent terms, trigonometric functions of
parameters) is outside the decidable class: :func:`canonical` returns None and
:func:`simplify_is_zero` tries ``sympy.simplify`` under a time budget (SIGALRM, main thread
only), which can prove zero but never non-zero.
"""

from __future__ import annotations

import math
import signal
import threading
from collections import defaultdict
from collections.abc import Callable, Sequence
from types import FrameType
from typing import TypeVar

import sympy as sp

T = TypeVar("T")
_OFFSET_DENOMINATORS = (1, 2, 3, 4, 6)
MAX_MULTIPLE = 12  # sum of |k_i| in sin(k_1 q_1 + ... + k_n q_n)


def _linear_in(arg: sp.Expr, qs: Sequence[sp.Symbol]) -> bool:
    """arg = sum k_i q_i + c with integers k_i (sum |k_i| <= 12), c a nice multiple of pi."""
    if arg.free_symbols - set(qs):
        return False
    try:
        if arg.free_symbols and sp.Poly(arg, *qs).total_degree() > 1:
            return False
    except sp.PolynomialError:
        return False
    coeffs = [arg.coeff(q) for q in qs]
    if not all(k.is_Integer for k in coeffs) or sum(abs(int(k)) for k in coeffs) > MAX_MULTIPLE:
        return False
    c = sp.expand(arg - sum(k * q for k, q in zip(coeffs, qs)))
    if c == 0:
        return True
    r = c / sp.pi
    return bool(r.is_Rational and r.q in _OFFSET_DENOMINATORS)


def decidable(expr: sp.Expr, qs: Sequence[sp.Symbol]) -> bool:
    """True if ``expr`` is a trigonometric polynomial in ``qs`` (see the module docstring)."""
    qset = set(qs)
    stack = [expr]
    while stack:
        e = stack.pop()
        if e.is_Atom:
            continue
        if not (e.free_symbols & qset):
            # q-free subterm: an atom, provided it has no transcendental identities
            if e.has(sp.sin, sp.cos, sp.tan, sp.exp, sp.log, sp.atan2, sp.asin, sp.acos, sp.atan):
                return False
            continue
        if isinstance(e, (sp.sin, sp.cos)):
            if not _linear_in(e.args[0], qs):
                return False
            continue
        if isinstance(e, sp.Pow):
            if not (e.exp.is_Integer and e.exp >= 0):
                return False
            stack.append(e.base)
            continue
        if isinstance(e, (sp.Add, sp.Mul)):
            stack.extend(e.args)
            continue
        return False
    return True


def canonical(expr: sp.Expr, qs: Sequence[sp.Symbol]) -> dict[tuple[int, ...], sp.Expr] | None:
    """Canonical form {(a_1..a_n, b_1..b_n): coefficient} of s^a c^b, a_i in {0, 1}, or None
    if ``expr`` is not a trigonometric polynomial in ``qs``."""
    expr = sp.sympify(expr)
    if not decidable(expr, qs):
        return None
    n = len(qs)
    S = [sp.Dummy(f"s{i}") for i in range(n)]
    C = [sp.Dummy(f"c{i}") for i in range(n)]
    rep = {}
    for f in expr.atoms(sp.sin, sp.cos):
        rep[f] = sp.expand_trig(f)
    e = expr.xreplace(rep) if rep else expr
    e = e.xreplace({sp.sin(q): s for q, s in zip(qs, S)} | {sp.cos(q): c for q, c in zip(qs, C)})
    e = sp.expand(e)
    index = {x: i for i, x in enumerate(S)} | {x: n + i for i, x in enumerate(C)}
    acc: dict[tuple[int, ...], list[sp.Expr]] = defaultdict(list)
    for term in sp.Add.make_args(e):
        exps = [0] * (2 * n)
        coeff = []
        for base, p in term.as_powers_dict().items():
            if base in index and p.is_Integer:
                exps[index[base]] += int(p)
            else:
                coeff.append(base**p)
        k = sp.Mul(*coeff)
        # s_i^a = s_i^(a mod 2) (1 - c_i^2)^(a div 2), expanded by the binomial theorem
        base_c = tuple(exps[n:])
        out = {tuple(a % 2 for a in exps[:n]) + base_c: sp.Integer(1)}
        for i in range(n):
            half = exps[i] // 2
            if not half:
                continue
            new: dict[tuple[int, ...], sp.Expr] = {}
            for m, v in out.items():
                for j in range(half + 1):
                    mm = list(m)
                    mm[n + i] += 2 * j
                    key = tuple(mm)
                    new[key] = new.get(key, 0) + v * math.comb(half, j) * (-1) ** j
            out = new
        for m, v in out.items():
            acc[m].append(k * v)
    result = {}
    for m, parts in acc.items():
        c = sp.Add(*parts)
        if c != 0 and any(isinstance(p, sp.Pow) and p.exp.is_negative for p in c.atoms(sp.Pow)):
            c = sp.cancel(sp.together(c))
        if c != 0:
            result[m] = c
    return result


def is_zero(expr: sp.Expr, qs: Sequence[sp.Symbol]) -> bool | None:
    """True / False when decidable (canonical form), None otherwise."""
    form = canonical(expr, qs)
    return None if form is None else not form


class _Timeout(Exception):
    """The time budget of :func:`budgeted` ran out."""


def budgeted(fn: Callable[[], T], seconds: float, default: T) -> T:
    """fn() if it returns within ``seconds`` (SIGALRM; main thread only), else ``default``.

    Outside the main thread, or where SIGALRM does not exist, ``default`` is returned at once
    (no unbounded SymPy call is ever made there)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        return default

    running = [True]

    def on_alarm(signum: int, frame: FrameType | None) -> None:
        if running[0]:
            raise _Timeout

    old = signal.signal(signal.SIGALRM, on_alarm)
    # The alarm repeats every 50 ms after the budget: an exception raised where Python
    # swallows it (a garbage-collector callback, a __del__) is raised again soon after.
    signal.setitimer(signal.ITIMER_REAL, seconds, 0.05)
    try:
        return fn()
    except _Timeout:
        return default
    except (RecursionError, ValueError, TypeError, ZeroDivisionError, NotImplementedError, AttributeError):
        return default
    finally:
        running[0] = False
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def simplify_is_zero(expr: sp.Expr, seconds: float = 2.0) -> bool | None:
    """True if ``sympy.simplify`` reduces ``expr`` to 0 within ``seconds``; None otherwise
    (not zero after simplify, timed out, or not in the main thread where SIGALRM works)."""
    return budgeted(lambda: True if sp.simplify(expr) == 0 else None, seconds, None)


def canonical_expr(form: dict[tuple[int, ...], sp.Expr], qs: Sequence[sp.Symbol]) -> sp.Expr:
    """The canonical form back as an expression in sin(q_i), cos(q_i)."""
    n = len(qs)
    out = []
    for m, c in form.items():
        t = c
        for i in range(n):
            t *= sp.sin(qs[i]) ** m[i] * sp.cos(qs[i]) ** m[n + i]
        out.append(t)
    return sp.Add(*out)
