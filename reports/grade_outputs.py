"""The files of ``robocheck exercise grade --out DIR``, written all at once or not at all.

DIR holds:

- ``scores.csv`` and ``scores.json``: one row per student, exercise and entry (verdict,
  points, max points, items right of items, hint, seconds, file; :class:`~cases.exercises.grading.ScoreRow`);
- ``students.csv``: one row per student (score, max score, percent, per exercise);
- ``summary.json``: the class summary (:mod:`reports.grade_summary`);
- ``free_text.csv``: the text entries, for grading by hand (in every CSV a text cell that a
  spreadsheet would run as a formula, such as ``=HYPERLINK(...)``, starts with an apostrophe;
  the JSON files keep every text as written);
- ``results/<student>/results.json``: a Gradescope autograder result per student
  (:func:`gradescope_results`, shape in docs/grading.md and docs/gradescope-results.schema.json);
- ``index.html``: the class page (:mod:`reports.grade_html`);
- ``grade.json``: the settings, which mark DIR as a grade report.

DIR must be new, empty, or an earlier grade report (a ``grade.json`` in it): a folder of other
files is refused before any work. The files are written into a fresh sibling folder that
then replaces DIR, so an interrupted or failed write leaves DIR as it was.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cases.exercises.batch import ClassGrades
from cases.exercises.grading import EXAM, ScoreRow, automatic, points_text, round_points, totals
from refmodel.errors import RobocheckError

MANIFEST = "grade.json"
SCORE_FIELDS = ("student", "exercise", "entry", "title", "kind", "verdict", "method", "points", "max_points",
                "items_right", "items", "hint", "seconds", "file")
GRADESCOPE_VISIBILITY = ("hidden", "after_due_date", "after_published", "visible")


class GradeOutputError(RobocheckError, ValueError):
    """An --out that cannot hold a grade report (exit code 2, nothing written)."""


def check_out(out: Path) -> None:
    """Refuse an --out that is a file, under a file, or a folder of other files."""
    if not str(out).strip():
        raise GradeOutputError("--out: empty path")
    if out.exists() or out.is_symlink():
        if not out.is_dir() or out.is_symlink():
            raise GradeOutputError(f"{out}: --out: exists and is not a folder")
        if any(out.iterdir()) and not (out / MANIFEST).is_file():
            raise GradeOutputError(f"{out}: --out: a folder of other files (no {MANIFEST}): give a new folder")
    else:
        blocker = next((p for p in out.parents if p.exists() and not p.is_dir()), None)
        if blocker is not None:
            raise GradeOutputError(f"{out}: --out: {blocker} is a file, not a folder")


#: first characters that make a spreadsheet read a cell as a formula (CSV injection)
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def defused(value: Any) -> Any:
    """A text cell that a spreadsheet would run as a formula (``=HYPERLINK(...)``, written by a
    student) gets a leading apostrophe, which spreadsheets show as text; numbers are kept."""
    if isinstance(value, str) and value.startswith(_FORMULA_START):
        return "'" + value
    return value


def _csv(fields: tuple[str, ...], rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(fields), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: defused(r.get(k, "")) for k in fields})
    return buf.getvalue()


def scores_csv(rows: list[ScoreRow]) -> str:
    return _csv(SCORE_FIELDS, [_rounded(r.to_dict()) for r in rows])


def _rounded(d: dict[str, Any]) -> dict[str, Any]:
    d = dict(d)
    d["seconds"] = round(d["seconds"], 3)
    d["points"], d["max_points"] = round_points(d["points"]), round_points(d["max_points"])
    return d


def students_csv(grades: ClassGrades) -> str:
    from reports.grade_summary import student_totals

    fields = ("student", "score", "max_score", "percent", *(f"{n}" for n in grades.assignment), "files_refused",
              "entries_by_hand")
    rows = []
    for s in student_totals(grades):
        d: dict[str, Any] = {"student": s.student, "score": s.score, "max_score": s.max_score, "percent": s.percent,
                             "files_refused": s.files_refused, "entries_by_hand": s.manual}
        for n, (sc, mx) in s.by_exercise.items():
            d[n] = f"{points_text(sc)}/{points_text(mx)}"
        rows.append(d)
    return _csv(fields, rows)


def free_text_csv(grades: ClassGrades) -> str:
    rows = []
    for g in grades.files:
        for r in g.rows:
            if r.kind == "text":
                rows.append({"student": r.student, "exercise": r.exercise, "entry": r.entry, "title": r.title,
                             "max_points": r.max_points, "points": "", "text": g.texts.get(r.entry, ""),
                             "file": r.file})
    return _csv(("student", "exercise", "entry", "title", "max_points", "points", "text", "file"), rows)


def gradescope_results(grades: ClassGrades, student: str, visibility: str = "visible") -> dict[str, Any]:
    """A Gradescope autograder ``results.json`` for one student: the score and max score of
    the automatic entries, one test per entry (``number`` "exercise.entry", 1-based), the
    hint as the test's output (in exam mode only which items are wrong)."""
    files = [g for g in grades.files if g.student == student]
    rows = [r for g in files for r in g.rows if automatic(r) and r.exercise in grades.assignment]
    score, max_score = totals(rows)
    tests = []
    for r in rows:
        x = grades.assignment.index(r.exercise) + 1
        y = [s.key for s in grades.exercises[r.exercise].entries].index(r.entry) + 1
        status = "passed" if r.verdict == "correct" else "failed"
        output = f"{r.verdict}" + (f" ({r.method})" if r.method else "") + (f": {r.hint}" if r.hint else "")
        tests.append({"name": f"{r.exercise}: {r.entry} ({r.title})" if r.title else f"{r.exercise}: {r.entry}",
                      "number": f"{x}.{y}", "score": r.points, "max_score": r.max_points, "status": status,
                      "output": output, "tags": [r.exercise, r.kind], "visibility": visibility})
    by_hand = sum(1 for g in files for r in g.rows if r.verdict == "manual")
    refused = [g.error for g in files if g.error]
    output = (f"robocheck exercise grade ({grades.settings.mode} mode, seed {grades.settings.seed}): "
              f"{points_text(score)} of {points_text(max_score)} points")
    if by_hand:
        output += f"; {by_hand} free-text entr{'y' if by_hand == 1 else 'ies'} graded by hand"
    if refused:
        output += "; not graded: " + "; ".join(refused)
    return {"score": score, "max_score": max_score,
            "execution_time": round(sum(g.seconds for g in files), 3),
            "output": output, "visibility": visibility, "stdout_visibility": "hidden", "tests": tests}


