"""The fast reference as a library: batched B(q) and C(q, qd) against Pinocchio, with and without
the allocator setting.

``robocheck run`` and ``robocheck bench`` raise glibc's malloc thresholds
(:func:`reports.allocator.keep_freed_memory`); a notebook, the pytest plugin or a Dask worker
calling :mod:`refmodel.fast` does not. This measures both, each in a fresh interpreter
(``python -m reports.bench.library_path --probe SETTING``, SETTING ``default`` = glibc's
defaults, the library path, or ``allocator`` = the thresholds raised first thing): on the
Panda (armature rotor model, as the cross-check), per configuration, ``fast.inertia_matrix``
and ``fast.coriolis_matrix`` on a batch of N states against Pinocchio's ``crba`` and
``computeCoriolisMatrix`` called once per state in a Python loop (the ``pin call`` subject of
:mod:`reports.bench.subjects`, on the model its adapter builds), for N = 1000 and 10000.

Timing: after a warm-up call of each, ``--repeat`` rounds in which every (subject, quantity)
is timed once in turn (interleaved: a slow phase of this shared machine hits all of them,
not one), the minimum per call kept; the probes alternate between the two settings for
``--rounds`` rounds and the minimum over them is kept. Ratios are fast / Pinocchio per call.
Targets (issue 17): library path B <= 1.3x and C <= 1.5x Pinocchio.

Run: ``python -m reports.bench.library_path [--sizes 1000,10000] [--repeat 15] [--rounds 2] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from typing import Any

from reports.bench.measure import run_fresh

SETTINGS = ("default", "allocator")
LABELS = {"default": "library path (glibc defaults)", "allocator": "allocator setting (mallopt)"}
#: quantity -> (fast function, Pinocchio call, target ratio on the library path)
QUANTITIES = {"B": ("inertia_matrix", "crba", 1.3), "C": ("coriolis_matrix", "computeCoriolisMatrix", 1.5)}


def probe(setting: str, sizes: list[int], repeat: int) -> dict[str, Any]:
    """In this (fresh) process: us per configuration of fast and Pinocchio B and C, per size."""
    allocator = False
    if setting == "allocator":
        from reports.allocator import keep_freed_memory

        allocator = keep_freed_memory()
    from cases.catalog import resolve_robot
    from refmodel import fast
    from reports.bench.per_configuration import states_for
    from reports.bench.subjects import pinocchio_subjects, refmodel_subjects

    robot = resolve_robot("panda")
    ref = next(s for s in refmodel_subjects(robot) if s.name == "ref fast")
    pin = next(s for s in pinocchio_subjects(robot) if s.name == "pin call")
    calls = {(who, q): subject.calls["M" if q == "B" else "C"] for who, subject in (("fast", ref), ("pin", pin))
             for q in QUANTITIES}
    out: dict[str, Any] = {"setting": setting, "allocator_active": allocator, "chunk": fast.CHUNK, "sizes": {}}
    for n in sizes:
        Q, V, A = states_for(robot, n)
        best = {key: float("inf") for key in calls}
        for fn in calls.values():
            fn(Q, V, A)  # warm-up: constants, workspaces, caches
        for _ in range(repeat):
            for key, fn in calls.items():
                t0 = time.perf_counter()
                fn(Q, V, A)
                best[key] = min(best[key], time.perf_counter() - t0)
        out["sizes"][str(n)] = {f"{who} {q}": t / n * 1e6 for (who, q), t in best.items()}
    return out


def measure(sizes: list[int], repeat: int, rounds: int) -> dict[str, Any]:
    """Both settings, each in fresh interpreters alternating ``rounds`` times; the minimum per figure."""
    res: dict[str, Any] = {}
    for _ in range(rounds):
        for setting in SETTINGS:
            stdout, error = run_fresh("reports.bench.library_path", "--probe", setting,
                                      "--sizes", ",".join(map(str, sizes)), "--repeat", str(repeat))
            if error is not None:
                raise RuntimeError(f"probe {setting}: {error}")
            got = json.loads(stdout.strip().splitlines()[-1])
            prev = res.setdefault(setting, got)
            for n, figures in got["sizes"].items():
                for k, v in figures.items():
                    prev["sizes"][n][k] = min(prev["sizes"][n][k], v)
    return res


def verdicts(res: dict[str, Any]) -> list[tuple[str, str, bool | None]]:
    """(target, measured, met) for B and C on the library path, at every size."""
    out: list[tuple[str, str, bool | None]] = []
    for q, (_, pin_name, limit) in QUANTITIES.items():
        for n, f in res["default"]["sizes"].items():
            ratio = f[f"fast {q}"] / f[f"pin {q}"]
            out.append((f"library path {q}, N = {int(n):,}: fast / pin {pin_name} <= {limit:g}x",
                        f"{f[f'fast {q}']:.2f} / {f[f'pin {q}']:.2f} us = {ratio:.2f}x", ratio <= limit))
    return out


def side_by_side(res: dict[str, Any]) -> str:
    """The table of both settings: fast, Pinocchio and their ratio, for B and C at every size."""
    from reports.bench.text_table import table

    rows = []
    for q in QUANTITIES:
        for n in res["default"]["sizes"]:
            cells = [f"{q}  N = {int(n):,}"]
            for setting in SETTINGS:
                f = res[setting]["sizes"][n]
                cells += [f"{f[f'fast {q}']:.2f}", f"{f[f'pin {q}']:.2f}", f"{f[f'fast {q}'] / f[f'pin {q}']:.2f}x"]
            rows.append(cells)
    header = ["quantity, batch", *(f"{h} ({s})" for s in ("lib", "mallopt") for h in ("fast", "pin", "ratio"))]
    chunk = res["default"]["chunk"]
    lines = [table("Panda, us per configuration: refmodel.fast batched (chunks of "
                   f"{chunk}) / Pinocchio per call in a loop; lib = {LABELS['default']}, "
                   f"mallopt = {LABELS['allocator']}", header, rows)]
    if not res["allocator"]["allocator_active"]:
        lines.append("(the allocator setting was not active: not glibc)")
    return "\n".join(lines)


def report(res: dict[str, Any]) -> str:
    """The side-by-side table and the targets, as text."""
    from reports.bench.text_table import table

    return "\n".join([side_by_side(res), "", table("Targets (issue 17)", ["target", "measured", ""],
                                                   [[t, m, "met" if ok else "NOT met"] for t, m, ok in verdicts(res)])])


def library_path_section(cfg: dict[str, Any]) -> dict[str, Any]:
    """The section of ``robocheck bench``: N = 1000 and 10000 (``--quick``: 100), both settings."""
    quick = cfg["n_batch"] < 1000
    return measure([100] if quick else [1000, 10000], 1 if quick else 5 * cfg["repeat"], 1 if quick else 2)


def main(argv: list[str] | None = None) -> int:
    """Run the probes (or, with ``--probe``, be one) and print the comparison."""
    p = argparse.ArgumentParser(prog="python -m reports.bench.library_path", description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default="1000,10000", help="batch sizes, comma-separated (default 1000,10000)")
    p.add_argument("--repeat", type=int, default=15, help="interleaved timing rounds per probe (default 15)")
    p.add_argument("--rounds", type=int, default=2, help="fresh probes per setting, alternating (default 2)")
    p.add_argument("--probe", choices=SETTINGS, help=argparse.SUPPRESS)
    p.add_argument("--json", help="also write the figures to this JSON file")
    args = p.parse_args(argv)
    sizes = [int(x) for x in args.sizes.split(",") if x]
    if args.probe:
        print(json.dumps(probe(args.probe, sizes, args.repeat)))
        return 0
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    t0 = time.perf_counter()
    res = measure(sizes, args.repeat, args.rounds)
    print(f"library path bench: {args.rounds} fresh interpreters per setting, {args.repeat} interleaved rounds "
          f"each, minimum kept; load average {load:.2f} at the start on {os.cpu_count()} CPUs")
    print(report(res))
    print(f"took {time.perf_counter() - t0:.0f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"results": res, "targets": verdicts(res)}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
