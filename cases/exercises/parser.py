"""A whitelist parser for hand-written answers: expressions, never Python.

Students' answers (and the expressions in exercise files) are strings such as
``"a1 + 2*a2*c2"`` or ``"atan2(sqrt(r13^2 + r23^2), r33)"``. They are read by a tokenizer and
a recursive-descent parser written here; nothing is ever passed to ``eval``, ``exec``,
``sympy.sympify`` or ``parse_expr`` (those evaluate Python). The result is a small
immutable syntax tree (:class:`Node`) over whitelisted names only; :mod:`cases.exercises.evaluation`
turns it into SymPy or evaluates it with numpy.

Grammar (``^`` and ``**`` are the same operator, right-associative; juxtaposition is
multiplication, as on the slides: ``2 a2 c2`` = ``2*a2*c2``)::

    expr    := term (('+' | '-') term)*
    term    := unary (('*' | '/') unary | power)*      # "power" here: implicit product
    unary   := ('+' | '-') unary | power
    power   := primary (('^' | '**') unary)?
    primary := NUMBER | NAME | FUNCTION '(' expr (',' expr)* ')' | '(' expr ')'

    condition := conj ('or' conj)*
    conj      := chain ('and' chain)*
    chain     := expr (('<' | '<=' | '>' | '>=' | '=' | '==') expr)+

Names (the namespace is given by the exercise, see :class:`Namespace`):

- joint variables ``q1..qn`` and velocities ``qd1..qdn`` (when the entry depends on them);
- the exercise's parameters (e.g. ``a1..a5``, ``l1``, ``m2``, ``I_c2zz``, ``g0``, ``r11``),
  ``pi``, and the answer's own ``[definitions]``;
- shorthand of the slides (when q is allowed): ``cK`` = cos(q_K), ``sK`` = sin(q_K) and, with
  several digits, the sum of those joints: ``c12`` = cos(q1 + q2), ``s23`` = sin(q2 + q3),
  ``c123`` = cos(q1 + q2 + q3). Every digit is one joint index 1..9, in increasing order
  (so shorthand exists only for n <= 9); a parameter may not be named like shorthand.

Functions: sin, cos, tan, asin, acos, atan, atan2(y, x), sqrt, exp, log, abs.

LaTeX input: a string that, stripped, is wrapped in ``$...$`` (or ``$$...$$``, ``\\(...\\)``,
``\\[...\\]``) is translated first by :func:`cases.exercises.latex_input.latex_to_text`, a
whitelist of LaTeX (``\\frac``, ``\\sqrt``, ``\\sin``, ``^``, ``_``, ``\\cdot``, ``\\dot q_1``, ...; see
that module) into the syntax above, and then parsed here like any other entry: LaTeX is never
run through TeX nor evaluated, and an unknown command is refused with its position. Messages
about the translation show it ("... of the LaTeX read as 'a1 + 2 a2 cos(q2)'"). Each
:class:`Parsed` and :class:`Condition` keeps its source as written in ``text``.

Limits (a hostile answer is rejected with one clear line, quickly, before anything is
built): at most :data:`MAX_CHARS` characters per expression, nesting depth
:data:`MAX_DEPTH`, number literals of at most :data:`MAX_LITERAL_DIGITS` digits with a
decimal exponent of at most :data:`MAX_LITERAL_EXP`, exponents that are numbers with
|p/q| <= :data:`MAX_EXPONENT` (q <= 12), and an estimate of the fully expanded size
(terms, degree, bits of the numeric coefficients; :class:`Size`) within
:data:`MAX_TERMS`, :data:`MAX_DEGREE`, :data:`MAX_BITS`. Attribute access, Python
keywords, names starting with ``_`` (dunders), quotes, brackets and any other character
are refused with a message saying what was found where.
"""

from __future__ import annotations

import itertools
import keyword
import math
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TypeVar

from cases.exercises.latex_input import is_latex, latex_to_text
from cases.exercises.syntax import FUNCTIONS, MAX_CHARS, MAX_DEPTH, ParseError
from refmodel.errors import RobocheckError
from refmodel.file_reading import brief

MAX_LITERAL_DIGITS = 30
MAX_LITERAL_EXP = 30
MAX_EXPONENT = 12
MAX_TERMS = 100_000
MAX_DEGREE = 100
MAX_BITS = 10_000
MAX_NAME = 40

