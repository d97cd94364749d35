"""The checking budget of one answer: how much symbolic work its check may cost.

The parser bounds every expression as written (:data:`~cases.exercises.parser.MAX_TERMS`
terms when expanded), but the checker compares an expression in the space of its entry:
the answer's ``[definitions]`` written out and, for an entry in the physical parameters,
every dynamic coefficient replaced by its definition (De Luca's ``a1`` is five terms), so
``(q1 + q2 + qd1 + qd2 + a1 + ... + a5 + l1)^10`` -- 92,378 terms as written -- expands to
about 2e7 terms once compared: more than five minutes of SymPy. Three levels, the first two
decided from the parsed tree before any SymPy work (so the verdict does not depend on the
speed or load of the machine):

- **refused** (exit code 2, ``answer too large to check: ...``, when the answer is loaded):
  an expression or relation whose expanded size *in its entry's space*
  (:func:`expanded_size`) exceeds the parser's limits (:data:`~cases.exercises.parser.MAX_TERMS`
  terms, degree :data:`~cases.exercises.parser.MAX_DEGREE`, :data:`~cases.exercises.parser.MAX_BITS`
  bits), see :func:`refusal`. No textbook answer comes near: the m_11 of the Stanford arm
  written out in full is 137 terms.
- **numeric only** (an entry verdict, "correct (numeric only)" or "wrong (numeric only)",
  with a note saying why): an item estimated above :data:`SYMBOLIC_TERMS` terms, or any item
  once the answer has had :data:`ANSWER_SYMBOLIC_TERMS` estimated terms decided symbolically
  (:meth:`AnswerBudget.admit`), is compared at the random samples only. The numeric check
  costs one pass over the tree per batch of samples, whatever its expanded size.
- **CPU time**: as a safety net behind the estimates, the symbolic steps of one answer
  (canonical forms, ``simplify``, the hints) run under :meth:`AnswerBudget.run`,
  :data:`ANSWER_CPU_SECONDS` of CPU time in all; once it is spent every further symbolic
  step is skipped and its item checked at the samples (the note says so).

Batch grading makes one :class:`AnswerBudget` per answer, so no answer can take more than
about ``ANSWER_CPU_SECONDS`` of symbolic work plus its numeric passes.
"""

from __future__ import annotations

import dataclasses
import math
import signal
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from types import FrameType
from typing import TypeVar

from cases.exercises.parser import (
    MAX_BITS,
    MAX_DEGREE,
    MAX_TERMS,
    Call,
    Node,
    Num,
    Parsed,
    Pow,
    Prod,
    Size,
    Sum,
    Sym,
    power_terms,
)

T = TypeVar("T")

#: An item (an expression, a DH row, a relation) larger than this (estimated expanded terms
#: in the entry's space) is checked at the samples only. Measured (docs/input-limits.md):
#: SymPy's canonical form costs about 0.35 ms per expanded term, so ~2 s here; the
#: largest item of a bundled answer is estimated at 141 terms (the JPL memo's m_11).
SYMBOLIC_TERMS = 5_000
#: Estimated terms decided symbolically per answer (all entries together, ~7 s); the items
#: after that are checked at the samples only. A batch may pass a smaller AnswerBudget.
ANSWER_SYMBOLIC_TERMS = 20_000
#: CPU seconds of symbolic work per answer, a safety net behind the estimates (the slowest
#: bundled answer, the JPL memo's m_11 with its hints, takes ~4 s).
ANSWER_CPU_SECONDS = 20.0
_CAP = 10**30  # sizes are capped here (an estimate, never a bignum computation)


# --------------------------------------------------------------------------- size estimates


def _cap(s: Size) -> Size:
    return Size(*(min(v, _CAP) for v in (s.terms, s.degree, s.bits, s.denominator, s.inner)))


