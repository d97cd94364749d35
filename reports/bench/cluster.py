"""``python -m reports.bench.cluster``: ``robocheck run`` on a local Dask cluster against one
process, measured side by side in one run, and the per-task overhead of the cluster.

- **end to end**: the same run (``--robots``, every installed engine, ``--n`` states per robot)
  as a fresh ``robocheck run`` in one process, with ``--workers 1`` and with ``--workers 2``
  (wall time of the whole command, cluster start-up included; the minimum of ``--repeat``
  runs, the kinds interleaved); the speed-up is single / 2 workers, and the result files are
  compared byte for byte;
- **per-task overhead**: the round trip of a task doing nothing on a 2-worker cluster (the
  median of 200, submitted one at a time) and the throughput of 400 no-op tasks at once;
- **projection** (stated as such): a cross-check of 1e7 states on a 64-core cluster, from the
  measured single-process cost per robot state and the per-task overhead, with tasks of one
  robot of ``--n`` states each.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DEFAULT_ROBOTS = "planar_2r,planar_3r,scara,puma560,stanford_arm,anthropomorphic_arm_wrist,panda,ur5,kinova,xarm7"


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
    p.add_argument("--n", type=int, default=300, help="states per robot (default 300)")
    p.add_argument("--repeat", type=int, default=2)
    args = p.parse_args(argv)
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
    per_state = e2e["single_s"] / (n_robots * args.n)
    tasks = 1e7 / args.n
    t64 = 1e7 * per_state / 64 + tasks * over["burst_ms_per_task"] / 1e3 / 64
    print(f"projection (not measured): 1e7 robot states at {1e3 * per_state:.2f} ms per state (this run, one "
          f"process) in {tasks:.0f} tasks of {args.n} states on 64 cores: about {t64 / 60:.0f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
