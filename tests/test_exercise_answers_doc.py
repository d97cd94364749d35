"""Every example of docs/exercise-answers.md, the syntax page for students (issue 16).

The page is read as data, so that an example that stops meaning what the page says fails here:

- a table preceded by ``<!-- examples: KIND[; joints = N][; parameters = a b ...] -->`` is a list
  of examples; its header names the columns: ``you write`` (an expression in backticks),
  ``it means`` (what it parses to: the same tree, or the same SymPy expression where the trees
  legitimately differ, e.g. ``a/b c`` and ``(a/b)*c``), ``and not`` (an expression it must
  differ from, ``sympy.simplify`` of the difference non-zero), ``refused with`` (a fragment of
  the ParseError message); other columns are prose. KIND is ``expressions``, ``conditions``,
  ``latex``, ``latex conditions``, ``echo`` (``--show-parsed``) or ``limits`` (the documented
  limits against the constants of the code). The names of the examples are those of the
  page-level ``<!-- names: ... -->`` comment unless the table overrides them;
- a ```toml block preceded by ``<!-- exercise: NAME, verdict: correct | wrong | refused, ... -->``
  is an answer file: written to tmp_path, loaded (``load_answer``) and checked
  (``check_answer``); ``correct``: every entry it gives is correct (text entries "not checked"),
  the others "missing"; ``wrong, entry: KEY[, where: ITEM]``: KEY is wrong (at ITEM), the rest
  as for correct; ``refused, field: F, message: M``: ``AnswerError`` for field F naming M;
- a ```toml block preceded by ``<!-- snippet: exercise entry -->`` is part of an exercise file
  (the grading fields points and partial, built by the lead).

Expected values come from the page (written from the grammar of cases/exercises/parser.py and
the closed forms of the seeds), not from the output of the code. The LaTeX examples (helper A's
cases/exercises/latex_input.py) and the ``--show-parsed`` echo (cases/exercises/echo.py) are
skipped only while those modules do not import.
"""

from __future__ import annotations

import importlib
import re
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import sympy as sp

from cases.exercises.answer_files import load_answer
from cases.exercises.checking import check_answer
from cases.exercises.evaluation import to_sympy
from cases.exercises.loading import load_exercise
from cases.exercises.parser import (
    FUNCTIONS,
    AnswerError,
    Condition,
    Namespace,
    Node,
    ParseError,
    parse_condition,
    parse_expression,
)
from cases.exercises.results import CORRECT, MISSING, NOT_CHECKED, WRONG

DOC = Path(__file__).resolve().parents[1] / "docs" / "exercise-answers.md"
PAGE = DOC.read_text(encoding="utf-8")
LINES = PAGE.splitlines()

TABLE_KINDS = ("expressions", "conditions", "latex", "latex conditions", "echo", "limits")


# --------------------------------------------------------------------------- reading the page


@dataclass(frozen=True)
class Example:
    """One row of an examples table."""

    kind: str
    line: int
    cells: dict[str, str]  # header -> cell (pipes unescaped)
    joints: int
    parameters: tuple[str, ...]

    def code(self, column: str) -> str | None:
        """The expression in backticks of ``column`` (None for an empty cell)."""
        cell = self.cells.get(column, "").strip()
        if not cell:
            return None
        m = re.fullmatch(r"`([^`]+)`", cell)
        assert m, f"line {self.line}: column {column!r} must be one expression in backticks, got {cell!r}"
        return m.group(1)

    def namespace(self) -> Namespace:
        return Namespace(self.joints, True, self.parameters)

    def __str__(self) -> str:
        return f"line {self.line}: {self.cells.get('you write') or self.cells.get('what')}"


@dataclass(frozen=True)
class Block:
    """A fenced code block with the HTML comment right above it."""

    lang: str
    line: int
    text: str
    meta: dict[str, str] = field(default_factory=dict)
    comment: str = ""


