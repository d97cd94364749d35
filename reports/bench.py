"""``robocheck bench``: the reference and the engines timed side by side, in one run, on the same states.

Sections printed (docs/performance.md explains the figures):

1. the Panda: per-configuration time (us) of fk, J, M, C, g, bias, tau for every subject of
   :mod:`reports.bench_subjects` (refmodel fast/literal, batched and one at a time;
   Pinocchio and MuJoCo, bare call per configuration and batched adapter), with the
   ratio batched refmodel / Pinocchio call;
2. random DH chains of n = 2, 4, 8, 16, 32 joints: the same per subject and the growth
   exponent of each cost in n (least squares of log t on log n over n = 8, 16, 32);
3. the end-to-end ``robocheck run`` on the Panda: configurations cross-checked per second,
   its split, and the overhead ratio run time / bare engine calls (the time of every
   engine evaluation the run makes, reference included, measured alone on the same states),
   both measured side by side in a fresh interpreter (as a ``robocheck run`` is);
4. peak resident memory (VmHWM of a fresh subprocess) of the batched reference evaluating every
   quantity on N = 100,000 Panda states, and of the whole cross-check on them;
5. the targets of issue 8 with PASS/FAIL.

Every time is the minimum over ``--repeat`` runs (fewer when one run exceeds a few seconds),
measured with time.perf_counter. Exit code 0 whatever the verdicts (``--strict``: 1 when a
target fails). Timing is never asserted in tests: machines are noisy.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

HELP = "time refmodel, Pinocchio and MuJoCo side by side (per configuration, scaling in n, run throughput, memory)"

CHAINS = (2, 4, 8, 16, 32)
FIT = (8, 16, 32)
GiB = 1024**3


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true", help="tiny sizes, one repetition: a smoke run (seconds)")
    parser.add_argument("--n-batch", type=int, default=None, help="configurations per batch (default 10000; quick 200)")
    parser.add_argument("--repeat", type=int, default=None, help="repetitions per timing, minimum kept (default 3)")
    parser.add_argument("--n-single", type=int, default=None,
                        help="configurations for one-at-a-time timings (default n-batch/20, at least 20)")
    parser.add_argument("--n-run", type=int, default=None, help="states of the end-to-end run (default n-batch)")
    parser.add_argument("--n-memory", type=int, default=None, help="states of the memory measurement (default 100000)")
    parser.add_argument("--json", help="also write every figure to this JSON file")
    parser.add_argument("--strict", action="store_true", help="exit 1 when a target fails")


# ----------------------------------------------------------------------------- timing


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


def time_subject(subject: Any, states: tuple[Any, Any, Any], n_single: int, repeat: int,
                 n_max: int | None = None) -> dict[str, float]:
    """Per-configuration time (us) of each quantity; batched subjects on all rows (or ``n_max``)."""
    Q, V, A = states
    k = (n_max or len(Q)) if subject.batched else n_single
    Q, V, A = Q[:k], V[:k], A[:k]
    out = {}
    for quantity, fn in subject.calls.items():
        fn(Q[:2], V[:2], A[:2])  # warm-up: constants, pools, caches

        def call(fn: Callable[..., object] = fn) -> object:
            return fn(Q, V, A)

        out[quantity] = best_time(call, repeat) / len(Q) * 1e6
    return out


def states_for(robot: Any, n: int, seed: int = 1) -> tuple[Any, Any, Any]:
    from refmodel.sampling import sample_states

    s = sample_states(robot, n, seed)
    return s.q, s.qd, s.qdd


def subjects_for(robot: Any) -> list[Any]:
    from reports import bench_subjects as bs

    out = bs.refmodel_subjects(robot)
    for make in (bs.pinocchio_subjects, bs.mujoco_subjects):
        with contextlib.suppress(ImportError):  # engine not installed: its columns are left out
            out += make(robot)
    return out


# ----------------------------------------------------------------------------- sections


def panda_section(cfg: dict[str, Any]) -> dict[str, dict[str, float]]:
    from cases.catalog import resolve_robot

    robot = resolve_robot("panda")
    states = states_for(robot, cfg["n_batch"])
    return {s.name: time_subject(s, states, cfg["n_single"], cfg["repeat"]) for s in subjects_for(robot)}


def literal_cap(n: int, n_batch: int) -> int:
    """Batch of the literal reference in the scaling section: its C is O(n^4) in time and memory."""
    return min(n_batch, 2000 if n <= 8 else 300 if n <= 16 else 40, max(4, n_batch // (n * n // 8 + 1)))


def chains_section(cfg: dict[str, Any]) -> dict[int, dict[str, dict[str, float]]]:
    from reports.bench_subjects import random_chain

    out: dict[int, dict[str, dict[str, float]]] = {}
    for n in CHAINS:
        robot = random_chain(n, seed=n)
        states = states_for(robot, cfg["n_batch"])
        single = max(5, cfg["n_single"] // (4 if n >= 16 else 1))
        out[n] = {}
        for s in subjects_for(robot):
            if s.name == "ref literal 1x1" and n > 8:
                continue  # minutes at n = 32; the batched literal is shown
            cap = literal_cap(n, cfg["n_batch"]) if s.name == "ref literal" else None
            out[n][s.name] = time_subject(s, states, single, cfg["repeat"], cap)
    return out


def growth_exponent(ns: tuple[int, ...], ts: list[float]) -> float:
    """Slope of the least-squares line through (log n, log t)."""
    import numpy as np

    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def run_section(cfg: dict[str, Any]) -> dict[str, float]:
    """The end-to-end run on the Panda and the bare engine calls it makes, on the same states."""
    from adapters.refmodel_ import RefmodelEngine
    from adapters.registry import make_engine
    from cases.catalog import resolve_robot
    from refmodel.lagrange import RotorModel
    from refmodel.sampling import sample_states
    from reports.crosscheck import ALL_QUANTITIES, evaluate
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
            evaluate(e, q, sample_states(robot, 2, seed))

    # both sides: the minimum over the same number of repetitions (at least 5: a run is ~1 s and noisy)
    repeat = max(cfg["repeat"], 5) if cfg["n_run"] >= 1000 else cfg["repeat"]

    def bare_time(e: Any, q: str) -> float:
        return best_time(lambda: evaluate(e, q, states), repeat)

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


def _fresh_python(code: str) -> tuple[str, str | None]:
    """Run ``code`` in a fresh interpreter at the project root: (stdout, None) or ("", the last
    line of its error)."""
    root = Path(__file__).resolve().parents[1]
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=root,
                       env={**os.environ, "PYTHONPATH": str(root)}, timeout=1800)
    if r.returncode != 0:
        return "", r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"exit {r.returncode}"
    return r.stdout, None


def run_section_fresh(cfg: dict[str, Any]) -> dict[str, float]:
    """:func:`run_section` in a fresh interpreter, as ``robocheck run`` runs: the heap and the
    objects the earlier sections leave behind slowed the report by up to 0.1 s in-process."""
    out, error = _fresh_python(f"import json; from reports.bench import run_section; "
                               f"print(json.dumps(run_section({cfg!r})))")
    if error is not None:
        raise RuntimeError(f"end-to-end section failed: {error}")
    return json.loads(out.strip().splitlines()[-1])


def _quiet(fn: Callable[[], object]) -> object:
    """Run ``fn`` with the run's progress lines (stderr) silenced."""
    import io

    with contextlib.redirect_stderr(io.StringIO()):
        return fn()