CONSTANTS = ("pi",)
RELATIONS = ("<", "<=", ">", ">=", "=", "==")
_SHORTHAND = re.compile(r"^[cs][1-9]+$")
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_T = TypeVar("_T")


class AnswerError(RobocheckError, ValueError):
    """A malformed or hostile answer (or exercise) file: ``FILE: FIELD: problem``."""

    def __init__(self, file: str, field: str, problem: str) -> None:
        self.file, self.field, self.problem = file, field, problem
        super().__init__(f"{file}: {field}: {problem}" if field else f"{file}: {problem}")


# --------------------------------------------------------------------------- syntax tree


@dataclass(frozen=True)
class Size:
    """Upper estimates of the expanded form: number of terms, total degree, bits of the
    largest numeric coefficient. Products multiply terms and add degrees and bits; a power
    a^k has at most C(t + k - 1, k) terms (monomials of degree k in t terms).

    Filled in by :mod:`cases.exercises.budget` only (the parser counts a quotient's terms as a
    product's and a function call as one term): ``denominator``, the terms of the denominator
    over a common denominator (1 for a polynomial); ``inner``, the terms of the arguments of
    functions, which SymPy's ``expand`` expands too."""

    terms: int = 1
    degree: int = 0
    bits: int = 0
    denominator: int = 1
    inner: int = 0

    @property
    def cost(self) -> int:
        """Terms of numerator, denominator and function arguments: the measure of the
        symbolic work of expanding the expression."""
        return self.terms + (self.denominator if self.denominator > 1 else 0) + self.inner


@dataclass(frozen=True)
class Num:
    """An exact rational number (decimal literals are exact: 9.81 = 981/100)."""

    value: Fraction


@dataclass(frozen=True)
class Sym:
    """A name of the namespace (joint variable, parameter, pi, or a definition)."""

    name: str


@dataclass(frozen=True)
class Call:
    """A whitelisted function applied to its arguments."""

    func: str
    args: tuple[Node, ...]


@dataclass(frozen=True)
class Sum:
    """sum of sign * term, sign in {+1, -1} (unary minus is a one-term Sum)."""

    terms: tuple[tuple[int, Node], ...]


@dataclass(frozen=True)
class Prod:
    """product of factor ** e, e in {+1, -1} (division has e = -1)."""

    factors: tuple[tuple[int, Node], ...]


@dataclass(frozen=True)
class Pow:
    """base ** exp with a rational exponent, |exp| <= MAX_EXPONENT."""

    base: Node
    exp: Fraction


Node = Num | Sym | Call | Sum | Prod | Pow


@dataclass(frozen=True)
class Relation:
    """lhs op rhs with op in :data:`RELATIONS` ('==' is stored as '=')."""

    lhs: Node
    op: str
    rhs: Node


@dataclass(frozen=True)
class Condition:
    """A disjunction of conjunctions of relations: any(all(rel for rel in conj) for conj);
    ``text``, the source as written (not compared)."""

    branches: tuple[tuple[Relation, ...], ...]
    text: str = field(default="", compare=False)


# --------------------------------------------------------------------------- namespace


@dataclass
class Namespace:
    """The names an expression may use.

    ``n`` joints; ``joint_vars`` whether q_i, qd_i and the shorthand are allowed;
    ``parameters`` plain symbols; ``derived`` names defined by an expression (exercise
    coefficients, answer definitions) with their size estimates.
    """

    n: int = 0
    joint_vars: bool = True
    parameters: tuple[str, ...] = ()
    derived: dict[str, Size] = field(default_factory=dict)
    pending: frozenset[str] = frozenset()  # definitions not yet read (named in the error of a cycle)

    def variables(self) -> list[str]:
        if not self.joint_vars:
            return []
        return [f"q{i}" for i in range(1, self.n + 1)] + [f"qd{i}" for i in range(1, self.n + 1)]

    def known(self) -> set[str]:
        return {*self.variables(), *self.parameters, *self.derived, *CONSTANTS}

    def describe(self) -> str:
        names = [*self.variables(), *self.parameters, *self.derived, *CONSTANTS]
        text = ", ".join(names[:16]) + (", ..." if len(names) > 16 else "")
        if self.joint_vars and self.n:
            text += f"; shorthand c1..c{self.n}, s12, c123, ..."
        return text

    def shorthand(self, name: str) -> tuple[str, tuple[int, ...]] | None:
        """('cos' | 'sin', joint indices) for slide shorthand such as c12, or None."""
        if not (self.joint_vars and _SHORTHAND.match(name)):
            return None
        idx = tuple(int(ch) for ch in name[1:])
        if max(idx) > self.n or self.n > 9 or any(a >= b for a, b in itertools.pairwise(idx)):
            return None
        return ("cos" if name[0] == "c" else "sin"), idx


