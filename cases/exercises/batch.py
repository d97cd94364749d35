"""Grading a whole class: every answer file checked within its own budget, one bad file never
stopping the batch (``robocheck exercise grade``).

:func:`grade_file` grades one answer file: read leniently (a malformed entry is
"unreadable", the others are checked: :func:`~cases.exercises.answer_files.load_answer`),
checked with :func:`~cases.exercises.checking.check_answer` under a fresh
:class:`~cases.exercises.budget.AnswerBudget` of ``cpu`` seconds (one student's answer cannot
stall the class: past its budget an item is decided at the samples only), and scored by
:mod:`cases.exercises.grading`. Whatever goes wrong (a refused file, even an internal error)
becomes error rows naming the reason.

:func:`grade_class` grades every file of a class folder (:mod:`cases.exercises.class_folder`),
in ``jobs`` processes when asked; the result does not depend on ``jobs`` (every answer is
checked with the same seed and its own budget, and the rows are put back in file order).
Students without an answer to an exercise of the assignment get "missing" rows.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cases.exercises.class_folder import AnswerFile, Submission, resolve, submissions
from cases.exercises.grading import ERROR, MODES, ScoreRow, error_rows, score_rows
from cases.exercises.loading import Exercise, exercise_names, load_exercise
from cases.exercises.parser import AnswerError
from cases.exercises.results import MISSING, WRONG
from refmodel.errors import RobocheckError

#: CPU seconds of symbolic work per answer (the checker's own safety net is 20 s)
DEFAULT_CPU_SECONDS = 20.0


@dataclass(frozen=True)
class GradeSettings:
    """How a class is graded (every answer with the same seed and samples)."""

    mode: str = "practice"
    seed: int = 0
    samples: int = 24
    cpu: float = DEFAULT_CPU_SECONDS

    def to_json(self) -> dict[str, Any]:
        return {"mode": self.mode, "seed": self.seed, "samples": self.samples, "cpu_seconds": self.cpu}


@dataclass
class GradedFile:
    """One graded answer file: its score rows and what the reports show of it.

    ``written``: entry key -> [(item, the student's text)] (for the class page); ``texts``:
    free-text entries; ``wrong_forms``: (entry, item) -> the student's wrong expression in a
    normal form (expanded, slide notation) for the class summary."""

    student: str
    file: str
    exercise: str
    rows: list[ScoreRow]
    written: dict[str, list[tuple[str, str]]] = field(default_factory=dict)
    texts: dict[str, str] = field(default_factory=dict)
    wrong_forms: dict[tuple[str, str], str] = field(default_factory=dict)
    seconds: float = 0.0
    error: str = ""


@dataclass
class ClassGrades:
    """The grades of a class: every graded file, in student and file order."""

    folder: str
    settings: GradeSettings
    assignment: list[str]
    exercises: dict[str, Exercise]
    files: list[GradedFile]
    ignored: dict[str, list[str]]
    seconds: float = 0.0

    @property
    def rows(self) -> list[ScoreRow]:
        return [r for g in self.files for r in g.rows]

    @property
    def students(self) -> list[str]:
        return sorted({g.student for g in self.files})


# --------------------------------------------------------------------------- one file

_EXERCISES: dict[str, Exercise] = {}


def _exercise(spec: str) -> Exercise:
    if spec not in _EXERCISES:
        _EXERCISES[spec] = load_exercise(spec)
    return _EXERCISES[spec]


def grade_file(f: AnswerFile, exercise: Exercise | None, settings: GradeSettings) -> GradedFile:
    """Grade one answer file (module docstring); never raises for a bad file."""
    from cases.exercises.answer_files import load_answer
    from cases.exercises.budget import AnswerBudget
    from cases.exercises.checking import check_answer

    t0 = time.perf_counter()
    if f.problem or exercise is None:
        reason = f.problem or f"{f.rel}: exercise: unknown exercise {f.exercise!r}"
        return GradedFile(f.student, f.rel, f.exercise, error_rows(f.student, exercise, reason, f.rel), error=reason)
    try:
        answer = load_answer(f.path, exercise, lenient=True)
        result = check_answer(answer, seed=settings.seed, samples=settings.samples,
                              budget=AnswerBudget(seconds=settings.cpu))
    except AnswerError as e:
        reason = str(e).replace(str(f.path), f.rel, 1)
        return GradedFile(f.student, f.rel, exercise.name, error_rows(f.student, exercise, reason, f.rel), error=reason)
    except (RecursionError, MemoryError) as e:
        reason = f"{f.rel}: answer too complex to check ({type(e).__name__})"
        return GradedFile(f.student, f.rel, exercise.name, error_rows(f.student, exercise, reason, f.rel), error=reason)
    except Exception as e:  # a checker bug must not stop the class: the row names it
        reason = f"{f.rel}: internal error of the checker ({type(e).__name__}: {e}); please report it"
        return GradedFile(f.student, f.rel, exercise.name, error_rows(f.student, exercise, reason, f.rel), error=reason)
    rows = score_rows(f.student, exercise, result, settings.mode, f.rel)
    from cases.exercises.answer_view import written, wrong_forms

    g = GradedFile(f.student, f.rel, exercise.name, rows, written(answer),
                   {k: v for k, v in answer.values.items() if isinstance(v, str)},
                   wrong_forms(answer, [e for e in result.entries if e.verdict == WRONG]))
    g.seconds = time.perf_counter() - t0
    return g


def _grade_task(task: tuple[AnswerFile, str, GradeSettings]) -> GradedFile:
    f, spec, settings = task
    try:
        ex = _exercise(spec) if spec else None
    except RobocheckError:
        ex = None
    return grade_file(f, ex, settings)


# --------------------------------------------------------------------------- a class


def _assignment(specs: Sequence[str]) -> dict[str, Exercise]:
    out: dict[str, Exercise] = {}
    for spec in specs:
        ex = _exercise(spec)  # an unknown --exercise is a usage error (exit 2)
        out[ex.name] = ex
    return out


def grade_class(folder: Path, settings: GradeSettings, *, exercises: Sequence[str] = (), one_student: bool = False,
                jobs: int = 1, progress: Callable[[int, int, str], None] | None = None) -> ClassGrades:
    """Grade every answer file of ``folder`` (module docstring). ``exercises``: the
    assignment (``--exercise``; empty: every exercise the files name); ``progress(done,
    total, file)`` after each file."""
    if settings.mode not in MODES:
        raise RobocheckError(f"--mode: expected one of {', '.join(MODES)}, got {settings.mode!r}")
    t0 = time.perf_counter()
    given = _assignment(exercises)
    subs = submissions(folder, one_student=one_student)
    files = resolve(subs, list(given), exercise_names())
    known = dict(given)
    if not given:
        for f in files:
            if f.exercise and f.exercise not in known and f.exercise in exercise_names():
                known[f.exercise] = _exercise(f.exercise)
    ignored = {s.student: list(s.ignored) for s in subs}
    for f in files:
        if f.outside:
            ignored[f.student].append(f"{f.rel} ({f.problem})")
    files = _second_answers([f for f in files if not f.outside])
    tasks = [(f, f.exercise if f.exercise in known else "", settings) for f in files]
    graded = _run(tasks, jobs, progress)
    assignment = list(given) if given else sorted({g.exercise for g in graded if g.exercise in known})
    graded.extend(_missing(subs, graded, assignment, known))
    order = {f.rel: k for k, f in enumerate(files)}
    graded.sort(key=lambda g: (g.student, assignment.index(g.exercise) if g.exercise in assignment else 99,
                               order.get(g.file, 0)))
    return ClassGrades(str(folder), settings, assignment, {k: known[k] for k in assignment}, graded,
                       {k: v for k, v in ignored.items() if v}, time.perf_counter() - t0)


def _second_answers(files: list[AnswerFile]) -> list[AnswerFile]:
    """A student's second file for the same exercise is an error row (the first is graded)."""
    seen: dict[tuple[str, str], str] = {}
    out = []
    for f in files:
        key = (f.student, f.exercise)
        if f.exercise and not f.problem and key in seen:
            f = AnswerFile(f.student, f.path, f.rel, f.exercise,
                           f"{f.rel}: exercise: a second answer to {f.exercise!r} (graded: {seen[key]})")
        elif f.exercise and not f.problem:
            seen[key] = f.rel
        out.append(f)
    return out


def _missing(subs: Sequence[Submission], graded: list[GradedFile], assignment: list[str],
             known: dict[str, Exercise]) -> list[GradedFile]:
    have = {(g.student, g.exercise) for g in graded}
    out = []
    for sub in subs:
        for name in assignment:
            if (sub.student, name) not in have:
                reason = f"no answer file for {name}"
                out.append(GradedFile(sub.student, "", name,
                                      error_rows(sub.student, known[name], reason, "", verdict=MISSING)))
    return out


def _run(tasks: list[tuple[AnswerFile, str, GradeSettings]], jobs: int,
         progress: Callable[[int, int, str], None] | None) -> list[GradedFile]:
    total = len(tasks)
    if jobs <= 1 or total <= 1:
        out = []
        for k, t in enumerate(tasks):
            out.append(_grade_task(t))
            if progress:
                progress(k + 1, total, t[0].rel)
        return out
    # fork keeps SymPy imported and the exercises loaded; each worker checks one file at a time
    # in its main thread, so the CPU budget's timer works there as here
    import multiprocessing

    ctx = multiprocessing.get_context("fork" if os.name == "posix" else "spawn")
    results: list[GradedFile | None] = [None] * total
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        futures = {pool.submit(_grade_task, t): k for k, t in enumerate(tasks)}
        from concurrent.futures import as_completed

        for done, fut in enumerate(as_completed(futures), 1):
            k = futures[fut]
            try:
                results[k] = fut.result()
            except Exception as e:  # a worker that died (killed, out of memory)
                f = tasks[k][0]
                reason = f"{f.rel}: the grading process failed ({type(e).__name__}: {e})"
                ex = _EXERCISES.get(tasks[k][1])
                results[k] = GradedFile(f.student, f.rel, f.exercise, error_rows(f.student, ex, reason, f.rel),
                                        error=reason)
            if progress:
                progress(done, total, tasks[k][0].rel)
    return [r for r in results if r is not None]


__all__ = ["ERROR", "ClassGrades", "GradeSettings", "GradedFile", "grade_class", "grade_file"]
