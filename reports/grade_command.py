"""``robocheck exercise grade FOLDER``: grade a class folder of answer files in one command.

::

    robocheck exercise grade FOLDER [--out DIR] [--exercise EX ...] [--mode practice|exam]
                                    [--jobs N] [--cpu-per-answer S] [--seed N] [--samples N]
    robocheck exercise grade SUBMISSION --submission --exercise EX --results-json results.json

FOLDER layout and exercise resolution: :mod:`cases.exercises.class_folder`; scoring:
:mod:`cases.exercises.grading`; the files written: :mod:`reports.grade_outputs`. As a Gradescope
autograder (``run_autograder``): ``--submission`` takes FOLDER as one student's files and
``--results-json /autograder/results/results.json`` writes that student's result.

Exit codes: 0 the class is graded (wrong answers and refused files are rows of the report,
not failures of the command); 2 bad invocation (no such folder, an --out holding other
files, an unknown --exercise, bad numbers), nothing written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from refmodel.errors import RobocheckError


def add_arguments(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    gr = sub.add_parser("grade", help="grade a class folder of answer files: scores, summary, results.json, page")
    gr.add_argument("folder", help="class folder: one STUDENT.toml or one STUDENT/ folder of answers per student")
    gr.add_argument("--out", default="grade-report", help="report folder (default grade-report)")
    gr.add_argument("--exercise", action="append", default=[], metavar="EX",
                    help="an exercise of the assignment (repeatable; default: every exercise the files name)")
    gr.add_argument("--mode", choices=("practice", "exam"), default="practice",
                    help="practice: hints and counterexamples; exam: only which items are wrong")
    gr.add_argument("--submission", action="store_true",
                    help="FOLDER is one student's submission (e.g. Gradescope's /autograder/submission)")
    gr.add_argument("--results-json", metavar="PATH",
                    help="also write the Gradescope results.json of the (only) student to PATH")
    gr.add_argument("--visibility", choices=("hidden", "after_due_date", "after_published", "visible"),
                    help="Gradescope visibility of the results (default: visible in practice mode, "
                         "after_published in exam mode)")
    gr.add_argument("--jobs", type=int, default=1, help="answer files graded in parallel processes (default 1)")
    gr.add_argument("--cpu-per-answer", type=float, default=20.0, metavar="S",
                    help="CPU seconds of symbolic work per answer before it is decided at the samples (default 20)")
    gr.add_argument("--seed", type=int, default=0, help="random seed of the samples (default 0)")
    gr.add_argument("--samples", type=int, default=24, help="random samples per entry (default 24)")
    gr.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _validate(args: argparse.Namespace) -> None:
    import math

    if not 1 <= args.samples <= 10_000:
        raise RobocheckError(f"--samples: expected 1..10000, got {args.samples}")
    if not 0 <= args.seed <= 2**32 - 1:
        raise RobocheckError(f"--seed: expected 0..{2**32 - 1}, got {args.seed}")
    if not 1 <= args.jobs <= 64:
        raise RobocheckError(f"--jobs: expected 1..64, got {args.jobs}")
    if not (math.isfinite(args.cpu_per_answer) and 0 < args.cpu_per_answer <= 3600):
        raise RobocheckError(f"--cpu-per-answer: expected seconds in (0, 3600], got {args.cpu_per_answer}")


class _Progress:
    """A progress bar on a terminal, a line per tenth of the class otherwise."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.shown = -1

    def __call__(self, done: int, total: int, file: str) -> None:
        if self.quiet:
            return
        if self.tty:
            width = 30
            bar = "#" * (width * done // total) + "." * (width - width * done // total)
            end = "\n" if done == total else ""
            sys.stderr.write(f"\rgrading [{bar}] {done}/{total} {file[:40]:<40}{end}")
            sys.stderr.flush()
            return
        tenth = 10 * done // total
        if tenth != self.shown:
            self.shown = tenth
            print(f"graded {done}/{total} answer files", file=sys.stderr)


def main(args: argparse.Namespace) -> int:
    """Grade the class folder; returns the exit code."""
    from cases.exercises.batch import GradeSettings, grade_class
    from reports.grade_outputs import (
        check_out,
        default_visibility,
        gradescope_results,
        report_files,
        write_report,
        write_results_json,
    )
    from reports.grade_summary import summary_text

    _validate(args)
    out = Path(args.out)
    check_out(out)
    results_json = Path(args.results_json) if args.results_json else None
    if results_json is not None and not args.submission:
        raise RobocheckError("--results-json: a results.json is one student's: give --submission (FOLDER is then "
                             "that student's files); a class's results.json files are in --out DIR/results/")
    if results_json is not None and results_json.is_dir():
        raise RobocheckError(f"{results_json}: --results-json: is a folder (give the file, e.g. "
                             f"{results_json / 'results.json'})")
    settings = GradeSettings(args.mode, args.seed, args.samples, args.cpu_per_answer)
    grades = grade_class(Path(args.folder), settings, exercises=args.exercise, one_student=args.submission,
                         jobs=args.jobs, progress=_Progress(args.quiet))
    visibility = args.visibility or default_visibility(args.mode)
    write_report(out, report_files(grades, visibility))
    if results_json is not None:
        write_results_json(results_json, gradescope_results(grades, grades.students[0], visibility))
    print(summary_text(grades))
    print(f"report: {out / 'index.html'} (scores.csv, students.csv, summary.json, free_text.csv, results/)")
    return 0
