r"""LaTeX input for answer entries: a whitelist translator to the parser's plain syntax.

A string entry that, stripped of surrounding whitespace, is wrapped in ``$...$`` (or
``$$...$$``, ``\(...\)``, ``\[...\]``) is LaTeX. :func:`latex_to_text` translates it into the
plain syntax of :mod:`cases.exercises.parser`, which then parses it as it parses every other
entry: nothing is evaluated and nothing is run through TeX. The translation follows what the
LaTeX *prints* (so that what a student sees rendered is what is checked):

- names: a letter run with its subscript joined, ``a_2`` -> ``a2``, ``q_{1}`` -> ``q1``,
  ``c_{12}`` -> ``c12`` (the slides' shorthand), ``I_{c2zz}`` and ``I_{c2,zz}`` -> ``I_c2zz``
  (a subscript with letters is joined with ``_``, commas dropped); ``\dot q_1``, ``\dot{q}_1``,
  ``\dot{q_1}`` -> ``qd1``; ``\pi`` -> ``pi``. Joint variables are ``q_i`` only: ``\theta``
  and the other Greek letters, ``\ddot`` (accelerations) and primes are refused;
- ``\frac{a}{b}`` (also ``\dfrac``, ``\tfrac``, and one-character arguments ``\frac12``),
  ``\sqrt{x}``, ``\sqrt[n]{x}`` (n = 2..12), ``x^{...}`` / ``x^2``, products by juxtaposition,
  ``\cdot``, ``\times``, ``*``, ``/``, ``+``, ``-``;
- functions ``\sin \cos \tan \arcsin \arccos \arctan \exp \ln`` and ``\operatorname{f}`` /
  ``\mathrm{f}`` for f a function of the parser (``atan2``, ``arctan2``, ...); the argument is
  parenthesised (``\cos(q_1 + q_2)``, ``\cos{q_1}``) or one name (``\cos q_2``, as in books;
  ``\cos q_2 \dot q_2`` is cos(q2) qd2); ``\sin^2 q_1`` is sin(q1)^2 (``\sin^{-1}`` is refused
  as ambiguous);
- grouping ``( )``, ``[ ]``, ``\{ \}``, ``\left( \right)`` (and ``[``, ``\{``), the sizes
  ``\big`` ... ``\Biggr``, absolute values ``\left| x \right|`` and ``\lvert x \rvert``;
  braces ``{...}`` are invisible in print, so ``{a + b} c`` is a + b c and ``{a + b}^2`` is
  refused;
- relations ``= < > \le \leq \ge \geq \lt \gt`` (``\ne`` is passed on, and refused by the
  parser), ``\land \wedge \text{and}`` -> and, ``\lor \vee \text{or}`` -> or;
- spaces ``\, \; \: \! \quad \qquad ~`` and ``\displaystyle`` are ignored.

Grammar (whitespace between tokens is ignored; ``char`` is the first character of a letter
or digit run, whose rest must be taken by the same command: ``\frac12`` but not ``c_12``)::

    entry    := '$' math '$' | '$$' math '$$' | '\(' math '\)' | '\[' math '\]'
    math     := (item | op | relation | logic | ',' | space)*
    item     := name | number | '{' math '}' [sup] | open math close [sup]
              | frac [sup] | sqrt [sup] | func | '\pi' [sup]
    name     := (word | '\dot' (char | '{' word [sub] '}')) [sub] [sup]      # sub, sup in either order
    sub      := '_' (char | '{' (word | number | ',')* '}')                 # q_1, c_{12}, I_{c2,zz}
    sup      := '^' (char | '\pi' | frac | sqrt | '{' math '}')
    frac     := ('\frac' | '\dfrac' | '\tfrac') arg arg
    sqrt     := '\sqrt' ['[' 2..12 ']'] arg
    arg      := char | '\pi' | '{' math '}'
    func     := fname [sup] (open math close [sup] | '{' math '}' [sup] | name-without-sup | '\pi')
    fname    := '\sin' | '\cos' | '\tan' | '\arcsin' | '\arccos' | '\arctan' | '\arctan2' | '\exp' | '\ln'
              | ('\operatorname' | '\mathrm') '{' f '}'                      # f: atan2, arctan2, sin, ...
    open     := '(' | '[' | '\{' | '\left(' | '\left[' | '\left\{' | '\left|' | '\lvert'   # | = abs
    close    := the matching ')' ']' '\}' '\right)' '\right]' '\right\}' '\right|' '\rvert'
    op       := '+' | '-' | '*' | '/' | '\cdot' | '\times' | '\div'
    relation := '=' | '<' | '>' | '<=' | '>=' | '\le' | '\leq' | '\leqslant' | '\ge' | '\geq'
              | '\geqslant' | '\lt' | '\gt' | '\ne' | '\neq'
    logic    := '\land' | '\wedge' | '\lor' | '\vee' | ('\text' | '\mathrm') '{' ('and' | 'or') '}'
    space    := '\,' | '\;' | '\:' | '\!' | '\ ' | '\>' | '~' | '\quad' | '\qquad' | '\displaystyle'
    matrix   := '$' ['\left[' | '\left('] '\begin{' env '}' row ('\\' row)* ['\\']
                '\end{' env '}' ['\right]' | '\right)'] '$'                   # a whole matrix entry only
    row      := cell ('&' cell)*;   env := 'bmatrix' | 'pmatrix' | 'matrix'

The sizes ``\big \Big \bigg \Bigg`` (with ``l``, ``r``, ``m``) before a delimiter are dropped.

:func:`split_matrix` reads a whole-matrix entry ``$\begin{bmatrix} a & b \\ c & d
\end{bmatrix}$`` (also ``pmatrix``, ``matrix``, and SymPy's ``\left[\begin{matrix} ...
\end{matrix}\right]``; ``vmatrix`` is a determinant and refused) into rows of cells, each a
``$cell$`` string read by the normal path, so that messages stay per element.

Everything else is refused with a one-line :class:`~cases.exercises.parser.ParseError`
naming the command or character and its position (1-based, in the string as written):
unknown commands (``\input``, ``\def``, ``\csname``, ``\catcode``, ...), ``%``, ``#``, a
``$`` inside, unbalanced groups, commands with missing arguments, a one-character argument
that would leave the rest of a run outside (``c_12`` prints as c_1 2: write ``c_{12}``), two
numbers in a row (``2 3`` prints as 23). Limits: :data:`~cases.exercises.parser.MAX_CHARS`
characters per expression (:data:`MAX_MATRIX_CHARS` per whole matrix) and nesting depth
:data:`~cases.exercises.parser.MAX_DEPTH`, checked before anything deeper is read.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

from cases.exercises.syntax import FUNCTIONS, MAX_CHARS, MAX_DEPTH, ParseError

MAX_MATRIX_CHARS = 8 * MAX_CHARS

_T = TypeVar("_T")

_TOKEN = re.compile(
    r"(?P<ws>[ \t\r\n]+)"
    r"|(?P<cmd>\\[A-Za-z]+|\\[^A-Za-z])"
    r"|(?P<num>\d+(?:\.\d*)?|\.\d+)"
    r"|(?P<word>[A-Za-z][A-Za-z0-9]*)"
    r"|(?P<char>[{}^_&+\-*/=<>()\[\],|~'])"
)

ALLOWED = (r"\frac, \sqrt, \sin, \cos, \tan, \arcsin, \arccos, \arctan, \operatorname{atan2}, \exp, \ln, "
           r"\pi, \dot, \cdot, \times, \left( \right), \le, \ge, \text{and}, \text{or}, \begin{bmatrix}")

_FUNCS = {r"\sin": "sin", r"\cos": "cos", r"\tan": "tan", r"\arcsin": "asin", r"\arccos": "acos",
          r"\arctan": "atan", r"\exp": "exp", r"\ln": "log"}
#: \operatorname{...} / \mathrm{...} names: the parser's functions and the usual LaTeX spellings
_NAMED_FUNCS = {**{f: f for f in FUNCTIONS}, "arcsin": "asin", "arccos": "acos", "arctan": "atan",
                "arctan2": "atan2", "ln": "log"}
_SPACES = frozenset({r"\,", r"\;", r"\:", r"\!", r"\ ", r"\>", r"\quad", r"\qquad", r"\displaystyle",
                     r"\textstyle", "~"})
_RELATIONS = {"=": "=", "<": "<", ">": ">", r"\le": "<=", r"\leq": "<=", r"\leqslant": "<=", r"\ge": ">=",
              r"\geq": ">=", r"\geqslant": ">=", r"\lt": "<", r"\gt": ">", r"\ne": "!=", r"\neq": "!="}
_LOGIC = {r"\land": "and", r"\wedge": "and", r"\lor": "or", r"\vee": "or"}
_OPS = {"*": "*", "/": "/", r"\cdot": "*", r"\times": "*", r"\div": "/"}
_BINARY = frozenset({"+", "-", "*", "/", ",", "and", "or", *_RELATIONS.values(), "<=", ">=", "=="})
_TEXT = frozenset({r"\text", r"\textrm", r"\mbox"})
_SIZES = frozenset(rf"\{s}{e}" for s in ("big", "Big", "bigg", "Bigg") for e in ("", "l", "r", "m"))
_DELIMS = frozenset({"(", ")", "[", "]", r"\{", r"\}", "|", r"\vert", r"\lvert", r"\rvert", r"\|", "."})
#: opener -> (its closer, the plain text around the content)
_OPENERS = {"(": (")", "(", ")"), "[": ("]", "(", ")"), r"\{": (r"\}", "(", ")"),
            r"\left(": (r"\right)", "(", ")"), r"\left[": (r"\right]", "(", ")"),
            r"\left\{": (r"\right\}", "(", ")"), r"\left|": (r"\right|", "abs(", ")"),
            r"\lvert": (r"\rvert", "abs(", ")")}
_CLOSERS = frozenset({"}", *(c for c, _, _ in _OPENERS.values())})
_GREEK = frozenset({
    "alpha", "beta", "gamma", "delta", "epsilon", "varepsilon", "zeta", "eta", "theta", "vartheta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "rho", "varrho", "sigma", "varsigma", "tau", "upsilon", "phi", "varphi", "chi", "psi",
    "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Upsilon", "Phi", "Psi", "Omega"})
_MATRIX_ENVS = frozenset({"bmatrix", "pmatrix", "matrix"})

# levels of a translated piece: how much it needs parentheses around it
ATOM, POWER, PRODUCT, SUM = 0, 1, 2, 3


@dataclass
class _Tok:
    kind: str  # cmd | num | word | char | end
    text: str
    pos: int  # 0-based offset in the string as written
    split: bool = False  # the rest of a run whose first character was a one-character argument


@dataclass
class _Piece:
    text: str
    level: int
    kind: str = ""  # "num" for a bare number (two in a row are refused), "frac" for a fraction


def _at(pos: int) -> str:
    return f"at character {pos + 1}"


def _fail(msg: str, pos: int) -> ParseError:
    return ParseError(f"{msg} {_at(pos)}")


def latex_span(text: str) -> tuple[int, int] | None:
    r"""(start, end) of the math inside ``$...$``, ``$$...$$``, ``\(...\)`` or ``\[...\]`` of
    ``text`` (surrounding whitespace allowed), or None if ``text`` is not wrapped so."""
    lead = len(text) - len(text.lstrip())
    s = text.strip()
    for left, right in (("$$", "$$"), ("$", "$"), (r"\(", r"\)"), (r"\[", r"\]")):
        if len(s) >= len(left) + len(right) and s.startswith(left) and s.endswith(right):
            return lead + len(left), lead + len(s) - len(right)
    return None


def is_latex(text: object) -> bool:
    """Whether an entry is LaTeX (a string wrapped in ``$...$`` or the like)."""
    return isinstance(text, str) and latex_span(text) is not None


def _bad_character(text: str, pos: int) -> ParseError:
    ch = text[pos]
    if ch == "%":
        why = "'%' (a LaTeX comment) is not allowed"
    elif ch == "#":
        why = "'#' (a macro parameter) is not allowed"
    elif ch == "$":
        why = "'$' inside LaTeX math (wrap the whole entry in one $...$)"
    elif ch == "\\":
        why = "a lone '\\' at the end"
    elif " " <= ch <= "~":
        why = f"character {ch!r} is not part of LaTeX answers"
    else:
        why = f"character {ch!r} (U+{ord(ch):04X}) is not allowed"
    return _fail(why, pos)


def _tokenize(text: str, start: int, end: int) -> list[_Tok]:
    """The tokens of ``text[start:end]`` (positions in ``text``), with ``\\left(`` and ``\\right)``
    joined into one token and the size commands (``\\big``, ...) dropped before a delimiter."""
    raw: list[_Tok] = []
    pos = start
    while pos < end:
        m = _TOKEN.match(text, pos, end)
        if m is None:  # raised when reached, so that problems are named in reading order
            raw.append(_Tok("bad", str(_bad_character(text, pos)), pos))
            break
        kind = m.lastgroup or ""
        if kind != "ws":
            raw.append(_Tok(kind, m.group(), pos))
        pos = m.end()
    out: list[_Tok] = []
    k = 0
    while k < len(raw):
        t = raw[k]
        nxt = raw[k + 1] if k + 1 < len(raw) else None
        if t.text in _SIZES:
            if nxt is None or nxt.text not in _DELIMS or nxt.text == ".":
                raise _fail(f"{t.text} must be followed by a delimiter such as ( or )", t.pos)
            k += 1
            continue
        if t.text in (r"\left", r"\right"):
            if nxt is None or nxt.text not in _DELIMS:
                raise _fail(f"{t.text} must be followed by a delimiter such as ( [ \\{{ |", t.pos)
            if nxt.text == ".":
                raise _fail(f"{t.text}. (an invisible delimiter) is not part of answers", t.pos)
            d = "|" if nxt.text in ("|", r"\vert", r"\lvert", r"\rvert") else nxt.text
            out.append(_Tok("cmd", t.text + d, t.pos))
            k += 2
            continue
        out.append(t)
        k += 1
    out.append(_Tok("end", "", end))
    return out


class _Translator:
    def __init__(self, text: str, start: int, end: int) -> None:
        self.text = text
        self.toks = _tokenize(text, start, end)
        self.i = 0
        self.depth = 0

    # ---- helpers
    @property
    def tok(self) -> _Tok:
        t = self.toks[self.i]
        if t.kind == "bad":
            raise ParseError(t.text)
        return t

    def advance(self) -> _Tok:
        t = self.tok
        self.i += 1
        return t

    def nested(self, parse: Callable[[], _T], tok: _Tok) -> _T:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise _fail(f"LaTeX nesting deeper than {MAX_DEPTH} levels", tok.pos)
        out = parse()
        self.depth -= 1
        return out

    def one_character(self) -> _Tok:
        """The current word or number as a one-character argument (``\\frac12``, ``x^2``): its
        first character; the rest stays as the next token, marked ``split``."""
        t = self.toks[self.i]
        if len(t.text) > 1:
            rest = t.text[1:]
            kind = "num" if rest[0].isdigit() or rest[0] == "." else "word"
            self.toks[self.i] = _Tok(t.kind, t.text[0], t.pos, t.split)
            self.toks.insert(self.i + 1, _Tok(kind, rest, t.pos + 1, True))
        return self.advance()

    def no_split(self, what: str, example: str) -> None:
        """Refuse when a one-character argument left the rest of its run outside (``c_12``);
        ``example`` may hold ``{run}``, the whole run (``12``)."""
        t = self.tok
        if t.split:
            run = self.text[t.pos - 1:t.pos + len(t.text)]
            raise _fail(f"{what} without braces takes only one character, so {t.text!r} would follow it "
                        f"(LaTeX prints it so): write braces, e.g. {example.replace('{run}', run)},", t.pos)

    def closer_text(self, t: _Tok) -> str:
        return "the end" if t.kind == "end" else repr(t.text)

    # ---- sequences
    def seq(self) -> _Piece:
        """Items, operators and relations up to a closer or the end."""
        parts: list[str] = []
        level = ATOM
        items = 0
        prev_num = False
        last = _Piece("", ATOM)
        prefix = ""  # signs before the next item
        while True:
            t = self.tok
            if t.kind == "end" or t.text in _CLOSERS:
                break
            if t.text in _SPACES:
                self.advance()
                continue
            if t.text in ("+", "-"):
                self.advance()
                if prefix or not parts or parts[-1] in _BINARY:  # a sign, written against what it applies to
                    prefix += t.text
                else:
                    parts.append(t.text)
                level, prev_num = SUM, False
                continue
            if t.text in _OPS:
                self.advance()
                parts.append(_OPS[t.text])
                level, prev_num = max(level, PRODUCT), False
                continue
            if t.text in _RELATIONS:
                self.advance()
                op = _RELATIONS[t.text]
                if op in ("<", ">", "=") and self.tok.text == "=":  # <= >= == typed as two characters
                    op += self.advance().text
                parts.append(op)
                level, prev_num = SUM, False
                continue
            if t.text in _LOGIC or (t.text in _TEXT and self.text_word()) \
                    or (t.text == r"\mathrm" and self.text_word() in ("and", "or")):
                parts.append(self.logic())
                level, prev_num = SUM, False
                continue
            if t.text == ",":
                self.advance()
                parts.append(",")
                level, prev_num = SUM, False
                continue
            piece = self.item()
            if piece.kind == "num" and prev_num:
                raise _fail(f"two numbers in a row ({parts[-1]} {piece.text}; LaTeX prints them as one number): "
                            "write \\cdot between them or one number", t.pos)
            if piece.kind == "frac" and parts and parts[-1] == "/":
                piece = _Piece(f"({piece.text})", ATOM)
            if not piece.text:  # an empty group {}
                continue
            parts.append(prefix + piece.text)
            prefix = ""
            items += 1
            level = max(level, piece.level, PRODUCT if items > 1 else ATOM)
            prev_num, last = piece.kind == "num", piece
        if prefix:
            parts.append(prefix)
        text = " ".join(parts).replace(" ,", ",")
        return _Piece(text, level, last.kind if items == 1 and len(parts) == 1 else "")

    def text_word(self) -> str:
        r"""The word of ``\text{word}`` (or ``\mathrm``) at the current token, or ""."""
        k = self.i
        toks = self.toks
        if (k + 3 < len(toks) and toks[k + 1].text == "{" and toks[k + 2].kind == "word"
                and toks[k + 3].text == "}"):
            return toks[k + 2].text
        return ""

    def logic(self) -> str:
        t = self.advance()
        if t.text in _LOGIC:
            return _LOGIC[t.text]
        self.advance()
        word = self.advance().text
        self.advance()
        if word not in ("and", "or"):
            raise _fail(f"{t.text}{{{word}}}: text is not part of an answer (only {t.text}{{and}} and "
                        f"{t.text}{{or}} between relations)", t.pos)
        return word

    # ---- items
    def item(self) -> _Piece:
        t = self.tok
        if t.kind == "word":
            self.advance()
            return self.name_scripts(t.text, t)
        if t.kind == "num":
            self.advance()
            return self.scripts(_Piece(t.text, ATOM, "num"), t)
        if t.text == "{":
            self.advance()
            inner = self.nested(self.seq, t)
            self.expect("}", t)
            if self.tok.text == "^" and inner.level > ATOM:
                raise _fail("'{...}^': braces do not print in LaTeX, so {a + b}^2 reads as a + b^2; "
                            "write (a + b)^2 or \\left(a + b\\right)^2", self.tok.pos)
            if not inner.text:
                return _Piece("", ATOM)
            return self.scripts(inner, t)
        if t.text in _OPENERS:
            return self.scripts(self.delimited(), t)
        if t.kind == "cmd":
            return self.command(t)
        if t.text in ("^", "_"):
            raise _fail(f"{t.text!r} without a base", t.pos)
        if t.text == "&" or t.text == "\\\\":
            raise _fail(f"{t.text!r} (a matrix column or row break) outside \\begin{{bmatrix}} ... "
                        "\\end{bmatrix}", t.pos)
        if t.text == "|":
            raise _fail("'|': write an absolute value as \\left| x \\right| or \\lvert x \\rvert", t.pos)
        if t.text == "'":
            raise _fail("a prime (') is not part of answers: write \\dot q_1 for the velocity of joint 1", t.pos)
        raise _fail(f"unexpected {t.text!r}", t.pos)

    def expect(self, closer: str, opener: _Tok) -> None:
        t = self.tok
        if t.text != closer:
            if t.kind == "end":
                raise _fail(f"unbalanced {opener.text!r}: no matching {closer!r} for it", opener.pos)
            raise _fail(f"{opener.text!r} {_at(opener.pos)} is closed by {t.text!r}, expected {closer!r},", t.pos)
        self.advance()

    def delimited(self) -> _Piece:
        """( ... ), [ ... ], \\{ ... \\}, \\left( ... \\right), \\left| ... \\right| (abs)."""
        t = self.advance()
        closer, left, right = _OPENERS[t.text]
        inner = self.nested(self.seq, t)
        self.expect(closer, t)
        if not inner.text:
            raise _fail(f"empty {t.text} {closer}", t.pos)
        return _Piece(f"{left}{inner.text}{right}", ATOM)

    def command(self, t: _Tok) -> _Piece:
        c = t.text
        if c in (r"\frac", r"\dfrac", r"\tfrac"):
            return self.scripts(self.frac(), t)
        if c == r"\sqrt":
            return self.scripts(self.sqrt(), t)
        if c in _FUNCS:
            self.advance()
            return self.function(t, _FUNCS[c])
        if c in (r"\operatorname", r"\mathrm"):
            self.advance()
            name = self.braced_word(t)
            if name in _NAMED_FUNCS:
                return self.function(t, _NAMED_FUNCS[name], f"{c}{{{name}}}")
            if c == r"\mathrm" and name == "pi":
                return self.scripts(_Piece("pi", ATOM), t)
            raise _fail(f"{c}{{{name}}} is not a function of answers (allowed: {', '.join(FUNCTIONS)})", t.pos)
        if c == r"\pi":
            self.advance()
            return self.scripts(_Piece("pi", ATOM), t)
        if c == r"\dot":
            return self.dotted(t)
        if c in (r"\ddot", r"\dddot"):
            raise _fail(f"{c} (a joint acceleration) is not a name of this checker: answers use the joint "
                        "variables q_i and velocities \\dot q_i", t.pos)
        if c[1:] in ("theta", "vartheta", "Theta"):
            raise _fail(f"{c} is not a name here: the joint variables are q_1, q_2, ... (write q_1 for "
                        "\\theta_1, \\dot q_1 for its velocity)", t.pos)
        if c[1:] in _GREEK:
            raise _fail(f"{c}: Greek letters are not names of this checker (only \\pi); write the exercise's "
                        "names, e.g. a_2, m_2, d_2, I_{c2zz}", t.pos)
        if c == r"\begin":
            raise _fail("\\begin: a LaTeX matrix is allowed only as a whole matrix entry "
                        "(\"$\\begin{bmatrix} ... \\end{bmatrix}$\")", t.pos)
        if c == "\\\\":
            raise _fail("'\\\\' (a matrix row break) outside \\begin{bmatrix} ... \\end{bmatrix}", t.pos)
        if c == r"\log":
            raise _fail("\\log: write \\ln for the natural logarithm", t.pos)
        if c == r"\circ":
            raise _fail("\\circ: angles are in radians (write \\pi/2, not 90^\\circ)", t.pos)
        if c.startswith((r"\right", r"\rvert", r"\end")):
            raise _fail(f"unmatched {c}", t.pos)
        if c in _TEXT:
            raise _fail(f"{c}{{...}}: text is not part of an answer (only {c}{{and}} and {c}{{or}} between "
                        "relations)", t.pos)
        raise ParseError(f"unknown LaTeX command {c} {_at(t.pos)}; allowed: {ALLOWED}")

    def braced_word(self, cmd: _Tok) -> str:
        """The word of ``\\operatorname{word}``."""
        toks = self.toks[self.i:self.i + 3]
        if len(toks) < 3 or toks[0].text != "{" or toks[1].kind != "word" or toks[2].text != "}":
            raise _fail(f"{cmd.text} needs a name in braces, e.g. {cmd.text}{{atan2}}", cmd.pos)
        self.i += 3
        return toks[1].text

    # ---- scripts and names
    def script_arg(self, op: _Tok) -> _Piece:
        """The argument of ^: a group or one character (``x^2``, ``x^{-1}``, ``x^\\pi``)."""
        t = self.tok
        if t.text == "{":
            self.advance()
            inner = self.nested(self.seq, t)
            self.expect("}", t)
            if not inner.text:
                raise _fail("empty exponent ^{}", op.pos)
            return inner
        if t.kind in ("num", "word"):
            c = self.one_character()
            return _Piece(c.text, ATOM)
        if t.text == r"\pi":
            self.advance()
            return _Piece("pi", ATOM)
        if t.text == r"\circ":
            raise _fail("^\\circ: angles are in radians (write \\pi/2, not 90^\\circ)", t.pos)
        if t.text in ("-", "+"):
            raise _fail(f"'^{t.text}': write the exponent in braces, e.g. ^{{{t.text}1}}", op.pos)
        if t.text in (r"\frac", r"\dfrac", r"\tfrac", r"\sqrt"):
            return self.nested(lambda: self.command(t), t)
        raise _fail(f"'^' needs an exponent: a digit, a letter or a group in braces, found "
                    f"{self.closer_text(t)}", op.pos)

    def scripts(self, base: _Piece, start: _Tok) -> _Piece:
        """``base`` with an optional superscript (subscripts only belong to names)."""
        if self.tok.text == "_":
            raise _fail("a subscript belongs to a name (a_2, q_{1}, I_{c2zz}), not to this", self.tok.pos)
        if self.tok.text != "^":
            return base
        op = self.advance()
        ex = self.script_arg(op)
        self.no_split("'^'", "^{{run}}")
        if self.tok.text in ("^", "_"):
            raise _fail(f"a second {self.tok.text!r} (double script): use braces", self.tok.pos)
        b = base.text if base.level == ATOM and base.kind != "frac" else f"({base.text})"
        e = ex.text if ex.level == ATOM else f"({ex.text})"
        return _Piece(f"{b}^{e}", POWER)

    def subscript(self, op: _Tok) -> str:
        """The subscript of a name, letters and digits (commas dropped): ``_2``, ``_{12}``, ``_{c2,zz}``."""
        t = self.tok
        if t.kind in ("num", "word"):
            c = self.one_character()
            self.no_split("'_'", "_{{run}}")
            return c.text
        if t.text != "{":
            raise _fail(f"'_' needs a subscript: a digit, a letter or a group in braces, found "
                        f"{self.closer_text(t)}", op.pos)
        self.advance()
        out = []
        while self.tok.kind in ("num", "word") or self.tok.text == ",":
            out.append(self.advance().text.replace(",", ""))
        if self.tok.text != "}":
            raise _fail("a subscript is part of a name (letters, digits and commas), e.g. q_{1}, c_{12}, "
                        f"I_{{c2,zz}}; found {self.closer_text(self.tok)}", self.tok.pos)
        self.advance()
        sub = "".join(out)
        if not sub or not sub.isalnum():
            raise _fail("a subscript must hold letters or digits, e.g. q_{1}, c_{12}", op.pos)
        return sub

    def name_scripts(self, name: str, start: _Tok, *, dotted: bool = False, allow_power: bool = True) -> _Piece:
        """A name with its subscript (joined: a_2 -> a2, I_{c2zz} -> I_c2zz) and superscript."""
        sub = sup = None
        while self.tok.text in ("_", "^"):
            op = self.tok
            if op.text == "_":
                if sub is not None:
                    raise _fail("a second '_' (double subscript): write one subscript, e.g. I_{c2zz}", op.pos)
                self.advance()
                sub = self.subscript(op)
            else:
                if sup is not None:
                    raise _fail("a second '^' (double superscript): use braces", op.pos)
                if not allow_power:
                    return self._ambiguous_power(op)
                self.advance()
                sup = self.script_arg(op)
                self.no_split("'^'", "^{{run}}")
        if sub is not None:
            name = name + sub if sub.isdigit() else f"{name}_{sub}"
        if dotted and not re.fullmatch(r"qd\d+", name):
            raise _fail("\\dot: only joint velocities are dotted names here: write \\dot q_1 (the velocity qd1 "
                        "of joint 1)", start.pos)
        if sup is None:
            return _Piece(name, ATOM)
        return _Piece(f"{name}^{sup.text if sup.level == ATOM else f'({sup.text})'}", POWER)

    def _ambiguous_power(self, op: _Tok) -> _Piece:
        raise _fail("the power of an unparenthesised function argument (\\cos q_1^2) is ambiguous: write "
                    "\\cos^2 q_1 or \\cos(q_1^2)", op.pos)

    def dotted(self, t: _Tok) -> _Piece:
        """``\\dot q_1``, ``\\dot{q}_1``, ``\\dot{q_1}`` -> qd1."""
        self.advance()
        a = self.tok
        if a.text == "{":
            self.advance()
            w = self.tok
            if w.kind == "cmd" and w.text[1:] in _GREEK:
                return self.command(w)
            if w.kind != "word":
                raise _fail("\\dot{...}: write \\dot{q}_1 (the velocity qd1 of joint 1)", t.pos)
            self.advance()
            inner = self.name_scripts(w.text, w, allow_power=False)
            self.expect("}", a)
            base = inner.text
        elif a.kind == "word":
            base = self.one_character().text
        elif a.kind == "cmd" and a.text[1:] in _GREEK:
            return self.command(a)
        else:
            raise _fail("\\dot needs a name: write \\dot q_1 (the velocity qd1 of joint 1)", t.pos)
        m = re.fullmatch(r"q(\d*)", base)
        if m is None:
            raise _fail(f"\\dot{{{base}}}: only joint velocities are dotted names here: write \\dot q_1 (the "
                        "velocity qd1 of joint 1)", t.pos)
        self.no_split("\\dot", "\\dot{q}_1")
        if m.group(1) and self.tok.text == "_":
            raise _fail("\\dot: a second subscript", self.tok.pos)
        return self.name_scripts("qd" + m.group(1), t, dotted=True)

    # ---- commands with arguments
    def group_arg(self, cmd: _Tok, what: str) -> _Piece:
        """One argument of \\frac or \\sqrt: a group in braces or one character (or \\pi)."""
        t = self.tok
        if t.text == "{":
            self.advance()
            inner = self.nested(self.seq, t)
            self.expect("}", t)
            if inner.text:
                return inner
        elif t.kind in ("num", "word"):
            c = self.one_character()
            return _Piece(c.text, ATOM, "num" if c.kind == "num" else "")
        elif t.text == r"\pi":
            self.advance()
            return _Piece("pi", ATOM)
        raise _fail(f"{cmd.text} needs {what}", cmd.pos)

    def frac(self) -> _Piece:
        t = self.advance()
        what = f"two arguments, {t.text}{{numerator}}{{denominator}}"
        num = self.group_arg(t, what)
        den = self.group_arg(t, what)
        self.no_split(t.text, f"{t.text}{{1}}{{2}}")
        n = num.text if num.level < SUM else f"({num.text})"
        d = den.text if den.level <= POWER and den.kind != "frac" else f"({den.text})"
        return _Piece(f"{n}/{d}", PRODUCT, "frac")

    def sqrt(self) -> _Piece:
        t = self.advance()
        root = None
        if self.tok.text == "[":
            self.advance()
            r = self.tok
            if r.kind != "num" or not r.text.isdigit() or not 2 <= int(r.text) <= 12:
                raise _fail("\\sqrt[n]{x}: n must be a whole number 2..12", r.pos)
            self.advance()
            if self.tok.text != "]":
                raise _fail("\\sqrt[n]{x}: expected ']' after n", self.tok.pos)
            self.advance()
            root = int(r.text)
        arg = self.group_arg(t, "an argument, \\sqrt{x}")
        self.no_split("\\sqrt", "\\sqrt{{run}}")
        if root is None:
            return _Piece(f"sqrt({arg.text})", ATOM)
        return _Piece(f"({arg.text})^(1/{root})", POWER)

    def function(self, t: _Tok, func: str, shown: str = "") -> _Piece:
        r"""``\cos x``, ``\cos(x)``, ``\sin^2 x``, ``\operatorname{atan2}(y, x)``."""
        shown = shown or t.text
        power = None
        if func == "atan" and self.tok.kind == "num" and self.tok.text == "2" and self.tok.pos == t.pos + len(t.text) \
                and self.toks[self.i + 1].text in _OPENERS:  # \arctan2(y, x)
            self.advance()
            func = "atan2"
        if self.tok.text == "^":
            op = self.advance()
            power = self.script_arg(op)
            self.no_split("'^'", f"{shown}^{{2}}")
            if power.text.replace(" ", "") in ("-1", "(-1)"):
                raise _fail(f"{shown}^{{-1}} is ambiguous (the inverse function or 1/{shown}): write "
                            f"\\arc{shown[1:]} or 1/{shown}", op.pos)
        a = self.tok
        if a.text in _OPENERS or a.text == "{":
            if a.text == "{":
                self.advance()
                inner = self.nested(self.seq, a)
                self.expect("}", a)
                if not inner.text:
                    raise _fail(f"{shown}{{}}: empty argument", a.pos)
                arg = inner.text
            else:
                piece = self.delimited()
                arg = piece.text[1:-1] if piece.text.startswith("(") else piece.text
            call = _Piece(f"{func}({arg})", ATOM)
            if power is not None:
                if self.tok.text == "^":
                    raise _fail(f"a second power of {shown}", self.tok.pos)
                return _Piece(f"{call.text}^{power.text if power.level == ATOM else f'({power.text})'}", POWER)
            return self.scripts(call, t)
        if a.kind == "word":
            self.advance()
            arg_piece = self.name_scripts(a.text, a, allow_power=False)
        elif a.text == r"\dot":
            arg_piece = self.dotted(a)
            if self.tok.text == "^":
                self._ambiguous_power(self.tok)
        elif a.text == r"\pi":
            self.advance()
            arg_piece = _Piece("pi", ATOM)
            if self.tok.text == "^":
                self._ambiguous_power(self.tok)
        elif a.kind == "cmd" and a.text[1:] in _GREEK:
            return self.command(a)
        else:
            raise _fail(f"{shown}: without parentheses the argument of {shown} must be one name such as q_1; "
                        f"write {shown}(...)", t.pos)
        if self.tok.text == "_":
            raise _fail("a second subscript", self.tok.pos)
        call = _Piece(f"{func}({arg_piece.text})", ATOM)
        if power is None:
            return call
        return _Piece(f"{call.text}^{power.text if power.level == ATOM else f'({power.text})'}", POWER)

    # ---- entry point
    def translate(self) -> str:
        piece = self.seq()
        t = self.tok
        if t.kind != "end":
            raise _fail(f"unmatched {t.text!r}", t.pos)
        return piece.text


def _content(src: str, limit: int) -> tuple[int, int]:
    if len(src) > limit:
        raise ParseError(f"LaTeX expression is {len(src)} characters long (limit {limit})")
    return latex_span(src) or (0, len(src))


def latex_to_text(src: str) -> str:
    r"""The plain-syntax text (:mod:`cases.exercises.parser`) of the LaTeX ``src``, e.g.
    ``$\frac{1}{2} m_2 l_1^2$`` -> ``1/2 m2 l1^2``; ``src`` may be wrapped in ``$...$``,
    ``$$...$$``, ``\(...\)`` or ``\[...\]`` (see the module docstring for what is accepted).

    Raises :class:`~cases.exercises.parser.ParseError` with one line naming the command or
    character and its position in ``src`` (1-based)."""
    start, end = _content(src, MAX_CHARS)
    return _Translator(src, start, end).translate()


def split_matrix(src: str) -> list[list[str]] | None:
    r"""The cells of a whole-matrix LaTeX entry, row by row, each as ``$cell$``, or None when
    ``src`` is not LaTeX holding a matrix environment.

    Accepted: ``$\begin{bmatrix} a & b \\ c & d \end{bmatrix}$`` with ``bmatrix``, ``pmatrix``
    or ``matrix``, optionally inside ``\left[ ... \right]`` or ``\left( ... \right)`` (SymPy's
    ``latex()``); a trailing ``\\`` before ``\end`` is ignored. Raises ParseError (one line)
    for ``vmatrix`` (a determinant), other environments, nested matrices, a missing
    ``\end``, or anything after it."""
    span = latex_span(src) if isinstance(src, str) else None
    if span is None or r"\begin" not in src:
        return None
    if len(src) > MAX_MATRIX_CHARS:
        raise ParseError(f"LaTeX matrix is {len(src)} characters long (limit {MAX_MATRIX_CHARS})")
    toks = _tokenize(src, *span)
    bad = next((t for t in toks if t.kind == "bad"), None)
    if bad is not None:
        raise ParseError(bad.text)
    k = 0
    outer = None
    if toks[0].text in (r"\left[", r"\left("):
        outer = _OPENERS[toks[0].text][0]
        k = 1
    if toks[k].text != r"\begin":
        return None

    def env_at(j: int, cmd: str) -> str:
        if not (j + 3 < len(toks) and toks[j + 1].text == "{" and toks[j + 2].kind == "word"
                and toks[j + 3].text == "}"):
            raise _fail(f"{cmd} needs an environment name in braces, e.g. {cmd}{{bmatrix}}", toks[j].pos)
        return toks[j + 2].text

    begin = toks[k]
    env = env_at(k, r"\begin")
    if env in ("vmatrix", "Vmatrix"):
        raise _fail(f"\\begin{{{env}}} is a determinant, not a matrix: write \\begin{{bmatrix}}", begin.pos)
    if env not in _MATRIX_ENVS:
        raise _fail(f"unknown LaTeX environment {env!r} (allowed: bmatrix, pmatrix, matrix)", begin.pos)
    k += 4
    rows: list[list[str]] = [[]]
    cell_start = toks[k].pos
    depth = 0
    while True:
        t = toks[k]
        if t.kind == "end":
            raise _fail(f"\\begin{{{env}}} has no \\end{{{env}}}", begin.pos)
        if t.text == "{":
            depth += 1
        elif t.text == "}":
            depth -= 1
        elif t.text == r"\begin":
            raise _fail("a matrix inside a matrix is not part of answers", t.pos)
        elif depth == 0 and t.text in ("&", "\\\\", r"\end"):
            rows[-1].append(src[cell_start:t.pos].strip())
            if t.text == r"\end":
                break
            if t.text == "\\\\":
                rows.append([])
            cell_start = t.pos + len(t.text)
        k += 1
    closing = env_at(k, r"\end")
    if closing != env:
        raise _fail(f"\\begin{{{env}}} {_at(begin.pos)} is closed by \\end{{{closing}}}", toks[k].pos)
    k += 4
    if outer is not None:
        if toks[k].text != outer:
            raise _fail(f"expected {outer} after \\end{{{env}}}, found {toks[k].text or 'the end'}", toks[k].pos)
        k += 1
    if toks[k].kind != "end":
        raise _fail(f"{toks[k].text!r} after \\end{{{env}}}: the matrix must be the whole entry", toks[k].pos)
    if len(rows) > 1 and rows[-1] == [""]:  # a trailing \\ before \end
        rows.pop()
    return [[f"${cell}$" for cell in row] for row in rows]