def _sum(parts: list[Size]) -> Size:
    """A sum over a common denominator: the product of the terms' denominators (those that
    are sums; distinct, as an upper estimate), each numerator times the other denominators."""
    den = math.prod(p.denominator for p in parts)
    num = sum(p.terms * (den // p.denominator) for p in parts)
    return Size(num, max(p.degree for p in parts), max(p.bits for p in parts) + len(parts).bit_length(), den,
                sum(p.inner for p in parts))


def _product(factors: list[tuple[int, Size]]) -> Size:
    """A product of factors (e = -1: divided by it, numerator and denominator swapped)."""
    num, den, degree, bits, inner = 1, 1, 0, 0, 0
    for e, p in factors:
        a, b = (p.terms, p.denominator) if e == 1 else (p.denominator, p.terms)
        num, den = min(num * a, _CAP), min(den * b, _CAP)
        degree, bits, inner = degree + p.degree, bits + p.bits, inner + p.inner
    return Size(num, degree, bits, den, inner)


def _power(b: Size, k: Fraction) -> Size:
    """b^k: |k| = m + r (0 <= r < 1) expands as b^m (C(t + m - 1, m) terms) times the
    unexpanded root b^r; a negative k swaps numerator and denominator."""
    m = abs(k.numerator) // k.denominator
    root = 1 if k.denominator != 1 else 0
    num = power_terms(b.terms, m)
    den = power_terms(b.denominator, m) if b.denominator > 1 else 1
    degree = (m + root) * max(b.degree, root)
    bits = (m + root) * b.bits + int(m * math.log2(max(b.terms, 1))) + 1
    inner = b.inner + (b.cost if root else 0)  # the root's radicand is expanded once
    return Size(num, degree, bits, den, inner) if k > 0 else Size(den, degree, bits, num, inner)


def expanded_size(node: Node, sizes: Mapping[str, Size]) -> Size:
    """Upper estimate of the expanded form of ``node`` over a common denominator (the rules
    of :class:`~cases.exercises.parser.Size`, with denominators and function arguments), names
    sized by ``sizes`` (default: one term of degree 1, e.g. a parameter or a joint variable).
    The symbolic work it costs is measured by ``Size.cost``.

    As SymPy does, ``sqrt(x)^k`` is ``x^(k/2)``, ``abs(x)^k`` is counted as ``x^k`` (``|x|^2 =
    x^2`` for real x) and ``(x^a)^k`` as ``x^(a k)``; sin/cos of integer multiples are expanded
    (:func:`_trig_size`); any other function is one term whose argument is expanded once."""
    memo: dict[int, Size] = {}

    def power(base: Node, k: Fraction) -> Size:
        if isinstance(base, Call) and base.func == "sqrt":
            return _power(walk(base.args[0]), k / 2)
        if isinstance(base, Call) and base.func == "abs" and k.denominator == 1:
            return _power(walk(base.args[0]), k)
        if isinstance(base, Pow) and k.denominator == 1:
            return power(base.base, base.exp * k)
        return _power(walk(base), k)

    def walk(x: Node) -> Size:
        key = id(x)
        if key in memo:
            return memo[key]
        if isinstance(x, Num):
            v = x.value
            out = Size(1, 0, v.numerator.bit_length() + v.denominator.bit_length())
        elif isinstance(x, Sym):
            out = Size(1, 0, 2) if x.name == "pi" else sizes.get(x.name, Size(1, 1, 0))
        elif isinstance(x, Call):
            args = [walk(a) for a in x.args]
            inner = sum(a.cost for a in args)
            if x.func in ("sin", "cos"):
                out = dataclasses.replace(_trig_size(x.args[0], args[0]), inner=inner)
            elif x.func == "sqrt":
                out = _power(args[0], Fraction(1, 2))
            else:
                out = Size(1, 1, 0, 1, inner)
        elif isinstance(x, Sum):
            out = _sum([walk(t) for _, t in x.terms])
        elif isinstance(x, Prod):
            out = _product([(e, walk(f)) for e, f in x.factors])
        elif isinstance(x, Pow):
            out = power(x.base, x.exp)
        else:
            raise TypeError(f"not an answer node: {type(x).__name__}")
        out = _cap(out)
        memo[key] = out
        return out

    return walk(node)


def _multiples(node: Node) -> dict[str, int] | None:
    """{name: |k|} of a linear combination sum k_i x_i + c with integer k_i (c a number or
    a multiple of pi), or None."""
    if isinstance(node, Num):
        return {}
    if isinstance(node, Sym):
        return {} if node.name == "pi" else {node.name: 1}
    if isinstance(node, Prod):
        k, names = Fraction(1), []
        for e, f in node.factors:
            if isinstance(f, Num):
                k = k * f.value if e == 1 else k / f.value
            elif isinstance(f, Sym) and e == 1:
                names.append(f.name)
            else:
                return None
        names = [n for n in names if n != "pi"]
        if len(names) > 1 or k.denominator != 1:
            return None
        return {names[0]: abs(k.numerator)} if names else {}
    if isinstance(node, Sum):
        out: dict[str, int] = {}
        for _, t in node.terms:
            m = _multiples(t)
            if m is None:
                return None
            for name, mult in m.items():
                out[name] = out.get(name, 0) + mult
        return out
    return None


def _trig_size(arg: Node, arg_size: Size) -> Size:
    """sin/cos of ``arg`` expanded (``expand_trig``): of k_1 x_1 + ... + k_t x_t at most
    2^(t-1) prod (|k_i| // 2 + 1) terms of degree sum |k_i| (cos(k x) and sin(k x) are
    polynomials of degree k in cos x, sin x with at most k // 2 + 1 terms: cos(12 q1) has 7);
    of anything else, 2^(terms - 1) products of as many factors."""
    m = _multiples(arg)
    if m is not None:
        return Size(min(2 ** max(len(m) - 1, 0) * math.prod(k // 2 + 1 for k in m.values()), _CAP),
                    max(1, sum(m.values())), 0)
    t = arg_size.terms
    return Size(2 ** min(t - 1, 100), max(1, min(t, _CAP)), 0)


@dataclass(frozen=True)
class SpaceSizes:
    """The sizes of the derived names (coefficients, definitions) in each space of an
    exercise: ``physical`` with the coefficients written in the parameters, ``coefficients``
    with them as plain symbols."""

    physical: dict[str, Size]
    coefficients: dict[str, Size]

    def of(self, space: str) -> dict[str, Size]:
        return self.coefficients if space == "coefficients" else self.physical


def space_sizes(coefficients: Mapping[str, Parsed], definitions: Mapping[str, Parsed]) -> SpaceSizes:
    """Sizes of the exercise's coefficients and the answer's definitions (in order, each
    may use the earlier ones) in both spaces."""
    phys: dict[str, Size] = {name: expanded_size(p.node, {}) for name, p in coefficients.items()}
    coef: dict[str, Size] = {}
    for name, p in definitions.items():
        phys[name] = expanded_size(p.node, phys)
        coef[name] = expanded_size(p.node, coef)
    return SpaceSizes(phys, coef)


def refusal(size: Size, written_out: str = "") -> str | None:
    """The problem text when ``size`` is beyond the parser's limits, else None;
    ``written_out`` says what the size includes (e.g. "with the coefficients a1, a2 in the
    physical parameters written out")."""
    how = f"once expanded {written_out}".rstrip()
    if size.cost > MAX_TERMS:
        return f"answer too large to check: about {float(size.cost):.3g} terms {how} (limit {MAX_TERMS})"
    if size.degree > MAX_DEGREE:
        return f"answer too large to check: total degree about {size.degree} {how} (limit {MAX_DEGREE})"
    if size.bits > MAX_BITS:
        return f"answer too large to check: numbers of about {size.bits} bits {how} (limit {MAX_BITS})"
    return None


# --------------------------------------------------------------------------- CPU time


class BudgetExhausted(BaseException):
    """The CPU time of an :class:`AnswerBudget` ran out (a BaseException, so that no
    ``except Exception`` inside SymPy swallows it)."""


class AnswerBudget:
    """The symbolic budget of one answer: estimated terms (:meth:`admit`, deterministic) and
    CPU seconds (:meth:`run`, a safety net).

    :meth:`admit` charges an item's estimated size to the answer and says whether it may be
    decided symbolically; :meth:`run` calls a symbolic step within the CPU time left.

    :meth:`run` arms ``ITIMER_PROF`` (process CPU time, so a loaded machine does not make
    the verdict change) for what is left; the signal repeats every 50 ms after expiry, in
    case Python swallowed the first exception somewhere (a ``__del__``, a callback). In a
    thread other than the main one (no signals) or without ``setitimer``, a budget is
    treated as spent: no unbounded symbolic call is ever made there."""

    def __init__(self, seconds: float = ANSWER_CPU_SECONDS, terms: int = ANSWER_SYMBOLIC_TERMS,
                 item_terms: int = SYMBOLIC_TERMS) -> None:
        self.seconds, self.terms, self.item_terms = seconds, terms, item_terms
        self.used = 0.0
        self.charged = 0
        self.exhausted = False
        self._active = False

    @property
    def left(self) -> float:
        return self.seconds - self.used

    def admit(self, size: Size) -> str:
        """"" if an item of this estimated size may be decided symbolically (its terms are
        then charged to the answer), else the reason why not."""
        if size.cost > self.item_terms:
            return (f"about {float(size.cost):.3g} terms when expanded, over the symbolic budget of "
                    f"{self.item_terms} per item")
        if self.charged + size.cost > self.terms:
            return f"the answer's symbolic budget of {self.terms} expanded terms is spent"
        if self.exhausted:
            return self.note()
        self.charged += size.cost
        return ""

    def note(self) -> str:
        """Why symbolic steps are skipped once the CPU time is spent ("" before)."""
        if not self.exhausted:
            return ""
        return f"the answer's symbolic budget of {self.seconds:g} s of CPU is spent"

    def run(self, fn: Callable[[], T], default: T) -> T:
        """fn() within the CPU time left, else ``default`` (and the budget is spent)."""
        if self._active:  # nested: the outer call's timer already bounds it
            return fn()
        if self.exhausted or self.left <= 0 or not _signals_available():
            self.exhausted = True
            return default
        running = [True]

        def on_prof(signum: int, frame: FrameType | None) -> None:
            if running[0]:
                raise BudgetExhausted

        old = signal.signal(signal.SIGPROF, on_prof)
        t0 = time.process_time()
        self._active = True
        try:
            try:
                signal.setitimer(signal.ITIMER_PROF, max(self.left, 1e-3), 0.05)
                result = fn()
            finally:
                running[0] = False
                signal.setitimer(signal.ITIMER_PROF, 0)
        except BudgetExhausted:  # (also when the signal came between fn's return and the disarming)
            self.exhausted = True
            result = default
        finally:
            signal.signal(signal.SIGPROF, old)
            self._active = False
            self.used += time.process_time() - t0
        return result

def _signals_available() -> bool:
    return threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer")
