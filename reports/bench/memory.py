"""Peak resident memory of the batched reference, and of the whole cross-check, on N Panda states.

Each is measured in a fresh interpreter, ``python -m reports.bench.memory N WHAT`` with
WHAT = ``reference`` (refmodel.fast's fk, J, M, C, g, bias, tau on the batch) or
``crosscheck`` (:func:`reports.crosscheck.crosscheck_robot` with every available engine,
no files), which prints two numbers in KiB: the resident memory once the states are
sampled and the peak (VmHWM: the peak of the process's own memory map; ``ru_maxrss``,
the fall-back where /proc is absent, would include the parent's peak, which Linux
carries across fork and exec).
"""

from __future__ import annotations

import resource
import sys
from typing import Any

from reports.bench.measure import run_fresh

WHAT = ("reference", "crosscheck")


def rss(field: str) -> int:
    """A memory figure of this process in KiB (``VmRSS``, ``VmHWM`` of /proc/self/status;
    else the peak ``ru_maxrss``)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass  # no /proc here: the peak from getrusage instead
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def probe(n: int, what: str) -> tuple[int, int]:
    """(resident memory with the states sampled, peak after evaluating ``what``), KiB."""
    from cases.catalog import resolve_robot
    from refmodel.sampling import sample_states
    from reports.allocator import keep_freed_memory

    keep_freed_memory()
    robot = resolve_robot("panda")
    s = sample_states(robot, n, 0)
    base = rss("VmRSS")
    if what == "reference":
        from refmodel import fast
        from refmodel.lagrange import RotorModel

        rm: RotorModel = "armature"
        out: Any = [fast.fk(robot, s.q), fast.jacobian(robot, s.q), fast.inertia_matrix(robot, s.q, rm),
                    fast.coriolis_matrix(robot, s.q, s.qd, rm), fast.gravity(robot, s.q),
                    fast.bias(robot, s.q, s.qd, rm), fast.inverse_dynamics(robot, s.q, s.qd, s.qdd, rotor_model=rm)]
    else:
        from adapters.registry import REFERENCE, available_engines, make_engine
        from reports.crosscheck import crosscheck_robot

        engines = {e: make_engine(e, robot, "armature", batched=True) for e in available_engines() if e != REFERENCE}
        out = crosscheck_robot(robot, "panda", engines, s, seed=0, rotor_model="armature")
    peak = rss("VmHWM")
    del out
    return base, peak


def memory_section(cfg: dict[str, Any]) -> dict[str, Any]:
    """Peak resident memory (MiB; VmHWM of a fresh process, else ru_maxrss) with N states on the Panda."""
    out: dict[str, Any] = {"n": cfg["n_memory"]}  # figures, and f"{what}_error" messages
    for what in WHAT:
        stdout, error = run_fresh("reports.bench.memory", str(cfg["n_memory"]), what)
        if error is not None:
            out[f"{what}_error"] = error
            continue
        base, peak = (int(x) for x in stdout.split()[-2:])
        out[f"{what}_base_MiB"], out[f"{what}_peak_MiB"] = base / 1024, peak / 1024  # ru_maxrss is in KiB
    return out


if __name__ == "__main__":
    print(*probe(int(sys.argv[1]), sys.argv[2]))
