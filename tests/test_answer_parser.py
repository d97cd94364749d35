"""The whitelist answer parser (cases/exercises/parser.py, evaluation.py) and the hostile
answer catalogue (tests/data/hostile_answers/ plus generated files).

Expected values: SymPy expressions built by hand from the grammar's definition (precedence,
associativity, shorthand c12 = cos(q1 + q2) of the seed's slides); numpy evaluation of the
tree compared with SymPy's own evaluation of the same expression. Hostile answers: each is
rejected with exit code 2 and one line naming the file and the field, in well under a second
(measured in-process; the subprocess wall time is printed), and none runs code (the shell
command some of them carry must leave no file behind).
"""

from __future__ import annotations

import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from cases.exercises.answer_files import load_answer
from cases.exercises.evaluation import numeric_values, to_sympy
from cases.exercises.loading import load_exercise
from cases.exercises.parser import (
    MAX_CHARS,
    MAX_DEPTH,
    AnswerError,
    Namespace,
    ParseError,
    parse_condition,
    parse_definitions,
    parse_expression,
)

ROOT = Path(__file__).resolve().parents[1]
HOSTILE = ROOT / "tests" / "data" / "hostile_answers"
PWNED = Path("/tmp/robocheck-pwned")

NS = Namespace(n=3, joint_vars=True, parameters=("a1", "a2", "a3", "m2", "d2", "I_c2zz", "g0"))
q1, q2, q3 = sp.symbols("q1:4", real=True)
qd1, qd2 = sp.symbols("qd1 qd2", real=True)
a1, a2, a3, m2, d2, Ic, g0 = sp.symbols("a1 a2 a3 m2 d2 I_c2zz g0", real=True)
TABLE = {str(s): s for s in (q1, q2, q3, *sp.symbols("qd1:4", real=True), a1, a2, a3, m2, d2, Ic, g0)}


def sym(text: str) -> sp.Expr:
    return to_sympy(parse_expression(text, NS).node, TABLE)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("a1 + 2*a2*c2", a1 + 2 * a2 * sp.cos(q2)),
        ("a1 + 2 a2 c2", a1 + 2 * a2 * sp.cos(q2)),  # juxtaposition is multiplication
        ("a3 + a2 c2", a3 + a2 * sp.cos(q2)),
        ("-a2 s2 (qd2^2 + 2 qd1 qd2)", -a2 * sp.sin(q2) * (qd2**2 + 2 * qd1 * qd2)),
        ("c12", sp.cos(q1 + q2)),
        ("s23", sp.sin(q2 + q3)),
        ("c123", sp.cos(q1 + q2 + q3)),
        ("-q1^2", -(q1**2)),  # unary minus binds looser than ^
        ("2^3^2", sp.Integer(512)),  # ^ is right-associative
        ("2**-1", sp.Rational(1, 2)),
        ("q1/2/a1", q1 / (2 * a1)),  # / is left-associative
        ("9.81 m2", sp.Rational(981, 100) * m2),  # decimals are exact
        ("1.5e-3", sp.Rational(3, 2000)),
        ("sqrt(a1^2)", sp.sqrt(a1**2)),
        ("atan2(q1, q2) + abs(a1) + exp(q3) + log(a2) + tan(q1)",
         sp.atan2(q1, q2) + sp.Abs(a1) + sp.exp(q3) + sp.log(a2) + sp.tan(q1)),
        ("sin(q1)^2 + cos(q1)^2", sp.sin(q1) ** 2 + sp.cos(q1) ** 2),
        ("pi/2", sp.pi / 2),
        ("I_c2zz + m2 d2^2", Ic + m2 * d2**2),
        ("g0 (m2 d2)", g0 * m2 * d2),
        ("(a1)(a2)", a1 * a2),
    ],
)
def test_expressions_parse_to_the_expected_sympy(text, expected):
    assert sp.simplify(sym(text) - expected) == 0


def test_numpy_evaluation_agrees_with_sympy():
    rng = np.random.default_rng(3)
    text = "a1 + 2 a2 c2 - a2 s12 qd1^2 / (1 + a3^2) + sqrt(a1^2 + 1) atan2(s3, c3) - 9.81 m2 d2 c1"
    p = parse_expression(text, NS)
    env = {k: rng.uniform(-2, 2, 7) for k in TABLE}
    y = numeric_values(p.node, env, 7)
    f = sp.lambdify(list(TABLE.values()), to_sympy(p.node, TABLE), "numpy")
    np.testing.assert_allclose(y, f(*(env[k] for k in TABLE)), rtol=1e-13)


