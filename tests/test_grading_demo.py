"""The demo class (cases/exercises/classes/robotics2_demo) graded in one command, against the
outcome planted in every file (robotics2_demo.expected.toml, written from the construction of
each answer: correct forms, typical mistakes, malformed, hostile and LaTeX answers).

The grader's scores table must give each planted verdict, name each planted wrong item, score
the entries by the points and partial rules of the exercise files, and refuse the bad files
in their rows only; results.json validates against its documented schema; the class page
shows every student with the students' text escaped."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from cases.exercises.loading import load_exercise

ROOT = Path(__file__).resolve().parents[1]
CLASSES = ROOT / "cases" / "exercises" / "classes"
DEMO = CLASSES / "robotics2_demo"
EXPECTED = tomllib.loads((CLASSES / "robotics2_demo.expected.toml").read_text())
SCHEMA = ROOT / "docs" / "gradescope-results.schema.json"


def _grade(out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "reports.cli", "exercise", "grade", str(DEMO), "--out", str(out),
                           "--jobs", "2", *extra], capture_output=True, text=True, timeout=900,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("demo") / "grades"
    p = _grade(out)
    assert p.returncode == 0, p.stderr[-2000:]
    return out


@pytest.fixture(scope="module")
def rows(report: Path) -> dict[tuple[str, str], dict[str, dict[str, str]]]:
    out: dict[tuple[str, str], dict[str, dict[str, str]]] = {}
    for r in csv.DictReader((report / "scores.csv").open(encoding="utf-8")):
        out.setdefault((r["student"], r["exercise"]), {})[r["entry"]] = r
    return out


@pytest.fixture(scope="module")
def texts(report: Path) -> dict[tuple[str, str, str], str]:
    """The free-text export: (student, exercise, entry) -> the text (a defused formula's
    apostrophe removed)."""
    out = {}
    for r in csv.DictReader((report / "free_text.csv").open(encoding="utf-8")):
        t = r["text"]
        out[(r["student"], r["exercise"], r["entry"])] = t[1:] if t.startswith("'") else t
    return out


def _cases() -> list[tuple[str, str, dict]]:
    return [(student, exercise, spec) for student, per in EXPECTED.items() if student != "meta"
            for exercise, spec in per.items()]


STUDENTS = sorted(s for s in EXPECTED if s != "meta")


def test_the_demo_class_is_large_and_varied() -> None:
    files = [p for p in DEMO.rglob("*.toml")]
    assert len(files) >= 40
    planted = " ".join(spec.get("planted", "") for _, _, spec in _cases()).lower()
    for kind in ("latex", "hostile", "missing", "sign", "degrees"):
        assert kind in planted, kind
    assert any("error" in spec for _, _, spec in _cases())
    assert any(isinstance(v, dict) and v.get("verdict") == "unreadable" for _, _, s in _cases() for v in s.values())


@pytest.mark.parametrize("student, exercise, spec", _cases(), ids=[f"{s}-{e}" for s, e, _ in _cases()])
def test_each_file_gets_its_planted_outcome(rows, texts, student: str, exercise: str, spec: dict) -> None:
    got = rows.get((student, exercise))
    assert got is not None, f"no rows for {student} {exercise}"
    ex = load_exercise(exercise)
    if "error" in spec:
        for r in got.values():
            assert r["verdict"] == "error", r
            assert spec["error"].lower() in r["hint"].lower(), r["hint"]
            assert float(r["points"]) == 0
        return
    for e in ex.entries:
        want = spec.get(e.key)
        if want is None:
            continue
        want = want if isinstance(want, dict) else {"verdict": want}
        r = got[e.key]
        verdict = "manual" if want["verdict"] == "not checked" and e.points > 0 else want["verdict"]
        assert r["verdict"] == verdict, (e.key, r["verdict"], r["hint"])
        if "reason" in want:
            assert want["reason"].lower() in r["hint"].lower(), r["hint"]
        if "text" in want:
            assert want["text"] in texts[(student, exercise, e.key)]
        if verdict == "correct":
            assert float(r["points"]) == e.points
        elif verdict == "wrong":
            wrong = want.get("wrong_items", [])
            for item in wrong:
                assert f"{item}:" in r["hint"], (item, r["hint"])
            if e.partial == "items" and wrong:
                items = int(r["items"])
                assert int(r["items_right"]) == items - len(wrong)
                assert float(r["points"]) == pytest.approx(e.points * (items - len(wrong)) / items, abs=1e-6)
            elif e.partial == "none":
                assert float(r["points"]) == 0
        elif verdict in ("missing", "unreadable", "manual"):
            assert float(r["points"]) == 0


def test_students_totals_add_up(report: Path, rows) -> None:
    students = {r["student"]: r for r in csv.DictReader((report / "students.csv").open(encoding="utf-8"))}
    assert set(students) == set(STUDENTS) == {s for s, _ in rows}
    for s, r in students.items():
        mine = [x for (st, _), per in rows.items() if st == s for x in per.values() if x["kind"] != "text"]
        assert float(r["score"]) == pytest.approx(sum(float(x["points"]) for x in mine), abs=1e-6)
        assert float(r["max_score"]) == pytest.approx(sum(float(x["max_points"]) for x in mine), abs=1e-6)


def test_results_json_of_every_student(report: Path) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(SCHEMA.read_text())
    students = sorted(p.name for p in (report / "results").iterdir())
    assert set(STUDENTS) == set(students)
    for s in students:
        data = json.loads((report / "results" / s / "results.json").read_text())
        jsonschema.validate(data, schema)
        assert data["score"] == pytest.approx(sum(t["score"] for t in data["tests"]), abs=1e-6)


def test_class_page_and_summary(report: Path) -> None:
    html = (report / "index.html").read_text(encoding="utf-8")
    for s in STUDENTS:
        assert f'id="s-{s}"' in html
    assert "<script>" not in html  # the page has no script, and students' text is escaped
    summary = json.loads((report / "summary.json").read_text())
    assert summary["students"] == len({p.name for p in DEMO.iterdir() if p.is_dir()}) == EXPECTED["meta"]["students"]
    assert summary["answer_files"] == EXPECTED["meta"]["answer_files"] >= 40
    assert sorted(f for fs in summary["ignored_files"].values() for f in fs) == EXPECTED["meta"]["ignored"]
    texts = list(csv.DictReader((report / "free_text.csv").open(encoding="utf-8")))
    assert texts and all(t["entry"] == "meaning" for t in texts)


def test_exam_mode_reveals_nothing(tmp_path: Path, rows) -> None:
    p = _grade(tmp_path / "exam", "--mode", "exam", "--exercise", "dynamics_deluca_2r", "--quiet")
    assert p.returncode == 0, p.stderr[-2000:]
    exam = list(csv.DictReader((tmp_path / "exam" / "scores.csv").open(encoding="utf-8")))
    assert exam
    for r in exam:
        if r["verdict"] == "wrong":
            parts = r["hint"].split("; ")
            assert all(part.endswith(": wrong") for part in parts), r["hint"]
        # the same points as in practice mode
        assert float(r["points"]) == float(rows[(r["student"], r["exercise"])][r["entry"]]["points"])