def check_name(name: str, what: str) -> None:
    """Raise ParseError unless ``name`` may be declared as a parameter or definition."""
    shown = repr(brief(name, 40))
    if not _NAME.match(name):
        raise ParseError(f"{what} name {shown} must be a letter followed by letters, digits or '_'")
    if len(name) > MAX_NAME:
        raise ParseError(f"{what} name {shown} is longer than {MAX_NAME} characters")
    if "__" in name or keyword.iskeyword(name) or name in FUNCTIONS or name in CONSTANTS:
        raise ParseError(f"{what} name {shown} is reserved")
    if _SHORTHAND.match(name) or re.match(r"^qd?\d+$", name):
        raise ParseError(f"{what} name {shown} clashes with the joint variables or the shorthand c1, s12, ...")


# --------------------------------------------------------------------------- tokenizer

_TOKEN = re.compile(
    r"(?P<ws>[ \t\r\n]+)"
    r"|(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>\*\*|<=|>=|==|!=|[-+*/^(),<>=.])"
)


@dataclass(frozen=True)
class Token:
    kind: str  # num | name | op | end
    text: str
    pos: int  # 0-based character offset


def _where(text: str, pos: int) -> str:
    excerpt = text[max(0, pos - 12): pos + 12].replace("\n", " ")
    return f"at character {pos + 1} ({excerpt!r})"


def _bad_character(text: str, pos: int) -> ParseError:
    ch = text[pos]
    if ch in "[]{}":
        why = "brackets are not part of expressions (write a matrix as a TOML list of lists of strings)"
    elif ch in "'\"":
        why = "quotes are not allowed (an answer is an expression, not code)"
    elif ch in "$\\":
        why = f"{ch!r} is not an operator of answers (LaTeX input must be the whole entry, wrapped in $...$)"
    elif ch in ";:@#!&|~`%?":
        why = f"{ch!r} is not an operator of answers (use + - * / ^ and parentheses)"
    else:
        why = f"character {ch!r} (U+{ord(ch):04X}) is not allowed"
    return ParseError(f"{why} {_where(text, pos)}")


def tokenize(text: str) -> list[Token]:
    """Split ``text`` into tokens; refuses any character outside the whitelist.

    Non-ASCII and control characters are refused at once; at any other character that
    starts no token the list ends with a ``bad`` token carrying the error, raised when the
    parser reaches it (so problems are reported in reading order: ``lambda x: x`` is refused
    for ``lambda``, not for ``:``)."""
    if len(text) > MAX_CHARS:
        raise ParseError(f"expression is {len(text)} characters long (limit {MAX_CHARS})")
    for pos, ch in enumerate(text):
        if not (" " <= ch <= "~" or ch in "\t\r\n"):
            raise _bad_character(text, pos)
    out: list[Token] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            out.append(Token("bad", str(_bad_character(text, pos)), pos))
            return out
        kind, tok = m.lastgroup or "", m.group()
        if kind == "num":
            prev = text[pos - 1] if pos else " "
            if tok.startswith(".") and (prev.isalnum() or prev in "_)"):
                raise ParseError(f"attribute access ('.') is not allowed {_where(text, pos)}")
            if m.end() < len(text) and text[m.end()] in "._":
                raise ParseError(f"malformed number {text[pos:m.end() + 1]!r} {_where(text, pos)}")
            mant, _, exp = tok.replace("E", "e").partition("e")
            if sum(c.isdigit() for c in mant) > MAX_LITERAL_DIGITS:
                raise ParseError(f"number {tok[:20]}... has more than {MAX_LITERAL_DIGITS} digits {_where(text, pos)}")
            if exp and abs(int(exp)) > MAX_LITERAL_EXP:
                raise ParseError(f"number {tok!r}: decimal exponent beyond +-{MAX_LITERAL_EXP} {_where(text, pos)}")
        if kind != "ws":
            out.append(Token(kind, tok, pos))
        pos = m.end()
    out.append(Token("end", "", len(text)))
    return out


