"""The echo of how an answer was read (cases/exercises/echo.py, ``--show-parsed``).

Expected values: the explicit forms below are written by hand from the parser's grammar
(juxtaposition is a product, ``a/b c`` is (a/b)*c, ``c12`` is cos(q1 + q2)); the property tests
are round trips: a random tree printed by :func:`explicit` and parsed again must give the
same tree (for trees the parser itself builds), or the same SymPy expression (for any tree,
e.g. with fractions, which the parser folds differently).
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cases.exercises.answer_files import load_answer
from cases.exercises.echo import answer_lines, explicit, explicit_condition
from cases.exercises.evaluation import to_sympy
from cases.exercises.loading import ANSWERS_DIR, load_exercise
from cases.exercises.parser import (
    FUNCTIONS,
    Call,
    Namespace,
    Node,
    Num,
    Pow,
    Prod,
    Sum,
    Sym,
    free_names,
    parse_condition,
    parse_expression,
)

NS = Namespace(n=3, parameters=("a", "b", "c", "x", "a1", "a2", "a3", "m2", "d2"))


def read(text: str) -> str:
    return explicit(parse_expression(text, NS).node)


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("x -1", "x - 1"),
        ("x - 1", "x - 1"),
        ("2 a2 c2", "2*a2*cos(q2)"),
        ("a1 + 2 a2 c2", "a1 + 2*a2*cos(q2)"),
        ("a/b c", "a/b*c"),
        ("a/(b c)", "a/(b*c)"),
        ("a/b/c", "a/b/c"),
        ("a/(b/c)", "a/(b/c)"),
        ("-a b", "(-a)*b"),
        ("-(a b)", "-(a*b)"),
        ("-a^2", "-a^2"),
        ("(-a)^2", "(-a)^2"),
        ("a - -b", "a - (-b)"),
        ("a + (b + c)", "a + (b + c)"),
        ("a - (b - c)", "a - (b - c)"),
        ("c12", "cos(q1 + q2)"),
        ("s123 c1", "sin(q1 + q2 + q3)*cos(q1)"),
        ("1/2 m2 d2^2", "1/2*m2*d2^2"),
        ("0.5 m2", "(1/2)*m2"),
        ("9.81 m2", "(981/100)*m2"),
        ("x^-1", "x^(-1)"),
        ("x^0.5", "x^(1/2)"),
        ("x^2^2", "x^4"),
        ("(x^2)^3", "(x^2)^3"),
        ("a^2 b", "a^2*b"),
        ("(a b)^2", "(a*b)^2"),
        ("-a2 s2 (qd1 + qd2)", "(-a2)*sin(q2)*(qd1 + qd2)"),
        ("atan2(sqrt(x^2 + a^2), -b)", "atan2(sqrt(x^2 + a^2), -b)"),
        ("2 pi", "2*pi"),
        ("$a_1 + 2 a_2 \\cos q_2$", "a1 + 2*a2*cos(q2)"),
        ("$\\frac{1}{2} m_2 d_2^2$", "1/2*m2*d2^2"),
    ],
)
def test_explicit_shows_the_grouping(text, shown):
    assert read(text) == shown


def test_a_subtraction_is_visibly_a_subtraction():
    p = parse_expression("x -1", NS)
    assert p.node == Sum(((1, Sym("x")), (-1, Num(Fraction(1)))))
    assert " - " in explicit(p.node)


def test_explicit_condition():
    cond = parse_condition("0 < a < 1 and b > 0 or a = 2", NS)
    assert explicit_condition(cond) == "0 < a and a < 1 and b > 0 or a = 2"
    assert parse_condition(explicit_condition(cond), NS) == cond
    assert explicit_condition(parse_condition("a1 a3 - a2^2 > 0", NS)) == "a1*a3 - a2^2 > 0"


# --------------------------------------------------------------------------- answer lines


def write(tmp_path: Path, exercise: str, body: str) -> Path:
    path = tmp_path / "a.toml"
    path.write_text(f'exercise = "{exercise}"\n{body}', encoding="utf-8")
    return path


def test_answer_lines_of_the_2r_arm(tmp_path):
    body = ('[definitions]\nk = "a2 s2"\n[answer]\n'
            'B = [["a1 + 2 a2 c2", "a3 + a2 c2"], ["a3 + a2 c2", "a3"]]\n'
            'C = [["-k qd2", "-k (qd1 + qd2)"], ["k qd1", "0"]]\n'
            "g = ['$a_4 \\cos q_1 + a_5 c_{12}$', \"a5 c12\"]\n")
    answer = load_answer(write(tmp_path, "dynamics_deluca_2r", body), load_exercise("dynamics_deluca_2r"))
    lines = answer_lines(answer)
    assert lines == [
        "definition k: a2 s2  ->  a2*sin(q2)",
        "B[1,1]: a1 + 2 a2 c2  ->  a1 + 2*a2*cos(q2)",
        "B[1,2]: a3 + a2 c2  ->  a3 + a2*cos(q2)",
        "B[2,1]: a3 + a2 c2  ->  a3 + a2*cos(q2)",
        "B[2,2]: a3  ->  a3",
        "C[1,1]: -k qd2  ->  (-k)*qd2",
        "C[1,2]: -k (qd1 + qd2)  ->  (-k)*(qd1 + qd2)",
        "C[2,1]: k qd1  ->  k*qd1",
        "C[2,2]: 0  ->  0",
        "g[1]: $a_4 \\cos q_1 + a_5 c_{12}$  ->  a4*cos(q1) + a5*cos(q1 + q2)",
        "g[2]: a5 c12  ->  a5*cos(q1 + q2)",
    ]


def test_answer_lines_of_conditions_text_dh_solutions_and_scalars(tmp_path):
    q1 = load_answer(ANSWERS_DIR / "deluca_q1.toml", load_exercise("deluca_q1"))
    lines = answer_lines(q1)
    assert lines[0].startswith("condition: ") and lines[0].endswith("d2 = 0")
    assert "meaning: (free text, not checked)" in lines
    assert "c[2]: 0  ->  0" in lines
    dh = answer_lines(load_answer(ANSWERS_DIR / "dh_fk_anthropomorphic.toml", load_exercise("dh_fk_anthropomorphic")))
    assert "dh[1,2]: pi/2  ->  pi/2" in dh and "T30[1,4]: c1 (a2 c2 + a3 c23)  ->  cos(q1)*(a2*cos(q2) + " \
        "a3*cos(q2 + q3))" in dh
    ik = answer_lines(load_answer(ANSWERS_DIR / "ik_spherical_wrist.toml", load_exercise("ik_spherical_wrist")))
    assert "solutions[2,2]: atan2(-sqrt(r13^2 + r23^2), r33)  ->  atan2(-sqrt(r13^2 + r23^2), r33)" in ik
    m11 = load_exercise("stanford_m11")
    one = load_answer(write(tmp_path, "stanford_m11", '[answer]\nm11_link1 = "I1yy + m1 (cx1^2 + cz1^2)"\n'), m11)
    lines = answer_lines(one)
    assert "m11_link1: I1yy + m1 (cx1^2 + cz1^2)  ->  I1yy + m1*(cx1^2 + cz1^2)" in lines
    assert "m11: (not answered)" in lines
    assert len(lines) == len(m11.entries)


# --------------------------------------------------------------------------- round trips

NAMES = ("q1", "q2", "qd1", "a", "b", "a2", "m2", "pi")
EXPONENTS = tuple(Fraction(k) for k in ("1", "2", "3", "-1", "-2", "1/2", "-1/2", "1/3", "3/2"))
ONE_ARG = tuple(f for f, k in FUNCTIONS.items() if k == 1)


def _has_name(x: Node) -> bool:
    return bool(free_names(x))


def _value(x: Node) -> Fraction | None:
    """The exact value of a tree of numbers only (None if it has a name or a function)."""
    if isinstance(x, Num):
        return x.value
    if isinstance(x, Sum):
        total = Fraction(0)
        for s, t in x.terms:
            v = _value(t)
            if v is None:
                return None
            total += s * v
        return total
    if isinstance(x, Prod):
        out = Fraction(1)
        for e, f in x.factors:
            v = _value(f)
            if v is None or (v == 0 and e == -1):
                return None
            out = out * v if e == 1 else out / v
        return out
    return None


def _divisible(x: Node) -> bool:
    """No denominator of ``x`` that is a number equal to 0 (the parser refuses 1/0)."""
    stack = [x]
    while stack:
        y = stack.pop()
        if isinstance(y, Prod):
            for e, f in y.factors:
                if e == -1 and not _has_name(f) and _value(f) in (0, None):
                    return False
                stack.append(f)
        elif isinstance(y, Sum):
            stack.extend(t for _, t in y.terms)
        elif isinstance(y, Call):
            stack.extend(y.args)
        elif isinstance(y, Pow):
            stack.append(y.base)
    return True


def _trees(numbers: st.SearchStrategy[Fraction], parser_shape: bool) -> st.SearchStrategy[Node]:
    """Small random trees. ``parser_shape``: only shapes the parser builds (a sum's first sign
    and a product's first exponent are +1, a one-term sum is a unary minus, numbers are whole
    and >= 0); otherwise any signs, exponents and rational numbers."""
    leaf = st.one_of(st.sampled_from(NAMES).map(Sym), numbers.map(Num))
    first = st.just(1) if parser_shape else st.sampled_from((1, -1))

    def extend(kids: st.SearchStrategy[Node]) -> st.SearchStrategy[Node]:
        signed = st.tuples(st.sampled_from((1, -1)), kids)
        sums = st.builds(lambda s, a, rest: Sum(((s, a), *rest)), first, kids, st.lists(signed, min_size=1, max_size=2))
        minus = kids.map(lambda a: Sum(((-1, a),)))
        prods = st.builds(lambda e, a, rest: Prod(((e, a), *rest)), first, kids,
                          st.lists(signed, min_size=1, max_size=2))
        pows = st.builds(Pow, kids.filter(_has_name), st.sampled_from(EXPONENTS))
        calls = st.one_of(st.builds(lambda f, a: Call(f, (a,)), st.sampled_from(ONE_ARG), kids),
                          st.builds(lambda a, b: Call("atan2", (a, b)), kids, kids))
        return st.one_of(sums, minus, prods, pows, calls)

    return st.recursive(leaf, extend, max_leaves=8).filter(_divisible)


def _sympy(x: Node) -> sp.Expr:
    return to_sympy(x, {n: sp.Symbol(n) for n in free_names(x)})


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(_trees(st.integers(0, 9).map(Fraction), parser_shape=True))
def test_explicit_parses_back_to_the_same_tree(tree):
    text = explicit(tree)
    assert parse_expression(text, NS).node == tree, text


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(_trees(st.fractions(-5, 5, max_denominator=4), parser_shape=False))
def test_explicit_parses_back_to_the_same_expression(tree):
    text = explicit(tree)
    a, b = _sympy(tree), _sympy(parse_expression(text, NS).node)
    assert a == b or sp.simplify(a - b) == 0, text


def _reads_back(node: Node, ns: Namespace) -> bool:
    """The same tree, or (for decimal numbers, Num(3/10) printed as 3/10) the same SymPy expression."""
    again = parse_expression(explicit(node), ns).node
    return again == node or _sympy(again) == _sympy(node)


def test_explicit_round_trips_the_bundled_answers():
    """Every expression of every bundled answer reads back to its own tree (or expression)."""
    count = 0
    for path in sorted(ANSWERS_DIR.glob("*.toml")):
        exercise = load_exercise(path.name.split(".")[0])
        answer = load_answer(path, exercise)
        ns = exercise.all_names()
        ns.derived.update({k: p.size for k, p in answer.definitions.items()})
        for name, p in answer.definitions.items():
            assert _reads_back(p.node, ns), name
            count += 1
        for spec in exercise.entries:
            value = answer.values.get(spec.key)
            if spec.kind == "condition" and value is not None:
                assert parse_condition(explicit_condition(value), ns) == value
                count += 1
            elif isinstance(value, list):
                for row in value:
                    for p in row:
                        assert _reads_back(p.node, ns), p.text
                        count += 1
    assert count > 200
