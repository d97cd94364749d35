"""Hints of the exercise checker in the notation of the slides (issue 16).

Every wrong answer here is built in the test from the bundled correct answer (or from the
slides' formulae) with one planted mistake, so the hint it must get is known from its
construction; the expected texts are written by hand from the slides (De Luca, seed 000:
a1 = I_c1zz + m1 d1^2 + I_c2zz + m2 d2^2 + m2 l1^2, a2 = m2 l1 d2, ..., B = [[a1 + 2 a2 c2,
a3 + a2 c2], [a3 + a2 c2, a3]], C = [[-a2 s2 qd2, -a2 s2 (qd1 + qd2)], [a2 s2 qd1, 0]];
Siciliano 2.9.4 and 3.1 for T_3^0 and the planar Jacobian), and the names a counterexample
must show are those the element depends on in those formulae. The printed expressions are
checked by round trip: the answer parser reads them back to the same expression, decided
by the trigonometric canonical form (or ``sympy.simplify`` outside its class), never by
comparing with printed strings.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from cases.exercises.answer_files import load_answer
from cases.exercises.checking import check_answer, format_result
from cases.exercises.derive import derive
from cases.exercises.evaluation import to_sympy
from cases.exercises.hints import show, tidy
from cases.exercises.loading import ANSWERS_DIR, exercise_names, load_exercise
from cases.exercises.parser import Namespace, parse_expression
from cases.exercises.reference import Reference
from cases.exercises.results import CORRECT, WRONG, CheckResult
from cases.exercises.trig_canonical import canonical, simplify_is_zero

SYMBOLIC_EXERCISES = [n for n in exercise_names() if load_exercise(n).model.links]


# --------------------------------------------------------------------------- helpers


def _planted(tmp_path: Path, exercise: str, old: str, new: str, count: int = 1) -> CheckResult:
    """The bundled correct answer of ``exercise`` with ``old`` replaced by ``new`` (it must occur)."""
    src = (ANSWERS_DIR / f"{exercise}.toml").read_text()
    assert src.count(old) >= count, (old, src)
    p = tmp_path / f"{exercise}.planted.toml"
    p.write_text(src.replace(old, new, count))
    return check_answer(load_answer(p, load_exercise(exercise)))


def _answer(tmp_path: Path, exercise: str, body: str, exercise_file: Path | None = None) -> CheckResult:
    p = tmp_path / "answer.toml"
    p.write_text(f'exercise = "{exercise}"\n[answer]\n{body}', encoding="utf-8")
    return check_answer(load_answer(p, load_exercise(exercise_file or exercise)))


def _finding(res: CheckResult, key: str, where: str):
    e = res.entry(key)
    found = [f for f in e.wrong_findings if f.where == where]
    assert found, (key, where, format_result(res))
    return found[0]


def _point(counterexample: str) -> dict[str, float]:
    """The sample of a counterexample 'at q2=0.3, a1=1.2 (admissible): ...' as {name: value}."""
    where = counterexample.removeprefix("at ").split(":")[0]
    where = re.sub(r"\s*\((not )?admissible\)$", "", where)
    return {k: float(v) for k, v in (kv.split("=") for kv in where.split(", "))}


def _values(counterexample: str) -> dict[str, float]:
    """'yours 1.5, reference 2' after the colon of a counterexample."""
    tail = counterexample.split(": ", 1)[1]
    return {k: float(v) for k, v in (part.split(" ") for part in tail.split(", "))}


# --------------------------------------------------------------------------- the notation itself


q1, q2, q3 = sp.symbols("q1:4", real=True)
qd1, qd2 = sp.symbols("qd1 qd2", real=True)
a1, a2, a3, l1, d1, d2, m1, m2, g0 = sp.symbols("a1 a2 a3 l1 d1 d2 m1 m2 g0", real=True)
Ic1, Ic2 = sp.symbols("I_c1zz I_c2zz", real=True)
QS = [q1, q2, q3]
NS = Namespace(3, True, ("a1", "a2", "a3", "l1", "d1", "d2", "m1", "m2", "g0", "I_c1zz", "I_c2zz"))
TABLE = {str(s): s for s in (q1, q2, q3, qd1, qd2, a1, a2, a3, l1, d1, d2, m1, m2, g0, Ic1, Ic2)}
HALF = sp.Rational(1, 2)


@pytest.mark.parametrize(
    ("expr", "text"),
    [
        (m2 * d2**2, "m2 d2^2"),  # the parallel-axis term of the slides
        (a1 + 2 * a2 * sp.cos(q2), "a1 + 2 a2 c2"),  # b_11
        (-a2 * sp.sin(q2) * qd2, "-a2 s2 qd2"),  # c_11
        (-a2 * sp.sin(q2) * (qd1 + qd2), "-a2 s2 (qd1 + qd2)"),  # c_12
        (HALF * m2 * l1**2, "1/2 m2 l1^2"),
        (m2 * l1 * d2, "m2 l1 d2"),  # a2, the slides' order: mass, then lengths by joint
        (g0 * (m1 * d1 + m2 * l1), "g0 (m1 d1 + m2 l1)"),  # a4
        (Ic1 + m1 * d1**2 + Ic2 + m2 * d2**2 + m2 * l1**2, "m1 d1^2 + m2 l1^2 + m2 d2^2 + I_c1zz + I_c2zz"),
        (-a1 * sp.sin(q1) - a2 * sp.sin(q1 + q2) - a3 * sp.sin(q1 + q2 + q3), "-a1 s1 - a2 s12 - a3 s123"),
        (sp.cos(q1) * (a2 * sp.cos(q2) + a3 * sp.cos(q2 + q3)), "c1 (a2 c2 + a3 c23)"),
        (-m2 * l1 / m1, "-m2 l1/m1"),  # the counterweight of Q2
        (a2 / (2 * m1), "a2/(2 m1)"),
        (q1 + sp.pi / 2, "q1 + pi/2"),
        (-sp.pi / 2, "-pi/2"),
        (1 - 2 * sp.sin(q2) ** 2, "1 - 2 s2^2"),
        (HALF * a1 * qd1**2 + a3 * qd1 * qd2, "1/2 a1 qd1^2 + a3 qd1 qd2"),
        (sp.cos(2 * q2) + sp.sin(q1 - q2), "sin(q1 - q2) + cos(2 q2)"),  # by joint
        (sp.atan2(sp.sqrt(a1**2 + a2**2), a3), "atan2(sqrt(a1^2 + a2^2), a3)"),
        ((m1 + m2) ** sp.Rational(3, 2), "(m1 + m2)^(3/2)"),
    ],
)
def test_show_writes_the_slides_notation(expr, text):
    assert show(expr, QS) == text
    back = to_sympy(parse_expression(text, NS).node, TABLE)
    assert sp.simplify(back - expr) == 0


def _same(back: sp.Expr, e: sp.Expr, qs: list[sp.Symbol]) -> bool:
    form = canonical(back - e, qs)
    return form == {} if form is not None else bool(simplify_is_zero(back - e, 5.0))


def _closed_forms(name: str) -> list[sp.Expr]:
    """Every reference closed form of an exercise: its entries' matrices, its DH rows and the
    quantities ``robocheck exercise derive`` prints for it (with and without coefficients)."""
    ex = load_exercise(name)
    ref = Reference(ex)
    out: list[sp.Expr] = []
    for spec in ex.entries:
        if spec.kind == "matrix":
            out += list(ref.matrix(spec))
    out += [x for row in ref.dh_rows() for x in row]
    for quantity in ("B", "C", "g", "T", "U", "J", "fk"):
        if quantity not in ("J", "fk") and not ex.model.dynamic:
            continue
        if ref.n > 4:  # derive prints n <= 4 only
            continue
        out += list(derive(name, quantity)[0])
        if ex.model.coefficients and quantity not in ("J", "fk"):  # those are not in a1..a5
            out += list(derive(name, quantity, coefficients=True)[0])
    return out


@pytest.mark.parametrize("name", SYMBOLIC_EXERCISES)
def test_printed_closed_forms_read_back_to_themselves(name):
    """parse(show(e)) == e for every reference closed form, as is and tidied (as hints and
    derive print them)."""
    ex = load_exercise(name)
    ref = Reference(ex)
    qs = list(ref.q)
    forms = _closed_forms(name)
    assert forms
    for e in forms:
        for form in {e, tidy(e)}:
            text = show(form, qs)
            assert "**" not in text and "*" not in text
            back = to_sympy(parse_expression(text, ex.all_names()).node, ref.symbols)
            assert _same(back, form, qs), (name, text)


def test_derive_of_a_numeric_robot_reads_back_within_its_rounding():
    """The bundled 2R instance: floats printed to 12 digits, as tidy rounds them."""
    ns = Namespace(2, True, ())
    q, qd = sp.symbols("q1:3", real=True), sp.symbols("qd1:3", real=True)
    table = {str(s): s for s in (*q, *qd)}
    rng = np.random.default_rng(3)
    for quantity in ("B", "C", "g"):
        M, _ = derive("deluca_2r", quantity)
        for e in M:
            back = to_sympy(parse_expression(show(e, q), ns).node, table)
            for _ in range(5):
                point = dict(zip((*q, *qd), rng.uniform(-2, 2, 4)))
                assert math.isclose(float(back.evalf(subs=point)), float(e.evalf(subs=point)), rel_tol=1e-11,
                                    abs_tol=1e-11)


# --------------------------------------------------------------------------- hints of planted mistakes


def test_missing_parallel_axis_term(tmp_path):
    # b_11 in the physical parameters with m2 d2^2 left out of a1
    res = _planted(tmp_path, "dynamics_deluca_2r", '"a1 + 2 a2 c2"',
                   '"I_c1zz + m1 d1^2 + I_c2zz + m2 l1^2 + 2 m2 l1 d2 c2"')
    f = _finding(res, "B", "B[1,1]")
    assert f.message == "missing parallel-axis term m2 d2^2"
    # b_11 depends on q2 and the parameters of a1, a2 (not on q1, l2, g0, ...)
    assert set(_point(f.counterexample)) == {"q2", "I_c1zz", "m1", "d1", "I_c2zz", "m2", "l1", "d2"}
    v, got = _point(f.counterexample), _values(f.counterexample)
    ref = (v["I_c1zz"] + v["m1"] * v["d1"] ** 2 + v["I_c2zz"] + v["m2"] * v["d2"] ** 2 + v["m2"] * v["l1"] ** 2
           + 2 * v["m2"] * v["l1"] * v["d2"] * math.cos(v["q2"]))
    assert math.isclose(got["reference"], ref, rel_tol=1e-4)
    assert math.isclose(got["yours"], ref - v["m2"] * v["d2"] ** 2, rel_tol=1e-4)
    assert [e.key for e in res.entries if e.verdict == WRONG] == ["B"]


def test_a_term_with_another_coefficient(tmp_path):
    res = _planted(tmp_path, "dynamics_deluca_2r", '"a1 + 2 a2 c2"', '"a1 + a2 c2"')
    f = _finding(res, "B", "B[1,1]")
    assert f.message == "the term 2 a2 c2 is written a2 c2"
    # an answer in a1, a2: the counterexample in a1, a2 (their values follow from the parameters)
    assert set(_point(f.counterexample)) == {"q2", "a1", "a2"}
    v, got = _point(f.counterexample), _values(f.counterexample)
    assert math.isclose(got["reference"], v["a1"] + 2 * v["a2"] * math.cos(v["q2"]), rel_tol=1e-4, abs_tol=1e-5)
    assert math.isclose(got["yours"], v["a1"] + v["a2"] * math.cos(v["q2"]), rel_tol=1e-4, abs_tol=1e-5)


def test_extra_term(tmp_path):
    res = _planted(tmp_path, "dynamics_deluca_2r", '"a3 + a2 c2",   "a3"', '"a3 + a2 c2",   "a3 + a2 c2"')
    f = _finding(res, "B", "B[2,2]")
    assert f.message == "extra term a2 c2"
    assert set(_point(f.counterexample)) == {"q2", "a2", "a3"}


def test_sign_of_one_term(tmp_path):
    res = _planted(tmp_path, "dynamics_deluca_2r", '"-a2 s2 (qd1 + qd2)"', '"-a2 s2 (qd1 - qd2)"')
    f = _finding(res, "C", "C[1,2]")
    assert f.message == "sign of the term -a2 s2 qd2"
    assert set(_point(f.counterexample)) == {"q2", "qd1", "qd2", "a2"}


def test_missing_term_of_the_planar_jacobian(tmp_path):
    res = _planted(tmp_path, "jacobian_planar_3r", "-a1 s1 - a2 s12 - a3 s123", "-a1 s1 - a2 s12")
    f = _finding(res, "J", "J[1,1]")
    assert f.message == "missing term -a3 s123"
    assert set(_point(f.counterexample)) == {"q1", "q2", "q3", "a1", "a2", "a3"}


def test_missing_term_of_the_anthropomorphic_arm(tmp_path):
    res = _planted(tmp_path, "dh_fk_anthropomorphic", '"a2 s2 + a3 s23"', '"a3 s23"')
    f = _finding(res, "T30", "T30[3,4]")
    assert f.message == "missing term a2 s2"
    assert set(_point(f.counterexample)) == {"q2", "q3", "a2", "a3"}
    # an element free of l_i and q: "c1 c23" -> "c1 c2" depends on q1, q2, q3 only
    res = _planted(tmp_path, "dh_fk_anthropomorphic", '["c1 c23"', '["c1 c2"')
    f = _finding(res, "T30", "T30[1,1]")
    assert set(_point(f.counterexample)) == {"q1", "q2", "q3"}


def test_missing_half_in_the_kinetic_energy(tmp_path):
    """T = 1/2 qd^T B qd of the 2R arm (De Luca: T = 1/2 a1 qd1^2 + a3 qd1 qd2 + 1/2 a3 qd2^2 +
    a2 c2 (qd1^2 + qd1 qd2)), with the 1/2 of a1's term missing."""
    exercise = tmp_path / "kinetic.toml"
    exercise.write_text('name = "kinetic"\ntitle = "T of the 2R arm"\nsource = "test"\ntask = "T"\n'
                        '[model]\nfrom = "dynamics_deluca_2r"\n'
                        '[[entries]]\nkey = "T"\nquantity = "T"\nspace = "coefficients"\n')
    body = 'T = "1/2 a1 qd1^2 + a3 qd1 qd2 + 1/2 a3 qd2^2 + a2 c2 (qd1^2 + qd1 qd2)"\n'
    assert _answer(tmp_path, "kinetic", body, exercise).ok
    res = _answer(tmp_path, "kinetic", body.replace("1/2 a1 qd1^2", "a1 qd1^2"), exercise)
    f = _finding(res, "T", "T")
    assert f.message == "the term 1/2 a1 qd1^2 is written a1 qd1^2"
    assert set(_point(f.counterexample)) == {"q2", "qd1", "qd2", "a1", "a2", "a3"}


