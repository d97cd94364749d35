"""The ``robocheck bench`` command: its options, the sections in order, and their tables.

A command module of :data:`reports.cli.PLUGIN_COMMANDS` (``HELP``, ``add_arguments``,
``main``); the sections are :mod:`reports.bench` and its modules, imported in ``main``.
Exit code 0 whatever the verdicts (``--strict``: 1 when a target fails); 2 for bad options
(:func:`check_options`, before any section runs: a size or repetition count below 1, sizes
that would not fit in memory (:mod:`reports.budget`), a ``--json`` path that cannot be written).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path
from typing import Any

from reports.bench.text_table import table

HELP = "time refmodel, Pinocchio and MuJoCo side by side (per configuration, scaling in n, run throughput, memory)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``robocheck bench``."""
    parser.add_argument("--quick", action="store_true", help="tiny sizes, one repetition: a smoke run (seconds)")
    parser.add_argument("--n-batch", type=int, default=None, help="configurations per batch (default 10000; quick 100)")
    parser.add_argument("--repeat", type=int, default=None, help="repetitions per timing, minimum kept (default 3)")
    parser.add_argument("--n-single", type=int, default=None,
                        help="configurations for one-at-a-time timings (default n-batch/20, at least 20)")
    parser.add_argument("--n-run", type=int, default=None, help="states of the end-to-end run (default n-batch)")
    parser.add_argument("--n-memory", type=int, default=None, help="states of the memory measurement (default 100000)")
    parser.add_argument("--json", help="also write every figure to this JSON file")
    parser.add_argument("--strict", action="store_true", help="exit 1 when a target fails")


# ----------------------------------------------------------------------------- printing


def fmt(x: float | None) -> str:
    """A time in us with 3 significant digits at most ("-" when missing)."""
    if x is None:
        return "-"
    return f"{x:.2f}" if x < 10 else f"{x:.1f}" if x < 100 else f"{x:.0f}"


def print_panda(res: dict[str, dict[str, float]], cfg: dict[str, Any]) -> None:
    """The Panda table: subjects as columns, and batched refmodel / Pinocchio call."""
    from reports.bench.subjects import ADAPTER_ENGINES, QUANTITIES

    adapters = [s for s in res if s.split()[0] in ADAPTER_ENGINES]
    names = [s for s in res if s not in adapters]
    rows = []
    for q in QUANTITIES:
        pin = res.get("pin call", {}).get(q)
        ratio = res["ref fast"][q] / pin if pin else None
        rows.append([q, *(fmt(res[s].get(q)) for s in names), f"{ratio:.2f}x" if ratio else "-"])
    print(table(f"Panda (n = 7): time per configuration in us; batches of N = {cfg['n_batch']}, "
                f"one-at-a-time on {cfg['n_single']} configurations",
                ["quantity", *names, "fast/pin"], rows))
    if adapters:
        cols = [s for s in ("pin batch", "mj batch", *adapters) if s in res]
        rows = [[q, *(fmt(res[s].get(q)) for s in cols)] for q in QUANTITIES]
        capped = ", ".join(f"{e} on {c}" for e, c in ADAPTER_ENGINES.items() if c and f"{e} call" in res)
        note = f"; one-at-a-time {capped} configurations" if capped else ""
        print()
        print(table("Panda (n = 7): the engines through their adapters (conversions included), us per "
                    f"configuration ('-': not available){note}", ["quantity", *cols], rows))


def print_chains(res: dict[int, dict[str, dict[str, float]]], exps: dict[str, dict[str, float]]) -> None:
    """One table per subject over the chains with its growth exponents, then ref fast / pin call."""
    from reports.bench.per_configuration import CHAINS
    from reports.bench.subjects import QUANTITIES

    subjects = list(res[CHAINS[-1]])
    for s in subjects:
        rows = []
        for q in QUANTITIES:
            ts = [res[n].get(s, {}).get(q) for n in CHAINS]
            e = exps[s].get(q)
            rows.append([q, *map(fmt, ts), f"{e:.2f}" if e is not None else "-"])
        print(table(f"random DH chains, {s}: time per configuration in us",
                    ["quantity", *(f"n={n}" for n in CHAINS), "exponent 8-32"], rows))
        print()
    if "pin call" in subjects:
        rows = [[q, *(fmt(res[n]["ref fast"][q] / res[n]["pin call"][q]) for n in CHAINS)] for q in QUANTITIES]
        print(table("random DH chains: ref fast (batched) / pin call", ["quantity", *(f"n={n}" for n in CHAINS)], rows))
        print()


def print_run(r: dict[str, float]) -> None:
    """The end-to-end run: throughput, its split, the bare engine calls and the overhead."""
    bare = ", ".join(f"{k[5:-2]} {v:.2f} s" for k, v in r.items() if k.startswith("bare_") and k != "bare_s")
    print(f"End-to-end `robocheck run --robots panda --n {r['n']}` ({r['engines']} engines incl. the reference, "
          "11 quantities, HTML report):")
    print(f"  run {r['run_s']:.2f} s = {r['throughput']:.0f} configurations fully cross-checked per second")
    print(f"    cross-check incl. comparison rows {r['crosscheck_s']:.2f} s; + result files (CSV, JSON, JUnit) "
          f"{r['run_no_html_s'] - r['crosscheck_s']:.2f} s; + HTML report {r['run_s'] - r['run_no_html_s']:.2f} s")
    print(f"  bare engine calls {r['bare_s']:.2f} s ({bare})")
    print(f"  overhead: run / bare calls = {r['overhead']:.2f}x; without the HTML report {r['overhead_no_html']:.2f}x")
    print()


