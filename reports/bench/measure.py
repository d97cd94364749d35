"""How the bench measures: the best wall time of repeated calls, and a module run in a fresh interpreter."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path


def best_time(fn: Callable[[], object], repeat: int, budget: float = 3.0) -> float:
    """Minimum wall time (s) of ``fn()`` over ``repeat`` runs (stops early past ``budget`` s)."""
    times: list[float] = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        if sum(times) > budget:
            break
    return min(times)


def run_fresh(module: str, *args: str) -> tuple[str, str | None]:
    """``python -m module args...`` in a fresh interpreter at the project root: (its stdout,
    None), or ("", the last line of its error)."""
    root = Path(__file__).resolve().parents[2]
    r = subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, cwd=root,
                       env={**os.environ, "PYTHONPATH": str(root)}, timeout=1800)
    if r.returncode != 0:
        return "", r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"exit {r.returncode}"
    return r.stdout, None