def test_factorisation_counterexample_names_the_row(tmp_path):
    # S'_21 = a2 s2 qd1 with the wrong sign: (S qd)_2 = -a2 s2 qd1^2, c_2 = a2 s2 qd1^2
    res = _planted(tmp_path, "deluca_q4", '["a2 s2 qd1", "0"]]\nS_not_skew', '["-a2 s2 qd1", "0"]]\nS_not_skew')
    f = _finding(res, "S_skew", "S qd = c(q, qd)")
    assert f.message.startswith("(S qd)[2] differs from c[2]")
    assert set(_point(f.counterexample)) == {"q2", "qd1", "a2"}


# --------------------------------------------------------------------------- angles in degrees


def test_alpha_in_degrees_is_named(tmp_path):
    res = _planted(tmp_path, "dh_fk_anthropomorphic", '"pi/2"', '"90"')
    f = _finding(res, "dh", "row 1")
    assert "alpha is 90: in degrees? alpha is in radians (pi/2)" in f.message
    assert set(_point(f.counterexample.split(" at ", 1)[1])) == {"q1"}
    # a wrong sign is not a unit
    res = _planted(tmp_path, "dh_fk_anthropomorphic", '"pi/2"', '"-90"')
    assert "alpha is -90, expected pi/2" in _finding(res, "dh", "row 1").message