MEMORY_SCRIPT = """
import resource, sys, numpy as np

def rss(field):  # KiB; VmHWM is the peak of this process's own memory map (ru_maxrss would include
    try:         # the parent's peak at fork: Linux carries it across fork and exec)
        for line in open("/proc/self/status"):
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

from cases.catalog import resolve_robot
from refmodel.sampling import sample_states
from reports.allocator import keep_freed_memory
keep_freed_memory()
robot = resolve_robot("panda")
s = sample_states(robot, {n}, 0)
base = rss("VmRSS")
if "{what}" == "reference":
    from refmodel import fast
    rm = "armature"
    out = [fast.fk(robot, s.q), fast.jacobian(robot, s.q), fast.inertia_matrix(robot, s.q, rm),
           fast.coriolis_matrix(robot, s.q, s.qd, rm), fast.gravity(robot, s.q),
           fast.bias(robot, s.q, s.qd, rm), fast.inverse_dynamics(robot, s.q, s.qd, s.qdd, rotor_model=rm)]
else:
    from adapters.registry import make_engine, available_engines
    from reports.crosscheck import crosscheck_robot
    engines = {{e: make_engine(e, robot, "armature", batched=True) for e in available_engines() if e != "refmodel"}}
    res = crosscheck_robot(robot, "panda", engines, s, seed=0, rotor_model="armature")
    out = len(res.rows)
print(base, rss("VmHWM"))
"""


