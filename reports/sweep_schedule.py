"""The bookkeeping and scheduling of a sweep's tasks, in this process or on a Dask cluster.

Per (property, engine) the N robots are split into tasks of K robots (the last one holds the
rest); tasks are handed out round-robin over the pairs (task 0 of every pair, then task 1,
...), so that every pair starts early. The outcome of a pair is that of its *first* task (by
index) that did not pass, and its robots tried are those of the tasks up to and including it:
a number fixed by the seed, whatever the number of workers or the order in which the tasks
finish. So once task t of a pair did not pass, its tasks after t are not submitted, those in
flight are cancelled, and a later task that had already finished is not counted; its tasks
before t still run (one of them may fail first).

On a cluster (:func:`run_on_cluster`) at most a few tasks per worker thread are in flight:
a million robots are never a million futures, and a failed pair stops costing work at once.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TextIO

from reports.sweep_tasks import Task, TaskResult, run_task, task_seed

if TYPE_CHECKING:
    from distributed import Client


@dataclass
class Pair:
    """One (property, engine) of a sweep: its task results and its first task that did not pass."""

    prop: str
    spec: str
    n_tasks: int
    results: dict[int, TaskResult] = field(default_factory=dict)
    first_bad: int | None = None

    def wanted(self, index: int) -> bool:
        """Whether task ``index`` still counts (no earlier task is known not to have passed)."""
        return self.first_bad is None or index <= self.first_bad

    @property
    def last(self) -> int:
        return self.n_tasks - 1 if self.first_bad is None else self.first_bad

    def done(self) -> bool:
        return all(i in self.results for i in range(self.last + 1))

    def counted(self) -> list[TaskResult]:
        """The results that make the pair's outcome: tasks 0 .. :attr:`last`."""
        return [self.results[i] for i in range(self.last + 1) if i in self.results]


class Sweep:
    """The tasks of a sweep and their results (see the module docstring)."""

    def __init__(self, props: list[str], specs: list[str], robots: int, per_task: int, seed: int,
                 build: str) -> None:
        self.robots, self.per_task, self.seed, self.build = robots, per_task, seed, build
        n_tasks = -(-robots // per_task)
        self.pairs = {(p, s): Pair(p, s, n_tasks) for p in props for s in specs}
        self._seeds: dict[tuple[str, int], int] = {}

    def task(self, pair: Pair, index: int) -> Task:
        key = (pair.prop, index)
        if key not in self._seeds:  # the same seed for every engine: the same robots
            self._seeds[key] = task_seed(self.seed, pair.prop, index)
        size = min(self.per_task, self.robots - index * self.per_task)
        return Task(pair.prop, pair.spec, self.build, index, size, self._seeds[key])

    def tasks(self) -> Iterator[Task]:
        """The tasks still wanted, round-robin over the pairs (lazily: a pair that fails meanwhile
        drops its later tasks)."""
        n_tasks = max((p.n_tasks for p in self.pairs.values()), default=0)
        for index in range(n_tasks):
            for pair in self.pairs.values():
                if index < pair.n_tasks and pair.wanted(index):
                    yield self.task(pair, index)

    def record(self, result: TaskResult) -> bool:
        """Store a task's result; True when it is the pair's new first task that did not pass."""
        pair = self.pairs[(result.task.prop, result.task.spec)]
        index = result.task.index
        if not pair.wanted(index):
            return False
        pair.results[index] = result
        if result.outcome != "passed":
            pair.first_bad = index
            for later in [i for i in pair.results if i > index]:
                del pair.results[later]
            return True
        return False

    def progress(self) -> tuple[int, int, int, int]:
        """(tasks done, tasks wanted, robots tried, pairs that did not pass), counted tasks only."""
        done = sum(len(p.counted()) for p in self.pairs.values())
        total = sum(p.last + 1 for p in self.pairs.values())
        robots = sum(r.robots for p in self.pairs.values() for r in p.counted())
        bad = sum(p.first_bad is not None for p in self.pairs.values())
        return done, total, robots, bad


class Progress:
    """Progress on ``stream`` as tasks finish: a bar redrawn in place on a terminal, else a line
    per 10% of the tasks; nothing when ``quiet``."""

    def __init__(self, sweep: Sweep, quiet: bool, stream: TextIO | None = None) -> None:
        self.sweep, self.quiet = sweep, quiet
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.shown = -1

    def update(self, final: bool = False) -> None:
        if self.quiet:
            return
        done, total, robots, bad = self.sweep.progress()
        width = 30
        bar = "#" * (width * done // max(total, 1))
        line = (f"[{bar:.<{width}}] {done}/{total} tasks, {robots} robots, {bad} not passed, "
                f"{time.perf_counter() - self.t0:.1f} s")
        if self.tty:
            print("\r" + line, end="\n" if final else "", file=self.stream, flush=True)
            return
        decile = 10 * done // max(total, 1)
        if decile != self.shown or (final and self.shown != 10):
            self.shown = decile
            print(line, file=self.stream, flush=True)


def run_here(sweep: Sweep, progress: Progress) -> None:
    """Run every wanted task in this process, in order."""
    for task in sweep.tasks():
        sweep.record(run_task(task))
        progress.update()


def _window(client: Client) -> int:
    threads = sum(client.nthreads().values())
    return max(4, 3 * threads)


def run_on_cluster(client: Client, sweep: Sweep, progress: Progress,
                   task: Callable[[Task], TaskResult] = run_task) -> None:
    """Run every wanted task on the cluster of ``client`` (see the module docstring). A task
    whose workers kept dying (Dask's KilledWorker), or that the scheduler lost, is an error of
    its pair."""
    from distributed import as_completed

    todo = sweep.tasks()
    flying: dict[Any, Task] = {}
    window = _window(client)
    finished = as_completed()

    def submit() -> None:
        while len(flying) < window:
            nxt = next(todo, None)
            if nxt is None:
                return
            fut = client.submit(task, nxt, key=f"sweep-{nxt.prop}-{nxt.spec}-{nxt.index}-{time.time_ns()}",
                                pure=False)
            flying[fut] = nxt
            finished.add(fut)

    submit()
    while flying:
        fut = next(finished)
        sent = flying.pop(fut, None)
        if sent is None:  # cancelled
            continue
        try:
            result = fut.result()
        except Exception as e:
            result = TaskResult(sent, 0, "error", f"the Dask task failed: {type(e).__name__}: {e}")
        fut.release()
        if sweep.record(result):
            pair = sweep.pairs[(sent.prop, sent.spec)]
            stale = [f for f, t in flying.items() if (t.prop, t.spec) == (sent.prop, sent.spec)
                     and not pair.wanted(t.index)]
            for f in stale:
                del flying[f]
            if stale:
                client.cancel(stale)
        progress.update()
        submit()
