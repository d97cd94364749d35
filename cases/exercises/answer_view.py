"""What the class reports show of an answer: each item as the student wrote it, and the
normal form of a wrong item, so that the class summary can count the common wrong forms.

Items are named as the checker names them (1-based: ``B[1,2]``, ``g[2]``, ``row 1`` of a DH
table, ``solution 2`` of an IK entry, the entry's key for a condition). The normal form of
an expression is its expansion in SymPy (definitions written out, shorthand as cos/sin of
sums), printed in the notation of the slides by :func:`cases.exercises.hints.show`:
"a1 + a2 c2" and "a2 c2 + a1" are one form.
Expressions estimated at more than :data:`MAX_FORM_TERMS` expanded terms are shown as
written instead (no class summary may expand a bomb).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from cases.exercises.answer_files import Answer
from cases.exercises.parser import Condition, Parsed, free_names
from cases.exercises.results import EntryResult

MAX_FORM_TERMS = 200


def _index(i: int, j: int, shape: tuple[int, int]) -> str:
    if shape == (1, 1):
        return ""
    return f"[{i + 1}]" if shape[1] == 1 else f"[{i + 1},{j + 1}]"


def as_written(p: Parsed) -> str:
    """The source text of an expression (explicit form when the source is not kept)."""
    from cases.exercises.echo import explicit

    return getattr(p, "text", "") or explicit(p.node)


def items(answer: Answer, key: str) -> list[tuple[str, Any]]:
    """(item name, value) of one entry of the answer, in order, named as the checker names
    them: matrix elements ``B[1,2]`` (a Parsed each), DH rows ``row 1`` and IK solutions
    ``solution 1`` (a list of Parsed each), a condition or a text (one item)."""
    spec = answer.exercise.entry(key)
    v = answer.values.get(key)
    if v is None:
        return []
    if isinstance(v, Condition | str):
        return [(key, v)]
    if spec.kind == "dh_table":
        return [(f"row {i + 1}", list(row)) for i, row in enumerate(v)]
    if spec.kind == "ik_solutions":
        return [(f"solution {i + 1}", list(sol)) for i, sol in enumerate(v)]
    shape = spec.shape
    return [(f"{key}{_index(i, j, shape)}", p) for i, row in enumerate(v) for j, p in enumerate(row)]


def _text(v: Any) -> str:
    """An item's value as the student wrote it (a DH row: a, alpha, d, theta)."""
    if isinstance(v, Parsed):
        return as_written(v)
    if isinstance(v, list):
        return ", ".join(_text(x) for x in v)
    if isinstance(v, Condition):
        from cases.exercises.echo import explicit_condition

        return explicit_condition(v)
    return str(v)


def written(answer: Answer) -> dict[str, list[tuple[str, str]]]:
    """Entry key -> [(item, the student's text)] for every entry the answer gives."""
    out = {key: [(where, _text(v)) for where, v in items(answer, key)] for key in answer.values}
    if answer.definitions:
        out["[definitions]"] = [(name, as_written(p)) for name, p in answer.definitions.items()]
    return out


def normal_form(answer: Answer, p: Parsed) -> str:
    """The expanded expression in slide notation (module docstring)."""
    import sympy as sp

    from cases.exercises.evaluation import to_sympy
    from cases.exercises.hints import show

    if p.size.terms > MAX_FORM_TERMS or any(d.size.terms > MAX_FORM_TERMS for d in answer.definitions.values()):
        return as_written(p)
    table: dict[str, sp.Basic] = {}
    for name, d in answer.definitions.items():
        for x in free_names(d.node) - set(table):
            table[x] = sp.Symbol(x, real=True)
        table[name] = to_sympy(d.node, table)
    for x in free_names(p.node) - set(table):
        table[x] = sp.Symbol(x, real=True)
    n = answer.exercise.model.n
    qs = [sp.Symbol(f"q{i}", real=True) for i in range(1, n + 1)]
    return show(sp.expand(to_sympy(p.node, table)), qs)


def wrong_forms(answer: Answer, wrong: Iterable[EntryResult]) -> dict[tuple[str, str], str]:
    """(entry, item) -> normal form of every wrong expression item of the wrong entries (a
    wrong condition: the condition as read)."""
    out = {}
    for e in wrong:
        values = dict(items(answer, e.key))
        cond = values.get(e.key)
        if isinstance(cond, Condition):  # a condition is one item: its form is the student's condition
            from cases.exercises.echo import explicit_condition

            out[(e.key, e.key)] = explicit_condition(cond)
            continue
        for f in e.wrong_findings:
            p = values.get(f.where)
            if isinstance(p, Parsed):
                out[(e.key, f.where)] = normal_form(answer, p)
            elif isinstance(p, list):  # a DH row or an IK solution: as written
                out[(e.key, f.where)] = _text(p)
    return out


def reference_view(exercise: Any) -> dict[str, dict[str, str]]:
    """Entry key -> {item: reference text}: the bundled model answer of the exercise
    (``answers/NAME.toml``, checked correct by the tests) when there is one, else the
    reference closed forms of its matrix entries (tidied, slide notation)."""
    from cases.exercises.answer_files import load_answer
    from cases.exercises.loading import ANSWERS_DIR, EXERCISES_DIR

    model = ANSWERS_DIR / f"{exercise.name}.toml"
    if exercise.path.resolve() == (EXERCISES_DIR / f"{exercise.name}.toml").resolve() and model.is_file():
        return {k: dict(v) for k, v in written(load_answer(model, exercise)).items()}
    return _closed_forms(exercise)


def _closed_forms(exercise: Any) -> dict[str, dict[str, str]]:
    import sympy as sp

    from cases.exercises.hints import show, tidy
    from cases.exercises.reference import Reference

    ref = Reference(exercise)
    qs = [sp.Symbol(f"q{i}", real=True) for i in range(1, exercise.model.n + 1)]
    out: dict[str, dict[str, str]] = {}
    for spec in exercise.entries:
        if spec.kind == "dh_table":
            out[spec.key] = {f"row {i + 1}": ", ".join(show(x, qs) for x in row) for i, row in enumerate(ref.dh_rows())}
        if spec.kind != "matrix":
            continue
        M = ref.matrix(spec)
        out[spec.key] = {f"{spec.key}{_index(i, j, spec.shape)}": show(tidy(M[i, j]), qs)
                         for i in range(M.shape[0]) for j in range(M.shape[1])}
    return out