def memory_section(cfg: dict[str, Any]) -> dict[str, Any]:
    """Peak resident memory (MiB; VmHWM of a fresh process, else ru_maxrss) with N states on the Panda."""
    out: dict[str, Any] = {"n": cfg["n_memory"]}  # figures, and f"{what}_error" messages
    for what in ("reference", "crosscheck"):
        stdout, error = _fresh_python(MEMORY_SCRIPT.format(n=cfg["n_memory"], what=what))
        if error is not None:
            out[f"{what}_error"] = error
            continue
        base, peak = (int(x) for x in stdout.split()[-2:])
        out[f"{what}_base_MiB"], out[f"{what}_peak_MiB"] = base / 1024, peak / 1024  # ru_maxrss is in KiB
    return out


# ----------------------------------------------------------------------------- printing


def fmt(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x:.2f}" if x < 10 else f"{x:.1f}" if x < 100 else f"{x:.0f}"


def table(title: str, header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]

    def line(cells: list[str]) -> str:
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths)))

    rule = "-" * len(line(header))
    return "\n".join([title, rule, line(header), rule, *map(line, rows), rule])


def print_panda(res: dict[str, dict[str, float]], cfg: dict[str, Any]) -> None:
    from reports.bench_subjects import QUANTITIES

    names = list(res)
    rows = []
    for q in QUANTITIES:
        pin = res.get("pin call", {}).get(q)
        ratio = res["ref fast"][q] / pin if pin else None
        rows.append([q, *(fmt(res[s].get(q)) for s in names), f"{ratio:.2f}x" if ratio else "-"])
    print(table(f"Panda (n = 7): time per configuration in us; batches of N = {cfg['n_batch']}, "
                f"one-at-a-time on {cfg['n_single']} configurations",
                ["quantity", *names, "fast/pin"], rows))