def _options(text: str) -> dict[str, str]:
    """``a = 1; b = x y`` -> {'a': '1', 'b': 'x y'}."""
    out = {}
    for part in text.split(";"):
        if part.strip():
            k, sep, v = part.partition("=")
            assert sep, f"option {part!r} is not 'name = value'"
            out[k.strip()] = v.strip()
    return out


def _names_comment() -> dict[str, str]:
    m = re.search(r"<!-- names: (.*?) -->", PAGE)
    assert m, "the page needs a <!-- names: joints = N; parameters = ... --> comment"
    return _options(m.group(1))


def _cells(line: str) -> list[str]:
    body = line.strip()
    assert body.startswith("|") and body.endswith("|"), line
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", body[1:-1])]


def _comment_above(i: int) -> str:
    """The HTML comment on the line right above line index i, or ''."""
    if i > 0:
        m = re.fullmatch(r"<!-- (.*) -->", LINES[i - 1].strip())
        if m:
            return m.group(1)
    return ""


def tables() -> Iterator[tuple[int, str, list[str], list[list[str]]]]:
    """(line index, comment above, header, rows) of every Markdown table of the page."""
    i, fenced = 0, False
    while i < len(LINES):
        if LINES[i].startswith("```"):
            fenced = not fenced
        if not fenced and LINES[i].startswith("|"):
            start = i
            rows = []
            while i < len(LINES) and LINES[i].startswith("|"):
                rows.append(_cells(LINES[i]))
                i += 1
            assert len(rows) >= 2 and all(set(c) <= set("-: ") for c in rows[1]), f"line {start + 1}: not a table"
            yield start, _comment_above(start), [h.lower() for h in rows[0]], rows[2:]
            continue
        i += 1


def examples() -> list[Example]:
    names = _names_comment()
    out = []
    for start, comment, header, rows in tables():
        assert comment.startswith("examples: "), f"line {start + 1}: a table needs an <!-- examples: KIND --> comment"
        kind, _, rest = comment.removeprefix("examples: ").partition(";")
        kind = kind.strip()
        assert kind in TABLE_KINDS, f"line {start + 1}: unknown examples kind {kind!r}"
        opts = {**names, **_options(rest)}
        joints, params = int(opts["joints"]), tuple(opts["parameters"].split())
        for k, row in enumerate(rows):
            assert len(row) == len(header), f"line {start + 3 + k}: {len(row)} cells, header has {len(header)}"
            out.append(Example(kind, start + 3 + k, dict(zip(header, row)), joints, params))
    return out


def _meta(comment: str) -> dict[str, str]:
    """``exercise: X, verdict: wrong, entry: dh`` -> dict (a value may contain commas)."""
    return {k: v.strip() for k, v in re.findall(r"(\w+):\s*(.*?)(?=,\s*\w+:|$)", comment)}


def blocks() -> list[Block]:
    out = []
    i = 0
    while i < len(LINES):
        m = re.fullmatch(r"```(\w*)", LINES[i])
        if m:
            j = i + 1
            while LINES[j] != "```":
                j += 1
            comment = _comment_above(i)
            out.append(Block(m.group(1), i + 1, "\n".join(LINES[i + 1: j]) + "\n", _meta(comment), comment))
            i = j
        i += 1
    return out


EXAMPLES = examples()
BLOCKS = blocks()
ANSWERS = [b for b in BLOCKS if b.lang == "toml" and "exercise" in b.meta]
SNIPPETS = [b for b in BLOCKS if b.lang == "toml" and "snippet" in b.meta]


def _of(kind: str, column: str) -> list[Example]:
    return [e for e in EXAMPLES if e.kind == kind and e.code(column) is not None]


# --------------------------------------------------------------------------- comparisons


def _symbols(ns: Namespace) -> dict[str, sp.Symbol]:
    return {name: sp.Symbol(name) for name in (*ns.variables(), *ns.parameters)}


def _sympy(node: Node, ns: Namespace) -> sp.Expr:
    return to_sympy(node, _symbols(ns))


