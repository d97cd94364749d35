"""The class page of ``robocheck exercise grade`` (``index.html``): offline, autoescaped,
in the style of the cross-check report.

Sections: an entries-by-student heatmap (each cell the entry's points of its maximum,
coloured by verdict: correct, partial credit, wrong, missing / unreadable / refused, graded
by hand), the score distribution, the most common wrong items and forms per entry, and each
student's answers item by item beside the reference
(:func:`cases.exercises.answer_view.reference_view`) with the hint of the grading mode.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from cases.exercises.batch import ClassGrades
from cases.exercises.grading import ScoreRow, points_text

TEMPLATES = Path(__file__).parent / "html" / "templates"


def _css(r: ScoreRow) -> str:
    if r.verdict == "wrong" and r.points > 0:
        return "partial"
    return {"correct": "correct", "wrong": "wrong", "manual": "manual"}.get(r.verdict, "missing")


def _anchor(student: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]", "_", student)


def class_page(grades: ClassGrades) -> str:
    """The HTML text of the class page."""
    import jinja2

    from cases.exercises.answer_view import reference_view
    from reports.grade_summary import entry_summaries, student_totals, summary_dict

    refs = {name: reference_view(ex) for name, ex in grades.exercises.items()}
    columns: list[tuple[str, list[str]]] = [(n, [s.key for s in grades.exercises[n].entries])
                                            for n in grades.assignment]
    entries = entry_summaries(grades)
    students = []
    for t in student_totals(grades):
        files = [g for g in grades.files if g.student == t.student]
        by_key = {(r.exercise, r.entry): r for g in files for r in g.rows}
        cells = []
        for name, keys in columns:
            for key in keys:
                r = by_key.get((name, key))
                if r is None:
                    cells.append({"css": "missing", "text": "", "title": "no row"})
                    continue
                text = "hand" if r.verdict == "manual" else f"{points_text(r.points)}/{points_text(r.max_points)}"
                cells.append({"css": _css(r), "text": text, "title": f"{r.verdict}: {r.hint}"[:400]})
        shown = []
        for g in files:
            rows = []
            ref = refs.get(g.exercise, {})
            wrong = {item for (_key, item) in g.wrong_forms}
            for r in g.rows:
                yours = dict(g.written.get(r.entry, []))
                items = sorted(set(yours) | set(ref.get(r.entry, {})), key=_item_order)
                rows.append({"entry": r.entry, "verdict": r.verdict, "css": "ok" if r.verdict == "correct" else
                             ("na" if r.verdict in ("manual", "not checked") else "bad"), "points": r.points,
                             "max_points": r.max_points, "hint": r.hint, "wrong": wrong,
                             "lines": [(i, yours.get(i, ""), ref.get(r.entry, {}).get(i, "")) for i in items]})
            shown.append({"exercise": g.exercise, "file": g.file, "error": g.error, "rows": rows})
        students.append({"student": t.student, "anchor": _anchor(t.student), "score": t.score,
                         "max_score": t.max_score, "percent": t.percent, "cells": cells, "files": shown,
                         "ignored": grades.ignored.get(t.student, [])})
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)),
                             autoescape=jinja2.select_autoescape(["html", "xml"]), undefined=jinja2.StrictUndefined)
    env.filters["pts"] = points_text
    return env.get_template("class.html").render(
        folder=grades.folder, assignment=grades.assignment, settings=grades.settings.to_json(),
        summary=summary_dict(grades),
        columns_by_exercise=[{"name": n, "cols": k} for n, k in columns], entries=entries, students=students,
        css=(TEMPLATES / "report.css").read_text(encoding="utf-8"))


def _item_order(item: str) -> tuple[Any, ...]:
    """B[1,2] after B[1,1] and before B[2,1], row 10 after row 9."""
    return (re.split(r"[\[ ]", item, maxsplit=1)[0], tuple(int(x) for x in re.findall(r"\d+", item)), item)