def test_degrees_in_a_dh_table_with_negative_and_straight_angles(tmp_path):
    """alpha = -pi/2 written -90, alpha = pi written 180, theta = q3 + pi/2 written q3 + 90."""
    exercise = tmp_path / "dh3.toml"
    exercise.write_text('name = "dh3"\ntitle = "DH"\nsource = "test"\ntask = "DH"\n'
                        '[model]\nparameters = { a2 = "positive" }\n'
                        '[[model.links]]\njoint = "revolute"\nalpha = "-pi/2"\n'
                        '[[model.links]]\njoint = "revolute"\na = "a2"\nalpha = "pi"\n'
                        '[[model.links]]\njoint = "revolute"\ntheta = "pi/2"\n'
                        '[[entries]]\nkey = "dh"\nkind = "dh_table"\n')
    right = 'dh = [["0", "-pi/2", "0", "q1"], ["a2", "pi", "0", "q2"], ["0", "0", "0", "q3 + pi/2"]]\n'
    assert _answer(tmp_path, "dh3", right, exercise).ok
    res = _answer(tmp_path, "dh3", 'dh = [["0", "-90", "0", "q1"], ["a2", "180", "0", "q2"], '
                  '["0", "0", "0", "q3 + 90"]]\n', exercise)
    assert "alpha is -90: in degrees? alpha is in radians (-pi/2)" in _finding(res, "dh", "row 1").message
    assert "alpha is 180: in degrees? alpha is in radians (pi)" in _finding(res, "dh", "row 2").message
    assert "theta is q3 + 90: in degrees? theta is in radians (q3 + pi/2)" in _finding(res, "dh", "row 3").message


