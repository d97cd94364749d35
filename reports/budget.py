"""The memory budget of a run or an eval, and the bytes they would take, estimated before allocating.

``robocheck run`` checks a robot one chunk of its states at a time (:mod:`reports.chunks`, at
most :data:`reports.chunks.STATE_CHUNK` states) and keeps, while a chunk is checked, every
engine's values of every quantity on the chunk's states, the reference's, and one result row
per (engine model, row quantity, state); of a finished chunk it keeps the rows the report shows
and the digest of all its rows (:class:`reports.run.Done`). ``robocheck eval`` evaluates one
state. What cannot be computed within the budget is refused before anything
is allocated or written (:class:`MemoryBudgetExceeded`, exit code 2), with both figures and
the largest ``--n`` that would fit in the message.

**The budget** (:func:`memory_budget`): :data:`FRACTION` of the memory available when the
command starts (``MemAvailable`` of /proc/meminfo: free memory plus reclaimable caches; where
it is unknown, half of the physical memory), or the ``ROBOCHECK_MEMORY_BUDGET`` environment
variable (e.g. ``12GiB``, ``500MB``, a number of bytes), and never more than the room left
under the process's address-space limit (``ulimit -v``, ``RLIMIT_AS``) when one is set. The
results never depend on it: a run is either refused up front or computed in full.

**The estimate** (:func:`run_bytes`, :func:`eval_bytes`), in float64 values of one state for a
robot with n joints (:func:`floats_per_state`: fk 16, J 6n, M and C n^2, bias, g, tau, qdd
and static_torque n, T and U 1):

- values: (1 + E) x (the quantities asked, plus M, whose condition number scales the qdd
  tolerance) for the reference and the E engine models (engines x build modes), plus one
  transient copy of the largest quantity, a copy of M for cond(B) and the sampled state;
- the reference's workspace (:class:`refmodel.recursive.Workspace`, reused from chunk to chunk)
  and its temporaries: 270 n + 4 n^2 values per state of its chunk (:func:`refmodel.fast.chunk_size`
  states at most, ~7168 / n): some thirty (3, 3, n, N) arrays and a few (n, n, N) ones
  (measured: 15 MB for the Panda once every quantity ran; the formula gives 17 MB);
- :data:`ROW_BYTES` per result row while a chunk is checked and written; of the chunks done,
  :data:`KEPT_ROW_BYTES` per row kept for the report (every row of a robot's first chunk, at
  most :data:`reports.chunks.SHOWN_PER_CHUNK` of a later one) and :data:`DIGEST_CELL_BYTES` per
  cell (engine model x row quantity) of every chunk's digest;
- eval: the values of one state, the reference's workspace, and :data:`JSON_VALUE_BYTES` per
  value printed (the JSON text dominates: M of 5,000 joints is 25 million numbers);
- the engines' models: Pinocchio's ``Data`` holds n x n x n derivative tensors,
  :data:`PINOCCHIO_DATA_BYTES` n^3 bytes per copy, two copies per model and one more per
  thread of its parallel pool in a run (measured: 4.0 GiB for one model of n = 400).

**Disk** (:func:`check_disk`): a run writes every row, so what it needs on disk grows with N
while its memory does not: :data:`DISK_ROW_BYTES` per row (CSV parts and results.csv, ~90
bytes each per row measured; Parquet ~6 bytes per row of agreeing samples, more for varied
errors and messages), checked against the free space of the output folder's file system.

Measured against the peak resident memory of runs (Panda with N = 20,000 and 1 or 4 engine
models, 100-joint chains with N = 500 to 2,000) the estimate is 1.1x to 1.5x too high: a run
it admits fits.
"""

from __future__ import annotations

import os
import re
import resource
from collections.abc import Callable, Iterable
from pathlib import Path

from refmodel.errors import RobocheckError

#: Fraction of the available memory a run or eval may use (unless ROBOCHECK_MEMORY_BUDGET says otherwise).
FRACTION = 0.8
ENV = "ROBOCHECK_MEMORY_BUDGET"
#: Bytes per result row while its robot is checked: the rows' columns, their CSV text and copies.
ROW_BYTES = 550
#: Bytes per result row of a robot already done (its part in memory, the assembled table).
KEPT_ROW_BYTES = 200
#: Bytes per value eval prints: a Python float, its list slot and the indented JSON text with
#: the encoder's pieces (measured: 3.7 GiB for the 25 million values of M, n = 5,000).
JSON_VALUE_BYTES = 160
#: Bytes per n^3 of one Pinocchio ``Data`` (its second-order derivative tensors).
PINOCCHIO_DATA_BYTES = 36
#: Bytes of one cell of a part's digest (a dict of ten entries; measured ~800 B).
DIGEST_CELL_BYTES = 1000
GiB = 1 << 30
_UNITS = {"": 1, "b": 1, "k": 1e3, "kb": 1e3, "kib": 1 << 10, "m": 1e6, "mb": 1e6, "mib": 1 << 20,
          "g": 1e9, "gb": 1e9, "gib": 1 << 30, "t": 1e12, "tb": 1e12, "tib": 1 << 40}


