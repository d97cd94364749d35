r"""LaTeX input for answer entries (cases/exercises/latex_input.py, the ``$...$`` hook of the
parser, whole-matrix LaTeX strings in answer files).

Expected values: each LaTeX string is paired with the plain form a student would type for
the same formula (typed by hand from the formula, e.g. the slides' ``a1 + 2 a2 c2`` for
``a_1 + 2 a_2 \cos q_2``); both are parsed and their SymPy expressions compared, so the test
checks what the translation means, not what text it produces. The end-to-end answers are the
bundled correct answers (cases/exercises/answers/) transcribed to LaTeX by hand, checked
against the reference by the checker, and one with a sign flipped must be found wrong.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest
import sympy as sp

from cases.exercises.answer_files import load_answer
from cases.exercises.checking import check_answer
from cases.exercises.evaluation import to_sympy
from cases.exercises.latex_input import is_latex, latex_to_text, split_matrix
from cases.exercises.loading import ANSWERS_DIR, load_exercise
from cases.exercises.parser import (
    MAX_CHARS,
    MAX_DEPTH,
    AnswerError,
    Namespace,
    Node,
    ParseError,
    free_names,
    parse_condition,
    parse_expression,
)
from cases.exercises.results import CORRECT, WRONG

ROOT = Path(__file__).resolve().parents[1]
NS = Namespace(n=3, parameters=("a1", "a2", "a3", "a4", "a5", "m2", "l1", "d2", "g0", "I_c2zz", "r13", "r23", "r33"))


def sym(node: Node) -> sp.Expr:
    return to_sympy(node, {n: sp.Symbol(n) for n in free_names(node)})


def same(latex: str, plain: str) -> bool:
    a, b = sym(parse_expression(latex, NS).node), sym(parse_expression(plain, NS).node)
    return a == b or sp.simplify(a - b) == 0


# --------------------------------------------------------------------------- translations


@pytest.mark.parametrize(
    ("latex", "plain"),
    [
        (r"$\frac{1}{2} m_2 l_1^2$", "1/2 m2 l1^2"),
        (r"$a_1 + 2 a_2 \cos q_2$", "a1 + 2 a2 c2"),
        (r"$\sin^2 q_1$", "sin(q1)^2"),
        (r"$\sin^2 q_1 + \cos^{2}(q_1)$", "1"),
        (r"$\sqrt{r_{13}^2 + r_{23}^2}$", "sqrt(r13^2 + r23^2)"),
        (r"$\frac12 m_2$", "m2/2"),
        (r"$\tfrac{1}{2} \dfrac{a_1}{a_2}$", "a1/(2 a2)"),
        (r"$\frac{a_1}{a_2 + a_3}$", "a1/(a2 + a3)"),
        (r"$\frac{a_1 + a_2}{a_3}$", "(a1 + a2)/a3"),
        (r"$a_1 / \frac{a_2}{a_3}$", "a1 a3/a2"),
        (r"$\frac{a_1}{a_2}^2$", "a1^2/a2^2"),
        (r"$\cos(q_1 + q_2)$", "c12"),
        (r"$\cos\left(q_1 + q_2\right)$", "cos(q1 + q2)"),
        (r"$\cos{q_1}$", "c1"),
        (r"$c_{12} + s_{23}$", "cos(q1 + q2) + sin(q2 + q3)"),
        (r"$c_2 s_1$", "cos(q2) sin(q1)"),
        (r"$\dot{q}_2$", "qd2"),
        (r"$\dot q_2 + \dot{q_1}$", "qd2 + qd1"),
        (r"$-a_2 \sin q_2 \, \dot q_2$", "-a2 s2 qd2"),  # the book reading: sin(q2) times qd2
        (r"$-a_2 \sin q_2 \left(\dot q_1 + \dot q_2\right)$", "-a2 s2 (qd1 + qd2)"),
        (r"$I_{c2zz} + m_2 d_2^2$", "I_c2zz + m2 d2^2"),
        (r"$I_{c2,zz}$", "I_c2zz"),
        (r"$g_0 (a_4 + a_5)$", "g0 a4 + g0 a5"),
        (r"$\operatorname{atan2}(r_{23}, r_{13})$", "atan2(r23, r13)"),
        (r"$\mathrm{atan2}\left(\sqrt{r_{13}^2 + r_{23}^2}, r_{33}\right)$", "atan2(sqrt(r13^2 + r23^2), r33)"),
        (r"$\arctan2(-r_{23}, -r_{13})$", "atan2(-r23, -r13)"),
        (r"$\arctan(r_{23} / r_{13})$", "atan(r23/r13)"),
        (r"$\sqrt[3]{a_1}$", "a1^(1/3)"),
        (r"$\sqrt2 a_1$", "sqrt(2) a1"),
        (r"$\left| q_1 \right| + \lvert q_2 \rvert$", "abs(q1) + abs(q2)"),
        (r"$\exp(q_1) \ln(a_1)$", "exp(q1) log(a1)"),
        (r"$\frac{\pi}{2} - q_1$", "pi/2 - q1"),
        (r"$\frac\pi2$", "pi/2"),
        (r"$a_1 \cdot a_2 \times a_3$", "a1*a2*a3"),
        (r"$a_1^{-1}$", "1/a1"),
        (r"$a_1^{1/2}$", "sqrt(a1)"),
        (r"${a_1 + a_2} a_3$", "a1 + a2 a3"),  # braces do not print: a1 + a2 a3 is what one sees
        (r"$[a_1 + a_2] a_3 + \{a_1\}$", "(a1 + a2) a3 + a1"),
        (r"$\bigl(a_1 + a_2\bigr)^2$", "(a1 + a2)^2"),
        (r"$a_1\,a_2\;a_3\!~a_4\quad a_5$", "a1 a2 a3 a4 a5"),
        (r"$2.5 a_1$", "5/2 a1"),
        (r"\(a_1 + a_2\)", "a1 + a2"),
        (r"\[a_1 + a_2\]", "a1 + a2"),
        (r"$$a_1 + a_2$$", "a1 + a2"),
        ("  $a_1 + a_2$\n", "a1 + a2"),
        (r"$a1 + 2 a2 c2$", "a1 + 2 a2 c2"),  # the plain names inside $...$ are read as they are
    ],
)
def test_latex_means_the_plain_form(latex, plain):
    assert same(latex, plain)


def test_a_wrong_translation_would_be_noticed():
    """The comparison can fail: sin^2 q1 is not sin(q1^2), c_{12} not c1 c2."""
    assert not same(r"$\sin^2 q_1$", "sin(q1^2)")
    assert not same(r"$c_{12}$", "c1 c2")
    assert not same(r"$\frac{a_1}{a_2 + a_3}$", "a1/a2 + a3")


def test_latex_source_is_kept_as_written():
    src = r"$\frac{1}{2} m_2 l_1^2$"
    assert parse_expression(src, NS).text == src
    assert parse_expression("1/2 m2 l1^2", NS).text == "1/2 m2 l1^2"
    assert parse_expression(3, NS).text == "3"
    # text is not compared: the same tree from two sources is the same Parsed
    assert parse_expression(r"$a_1$", NS) == parse_expression("a1", NS)


def test_the_translation_is_the_parsers_plain_syntax():
    assert latex_to_text(r"$\frac{1}{2} m_2 l_1^2$") == "1/2 m2 l1^2"
    assert latex_to_text(r"$a_1 + 2 a_2 \cos q_2$") == "a1 + 2 a2 cos(q2)"
    assert latex_to_text(r"$\sin^2 q_1$") == "sin(q1)^2"
    assert latex_to_text(r"$x^{-1}$") == "x^(-1)"


def test_only_wrapped_strings_are_latex():
    assert is_latex("$a$") and is_latex(" $$a$$ ") and is_latex(r"\(a\)") and is_latex(r"\[a\]")
    assert not is_latex("a1 + a2") and not is_latex("$a") and not is_latex(3)
    # a stray $ or \ in a plain entry says how LaTeX is written
    for text in ("a1 $", r"\frac{1}{2}"):
        with pytest.raises(ParseError, match=r"wrapped in \$\.\.\.\$"):
            parse_expression(text, NS)


def test_conditions_in_latex():
    assert parse_condition(r"$a_3 > 0 \land a_1 \geq a_3$", NS) == parse_condition("a3 > 0 and a1 >= a3", NS)
    assert parse_condition(r"$d_2 = 0 \text{ or } m_2 \le 0$", NS) == parse_condition("d2 = 0 or m2 <= 0", NS)
    assert parse_condition(r"$0 < a_1 < a_2 \wedge a_3 \ne 0$".replace(r"\ne", r"\geq"), NS) == \
        parse_condition("0 < a1 < a2 and a3 >= 0", NS)
    with pytest.raises(ParseError, match="'!=' is not allowed"):
        parse_condition(r"$a_3 \neq 0$", NS)


# --------------------------------------------------------------------------- refusals


@pytest.mark.parametrize(
    ("latex", "needle"),
    [
        (r"$\input{/etc/passwd}$", r"unknown LaTeX command \input at character 2; allowed: \frac, \sqrt"),
        (r"$a_1 + \input{/etc/passwd}$", r"unknown LaTeX command \input at character 8"),
        (r"$\def\x{1} \x$", r"unknown LaTeX command \def at character 2"),
        (r"$\csname input\endcsname$", r"unknown LaTeX command \csname"),
        (r"$\catcode`\$=11$", r"unknown LaTeX command \catcode"),
        (r"$\newcommand{\x}{1}$", r"unknown LaTeX command \newcommand"),
        (r"$\write18{rm -rf /}$", r"unknown LaTeX command \write"),
        ("$" + "{" * 10_000 + "a_1" + "}" * 10_000 + "$", f"(limit {MAX_CHARS})"),
        ("$" + "{" * 5_000 + "a_1" + "}" * 5_000 + "$", f"nesting deeper than {MAX_DEPTH} levels at character 52"),
        ("$" + r"\sqrt{" * 60 + "a_1" + "}" * 60 + "$", f"nesting deeper than {MAX_DEPTH}"),
        ("$" + r"\left(" * 60 + "a_1" + r"\right)" * 60 + "$", f"nesting deeper than {MAX_DEPTH}"),
        (r"$\frac{1}$", r"\frac needs two arguments, \frac{numerator}{denominator} at character 2"),
        (r"$\frac$", r"\frac needs two arguments"),
        (r"$\frac{}{2}$", r"\frac needs two arguments"),
        (r"$\sqrt$", r"\sqrt needs an argument"),
        (r"$\left( a_1 + a_2$", r"unbalanced '\\left(': no matching '\\right)' for it at character 2"),
        (r"$\left( a_1 \right]$", r"'\\left(' at character 2 is closed by '\\right]'"),
        (r"$a_1 \right)$", r"unmatched '\\right)' at character 6"),
        (r"${a_1$", "unbalanced '{'"),
        (r"$a_1}$", "unmatched '}' at character 5"),
        (r"$\left a_1$", r"\left must be followed by a delimiter"),
        (r"$\cos\theta$", "the joint variables are q_1, q_2, ..."),
        (r"$\theta_1 + \theta_2$", r"write q_1 for \theta_1"),
        (r"$\dot\theta_1$", "the joint variables are q_1"),
        (r"$\alpha_1$", "Greek letters are not names of this checker"),
        (r"$\ddot q_1$", r"\ddot (a joint acceleration) is not a name of this checker"),
        (r"$\dot{x}$", "only joint velocities are dotted names"),
        (r"$\dot q$", "only joint velocities are dotted names"),
        (r"$\dot q1$", r"write braces, e.g. \dot{q}_1"),
        (r"$q_1'$", "a prime (') is not part of answers"),
        (r"$c_12$", "'_' without braces takes only one character, so '2' would follow it"),
        (r"$a_1^12$", "write braces, e.g. ^{12}"),
        (r"$\frac123$", r"\frac without braces takes only one character, so '3' would follow it"),
        (r"$2 3$", "two numbers in a row"),
        (r"${a_1 + a_2}^2$", "braces do not print in LaTeX"),
        (r"$\sin^{-1} q_1$", r"\sin^{-1} is ambiguous"),
        (r"$\cos q_1^2$", "ambiguous: write \\cos^2 q_1 or \\cos(q_1^2)"),
        (r"$\cos 2 q_1$", r"without parentheses the argument of \cos must be one name"),
        (r"$\cos$", r"without parentheses the argument of \cos must be one name"),
        (r"$\log a_1$", r"write \ln"),
        (r"$90^\circ$", "angles are in radians"),
        (r"$\operatorname{gamma}(q_1)$", r"\operatorname{gamma} is not a function of answers"),
        (r"$\sqrt[q_1]{a_1}$", "n must be a whole number 2..12"),
        (r"$a_{i+1}$", "a subscript is part of a name"),
        (r"$I_{c2}_{zz}$", "double subscript"),
        (r"$a_1^2^3$", "double"),
        (r"$^2$", "'^' without a base"),
        (r"$a_1 ^$", "'^' needs an exponent"),
        (r"$a_1 % comment$", "'%' (a LaTeX comment) is not allowed at character 6"),
        (r"$#1$", "'#' (a macro parameter)"),
        (r"$a$b$", "'$' inside LaTeX math"),
        (r"$a_1 | a_2$", r"write an absolute value as \left| x \right|"),
        (r"$\text{if} a_1$", r"\text{if}: text is not part of an answer"),
        (r"$\text{a b}$", "text is not part of an answer"),
        (r"$a_1 & a_2$", "outside \\begin{bmatrix}"),
        (r"$a_1 \\ a_2$", "outside \\begin{bmatrix}"),
        (r"$\begin{bmatrix} 1 \end{bmatrix}$", "allowed only as a whole matrix entry"),
        (r"$a_1 é$", "U+00E9"),
        ("$a_1 \x00$", "U+0000"),
        (r"$x + 1$", "unknown name 'x'"),
        (r"$a_1 \cdot$", "expression ends too early at character 5 of the LaTeX read as 'a1 *'"),
        (r"$\mathrm{eval}(q_1)$", r"\mathrm{eval} is not a function"),
        (r"$eval(q_1)$", "'eval' is Python"),
        (r"$I_{\_\_class\_\_}$", "a subscript is part of a name"),
        ("$ $", "empty expression"),
    ],
)
def test_hostile_or_malformed_latex_is_refused_in_one_line_quickly(latex, needle):
    t0 = time.perf_counter()
    with pytest.raises(ParseError) as e:
        parse_expression(latex, NS)
    assert time.perf_counter() - t0 < 1.0
    assert needle in str(e.value)
    assert "\n" not in str(e.value)


# --------------------------------------------------------------------------- whole matrices


def test_split_matrix_rows_and_cells():
    src = r"$\begin{bmatrix} a_1 & \frac{1}{2} \\ \cos(q_1) & {a & b} \\ \end{bmatrix}$"
    assert split_matrix(src) == [["$a_1$", r"$\frac{1}{2}$"], [r"$\cos(q_1)$", "${a & b}$"]]
    assert split_matrix(r"$\left[\begin{matrix}1 & 2\end{matrix}\right]$") == [["$1$", "$2$"]]
    assert split_matrix(r"$$\begin{pmatrix}1 \\ 2\end{pmatrix}$$") == [["$1$"], ["$2$"]]
    assert split_matrix("$a_1$") is None and split_matrix("a1") is None


@pytest.mark.parametrize(
    ("latex", "needle"),
    [
        (r"$\begin{vmatrix}1\end{vmatrix}$", "is a determinant, not a matrix"),
        (r"$\begin{array}{c}1\end{array}$", "unknown LaTeX environment 'array'"),
        (r"$\begin{bmatrix}1 & \begin{bmatrix}2\end{bmatrix}\end{bmatrix}$", "a matrix inside a matrix"),
        (r"$\begin{bmatrix}1 & 2$", r"\begin{bmatrix} has no \end{bmatrix}"),
        (r"$\begin{bmatrix}1\end{pmatrix}$", r"is closed by \end{pmatrix}"),
        (r"$\begin{bmatrix}1\end{bmatrix} + 1$", r"'+' after \end{bmatrix}: the matrix must be the whole entry"),
        (r"$\left[\begin{matrix}1\end{matrix}$", r"expected \right] after \end{matrix}"),
        (r"$\begin bmatrix 1$", r"\begin needs an environment name in braces"),
    ],
)
def test_bad_matrices_are_refused(latex, needle):
    with pytest.raises(ParseError) as e:
        split_matrix(latex)
    assert needle in str(e.value) and "\n" not in str(e.value)


# the bundled correct answer of dynamics_deluca_2r (answers/dynamics_deluca_2r.toml), by hand in LaTeX
B_2R = r"""'$\begin{bmatrix} a_1 + 2 a_2 \cos q_2 & a_3 + a_2 \cos q_2 \\ a_3 + a_2 c_2 & a_3 \end{bmatrix}$'"""
C_2R = (r"""'$\begin{pmatrix} -a_2 \sin q_2 \, \dot q_2 & -a_2 \sin q_2 \left(\dot q_1 + \dot q_2\right) \\ """
        r"""a_2 \sin q_2 \, \dot{q}_1 & 0 \\ \end{pmatrix}$'""")