def test_numbers_in_toml_are_accepted():
    assert parse_expression(2, NS).value == 2
    assert parse_expression(0.5, NS).value == Fraction(1, 2)
    with pytest.raises(ParseError, match="not finite"):
        parse_expression(float("inf"), NS)
    with pytest.raises(ParseError, match="boolean"):
        parse_expression(True, NS)


def test_shorthand_only_where_joint_variables_are_allowed():
    assert sym("c1") == sp.cos(q1)
    with pytest.raises(ParseError, match="unknown name 'c1'"):
        parse_expression("c1", Namespace(n=3, joint_vars=False, parameters=("a1",)))
    with pytest.raises(ParseError, match="unknown name 'c4'"):
        parse_expression("c4", NS)  # joint 4 does not exist
    with pytest.raises(ParseError, match="unknown name 'c21'"):
        parse_expression("c21", NS)  # digits must increase


def test_unknown_name_suggests_a_split():
    with pytest.raises(ParseError, match=r"did you mean 'a2 c2'"):
        parse_expression("a1 + a2c2", NS)


def test_conditions():
    ns = Namespace(parameters=("d1", "d2", "m1", "m2", "l1"))
    c = parse_condition("d2 = 0 and m1 d1 + m2 l1 == 0 or m2 = 0", ns)
    assert len(c.branches) == 2 and len(c.branches[0]) == 2 and len(c.branches[1]) == 1
    c = parse_condition("0 < d1 <= d2", ns)  # a chain is a conjunction
    assert [r.op for r in c.branches[0]] == ["<", "<="]
    with pytest.raises(ParseError, match="'!=' is not allowed"):
        parse_condition("d1 != 0", ns)
    with pytest.raises(ParseError, match="expected a relation"):
        parse_condition("d1", ns)


def test_definitions_are_ordered_and_may_not_shadow():
    ns = Namespace(n=2, parameters=("a2",))
    defs = parse_definitions({"k": "a2 s2", "k2": "k^2"}, ns)
    assert list(defs) == ["k", "k2"] and "k2" in ns.derived
    with pytest.raises(ParseError, match="early: 'later' is this definition or a later one"):
        parse_definitions({"early": "later", "later": "1"}, Namespace(n=2, parameters=("a2",)))
    with pytest.raises(ParseError, match=r"'k' is this definition or a later one.*no cycles"):
        parse_definitions({"k": "k + 1"}, Namespace(n=2, parameters=("a2",)))
    with pytest.raises(ParseError, match="is longer than 40 characters"):
        parse_definitions({"k" * 41: "1"}, Namespace(n=2, parameters=("a2",)))
    with pytest.raises(ParseError, match="shadow"):
        parse_definitions({"a2": "1"}, Namespace(n=2, parameters=("a2",)))
    with pytest.raises(ParseError, match="clashes"):
        parse_definitions({"c1": "1"}, Namespace(n=2, parameters=("a2",)))


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("__import__('os')", "dunders"),
        ("q1 + 'os'", "quotes are not allowed"),
        ("__import__(os)", "dunders"),
        ("x.__class__", "attribute access ('x.')"),
        ("q1.__class__", "attribute access"),
        ("q1 .real", "attribute access"),
        ("(q1).real", "attribute access"),
        ("q1.5", "attribute access"),
        ("import os", "is Python"),
        ("lambda: 0", "'lambda' is Python"),
        ("q1: 0", "':' is not an operator"),
        ("exec(q1)", "is Python"),
        ("q1 if q2 else q3", "is Python"),
        ("q1 ** 13", "exponent 13 is out of range"),
        ("q1 ^ (1/24)", "out of range"),
        ("q1 ^ q2", "an exponent must be a number"),
        ("9**9**9**9", "exponent 387420489 is out of range"),
        ("(" * (MAX_DEPTH + 1) + "q1" + ")" * (MAX_DEPTH + 1), f"nesting deeper than {MAX_DEPTH}"),
        ("-" * (MAX_DEPTH + 1) + "q1", f"nesting deeper than {MAX_DEPTH}"),
        ("sin(" * (MAX_DEPTH + 1) + "q1" + ")" * (MAX_DEPTH + 1), f"nesting deeper than {MAX_DEPTH}"),
        ("q1 + " * (MAX_CHARS // 5 + 1) + "q1", "characters long"),
        ("(q1 + q2 + q3 + a1 + a2 + a3 + m2 + d2 + g0)^12", "expression too large"),
        ("(2^12)^12^12", "out of range"),
        ("1" * 31, "more than 30 digits"),
        ("1e31", "decimal exponent"),
        ("1/0", "division by zero"),
        ("0^-1", "division by zero"),
        ("(-1)^(1/2)", "root of a negative number"),
        ("sin^2(q1)", "write sin(x)^2"),
        ("sin q1", "needs parentheses"),
        ("atan2(q1)", "takes 2 argument"),
        ("gamma(q1)", "unknown function 'gamma'"),
        ("[q1]", "brackets"),
        ("q1 # comment", "'#' is not an operator"),
        ("q1\x00", "not allowed"),
        ("q１", "not allowed"),  # a full-width digit
        ("", "empty expression"),
        ("a1 +", "ends too early"),
        ("a1 * * a2", "unexpected '*'"),
        ("(a1", "expected ')'"),
        ("a1 <= a2", "belongs in conditions"),
        ("1.5.3", "malformed number"),
        ("x" * 19_000, "unknown name 'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx... (19000 characters)'"),
        ("q1!", "'!' is not an operator"),
    ],
)
def test_malformed_and_hostile_expressions_are_refused(text, needle):
    t0 = time.perf_counter()
    with pytest.raises(ParseError) as e:
        parse_expression(text, NS)
    assert time.perf_counter() - t0 < 1.0
    assert needle in str(e.value)
    assert "\n" not in str(e.value)


