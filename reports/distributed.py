"""``robocheck run --workers N`` / ``--scheduler ADDRESS``: the robots of a run checked on a
Dask cluster (Dask distributed, not a home-made scheduler).

A task is one part of the run: a robot and a chunk of its states (:mod:`reports.chunks`). Its
settings, the robot spec and the chunk number are sent (never states: the worker draws them
from the run's seed, as a single process does), and it returns the chunk's rows and notes
(``reports.run.check_robot_part``); the client keeps the rows' digest (the worst errors and
counts per cell, :func:`reports.summary.digest`). The client writes each part
(:mod:`reports.parts`) as soon as its task finishes, so parts stay the unit of
``--resume``: a client killed mid-run keeps every part it wrote, and a resumed run (on a
cluster or not) submits only the missing parts. A run of one robot and many states is thus
spread over the cluster as well as a run of many robots. A worker killed mid-task loses nothing: the
scheduler reschedules its tasks on the other workers (a task that kills
:data:`ALLOWED_FAILURES` workers is reported as an error row of its part).

The results are byte-identical to a single-process run of the same settings: every part's
rows depend only on the settings, the robot and the chunk, the parts are written by the same
code, and the result files are assembled from them in the run's order.

``--workers N`` starts a local cluster of N worker processes with one thread each (the
numerics are vectorised; a second thread would only compete for the core); each worker sets
the allocator of the batched numerics as ``robocheck run`` does (:mod:`reports.allocator`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

from refmodel.errors import RobocheckError

if TYPE_CHECKING:
    from distributed import Client

#: How often the scheduler may lose a robot's task with the worker running it before giving up.
ALLOWED_FAILURES = 3
MAX_WORKERS = 256


class ClusterError(RobocheckError, ValueError):
    """--workers / --scheduler that cannot give a cluster (exit code 2, nothing written)."""


def check_cluster_options(workers: int | None, scheduler: str | None) -> None:
    """Refuse bad cluster options before anything is written."""
    if workers is not None and scheduler is not None:
        raise ClusterError("--workers and --scheduler: give one (a local cluster of N processes, or an existing one)")
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise ClusterError(f"--workers: expected 1..{MAX_WORKERS} worker processes, got {workers}")
    if scheduler is not None and not scheduler.strip():
        raise ClusterError("--scheduler: empty address (e.g. tcp://10.0.0.5:8786)")
    if workers is not None or scheduler is not None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ClusterError("--workers/--scheduler need Dask distributed: pip install 'dask[distributed]'") \
                from None


def _worker_setup() -> bool:
    from reports.allocator import keep_freed_memory

    return keep_freed_memory()


@contextmanager
def cluster_client(workers: int | None, scheduler: str | None) -> Iterator[Client]:
    """A client of a local cluster of ``workers`` processes, or of the cluster at ``scheduler``."""
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                          "distributed.worker.daemon": False}):
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError) as e:
                raise ClusterError(f"--scheduler: cannot connect to {scheduler!r}: {e}") from None
            cluster = None
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=40)
            client = Client(cluster)
        try:
            client.register_worker_callbacks(_worker_setup)
            yield client
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def check_parts_on(client: Client, todo: Sequence[tuple[str, tuple[Any, ...]]], task: Callable[..., Any],
                   done: Callable[[str, Any], None], failed: Callable[[str, str], Any]) -> None:
    """Submit ``task(*args)`` for every (name, args) of ``todo`` and call ``done(name, result)``
    in the client as each finishes (in completion order). A task whose workers kept dying
    (Dask's KilledWorker) gives ``failed(name, why)`` for that part instead."""
    from distributed import as_completed

    stamp = time.time_ns()
    futures = {client.submit(task, *args, key=f"part-{name}-{stamp}", pure=False): name for name, args in todo}
    for fut in as_completed(list(futures)):
        name = futures[fut]
        try:
            result = fut.result()
        except Exception as e:  # KilledWorker, a lost scheduler connection: the part's error row
            result = failed(name, f"the Dask task failed: {type(e).__name__}: {e}")
        done(name, result)
        fut.release()
