"""``robocheck exercise``: check hand-derived answers against the reference, print closed forms.

Sub-commands::

    robocheck exercise list                             # bundled exercises
    robocheck exercise show EXERCISE                    # the task, the entries, an answer skeleton
    robocheck exercise check EXERCISE ANSWER [--html OUT.html] [--json] [--show-parsed] [--seed N] [--samples N]
    robocheck exercise grade FOLDER [--out DIR] [--exercise EX ...] [--mode practice|exam] ...
    robocheck exercise derive ROBOT --quantity B|C|g|T|U|J|fk [--latex] [--coefficients]

EXERCISE is a bundled exercise name (``cases/exercises/*.toml``) or a path; ROBOT a bundled
robot, a robot file or an exercise (its symbolic model; ``--coefficients`` rewrites in its
dynamic coefficients). ``grade`` grades a class folder (:mod:`reports.grade_command`).
Exit codes of ``check``: 0 every entry correct, 1 some entry wrong or
missing, 2 malformed or hostile answer / bad input (one line naming the file and field).
Heavy imports (SymPy, numpy) happen inside :func:`main` only, so hostile answers are
rejected quickly.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

HELP = "check an answer to a textbook exercise, or print a reference closed form"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="exercise_command", required=True)
    sub.add_parser("list", help="list the bundled exercises")
    sh = sub.add_parser("show", help="print an exercise: task, entries, answer skeleton")
    sh.add_argument("exercise", help="bundled exercise name or path to an exercise .toml")
    ck = sub.add_parser("check", help="check an answer file against the reference")
    ck.add_argument("exercise", help="bundled exercise name or path to an exercise .toml")
    ck.add_argument("answer", help="path to the answer .toml")
    ck.add_argument("--html", metavar="OUT.html", help="also write an HTML page")
    ck.add_argument("--json", action="store_true", help="print the verdicts as JSON instead of text")
    ck.add_argument("--seed", type=int, default=0, help="random seed of the samples (default 0)")
    ck.add_argument("--samples", type=int, default=24, help="random samples per entry (default 24)")
    ck.add_argument("--show-parsed", action="store_true",
                    help="first print how each expression was read (explicit operators and parentheses)")
    from reports import grade_command

    grade_command.add_arguments(sub)
    dv = sub.add_parser("derive", help="print the reference closed form of a quantity")
    dv.add_argument("robot", help="bundled robot, robot file, or exercise (its symbolic model)")
    dv.add_argument("--quantity", required=True, choices=("B", "C", "g", "T", "U", "J", "fk"),
                    help="B inertia matrix, C Christoffel matrix, g gravity, T kinetic / U potential "
                         "energy, J geometric Jacobian, fk end-effector pose")
    dv.add_argument("--latex", action="store_true", help="print LaTeX instead of plain text")
    dv.add_argument("--coefficients", action="store_true",
                    help="rewrite in the exercise's dynamic coefficients (e.g. a1..a5)")


# --------------------------------------------------------------------------- commands


def _list() -> int:
    from cases.exercises.loading import ANSWERS_DIR, exercise_names, load_exercise

    rows = []
    for name in exercise_names():
        ex = load_exercise(name)
        n_ans = len(list(ANSWERS_DIR.glob(f"{name}.*toml")))
        rows.append((name, ", ".join(e.key for e in ex.entries), n_ans, ex.title))
    w = max(len(r[0]) for r in rows)
    for name, keys, n_ans, title in rows:
        print(f"{name:<{w}}  {title}")
        print(f"{'':<{w}}  entries: {keys}; bundled answers: {n_ans}")
    return 0


def _skeleton(ex: Any) -> list[str]:
    lines = [f'exercise = "{ex.name}"', "", "[answer]"]
    for e in ex.entries:
        r, c = e.shape
        if e.kind == "text":
            lines.append(f'{e.key} = "..."')
        elif e.kind == "condition":
            lines.append(f'{e.key} = "..."            # e.g. "x = 0" or ["a > 0", "b > 0"]')
        elif e.kind == "ik_solutions":
            row = ", ".join(['"..."'] * ex.model.n)
            lines.append(f"{e.key} = [[{row}], ...]   # {e.count} solutions")
        elif (r, c) == (1, 1):
            lines.append(f'{e.key} = "..."')
        else:
            row = "[" + ", ".join(['"..."'] * c) + "]"
            lines.append(f"{e.key} = [{', '.join([row] * r)}]" if r <= 3 else f"{e.key} = [{row}, ...]  # {r} rows")
    return lines


def _show(spec: str) -> int:
    from cases.exercises.loading import load_exercise

    ex = load_exercise(spec)
    print(f"{ex.name}: {ex.title}\nsource: {ex.source}\n{ex.task.strip()}\n")
    print("entries:")
    for e in ex.entries:
        shape = "" if e.kind in ("text", "condition") else f" ({e.shape[0]} x {e.shape[1]})"
        print(f"  {e.key:<18} {e.kind}{shape}: {e.title}")
        if e.kind != "text":
            print(f"  {'':<18} names: {e.namespace.describe()}")
    print("\nanswer file skeleton:\n  " + "\n  ".join(_skeleton(ex)))
    return 0


def _check(args: argparse.Namespace) -> int:
    from cases.exercises.answer_files import load_answer
    from cases.exercises.loading import load_exercise
    from cases.exercises.parser import AnswerError

    if args.samples < 1 or args.samples > 10_000:
        raise AnswerError("--samples", "", f"expected 1..10000, got {args.samples}")
    if args.seed < 0:
        raise AnswerError("--seed", "", f"expected a non-negative integer, got {args.seed}")
    if args.html:
        check_html_path(Path(args.html))  # before the work, so that a bad path costs nothing
    ex = load_exercise(args.exercise)
    answer = load_answer(args.answer, ex)  # parsed and validated before any SymPy work

    from cases.exercises.checking import check_answer, format_result
    from cases.exercises.echo import answer_lines

    parsed = answer_lines(answer) if args.show_parsed else []
    if parsed and not args.json:
        print("as read:")
        for line in parsed:
            print(f"  {line}")
    result = check_answer(answer, seed=args.seed, samples=args.samples)
    if args.json:
        data = result_dict(result)
        if args.show_parsed:
            data["parsed"] = parsed
        print(json.dumps(data, indent=2, allow_nan=False))
    else:
        print(format_result(result))
    if args.html:
        out = render_html(result, Path(args.html))
        if not args.json:
            print(f"page: {out}")
    return 0 if result.ok else 1


def _derive(args: argparse.Namespace) -> int:
    import sympy as sp

    from cases.exercises.derive import derive
    from cases.exercises.hints import show
    from refmodel.symbolic import to_latex

    M, n = derive(args.robot, args.quantity, coefficients=args.coefficients)
    if args.latex:
        print(to_latex(M[0, 0] if M.shape == (1, 1) else M))
        return 0
    qs = sp.symbols(f"q1:{n + 1}", real=True)
    r, c = M.shape
    for i in range(r):
        for j in range(c):
            idx = "" if (r, c) == (1, 1) else f"[{i + 1}]" if c == 1 else f"[{i + 1},{j + 1}]"
            print(f"{args.quantity}{idx} = {show(M[i, j], qs)}")
    return 0


def main(args: argparse.Namespace) -> int:
    """Run one ``exercise`` sub-command; returns the exit code."""
    from refmodel.errors import RobocheckError

    try:
        if args.exercise_command == "list":
            return _list()
        if args.exercise_command == "show":
            return _show(args.exercise)
        if args.exercise_command == "check":
            return _check(args)
        if args.exercise_command == "grade":
            from reports import grade_command

            return grade_command.main(args)
        return _derive(args)
    except (RecursionError, MemoryError) as e:
        raise RobocheckError(f"input too complex to process ({type(e).__name__})") from None


# --------------------------------------------------------------------------- JSON and HTML


def result_dict(result: Any) -> dict[str, Any]:
    """The check result as plain data (for --json)."""
    import dataclasses

    out = dataclasses.asdict(result)
    out["ok"] = result.ok
    return out


def render_html(result: Any, path: Path) -> Path:
    """Write a self-contained page (report.css inlined, Jinja2 with autoescape) to ``path``."""
    import os

    import jinja2

    from refmodel.errors import RobocheckError

    templates = Path(__file__).parent / "html" / "templates"
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates)),
                             autoescape=jinja2.select_autoescape(["html", "xml"]), undefined=jinja2.StrictUndefined)
    html = env.get_template("exercise.html").render(
        result=result, css=(templates / "report.css").read_text(encoding="utf-8"),
        n_ok=sum(e.verdict == "correct" for e in result.entries),
        n_checked=sum(e.verdict != "not checked" for e in result.entries))
    check_html_path(path)
    tmp = path.with_name(path.name + ".part")
    try:
        if path.parent and not path.parent.exists():
            path.parent.mkdir(parents=True)
        tmp.write_text(html, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise RobocheckError(f"{path}: --html: cannot write ({e.strerror or e})") from None
    return path


def check_html_path(path: Path) -> None:
    """Refuse an --html path that cannot become a page: a directory, or under a file."""
    from refmodel.errors import RobocheckError

    if path.is_dir():
        raise RobocheckError(f"{path}: --html: is a directory (give the page's file name, e.g. {path / 'check.html'})")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise RobocheckError(f"{path}: --html: {parent} is a file, not a folder")
            break


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use: robocheck exercise ...")