# --------------------------------------------------------------------------- parser

_PYTHON = frozenset({"print", "eval", "exec", "open", "compile", "globals", "locals", "getattr", "setattr",
                     "vars", "dir", "input", "breakpoint", "help", "type", "object", "os", "sys", "subprocess"})
_TRIG = ("sin", "cos")


def _checked(size: Size) -> Size:
    if size.terms > MAX_TERMS:
        raise ParseError(f"expression too large: it would expand to about {float(size.terms):.3g} terms "
                         f"(limit {MAX_TERMS})")
    if size.degree > MAX_DEGREE:
        raise ParseError(f"expression too large: total degree about {size.degree} (limit {MAX_DEGREE})")
    if size.bits > MAX_BITS:
        raise ParseError(f"numbers too large: about {size.bits} bits (limit {MAX_BITS})")
    return size


def power_terms(terms: int, m: int) -> int:
    """Terms of (x_1 + ... + x_t)^m expanded: the C(t + m - 1, m) monomials of degree m."""
    return math.comb(terms + m - 1, m) if m > 0 else 1


def _bits(v: Fraction) -> int:
    return v.numerator.bit_length() + v.denominator.bit_length()


@dataclass
class _Item:
    """A parsed subtree with its size estimate and, for numeric subtrees, its exact value."""

    node: Node
    size: Size
    value: Fraction | None = None


