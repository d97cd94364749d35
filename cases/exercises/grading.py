"""Points for a checked answer: one score row per entry (``robocheck exercise grade``).

An entry of the exercise file declares its ``points`` (default 1; text entries 0, graded by
hand) and ``partial`` (:mod:`cases.exercises.loading`):

- ``partial = "none"`` (default): all or nothing, ``points`` if the verdict is correct (a
  numeric-only verdict counts: the samples decided it), else 0;
- ``partial = "items"``: ``points x right / items``, the fraction of the entry's checked items
  (matrix elements, DH rows, solutions, the factorisation's two properties) that are right.

Missing, unreadable and refused entries score 0. A text entry with points is *manual*: it is
exported for grading by hand (its points are left out of the automatic score).

The hint shown depends on the mode: ``practice`` shows the checker's hints and
counterexamples (they may reveal the answer: "missing parallel-axis term m2 d2^2",
"alpha is -pi/2, expected pi/2"); ``exam`` only says which items are wrong ("B[1,1]:
wrong"), never how, nor the reference's values.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from cases.exercises.loading import EntrySpec, Exercise
from cases.exercises.results import CORRECT, MISSING, NOT_CHECKED, UNREADABLE, WRONG, CheckResult, EntryResult

PRACTICE, EXAM = "practice", "exam"
MODES = (PRACTICE, EXAM)
#: the verdict of every entry of an answer file that could not be read as a whole
ERROR = "error"
#: a text entry with points: graded by hand
MANUAL = "manual"


@dataclass(frozen=True)
class ScoreRow:
    """One row of the scores table: a student's entry of one exercise."""

    student: str
    exercise: str
    entry: str
    title: str
    kind: str
    verdict: str
    method: str
    points: float
    max_points: float
    items_right: int
    items: int
    hint: str
    seconds: float
    file: str

    @property
    def manual(self) -> bool:
        return self.verdict == MANUAL

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def round_points(x: float) -> float:
    """Points rounded to 1e-6 (partial credit of thirds must not print as 0.6666666666666666)."""
    return round(x + 0.0, 6)


def points_text(x: float) -> str:
    """Points as people write them: at most two decimals, no trailing zeros (2, 2.25, 1.33)."""
    return f"{x:.2f}".rstrip("0").rstrip(".")


def entry_points(spec: EntrySpec, e: EntryResult) -> float:
    """The points of one checked entry (module docstring)."""
    if e.verdict == CORRECT:
        return spec.points
    if e.verdict == WRONG and spec.partial == "items" and e.findings:
        right = sum(f.ok for f in e.findings)
        return round_points(spec.points * right / len(e.findings))
    return 0.0


def hint_text(e: EntryResult, mode: str) -> str:
    """What a student is told about an entry in ``mode`` (module docstring)."""
    if e.verdict == UNREADABLE:
        return "; ".join(e.notes)  # the student's own text could not be read: saying why reveals nothing
    if e.verdict == MISSING:
        return "missing from the answer"
    if e.verdict != WRONG:
        return ""
    parts = []
    for f in e.wrong_findings:
        if mode == EXAM:
            parts.append(f"{f.where}: wrong")
            continue
        text = f"{f.where}: {f.message}" if f.message else f"{f.where}: wrong"
        if f.counterexample:
            text += f" (counterexample {f.counterexample})"
        parts.append(text)
    if mode == PRACTICE:
        parts.extend(e.notes)
    return "; ".join(parts)


def score_rows(student: str, exercise: Exercise, result: CheckResult, mode: str, file: str) -> list[ScoreRow]:
    """The score rows of one checked answer, in the exercise's entry order."""
    rows = []
    for spec in exercise.entries:
        e = result.entry(spec.key)
        items = len(e.findings)
        right = sum(f.ok for f in e.findings)
        if e.verdict == NOT_CHECKED:
            verdict = MANUAL if spec.points > 0 else NOT_CHECKED
            rows.append(ScoreRow(student, exercise.name, spec.key, spec.title, spec.kind, verdict, "", 0.0,
                                 spec.points, 0, 0, "graded by hand (free-text export)" if spec.points else "",
                                 e.seconds, file))
            continue
        rows.append(ScoreRow(student, exercise.name, spec.key, spec.title, spec.kind, e.verdict, e.method,
                             entry_points(spec, e), spec.points, right, items, hint_text(e, mode), e.seconds, file))
    return rows


def error_rows(student: str, exercise: Exercise | None, reason: str, file: str,
               verdict: str = ERROR) -> list[ScoreRow]:
    """Rows for an answer file that could not be graded (``verdict`` error) or is absent
    (``missing``): every entry of the exercise scores 0 and says why; one row with no entry
    when the exercise itself is unknown."""
    if exercise is None:
        return [ScoreRow(student, "", "", "", "", verdict, "", 0.0, 0.0, 0, 0, reason, 0.0, file)]
    return [ScoreRow(student, exercise.name, s.key, s.title, s.kind, verdict, "", 0.0, s.points, 0, 0, reason,
                     0.0, file)
            for s in exercise.entries]


def automatic(row: ScoreRow) -> bool:
    """Whether a row counts in the automatic score (not a text entry, graded by hand)."""
    return row.kind != "text"


def totals(rows: list[ScoreRow]) -> tuple[float, float]:
    """(score, max score) of the automatically graded rows."""
    auto = [r for r in rows if automatic(r)]
    return round_points(sum(r.points for r in auto)), round_points(sum(r.max_points for r in auto))
