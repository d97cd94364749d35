"""``python -m reports.bench.cluster``: ``robocheck run`` on a local Dask cluster against one
process, measured side by side in one run, and the per-task overhead of the cluster.

- **end to end**: the same run (``--robots``, every installed engine in both build modes,
  ``--n`` states per robot) as a fresh ``robocheck run`` in one process, with ``--workers 1``
  and with ``--workers 2`` (wall time of the whole command, cluster start-up included; the
  minimum of ``--repeat`` runs, the kinds interleaved); the speed-up is single / 2 workers, and
  the result files are compared byte for byte. The default is the issue's run, the Panda
  against every engine, at 4,000 states (4 tasks of 1,000, :mod:`reports.chunks`) instead of
  1e5: the Panda costs ~0.12 s per state against the 14 engine models, so 1e5 states would take
  over three hours in one process; the throughput is states per second either way, and with
  more tasks per worker the balance between the workers can only improve;
- **per-task overhead**: the round trip of a task doing nothing on a 2-worker cluster (the
  median of 200, submitted one at a time) and the throughput of 400 no-op tasks at once;
- **projection** (stated as such): a cross-check of 1e7 states on a 64-core cluster, from the
  measured single-process cost per robot state and the per-task overhead, with tasks of one
  chunk of 1,000 states each.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_ROBOTS = "panda"


def _run_once(robots: str, n: int, out: Path, workers: int | None) -> float:
    argv = [sys.executable, "-m", "reports.cli", "run", "--robots", robots, "--n", str(n), "--out", str(out)]
    if workers is not None:
        argv += ["--workers", str(workers)]
    t0 = time.perf_counter()
    r = subprocess.run(argv, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode not in (0, 1):
        raise RuntimeError(f"robocheck run failed ({r.returncode}): {r.stderr[-500:]}")
    return dt


def end_to_end(robots: str, n: int, repeat: int) -> dict[str, float]:
    """Wall times of the same run in one process and on 1 and 2 local workers."""
    kinds: dict[str, int | None] = {"single": None, "workers1": 1, "workers2": 2}
    times: dict[str, list[float]] = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(repeat):
            for k, w in kinds.items():
                times[k].append(_run_once(robots, n, Path(tmp) / f"{k}-{r}", w))
        same = all((Path(tmp) / f"{k}-0" / "results.csv").read_bytes()
                   == (Path(tmp) / "single-0" / "results.csv").read_bytes() for k in kinds)
    best = {k: min(v) for k, v in times.items()}
    return {**{f"{k}_s": v for k, v in best.items()}, "speedup_2_workers": best["single"] / best["workers2"],
            "identical": float(same)}


def _nothing(x: int) -> int:
    return x


def _timed_part(robot: str, n: int, engines: tuple[str, ...] | None) -> float:
    """Seconds of one part's work (robot, first chunk of ``n`` states) measured where it runs."""
    from reports.run import check_robot_part, settings_from

    settings = settings_from([robot], list(engines) if engines else None, n, 0, None, 1e-8, "armature", "both")
    t0 = time.perf_counter()
    check_robot_part(robot, settings, robot, 0)
    return time.perf_counter() - t0


def inside_a_worker(robot: str, n: int, repeat: int = 3) -> dict[str, float]:
    """One part's work timed inside the task, in this process and on a 1-worker local cluster
    (each warmed up once, then the minimum of ``repeat``): what a worker costs per task beyond
    its start-up and the transfers."""
    from distributed import Client, LocalCluster

    from reports.allocator import keep_freed_memory

    keep_freed_memory()
    _timed_part(robot, 50, None)  # imports and engine warm-up
    here = min(_timed_part(robot, n, None) for _ in range(repeat))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=50) as cluster, Client(cluster) as client:
        from reports.distributed import _worker_setup

        client.register_worker_callbacks(_worker_setup)
        client.submit(_timed_part, robot, 50, None, pure=False).result()
        there = min(client.submit(_timed_part, robot, n, None, pure=False).result() for _ in range(repeat))
    return {"process_s": here, "worker_s": there}


def task_overhead() -> dict[str, float]:
    """Round trip of one no-op task, and no-op task throughput, on a 2-worker local cluster."""
    from distributed import Client, LocalCluster, wait

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=50) as cluster, Client(cluster) as client:
        client.submit(_nothing, -1).result()
        trips = []
        for i in range(200):
            t0 = time.perf_counter()
            client.submit(_nothing, i, pure=False).result()
            trips.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        futures = [client.submit(_nothing, i, pure=False) for i in range(400)]
        wait(futures)
        burst = (time.perf_counter() - t0) / 400
    return {"round_trip_ms": 1e3 * statistics.median(trips), "burst_ms_per_task": 1e3 * burst}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m reports.bench.cluster", description=__doc__.splitlines()[0])
    p.add_argument("--robots", default=DEFAULT_ROBOTS)
    p.add_argument("--n", type=int, default=4000, help="states per robot (default 4000: 4 tasks)")
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--inside", action="store_true",
                   help="only time one part's work inside a task: in this process and on a 1-worker cluster")
    args = p.parse_args(argv)
    if args.inside:
        robot = args.robots.split(",")[0]
        t = inside_a_worker(robot, min(args.n, 1000))
        print(f"one part ({robot}, {min(args.n, 1000)} states, every engine, both builds), timed inside the task, "
              f"min of 3: this process {t['process_s']:.1f} s, a Dask worker {t['worker_s']:.1f} s "
              f"({t['worker_s'] / t['process_s']:.2f}x)")
        return 0
    n_robots = len(args.robots.split(","))
    e2e = end_to_end(args.robots, args.n, args.repeat)
    over = task_overhead()
    print(f"robocheck run, {n_robots} robots x every installed engine (built and native) x {args.n} states, "
          f"wall time, min of {args.repeat}:")
    print(f"  one process     {e2e['single_s']:7.1f} s")
    print(f"  --workers 1     {e2e['workers1_s']:7.1f} s")
    print(f"  --workers 2     {e2e['workers2_s']:7.1f} s   speed-up {e2e['speedup_2_workers']:.2f}x "
          f"(target >= 1.7x: {'met' if e2e['speedup_2_workers'] >= 1.7 else 'NOT met'}); "
          f"results.csv identical: {'yes' if e2e['identical'] else 'NO'}")
    print(f"per-task overhead (2 local workers): round trip {over['round_trip_ms']:.2f} ms, "
          f"{over['burst_ms_per_task']:.2f} ms per task in a burst of 400")
    from reports.chunks import STATE_CHUNK

    per_state = e2e["single_s"] / (n_robots * args.n)
    tasks = 1e7 / STATE_CHUNK
    t64 = 1e7 * per_state / 64 + tasks * over["burst_ms_per_task"] / 1e3 / 64
    print(f"projection (not measured): 1e7 robot states at {1e3 * per_state:.2f} ms per state (this run, one "
          f"process) in {tasks:.0f} tasks of {STATE_CHUNK} states on 64 cores: about {t64 / 3600:.1f} h "
          f"({tasks * over['burst_ms_per_task'] / 1e3 / 64:.1f} s of it task overhead)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