def _same(a: Node, b: Node, ns: Namespace) -> bool:
    """The same tree, or the same SymPy expression (SymPy's automatic canonical form only: no
    simplification, so ``a/b c`` equals ``(a/b)*c`` but not ``a/(b*c)``)."""
    return a == b or _sympy(a, ns) == _sympy(b, ns)


def _different(a: Node, b: Node, ns: Namespace) -> bool:
    return a != b and sp.simplify(_sympy(a, ns) - _sympy(b, ns)) != 0


def _alternatives(cond: Condition, ns: Namespace) -> frozenset[frozenset[tuple[sp.Expr, str, sp.Expr]]]:
    """A condition as a set of alternatives, each a set of relations with > and >= turned round
    (x > 0 is 0 < x): what it states, independent of the order of 'and' and 'or'."""
    flip = {">": "<", ">=": "<="}
    out = set()
    for conj in cond.branches:
        rels = set()
        for r in conj:
            lhs, rhs = _sympy(r.lhs, ns), _sympy(r.rhs, ns)
            rels.add((rhs, flip[r.op], lhs) if r.op in flip else (lhs, r.op, rhs))
        out.add(frozenset(rels))
    return frozenset(out)


def _needs_latex() -> None:
    pytest.importorskip("cases.exercises.latex_input", reason="LaTeX input (helper A) not landed yet")


def _check_row(ex: Example, parse_conditions: bool) -> None:
    """The row's ``you write`` means ``it means``, differs from ``and not``, or is refused (a
    LaTeX row by the LaTeX reader, not by the plain parser for its '$')."""
    ns = ex.namespace()
    written = ex.code("you write")
    assert written is not None, f"{ex}: empty 'you write'"
    refused = ex.code("refused with")
    if refused is not None:
        with pytest.raises(ParseError) as err:
            (parse_condition if parse_conditions else parse_expression)(written, ns)
        assert refused in str(err.value), f"{ex}: message {str(err.value)!r} lacks {refused!r}"
        if ex.kind.startswith("latex"):
            assert not str(err.value).startswith("'$' is not an operator"), f"{ex}: read as plain text"
        return
    means, differs = ex.code("it means"), ex.code("and not")
    assert means is not None, f"{ex}: needs 'it means' or 'refused with'"
    if parse_conditions:
        got, want = parse_condition(written, ns), parse_condition(means, ns)
        assert _alternatives(got, ns) == _alternatives(want, ns), f"{ex}: {got} is not {want}"
        assert differs is None
        return
    got_node = parse_expression(written, ns).node
    assert _same(got_node, parse_expression(means, ns).node, ns), f"{ex}: {written!r} does not mean {means!r}"
    if differs is not None:
        assert _different(got_node, parse_expression(differs, ns).node, ns), f"{ex}: {written!r} means {differs!r}"


# --------------------------------------------------------------------------- the page is complete


def test_every_table_and_answer_block_is_an_example() -> None:
    """No unchecked example on the page: every table has its examples comment (checked when
    read), every TOML block is an answer or a snippet, and the parts of the page are there."""
    assert len(EXAMPLES) >= 100
    for b in BLOCKS:
        assert b.lang in ("toml", "text"), f"line {b.line}: fence language {b.lang!r}"
        if b.lang == "toml":
            assert "exercise" in b.meta or "snippet" in b.meta, f"line {b.line}: TOML block without a check comment"
    assert len(ANSWERS) >= 15
    kinds = {e.kind for e in EXAMPLES}
    assert kinds == set(TABLE_KINDS)


def test_every_function_has_a_tested_example() -> None:
    """Every function of the parser (and pi) appears on the page in an example that is checked
    for what it means (so a function added to the parser needs a line on the page)."""
    written = " ".join(e.code("you write") or "" for e in EXAMPLES if e.kind == "expressions"
                       and e.code("it means") is not None)
    for func in FUNCTIONS:
        assert re.search(rf"\b{func}\(", written), f"no example of {func}() on the page"
        assert f"`{func}(" in PAGE
    assert re.search(r"\bpi\b", written)
    for word in ("atan2(y, x)", "y first", "c12", "c123", "s23", "n <= 9", "2 a2 c2", "x -1", "a/b c", "-x^2",
                 "2^3^2", "--show-parsed", "input-limits.md", "points", "partial", "not checked", "radians"):
        assert word in PAGE, word


