"""The tasks of ``robocheck sweep``: K robots of one property on one engine, drawn by Hypothesis
from a seed, and the client's replay of a failing task.

A task is (property, engine spec, build mode, task index t, robots K, seed). Its seed comes
from (run seed, property, t) only (:func:`task_seed`, numpy's SeedSequence), never from the
engine, so every engine of a sweep sees the same robots. The task runs the property's own
test body (:func:`cases.properties.harness.run`) under ``@hypothesis.seed(seed)`` with
``max_examples=K``, the generate phase only, no database, no deadline, the suite's health
checks suppressed, stopping at the first failure (:func:`run_task`; nothing is shrunk or
written on the worker). It returns a :class:`TaskResult`: robots tried, outcome, message.

Hypothesis' first example of every run is its *simplest* one (the same robot whatever the
seed): task 0 checks it, every later task passes it over unchecked and runs one example
more (:func:`_skips_simplest`), so that N robots are N draws and not N/K copies of one robot.

:func:`replay` runs the same test in the client with the same seed and settings plus the
shrink phase: Hypothesis generates the same robots up to the same failure, shrinks it as
the single-process suite does, and the harness writes the counterexample files and the
reproducing command (:mod:`cases.properties.counterexamples`).

Generation depends on the seed, the strategy and Hypothesis' version, and on one thing more
that :func:`process_independent` removes: recent Hypothesis versions also draw, now and then,
"local constants" mined from the source of every non-library module imported in the process
(``hypothesis.internal.conjecture.providers._get_local_constants``). A worker and the client
import different modules (the client has loaded the CLI, the report, a test suite...), so
the same seed gave different robots there: a failure found at the 4th robot of a task was
replayed at the 5th (seen when tests/test_sweep.py ran after tests/test_run.py). Tasks and
replays run with that pool empty, so a seed means the same robots in every process.
"""

from __future__ import annotations

import json
import time
import warnings
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

Outcome = Literal["passed", "failed", "skipped", "error"]


@dataclass(frozen=True)
class Task:
    """What a worker is sent: names, numbers and a seed (never robots)."""

    prop: str
    spec: str
    build: str
    index: int
    robots: int
    seed: int


@dataclass(frozen=True)
class TaskResult:
    """What a worker returns: the robots it tried (examples run before and including the first
    failure; Hypothesis' final replay of it not counted), the outcome and its message."""

    task: Task
    robots: int
    outcome: Outcome
    message: str = ""
    seconds: float = 0.0


@dataclass(frozen=True)
class Replay:
    """The client's replay of a failing task: whether it failed again, its message, the
    counterexample files and ``robocheck eval`` commands the harness wrote, and after how many
    examples the replay first failed (the task's robots tried, when generation was the same)."""

    reproduced: bool
    message: str
    files: dict[str, str] = field(default_factory=dict)
    commands: list[str] = field(default_factory=list)
    seconds: float = 0.0
    first_failure_at: int | None = None

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def task_seed(seed: int, prop: str, index: int) -> int:
    """The Hypothesis seed of task ``index`` of property ``prop`` in a sweep of seed ``seed``: a
    64-bit integer from numpy's SeedSequence of (seed, CRC-32 of the property name, index),
    the same on every machine and independent of the engine, of the workers and of the order."""
    import numpy as np

    words = np.random.SeedSequence([seed, zlib.crc32(prop.encode("utf-8")), index]).generate_state(2, np.uint32)
    return int(words[0]) << 32 | int(words[1])


def _settings(robots: int, shrink: bool) -> Any:
    """The Hypothesis settings of a task (``shrink``: of its replay in the client)."""
    from hypothesis import Phase, settings

    from cases.pytest_plugin import register_profiles

    register_profiles()
    suite = settings.get_profile("ci")
    phases = [Phase.generate, Phase.shrink] if shrink else [Phase.generate]
    return settings(max_examples=robots, phases=phases, database=None, deadline=None, derandomize=False,
                    suppress_health_check=suite.suppress_health_check, report_multiple_bugs=False,
                    print_blob=False)


def _skips_simplest(task: Task) -> bool:
    """Whether the task passes over its first example, Hypothesis' simplest (module docstring)."""
    return task.index > 0


def _test(task: Task, check: Any, shrink: bool) -> Any:
    """The task's Hypothesis test: the property's examples, ``check(case)`` on each but the
    simplest one in a task after the first."""
    from hypothesis import given
    from hypothesis import seed as with_seed

    from cases.properties import harness

    skip = _skips_simplest(task)
    calls = 0

    def body(case: Any) -> None:
        nonlocal calls
        calls += 1
        if skip and calls == 1:
            return
        check(case)

    strategy = harness.cases(task.prop, task.build)  # type: ignore[arg-type]
    return with_seed(task.seed)(_settings(task.robots + skip, shrink)(given(case=strategy)(body)))