# --------------------------------------------------------------------------- the hostile catalogue

#: stored files: name -> (exercise, a piece of the one-line message)
CATALOGUE = {
    "import_os": ("dynamics_deluca_2r", "answer.B[1,1]: name '__import__': names starting with '_'"),
    "import_os_unquoted": ("dynamics_deluca_2r", "answer.B[1,1]: name '__import__'"),
    "subclasses": ("dynamics_deluca_2r", "answer.B[1,1]: unexpected ')'"),
    "attribute": ("dynamics_deluca_2r", "answer.B[1,1]: attribute access"),
    "import_statement": ("dynamics_deluca_2r", "answer.B[1,1]: 'import' is Python"),
    "lambda": ("dynamics_deluca_2r", "answer.B[1,1]: 'lambda' is Python"),
    "eval_call": ("dynamics_deluca_2r", "answer.B[1,1]: 'eval' is Python"),
    "open_call": ("dynamics_deluca_2r", "answer.B[1,1]: 'open' is Python"),
    "semicolon": ("dynamics_deluca_2r", "answer.B[1,1]: ';' is not an operator"),
    "huge_exponent": ("dynamics_deluca_2r", "answer.B[1,1]: exponent 99999999 is out of range"),
    "power_tower": ("dynamics_deluca_2r", "answer.B[1,1]: exponent 387420489 is out of range"),
    "expansion_bomb": ("dynamics_deluca_2r", "answer.B[1,1]: expression too large"),
    "huge_literal": ("dynamics_deluca_2r", "answer.B[1,1]: number 1000"),
    "literal_exponent": ("dynamics_deluca_2r", "answer.B[1,1]: number '1e999999': decimal exponent"),
    "unknown_name": ("dynamics_deluca_2r", "answer.B[1,1]: unknown name 'x'"),
    "unknown_function": ("dynamics_deluca_2r", "answer.B[1,1]: unknown function 'gamma'"),
    "division_by_zero": ("dynamics_deluca_2r", "answer.B[1,1]: division by zero"),
    "not_finite": ("dynamics_deluca_2r", "answer.B[1,1]: number nan is not finite"),
    "control_character": ("dynamics_deluca_2r", "answer.B[1,1]: character '\\x00' (U+0000) is not allowed"),
    "dunder_definition": ("dynamics_deluca_2r", "definitions: __builtins__: definition name '__builtins__'"),
    "definition_bomb": ("dynamics_deluca_2r", "definitions: d05: expression too large"),
    "condition_code": ("deluca_q1", "answer.condition: name '__import__'"),
    "ik_attribute": ("ik_spherical_wrist", "answer.solutions[1,1]: attribute access"),
    "unknown_key": ("dynamics_deluca_2r", "answer.b: unknown key (allowed: B, C, g)"),
    "wrong_exercise": ("dynamics_deluca_2r", "exercise: this answer is for 'stanford_m11'"),
    "wrong_shape": ("dynamics_deluca_2r", "answer.B: expected a 2 x 2 matrix"),
    "huge_matrix_inline": ("dynamics_deluca_2r", "answer.B: matrix larger than 12 x 12"),
    "invalid_toml": ("dynamics_deluca_2r", "toml: not valid TOML"),
    "brackets_in_string": ("dynamics_deluca_2r", "answer.C[1,1]: brackets are not part of expressions"),
}