def default_visibility(mode: str) -> str:
    """Practice results are shown at once; exam results once the teacher publishes the grades."""
    return "after_published" if mode == EXAM else "visible"


def _json(data: Any) -> str:
    return json.dumps(data, indent=2, allow_nan=False, ensure_ascii=False) + "\n"


def report_files(grades: ClassGrades, visibility: str) -> dict[str, str]:
    """Relative path -> text of every file of the report folder."""
    from reports.grade_html import class_page
    from reports.grade_summary import summary_dict

    files = {
        "scores.csv": scores_csv(grades.rows),
        "scores.json": _json({"settings": grades.settings.to_json(), "assignment": grades.assignment,
                              "rows": [_rounded(r.to_dict()) for r in grades.rows]}),
        "students.csv": students_csv(grades),
        "summary.json": _json(summary_dict(grades)),
        "free_text.csv": free_text_csv(grades),
        MANIFEST: _json({"folder": grades.folder, "assignment": grades.assignment, **grades.settings.to_json()}),
        "index.html": class_page(grades),
    }
    for student in grades.students:
        files[f"results/{student}/results.json"] = _json(gradescope_results(grades, student, visibility))
    return files


def write_report(out: Path, files: dict[str, str], write: Callable[[Path, str], None] | None = None) -> None:
    """Write ``files`` into a fresh sibling of ``out`` that then replaces ``out`` (module docstring)."""
    check_out(out)
    put = write or (lambda p, text: p.write_text(text, encoding="utf-8"))
    parent = out.parent if str(out.parent) else Path(".")
    tmp = parent / f".{out.name}.writing-{os.getpid()}"
    old = parent / f".{out.name}.old-{os.getpid()}"
    try:
        parent.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir()
        for rel, text in files.items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            put(p, text)
        if out.exists():
            os.replace(out, old)
        os.replace(tmp, out)
    except OSError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        if old.exists() and not out.exists():
            os.replace(old, out)
        raise GradeOutputError(f"{out}: --out: cannot write the grade report there: {e.strerror or e}") from None
    shutil.rmtree(old, ignore_errors=True)


def write_results_json(path: Path, data: dict[str, Any]) -> None:
    """Write one results.json (``--results-json``, e.g. /autograder/results/results.json) atomically."""
    if path.is_dir():
        raise GradeOutputError(f"{path}: --results-json: is a folder (give the file, e.g. {path / 'results.json'})")
    tmp = path.with_name(path.name + ".part")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(_json(data), encoding="utf-8")
        os.replace(tmp, path)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise GradeOutputError(f"{path}: --results-json: cannot write: {e.strerror or e}") from None
