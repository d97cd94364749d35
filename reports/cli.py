"""The ``robocheck`` command line: run, eval, cases, and PLUGIN_COMMANDS (exercise, bench, export, sweep).

Exit codes: 0 all within tolerance, 1 discrepancies found (``run``) or the engine failed
(``eval``: one line naming the engine, the step and the exception, as ``run``'s error row),
2 bad input or usage (a one-line message naming the file and field, never a traceback;
docs/input-limits.md lists what is refused).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, NoReturn

from refmodel.errors import RobocheckError

VECTOR_OPTIONS = {"--q", "--qd", "--qdd", "--tau", "--wrench"}
#: Options taking one number, which may be negative ("--tol -1e-8": argparse reads "-1e-8" as an option).
NUMBER_OPTIONS = {"--n", "--seed", "--tol", "--n-batch", "--repeat", "--n-single", "--n-run", "--n-memory",
                  "--samples"}

#: Further sub-commands, each a module with ``HELP``, ``add_arguments(parser)`` and
#: ``main(args) -> int`` (exit code); such a module keeps its heavy imports inside ``main``.
PLUGIN_COMMANDS = {"exercise": "reports.exercise_cli", "bench": "reports.bench.command",
                   "export": "reports.export_command", "sweep": "reports.sweep"}


def one_line(text: str) -> str:
    """``text`` with every unprintable character escaped (a newline in a link name or a path
    is written ``\\n``), so that an error message stays one line."""
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, exit 2 (argparse's own code)
        self.exit(2, f"robocheck: error: {one_line(message)}\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="robocheck", description="Validation harness for robot kinematics and dynamics.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="cross-check robots x engines and write the HTML report")
    run.add_argument("robot_args", nargs="*", metavar="ROBOT",
                     help="bundled robot names or .toml/.urdf/.xml paths (or --robots; default: all bundled)")
    run.add_argument("--robots", help="comma-separated bundled names or .toml/.urdf/.xml paths (default: all bundled)")
    run.add_argument("--engines", help="comma-separated engine names or module:attribute (default: all available)")
    run.add_argument("--n", type=int, default=100, help="states per robot (default 100; refused when the run "
                                                        "would not fit in memory, see docs/input-limits.md)")
    run.add_argument("--seed", type=int, default=0, help="random seed, 0 to 2**32 - 1 (default 0)")
    run.add_argument("--quantities", help="comma-separated subset of fk,J,M,C,bias,g,tau,qdd,static_torque,T,U")
    run.add_argument("--tol", type=float, default=1e-8, help="relative tolerance (default 1e-8)")
    run.add_argument("--rotor-model", default="armature", choices=("armature", "full"),
                     help="rotor model the engines are compared in (default armature)")
    run.add_argument("--build", default="both", choices=("built", "native", "both"),
                     help="engine models: built by the adapters from robocheck's description, read by each engine's "
                          "own importer from the robot file (native; DH robots through their URDF/MJCF export), "
                          "or both side by side (default)")
    run.add_argument("--ee-link", help="end-effector link (URDF) or body (MJCF) of every such robot given as a path")
    run.add_argument("--out", default="robocheck-report",
                     help="output folder: new, empty, or a report folder (default ./robocheck-report)")
    run.add_argument("--resume", action="store_true", help="complete an interrupted run in --out")
    run.add_argument("--format", default="csv", choices=("csv", "parquet"),
                     help="the rows as CSV (parts and results.csv, the default) or as a Parquet dataset "
                          "(results.parquet/, one part per task; for large runs)")
    run.add_argument("--workers", type=int, metavar="N",
                     help="check the robots on a local Dask cluster of N worker processes (same results)")
    run.add_argument("--scheduler", metavar="ADDRESS",
                     help="check the robots on an existing Dask cluster, e.g. tcp://10.0.0.5:8786 (same results)")
    run.add_argument("--properties", action="store_true",
                     help="also run the property suite (cases.properties) on the engines and report it")
    run.add_argument("--properties-profile", default="ci", choices=("dev", "ci", "thorough"),
                     help="Hypothesis profile of the property suite: dev 20, ci 200 (default), thorough 10000 "
                          "examples per property and engine")

    ev = sub.add_parser("eval", help="one robot, one engine, one configuration: JSON out")
    ev.add_argument("robot", help="bundled robot name or path to a .toml/.urdf file")
    ev.add_argument("--engine", default="refmodel", help="engine name or module:attribute")
    ev.add_argument("--ee-link", help="end-effector link (URDF) or body (MJCF) instead of the robot's default")
    ev.add_argument("--build", default="built", choices=("built", "native"),
                    help="the engine's model: built by the adapter (default) or read by its own importer")
    ev.add_argument("--q", required=True, help="joint positions, comma-separated")
    ev.add_argument("--qd", help="joint velocities (default zeros)")
    ev.add_argument("--qdd", help="joint accelerations (for tau)")
    ev.add_argument("--tau", help="joint torques (for qdd)")
    ev.add_argument("--wrench", help="end-effector wrench f,mu (6 numbers, base axes; for static_torque)")
    ev.add_argument("--quantities", help="comma-separated: fk,J,M,C,bias,g,tau,qdd,static_torque,T,U")
    ev.add_argument("--rotor-model", choices=("full", "armature"),
                    help="rotor model: full (textbook coupling) or armature (diag k_r^2 I_m); default: engine's own")

    cs = sub.add_parser("cases", help="list the bundled robots")
    cs.add_argument("--json", action="store_true", help="machine-readable output")

    import importlib
    import importlib.util

    for name, module in PLUGIN_COMMANDS.items():
        if importlib.util.find_spec(module) is not None:
            mod = importlib.import_module(module)
            mod.add_arguments(sub.add_parser(name, help=mod.HELP))
    return p


def cmd_eval(args: argparse.Namespace) -> int:
    from adapters.registry import EngineFailed, make_engine
    from cases.catalog import resolve_robot
    from reports.budget import check_eval
    from reports.eval_command import check_invertible, check_needs, eval_quantities, parse_quantities, parse_state

    robot = resolve_robot(args.robot, ee_link=args.ee_link)
    n = robot.n
    quantities = parse_quantities(args.quantities)
    state, given = parse_state(n, args.q, args.qd, args.qdd, args.tau, args.wrench)
    check_needs(quantities, given)
    check_eval(args.robot, n, quantities, args.engine)  # before the engine's model is built
    if "qdd" in quantities:
        check_invertible(robot, args.robot, state.q, args.rotor_model or "armature")
    try:
        engine = make_engine(args.engine, robot, args.rotor_model, build=args.build)
    except RobocheckError:
        raise
    except Exception as e:  # the engine's own code failed: as run's error row, one line (exit 1)
        first = f"{type(e).__name__}: {e}".splitlines()[0]
        raise EngineFailed(f"engine {args.engine!r}: building it for {robot.name} failed: {first}") from e
    out = {"robot": robot.name, "engine": args.engine, "build": args.build, "n": n, "q": state.q.tolist(),
           "qd": state.qd.tolist()}
    if args.rotor_model:
        out["rotor_model"] = args.rotor_model
    out.update(eval_quantities(engine, state, given, quantities, args.engine))
    text = json.dumps(out, indent=2, allow_nan=False)  # eval_quantities wrote non-finite values as null
    for note in robot.notes:  # e.g. URDF links without inertial data, dropped branches
        print(f"robocheck: note: {one_line(note)}", file=sys.stderr)
    print(text)
    return 0


def cmd_cases(args: argparse.Namespace) -> int:
    from cases.catalog import bundled_cases, resolve_robot

    rows: list[dict[str, Any]] = []
    for case in bundled_cases():
        robot = resolve_robot(case.name)
        rows.append({"name": case.name, "kind": case.kind, "n": robot.n, "joints": "".join(
            "R" if k == "revolute" else "P" for k in robot.kinds), "source": case.source, "path": str(case.path)})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    if not rows:
        print("no bundled robots found")
        return 0
    w = max(len(r["name"]) for r in rows)
    for r in rows:
        print(f"{r['name']:<{w}}  {r['kind']:<8}  {r['n']:>2}  {r['joints']:<8}  {r['source']}")
    return 0


def _names(option: str, text: str | None) -> list[str] | None:
    """The comma-separated names of ``option``: None when not given; an empty list or name is a
    usage error (names given twice: the run's settings say, knowing which paths are one file)."""
    from reports.eval_command import parse_names

    return parse_names(option, text, None, unique=False)


def run_robots(args: argparse.Namespace) -> list[str] | None:
    """The robots of ``run``: its arguments or --robots (not both); None: every bundled robot."""
    from reports.vectors import UsageError

    listed = _names("--robots", args.robots)
    if args.robot_args and listed is not None:
        raise UsageError(f"robots: given both as arguments ({' '.join(args.robot_args)}) and with --robots "
                         f"({args.robots}): give them one way")
    for spec in args.robot_args:
        if not spec.strip():
            raise UsageError("robots: empty robot argument")
    return list(args.robot_args) or listed


def cmd_run(args: argparse.Namespace) -> int:
    from reports.run import run, settings_from
    from reports.summary import print_summary

    settings = settings_from(run_robots(args), _names("--engines", args.engines), args.n, args.seed,
                             _names("--quantities", args.quantities), args.tol, args.rotor_model, args.build,
                             ee_link=args.ee_link, fmt=args.format)
    if args.properties:
        from reports.property_suite import check_available

        check_available()  # before anything is written (exit 2)
    from reports.distributed import check_cluster_options

    check_cluster_options(args.workers, args.scheduler)
    if not args.out.strip():
        from reports.vectors import UsageError

        raise UsageError("--out: empty path")
    out = Path(args.out)
    summary = run(settings, out, resume=args.resume, properties=args.properties_profile if args.properties else None,
                  workers=args.workers, scheduler=args.scheduler)
    print_summary(summary, out)
    props_failed = False
    if args.properties:
        from reports.property_suite import failed, print_properties

        print_properties(summary["properties"])
        props_failed = failed(summary["properties"])
    return 0 if not summary["discrepancies"] and not summary["errors"] and not props_failed else 1


def main(argv: list[str] | None = None) -> int:
    from reports.vectors import glue_negative_values

    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args, extra = parser.parse_known_args(glue_negative_values(argv, VECTOR_OPTIONS | NUMBER_OPTIONS))
    if extra:  # run's robots may also follow its options: robocheck run a.toml --n 5 b.urdf
        if args.command == "run" and not any(e.startswith("-") for e in extra):
            args.robot_args = [*args.robot_args, *extra]
        else:
            parser.error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        commands = {"eval": cmd_eval, "cases": cmd_cases, "run": cmd_run}
        if args.command in commands:
            return commands[args.command](args)
        import importlib

        return int(importlib.import_module(PLUGIN_COMMANDS[args.command]).main(args))
    except RobocheckError as e:  # bad input: 2; an engine's own failure (EngineFailed, eval) declares 1
        print(f"robocheck: error: {one_line(str(e))}", file=sys.stderr)
        return int(getattr(e, "exit_code", 2))
    except KeyboardInterrupt:
        print("robocheck: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