#: Bytes on disk per result row by format: CSV parts plus results.csv, Parquet parts (upper bounds).
DISK_ROW_BYTES = {"csv": 220, "parquet": 30}


class MemoryBudgetExceeded(RobocheckError, ValueError):
    """What was asked would need more memory than the budget (exit code 2)."""


class DiskSpaceExceeded(RobocheckError, ValueError):
    """A run whose results would not fit on the output folder's disk (exit code 2)."""


def floats_per_state(n: int, quantity: str) -> int:
    """float64 values of ``quantity`` for one state of a robot with ``n`` joints."""
    return {"fk": 16, "J": 6 * n, "M": n * n, "C": n * n, "T": 1, "U": 1}.get(quantity, n)


def row_quantities(quantities: Iterable[str]) -> int:
    """Rows per state and engine model: fk gives two (position, rotation), the others one."""
    return sum(2 if q == "fk" else 1 for q in quantities)


def model_bytes(engine: str, n: int, *, batched: bool) -> int:
    """Memory of one engine model of a robot with ``n`` joints that grows faster than its
    values (only Pinocchio's: see the module docstring; the others' are small)."""
    if engine != "pinocchio":
        return 0
    copies = 2
    if batched:
        from adapters.pinocchio_ import NUM_THREADS

        copies += NUM_THREADS
    return PINOCCHIO_DATA_BYTES * n ** 3 * copies


def robot_run_bytes(n: int, n_states: int, quantities: Iterable[str], engines: Iterable[str],
                    builds: int) -> int:
    """Peak bytes of checking one chunk of a robot with ``n`` joints (the chunk of ``n_states``
    states at most :data:`reports.chunks.STATE_CHUNK`) against every engine of ``engines`` in
    ``builds`` build modes (see the module docstring)."""
    from reports.chunks import STATE_CHUNK

    quantities, engines = tuple(quantities), tuple(engines)
    n_states = min(n_states, STATE_CHUNK)
    models = len(engines) * builds
    asked = set(quantities) | {"M"}
    values = (1 + models) * sum(floats_per_state(n, q) for q in asked)
    transient = max(floats_per_state(n, q) for q in asked) + n * n + 4 * n + 6
    per_state = 8 * (values + transient) + ROW_BYTES * models * row_quantities(quantities)
    from refmodel.fast import chunk_size

    workspace = 8 * (270 * n + 4 * n * n) * min(n_states, chunk_size(n))
    return n_states * per_state + workspace + sum(model_bytes(e, n, batched=True) for e in engines) * builds


def kept_bytes(n_states: int, quantities: Iterable[str], models: int) -> int:
    """Bytes kept per robot: the rows the report shows and the digests of its chunks."""
    from reports.chunks import SHOWN_PER_CHUNK, STATE_CHUNK, n_chunks

    cells = models * row_quantities(quantities)
    chunks = n_chunks(n_states)
    shown = min(n_states, STATE_CHUNK) * cells + (chunks - 1) * SHOWN_PER_CHUNK
    return KEPT_ROW_BYTES * shown + DIGEST_CELL_BYTES * cells * chunks


def eval_bytes(n: int, quantities: Iterable[str], engine: str) -> int:
    """Peak bytes of evaluating ``quantities`` at one state of a robot with ``n`` joints: the
    values, the reference's workspace (2 n^2), for qdd the M of the singularity check and the
    solve's copies (3 n^2), and :data:`JSON_VALUE_BYTES` per value printed."""
    quantities = tuple(quantities)
    values = sum(floats_per_state(n, q) for q in set(quantities))
    work = 2 * n * n + (3 * n * n if "qdd" in quantities else 0)
    return 8 * (values + work) + JSON_VALUE_BYTES * values + model_bytes(engine, n, batched=False)