def test_internal_links_resolve() -> None:
    """Every ``](#anchor)`` is a heading of the page (GitHub's slugs), every linked page of docs/
    exists, and the link to the input limits names a heading of docs/input-limits.md."""

    def slug(heading: str) -> str:
        return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")

    def headings(lines: list[str]) -> set[str]:
        out, fenced = set(), False
        for line in lines:
            fenced ^= line.startswith("```")
            if not fenced and re.match(r"#+ ", line):
                out.add(slug(line.lstrip("#")))
        return out

    anchors = headings(LINES)
    links = re.findall(r"\]\(#([^)]+)\)", PAGE)
    assert len(links) >= 15
    for link in links:
        assert link in anchors, link
    for page in re.findall(r"\]\(([\w-]+\.md)", PAGE):
        assert (DOC.parent / page).is_file(), page
    limits = (DOC.parent / "input-limits.md").read_text(encoding="utf-8").splitlines()
    for link in re.findall(r"\]\(input-limits\.md#([^)]+)\)", PAGE):
        assert link in headings(limits), link


# --------------------------------------------------------------------------- tables


@pytest.mark.parametrize("ex", _of("expressions", "you write"), ids=str)
def test_expression_example(ex: Example) -> None:
    _check_row(ex, parse_conditions=False)


@pytest.mark.parametrize("ex", _of("conditions", "you write"), ids=str)
def test_condition_example(ex: Example) -> None:
    _check_row(ex, parse_conditions=True)


@pytest.mark.parametrize("ex", _of("latex", "you write") + _of("latex conditions", "you write"), ids=str)
def test_latex_example(ex: Example) -> None:
    """A ``$...$`` string is LaTeX (helper A's latex_input), read by the same parser."""
    written = ex.code("you write")
    assert written is not None and written.startswith("$") and written.endswith("$"), ex
    _needs_latex()
    _check_row(ex, parse_conditions=ex.kind == "latex conditions")


@pytest.mark.parametrize("ex", _of("echo", "you write"), ids=str)
def test_show_parsed_example(ex: Example) -> None:
    """What ``--show-parsed`` shows means what was written, and is what echo.explicit prints."""
    ns = ex.namespace()
    written, shown = ex.code("you write"), ex.code("--show-parsed shows")
    assert written is not None and shown is not None, ex
    node = parse_expression(written, ns).node
    assert node == parse_expression(shown, ns).node, f"{ex}: {shown!r} is not how {written!r} is read"
    echo = pytest.importorskip("cases.exercises.echo", reason="--show-parsed echo (helper A) not landed yet")
    assert echo.explicit(node) == shown


def test_show_parsed_output_of_the_first_answer(tmp_path: Path) -> None:
    """The lines shown for "the first answer on this page" are echo.answer_lines of it (and each
    line's two sides parse to the same tree, whatever the echo prints)."""
    block = next(b for b in BLOCKS if b.lang == "text" and "B[1,1]:" in b.text)
    first = ANSWERS[0]
    lines = [line.strip() for line in block.text.splitlines() if "  ->  " in line]
    assert len(lines) == 10  # 4 + 4 + 2 elements of B, C, g
    path = tmp_path / "answer.toml"
    path.write_text(first.text, encoding="utf-8")
    answer = load_answer(path, load_exercise(first.meta["exercise"]))
    ns = answer.exercise.entry("B").namespace
    for line in lines:  # the two sides mean the same whatever the echo prints
        written, shown = line.split(": ", 1)[1].split("  ->  ")
        assert parse_expression(written, ns).node == parse_expression(shown, ns).node, line
    echo = pytest.importorskip("cases.exercises.echo", reason="--show-parsed echo (helper A) not landed yet")
    assert echo.answer_lines(answer) == lines


