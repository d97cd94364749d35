"""The ``robocheck bench`` command: its options, the sections in order, and their tables.

A command module of :data:`reports.cli.PLUGIN_COMMANDS` (``HELP``, ``add_arguments``,
``main``); the sections are :mod:`reports.bench` and its modules, imported in ``main``.
Exit code 0 whatever the verdicts (``--strict``: 1 when a target fails).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path
from typing import Any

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


def table(title: str, header: list[str], rows: list[list[str]]) -> str:
    """A plain-text table: the first column left-aligned, the others right-aligned."""
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]

    def line(cells: list[str]) -> str:
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths)))

    rule = "-" * len(line(header))
    return "\n".join([title, rule, line(header), rule, *map(line, rows), rule])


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


def main(args: argparse.Namespace) -> int:
    """Run every section, print its table, and the targets; the exit code."""
    from reports.bench.end_to_end import end_to_end_section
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
    results = targets(panda, exps, run, mem)
    rows = [[t, m, "PASS" if ok else "FAIL" if ok is not None else "n/a"] for t, m, ok in results]
    print(table(f"Targets{' - quick run, not meaningful' if quick else ''}", ["target", "measured", ""], rows))
    print(f"bench took {time.perf_counter() - t0:.0f} s; load average at the start {env['load average']}, "
          f"at the end {_load()} (on {os.cpu_count()} CPUs; a load above that means shared CPUs and slower figures)")
    if args.json:
        Path(args.json).write_text(json.dumps({"config": cfg, "environment": env, "panda": panda,
                                               "chains": {str(k): v for k, v in chains.items()},
                                               "exponents": exps, "run": run, "memory": mem,
                                               "targets": [list(r) for r in results]}, indent=2))
    failed = any(ok is False for _, _, ok in results)
    return 1 if failed and args.strict else 0
