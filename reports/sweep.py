"""``robocheck sweep``: the property suite at scale, in this process or on a Dask cluster.

    robocheck sweep --engine E [--engine E2 | E1,E2] --robots N [--properties P1,P2]
        [--workers W | --scheduler ADDRESS] [--seed S] [--out DIR] [--build built|native]
        [--per-task K] [--quiet]

Every property of :data:`cases.properties.harness.PROPERTIES` (or those of --properties) is
checked on N Hypothesis robots per engine, in tasks of K robots drawn from seeds
(:mod:`reports.sweep_tasks`), scheduled by :mod:`reports.sweep_schedule`; a failure is
replayed and shrunk in this process and its counterexample files written into
DIR/counterexamples; DIR gets sweep.json and sweep.csv (:mod:`reports.sweep_output`). The
table of robots tried per property and engine and the failures with their reproducing
commands are printed at the end; progress goes to stderr. Exit 0: every property held on
every robot (or was skipped); 1: a property failed (or a task could not run); 2: bad input,
one line, nothing written. docs/properties.md, "Sweeps at scale", tells how a sweep is
split and why it is reproducible.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path
from typing import Any

from refmodel.errors import RobocheckError

HELP = "the property suite at scale: N Hypothesis robots per property and engine, optionally on Dask"
#: Robots per task by default: ~1 s of work on the development machine (about 10 ms a robot),
#: against a Dask overhead of 2 to 10 ms a task.
DEFAULT_PER_TASK = 100
MAX_ROBOTS = 10**12
MAX_SEED = 2**32 - 1


class SweepUsageError(RobocheckError, ValueError):
    """A bad option of ``robocheck sweep`` (exit 2, nothing written)."""


def _count(text: str) -> int:
    """A positive count, written as an integer or as 1e6."""
    try:
        value = float(text) if any(c in text for c in ".eE") else int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value != int(value) or abs(value) > MAX_ROBOTS:
        raise argparse.ArgumentTypeError(f"expected a whole number up to {MAX_ROBOTS:.0e}, got {text!r}")
    return int(value)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``robocheck sweep`` on its own parser."""
    parser.add_argument("--engine", action="append", required=True, metavar="SPEC",
                        help="engine to check: built-in name or module:attribute (repeatable or comma-separated)")
    parser.add_argument("--robots", type=_count, required=True, metavar="N",
                        help="robots per property and engine (e.g. 10000 or 1e6)")
    parser.add_argument("--properties", metavar="P1,P2", help="comma-separated properties (default: all)")
    parser.add_argument("--workers", type=int, metavar="W", help="run the tasks on a local Dask cluster of W processes")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="run the tasks on an existing Dask cluster")
    parser.add_argument("--seed", type=int, default=0, help=f"sweep seed, 0 to {MAX_SEED} (default 0)")
    parser.add_argument("--out", default="robocheck-sweep", help="output folder (default ./robocheck-sweep)")
    parser.add_argument("--build", default="built", choices=("built", "native"),
                        help="engine models built by the adapters from DH robots (default), or read by each "
                             "engine's importer from generated URDF files")
    parser.add_argument("--per-task", type=_count, metavar="K",
                        help=f"robots per task (default {DEFAULT_PER_TASK}, at most N)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _engines(options: list[str]) -> list[str]:
    from adapters.registry import engine_factory

    specs = [s.strip() for opt in options for s in opt.split(",")]
    if not all(specs):
        raise SweepUsageError("--engine: empty engine name")
    specs = list(dict.fromkeys(specs))
    for spec in specs:
        engine_factory(spec)  # an unknown or unimportable engine: its one-line RobocheckError
    return specs


def _properties(text: str | None) -> list[str]:
    from cases.properties.harness import PROPERTIES

    if text is None:
        return list(PROPERTIES)
    names = [s.strip() for s in text.split(",")]
    if not all(names):
        raise SweepUsageError("--properties: empty property name")
    unknown = [n for n in names if n not in PROPERTIES]
    if unknown:
        raise SweepUsageError(f"--properties: unknown property {unknown[0]!r} (known: {', '.join(PROPERTIES)})")
    return list(dict.fromkeys(names))


def check_options(args: argparse.Namespace) -> dict[str, Any]:
    """The sweep's settings from the parsed options; a bad one raises a one-line RobocheckError
    before anything is written or started."""
    from reports.distributed import check_cluster_options
    from reports.sweep_output import check_out

    if args.robots < 1:
        raise SweepUsageError(f"--robots: expected at least 1 robot per property and engine, got {args.robots}")
    if args.per_task is not None and args.per_task < 1:
        raise SweepUsageError(f"--per-task: expected at least 1 robot per task, got {args.per_task}")
    if not 0 <= args.seed <= MAX_SEED:
        raise SweepUsageError(f"--seed: expected 0 to {MAX_SEED}, got {args.seed}")
    engines = _engines(args.engine)
    props = _properties(args.properties)
    check_cluster_options(args.workers, args.scheduler)
    check_out(Path(args.out))
    per_task = min(args.per_task or DEFAULT_PER_TASK, args.robots)
    return {"engines": engines, "properties": props, "robots": args.robots, "per_task": per_task,
            "seed": args.seed, "build": args.build, "workers": args.workers, "scheduler": args.scheduler}


def _version(name: str) -> str | None:
    from importlib import metadata

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def versions(engines: list[str]) -> dict[str, Any]:
    """What the robots and the results depend on: Python, Hypothesis, numpy, robocheck, the engines."""
    from adapters.registry import BUILTIN

    out: dict[str, Any] = {"python": platform.python_version(),
                           **{p: _version(p) for p in ("robocheck", "hypothesis", "numpy", "distributed")}}
    out["engines"] = {e: _version({"pinocchio": "pin"}.get(e, BUILTIN[e][3] or "robocheck")) if e in BUILTIN
                      else None for e in engines}
    return out


def _replay_failures(sweep: Any, folder: Path, quiet: bool) -> dict[tuple[str, str], Any]:
    from reports.sweep_tasks import replay

    replays = {}
    for key, pair in sweep.pairs.items():
        bad = pair.results.get(pair.first_bad) if pair.first_bad is not None else None
        if bad is not None and bad.outcome == "failed":
            if not quiet:
                print(f"robocheck sweep: replaying {pair.prop} on {pair.spec} (task {bad.task.index}) in the client "
                      "to shrink it", file=sys.stderr, flush=True)
            replays[key] = replay(bad.task, folder)
    return replays


def _result(pair: Any, replay: Any) -> dict[str, Any]:
    counted = pair.counted()
    bad = pair.results.get(pair.first_bad) if pair.first_bad is not None else None
    entry: dict[str, Any] = {
        "property": pair.prop, "engine": pair.spec, "robots": sum(r.robots for r in counted),
        "outcome": bad.outcome if bad else "passed", "message": bad.message if bad else "",
        "tasks": len(counted), "tasks_total": pair.n_tasks,
        "seconds": round(sum(r.seconds for r in counted), 3), "failing_task": None, "counterexample": None}
    if bad is not None:
        entry["failing_task"] = {"index": bad.task.index, "seed": bad.task.seed, "robots": bad.task.robots,
                                 "robots_to_failure": bad.robots}
    if replay is not None and bad is not None:
        entry["replay"] = {"reproduced": replay.reproduced, "seconds": replay.seconds,
                           "first_failure_at": replay.first_failure_at}
        if replay.reproduced:
            entry["message"] = replay.message
            if replay.first_failure_at != bad.robots:
                entry["message"] += (f"\n(note: the replay first failed at example {replay.first_failure_at}, "
                                     f"the task at {bad.robots}: generation differed)")
        else:
            entry["message"] += "\n(not reproduced by the replay in the client: does the engine give the same " \
                                "results twice?)"
        if replay.files:
            entry["counterexample"] = {"files": replay.files, "commands": replay.commands}
    return entry


def run_sweep(settings: dict[str, Any], quiet: bool = False) -> dict[str, Any]:
    """Run the sweep of ``settings`` (:func:`check_options`), write its folder, return sweep.json's data."""
    from reports import sweep_output
    from reports.sweep_schedule import Progress, Sweep, run_here, run_on_cluster

    out = Path(settings["out"])
    sweep = Sweep(settings["properties"], settings["engines"], settings["robots"], settings["per_task"],
                  settings["seed"], settings["build"])
    progress = Progress(sweep, quiet)
    t0 = time.perf_counter()
    if settings["workers"] is None and settings["scheduler"] is None:
        run_here(sweep, progress)
    else:
        from reports.distributed import cluster_client
        from reports.sweep_tasks import check_engines

        with cluster_client(settings["workers"], settings["scheduler"]) as client:
            bad = sorted({b for found in client.run(check_engines, settings["engines"]).values() for b in found})
            if bad:
                raise SweepUsageError(f"--engine: cannot be imported on a worker: {bad[0]}")
            run_on_cluster(client, sweep, progress)
    progress.update(final=True)
    tasks_s = time.perf_counter() - t0
    folder = sweep_output.clear(out)
    replays = _replay_failures(sweep, folder, quiet)
    results = [_result(pair, replays.get(key)) for key, pair in sweep.pairs.items()]
    failed = any(r["outcome"] in ("failed", "error") for r in results)
    summary = {"settings": {k: v for k, v in settings.items() if k != "out"}, "versions": versions(settings["engines"]),
               "results": results, "tasks_seconds": round(tasks_s, 3),
               "wall_seconds": round(time.perf_counter() - t0, 3), "exit_code": 1 if failed else 0}
    sweep_output.write(out, summary)
    return summary


def print_summary(summary: dict[str, Any], out: Path) -> None:
    """The table of robots tried, then each failure with its message and commands."""
    from reports.sweep_output import table

    s = summary["settings"]
    results = summary["results"]
    where = (f"{s['workers']} local workers" if s["workers"] else f"cluster {s['scheduler']}" if s["scheduler"]
             else "in this process")
    total = sum(r["robots"] for r in results)
    bad = [r for r in results if r["outcome"] in ("failed", "error")]
    skipped = sum(r["outcome"] == "skipped" for r in results)
    verdict = "all hold" if not bad else f"{len(bad)} failed"
    n_props, n_engines = len(s["properties"]), len(s["engines"])
    print(f"robocheck sweep: {n_props} propert{'y' if n_props == 1 else 'ies'} x {n_engines} "
          f"engine{'' if n_engines == 1 else 's'}, {s['robots']} robots "
          f"each in tasks of {s['per_task']} (seed {s['seed']}, build {s['build']}, {where}): {total} robots tried "
          f"in {summary['wall_seconds']:.1f} s: {verdict}" + (f", {skipped} skipped" if skipped else ""))
    for line in table(summary):
        print(line)
    for r in bad:
        task = r["failing_task"] or {}
        print(f"\n{r['outcome'].upper()} {r['property']} on {r['engine']} after {r['robots']} robots "
              f"(task {task.get('index')}, seed {task.get('seed')}):")
        print("\n".join("  " + line for line in r["message"].splitlines()))
    print(f"\nresults: {out / 'sweep.json'}, {out / 'sweep.csv'}")


def main(args: argparse.Namespace) -> int:
    """``robocheck sweep``: exit 0 all hold, 1 a property failed, 2 bad input (raised)."""
    settings = check_options(args)
    settings["out"] = args.out
    summary = run_sweep(settings, quiet=args.quiet)
    print_summary(summary, Path(args.out))
    return int(summary["exit_code"])