@pytest.mark.parametrize("ex", [e for e in EXAMPLES if e.kind == "limits"], ids=str)
def test_documented_limit(ex: Example) -> None:
    """The limits table states the constants of the code."""
    const = ex.code("constant")
    assert const is not None, ex
    module, _, name = const.partition(".")
    mod = importlib.import_module(f"cases.exercises.{module}")
    assert int(ex.cells["at most"].replace(",", "")) == getattr(mod, name), ex


def test_example_that_cannot_mean_two_things() -> None:
    """The comparisons of the tables can fail: `a/b c` is not a/(b c), and 0 < x < 1 is not
    0 < x or x < 1 (a guard against a comparison that accepts anything)."""
    ns = Namespace(0, False, ("a", "b", "c", "x"))
    tree = parse_expression("a/b c", ns).node
    assert not _same(tree, parse_expression("a/(b c)", ns).node, ns)
    assert _different(tree, parse_expression("a/(b c)", ns).node, ns)
    assert not _different(tree, parse_expression("a c/b", ns).node, ns)
    chain = _alternatives(parse_condition("0 < x < 1", ns), ns)
    assert chain != _alternatives(parse_condition("0 < x or x < 1", ns), ns)
    assert chain != _alternatives(parse_condition("0 < x and x <= 1", ns), ns)


# --------------------------------------------------------------------------- answer files


@pytest.mark.parametrize("block", ANSWERS, ids=lambda b: f"line {b.line}: {b.comment}")
def test_answer_file(block: Block, tmp_path: Path) -> None:
    meta = block.meta
    verdict = meta.get("verdict")
    assert verdict in ("correct", "wrong", "refused"), f"line {block.line}: verdict {verdict!r}"
    assert set(meta) <= {"exercise", "verdict", "entry", "where", "field", "message", "needs"}, meta
    if meta.get("needs") == "latex":
        _needs_latex()
    raw = tomllib.loads(block.text)
    exercise = load_exercise(meta["exercise"])
    assert raw.get("exercise") == exercise.name, "an answer on the page names its exercise"
    path = tmp_path / f"{exercise.name}.toml"
    path.write_text(block.text, encoding="utf-8")
    if verdict == "refused":
        with pytest.raises(AnswerError) as err:
            load_answer(path, exercise)
        assert err.value.field == meta["field"], str(err.value)
        assert meta["message"] in err.value.problem, str(err.value)
        return
    result = check_answer(load_answer(path, exercise))
    given = set(raw["answer"])
    wrong = meta.get("entry") if verdict == "wrong" else None
    assert wrong is None or wrong in given, meta
    for entry in result.entries:
        if entry.key not in given:
            expected = MISSING
        elif exercise.entry(entry.key).kind == "text":
            expected = NOT_CHECKED
        else:
            expected = WRONG if entry.key == wrong else CORRECT
        assert entry.verdict == expected, f"{entry.key}: {entry.verdict} {[f.where for f in entry.wrong_findings]}"
    if wrong is not None and "where" in meta:
        wheres = [f.where for f in result.entry(wrong).wrong_findings]
        assert any(w == meta["where"] or w.startswith(meta["where"] + ":") for w in wheres), wheres


# --------------------------------------------------------------------------- grading snippet


@pytest.mark.parametrize("block", SNIPPETS, ids=lambda b: f"line {b.line}")
def test_grading_snippet(block: Block, tmp_path: Path) -> None:
    """The points / partial snippet is valid TOML with the documented values, and an exercise
    made of it loads with them."""
    entries = tomllib.loads(block.text)["entries"]
    assert len(entries) == 1
    e = entries[0]
    assert isinstance(e["points"], int | float) and e["points"] > 0
    assert e["partial"] in ("none", "items")
    path = tmp_path / "graded_demo.toml"
    path.write_text('[model]\nfrom = "dynamics_deluca_2r"\n\n' + block.text, encoding="utf-8")
    spec = load_exercise(path).entry(e["key"])
    assert (spec.points, spec.partial) == (e["points"], e["partial"])

