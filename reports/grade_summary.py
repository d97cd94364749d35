"""The class summary of ``robocheck exercise grade``: totals per student, and per entry how
many got it right and the most common wrong items and wrong forms.

Automatic points only (text entries are graded by hand and listed in the free-text export).
A student's percentage is score / max score over the assignment; a missing or refused file
counts its entries' points in the max score (the student owes them).
"""

from __future__ import annotations

from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Any

from cases.exercises.batch import ClassGrades
from cases.exercises.grading import ERROR, MANUAL, automatic, points_text, round_points, totals
from cases.exercises.results import CORRECT, MISSING, UNREADABLE, WRONG

#: wrong forms listed per item
TOP_FORMS = 3


@dataclass
class StudentTotal:
    student: str
    score: float
    max_score: float
    by_exercise: dict[str, tuple[float, float]]
    files_refused: int
    manual: int

    @property
    def percent(self) -> float:
        return round(100.0 * self.score / self.max_score, 1) if self.max_score else 0.0


@dataclass
class EntrySummary:
    """One entry of one exercise across the class."""

    exercise: str
    entry: str
    title: str
    kind: str
    max_points: float
    counts: Counter[str] = field(default_factory=Counter)
    points: float = 0.0
    wrong_items: Counter[str] = field(default_factory=Counter)
    wrong_forms: dict[str, Counter[str]] = field(default_factory=lambda: defaultdict(Counter))

    @property
    def graded(self) -> int:
        return sum(self.counts.values())

    @property
    def mean_points(self) -> float:
        return round_points(self.points / self.graded) if self.graded else 0.0

    def top_forms(self, k: int = 3) -> list[tuple[str, dict[str, Any]]]:
        """The ``k`` items wrong most often, each with its count and most common wrong forms."""
        top = sorted(self.wrong_forms.items(), key=lambda kv: (-sum(kv[1].values()), kv[0]))[:k]
        return [(item, {"total": sum(c.values()), "forms": c.most_common(TOP_FORMS)}) for item, c in top]

    def to_dict(self) -> dict[str, Any]:
        return {"exercise": self.exercise, "entry": self.entry, "title": self.title, "kind": self.kind,
                "max_points": self.max_points, "students": self.graded, "mean_points": self.mean_points,
                "verdicts": dict(sorted(self.counts.items())),
                "most_wrong_items": [[w, n] for w, n in self.wrong_items.most_common(5)],
                "common_wrong_forms": {item: [[form, n] for form, n in c.most_common(TOP_FORMS)]
                                       for item, c in sorted(self.wrong_forms.items())}}


def student_totals(grades: ClassGrades) -> list[StudentTotal]:
    """Per student: automatic score, max score, per exercise, refused files, manual entries."""
    by_student: dict[str, list] = defaultdict(list)
    for g in grades.files:
        by_student[g.student].append(g)
    out = []
    for student in sorted(by_student):
        files = by_student[student]
        rows = [r for g in files for r in g.rows]
        per_ex = {}
        for name in grades.assignment:
            per_ex[name] = totals([r for r in rows if r.exercise == name])
        score, max_score = totals([r for r in rows if r.exercise in grades.assignment])
        out.append(StudentTotal(student, score, max_score, per_ex, sum(1 for g in files if g.error),
                                sum(r.verdict == MANUAL for r in rows)))
    return out


def entry_summaries(grades: ClassGrades) -> list[EntrySummary]:
    """Per exercise entry of the assignment, in the exercise's order."""
    out: dict[tuple[str, str], EntrySummary] = {}
    for name in grades.assignment:
        for spec in grades.exercises[name].entries:
            out[(name, spec.key)] = EntrySummary(name, spec.key, spec.title, spec.kind, spec.points)
    for g in grades.files:
        for r in g.rows:
            s = out.get((r.exercise, r.entry))
            if s is None:
                continue
            s.counts[r.verdict] += 1
            s.points += r.points
        for (key, item), form in g.wrong_forms.items():
            s = out.get((g.exercise, key))
            if s is not None:
                s.wrong_items[item] += 1
                s.wrong_forms[item][form] += 1
    return list(out.values())


def summary_dict(grades: ClassGrades) -> dict[str, Any]:
    """The class summary as plain data (summary.json)."""
    students = student_totals(grades)
    percents = [s.percent for s in students]
    rows = grades.rows
    return {
        "folder": grades.folder, "settings": grades.settings.to_json(), "assignment": grades.assignment,
        "students": len(students), "answer_files": sum(1 for g in grades.files if g.file),
        "files_refused": sum(1 for g in grades.files if g.error),
        "verdicts": dict(sorted(Counter(r.verdict for r in rows if automatic(r)).items())),
        "manual_entries": sum(r.verdict == MANUAL for r in rows),
        "mean_percent": round(sum(percents) / len(percents), 1) if percents else 0.0,
        "histogram_percent": histogram(percents),
        "entries": [e.to_dict() for e in entry_summaries(grades)],
        "ignored_files": grades.ignored,
        "seconds": round(grades.seconds, 2),
    }


def histogram(percents: list[float], width: int = 10) -> list[list[Any]]:
    """[["0-9", n], ..., ["90-100", n]]: students per band of ``width`` percent."""
    counts = [0] * len(range(0, 100, width))
    for p in percents:
        counts[min(int(p // width), len(counts) - 1)] += 1
    return [[f"{lo}-{lo + width - 1}" if lo + width < 100 else f"{lo}-100", n]
            for lo, n in zip(range(0, 100, width), counts, strict=True)]


def summary_text(grades: ClassGrades) -> str:
    """The terminal summary: students, verdicts, each entry's right count and common mistakes."""
    d = summary_dict(grades)
    lines = [f"graded {d['answer_files']} answer files of {d['students']} students "
             f"({', '.join(grades.assignment)}; {grades.settings.mode} mode, seed {grades.settings.seed}) "
             f"in {grades.seconds:.1f} s",
             f"mean score {d['mean_percent']}%; files refused: {d['files_refused']}; "
             f"entries graded by hand: {d['manual_entries']}"]
    for e in entry_summaries(grades):
        if e.kind == "text":
            continue
        bad = ", ".join(f"{v} {e.counts[v]}" for v in (WRONG, MISSING, UNREADABLE, ERROR) if e.counts[v])
        mean = f"{points_text(e.mean_points)}/{points_text(e.max_points)}"
        lines.append(f"  {e.exercise}.{e.entry}: {e.counts[CORRECT]}/{e.graded} right"
                     + (f" ({bad})" if bad else "") + f", mean {mean} points")
        for item, c in sorted(e.wrong_forms.items(), key=lambda kv: -sum(kv[1].values()))[:2]:
            form, n = c.most_common(1)[0]
            lines.append(f"      {item}: wrong {sum(c.values())}x, most often {form!r} ({n}x)")
    return "\n".join(lines)