def print_memory(m: dict[str, Any]) -> None:
    """The peak resident memory of the reference and of the cross-check (or why it failed)."""
    print(f"Peak resident memory (VmHWM of a fresh process), Panda, N = {m['n']:,} states:")
    for what, label in (("reference", "batched reference, fk J M C g bias tau"),
                        ("crosscheck", "cross-check: reference + engines + comparison rows, no files")):
        if f"{what}_peak_MiB" in m:
            print(f"  {label}: {m[f'{what}_peak_MiB']:.0f} MiB (interpreter + states before: "
                  f"{m[f'{what}_base_MiB']:.0f} MiB)")
        else:
            print(f"  {label}: failed: {m.get(f'{what}_error')}")
    print()


def environment() -> dict[str, str]:
    """What the figures depend on: Python, machine, CPUs, chunk size, allocator, BLAS, load, versions."""
    import importlib.metadata as md

    from refmodel import fast
    from reports.allocator import keep_freed_memory

    env = {"python": platform.python_version(), "machine": platform.machine(), "cpus": str(os.cpu_count()),
           "chunk": str(fast.CHUNK), "allocator": "glibc thresholds raised" if keep_freed_memory() else "default",
           "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "(unset)"), "load average": _load()}
    for dist in ("numpy", "pin", "mujoco"):
        try:
            env[dist] = md.version(dist)
        except md.PackageNotFoundError:
            env[dist] = "not installed"
    return env


def _load() -> str:
    """1-minute load average (other processes on the machine distort every figure)."""
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "unknown"


#: The size options and what they count.
SIZES = {"n_batch": "--n-batch", "repeat": "--repeat", "n_single": "--n-single", "n_run": "--n-run",
         "n_memory": "--n-memory"}


def check_options(args: argparse.Namespace, cfg: dict[str, Any]) -> None:
    """Refuse bad options before any section runs (exit code 2): a given size or repetition
    count below 1, sizes whose sections would not fit in memory, an unwritable ``--json``."""
    from refmodel.errors import RobocheckError
    from reports.budget import check_run
    from reports.crosscheck import ALL_QUANTITIES
    from reports.run import default_engines

    for key, option in SIZES.items():
        value = getattr(args, key, None)
        if value is not None and value < 1:
            raise RobocheckError(f"{option}: must be >= 1, got {value}")
    engines = default_engines()
    # the per-configuration sections keep one subject's values of the largest chain (n = 32)
    check_run([("random DH chain", 32)], cfg["n_batch"], ("fk", "J", "M", "C", "g", "bias", "tau"), (), 1,
              "--n-batch")
    if args.n_run is not None or args.n_batch is not None:  # the end-to-end run (n_run defaults to n_batch)
        check_run([("panda", 7)], cfg["n_run"], ALL_QUANTITIES, engines, 2, "--n-run" if args.n_run else "--n-batch")
    if args.n_memory is not None:  # the default is the documented figure; its fresh process reports a failure
        check_run([("panda", 7)], cfg["n_memory"], ALL_QUANTITIES, engines, 1, "--n-memory")
    if args.json:
        target = Path(args.json)
        if target.is_dir():
            raise RobocheckError(f"{target}: --json: is a folder, not a file")
        parent = target.parent
        if not parent.is_dir():
            raise RobocheckError(f"{target}: --json: {parent} is not a folder")


def main(args: argparse.Namespace) -> int:
    """Run every section, print its table, and the targets; the exit code."""
    from reports.bench.end_to_end import end_to_end_section
    from reports.bench.library_path import library_path_section, side_by_side, verdicts
    from reports.bench.memory import memory_section
    from reports.bench.per_configuration import chains_section, growth_exponents, panda_section
    from reports.bench.targets import targets

    quick = args.quick
    n_batch = args.n_batch or (100 if quick else 10000)
    cfg = {
        "n_batch": n_batch,
        "repeat": args.repeat or (1 if quick else 3),
        "n_single": args.n_single or max(10 if quick else 20, n_batch // 20),
        "n_run": args.n_run or (30 if quick else n_batch),
        "n_memory": args.n_memory or (1000 if quick else 100_000),
    }
    check_options(args, cfg)
    env = environment()
    print("robocheck bench" + (" --quick (smoke run: sizes too small for meaningful figures)" if quick else ""))
    print("  " + ", ".join(f"{k} {v}" for k, v in env.items()))
    print()
    t0 = time.perf_counter()
    panda = panda_section(cfg)
    print_panda(panda, cfg)
    print()
    chains = chains_section(cfg)
    exps = growth_exponents(chains)
    print_chains(chains, exps)
    run = end_to_end_section(cfg)
    print_run(run)
    mem = memory_section(cfg)
    print_memory(mem)
    lib = library_path_section(cfg)
    print(side_by_side(lib))
    print()
    results = targets(panda, exps, run, mem) + verdicts(lib)
    rows = [[t, m, "PASS" if ok else "FAIL" if ok is not None else "n/a"] for t, m, ok in results]
    print(table(f"Targets{' - quick run, not meaningful' if quick else ''}", ["target", "measured", ""], rows))
    print(f"bench took {time.perf_counter() - t0:.0f} s; load average at the start {env['load average']}, "
          f"at the end {_load()} (on {os.cpu_count()} CPUs; a load above that means shared CPUs and slower figures)")
    if args.json:
        from reports.parts import finite_json_text

        Path(args.json).write_text(finite_json_text({"config": cfg, "environment": env, "panda": panda,
                                                     "chains": {str(k): v for k, v in chains.items()},
                                                     "exponents": exps, "run": run, "memory": mem,
                                                     "library_path": lib,
                                                     "targets": [list(r) for r in results]}))
    failed = any(ok is False for _, _, ok in results)
    return 1 if failed and args.strict else 0