def _generated(tmp: Path) -> dict[str, tuple[Path, str, str]]:
    """Hostile files too large or too odd to keep in the repository."""
    out = {}

    def put(name: str, data: bytes, exercise: str, needle: str) -> None:
        p = tmp / f"{name}.toml"
        p.write_bytes(data)
        out[name] = (p, exercise, needle)

    head = b'exercise = "dynamics_deluca_2r"\n[answer]\n'
    put("long_expression", head + b'B = [["' + b"q1 + " * 5000 + b'q1", "0"], ["0", "0"]]\n',
        "dynamics_deluca_2r", "answer.B[1,1]: expression is 25002 characters long (limit 20000)")
    put("deep_parentheses", head + b'B = [["' + b"(" * 5000 + b"q1" + b")" * 5000 + b'", "0"], ["0", "0"]]\n',
        "dynamics_deluca_2r", "answer.B[1,1]: nesting deeper than 50 levels")
    put("deep_toml_arrays", head + b"B = " + b"[" * 100_000 + b"]" * 100_000 + b"\n",
        "dynamics_deluca_2r", "toml: arrays or inline tables nested too deeply")
    put("huge_file", head + b"# " + b"x" * 300_000 + b"\n", "dynamics_deluca_2r",
        "is more than an answer file may have")
    put("binary", b"\x89PNG\r\n\x1a\n\xff\xfe\x00\x00garbage", "dynamics_deluca_2r", "file: not UTF-8 text")
    rows = ", ".join(["[" + ", ".join(['"1"'] * 100) + "]"] * 100)
    put("huge_matrix", head + f"B = [{rows}]\n".encode(), "dynamics_deluca_2r", "matrix larger than 12 x 12")
    return out


def robocheck(*args: str) -> tuple[subprocess.CompletedProcess[str], float]:
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True, cwd=ROOT,
                       timeout=120)
    return r, time.perf_counter() - t0


def test_the_catalogue_is_large_enough():
    stored = {p.stem for p in HOSTILE.glob("*.toml")}
    assert stored == set(CATALOGUE)
    assert len(CATALOGUE) + 6 >= 15


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_stored_hostile_answer_is_rejected_in_process_quickly(name):
    exercise, needle = CATALOGUE[name]
    ex = load_exercise(exercise)
    t0 = time.perf_counter()
    with pytest.raises(AnswerError) as e:
        load_answer(HOSTILE / f"{name}.toml", ex)
    elapsed = time.perf_counter() - t0
    assert elapsed < 1.0, f"{name}: rejected after {elapsed:.2f} s"
    assert needle in str(e.value), str(e.value)


def test_hostile_answers_exit_2_through_the_cli_and_run_no_code(tmp_path, capsys):
    PWNED.unlink(missing_ok=True)
    cases = {name: (HOSTILE / f"{name}.toml", ex, needle) for name, (ex, needle) in CATALOGUE.items()}
    cases |= _generated(tmp_path)
    timings = {}
    for name, (path, exercise, needle) in sorted(cases.items()):
        # in-process first: the rejection itself must take well under a second
        t0 = time.perf_counter()
        with pytest.raises(AnswerError):
            load_answer(path, load_exercise(exercise))
        inproc = time.perf_counter() - t0
        assert inproc < 1.0, f"{name}: {inproc:.2f} s"
        r, wall = robocheck("exercise", "check", exercise, str(path))
        timings[name] = (inproc, wall)
        assert r.returncode == 2, (name, r.returncode, r.stdout, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("robocheck: error: "), (name, r.stderr)
        assert str(path) in lines[0] and needle in lines[0], (name, lines[0])
        assert "Traceback" not in r.stderr and r.stdout == ""
        assert wall < 10.0, f"{name}: the CLI took {wall:.1f} s"
    assert not PWNED.exists(), "a hostile answer executed code"
    with capsys.disabled():
        worst = max(timings.items(), key=lambda kv: kv[1][0])
        print(f"\n{len(timings)} hostile answers rejected; slowest in-process {worst[0]} {worst[1][0] * 1e3:.1f} ms; "
              f"CLI wall time {min(w for _, w in timings.values()):.2f}..{max(w for _, w in timings.values()):.2f} s")
