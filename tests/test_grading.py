"""Grading a class (robocheck exercise grade): points and partial credit, modes, a bad file never
stopping the batch, the report files, results.json against its documented schema, the CLI.

Expected points come from the construction of each answer (the bundled wrong answers each plant
one documented mistake, e.g. B[1,1] missing the parallel-axis term: one of the four elements of
B wrong) and the points declared in the exercise files, not from the grader's output."""

from __future__ import annotations

import csv
import io
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from cases.exercises.batch import GradeSettings, grade_class
from cases.exercises.grading import EXAM, PRACTICE
from cases.exercises.loading import ANSWERS_DIR, load_exercise

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "docs" / "gradescope-results.schema.json"

# points declared in cases/exercises/dynamics_deluca_2r.toml: B 3, C 4, g 2, each partial = "items"
DYN = {"B": 3.0, "C": 4.0, "g": 2.0}


def _class_folder(root: Path) -> Path:
    """Six students: file-per-student and folder-per-student, correct, wrong, malformed, missing."""
    c = root / "class"
    c.mkdir()
    shutil.copy(ANSWERS_DIR / "dynamics_deluca_2r.toml", c / "ana.toml")
    shutil.copy(ANSWERS_DIR / "dynamics_deluca_2r.wrong_missing_term.toml", c / "bo.toml")
    shutil.copy(ANSWERS_DIR / "dynamics_deluca_2r.wrong_factor.toml", c / "cy.toml")
    (c / "dee.toml").write_text('exercise = "dynamics_deluca_2r"\n[answer\nB = 1\n')  # TOML syntax error
    # one unreadable entry (an unknown name in g), the rest correct
    text = (ANSWERS_DIR / "dynamics_deluca_2r.toml").read_text()
    bad = text.split("g = ", 1)[0] + 'g = ["theta1 + a4 c1", "a5 c12"]\n'
    (c / "eve").mkdir()
    (c / "eve" / "dynamics_deluca_2r.toml").write_text(bad)
    (c / "eve" / "notes.txt").write_text("not an answer")
    # a folder with no answer to the exercise: missing rows
    (c / "fay").mkdir()
    (c / "fay" / "notes.txt").write_text("forgot to submit")
    return c


@pytest.fixture(scope="module")
def graded(tmp_path_factory: pytest.TempPathFactory):
    folder = _class_folder(tmp_path_factory.mktemp("grading"))
    practice = grade_class(folder, GradeSettings(PRACTICE), exercises=["dynamics_deluca_2r"])
    exam = grade_class(folder, GradeSettings(EXAM), exercises=["dynamics_deluca_2r"])
    return folder, practice, exam


def _by(grades, student):
    return {r.entry: r for r in grades.rows if r.student == student}


def test_points_and_partial_credit(graded) -> None:
    _, g, _ = graded
    ana, bo, cy = _by(g, "ana"), _by(g, "bo"), _by(g, "cy")
    assert {k: r.points for k, r in ana.items()} == DYN
    # bo: B[1,1] lacks m2 d2^2 (1 of 4 elements wrong), C and g right
    assert bo["B"].verdict == "wrong" and (bo["B"].items_right, bo["B"].items) == (3, 4)
    assert bo["B"].points == pytest.approx(DYN["B"] * 3 / 4)
    assert bo["C"].points == DYN["C"] and bo["g"].points == DYN["g"]
    # cy: b_11 without its 2 (1 of 4) and g_2 twice too large (1 of 2)
    assert cy["B"].points == pytest.approx(DYN["B"] * 3 / 4)
    assert cy["g"].points == pytest.approx(DYN["g"] / 2)
    assert all(r.max_points == DYN[k] for k, r in cy.items())