G_2R = r"""'$\left[\begin{matrix} a_4 \cos q_1 + a_5 \cos(q_1 + q_2) \\ a_5 c_{12} \end{matrix}\right]$'"""


def write_answer(tmp_path: Path, body: str, exercise: str = "dynamics_deluca_2r", name: str = "a.toml") -> Path:
    path = tmp_path / name
    path.write_text(f'exercise = "{exercise}"\n\n{body}', encoding="utf-8")
    return path


def test_latex_matrix_answer_of_the_2r_arm_is_correct(tmp_path):
    ex = load_exercise("dynamics_deluca_2r")
    path = write_answer(tmp_path, f"[answer]\nB = {B_2R}\nC = {C_2R}\ng = {G_2R}\n")
    answer = load_answer(path, ex)
    result = check_answer(answer)
    assert [e.verdict for e in result.entries] == [CORRECT] * 3
    # element by element the same expressions as the bundled plain answer
    plain = load_answer(ANSWERS_DIR / "dynamics_deluca_2r.toml", ex)
    for key in ("B", "C", "g"):
        ours, theirs = answer.values[key], plain.values[key]
        assert [len(r) for r in ours] == [len(r) for r in theirs]
        for row_a, row_b in zip(ours, theirs):
            for a, b in zip(row_a, row_b):
                assert sp.expand(sym(a.node) - sym(b.node)) == 0
    assert answer.values["B"][0][1].text == r"$a_3 + a_2 \cos q_2$"


