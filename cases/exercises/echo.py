"""How each entry of an answer was read (``robocheck exercise check --show-parsed``).

The parser reads the slides' notation: juxtaposition is multiplication (``2 a2 c2``), the
shorthand ``c12`` is cos(q1 + q2), ``x -1`` is a subtraction and ``a/b c`` is (a/b)*c. The
echo prints each parsed tree back with every operator explicit, so a student sees what was
checked:

- :func:`explicit`: ``*`` for every product, ``/`` for division (a denominator that is a
  product or a sum in parentheses), ``^`` for powers, shorthand expanded (``cos(q1 + q2)``),
  numbers exact (``1/2``), and parentheses wherever the grouping matters and around a
  negative factor (``(-a2)*s2``); nothing else is added, so the text parses back to the same
  tree (:func:`cases.exercises.parser.parse_expression`; a parenthesis never adds a node);
- :func:`explicit_condition`: relations joined by ``and`` / ``or`` (a chain ``0 < x < 1`` as
  two relations);
- :func:`answer_lines`: one line per definition and per expression of every entry,
  ``B[1,1]: a1 + 2 a2 c2  ->  a1 + 2*a2*cos(q2)``.
"""

from __future__ import annotations

from fractions import Fraction

from cases.exercises.answer_files import Answer
from cases.exercises.parser import Call, Condition, Node, Num, Parsed, Pow, Prod, Relation, Sum, Sym

ARROW = "  ->  "


def _number(v: Fraction) -> str:
    return str(v.numerator) if v.denominator == 1 else f"{v.numerator}/{v.denominator}"


def _plain_number(x: Node) -> bool:
    """A number that needs no parentheses anywhere: a whole number >= 0."""
    return isinstance(x, Num) and x.value.denominator == 1 and x.value >= 0


def _negation(x: Node) -> bool:
    """A unary minus: the one-term Sum of the parser."""
    return isinstance(x, Sum) and len(x.terms) == 1 and x.terms[0][0] == -1


def _atom(x: Node) -> str:
    """``x`` where only a primary stands: the base of a power."""
    if isinstance(x, Sym):
        return x.name
    if isinstance(x, Call):
        return f"{x.func}({', '.join(explicit(a) for a in x.args)})"
    if isinstance(x, Num) and _plain_number(x):
        return _number(x.value)
    return f"({explicit(x)})"


def _power(x: Node) -> str:
    """``x`` where a power may stand: a factor of a product (numerator or denominator) or the
    operand of a unary minus; sums, products, negative and fractional numbers in parentheses."""
    if isinstance(x, Pow):
        e = x.exp
        return f"{_atom(x.base)}^{_number(e) if e.denominator == 1 and e > 0 else f'({_number(e)})'}"
    return _atom(x)


def _product(x: Node) -> str:
    """``x`` as a term of a sum: a product written with ``*`` and ``/``."""
    if isinstance(x, Prod):
        out = ""
        for k, (e, f) in enumerate(x.factors):
            s = _power(f)
            if k == 0:
                out = s if e == 1 else f"1/{s}"
            else:
                out += f"*{s}" if e == 1 else f"/{s}"
        return out
    if isinstance(x, Num):
        return _number(x.value) if x.value >= 0 else f"({_number(x.value)})"
    return _power(x)


def _negated(x: Node) -> str:
    """``-x`` as the parser reads it: '-' applies to a power or a primary only."""
    return f"-{_power(x)}"


def explicit(node: Node) -> str:
    """``node`` with explicit operators and the parentheses its grouping needs (module docstring):
    ``x -1`` -> ``x - 1``, ``2 a2 c2`` -> ``2*a2*cos(q2)``, ``a/b c`` -> ``a/b*c``,
    ``a/(b c)`` -> ``a/(b*c)``, ``-a b`` -> ``(-a)*b``."""
    if isinstance(node, Sum):
        if _negation(node):
            return _negated(node.terms[0][1])
        out = ""
        for k, (s, t) in enumerate(node.terms):
            if k == 0:
                if s == -1:
                    out = _negated(t)
                elif isinstance(t, Sum) and _negation(t):  # -a + b
                    out = _negated(t.terms[0][1])
                else:
                    out = _term(t)
            else:
                out += f" + {_term(t)}" if s == 1 else f" - {_term(t)}"
        return out
    if isinstance(node, Num):
        return _number(node.value)
    return _product(node)


def _term(x: Node) -> str:
    """A term of a sum after the first: nested sums (a unary minus too) in parentheses."""
    if isinstance(x, Sum):
        return f"({explicit(x)})"
    return _product(x)


def explicit_condition(cond: Condition) -> str:
    """A condition with explicit expressions: relations joined by ``and``, branches by ``or``."""
    return " or ".join(" and ".join(_relation(r) for r in conj) for conj in cond.branches)


def _relation(r: Relation) -> str:
    return f"{explicit(r.lhs)} {r.op} {explicit(r.rhs)}"


def _written(text: str) -> str:
    """The source as written, on one line."""
    return " ".join(text.split()) if any(ch in text for ch in "\n\r\t") else text


def _line(label: str, p: Parsed) -> str:
    return f"{label}: {_written(p.text)}{ARROW}{explicit(p.node)}" if p.text else f"{label}: {explicit(p.node)}"


def answer_lines(answer: Answer) -> list[str]:
    """How every entry of ``answer`` was read: definitions first (``definition k: a2 s2  ->
    a2*sin(q2)``), then each entry in the exercise's order, one line per expression
    (``B[1,2]``; ``B`` for a 1 x 1 entry, ``g[2]`` for a vector, ``dh[1,2]`` for a DH table,
    ``solutions[2,1]``), conditions on one line, text entries as "(free text, not checked)"."""
    lines = [_line(f"definition {name}", p) for name, p in answer.definitions.items()]
    for spec in answer.exercise.entries:
        key = spec.key
        if key in answer.unreadable:
            lines.append(f"{key}: (unreadable: {answer.unreadable[key]})")
            continue
        if key not in answer.values:
            lines.append(f"{key}: (not answered)")
            continue
        value = answer.values[key]
        if spec.kind == "text":
            lines.append(f"{key}: (free text, not checked)")
        elif spec.kind == "condition":
            text = getattr(value, "text", "")
            shown = explicit_condition(value)
            lines.append(f"{key}: {_written(text)}{ARROW}{shown}" if text else f"{key}: {shown}")
        else:
            rows: list[list[Parsed]] = value
            vector = spec.kind in ("matrix", "factorisation") and 1 in spec.shape
            for i, row in enumerate(rows):
                for j, p in enumerate(row):
                    if vector and spec.shape == (1, 1):
                        label = key
                    elif vector:
                        label = f"{key}[{i + j + 1}]"
                    else:
                        label = f"{key}[{i + 1},{j + 1}]"
                    lines.append(_line(label, p))
    return lines
