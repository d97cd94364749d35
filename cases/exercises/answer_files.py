"""Answer files (TOML): loading and validation against their exercise, no SymPy.

An **answer** (written by a student) names the exercise and gives each entry::

    exercise = "dynamics_deluca_2r"    # optional; checked when present
    student = "..."                    # optional free text
    [definitions]                      # optional abbreviations, in order, each may use the earlier
    k = "a2*s2"
    [answer]
    B = [["a1 + 2 a2 c2", "a3 + a2 c2"], ["a3 + a2 c2", "a3"]]
    g = ["a4 c1 + a5 c12", "a5 c12"]   # a vector may be flat

Expressions follow :mod:`cases.exercises.parser`, in the names the entry allows (a
definition may only stand for names the entry could use itself). Matrices are TOML lists
of rows (a 1 x 1 matrix may be a bare expression, a vector a flat list); matrix indices in
messages are 1-based (``B[1,2]``). Any expression may be LaTeX (``'$\\frac{1}{2} m_2 l_1^2$'``,
:mod:`cases.exercises.latex_input`), and a matrix or ik_solutions entry one LaTeX string
holding the whole ``bmatrix``. Limits: :data:`MAX_MATRIX` rows and columns,
:data:`MAX_ENTRIES` entries, :data:`MAX_BRANCHES` alternatives per condition,
:data:`MAX_SOLUTIONS` inverse-kinematics solutions; every expression and relation within the
parser's size limits *as the checker compares it* (definitions and, in physical space, the
coefficients written out: :func:`cases.exercises.budget.refusal`, "answer too large to
check") and :data:`MAX_TOTAL_TERMS` such terms in the whole answer. Every problem raises
:class:`~cases.exercises.parser.AnswerError` with ``FILE: FIELD: problem`` (exit code 2 in
the CLI).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cases.exercises.budget import SpaceSizes, expanded_size, refusal, space_sizes
from cases.exercises.loading import EntrySpec, Exercise, ExpressionFields, read_toml
from cases.exercises.parser import (
    AnswerError,
    Condition,
    Namespace,
    Node,
    Parsed,
    ParseError,
    Sum,
    free_names,
    parse_condition,
    parse_definitions,
    relations,
)

MAX_MATRIX = 12
MAX_ENTRIES = 64
MAX_TOTAL_TERMS = 500_000
MAX_BRANCHES = 16
MAX_SOLUTIONS = 16


@dataclass(frozen=True)
class Answer:
    """A parsed answer: per entry key a value of the entry's kind.

    matrix / factorisation / dh_table / ik_solutions: rows of :class:`Parsed`;
    condition: :class:`Condition`; text: str. ``definitions`` in order.
    """

    path: Path
    exercise: Exercise
    definitions: dict[str, Parsed]
    values: dict[str, Any]
    student: str = ""
    #: entry key -> why it could not be read (only with ``load_answer(..., lenient=True)``)
    unreadable: dict[str, str] = field(default_factory=dict)


def _names_through(node_names: Iterable[str], definitions: dict[str, set[str]]) -> set[str]:
    out = set()
    for x in node_names:
        out |= definitions.get(x, {x})
    return out


class _AnswerFields(ExpressionFields):
    """The reader of an answer file: entry expressions may use the answer's definitions (only
    for names the entry allows), and the expanded size of each expression and of the whole
    answer, as the checker will compare them (:mod:`cases.exercises.budget`), is bounded."""

    def __init__(self, file: str, exercise: Exercise) -> None:
        super().__init__(file, AnswerError)
        self.exercise = exercise
        self.defs: dict[str, Parsed] = {}
        self.total = 0
        # the names each definition finally stands for (transitively)
        self.def_names: dict[str, set[str]] = {}
        self.sizes = SpaceSizes({}, {})

    def define(self, definitions: dict[str, Parsed]) -> None:
        self.defs = definitions
        for name, p in definitions.items():
            self.def_names[name] = _names_through(free_names(p.node), self.def_names)
        self.sizes = space_sizes(self.exercise.model.coefficients, definitions)

    def _with_definitions(self, ns: Namespace) -> Namespace:
        return Namespace(ns.n, ns.joint_vars, ns.parameters, {k: p.size for k, p in self.defs.items()})

    def _allowed(self, names: Iterable[str], where: str, ns: Namespace) -> None:
        bad = sorted(_names_through(names, self.def_names) - ns.known())
        if bad:
            raise self.fail(where, f"uses {', '.join(bad)} (through a definition), which this entry may not use "
                                   f"(allowed: {ns.describe()})")

    def entry_expr(self, value: Any, where: str, spec: EntrySpec) -> Parsed:
        ns = spec.namespace
        p = self.expr(value, where, self._with_definitions(ns))
        self._allowed(free_names(p.node), where, ns)
        self.total += self.checked_size(p.node, where, spec)
        if self.total > MAX_TOTAL_TERMS:
            raise self.fail(where, f"answer too large to check: the answer as a whole is over {MAX_TOTAL_TERMS} "
                                   "terms expanded")
        return p

    def checked_size(self, node: Node, where: str, spec: EntrySpec) -> int:
        """The expanded terms of ``node`` as the checker compares it (definitions and, in
        physical space, coefficients written out; ``Size.cost``), refused beyond the parser's
        limits."""
        size = expanded_size(node, self.sizes.of(spec.space))
        problem = refusal(size, self._written_out(node, spec))
        if problem:
            raise self.fail(where, problem)
        return size.cost

    def latex_rows(self, value: Any, where: str) -> Any:
        """``value`` as rows of ``$cell$`` strings when it is one LaTeX string holding a whole
        matrix (``$\\begin{bmatrix} .. & .. \\\\ .. \\end{bmatrix}$``,
        :func:`cases.exercises.latex_input.split_matrix`), else ``value`` unchanged."""
        if not isinstance(value, str):
            return value
        from cases.exercises.latex_input import split_matrix

        try:
            rows = split_matrix(value)
        except ParseError as e:
            raise self.fail(where, str(e)) from None
        return value if rows is None else rows

    def matrix(self, value: Any, where: str, spec: EntrySpec, shape: tuple[int, int]) -> list[list[Parsed]]:
        """A matrix entry: a TOML list of rows (a vector may be flat, a 1 x 1 matrix a bare
        expression) or one LaTeX string holding the whole matrix; each element is then read on
        its own (``where[i,j]``)."""
        r, c = shape
        what = f"a {r} x {c} matrix (a list of {r} rows of {c} expressions)"
        value = self.latex_rows(value, where)
        if not isinstance(value, list):
            if (r, c) == (1, 1):
                return [[self.entry_expr(value, where, spec)]]
            raise self.fail(where, f"expected {what}, got {type(value).__name__}")
        if len(value) > MAX_MATRIX or any(isinstance(v, list) and len(v) > MAX_MATRIX for v in value):
            raise self.fail(where, f"matrix larger than {MAX_MATRIX} x {MAX_MATRIX}; expected {what}")
        if value and not any(isinstance(v, list) for v in value) and 1 in (r, c) and len(value) == r * c:
            flat = [self.entry_expr(v, f"{where}[{k + 1}]", spec) for k, v in enumerate(value)]
            return [[x] for x in flat] if c == 1 else [flat]
        if len(value) != r or not all(isinstance(v, list) for v in value):
            got = f"{len(value)} rows" if all(isinstance(v, list) for v in value) else "a list that is not rows"
            raise self.fail(where, f"expected {what}, got {got}")
        out = []
        for i, row in enumerate(value):
            if len(row) != c:
                raise self.fail(f"{where}[{i + 1}]", f"expected {c} expressions in row {i + 1}, got {len(row)}")
            out.append([self.entry_expr(v, f"{where}[{i + 1},{j + 1}]", spec) for j, v in enumerate(row)])
        return out

    def _written_out(self, node: Node, spec: EntrySpec) -> str:
        """What the checker writes out in ``node``: definitions, coefficients (physical space)."""
        names = free_names(node)
        parts = []
        if names & set(self.defs):
            parts.append("your definitions")
        if spec.space == "physical":
            coef = sorted(_names_through(names, self.def_names) & set(self.exercise.model.coefficients))
            if coef:
                parts.append(f"the coefficients {', '.join(coef)} in the physical parameters")
        return f"with {' and '.join(parts)} written out" if parts else ""

    def solutions(self, value: Any, where: str, spec: EntrySpec, n: int) -> list[list[Parsed]]:
        """An ik_solutions entry: 1..MAX_SOLUTIONS solutions, each a list of n expressions (or one
        LaTeX matrix string, one row per solution)."""
        what = f"a list of solutions, each a list of {n} expressions"
        value = self.latex_rows(value, where)
        if not isinstance(value, list) or not value:
            got = "an empty list" if isinstance(value, list) else type(value).__name__
            raise self.fail(where, f"expected {what}, got {got}")
        if len(value) > MAX_SOLUTIONS:
            raise self.fail(where, f"{len(value)} solutions: at most {MAX_SOLUTIONS} solutions are checked "
                                   f"(the exercise asks for {spec.count})")
        out = []
        for i, sol in enumerate(value):
            w = f"{where}[{i + 1}]"
            if not isinstance(sol, list) or len(sol) != n:
                got = f"{len(sol)} expressions" if isinstance(sol, list) else type(sol).__name__
                raise self.fail(w, f"expected solution {i + 1} as a list of {n} expressions (one per joint), got {got}")
            out.append([self.entry_expr(x, f"{where}[{i + 1},{j + 1}]", spec) for j, x in enumerate(sol)])
        return out

    def condition(self, value: Any, where: str, spec: EntrySpec) -> Condition:
        items = value if isinstance(value, list) else [value]
        if not items or len(items) > 32:
            raise self.fail(where, "expected a condition string or a list of 1..32 of them (all must hold)")
        conds = []
        ns = spec.namespace
        ns_full = self._with_definitions(ns)
        for k, v in enumerate(items):
            w = f"{where}[{k + 1}]" if isinstance(value, list) else where
            try:
                conds.append(parse_condition(v, ns_full))
            except ParseError as e:
                raise self.fail(w, str(e)) from None
        for cond in conds:
            for rel in relations(cond):
                self._allowed(free_names(rel.lhs) | free_names(rel.rhs), where, ns)
                self.total += self.checked_size(Sum(((1, rel.lhs), (-1, rel.rhs))), where, spec)
        count = math.prod(len(c.branches) for c in conds)  # before building them: 2^32 for 32 "x or y"
        if count > MAX_BRANCHES:
            raise self.fail(where, f"{count} alternatives ('or') in total (limit {MAX_BRANCHES})")
        branches = [tuple(itertools.chain.from_iterable(combo))
                    for combo in itertools.product(*(c.branches for c in conds))]
        return Condition(tuple(branches), text="; ".join(c.text or str(v) for c, v in zip(conds, items, strict=True)))


def load_answer(path: str | Path, exercise: Exercise, *, lenient: bool = False) -> Answer:
    """Read, parse and validate an answer file against ``exercise`` (no SymPy involved).

    A problem of the file as a whole (not TOML, unknown keys, another exercise, a bad
    definition) raises :class:`~cases.exercises.parser.AnswerError`. So does a problem in one
    entry, unless ``lenient`` (batch grading): that entry is then left out of ``values`` and its
    one-line reason kept in :attr:`Answer.unreadable`, and the other entries are read."""
    path = Path(path)
    raw = read_toml(path, AnswerError)
    f = _AnswerFields(str(path), exercise)
    f.table(raw, "", {"exercise", "student", "notes", "definitions", "answer"})
    for k in ("exercise", "student", "notes"):
        if k in raw:
            f.text(raw[k], k)
    if "exercise" in raw and raw["exercise"] not in (exercise.name, exercise.path.stem):
        named = raw["exercise"] if len(raw["exercise"]) <= 80 else raw["exercise"][:80] + "..."
        raise f.fail("exercise", f"this answer is for {named!r}, not for {exercise.name!r}")
    try:
        defs = parse_definitions(f.table(raw.get("definitions", {}), "definitions"), exercise.all_names())
    except ParseError as e:
        raise f.fail("definitions", str(e)) from None
    keys = {e.key for e in exercise.entries}
    ans = f.table(raw.get("answer"), "answer", keys) if "answer" in raw else None
    if ans is None:
        raise f.fail("answer", f"missing [answer] table (entries: {', '.join(e.key for e in exercise.entries)})")
    if len(ans) > MAX_ENTRIES:
        raise f.fail("answer", f"more than {MAX_ENTRIES} entries")
    f.define(defs)
    values: dict[str, Any] = {}
    unreadable: dict[str, str] = {}
    for spec in exercise.entries:
        if spec.key not in ans:
            continue
        total = f.total
        try:
            values[spec.key] = _entry_value(f, spec, ans[spec.key], exercise.model.n)
        except AnswerError as e:
            if not lenient:
                raise
            f.total = total  # an unreadable entry charges nothing to the answer's size
            unreadable[spec.key] = f"{e.field}: {e.problem}" if e.field else e.problem
    return Answer(path, exercise, defs, values, str(raw.get("student", "")), unreadable)


def _entry_value(f: _AnswerFields, spec: EntrySpec, v: Any, n: int) -> Any:
    """One entry of the [answer] table read as its kind asks."""
    w = f"answer.{spec.key}"
    if spec.kind in ("matrix", "factorisation", "dh_table"):
        return f.matrix(v, w, spec, spec.shape)
    if spec.kind == "ik_solutions":
        return f.solutions(v, w, spec, n)
    if spec.kind == "condition":
        return f.condition(v, w, spec)
    return f.text(v, w)