def _wrist_solutions() -> list[list[float]]:
    """The two solutions of R = Rz(0.3) Ry(1.1) Rz(-0.7) (ZYZ angles, Siciliano 2.12.5):
    (0.3, 1.1, -0.7) and (0.3 - pi, -1.1, -0.7 + pi)."""
    return [[0.3, 1.1, -0.7], [0.3 - math.pi, -1.1, -0.7 + math.pi]]


def test_numeric_ik_answer_in_degrees_is_named(tmp_path):
    deg = [[round(math.degrees(x), 4) for x in s] for s in _wrist_solutions()]
    res = _answer(tmp_path, "ik_spherical_wrist_numeric", f"solutions = {deg}\n")
    e = res.entry("solutions")
    assert e.verdict == WRONG
    for k in (1, 2):
        assert "given in degrees? angles are in radians" in _finding(res, "solutions", f"solution {k}").message
    # one component in degrees
    sols = _wrist_solutions()
    sols[0][1] = round(math.degrees(sols[0][1]), 4)
    res = _answer(tmp_path, "ik_spherical_wrist_numeric", f"solutions = {sols}\n")
    assert "theta_5: given in degrees? angles are in radians" in _finding(res, "solutions", "solution 1").message
    # radians are right
    assert _answer(tmp_path, "ik_spherical_wrist_numeric", f"solutions = {_wrist_solutions()}\n").ok


