"""The report model: what the pages show, computed once from the results table and the summary.

:func:`build_report` turns the rows (``results.csv``) and the summary of
:func:`reports.run.assemble` into one :class:`Report`: the robots (:class:`RobotInfo`, with
their page names and notes), the engines and quantities in display order, the verdict grid
(robot, engine label, quantity; the label is :func:`reports.rows.engine_label`, "pinocchio" or
"pinocchio (native)"), the quantities with modelling differences and the (engine,
quantity) pairs an engine's adapter derives (the summary's ``engines``). Sections read it;
it knows nothing of templates.
"""

from __future__ import annotations

import datetime as dt
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from adapters.registry import REFERENCE
from reports import tolerances as tp
from reports.rows import engine_label, group_ids, split_label

#: Display order of the quantities (fk is split into position and rotation).
QUANTITY_ORDER = ("fk_pos", "fk_rot", "J", "M", "C", "bias", "g", "tau", "qdd", "static_torque", "T", "U")


@dataclass
class RobotInfo:
    """One robot of the run: its label (the rows' ``robot``), spec (as given), page and notes."""

    index: int
    label: str
    spec: str
    slug: str
    notes: dict[str, Any]
    robot: Any = None  # refmodel.robot.Robot, None when it cannot be loaded
    load_error: str = ""

    @property
    def page(self) -> str:
        """The file name of the robot's page."""
        return f"robot-{self.slug}.html"

    @property
    def command_spec(self) -> str:
        """The robot argument of a reproducing command: the bundled name, or the file's absolute path."""
        from cases.catalog import case_names

        return self.spec if self.spec in case_names() else str(Path(self.spec).resolve())


