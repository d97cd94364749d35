"""``python -m reports.bench.large_run``: the peak memory of the client of a run of a million
states, in one process and on a local Dask cluster, measured side by side in one run.

The run (``--n`` states of ``--robot`` against ``--engines``, ``--format parquet``) is a fresh
``robocheck run`` in a child interpreter that reports, when the run is done, its own peak
resident memory (``VmHWM`` of /proc/self/status: the client process only, not its Dask workers,
which are separate processes). The states are checked one chunk at a time
(:mod:`reports.chunks`) and each chunk is written as its part when done, so the client holds
the digests of the parts (a few cells each) and the rows the report shows, never all rows:
its peak should not grow with N. Printed: wall time, peak client memory against the target
(< 1 GiB), rows written, and whether the summary's cells are the same in both runs.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_BYTES = 1 << 30


def _child(argv: list[str]) -> int:
    """Run ``robocheck`` with ``argv`` in this process, then print the peak resident memory."""
    from reports.cli import main

    rc = main(argv)
    with open("/proc/self/status") as fh:
        hwm = next(int(line.split()[1]) * 1024 for line in fh if line.startswith("VmHWM:"))
    print(f"VmHWM {hwm}", file=sys.stderr)
    return rc


def measure(robot: str, engines: str, n: int, out: Path, workers: int | None) -> dict[str, float]:
    """Wall time and peak client memory of one run."""
    argv = ["run", robot, "--engines", engines, "--build", "built", "--n", str(n), "--format", "parquet",
            "--out", str(out)]
    if workers is not None:
        argv += ["--workers", str(workers)]
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "reports.bench.large_run", "--child", *argv],
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode not in (0, 1):
        raise RuntimeError(f"robocheck run failed ({r.returncode}): {r.stderr[-800:]}")
    hwm = next(int(line.split()[1]) for line in r.stderr.splitlines() if line.startswith("VmHWM "))
    return {"wall_s": wall, "peak_bytes": float(hwm)}


def main(argv: list[str] | None = None) -> int:
    from reports.chunks import n_chunks

    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        return _child(argv[1:])
    p = argparse.ArgumentParser(prog="python -m reports.bench.large_run", description=__doc__.splitlines()[0])
    p.add_argument("--robot", default="panda")
    p.add_argument("--engines", default="pinocchio")
    p.add_argument("--n", type=int, default=1_000_000, help="states (default 1,000,000)")
    p.add_argument("--workers", type=int, default=2, help="workers of the cluster run (default 2)")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        one = measure(args.robot, args.engines, args.n, Path(tmp) / "one", None)
        many = measure(args.robot, args.engines, args.n, Path(tmp) / "many", args.workers)
        a, b = (json.loads((Path(tmp) / k / "summary.json").read_text()) for k in ("one", "many"))
        parquet = sum(f.stat().st_size for f in (Path(tmp) / "one" / "results.parquet").iterdir())
    same = a["cells"] == b["cells"]
    print(f"robocheck run {args.robot} --engines {args.engines} --build built --n {args.n} --format parquet: "
          f"{a['rows']} rows in {n_chunks(args.n)} parts, {parquet / 2**20:.0f} MiB of Parquet")
    for label, m in (("one process", one), (f"--workers {args.workers}", many)):
        ok = "met" if m["peak_bytes"] < TARGET_BYTES else "NOT met"
        print(f"  {label:<12} wall {m['wall_s']:7.1f} s   peak client memory {m['peak_bytes'] / 2**20:6.0f} MiB "
              f"(target < 1 GiB: {ok})")
    print(f"  summary cells identical: {'yes' if same else 'NO'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
