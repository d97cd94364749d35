"""Failing examples written out as files, with a one-line command that reproduces them.

For a property that fails on engine SPEC, the (shrunk) robot is written as a TOML robot
file ``<dir>/<property>-<engine>.toml`` (:func:`refmodel.robot_toml.save_robot_toml`,
exact: floats by repr), derived robots (scaled gravity, rotated base) beside it as
``<property>-<engine>-<variant>.toml``, and the state, the comparisons and the commands as
``<property>-<engine>.json``. The folder is, in order of precedence, the pytest option
``--robocheck-counterexamples DIR``, the environment variable ``ROBOCHECK_COUNTEREXAMPLES``,
or ``./robocheck-counterexamples``. Hypothesis replays the shrunk example last, so the
files left behind are those of the shrunk example. The command is

    robocheck eval FILE --engine SPEC --q=... [--qd=... --qdd=... --tau=... --wrench=...] --quantities ...

(``reports/cli.py``), printing the engine's quantities for the failing state as JSON.

In the native build mode the robot is a URDF file: it is copied as ``<property>-<engine>.urdf``
(derived robots beside it), the commands end with ``--build native``, and since URDF cannot
say gravity, the JSON records each file's g0 (``gravity``).
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from refmodel.robot import Robot
from refmodel.robot_toml import save_robot_toml

ENV = "ROBOCHECK_COUNTEREXAMPLES"
DEFAULT_DIR = "robocheck-counterexamples"

#: Programmatic override of the folder (takes precedence over the option and ENV).
directory_option: str | None = None


def directory() -> Path:
    """The folder counterexamples are written to (see the module docstring)."""
    from cases.pytest_plugin import counterexample_option

    return Path(directory_option or counterexample_option() or os.environ.get(ENV) or DEFAULT_DIR)


def finite(obj: Any) -> Any:
    """``obj`` as strict JSON data: numpy scalars and arrays as numbers and lists, and every
    non-finite float (an engine that returned NaN, an infinite error) as the string "nan",
    "inf" or "-inf", which JSON, having no such numbers, cannot hold otherwise."""
    if isinstance(obj, Mapping):
        return {str(k): finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return finite(obj.tolist())
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else repr(float(obj))
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def slug(text: str) -> str:
    """A file-name-safe version of an engine spec ("pkg.mod:Engine" -> "pkg.mod_Engine")."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "engine"


def _vector(values: Any) -> str:
    return ",".join(repr(float(x)) for x in np.asarray(values, dtype=float).ravel())


def eval_command(path: Path, spec: str, inputs: Mapping[str, Any], quantities: Sequence[str],
                 build: str = "built") -> str:
    """``robocheck eval`` of ``quantities`` for the robot file ``path`` on engine ``spec``.

    ``inputs`` maps "q", "qd", "qdd", "tau", "wrench" to vectors (only those given are passed);
    ``build="native"`` adds ``--build native``.
    """
    parts = ["robocheck", "eval", shlex.quote(str(path)), "--engine", shlex.quote(spec)]
    for key in ("q", "qd", "qdd", "tau", "wrench"):
        if key in inputs and inputs[key] is not None:
            parts.append(f"--{key}={_vector(inputs[key])}")
    parts.append("--quantities=" + ",".join(quantities))
    if build != "built":
        parts.append(f"--build {build}")
    return " ".join(parts)


def _save(robot: Robot, stem: Path) -> Path:
    """The robot as a file ``stem`` + suffix: a copy of its URDF file, else TOML (exact)."""
    if robot.convention == "urdf" and Path(robot.source).suffix.lower() == ".urdf":
        path = stem.with_name(stem.name + ".urdf")
        shutil.copyfile(robot.source, path)
        return path
    path = stem.with_name(stem.name + ".toml")
    save_robot_toml(robot, path)
    return path


def write_counterexample(
    prop: str,
    spec: str,
    robot: Robot,
    inputs: Mapping[str, Any],
    quantities: Sequence[str],
    *,
    variants: Mapping[str, tuple[Robot | None, Mapping[str, Any]]] | None = None,
    record: Mapping[str, Any] | None = None,
    build: str = "built",
) -> tuple[Path, list[str]]:
    """Write robot file(s) and JSON; return the robot file and the commands (main one first).

    ``variants`` maps a label to (robot or None for the same robot, input overrides);
    ``record`` is added to the JSON (comparisons, extras, message); ``build`` the engines'
    build mode (module docstring).
    """
    folder = directory()
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"{slug(prop)}-{slug(spec)}"
    path = _save(robot, folder / stem)
    commands = [eval_command(path, spec, inputs, quantities, build)]
    files = {"robot": str(path)}
    gravity = {"robot": [float(x) for x in robot.gravity]}
    for label, (vrobot, overrides) in (variants or {}).items():
        vpath = path
        if vrobot is not None:
            vpath = _save(vrobot, folder / f"{stem}-{slug(label)}")
            files[label] = str(vpath)
            gravity[label] = [float(x) for x in vrobot.gravity]
        commands.append(eval_command(vpath, spec, {**inputs, **overrides}, quantities, build))
    data = {
        "property": prop,
        "engine": spec,
        "robot": robot.name,
        "n": robot.n,
        "files": files,
        **({"build": build, "gravity": gravity} if build != "built" else {}),
        "state": {k: np.asarray(v, dtype=float).tolist() for k, v in inputs.items() if v is not None},
        "commands": commands,
        **(dict(record) if record else {}),
    }
    tmp = folder / f"{stem}.json.tmp"
    tmp.write_text(json.dumps(finite(data), indent=2, allow_nan=False, default=float) + "\n", encoding="utf-8")
    tmp.replace(folder / f"{stem}.json")
    return path, commands