def test_all_or_nothing_entries(tmp_path: Path) -> None:
    """deluca_q1's entries are all or nothing (no partial): a wrong condition scores 0."""
    c = tmp_path / "c"
    c.mkdir()
    shutil.copy(ANSWERS_DIR / "deluca_q1.wrong_condition.toml", c / "x.toml")
    shutil.copy(ANSWERS_DIR / "deluca_q1.toml", c / "y.toml")
    g = grade_class(c, GradeSettings())
    x, y = _by(g, "x"), _by(g, "y")
    ex = load_exercise("deluca_q1")
    assert x["condition"].verdict == "wrong" and x["condition"].points == 0
    assert y["condition"].points == ex.entry("condition").points
    # the free-text entry is graded by hand: no automatic points, its max kept for the teacher
    assert y["meaning"].verdict == "manual" and y["meaning"].points == 0
    assert y["meaning"].max_points == ex.entry("meaning").points


def test_a_bad_file_never_stops_the_batch(graded) -> None:
    _, g, _ = graded
    dee, eve, fay = _by(g, "dee"), _by(g, "eve"), _by(g, "fay")
    assert set(dee) == set(DYN) and all(r.verdict == "error" and r.points == 0 for r in dee.values())
    assert "toml" in dee["B"].hint.lower() and "dee.toml" in dee["B"].hint
    # eve: only g is unreadable (the unknown name is named), B and C are checked and right
    assert eve["g"].verdict == "unreadable" and "theta1" in eve["g"].hint
    assert eve["B"].verdict == "correct" and eve["C"].verdict == "correct"
    assert all(r.verdict == "missing" for r in fay.values()) and set(fay) == set(DYN)
    assert g.ignored == {"eve": ["eve/notes.txt"], "fay": ["fay/notes.txt"]}
    assert g.students == ["ana", "bo", "cy", "dee", "eve", "fay"]


def test_exam_mode_hides_how_an_item_is_wrong(graded) -> None:
    _, practice, exam = graded
    p, e = _by(practice, "bo")["B"], _by(exam, "bo")["B"]
    assert "missing" in p.hint and "counterexample" in p.hint and "B[1,1]" in p.hint
    assert e.hint == "B[1,1]: wrong"
    for r in exam.rows:
        assert "expected" not in r.hint and "counterexample" not in r.hint and "reference" not in r.hint
    # the points do not depend on the mode
    assert [r.points for r in practice.rows] == [r.points for r in exam.rows]


def test_jobs_do_not_change_the_scores(graded) -> None:
    from reports.grade_outputs import scores_csv

    folder, g1, _ = graded
    g2 = grade_class(folder, GradeSettings(PRACTICE), exercises=["dynamics_deluca_2r"], jobs=2)

    def table(g):  # the seconds column is a measurement
        rows = list(csv.DictReader(io.StringIO(scores_csv(g.rows))))
        return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]

    assert table(g1) == table(g2)


def test_cpu_budget_per_answer(tmp_path: Path) -> None:
    """With almost no CPU for symbolic work a correct answer is still graded right, at the samples."""
    c = tmp_path / "c"
    c.mkdir()
    shutil.copy(ANSWERS_DIR / "dynamics_deluca_2r.toml", c / "a.toml")
    g = grade_class(c, GradeSettings(cpu=1e-3))
    rows = _by(g, "a")
    assert all(r.verdict == "correct" for r in rows.values())
    assert any(r.method == "numeric only" for r in rows.values())


def test_results_json_matches_the_documented_schema(graded) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    from reports.grade_outputs import gradescope_results

    _, g, exam = graded
    schema = json.loads(SCHEMA.read_text())
    for grades in (g, exam):
        for student in grades.students:
            data = gradescope_results(grades, student, "visible")
            jsonschema.validate(data, schema)
            # the score is the sum of the tests' scores, the max score of their max scores
            assert data["score"] == pytest.approx(sum(t["score"] for t in data["tests"]))
            assert data["max_score"] == pytest.approx(sum(t["max_score"] for t in data["tests"]))
            assert data["max_score"] == pytest.approx(sum(DYN.values()))
    bo = gradescope_results(g, "bo", "visible")
    assert bo["score"] == pytest.approx(sum(DYN.values()) - DYN["B"] / 4)
    assert [t["number"] for t in bo["tests"]] == ["1.1", "1.2", "1.3"]
    assert [t["status"] for t in bo["tests"]] == ["failed", "passed", "passed"]