@contextmanager
def process_independent() -> Iterator[None]:
    """Hypothesis' generation independent of the modules this process imported: its pool of
    local constants empty while the body runs (module docstring; nothing to do on a version
    without one)."""
    try:
        from hypothesis.internal.conjecture import providers
    except ImportError:  # pragma: no cover - another Hypothesis layout
        yield
        return
    original = getattr(providers, "_get_local_constants", None)
    cache = getattr(providers, "CONSTANTS_CACHE", None)
    if original is None or not hasattr(providers, "Constants"):
        yield
        return
    empty = providers.Constants()
    providers._get_local_constants = lambda: empty  # type: ignore[attr-defined]
    if cache is not None:
        cache.cache.clear()  # allowed constants cached from the process's pool
    try:
        yield
    finally:
        providers._get_local_constants = original  # type: ignore[attr-defined]
        if cache is not None:
            cache.cache.clear()


def _is_final() -> bool:
    from hypothesis.control import current_build_context

    return bool(current_build_context().is_final)


def run_task(task: Task) -> TaskResult:
    """Run one task (on a worker, or in the client without a cluster): see the module docstring."""
    import pytest

    from cases.properties import harness

    tried = 0

    def body(case: Any) -> None:
        nonlocal tried
        if not _is_final():
            tried += 1
        harness.run(task.prop, task.spec, case, write=False)

    t0 = time.perf_counter()
    outcome: Outcome = "passed"
    message = ""
    try:
        with warnings.catch_warnings():
            # On a Dask worker the worker's own threads draw from the global `random` while a
            # strategy draws; Hypothesis notices the changed global state and warns that the
            # strategy used `random`. Ours do not (their draws come from Hypothesis' seed).
            warnings.filterwarnings("ignore", message="Do not use the `random` module inside strategies")
            with process_independent():
                _test(task, body, shrink=False)()
    except pytest.skip.Exception as e:
        outcome, message = "skipped", str(e.msg if hasattr(e, "msg") else e)
    except harness.PropertyViolation as e:
        outcome, message = "failed", str(e)
    except Exception as e:
        from hypothesis.errors import HypothesisException

        outcome = "error" if isinstance(e, HypothesisException) else "failed"
        message = f"{type(e).__name__}: {e}"
    return TaskResult(task, tried, outcome, message, round(time.perf_counter() - t0, 6))


def replay(task: Task, folder: Path) -> Replay:
    """Replay the failing ``task`` in this process with the shrink phase; the harness writes the
    shrunk counterexample into ``folder`` (see the module docstring)."""
    from cases.properties import counterexamples, harness

    checked = 0
    first: list[int] = []

    def body(case: Any) -> None:
        nonlocal checked
        checked += 1
        try:
            harness.run(task.prop, task.spec, case)
        except BaseException:
            if not first:
                first.append(checked)
            raise

    before = counterexamples.directory_option
    counterexamples.directory_option = str(folder)
    record = folder / f"{counterexamples.slug(task.prop)}-{counterexamples.slug(task.spec)}.json"
    t0 = time.perf_counter()
    try:
        with process_independent():
            _test(task, body, shrink=True)()
    except harness.PropertyViolation as e:
        message = str(e)
        reproduced = True
    except BaseException as e:
        if isinstance(e, KeyboardInterrupt):
            raise
        message, reproduced = f"{type(e).__name__}: {e}", True
    else:
        message, reproduced = "", False
    finally:
        counterexamples.directory_option = before
    seconds = round(time.perf_counter() - t0, 3)
    at = first[0] if first else None
    if reproduced and record.is_file():
        data = json.loads(record.read_text(encoding="utf-8"))
        return Replay(True, message, dict(data.get("files", {})), list(data.get("commands", [])), seconds, at)
    return Replay(reproduced, message, seconds=seconds, first_failure_at=at)


def check_engines(specs: list[str]) -> list[str]:
    """The engine specs that cannot be imported in this process, each with why (run on every
    worker before a sweep: a ``module:attribute`` spec must import there too)."""
    import os
    import sys

    from adapters.registry import engine_factory

    bad = []
    for spec in specs:
        try:
            engine_factory(spec)
        except Exception as e:
            bad.append(f"{spec}: {e} (worker cwd {os.getcwd()}, sys.path[:3] {sys.path[:3]})")
    return bad