class _Parser:
    def __init__(self, text: str, ns: Namespace) -> None:
        self.text = text
        self.ns = ns
        self.known = ns.known()
        self.toks = tokenize(text)
        self.i = 0
        self.depth = 0

    # ---- helpers
    @property
    def tok(self) -> Token:
        t = self.toks[self.i]
        if t.kind == "bad":
            raise ParseError(t.text)
        return t

    def advance(self) -> Token:
        t = self.toks[self.i]
        self.i += 1
        return t

    def fail(self, msg: str, tok: Token | None = None) -> ParseError:
        t = tok or self.tok
        return ParseError(f"{msg} {_where(self.text, t.pos)}")

    def expect(self, text: str) -> Token:
        if self.tok.text != text:
            got = repr(self.tok.text) if self.tok.kind != "end" else "the end"
            raise self.fail(f"expected {text!r}, found {got}")
        return self.advance()

    def nested(self, parse: Callable[[], _T], tok: Token) -> _T:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.fail(f"nesting deeper than {MAX_DEPTH} levels", tok)
        out = parse()
        self.depth -= 1
        return out

    def check(self, size: Size, tok: Token) -> Size:
        try:
            return _checked(size)
        except ParseError as e:
            raise self.fail(str(e), tok) from None

    # ---- grammar
    def expr(self) -> _Item:
        first_tok = self.tok
        items: list[tuple[int, _Item]] = [(1, self.term())]
        while self.tok.text in ("+", "-"):
            sign = 1 if self.advance().text == "+" else -1
            items.append((sign, self.term()))
        if len(items) == 1:
            return items[0][1]
        terms = sum(it.size.terms for _, it in items)
        size = Size(terms, max(it.size.degree for _, it in items),
                    max(it.size.bits for _, it in items) + len(items).bit_length())
        value: Fraction | None = None
        if all(it.value is not None for _, it in items):
            value = Fraction(0)
            for s, it in items:
                value += s * it.value  # type: ignore[operator]
                self._check_value(value, first_tok)
        return _Item(Sum(tuple((s, it.node) for s, it in items)), self.check(size, first_tok), value)

    def _check_value(self, v: Fraction, tok: Token) -> None:
        if _bits(v) > MAX_BITS:
            raise self.fail(f"numbers too large: about {_bits(v)} bits (limit {MAX_BITS})", tok)

    def _juxtaposed(self) -> bool:
        t = self.tok
        return t.kind == "num" or (t.kind == "name" and t.text not in ("and", "or")) or t.text == "("

    def term(self) -> _Item:
        first_tok = self.tok
        items: list[tuple[int, _Item]] = [(1, self.unary())]
        terms, degree, bits = items[0][1].size.terms, items[0][1].size.degree, items[0][1].size.bits
        while self.tok.text in ("*", "/") or self._juxtaposed():
            tok = self.tok
            if tok.text in ("*", "/"):
                self.advance()
                e, it = (1 if tok.text == "*" else -1), self.unary()
            else:
                e, it = 1, self.power()  # juxtaposition: 2 a2 c2
            if e == -1 and it.value == 0:
                raise self.fail("division by zero", tok)
            items.append((e, it))
            terms, degree, bits = terms * it.size.terms, degree + it.size.degree, bits + it.size.bits
            self.check(Size(terms, degree, bits), tok)
        if len(items) == 1:
            return items[0][1]
        value: Fraction | None = None
        if all(it.value is not None for _, it in items):
            value = Fraction(1)
            for e, it in items:
                value = value * it.value if e == 1 else value / it.value  # type: ignore[operator]
                self._check_value(value, first_tok)
        return _Item(Prod(tuple((e, it.node) for e, it in items)), self.check(Size(terms, degree, bits), first_tok),
                     value)

    def unary(self) -> _Item:
        if self.tok.text in ("+", "-"):
            tok = self.advance()
            it = self.nested(self.unary, tok)
            if tok.text == "+":
                return it
            return _Item(Sum(((-1, it.node),)), it.size, None if it.value is None else -it.value)
        return self.power()

    def power(self) -> _Item:
        base = self.primary()
        if self.tok.text == ".":
            raise self.fail("attribute access ('.') is not allowed")
        if self.tok.text not in ("^", "**"):
            return base
        op = self.advance()
        ex = self.nested(self.unary, op)
        k = ex.value
        if k is None:
            raise self.fail("an exponent must be a number (use exp() and sqrt() for the rest)", op)
        if abs(k) > MAX_EXPONENT or k.denominator > 12:
            raise self.fail(f"exponent {k} is out of range (|exponent| <= {MAX_EXPONENT}, denominator <= 12)", op)
        if k == 0:
            return _Item(Num(Fraction(1)), Size(), Fraction(1))
        b = base.size
        if base.value is not None:
            if base.value == 0 and k < 0:
                raise self.fail("division by zero", op)
            if k.denominator == 1:  # fold exactly; the bit estimate bounds the work
                bits = self.check(Size(1, 0, _bits(base.value) * abs(k.numerator)), op).bits
                v = Fraction(base.value ** k.numerator)
                return _Item(Num(v), Size(1, 0, bits), v)
            if base.value < 0:
                raise self.fail(f"root of a negative number ({base.value})^({k})", op)
        if k.denominator != 1:  # roots are not expanded
            return _Item(Pow(base.node, k), self.check(Size(1, max(1, b.degree), b.bits), op))
        m = abs(k.numerator)
        terms = power_terms(b.terms, m)
        bits = m * b.bits + int(m * math.log2(max(b.terms, 1))) + 1
        return _Item(Pow(base.node, k), self.check(Size(terms, m * b.degree, bits), op))

    def primary(self) -> _Item:
        t = self.tok
        if t.kind == "num":
            self.advance()
            v = Fraction(t.text)
            return _Item(Num(v), self.check(Size(1, 0, _bits(v)), t), v)
        if t.text == "(":
            self.advance()
            it = self.nested(self.expr, t)
            self.expect(")")
            return it
        if t.kind == "name":
            return self.name()
        if t.text == ".":
            raise self.fail("attribute access ('.') is not allowed")
        if t.kind == "end":
            raise self.fail("expression ends too early")
        raise self.fail(f"unexpected {t.text!r}")

    def name(self) -> _Item:
        t = self.advance()
        name = t.text
        shown = repr(brief(name, 40))
        if name.startswith("_") or "__" in name:
            raise self.fail(f"name {shown}: names starting with '_' or containing '__' (dunders) are not allowed", t)
        if keyword.iskeyword(name) or keyword.issoftkeyword(name) or name in _PYTHON:
            raise self.fail(f"{shown} is Python, not part of an answer (answers are expressions only)", t)
        if self.tok.text == ".":
            raise self.fail(f"attribute access ('{brief(name, 40)}.') is not allowed")
        if name in FUNCTIONS:
            return self.call(t)
        if name in self.known:
            if name == "pi":
                return _Item(Sym(name), Size(1, 0, 2))
            return _Item(Sym(name), self.ns.derived.get(name, Size(1, 1, 0)))
        sh = self.ns.shorthand(name)
        if sh is not None:
            func, idx = sh
            arg: Node = Sym(f"q{idx[0]}")
            if len(idx) > 1:
                arg = Sum(tuple((1, Sym(f"q{j}")) for j in idx))
            return _Item(Call(func, (arg,)), Size(2 ** (len(idx) - 1), len(idx), 0))
        if self.tok.text == "(":
            raise self.fail(f"unknown function {shown} (allowed: {', '.join(FUNCTIONS)})", t)
        if name in self.ns.pending:
            raise self.fail(f"{shown} is this definition or a later one: a definition may use only the definitions "
                            "above it (no cycles)", t)
        raise self.fail(f"unknown name {shown}{_split_hint(name, self.ns)} (allowed: {self.ns.describe()})", t)

    def call(self, t: Token) -> _Item:
        func = t.text
        if self.tok.text in ("^", "**"):
            raise self.fail(f"write {func}(x)^2, not {func}^2(x)", t)
        if self.tok.text != "(":
            raise self.fail(f"function {func!r} needs parentheses, e.g. {func}(q1)")
        self.advance()

        def arguments() -> list[_Item]:
            args = [self.expr()]
            while self.tok.text == ",":
                self.advance()
                args.append(self.expr())
            return args

        args = self.nested(arguments, t)
        self.expect(")")
        if len(args) != FUNCTIONS[func]:
            raise self.fail(f"{func} takes {FUNCTIONS[func]} argument(s), got {len(args)}", t)
        if func in _TRIG:  # sin(x1 + ... + xt) expands to at most 2^(t-1) products of t factors
            t_arg = args[0].size.terms
            size = Size(2 ** min(t_arg - 1, 20), max(1, t_arg), 0)
        else:
            size = Size(1, 1, 0)
        return _Item(Call(func, tuple(a.node for a in args)), self.check(size, t))

    # ---- entry points
    def parse_expression(self) -> _Item:
        if self.tok.kind == "end":
            raise ParseError("empty expression")
        it = self.expr()
        if self.tok.kind != "end":
            if self.tok.text in RELATIONS:
                raise self.fail(f"{self.tok.text!r} belongs in conditions; this entry expects an expression")
            raise self.fail(f"unexpected {self.tok.text!r}")
        return it

    def parse_condition(self) -> Condition:
        if self.tok.kind == "end":
            raise ParseError("empty condition")
        branches = [self.conj()]
        while self.tok.text == "or":
            self.advance()
            branches.append(self.conj())
        if self.tok.kind != "end":
            raise self.fail(f"unexpected {self.tok.text!r}")
        return Condition(tuple(branches))

    def conj(self) -> tuple[Relation, ...]:
        rels = list(self.chain())
        while self.tok.text == "and":
            self.advance()
            rels.extend(self.chain())
        return tuple(rels)

    def chain(self) -> list[Relation]:
        left = self.expr()
        rels = []
        while self.tok.text in RELATIONS:
            op = self.advance().text
            right = self.expr()
            rels.append(Relation(left.node, "=" if op == "==" else op, right.node))
            left = right
        if not rels:
            if self.tok.text == "!=":
                raise self.fail("'!=' is not allowed: state conditions with =, <, <=, > or >=")
            raise self.fail("expected a relation (=, <, <=, >, >=)")
        return rels