# --------------------------------------------------------------------------- Q1, Q2: sufficient before degenerate


def test_q1_l2_zero_is_not_sufficient_before_it_is_degenerate(tmp_path):
    """l2 = 0 contradicts l2 > 0, but first of all a2 = m2 l1 d2 does not depend on l2."""
    res = _answer(tmp_path, "deluca_q1", 'condition = "l2 = 0"\n')
    e = res.entry("condition")
    assert e.verdict == WRONG
    f0 = e.wrong_findings[0]
    assert f0.message.startswith("does not make a2 vanish (a2 = m2 l1 d2, which does not depend on l2)")
    assert "degenerate" not in f0.message and not any("degenerate" in n for n in e.notes)
    v = _point(f0.counterexample)
    assert set(v) == {"l1", "l2", "d2", "m2"} and v["l2"] == 0.0
    a2_value = float(f0.counterexample.rsplit("a2 = ", 1)[1])
    assert math.isclose(a2_value, v["m2"] * v["l1"] * v["d2"], rel_tol=1e-4) and abs(a2_value) > 1e-3


@pytest.mark.parametrize(
    ("exercise", "condition", "first"),
    [
        ("deluca_q1", "m2 = 0", "every alternative is degenerate"),  # sufficient, a link without mass
        ("deluca_q1", "l1 = 0", "every alternative is degenerate"),
        ("deluca_q1", "d1 = 0", "does not make a2 vanish (a2 = m2 l1 d2, which does not depend on d1)"),
        ("deluca_q2", "g0 = 0", "every alternative is degenerate"),
        ("deluca_q2", "m2 = 0 and d1 = 0", "every alternative is degenerate"),
        ("deluca_q2", "l2 = 0", "does not make a4 vanish (a4 = g0 (m1 d1 + m2 l1), which does not depend on l2)"),
        ("deluca_q2", "m1 = 0 and d2 = 0", "does not make a4 vanish (a4 = g0 (m1 d1 + m2 l1))"),
        ("deluca_q2", "d2 = 0", "does not make a4 vanish (a4 = g0 (m1 d1 + m2 l1), which does not depend on d2)"),
    ],
)
def test_insufficient_and_degenerate_conditions(tmp_path, exercise, condition, first):
    e = _answer(tmp_path, exercise, f'condition = "{condition}"\n').entry("condition")
    assert e.verdict == WRONG
    assert e.wrong_findings[0].message.startswith(first), e.wrong_findings[0].message