def test_schema_rejects_a_wrong_shape() -> None:
    """The schema is not vacuous: a result without tests or with a bad status is invalid."""
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(SCHEMA.read_text())
    ok = {"score": 1, "max_score": 1, "output": "", "visibility": "visible",
          "tests": [{"name": "x", "number": "1.1", "score": 1, "max_score": 1, "status": "passed", "output": "",
                     "visibility": "visible"}]}
    jsonschema.validate(ok, schema)
    for bad in ({**ok, "tests": [{**ok["tests"][0], "status": "ok"}]}, {k: v for k, v in ok.items() if k != "tests"},
                {**ok, "visibility": "public"}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)


def _run(*argv: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "reports.cli", *argv], cwd=cwd, capture_output=True, text=True,
                          timeout=300, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


def test_cli_writes_the_report(graded, tmp_path: Path) -> None:
    folder, g, _ = graded
    out = tmp_path / "rep"
    p = _run("exercise", "grade", str(folder), "--out", str(out), "--exercise", "dynamics_deluca_2r", "--quiet",
             cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "6 students" in p.stdout and str(out / "index.html") in p.stdout
    names = {q.relative_to(out).as_posix() for q in out.rglob("*") if q.is_file()}
    assert {"scores.csv", "scores.json", "students.csv", "summary.json", "free_text.csv", "grade.json",
            "index.html"} <= names
    assert {f"results/{s}/results.json" for s in g.students} <= names
    rows = list(csv.DictReader((out / "scores.csv").open()))
    assert len(rows) == 6 * 3
    students = {r["student"]: r for r in csv.DictReader((out / "students.csv").open())}
    assert float(students["ana"]["score"]) == sum(DYN.values()) and students["ana"]["percent"] == "100.0"
    assert float(students["fay"]["score"]) == 0 and float(students["fay"]["max_score"]) == sum(DYN.values())
    html = (out / "index.html").read_text()
    assert "Entries by student" in html and "v-partial" in html and "<script" not in html
    # a second run over an earlier grade report replaces it; a folder of other files is refused
    p = _run("exercise", "grade", str(folder), "--out", str(out), "--exercise", "dynamics_deluca_2r", "--quiet",
             cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    other = tmp_path / "mine"
    other.mkdir()
    (other / "thesis.tex").write_text("keep me")
    p = _run("exercise", "grade", str(folder), "--out", str(other), cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "folder of other files" in p.stderr
    assert [q.name for q in other.iterdir()] == ["thesis.tex"]


def test_html_escapes_the_students_text(tmp_path: Path) -> None:
    c = tmp_path / "c"
    c.mkdir()
    text = (ANSWERS_DIR / "deluca_q1.toml").read_text()
    start = text.index('meaning = """')
    end = text.index('"""', start + 13) + 3
    (c / "mal.toml").write_text(text[:start] + 'meaning = "<script>alert(1)</script> d2 = 0"' + text[end:])
    from reports.grade_html import class_page
    from reports.grade_outputs import free_text_csv

    g = grade_class(c, GradeSettings())
    html = class_page(g)
    assert "<script>alert(1)</script>" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    rows = list(csv.DictReader(io.StringIO(free_text_csv(g))))
    assert [(r["student"], r["entry"]) for r in rows] == [("mal", "meaning")]
    assert rows[0]["text"] == "<script>alert(1)</script> d2 = 0"  # the export keeps the text as written


def test_submission_mode_writes_one_results_json(tmp_path: Path) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    sub = tmp_path / "submission"
    sub.mkdir()
    shutil.copy(ANSWERS_DIR / "dynamics_deluca_2r.wrong_sign.toml", sub / "answer.toml")
    res = tmp_path / "results" / "results.json"
    p = _run("exercise", "grade", str(sub), "--submission", "--exercise", "dynamics_deluca_2r",
             "--results-json", str(res), "--out", str(tmp_path / "rep"), "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    data = json.loads(res.read_text())
    jsonschema.validate(data, json.loads(SCHEMA.read_text()))
    assert 0 < data["score"] < data["max_score"] == sum(DYN.values())


@pytest.mark.parametrize("argv, needle", [
    (["--exercise", "no_such_exercise"], "no_such_exercise"),
    (["--samples", "0"], "--samples"),
    (["--jobs", "0"], "--jobs"),
    (["--cpu-per-answer", "nan"], "--cpu-per-answer"),
    (["--results-json", "r.json"], "--submission"),
])
def test_cli_refuses_bad_options(graded, tmp_path: Path, argv: list[str], needle: str) -> None:
    folder, _, _ = graded
    p = _run("exercise", "grade", str(folder), "--out", str(tmp_path / "rep"), *argv, cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and needle in p.stderr, p.stderr
    assert "Traceback" not in p.stderr and not (tmp_path / "rep").exists()


@pytest.mark.parametrize("kind", ["missing", "file", "empty"])
def test_cli_refuses_a_folder_that_is_not_a_class(tmp_path: Path, kind: str) -> None:
    folder = tmp_path / "f"
    if kind == "file":
        folder.write_text("x")
    elif kind == "empty":
        folder.mkdir()
        (folder / "readme.txt").write_text("x")
    p = _run("exercise", "grade", str(folder), "--out", str(tmp_path / "rep"), cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and str(folder) in p.stderr, p.stderr
    assert not (tmp_path / "rep").exists()


def test_csv_cells_are_never_formulas() -> None:
    """A student's text starting with = (or + - @) is not run by a spreadsheet opening the CSV."""
    from reports.grade_outputs import _csv, defused

    assert defused('=HYPERLINK("http://x", "click")') == '\'=HYPERLINK("http://x", "click")'
    assert defused("@SUM(A1)") == "'@SUM(A1)" and defused("-1+1") == "'-1+1"
    assert defused("d2 = 0") == "d2 = 0" and defused(-1.5) == -1.5
    rows = list(csv.DictReader(io.StringIO(_csv(("text",), [{"text": "=1+1"}]))))
    assert rows == [{"text": "'=1+1"}]


def test_reference_beside_a_custom_exercise_is_its_closed_form(tmp_path: Path) -> None:
    """For an exercise without a bundled model answer the page shows the reference closed forms:
    each, parsed back by the answer parser, equals the reference matrix element."""
    import sympy as sp

    from cases.exercises.answer_view import reference_view
    from cases.exercises.evaluation import to_sympy
    from cases.exercises.loading import EXERCISES_DIR
    from cases.exercises.parser import free_names, parse_expression
    from cases.exercises.reference import Reference

    p = tmp_path / "my_2r.toml"
    p.write_text((EXERCISES_DIR / "dynamics_deluca_2r.toml").read_text().replace(
        'name = "dynamics_deluca_2r"', 'name = "my_2r"'))
    ex = load_exercise(p)
    view = reference_view(ex)
    ref = Reference(ex)
    for spec in ex.entries:
        M = ref.matrix(spec)
        assert len(view[spec.key]) == M.shape[0] * M.shape[1]
        for k, text in enumerate(view[spec.key].values()):
            node = parse_expression(text, spec.namespace).node
            table = {n: sp.Symbol(n, real=True) for n in free_names(node)}
            mine = to_sympy(node, table).subs({s: ref.symbols[str(s)] for s in table.values()
                                               if str(s) in ref.symbols})
            assert sp.simplify(mine - M[k // M.shape[1], k % M.shape[1]]) == 0, (spec.key, k, text)


def test_points_are_printed_as_people_write_them() -> None:
    from cases.exercises.grading import points_text

    assert [points_text(x) for x in (0.0, 2.0, 10.0, 100.0, 2.25, 4 / 3, 14.5833333)] == \
        ["0", "2", "10", "100", "2.25", "1.33", "14.58"]