def _split_hint(name: str, ns: Namespace) -> str:
    """' (did you mean 'a2 c2'?)' when an unknown name is a run of known names."""
    if len(name) > 40:
        return ""
    known = ns.known()
    parts: list[str] = []
    rest = name
    while rest:
        for k in range(len(rest), 0, -1):
            if rest[:k] in known or ns.shorthand(rest[:k]) is not None:
                parts.append(rest[:k])
                rest = rest[k:]
                break
        else:
            return ""
    return f" (did you mean {' '.join(parts)!r}?)" if len(parts) > 1 else ""


# --------------------------------------------------------------------------- public API


@dataclass(frozen=True)
class Parsed:
    """One parsed expression: the tree, its size estimate, its value if it is a number, and
    ``text``, the source as written (the LaTeX source for LaTeX input; not compared)."""

    node: Node
    size: Size
    value: Fraction | None = None
    text: str = field(default="", compare=False)


def parse_expression(text: object, ns: Namespace) -> Parsed:
    """Parse one answer expression (a string, or a TOML integer / float) against ``ns``.

    Raises :class:`ParseError` with a one-line message on anything outside the grammar or
    the limits of the module docstring.
    """
    if isinstance(text, bool):
        raise ParseError("expected an expression (a string or a number), got a boolean")
    if isinstance(text, int):
        if abs(text) >= 10**MAX_LITERAL_DIGITS:
            raise ParseError(f"number has more than {MAX_LITERAL_DIGITS} digits")
        text = str(text)
    elif isinstance(text, float):
        if not math.isfinite(text):
            raise ParseError(f"number {text} is not finite")
        text = repr(text)
    elif not isinstance(text, str):
        raise ParseError(f"expected an expression (a string or a number), got {type(text).__name__}")
    it = _latex_or_plain(text, ns).parse_expression()
    return Parsed(it.node, it.size, it.value, text)


