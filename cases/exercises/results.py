"""The verdicts of an exercise check: per checked item, per entry, per answer.

The shared vocabulary of :mod:`cases.exercises` (it imports nothing of the package): the
entry checks (:mod:`~cases.exercises.matrices`, :mod:`~cases.exercises.conditions`,
:mod:`~cases.exercises.ik`) fill :class:`Finding` and :class:`EntryResult`,
:mod:`~cases.exercises.checking` collects them in a :class:`CheckResult`, which the CLI
prints, serialises to JSON and renders as HTML.

A verdict is one of :data:`CORRECT`, :data:`WRONG`, :data:`MISSING`, :data:`NOT_CHECKED`,
:data:`UNREADABLE`;
the method behind it :data:`SYMBOLIC` (decided: a canonical form or ``simplify``) or
:data:`NUMERIC` (the random samples only).
"""

from __future__ import annotations

from dataclasses import dataclass, field

CORRECT, WRONG, MISSING, NOT_CHECKED = "correct", "wrong", "missing", "not checked"
#: an entry whose field could not be read (batch grading reads the other entries of the file)
UNREADABLE = "unreadable"
SYMBOLIC, NUMERIC = "symbolic", "numeric only"


@dataclass
class Finding:
    """One checked item of an entry (a matrix element, a DH row, a solution, a branch)."""

    where: str
    ok: bool
    method: str
    message: str = ""
    counterexample: str = ""


@dataclass
class EntryResult:
    """The verdict on one entry of the answer."""

    key: str
    title: str
    kind: str
    verdict: str
    method: str = ""
    findings: list[Finding] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def wrong_findings(self) -> list[Finding]:
        return [f for f in self.findings if not f.ok]


@dataclass
class CheckResult:
    """All entries of one answer; ``ok`` when every checked entry is correct."""

    exercise: str
    title: str
    answer: str
    entries: list[EntryResult]
    seed: int
    samples: int
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return all(e.verdict in (CORRECT, NOT_CHECKED) for e in self.entries)

    def entry(self, key: str) -> EntryResult:
        return next(e for e in self.entries if e.key == key)


def method_of(findings: list[Finding]) -> str:
    """:data:`SYMBOLIC` when every finding was decided symbolically, else :data:`NUMERIC`."""
    return SYMBOLIC if findings and all(f.method == SYMBOLIC for f in findings) else NUMERIC