def test_a_wrong_latex_matrix_is_found_wrong(tmp_path):
    wrong = B_2R.replace(r"a_3 + a_2 \cos q_2 \\", r"a_3 - a_2 \cos q_2 \\")
    assert wrong != B_2R
    path = write_answer(tmp_path, f"[answer]\nB = {wrong}\nC = {C_2R}\ng = {G_2R}\n")
    result = check_answer(load_answer(path, load_exercise("dynamics_deluca_2r")))
    assert [e.verdict for e in result.entries] == [WRONG, CORRECT, CORRECT]


def test_a_bad_cell_is_named_by_its_element(tmp_path):
    bad = B_2R.replace("a_3 + a_2 c_2", r"\input{/etc/passwd}")
    path = write_answer(tmp_path, f"[answer]\nB = {bad}\n")
    with pytest.raises(AnswerError) as e:
        load_answer(path, load_exercise("dynamics_deluca_2r"))
    assert str(e.value).startswith(f"{path}: answer.B[2,1]: unknown LaTeX command \\input at character 2")
    path = write_answer(tmp_path, r"[answer]" "\n" r"B = '$\begin{vmatrix} 1 & 0 \\ 0 & 1 \end{vmatrix}$'" "\n")
    with pytest.raises(AnswerError, match=r"answer\.B: .*is a determinant"):
        load_answer(path, load_exercise("dynamics_deluca_2r"))
    path = write_answer(tmp_path, r"[answer]" "\n" r"B = '$\begin{bmatrix} a_1 & a_3 \end{bmatrix}$'" "\n")
    with pytest.raises(AnswerError, match=r"answer\.B: expected a 2 x 2 matrix .*got 1 rows"):
        load_answer(path, load_exercise("dynamics_deluca_2r"))