def parse_condition(text: object, ns: Namespace) -> Condition:
    """Parse a condition such as ``"d2 = 0"`` or ``"a3 > 0 and a1*a3 - a3^2 - a2^2 > 0"``
    (or its LaTeX, ``"$a_3 > 0 \\land a_1 a_3 - a_3^2 - a_2^2 > 0$"``)."""
    if not isinstance(text, str):
        raise ParseError(f"expected a condition string, got {type(text).__name__}")
    cond = _latex_or_plain(text, ns).parse_condition()
    return Condition(cond.branches, text)


class _LatexParser(_Parser):
    """The parser over the plain translation of a LaTeX entry: its messages show that translation."""

    def fail(self, msg: str, tok: Token | None = None) -> ParseError:
        t = tok or self.tok
        return ParseError(f"{msg} at character {t.pos + 1} of the LaTeX read as {brief(self.text, 80)!r}")


def _latex_or_plain(text: str, ns: Namespace) -> _Parser:
    """The parser of ``text``; a LaTeX entry (``$...$``, :mod:`cases.exercises.latex_input`) is
    translated to the plain syntax first."""
    if ("$" in text or "\\" in text) and is_latex(text):
        return _LatexParser(latex_to_text(text), ns)
    return _Parser(text, ns)


def parse_definitions(items: Mapping[str, object], ns: Namespace, *, limit: int = 100) -> dict[str, Parsed]:
    """Parse ``name = expression`` definitions in order; each may use the earlier ones.

    ``ns.derived`` is extended in place. Raises ParseError naming the definition.
    """
    if len(items) > limit:
        raise ParseError(f"{len(items)} definitions (limit {limit})")
    out: dict[str, Parsed] = {}
    names = list(items)
    for k, (name, text) in enumerate(items.items()):
        try:
            check_name(name, "definition")
            if name in ns.known():
                raise ParseError(f"definition {name!r} would shadow a name of the exercise")
            ns.pending = frozenset(names[k:])
            parsed = parse_expression(text, ns)
        except ParseError as e:
            raise ParseError(f"{brief(name, 40)}: {e}") from None
        finally:
            ns.pending = frozenset()
        ns.derived[name] = parsed.size
        out[name] = parsed
    return out


def children(node: Node) -> tuple[Node, ...]:
    """The direct subtrees of a node."""
    if isinstance(node, Call):
        return node.args
    if isinstance(node, Sum):
        return tuple(t for _, t in node.terms)
    if isinstance(node, Prod):
        return tuple(f for _, f in node.factors)
    if isinstance(node, Pow):
        return (node.base,)
    return ()


def free_names(node: Node) -> set[str]:
    """Names a tree uses (shorthand already expanded to q_i)."""
    out: set[str] = set()
    stack: list[Node] = [node]
    while stack:
        x = stack.pop()
        if isinstance(x, Sym):
            out.add(x.name)
        stack.extend(children(x))
    return out


def relations(cond: Condition) -> Iterable[Relation]:
    """Every relation of a condition, branch by branch."""
    for conj in cond.branches:
        yield from conj
