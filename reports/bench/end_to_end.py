"""The end-to-end ``robocheck run`` on the Panda against the bare engine calls it makes, on the same states.

Both sides are timed in one fresh interpreter, as ``robocheck run`` runs (in-process, the
heap and the objects the earlier sections leave behind slowed the report by up to 0.1 s):
:func:`end_to_end_section` starts ``python -m reports.bench.end_to_end CONFIG_JSON``, which
prints the figures of :func:`run_section` as one JSON line.

The bare side is every :func:`reports.crosscheck.engine_values` call of the run (each
quantity of each engine, the reference included) timed alone; the run side is the
cross-check (:func:`reports.run.check_one_robot`), the run without and with the HTML report.
Both after a warm-up (engines built, templates compiled), the minimum of at least 5
repetitions when N >= 1000, the run's kinds interleaved. The heavy imports are in
:func:`run_section`: the bench's own process, which starts the fresh one, does not need them.
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

from reports.bench.measure import best_time, run_fresh


def run_section(cfg: dict[str, Any]) -> dict[str, float]:
    """The end-to-end run on the Panda and the bare engine calls it makes, on the same states."""
    from adapters.refmodel_ import RefmodelEngine
    from adapters.registry import make_engine
    from cases.catalog import resolve_robot
    from refmodel.lagrange import RotorModel
    from refmodel.sampling import sample_states
    from reports.crosscheck import ALL_QUANTITIES, engine_values
    from reports.run import check_one_robot, run, settings_from

    n, seed = cfg["n_run"], 0
    settings = settings_from(["panda"], None, n, seed, None, 1e-8, "armature")
    robot = resolve_robot("panda")
    states = sample_states(robot, n, seed)
    # settings_from accepts only "armature" and "full"
    engines: dict[str, Any] = {"refmodel": RefmodelEngine(robot, cast(RotorModel, settings.rotor_model))}
    engines.update({e: make_engine(e, robot, settings.rotor_model, batched=True) for e in settings.engines})
    for e in engines.values():  # warm-up
        for q in ALL_QUANTITIES:
            engine_values(e, q, sample_states(robot, 2, seed))

    # both sides: the minimum over the same number of repetitions (at least 5: a run is ~1 s and noisy)
    repeat = max(cfg["repeat"], 5) if cfg["n_run"] >= 1000 else cfg["repeat"]

    def bare_time(e: Any, q: str) -> float:
        return best_time(lambda: engine_values(e, q, states), repeat)

    bare = {name: sum(bare_time(e, q) for q in ALL_QUANTITIES) for name, e in engines.items()}
    with tempfile.TemporaryDirectory() as tmp:
        # warm-up as for the engines above: the report's templates compiled once per process
        _quiet(lambda: run(settings_from(["panda"], None, 2, seed, None, 1e-8, "armature"), Path(tmp) / "w"))
        # interleaved, the minimum of each: a stall (page-cache writeback of the ~45 MB a run
        # writes) then hits one repetition, not all repetitions of one kind
        times: dict[str, list[float]] = {"check": [], "files": [], "run": []}
        for _ in range(max(1, repeat)):
            times["check"].append(best_time(lambda: check_one_robot("panda", settings), 1))
            times["files"].append(best_time(lambda: _quiet(lambda: run(settings, Path(tmp) / "a", html=False)), 1))
            times["run"].append(best_time(lambda: _quiet(lambda: run(settings, Path(tmp) / "b", html=True)), 1))
        t_check, t_files, t_run = (min(times[k]) for k in ("check", "files", "run"))
    total = sum(bare.values())
    return {"n": n, "engines": len(engines), "run_s": t_run, "run_no_html_s": t_files, "crosscheck_s": t_check,
            "bare_s": total, **{f"bare_{k}_s": v for k, v in bare.items()},
            "throughput": n / t_run, "overhead": t_run / total, "overhead_no_html": t_files / total}


def end_to_end_section(cfg: dict[str, Any]) -> dict[str, float]:
    """:func:`run_section` in a fresh interpreter."""
    out, error = run_fresh("reports.bench.end_to_end", json.dumps(cfg))
    if error is not None:
        raise RuntimeError(f"end-to-end section failed: {error}")
    return cast(dict[str, float], json.loads(out.strip().splitlines()[-1]))


def _quiet(fn: Callable[[], object]) -> object:
    """Run ``fn`` with the run's progress lines (stderr) silenced."""
    with contextlib.redirect_stderr(io.StringIO()):
        return fn()


if __name__ == "__main__":
    print(json.dumps(run_section(json.loads(sys.argv[1]))))
