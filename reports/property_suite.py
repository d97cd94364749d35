"""``robocheck run --properties``: the property suite on the run's engines, in a pytest subprocess.

The suite (:mod:`cases.properties`: the identities of the seeds on Hypothesis-generated
robots, with its pytest plugin :mod:`cases.pytest_plugin`) runs in a subprocess::

    python -m pytest --pyargs cases.properties -q -p no:cacheprovider -p reports.property_plugin
        --robocheck-engine=E1,E2 --robocheck-counterexamples=OUT/properties/counterexamples
        --junitxml=OUT/properties/junit.xml --hypothesis-profile=PROFILE

:mod:`reports.property_plugin` records per test the engine, the property, the number of
examples (robots) tried and the outcome; the suite writes each shrunk counterexample as a
TOML robot file plus a JSON file with its state and reproducing commands
(:mod:`cases.properties.counterexamples`). The result, stored in ``summary.json`` under
``properties``, is one entry per (property, engine): robots tried, outcome (passed,
failed, skipped, error), message, and the counterexample with its DH table; the report
shows it in its property-suite section (:mod:`reports.html.properties`).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from refmodel.errors import RobocheckError

PROFILES = ("dev", "ci", "thorough")


class PropertySuiteMissing(RobocheckError):
    """--properties without the property suite installed (exit code 2)."""


def check_available() -> None:
    """Raise :class:`PropertySuiteMissing` unless cases.properties and its pytest plugin import."""
    for module in ("cases.properties", "cases.pytest_plugin", "cases.properties.harness"):
        if importlib.util.find_spec(module) is None:
            raise PropertySuiteMissing(f"--properties: the property suite is not available (no module {module!r}); "
                                       "reinstall robocheck")


def _dh_rows(path: Path) -> dict[str, Any]:
    """The counterexample robot as the DH table of the report (see macros.html dh_table)."""
    import numpy as np

    from refmodel.loading import load_robot

    robot = load_robot(path)
    rows = []
    for i, (j, lk) in enumerate(zip(robot.joints, robot.links)):
        dh = robot.dh[i] if robot.dh else None
        rows.append({"joint": j.kind, "a": dh.a if dh else None, "alpha": dh.alpha if dh else None,
                     "d": dh.d if dh else None, "theta": dh.theta if dh else None, "mass": lk.inertial.mass,
                     "com": np.asarray(lk.inertial.com).tolist(), "inertia": np.diag(lk.inertial.inertia).tolist(),
                     "limits": list(j.limits) if j.limits else None,
                     "rotor": {"inertia": j.rotor.inertia, "gear_ratio": j.rotor.gear_ratio, "mass": j.rotor.mass}
                     if j.rotor else None})
    return {"name": robot.name, "n": robot.n, "convention": robot.convention, "gravity": robot.gravity.tolist(),
            "rows": rows}


def _counterexamples(folder: Path, out: Path) -> dict[tuple[str, str], dict[str, Any]]:
    found = {}
    for f in sorted(folder.glob("*.json")):
        try:
            data = json.loads(f.read_text(encoding="utf-8"))
            entry = {k: data.get(k) for k in ("state", "commands", "message", "extras", "comparisons")}
            robot_file = Path(data.get("files", {}).get("robot", f.with_suffix(".toml")))
            entry["file"] = os.path.relpath(robot_file, out)
            try:
                entry["robot"] = _dh_rows(robot_file)
            except Exception as e:  # the table is a convenience; the files stay the reference
                entry["robot"] = None
                entry["robot_error"] = f"{type(e).__name__}: {e}".splitlines()[0]
            found[(str(data["property"]), str(data["engine"]))] = entry
        except (OSError, ValueError, KeyError) as e:
            found[(f.stem, "?")] = {"message": f"unreadable counterexample {f.name}: {e}", "robot": None}
    return found


def _results(tests: list[dict[str, Any]], cx: dict[tuple[str, str], dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for t in tests:
        props = t["examples"] or {t["test"]: 0}
        for prop, n in props.items():
            outcome = t["outcome"] if t["outcome"] in ("passed", "failed", "skipped") else "error"
            out.append({"property": prop, "engine": t["engine"], "robots": int(n), "outcome": outcome,
                        "message": t["message"], "test": t["nodeid"],
                        "counterexample": cx.get((prop, t["engine"])) if outcome == "failed" else None})
    return out


def _show_progress(progress: Path, t0: float, profile: str, shown: str, last: bool = False) -> str:
    """Print "[####....] k/N property tests" when it changed (a line per change when stderr is not a tty)."""
    try:
        done, total = (int(x) for x in progress.read_text(encoding="utf-8").split())
    except (OSError, ValueError):
        return shown
    width = 30
    bar = "#" * (width * done // max(total, 1))
    line = (f"[{bar:.<{width}}] {done}/{total} property tests  {time.perf_counter() - t0:6.1f} s  "
            f"(profile {profile})")
    if line.split("  ")[0] == shown.split("  ")[0] and not last:
        return shown
    if sys.stderr.isatty():
        print("\r" + line, end="\n" if last else "", file=sys.stderr, flush=True)
    elif not last or line.split("  ")[0] != shown.split("  ")[0]:
        print(line, file=sys.stderr, flush=True)
    return line


def run_suite(engines: tuple[str, ...], out: Path, profile: str = "ci") -> dict[str, Any]:
    """Run the property suite on ``engines`` into ``out/properties``; the summary's ``properties`` entry."""
    check_available()
    if profile not in PROFILES:
        raise RobocheckError(f"--properties-profile: expected one of {', '.join(PROFILES)}, got {profile!r}")
    folder = (out / "properties").resolve()
    cx_dir = folder / "counterexamples"
    cx_dir.mkdir(parents=True, exist_ok=True)
    for f in [*cx_dir.glob("*.json"), *cx_dir.glob("*.toml")]:  # those of an earlier run
        f.unlink()
    results_file = folder / "results.json"
    results_file.unlink(missing_ok=True)
    cmd = [sys.executable, "-m", "pytest", "--pyargs", "cases.properties", "-q", "-p", "no:cacheprovider",
           "-p", "reports.property_plugin", f"--robocheck-engine={','.join(engines)}",
           f"--robocheck-counterexamples={cx_dir}", f"--junitxml={folder / 'junit.xml'}",
           f"--hypothesis-profile={profile}"]  # "--opt=value": pytest must not take a value for a test path
    paths = [os.getcwd(), *(p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p)]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(paths), "ROBOCHECK_PROPERTY_RESULTS": str(results_file)}
    progress = Path(str(results_file) + ".progress")
    progress.unlink(missing_ok=True)
    t0 = time.perf_counter()
    with (folder / "pytest.log").open("w", encoding="utf-8") as log:
        # cwd: Hypothesis' example database (.hypothesis) stays beside the results, not in the caller's folder
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=folder)
        shown = ""
        while proc.poll() is None:
            time.sleep(0.5)
            shown = _show_progress(progress, t0, profile, shown)
        _show_progress(progress, t0, profile, shown, last=True)
    duration = time.perf_counter() - t0
    tests = json.loads(results_file.read_text(encoding="utf-8")) if results_file.exists() else []
    results = _results(tests, _counterexamples(cx_dir, out.resolve()))
    summary = {"profile": profile, "engines": list(engines), "duration_s": round(duration, 3),
               "exit_code": proc.returncode, "results": results, "junit": "properties/junit.xml",
               "log": "properties/pytest.log", "error": ""}
    if proc.returncode not in (0, 1) or not results:  # 1: some tests failed; anything else: the suite broke
        tail = (folder / "pytest.log").read_text(encoding="utf-8").strip().splitlines()[-3:]
        summary["error"] = f"pytest exited {proc.returncode}: " + " | ".join(tail)
    return summary


def failed(props: dict[str, Any] | None) -> bool:
    """True when a property failed or the suite could not run."""
    if not props:
        return False
    return bool(props.get("error")) or any(r["outcome"] in ("failed", "error") for r in props.get("results", []))


def print_properties(props: dict[str, Any]) -> None:
    """One terminal line per failing (property, engine), then the totals."""
    results = props["results"]
    for r in results:
        if r["outcome"] in ("failed", "error"):
            cx = r.get("counterexample") or {}
            print(f"BAD property {r['property']} on {r['engine']} after {r['robots']} robots"
                  + (f"; counterexample {cx['file']}" if cx.get("file") else ""))
    n_fail = sum(r["outcome"] in ("failed", "error") for r in results)
    n_skip = sum(r["outcome"] == "skipped" for r in results)
    total = sum(r["robots"] for r in results)
    verdict = "all hold" if not n_fail and not props.get("error") else f"{n_fail} failed"
    print(f"robocheck properties: {len(results)} property x engine checks on {total} random robots "
          f"(profile {props['profile']}, {props['duration_s']:.0f} s): {verdict}"
          + (f", {n_skip} skipped" if n_skip else "") + (f"; suite error: {props['error']}" if props["error"] else ""))