def test_latex_ik_solutions_and_definitions_and_conditions(tmp_path):
    # answers/ik_spherical_wrist.toml, one row per solution
    sols = (r"'$\begin{bmatrix} \operatorname{atan2}(r_{23}, r_{13}) & \operatorname{atan2}(\sqrt{r_{13}^2 + "
            r"r_{23}^2}, r_{33}) & \operatorname{atan2}(r_{32}, -r_{31}) \\ \operatorname{atan2}(-r_{23}, -r_{13}) "
            r"& \operatorname{atan2}(-\sqrt{r_{13}^2 + r_{23}^2}, r_{33}) & \operatorname{atan2}(-r_{32}, r_{31}) "
            r"\end{bmatrix}$'")
    path = write_answer(tmp_path, f"[answer]\nsolutions = {sols}\n", "ik_spherical_wrist")
    result = check_answer(load_answer(path, load_exercise("ik_spherical_wrist")))
    assert [e.verdict for e in result.entries if e.key == "solutions"] == [CORRECT]
    # answers/deluca_q1.toml with a LaTeX condition, LaTeX definitions and a LaTeX matrix using them
    body = ("[definitions]\nk = '$a_1$'\n[answer]\ncondition = '$d_2 = 0$'\nmeaning = 'text'\n"
            r"B = '$\begin{bmatrix} k & a_3 \\ a_3 & a_3 \end{bmatrix}$'" "\nc = ['$0$', '0']\n")
    path = write_answer(tmp_path, body, "deluca_q1")
    answer = load_answer(path, load_exercise("deluca_q1"))
    assert answer.definitions["k"].text == "$a_1$"
    verdicts = {e.key: e.verdict for e in check_answer(answer).entries}
    assert verdicts["condition"] == CORRECT and verdicts["B"] == CORRECT and verdicts["c"] == CORRECT


# --------------------------------------------------------------------------- command line


def robocheck(*args: str) -> subprocess.CompletedProcess[str]:
    exe = ROOT / ".venv" / "bin" / "robocheck"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "reports.cli"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, cwd=ROOT, timeout=300)


def test_cli_accepts_a_latex_answer_and_refuses_a_hostile_one(tmp_path):
    good = write_answer(tmp_path, f"[answer]\nB = {B_2R}\nC = {C_2R}\ng = {G_2R}\n", name="good.toml")
    r = robocheck("exercise", "check", "dynamics_deluca_2r", str(good))
    assert r.returncode == 0, r.stdout + r.stderr
    hostile = write_answer(tmp_path, "[answer]\n" + r"B = '$\begin{bmatrix} \def\x{\input{/etc/passwd}} & 0 \\ "
                                                    r"0 & \csname x\endcsname \end{bmatrix}$'" "\n",
                           name="hostile.toml")
    t0 = time.perf_counter()
    r = robocheck("exercise", "check", "dynamics_deluca_2r", str(hostile))
    assert time.perf_counter() - t0 < 30
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and r.stdout == ""
    assert lines[0].startswith(f"robocheck: error: {hostile}: answer.B[1,1]: unknown LaTeX command \\def")
