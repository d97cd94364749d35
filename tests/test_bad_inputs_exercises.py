"""Bad exercise answers, exercise files and ``robocheck exercise`` options, refused through
the command line.

Each entry of :data:`CORPUS` is one distinct bad input a hostile or careless student (or an
exercise author) could send, run by :func:`tests.refusal.assert_refused` in a fresh
interpreter: exit 2, one line ``robocheck: error: FILE: FIELD: what is wrong`` naming the
answer or exercise file and the field, no traceback, within the time and memory limit, and
the ``watch``-ed paths untouched. Entries that would once have tied the checker up (the
expansion bombs within every parser limit, the product of 32 two-way alternatives) have a
tight timeout, so that a regression fails instead of waiting. What is accepted but checked
numerically (an expression over the symbolic budget) is an entry verdict, tested in
tests/test_exercises.py. The stored hostile catalogue (tests/data/hostile_answers) is
tested in tests/test_answer_parser.py; the inputs here are others. The limits are those of
docs/input-limits.md, "Exercise answers".
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from refusal import BadInput, assert_refused

ROOT = Path(__file__).resolve().parents[1]
EXERCISES = ROOT / "cases" / "exercises"
QUICK = 20.0  # seconds: inputs that once took minutes

HEAD = 'exercise = "dynamics_deluca_2r"\n'
B_OK = 'B = [["a1 + 2 a2 c2", "a3 + a2 c2"], ["a3 + a2 c2", "a3"]]\n'


def answer(body: str, *, head: str = HEAD) -> dict[str, str | bytes]:
    """An answer file a.toml to dynamics_deluca_2r with ``body`` after ``[answer]``."""
    return {"a.toml": f"{head}[answer]\n{body}"}


def b11(expr: str) -> dict[str, str | bytes]:
    """An answer whose B[1,1] is ``expr`` (the rest of B right)."""
    return answer(f'B = [["{expr}", "a3 + a2 c2"], ["a3 + a2 c2", "a3"]]\n')


def with_definitions(defs: str, body: str = B_OK) -> dict[str, str | bytes]:
    return {"a.toml": f"{HEAD}[definitions]\n{defs}[answer]\n{body}"}


def check(exercise: str = "dynamics_deluca_2r", ans: str = "a.toml", *options: str) -> tuple[str, ...]:
    return ("exercise", "check", exercise, ans, *options)


def exercise_file(model: str, entries: str, extra: str = "") -> str:
    """An exercise file: ``model`` is the body of [model], ``entries`` the [[entries]] tables."""
    return f'name = "mine"\n{extra}[model]\n{model}\n{entries}'


def dh_links(n: int, dynamic: bool = True) -> str:
    """[[model.links]] of an n-link arm with parameters l1.. (and m1.., I1..)."""
    out = []
    for i in range(1, n + 1):
        link = f'[[model.links]]\njoint = "revolute"\na = "l{i}"\n'
        if dynamic:
            link += f'mass = "m{i}"\ncom = ["-l{i}/2", "0", "0"]\ninertia = {{ zz = "I{i}" }}\n'
        out.append(link)
    return "".join(out)


def params(n: int) -> str:
    names = [f'l{i} = "positive", m{i} = "positive", I{i} = "positive"' for i in range(1, n + 1)]
    return "parameters = { " + ", ".join([*names, 'g0 = "positive"']) + " }\ngravity = [\"0\", \"-g0\", \"0\"]\n"


def wrist_exercise(robot: str, target: bool = True) -> str:
    """The spherical-wrist IK exercise on another robot (model.robot = ``robot``)."""
    text = (EXERCISES / "ik_spherical_wrist.toml").read_text()
    text = text.replace('robot = "spherical_wrist"', f'robot = "{robot}"')
    return text if target else text.replace('[target]\nkind = "rotation"\n', "")


IK_ANSWER = '[answer]\nsolutions = [["atan2(r23, r13)", "atan2(sqrt(r13^2 + r23^2), r33)", "atan2(r32, -r31)"]]\n'
WRIST_ROBOT = "spherical_wrist"


def fifo(name: str):
    def setup(tmp: Path) -> None:
        os.mkfifo(tmp / name)
    return setup


def sparse(name: str, size: int):
    def setup(tmp: Path) -> None:
        with open(tmp / name, "wb") as fh:
            fh.truncate(size)
    return setup


def denominators(k: int) -> str:
    """A sum of k reciprocals of distinct binomials: over a common denominator 2^k terms."""
    names = ["l1", "l2", "d1", "d2", "m1", "m2", "g0", "I_c1zz", "I_c2zz"]
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1:]]
    return " + ".join(f"1/({a} + {b})" for a, b in pairs[:k])


BOMB = "(q1 + q2 + qd1 + qd2 + a1 + a2 + a3 + a4 + a5 + l1)^10"  # issue 15's "degree-10 power of a 10-term sum"
PHYSICAL_BOMB = "(q1 + q2 + qd1 + qd2 + l1 + l2 + d1 + d2 + m1 + m2)^10"  # no coefficients: 92,378 terms, accepted

CORPUS: list[BadInput] = [
    # ---------------------------------------------------------------- the answer file itself
    BadInput("answer-empty-file", check(), ("a.toml: toml: empty file",), files={"a.toml": ""}),
    BadInput("answer-latin-1", check(), ("a.toml: file: not UTF-8 text (byte 2", "TOML files are UTF-8"),
             files={"a.toml": ("# é\n" + HEAD + "[answer]\n" + B_OK).encode("latin-1")}),
    BadInput("answer-utf-16", check(), ("a.toml: file: not UTF-8 text (byte 0",),
             files={"a.toml": (HEAD + "[answer]\n" + B_OK).encode("utf-16")}),
    BadInput("answer-is-a-directory", check(ans="d.toml"), ("d.toml: file: is a directory, not an answer file",),
             files={"d.toml/x": ""}),
    BadInput("answer-dev-zero", check(ans="/dev/zero"), ("/dev/zero: file: not a regular file",), timeout=QUICK),
    BadInput("answer-fifo", check(), ("a.toml: file: not a regular file",), setup=fifo("a.toml"), timeout=QUICK),
    BadInput("answer-missing", check(ans="none.toml"), ("none.toml: file: no such file",)),
    BadInput("answer-sparse-64-mib", check(),
             ("a.toml: file: 64.0 MiB is more than an answer file may have (250.0 KiB)",),
             setup=sparse("a.toml", 1 << 26), timeout=QUICK),
    BadInput("answer-inline-tables-5000-deep", check(), ("a.toml: toml: arrays or inline tables nested too deeply",),
             files=answer("B = " + "{a = " * 5000 + "1" + "}" * 5000 + "\n")),
    BadInput("answer-dotted-key-40000-parts", check(), ("a.toml: toml: a dotted key of more than 64 parts",),
             files=answer("B." + ".".join(["x"] * 40_000) + " = 1\n"), timeout=QUICK),
    BadInput("answer-duplicate-entry", check(), ("a.toml: toml: not valid TOML: Cannot overwrite a value",),
             files=answer(B_OK + B_OK)),
    BadInput("answer-duplicate-answer-table", check(), ("a.toml: toml: not valid TOML: Cannot declare ('answer',)",),
             files=answer(B_OK + "[answer]\ng = [\"0\", \"0\"]\n")),
    BadInput("answer-unknown-top-level-key", check(), ("a.toml: grade: unknown key",),
             files={"a.toml": f"{HEAD}grade = 10\n[answer]\n{B_OK}"}),
    BadInput("answer-no-answer-table", check(), ("a.toml: answer: missing [answer] table (entries: B, C, g)",),
             files={"a.toml": HEAD + 'student = "me"\n'}),
    BadInput("answer-answer-is-a-string", check(), ("a.toml: answer: expected a table, got str",),
             files={"a.toml": HEAD + 'answer = "B = a1"\n'}),
    BadInput("answer-exercise-is-a-table", check(), ("a.toml: exercise: expected a string, got dict",),
             files={"a.toml": f"[exercise]\nname = 1\n[answer]\n{B_OK}"}),
    BadInput("answer-student-is-a-table", check(), ("a.toml: student: expected a string, got dict",),
             files={"a.toml": f"student = {{ name = 1 }}\n[answer]\n{B_OK}"}),
    BadInput("answer-is-the-exercise-file", check(ans=str(EXERCISES / "dynamics_deluca_2r.toml")),
             ("dynamics_deluca_2r.toml: entries: unknown key (allowed: answer, definitions, exercise, notes, "
              "student)",)),
    # ---------------------------------------------------------------- entries of the wrong type or shape
    BadInput("entry-table-instead-of-matrix", check(), ("a.toml: answer.B: expected a 2 x 2 matrix", "got dict"),
             files=answer("B = { row1 = 1 }\n")),
    BadInput("entry-date", check(), ("a.toml: answer.B: expected a 2 x 2 matrix", "got date"),
             files=answer("B = 2024-01-01\n")),
    BadInput("entry-boolean-scalar", check("stanford_m11"), ("a.toml: answer.m11: expected an expression",
                                                             "got a boolean"),
             files={"a.toml": "[answer]\nm11 = true\n"}),
    BadInput("entry-ragged-rows", check(), ("a.toml: answer.B[2]: expected 2 expressions in row 2, got 1",),
             files=answer('B = [["a1", "a3"], ["a3"]]\n')),
    BadInput("entry-row-and-string-mixed", check(), ("a.toml: answer.B: expected a 2 x 2 matrix",
                                                     "got a list that is not rows"),
             files=answer('B = [["a1", "a3"], "a3"]\n')),
    BadInput("entry-list-in-a-cell", check(), ("a.toml: answer.B[1,1]: expected an expression", "got list"),
             files=answer('B = [[["a1"], "a3"], ["a3", "a3"]]\n')),
    BadInput("entry-empty-matrix", check(), ("a.toml: answer.B: expected a 2 x 2 matrix", "got 0 rows"),
             files=answer("B = []\n")),
    BadInput("entry-minus-infinity", check(), ("a.toml: answer.B[1,2]: number -inf is not finite",),
             files=answer('B = [["a1", -inf], ["a3", "a3"]]\n')),
    BadInput("entry-float-1e308", check(), ("a.toml: answer.B[1,1]: number '1e+308': decimal exponent",),
             files=answer('B = [[1e308, "a3"], ["a3", "a3"]]\n')),
    BadInput("entry-cyrillic-a", check(), ("a.toml: answer.B[1,1]: character 'а' (U+0430) is not allowed",),
             files=b11("а1 + 2 a2 c2")),
    BadInput("entry-zero-width-space", check(), ("a.toml: answer.B[1,1]: character '\\u200b' (U+200B)",),
             files=b11("a1\u200b + 2 a2 c2")),
    BadInput("entry-right-to-left-override", check(), ("a.toml: answer.B[1,1]: character '\\u202e' (U+202E)",),
             files=b11("a1 + \u202e2 a2 c2")),
    BadInput("entry-19000-character-name", check(), ("a.toml: answer.B[1,1]: unknown name 'xxxxxxxx",
                                                     "(19000 characters)"),
             files=b11("x" * 19_000), timeout=QUICK),
    BadInput("entry-100000-character-key", check(), ("a.toml: answer.kkkkkkkk", "(100000 characters): unknown key "
                                                     "(allowed: B, C, g)"),
             files=answer("k" * 100_000 + " = 1\n")),
    BadInput("entry-power-tower-2-2-2-2-2", check(), ("a.toml: answer.B[1,1]: exponent 16 is out of range",),
             files=b11("2^2^2^2^2")),
    BadInput("entry-factorial", check(), ("a.toml: answer.B[1,1]: '!' is not an operator of answers",),
             files=b11("a1 + 2 a2 c2 + q1!")),
    # ---------------------------------------------------------------- too large to check (the budget)
    BadInput("entry-degree-10-power-of-10-terms", check(), ("a.toml: answer.B[1,1]: answer too large to check: "
                                                           "about 3.27e+06 terms", "coefficients a1, a2, a3, a4, a5",
                                                           "(limit 100000)"),
             files=b11(BOMB), timeout=QUICK),
    BadInput("entry-eight-items-of-92378-terms", check(),
             ("a.toml: answer.C[1,2]: answer too large to check: the answer as a whole is over 500000 terms",),
             files=answer(f'B = [["{PHYSICAL_BOMB}", "{PHYSICAL_BOMB}"], ["{PHYSICAL_BOMB}", "{PHYSICAL_BOMB}"]]\n'
                          f'C = [["{PHYSICAL_BOMB}", "{PHYSICAL_BOMB}"], ["{PHYSICAL_BOMB}", "{PHYSICAL_BOMB}"]]\n'),
             timeout=QUICK),
    BadInput("entry-bomb-through-a-definition", check(),
             ("a.toml: answer.B[2,2]: answer too large to check", "with your definitions and the coefficients"),
             files=with_definitions('k = "(a1 + a2 + a3 + a4 + a5 + q1)^9"\n',
                                    'B = [["a1", "a3"], ["a3", "k"]]\n'), timeout=QUICK),
    BadInput("entry-cos-12q1-to-the-12", check(), ("a.toml: answer.B[1,1]: answer too large to check: total degree "
                                                   "about 144",),
             files=b11("cos(12 q1)^12"), timeout=QUICK),
    BadInput("entry-trig-multiples-product", check(), ("a.toml: answer.B[1,1]: answer too large to check: about "
                                                       "2.58e+07 terms",),
             files=b11("(cos(12 q1) cos(12 q2))^6"), timeout=QUICK),
    BadInput("entry-17-distinct-denominators", check(), ("a.toml: answer.B[1,1]: answer too large to check: about "
                                                         "1.25e+06 terms",),
             files=b11(denominators(17)), timeout=QUICK),
    # ---------------------------------------------------------------- definitions
    BadInput("definitions-cycle", check(), ("a.toml: definitions: k: 'j' is this definition or a later one",
                                            "(no cycles)"),
             files=with_definitions('k = "j + 1"\nj = "k"\n')),
    BadInput("definitions-self-reference", check(), ("a.toml: definitions: k: 'k' is this definition or a later one",),
             files=with_definitions('k = "2 k"\n')),
    BadInput("definitions-a-string", check(), ("a.toml: definitions: expected a table, got str",),
             files={"a.toml": f'{HEAD}definitions = "k = a2 s2"\n[answer]\n{B_OK}'}),
    BadInput("definition-a-table", check(), ("a.toml: definitions: k: expected an expression", "got dict"),
             files=with_definitions("k = { a = 1 }\n")),
    BadInput("definitions-101", check(), ("a.toml: definitions: 101 definitions (limit 100)",),
             files=with_definitions("".join(f'k{i} = "{i}"\n' for i in range(101)))),
    BadInput("definition-name-5000-characters", check(), ("a.toml: definitions: kkkk", "is longer than 40 characters"),
             files=with_definitions("k" * 5000 + ' = "1"\n')),
    # ---------------------------------------------------------------- conditions
    BadInput("condition-2-to-the-32-alternatives", check("deluca_q1"),
             ("a.toml: answer.condition: 4294967296 alternatives ('or') in total (limit 16)",),
             files={"a.toml": "[answer]\ncondition = [" + ", ".join(['"d2 = 0 or m2 = 0"'] * 32) + "]\n"},
             timeout=QUICK),
    BadInput("condition-a-number", check("deluca_q1"), ("a.toml: answer.condition: expected a condition string, "
                                                        "got int",),
             files={"a.toml": "[answer]\ncondition = 0\n"}),
    BadInput("condition-empty-list", check("deluca_q1"), ("a.toml: answer.condition: expected a condition string or "
                                                          "a list of 1..32",),
             files={"a.toml": "[answer]\ncondition = []\n"}),
    BadInput("condition-joint-variable", check("deluca_q1"), ("a.toml: answer.condition: unknown name 'q1'",),
             files={"a.toml": '[answer]\ncondition = "q1 = 0"\n'}),
    # ---------------------------------------------------------------- inverse-kinematics solutions
    BadInput("ik-17-solutions", check("ik_spherical_wrist"),
             ("a.toml: answer.solutions: 17 solutions: at most 16 solutions are checked (the exercise asks for 2)",),
             files={"a.toml": "[answer]\nsolutions = [" + ", ".join(['["0", "0", "0"]'] * 17) + "]\n"}),
    BadInput("ik-solution-of-2-angles", check("ik_spherical_wrist"),
             ("a.toml: answer.solutions[1]: expected solution 1 as a list of 3 expressions (one per joint), "
              "got 2 expressions",),
             files={"a.toml": '[answer]\nsolutions = [["0", "0"]]\n'}),
    BadInput("ik-solutions-a-string", check("ik_spherical_wrist"),
             ("a.toml: answer.solutions: expected a list of solutions, each a list of 3 expressions, got str",),
             files={"a.toml": '[answer]\nsolutions = "atan2(r23, r13)"\n'}),
    # ---------------------------------------------------------------- exercise files
    BadInput("exercise-missing", check("none.toml"), ("none.toml: file: no such file",), files=answer(B_OK)),
    BadInput("exercise-is-a-directory", check("e.toml"), ("e.toml: file: is a directory, not an exercise file",),
             files={**answer(B_OK), "e.toml/x": ""}),
    BadInput("exercise-neither-name-nor-toml", check("dynamics"), ("dynamics: exercise: not a bundled exercise",),
             files=answer(B_OK)),
    BadInput("exercise-invalid-toml", check("e.toml"), ("e.toml: toml: not valid TOML",),
             files={**answer(B_OK), "e.toml": "[model\n"}),
    BadInput("exercise-entries-are-numbers", check("e.toml"), ("e.toml: entries[1]: expected a table, got int",),
             files={**answer(B_OK), "e.toml": 'entries = [1, 2]\n[model]\nrobot = "deluca_2r"\n'}),
    BadInput("exercise-links-are-numbers", check("e.toml"), ("e.toml: model.links: expected a non-empty list of "
                                                             "[[model.links]] tables",),
             files={**answer(B_OK), "e.toml": exercise_file("links = [1, 2]", '[[entries]]\nkey = "B"\n')}),
    BadInput("exercise-name-is-a-table", check("e.toml"), ("e.toml: name: expected a string, got dict",),
             files={**answer(B_OK), "e.toml": exercise_file(params(2), dh_links(2) + '[[entries]]\nkey = "B"\n'
                                                            'quantity = "B"\n').replace('name = "mine"', "name = {}")}),
    BadInput("exercise-robot-field-names-a-missing-file", check("ik.toml", "a.toml"),
             ("ik.toml: model.robot: cannot load 'other.toml':", "other.toml: file: no such file"),
             files={"ik.toml": wrist_exercise("other.toml"), "a.toml": IK_ANSWER}),
    BadInput("exercise-robot-field-names-a-broken-urdf", check("ik.toml", "a.toml"),
             ("ik.toml: model.robot: cannot load 'arm.urdf':", "arm.urdf"),
             files={"ik.toml": wrist_exercise("arm.urdf"), "a.toml": IK_ANSWER, "arm.urdf": "<robot name='x'"}),
    BadInput("exercise-robot-with-7-joints", check("ik.toml", "a.toml"),
             ("ik.toml: model.robot: 'panda' has 7 joints: exercises are checked for at most 6 joints",),
             files={"ik.toml": wrist_exercise("panda"), "a.toml": IK_ANSWER}),
    BadInput("exercise-ik-on-a-robot-without-a-wrist", check("ik.toml", "a.toml"),
             ("ik.toml: model.robot: 'puma560' is not a spherical wrist",),
             files={"ik.toml": wrist_exercise("puma560"), "a.toml": IK_ANSWER}),
    BadInput("exercise-ik-without-a-target", check("ik.toml", "a.toml"),
             ("ik.toml: target: ik_solutions entries need a [target] table",),
             files={"ik.toml": wrist_exercise(WRIST_ROBOT, target=False), "a.toml": IK_ANSWER}),
    BadInput("exercise-7-links", check("e.toml"),
             ("e.toml: model.links: 7 links: exercises are checked for at most 6 joints",),
             files={**answer(B_OK), "e.toml": exercise_file(params(7), dh_links(7) + '[[entries]]\nkey = "B"\n'
                                                            'quantity = "fk"\n')}),
    BadInput("exercise-coriolis-of-5-links", check("e.toml"),
             ("e.toml: entries[1].quantity: C of a 5-joint model", "n <= 4"),
             files={**answer(B_OK), "e.toml": exercise_file(params(5), dh_links(5) + '[[entries]]\nkey = "C"\n'
                                                            'quantity = "C"\n')}, timeout=QUICK),
    BadInput("exercise-robot-and-links", check("e.toml"), ("e.toml: model.robot: give either model.robot or",),
             files={**answer(B_OK), "e.toml": exercise_file('robot = "deluca_2r"\n' + params(2), dh_links(2)
                                                            + '[[entries]]\nkey = "B"\nquantity = "B"\n')}),
    BadInput("exercise-matrix-entry-on-a-robot-model", check("e.toml"),
             ("e.toml: entries[1].kind: matrix entries need a symbolic model",),
             files={**answer(B_OK), "e.toml": exercise_file('robot = "deluca_2r"', '[[entries]]\nkey = "B"\n'
                                                            'quantity = "B"\n')}),
    BadInput("exercise-target-rotation-nan", check("ik.toml", "a.toml"),
             ("ik.toml: target.R: expected a 3 x 3 list of finite numbers",),
             files={"ik.toml": wrist_exercise(WRIST_ROBOT).replace(
                 'kind = "rotation"', 'kind = "rotation"\nR = [[nan, 0, 0], [0, 1, 0], [0, 0, 1]]'),
                 "a.toml": IK_ANSWER}),
    BadInput("exercise-box-to-infinity", check("q3.toml"),
             ("q3.toml: entries[1].box.a1: expected [low, high], finite numbers with low < high",),
             files={"a.toml": '[answer]\npositive_definite = "a3 > 0"\n',
                    "q3.toml": (EXERCISES / "deluca_q3.toml").read_text().replace("a1 = [-1.0, 6.0]",
                                                                                  "a1 = [0.0, inf]")}),
    BadInput("exercise-repeated-rows", check("e.toml"),
             ("e.toml: entries[1].rows: expected a non-empty list of distinct integers in 1..2",),
             files={**answer(B_OK), "e.toml": exercise_file(params(2), dh_links(2) + '[[entries]]\nkey = "B"\n'
                                                            'quantity = "B"\nrows = [1, 1, 1, 1]\n')}),
    BadInput("exercise-depends-on-q-a-string", check("e.toml"),
             ("e.toml: entries[1].depends_on_q: expected true or false, got str",),
             files={**answer(B_OK), "e.toml": exercise_file(params(2), dh_links(2) + '[[entries]]\nkey = "B"\n'
                                                            'quantity = "B"\ndepends_on_q = "false"\n')}),
    BadInput("exercise-model-from-itself", check("stanford_m11.toml", "a.toml"),
             ("stanford_m11.toml: model.from: not another bundled exercise",),
             files={"stanford_m11.toml": 'name = "x"\n[model]\nfrom = "stanford_m11"\n[[entries]]\nkey = "B"\n',
                    "a.toml": "[answer]\nB = 1\n"}),
    # ---------------------------------------------------------------- options and the other sub-commands
    BadInput("option-seed-negative", check("dynamics_deluca_2r", "a.toml", "--seed", "-1"),
             ("--seed: expected a non-negative integer, got -1",), files=answer(B_OK)),
    BadInput("option-samples-zero", check("dynamics_deluca_2r", "a.toml", "--samples", "0"),
             ("--samples: expected 1..10000, got 0",), files=answer(B_OK)),
    BadInput("option-samples-100-million", check("dynamics_deluca_2r", "a.toml", "--samples", "100000000"),
             ("--samples: expected 1..10000, got 100000000",), files=answer(B_OK)),
    BadInput("option-html-is-a-directory", check("dynamics_deluca_2r", "a.toml", "--html", "out"),
             ("out: --html: is a directory",), files={**answer(B_OK), "out/keep.txt": "mine"},
             watch=("out", "out.part")),
    BadInput("option-html-under-a-file", check("dynamics_deluca_2r", "a.toml", "--html", "f/page.html"),
             ("f/page.html: --html: f is a file, not a folder",), files={**answer(B_OK), "f": "mine"},
             watch=("f",)),
    BadInput("derive-coefficients-that-do-not-span-B", ("exercise", "derive", "e.toml", "--quantity", "B",
                                                        "--coefficients"),
             ("e.toml: --coefficients: B is not a combination of the exercise's coefficients (k1)",),
             files={"e.toml": exercise_file('parameters = { l1 = "positive", m1 = "positive" }\n'
                                            'coefficients = { k1 = "l1" }\n', dh_links(1).replace("I1", "m1")
                                            + '[[entries]]\nkey = "B"\nquantity = "B"\n')}),
    BadInput("derive-an-exercise-on-a-bundled-robot", ("exercise", "derive", "ik_spherical_wrist", "--quantity", "fk"),
             ("ik_spherical_wrist: model: this exercise uses a bundled robot",)),
    BadInput("derive-a-7-joint-robot", ("exercise", "derive", "panda", "--quantity", "J"),
             ("panda: robot: 7 joints: closed forms are printed for n <= 4",)),
    BadInput("show-a-directory", ("exercise", "show", "e.toml"),
             ("e.toml: file: is a directory, not an exercise file",), files={"e.toml/x": ""}),
]

TARGET = 45


def test_the_corpus_is_large_and_distinct():
    assert len(CORPUS) >= TARGET
    assert len({c.id for c in CORPUS}) == len(CORPUS)
    assert len({(c.argv, repr(sorted(c.files.items())), c.setup) for c in CORPUS}) == len(CORPUS)


@pytest.mark.parametrize("case", CORPUS, ids=lambda c: c.id)
def test_refused(case: BadInput, tmp_path: Path) -> None:
    assert_refused(case, tmp_path)