@dataclass
class Report:
    """Everything the pages show, computed once."""

    out: Path
    df: pd.DataFrame
    summary: dict[str, Any]
    robots: list[RobotInfo]
    engines: list[str]
    quantities: list[str]
    grid: dict[tuple[str, str, str], dict[str, Any]]
    modelling_quantities: list[str]
    #: (engine, quantity) computed by the engine's adapter from the engine's other outputs
    derived: frozenset[tuple[str, str]] = frozenset()
    generated: str = field(default_factory=lambda: dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"))
    _sample_rows: dict[str, dict[tuple[str, str], pd.DataFrame]] = field(default_factory=dict, repr=False)
    _states: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def settings(self) -> dict[str, Any]:
        """The run's settings (the summary's ``settings``)."""
        return self.summary["settings"]

    def states(self, info: RobotInfo) -> Any:
        """The run's states of a robot (refmodel.state.State, recomputed once per report from the
        seed; for a run of many chunks a reports.chunks.RunStates, computed chunk by chunk as
        asked), None when the robot cannot be loaded."""
        if info.label not in self._states:
            from reports.chunks import RunStates, n_chunks

            n, seed = int(self.settings["n_samples"]), int(self.settings["seed"])
            self._states[info.label] = None if info.robot is None else \
                RunStates(info.robot, n, seed) if n_chunks(n) > 1 else RunStates(info.robot, n, seed).head
        return self._states[info.label]

    def sample_rows(self, robot: str) -> dict[tuple[str, str], pd.DataFrame]:
        """The robot's per-sample rows (sample >= 0) by (engine, quantity), grouped once for
        all sections (selecting them by comparisons would scan every row per plot strip)."""
        if robot not in self._sample_rows:
            self._sample_rows[robot] = _runs_by_key(self.df, robot)
        return self._sample_rows[robot]

    def cell(self, robot: str, engine: str, quantity: str) -> dict[str, Any] | None:
        """The summary's cell of (robot, engine, quantity), None when it was not checked."""
        return self.grid.get((robot, engine, quantity))

    def is_derived(self, engine: str, quantity: str) -> bool:
        """Whether the adapter of ``engine`` (a label, :func:`reports.rows.engine_label`) derives
        ``quantity`` from the engine's other outputs."""
        return (split_label(engine)[0], quantity) in self.derived

    def problems(self) -> list[dict[str, Any]]:
        """One entry per (robot, engine) with discrepant or failed cells, with the localised causes."""
        out = []
        for info in self.robots:
            if info.notes.get("error"):
                out.append({"robot": info, "engine": "(robot)", "quantities": [], "verdict": tp.ERROR,
                            "causes": [info.notes["error"]]})
            for engine in self.engines:
                cells = [self.cell(info.label, engine, q) for q in self.quantities]
                bad = [c for c in cells if c and c["verdict"] in (tp.DISCREPANCY, tp.ERROR)]
                if not bad:
                    continue
                findings = info.notes.get("localisation", {}).get(engine, [])
                causes = [f["cause"] + (f" ({f['parameter']})" if f.get("parameter") else "") for f in findings]
                if not causes:
                    causes = sorted({c["message"] for c in bad if c["message"]})[:3]
                verdict = tp.DISCREPANCY if any(c["verdict"] == tp.DISCREPANCY for c in bad) else tp.ERROR
                out.append({"robot": info, "engine": engine, "quantities": [c["quantity"] for c in bad],
                            "verdict": verdict, "causes": causes})
        return out

    def robot_verdict(self, info: RobotInfo, engine: str) -> str:
        """The worst verdict of a robot x engine over the quantities."""
        if info.notes.get("error"):
            return tp.ERROR
        verdicts = {c["verdict"] for q in self.quantities if (c := self.cell(info.label, engine, q))}

        return next((v for v in tp.VERDICT_ORDER if v in verdicts), tp.NOT_AVAILABLE)


def _runs_by_key(df: pd.DataFrame, robot: str) -> dict[tuple[str, str], pd.DataFrame]:
    """The robot's rows with sample >= 0 by (engine label, quantity). The cross-check writes each
    (engine, quantity) as one contiguous block, so each group is a slice of ``df`` (a view,
    no copy); a group split over several runs of rows is concatenated."""
    keep = (df.robot == robot).to_numpy() & (df["sample"].to_numpy() >= 0)
    at = np.flatnonzero(keep)
    if not len(at):
        return {}
    key = group_ids(df, ("engine", "build", "quantity"))[at]
    starts = np.flatnonzero(np.r_[True, (np.diff(key) != 0) | (np.diff(at) != 1)])
    ends = np.r_[starts[1:], len(at)]
    pieces: dict[tuple[str, str], list[pd.DataFrame]] = {}
    for a, b in zip(starts.tolist(), ends.tolist()):
        i = int(at[a])
        label = (engine_label(str(df.engine.iat[i]), str(df.build.iat[i])), str(df.quantity.iat[i]))
        pieces.setdefault(label, []).append(df.iloc[i:int(at[b - 1]) + 1])
    return {k: v[0] if len(v) == 1 else pd.concat(v) for k, v in pieces.items()}


def slugify(label: str, taken: set[str]) -> str:
    """A file-name-safe, unique slug ([a-z0-9-], at most 48 characters) of any robot label."""
    base = re.sub(r"[^a-z0-9]+", "-", label.lower()).strip("-")[:48].strip("-") or "robot"
    slug, k = base, 2
    while slug in taken:
        slug, k = f"{base}-{k}", k + 1
    taken.add(slug)
    return slug


def _load(spec: str) -> tuple[Any, str]:
    from cases.catalog import resolve_robot

    try:
        return resolve_robot(spec), ""
    except Exception as e:  # a robot that failed in the run fails here too: shown, not raised
        return None, f"{type(e).__name__}: {e}".splitlines()[0]


def build_report(out: Path, df: pd.DataFrame, summary: dict[str, Any]) -> Report:
    """Collect the pages' data from the results table and the summary."""
    cells = summary["cells"]
    specs = list(summary["settings"]["robots"])
    notes = list(summary.get("robot_notes", []))
    taken: set[str] = set()
    robots = []
    for i, spec in enumerate(specs):
        note = notes[i] if i < len(notes) else {"robot": spec}
        robot, err = _load(spec)
        robots.append(RobotInfo(i, str(note.get("robot", spec)), spec, slugify(str(note.get("robot", spec)), taken),
                                note, robot, err))
    present = {c["quantity"] for c in cells}
    builds = summary["settings"].get("builds", ["built"])
    engines = list(dict.fromkeys(engine_label(e, b) for e in summary["settings"]["engines"] for b in builds))
    grid = {(c["robot"], engine_label(c["engine"], c.get("build", "built")), c["quantity"]): c for c in cells}
    modelling = [q for q in QUANTITY_ORDER if any(c["quantity"] == q and c["verdict"] == tp.MODELLING
                                                  for c in cells)]
    derived = frozenset((e, q) for e, traits in summary.get("engines", {}).items()
                        for q in traits.get("derived", ()))
    return Report(out, df, summary, robots, [e for e in engines if e != REFERENCE],
                  [q for q in QUANTITY_ORDER if q in present], grid, modelling, derived)
