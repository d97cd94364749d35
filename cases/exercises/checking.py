"""Checking an answer against the reference, entry by entry (robocheck exercise check).

:func:`check_answer` builds one :class:`~cases.exercises.context.Context` (the reference
closed forms of the exercise and ``samples`` random samples drawn from ``seed``) and hands
each entry of the answer to the check of its kind:

- matrix, DH-table and factorisation entries: :mod:`cases.exercises.matrices` (symbolic
  where decidable, numeric otherwise, with counterexamples and hints);
- conditions on the parameters (De Luca's Q1..Q3, seed 000): :mod:`cases.exercises.conditions`;
- inverse-kinematics solution sets (Siciliano 2.12, seed 003): :mod:`cases.exercises.ik`;
- text entries are shown, not checked; entries the answer lacks are "missing", entries it
  could not read (:func:`~cases.exercises.answer_files.load_answer` with ``lenient``) "unreadable".

The symbolic work of one answer is bounded by :mod:`cases.exercises.budget` (estimated
expanded sizes, then CPU time): an item beyond the budget gets a numeric verdict and a
note saying why, so no answer can stall a batch of checks.

:func:`format_result` is the terminal report of ``robocheck exercise check``.
"""

from __future__ import annotations

import time

from cases.exercises.answer_files import Answer
from cases.exercises.budget import AnswerBudget
from cases.exercises.conditions import check_condition
from cases.exercises.context import Context
from cases.exercises.ik import check_ik
from cases.exercises.loading import EntrySpec
from cases.exercises.matrices import check_dh, check_factorisation, check_matrix
from cases.exercises.results import CORRECT, MISSING, NOT_CHECKED, UNREADABLE, WRONG, CheckResult, EntryResult


def check_answer(answer: Answer, *, seed: int = 0, samples: int = 24,
                 budget: AnswerBudget | None = None) -> CheckResult:
    """Check every entry of ``answer`` (see the module docstring) within ``budget`` (a fresh
    :class:`~cases.exercises.budget.AnswerBudget` by default: items beyond it are checked at
    the samples only, the finding says so)."""
    t0 = time.perf_counter()
    ctx = Context(answer, seed, samples, budget)
    out = []
    for spec in answer.exercise.entries:
        t_entry = time.perf_counter()
        out.append(_check_entry(ctx, answer, spec))
        out[-1].seconds = time.perf_counter() - t_entry
    ex = answer.exercise
    return CheckResult(ex.name, ex.title, str(answer.path), out, seed, samples, time.perf_counter() - t0)


def _check_entry(ctx: Context, answer: Answer, spec: EntrySpec) -> EntryResult:
    """The verdict on one entry, by the check of its kind (module docstring)."""
    if spec.key in answer.unreadable:
        return EntryResult(spec.key, spec.title, spec.kind, UNREADABLE, notes=[answer.unreadable[spec.key]])
    if spec.key not in answer.values:
        return EntryResult(spec.key, spec.title, spec.kind, MISSING, notes=[f"no '{spec.key}' in the [answer] table"])
    v = answer.values[spec.key]
    if spec.kind == "matrix":
        return check_matrix(ctx, spec, v)
    if spec.kind == "dh_table":
        return check_dh(ctx, spec, v)
    if spec.kind == "factorisation":
        return check_factorisation(ctx, spec, v)
    if spec.kind == "ik_solutions":
        return check_ik(ctx, spec, v)
    if spec.kind == "condition":
        return check_condition(ctx, spec, v)
    return EntryResult(spec.key, spec.title, spec.kind, NOT_CHECKED, notes=[str(v)])


def format_result(result: CheckResult) -> str:
    """The terminal report: one line per entry, then the wrong items with hint and counterexample."""
    lines = [f"exercise {result.exercise}: {result.title}", f"answer   {result.answer}"]
    w = max(len(e.key) for e in result.entries)
    for e in result.entries:
        how = f" ({e.method})" if e.method and e.verdict in (CORRECT, WRONG) else ""
        lines.append(f"  {e.key:<{w}}  {e.verdict}{how}")
        for note in e.notes:
            if e.verdict == NOT_CHECKED:
                text = " ".join(note.split())
                lines.append(f"  {'':<{w}}    {text[:300]}{'...' if len(text) > 300 else ''}")
            else:
                lines.append(f"  {'':<{w}}    note: {note}")
        for f in e.wrong_findings:
            text = f"{f.where}: {f.message}" if f.message else f"{f.where}: wrong"
            lines.append(f"  {'':<{w}}    {text}")
            if f.counterexample:
                lines.append(f"  {'':<{w}}      counterexample {f.counterexample}")
    n_ok = sum(e.verdict == CORRECT for e in result.entries)
    n_chk = sum(e.verdict != NOT_CHECKED for e in result.entries)
    lines.append(f"{n_ok} of {n_chk} entries correct (seed {result.seed}, {result.samples} samples, "
                 f"{result.seconds:.1f} s)")
    return "\n".join(lines)