def print_chains(res: dict[int, dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    from reports.bench_subjects import QUANTITIES

    subjects = list(res[CHAINS[-1]])
    exps: dict[str, dict[str, float]] = {}
    for s in subjects:
        rows = []
        exps[s] = {}
        for q in QUANTITIES:
            ts = [res[n].get(s, {}).get(q) for n in CHAINS]
            fit = [res[n][s][q] for n in FIT if s in res[n]]
            e = growth_exponent(FIT, fit) if len(fit) == len(FIT) else None
            if e is not None:
                exps[s][q] = e
            rows.append([q, *map(fmt, ts), f"{e:.2f}" if e is not None else "-"])
        print(table(f"random DH chains, {s}: time per configuration in us",
                    ["quantity", *(f"n={n}" for n in CHAINS), "exponent 8-32"], rows))
        print()
    if "pin call" in subjects:
        rows = [[q, *(fmt(res[n]["ref fast"][q] / res[n]["pin call"][q]) for n in CHAINS)] for q in QUANTITIES]
        print(table("random DH chains: ref fast (batched) / pin call", ["quantity", *(f"n={n}" for n in CHAINS)], rows))
        print()
    return exps


def print_run(r: dict[str, float]) -> None:
    bare = ", ".join(f"{k[5:-2]} {v:.2f} s" for k, v in r.items() if k.startswith("bare_") and k != "bare_s")
    print(f"End-to-end `robocheck run --robots panda --n {r['n']}` ({r['engines']} engines incl. the reference, "
          "11 quantities, HTML report):")
    print(f"  run {r['run_s']:.2f} s = {r['throughput']:.0f} configurations fully cross-checked per second")
    print(f"    cross-check incl. comparison rows {r['crosscheck_s']:.2f} s; + result files (CSV, JSON, JUnit) "
          f"{r['run_no_html_s'] - r['crosscheck_s']:.2f} s; + HTML report {r['run_s'] - r['run_no_html_s']:.2f} s")
    print(f"  bare engine calls {r['bare_s']:.2f} s ({bare})")
    print(f"  overhead: run / bare calls = {r['overhead']:.2f}x; without the HTML report {r['overhead_no_html']:.2f}x")
    print()


def print_memory(m: dict[str, float]) -> None:
    print(f"Peak resident memory (VmHWM of a fresh process), Panda, N = {m['n']:,} states:")
    for what, label in (("reference", "batched reference, fk J M C g bias tau"),
                        ("crosscheck", "cross-check: reference + engines + comparison rows, no files")):
        if f"{what}_peak_MiB" in m:
            print(f"  {label}: {m[f'{what}_peak_MiB']:.0f} MiB (interpreter + states before: "
                  f"{m[f'{what}_base_MiB']:.0f} MiB)")
        else:
            print(f"  {label}: failed: {m.get(f'{what}_error')}")
    print()


def targets(panda: dict[str, dict[str, float]], exps: dict[str, dict[str, float]], run: dict[str, float],
            mem: dict[str, float]) -> list[tuple[str, str, bool | None]]:
    """(target, measured, passed) of issue 8."""
    f, p = panda["ref fast"], panda.get("pin call")
    out: list[tuple[str, str, bool | None]] = []
    if p:
        for label, num, den, limit in (("M: batched refmodel / pin crba per call", f["M"], p["M"], 2.0),
                                       ("C: batched refmodel / pin computeCoriolisMatrix", f["C"], p["C"], 3.0),
                                       ("fk + J: batched refmodel / pin fk + frame Jacobian", f["fk"] + f["J"],
                                        p["fk"] + p["J"], 2.0)):
            out.append((f"{label} <= {limit:g}x", f"{num:.2f} / {den:.2f} us = {num / den:.2f}x", num / den <= limit))
    out.append(("run overhead: run / bare engine calls <= 1.5x", f"{run['overhead']:.2f}x "
                f"(without HTML {run['overhead_no_html']:.2f}x)", run["overhead"] <= 1.5))
    e = exps.get("ref fast", {}).get("M")
    out.append(("cost of M grows no faster than n^2.5 (n = 8..32)", f"n^{e:.2f}" if e is not None else "-",
                e <= 2.5 if e is not None else None))
    peak = mem.get("reference_peak_MiB")
    out.append((f"peak memory, batched reference, N = {mem['n']:,} < 2 GiB",
                f"{peak:.0f} MiB" if peak is not None else "failed", peak * 2**20 < 2 * GiB if peak else None))
    return out


def environment() -> dict[str, str]:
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
    exps = print_chains(chains)
    run = run_section_fresh(cfg)
    print_run(run)
    mem = memory_section(cfg)
    print_memory(mem)
    results = targets(panda, exps, run, mem)
    rows = [[t, m, "PASS" if ok else "FAIL" if ok is not None else "n/a"] for t, m, ok in results]
    print(table(f"Targets (issue 8){' - quick run, not meaningful' if quick else ''}", ["target", "measured", ""],
                rows))
    print(f"bench took {time.perf_counter() - t0:.0f} s; load average at the start {env['load average']}, "
          f"at the end {_load()} (on {os.cpu_count()} CPUs; a load above that means shared CPUs and slower figures)")
    if args.json:
        Path(args.json).write_text(json.dumps({"config": cfg, "environment": env, "panda": panda,
                                               "chains": {str(k): v for k, v in chains.items()},
                                               "exponents": exps, "run": run, "memory": mem,
                                               "targets": [list(r) for r in results]}, indent=2))
    failed = any(ok is False for _, _, ok in results)
    return 1 if failed and args.strict else 0
