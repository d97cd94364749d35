"""Discrepancies of a native model traced to the engine's importer, with the file's element.

An engine checked in both build modes (:mod:`adapters.native_source`) computes every
quantity with the same code in both; only the model differs. So when the model its importer
read from the robot file (``E (native)``) disagrees with the reference on a quantity where the
model the adapter built from robocheck's description (``E``) agrees, the importer read the file
differently from robocheck's loader, or built a model (fixed links kept, an axis not along z)
on which the engine's own algorithms go wrong; either way the user loading that file gets
wrong numbers. The localisation's findings (:mod:`reports.localise`)
name a link and a parameter; here they are turned into the file's element:

- a link frame (placement or axis of joint j): ``joint[NAME].origin`` / ``.axis`` of joint j;
- a body's mass, centre of mass or tensor: ``link[NAME].inertial`` of the link that body
  carries (with the fixed links merged into it, :mod:`refmodel.urdf`);
- anything else (gravity, armature, friction): no element, the finding says so.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from refmodel.robot import Robot
from reports import tolerances as tp
from reports.rows import engine_label, split_label

#: The localisation's parameters of a body's inertial data (:mod:`reports.localise`).
_INERTIAL = {"mass": "mass", "com": "origin xyz", "inertia": "inertia / origin rpy"}
#: Its parameters of a link frame: joint j's placement or axis.
_FRAME = {"placement": "origin", "axis": "axis", "joint type": "type", "joint value": "origin (zero position) / limit",
          "convention": "DH table"}


def file_element(robot: Robot, finding: dict[str, Any]) -> str:
    """The robot file's element a localisation finding points at ("" when none)."""
    link, parameter = finding.get("link"), finding.get("parameter", "")
    if not link or not 1 <= int(link) <= robot.n:
        return ""
    j = int(link) - 1
    if parameter in _INERTIAL:
        return f"link[{robot.links[j].name or f'body{j + 1}'}].inertial ({_INERTIAL[parameter]})"
    if parameter in _FRAME:
        return f"joint[{robot.joints[j].name or f'joint{j + 1}'}].{_FRAME[parameter]}"
    return ""


def _discrepant(df: pd.DataFrame, engine: str, build: str) -> set[str]:
    rows = df[(df.engine == engine) & (df.build == build)]
    return set(rows.quantity[rows.verdict == tp.DISCREPANCY].astype(str))


def blame_importers(robot: Robot, df: pd.DataFrame, localisation: dict[str, list[dict[str, Any]]],
                    origin: dict[str, str] | None = None) -> None:
    """Prefix, in place, the findings of every native model whose built twin agrees on the
    same quantities with the importer and the file's element (module docstring).

    ``origin``: engine label -> the file the importer read (``NativeSource.origin``)."""
    for label in list(localisation):
        engine, build = split_label(label)
        if build != "native":
            continue
        bad = _discrepant(df, engine, build)
        built_rows = df[(df.engine == engine) & (df.build == "built")]
        if not bad or not len(built_rows) or bad & _discrepant(df, engine, "built"):
            continue  # the built model disagrees too (or was not run): not the importer's doing
        where = (origin or {}).get(label) or robot.source or robot.name
        findings = localisation[label]
        out = []
        for f in findings:
            element = file_element(robot, f)
            g = dict(f)
            g["cause"] = f"{engine}'s imported model: {f['cause']}"
            g["parameter"] = ", ".join(p for p in (f.get("parameter", ""), element) if p)
            g["detail"] = (f"{f.get('detail', '')}; the model {engine} built from robocheck's description agrees, "
                           f"so the difference is in what {engine}'s importer made of {where} (its reading of "
                           "the file, or how the engine computes on the model it read)").lstrip("; ")
            out.append(g)
        if not out:
            out.append({"quantity": ", ".join(sorted(bad)), "cause": f"{engine}'s imported model",
                        "link": None, "parameter": "",
                        "detail": f"{engine_label(engine, 'native')} disagrees where {engine} agrees: "
                                  f"{engine} read {where} differently (no element found)"})
        localisation[label] = out
