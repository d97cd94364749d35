"""A class folder of answer files: who submitted what, for which exercise.

Layout (``robocheck exercise grade FOLDER``): every entry of FOLDER is one student's
submission,

- ``FOLDER/<student>.toml``: one answer file, or
- ``FOLDER/<student>/*.toml``: several answer files (one per exercise; sub-folders are not
  searched);

and with ``--submission`` FOLDER itself is one student's submission (a Gradescope
``/autograder/submission``). Hidden entries (``.name``) are skipped; any other file that is
not ``.toml`` is listed as ignored, so that a teacher sees a stray ``notes.txt``.

The exercise of an answer file: its ``exercise = "..."`` field; else its file stem when that
is an exercise of the assignment or a bundled exercise; else the assignment's only
exercise. A file named for one exercise whose field names another (``deluca_q1.toml`` with
``exercise = "deluca_q4"``) is refused as an answer to the exercise of its name. The
assignment is ``--exercise`` (repeatable) or, without it, every exercise the files name. An
answer to an exercise outside a given assignment is listed as ignored (a student folder may
hold the answers of the whole term); a second answer to the same exercise and a file naming
no exercise are graded as errors (their rows say why), never skipped silently.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from cases.exercises.loading import read_toml
from cases.exercises.parser import AnswerError
from refmodel.errors import RobocheckError
from refmodel.file_reading import brief

#: Students per class and answer files per student (a wrong FOLDER such as / is refused fast).
MAX_STUDENTS = 5000
MAX_FILES_PER_STUDENT = 64
ANSWER_SUFFIX = ".toml"


class ClassFolderError(RobocheckError, ValueError):
    """A FOLDER that is not a class folder (missing, a file, empty, too large): exit code 2."""


@dataclass(frozen=True)
class AnswerFile:
    """One answer file of a student, its path relative to the class folder, and the exercise
    it answers ("" when it names none: ``problem`` then says why)."""

    student: str
    path: Path
    rel: str
    exercise: str = ""
    problem: str = ""
    #: an answer to an exercise outside the given assignment: listed as ignored, not graded
    outside: bool = False


@dataclass
class Submission:
    """One student's answer files and the files of theirs that were ignored."""

    student: str
    files: list[AnswerFile] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)


def _visible(p: Path) -> bool:
    return not p.name.startswith(".")


def _student_files(folder: Path, student: str, base: Path) -> Submission:
    sub = Submission(student)
    entries = sorted(p for p in folder.iterdir() if _visible(p))
    for p in entries:
        rel = p.relative_to(base).as_posix()
        if p.suffix.lower() == ANSWER_SUFFIX and not p.is_dir():
            sub.files.append(AnswerFile(student, p, rel))
        else:
            sub.ignored.append(rel + ("/" if p.is_dir() else ""))
    if len(sub.files) > MAX_FILES_PER_STUDENT:
        raise ClassFolderError(f"{folder}: {len(sub.files)} answer files for one student "
                               f"(at most {MAX_FILES_PER_STUDENT}): is this a class folder?")
    return sub


def submissions(folder: Path, *, one_student: bool = False) -> list[Submission]:
    """The submissions of a class folder (module docstring), sorted by student."""
    if not folder.exists():
        raise ClassFolderError(f"{folder}: FOLDER: no such folder")
    if not folder.is_dir():
        raise ClassFolderError(f"{folder}: FOLDER: is a file, not a class folder (to check one answer: "
                               "robocheck exercise check EXERCISE ANSWER)")
    if one_student:
        subs = [_student_files(folder, folder.resolve().name or "student", folder)]
    else:
        subs = []
        entries = sorted(p for p in folder.iterdir() if _visible(p))
        if len(entries) > MAX_STUDENTS:
            raise ClassFolderError(f"{folder}: FOLDER: {len(entries)} entries (at most {MAX_STUDENTS} students)")
        by_name: dict[str, Submission] = {}
        for p in entries:
            if p.is_dir():
                sub = _student_files(p, p.name, folder)
            elif p.suffix.lower() == ANSWER_SUFFIX:
                sub = Submission(p.stem, [AnswerFile(p.stem, p, p.name)])
            else:
                continue  # a loose README, a roster: not a submission
            old = by_name.setdefault(sub.student, sub)
            if old is not sub:  # both s01.toml and s01/: one student
                old.files.extend(sub.files)
                old.ignored.extend(sub.ignored)
        subs = [by_name[k] for k in sorted(by_name)]
    if not any(s.files for s in subs):
        raise ClassFolderError(f"{folder}: FOLDER: no answer files (*.toml) in it nor in its sub-folders")
    return subs


def named_exercise(path: Path) -> tuple[str, str]:
    """(the ``exercise`` field of an answer file or "", the problem reading it or "")."""
    try:
        raw = read_toml(path, AnswerError)
    except AnswerError as e:
        return "", str(e)
    value = raw.get("exercise", "")
    if not isinstance(value, str):
        return "", f"{path}: exercise: expected a string, got {type(value).__name__}"
    return value, ""


def resolve(subs: Sequence[Submission], assignment: Sequence[str], bundled: Sequence[str]) -> list[AnswerFile]:
    """Every answer file with the exercise it answers (module docstring); ``assignment`` the
    exercise names of ``--exercise`` (empty: none given), ``bundled`` the bundled names."""
    out = []
    for sub in subs:
        for f in sub.files:
            named, problem = named_exercise(f.path)
            problem = problem.replace(str(f.path), f.rel, 1)
            stem = f.path.stem
            stem_is_exercise = stem in assignment or stem in bundled
            if named and stem_is_exercise and named != stem:
                # deluca_q1.toml saying exercise = "deluca_q4": refused as the file it was handed in as
                ex = stem
                problem = problem or (f"{f.rel}: exercise: this answer is for {brief(named, 80)!r}, not for {stem!r} "
                                      "(its file name)")
            elif named:
                ex = named
            elif stem_is_exercise:
                ex = stem
            elif len(assignment) == 1:
                ex = assignment[0]
            else:
                ex = ""
            if assignment and ex and ex not in assignment:
                out.append(AnswerFile(f.student, f.path, f.rel, ex, f"answers {brief(ex, 80)!r}, not an exercise "
                                      f"of this assignment ({', '.join(assignment)})", outside=True))
                continue
            if not problem and not ex:
                problem = (f"{f.rel}: exercise: names no exercise: add exercise = \"NAME\" to the file, name it "
                           "NAME.toml, or give --exercise")
            out.append(AnswerFile(f.student, f.path, f.rel, ex, problem))
    return out