def test_q3_condition_that_never_holds_is_degenerate(tmp_path):
    e = _answer(tmp_path, "deluca_q3", 'positive_definite = "a3 > 0 and a3 < 0"\n').entry("positive_definite")
    assert e.verdict == WRONG
    f = _finding_where(e, "sufficient")
    assert f.message.startswith("degenerate: your condition holds at none of the")


def _finding_where(e, where: str):
    return next(f for f in e.findings if f.where == where)


# --------------------------------------------------------------------------- necessity (a note)


def test_necessity_of_the_q1_and_q2_conditions(tmp_path):
    e = _answer(tmp_path, "deluca_q1", 'condition = "d2 = 0"\n').entry("condition")
    assert e.verdict == CORRECT
    assert any(n.startswith("necessary as well") for n in e.notes), e.notes
    # sufficient, not necessary: d1 = 0 is not needed for a2 = m2 l1 d2 = 0; the verdict stands
    e = _answer(tmp_path, "deluca_q1", 'condition = "d2 = 0 and d1 = 0"\n').entry("condition")
    assert e.verdict == CORRECT
    note = next(n for n in e.notes if n.startswith("not necessary: a2 = 0 also at "))
    v = _point(note.removeprefix("not necessary: a2 = 0 also ").split(", where")[0])
    assert v["d2"] == 0.0 and abs(v["d1"]) > 1e-6 and set(v) == {"l1", "d1", "d2", "m2"}
    # the degenerate m2 = 0 is not necessary either (d2 = 0 also gives a2 = 0)
    e = _answer(tmp_path, "deluca_q1", 'condition = "m2 = 0"\n').entry("condition")
    assert any(n.startswith("not necessary: a2 = 0 also at ") for n in e.notes)
    # Q2: the balanced arm, d2 = 0 and m1 d1 + m2 l1 = 0, is necessary; with l1 > 1 it is not
    e = _answer(tmp_path, "deluca_q2", 'condition = "d2 = 0 and m1 d1 + m2 l1 = 0"\n').entry("condition")
    assert e.verdict == CORRECT and any(n.startswith("necessary as well") for n in e.notes), e.notes
    e = _answer(tmp_path, "deluca_q2", 'condition = "d2 = 0 and m1 d1 + m2 l1 = 0 and l1 > 1"\n').entry("condition")
    assert e.verdict == CORRECT
    note = next(n for n in e.notes if n.startswith("not necessary: a4 = a5 = 0 also at "))
    v = _point(note.removeprefix("not necessary: a4 = a5 = 0 also ").split(", where")[0])
    assert v["l1"] <= 1 and v["d2"] == 0.0
    assert math.isclose(v["m1"] * v["d1"] + v["m2"] * v["l1"], 0.0, abs_tol=1e-4)