def parse_bytes(text: str) -> int:
    """``12GiB``, ``500 MB``, ``1e9``: a number of bytes (units k, M, G, T in powers of 1000,
    KiB, MiB, GiB, TiB in powers of 1024)."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*", text)
    if not m or m.group(2).lower() not in _UNITS or float(m.group(1)) <= 0:
        raise RobocheckError(f"{ENV}: expected a positive size such as 8GiB or 500MB, got {text!r}")
    return int(float(m.group(1)) * _UNITS[m.group(2).lower()])


def _physical_memory() -> int | None:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


def _available_memory() -> int | None:
    """MemAvailable of /proc/meminfo (bytes), None where it is absent."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _address_space_in_use() -> int:
    """The process's mapped address space (VmSize), 0 where /proc is absent."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def memory_budget() -> tuple[int, str]:
    """(bytes, what they are): the memory a run or eval may use (see the module docstring)."""
    text = os.environ.get(ENV)
    if text:
        budget, why = parse_bytes(text), f"{ENV}={text}"
    elif (available := _available_memory()) is not None:
        budget, why = int(FRACTION * available), f"{FRACTION:.0%} of the {gib(available)} of memory available"
    elif (total := _physical_memory()) is not None:
        budget, why = total // 2, f"half of the {gib(total)} of memory"
    else:
        budget, why = 8 * GiB, "8 GiB: the memory of this machine is unknown"
    limit = resource.getrlimit(resource.RLIMIT_AS)[0]
    if limit != resource.RLIM_INFINITY:
        room = max(0, limit - _address_space_in_use())
        if room < budget:
            budget, why = room, f"what is left of the address-space limit (ulimit -v) of {gib(limit)}"
    return budget, why


def gib(nbytes: float) -> str:
    """A size in GiB (MiB below 1 GiB), 3 significant digits."""
    return f"{nbytes / GiB:.3g} GiB" if nbytes >= GiB else f"{nbytes / (1 << 20):.3g} MiB"


def check_run(robots: list[tuple[str, int]], n_states: int, quantities: Iterable[str], engines: Iterable[str],
              builds: int, option: str = "--n") -> None:
    """Refuse a run whose estimate exceeds the budget. ``robots``: (name, joints) of each robot;
    ``option``: the option that gave ``n_states``, named in the message."""
    quantities, engines = tuple(quantities), tuple(engines)
    if not robots:
        return
    budget, why = memory_budget()
    models = len(engines) * builds
    kept = sum(kept_bytes(n_states, quantities, models) for _ in robots)
    peaks = [robot_run_bytes(n, n_states, quantities, engines, builds) for _, n in robots]
    worst = max(range(len(robots)), key=peaks.__getitem__)
    need = peaks[worst] + kept
    if need <= budget:
        return
    label, n = robots[worst]
    models_text = f"{models} engine model{'s' if models != 1 else ''}"
    times = f" x {models_text}" if models else ""
    fit = _largest_n(lambda k: robot_run_bytes(n, k, quantities, engines, builds)
                     + len(robots) * kept_bytes(k, quantities, models), budget, n_states)
    if fit:
        raise MemoryBudgetExceeded(
            f"{option}: {n_states} states of {label} ({n} joints){times} x {len(quantities)} quantities need "
            f"about {gib(need)} of memory, above the budget of {gib(budget)} ({why}); at most {option} {fit} fits")
    model = sum(model_bytes(e, n, batched=True) for e in engines) * builds
    share = f", of which {gib(model)} the engines' models (Pinocchio's grows as n^3)" if model > need / 2 else ""
    raise MemoryBudgetExceeded(
        f"{label}: robot: {n} joints are too many to check within the memory budget of {gib(budget)} ({why}): "
        f"even {option} 1 with {models_text} needs about {gib(robot_run_bytes(n, 1, quantities, engines, builds))}"
        f"{share}; use fewer engines or quantities, or a smaller robot")


def check_eval(label: str, n: int, quantities: Iterable[str], engine: str) -> None:
    """Refuse an eval whose estimate exceeds the budget."""
    quantities = tuple(quantities)
    budget, why = memory_budget()
    need = eval_bytes(n, quantities, engine)
    if need <= budget:
        return
    model = model_bytes(engine, n, batched=False)
    hint = (f"{engine}'s model alone takes {gib(model)} (it grows as n^3): use another --engine" if model > need / 2
            else "ask for fewer quantities (M and C hold n^2 values each)")
    raise MemoryBudgetExceeded(
        f"{label}: robot: {n} joints: {', '.join(quantities)} with engine {engine!r} need about {gib(need)} "
        f"of memory, above the budget of {gib(budget)} ({why}); {hint}")


def _largest_n(need: Callable[[int], int], budget: int, upper: int) -> int:
    """The largest k in [1, upper) with need(k) <= budget (0 if none); need is increasing in k."""
    lo, hi = 0, upper
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if need(mid) <= budget:
            lo = mid
        else:
            hi = mid
    return lo


def run_rows(n_robots: int, n_states: int, quantities: Iterable[str], models: int) -> int:
    """The rows a run writes (one per robot, engine model, row quantity and state)."""
    return n_robots * n_states * models * row_quantities(quantities)


def check_disk(out: Path, n_robots: int, n_states: int, quantities: Iterable[str], models: int,
               fmt: str = "csv") -> None:
    """Refuse a run whose rows would need more than the free space of ``out``'s file system."""
    import shutil

    quantities = tuple(quantities)
    at = next((p for p in (out, *out.parents) if p.exists()), Path("."))
    try:
        free = shutil.disk_usage(at).free
    except OSError:  # unknown: the run finds out
        return
    per_row = DISK_ROW_BYTES[fmt]
    need = per_row * run_rows(n_robots, n_states, quantities, models)
    if need <= free:
        return
    fit = free // max(1, per_row * run_rows(n_robots, 1, quantities, models))
    hint = " (--format parquet takes about a seventh of the space)" if fmt == "csv" else ""
    raise DiskSpaceExceeded(f"--n: {n_states} states x {n_robots} robot{'s' if n_robots != 1 else ''} x {models} "
                            f"engine model{'s' if models != 1 else ''} would write about {gib(need)} of results "
                            f"({fmt}), more than the {gib(free)} free on {at}; at most --n {fit} fits{hint}")
