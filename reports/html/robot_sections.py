"""The sections of a robot page (robot-<slug>.html).

The verdicts (engine x quantity), the localisation of each discrepancy (which link, which
parameter), the error distributions (:mod:`reports.html.svgplot`), the worst samples with
their states and the ``robocheck eval`` commands reproducing them (:mod:`reports.reproduce`),
a form that builds that command for any row, the modelling differences with their size,
and the robot's description (DH table, inertial data). The page lists them in this order
(:data:`reports.html.pages.ROBOT_SECTIONS`).
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from adapters.registry import REFERENCE
from refmodel.state import State
from reports import reproduce
from reports import tolerances as tp
from reports.chunks import RunStates
from reports.html.section import Section
from reports.html.svgplot import StripRow, error_strips
from reports.rows import split_label

if TYPE_CHECKING:
    from reports.html.model import Report, RobotInfo


class RobotSection(Section):
    """A section of a robot page: ``self.robot`` is set, with the robot's rows at hand."""

    robot: RobotInfo

    def __init__(self, report: Report, robot: RobotInfo | None = None) -> None:
        if robot is None:
            raise TypeError(f"{type(self).__name__} is a section of a robot page: it needs the robot")
        super().__init__(report, robot)

    @cached_property
    def rows(self) -> pd.DataFrame:
        """All rows of the robot."""
        df = self.report.df
        return df[df.robot == self.robot.label]

    def rows_of(self, engine: str, quantity: str) -> pd.DataFrame:
        """The per-sample rows of (engine, quantity) (empty when there are none; Report.sample_rows)."""
        got = self.report.sample_rows(self.robot.label).get((engine, quantity))
        return got if got is not None else self.rows.iloc[:0]

    @property
    def states(self) -> State | RunStates | None:
        """The run's states of the robot, None when it cannot be loaded."""
        return self.report.states(self.robot)

    def command(self, engine: str, quantity: str, k: int) -> str:
        """The ``robocheck eval`` command reproducing sample ``k`` of (engine, quantity)."""
        assert self.states is not None
        state = reproduce.state_of(self.states, k, quantity)
        return reproduce.command(self.robot.command_spec, engine, quantity, state,
                                 self.report.settings["rotor_model"])


class Verdicts(RobotSection):
    """This robot's rows of the matrix, one per engine; what the adapters derive and why a
    quantity is not available."""

    id, title, template = "verdicts", "Verdicts", "sec_robot_verdicts.html"

    def context(self) -> dict[str, Any]:
        r, label = self.report, self.robot.label
        # what an adapter derives is the same in both build modes: one line per engine
        derived = {split_label(e)[0]: qs for e in r.engines if (qs := [q for q in r.quantities if r.is_derived(e, q)])}
        unavailable: dict[tuple[str, str], list[str]] = {}  # (engine, reason) -> quantities
        for e in r.engines:
            for q in r.quantities:
                if (c := r.cell(label, e, q)) and c["verdict"] == tp.NOT_AVAILABLE:
                    unavailable.setdefault((e, c["message"] or "not available"), []).append(q)
        return {"has_rows": not self.robot.notes.get("error"),
                "has_modelling": any(r.cell(label, REFERENCE, q) for q in r.modelling_quantities),
                "derived": derived,
                "unavailable": [{"engine": e, "reason": m, "quantities": qs} for (e, m), qs in unavailable.items()]}


class Localisation(RobotSection):
    """The findings of :mod:`reports.localise` per engine, and engines that failed to build."""

    id, title, template = "localisation", "Localisation of the discrepancies", "sec_robot_localisation.html"

    def context(self) -> dict[str, Any]:
        notes = self.robot.notes
        failed = {e: s for e, s in notes.get("engines", {}).items() if s != "built"}
        errors = self.rows[(self.rows.verdict == tp.ERROR) & (self.rows["sample"] >= 0)]
        crashes = errors.groupby(["engine", "quantity"], sort=False, observed=True).agg(
            n=("sample", "size"), first=("sample", "min"), message=("message", "first")).reset_index()
        return {"findings": notes.get("localisation", {}), "failed": failed, "robot_error": notes.get("error", ""),
                "crashes": crashes.to_dict("records")}

    def visible(self) -> bool:
        c = self.context()
        return bool(c["findings"] or c["failed"] or c["robot_error"] or c["crashes"])


def _strip(label: str, g: pd.DataFrame, modelling: bool = False) -> StripRow:
    rel = pd.to_numeric(g.rel_err, errors="coerce").to_numpy(float)
    return StripRow(label, rel, g.verdict.isin([tp.DISCREPANCY, tp.ERROR]).to_numpy(),
                    None if modelling else pd.to_numeric(g.tol, errors="coerce").to_numpy(float))


class Distributions(RobotSection):
    """log10(rel_err) per quantity, one plot per engine, with the tolerance line."""

    id, title, template = "distributions", "Error distributions", "sec_robot_distributions.html"

    def context(self) -> dict[str, Any]:
        plots = []
        for engine in self.report.engines:
            strips = [_strip(f"{q} (derived)" if self.report.is_derived(engine, q) else q, g)
                      for q in self.report.quantities if len(g := self.rows_of(engine, q))]
            if strips:
                plots.append({"engine": engine, "svg": error_strips(
                    strips, title=f"{self.robot.label}: {engine} vs reference, relative error per quantity")})
        mod = {q: g for q in self.report.quantities
               if len(g := self.rows_of(REFERENCE, q)[lambda f: f.verdict == tp.MODELLING])}
        if mod:
            strips = [_strip(q, g, modelling=True) for q, g in mod.items()]
            plots.append({"engine": "modelling difference: full rotor model \u2212 armature model", "svg": error_strips(
                strips, title=f"{self.robot.label}: full rotor model minus armature model")})
        return {"plots": plots}

    def visible(self) -> bool:
        return bool((self.rows["sample"] >= 0).any())


class WorstSamples(RobotSection):
    """Per engine and quantity the worst sample: its state and the command reproducing it."""

    id, title, template = "worst", "Worst samples and how to reproduce them", "sec_robot_worst.html"

    def visible(self) -> bool:
        return self.states is not None and bool(((self.rows["sample"] >= 0) & (self.rows.engine != REFERENCE)).any())

    def context(self) -> dict[str, Any]:
        tables = []
        for engine in (e for e in self.report.engines if e != REFERENCE):
            entries = []
            for q in self.report.quantities:
                g = self.rows_of(engine, q)
                rel = pd.to_numeric(g.rel_err, errors="coerce")
                if not len(g) or not rel.notna().any():
                    continue
                i = rel.idxmax()
                k = int(g.loc[i, "sample"])
                entries.append({"quantity": q, "derived": self.report.is_derived(engine, q), "sample": k,
                                "rel_err": float(rel[i]),
                                "abs_err": float(g.loc[i, "abs_err"]), "tol": float(g.loc[i, "tol"]),
                                "verdict": g.loc[i, "verdict"], "bad": int((g.verdict == tp.DISCREPANCY).sum()),
                                "n": len(g), "state": self._state(k, q),
                                "command": self.command(engine, q, k),
                                "reference": self.command(REFERENCE, q, k)})
            entries.sort(key=lambda e: (e["verdict"] != tp.DISCREPANCY, -e["rel_err"]))
            if entries:
                tables.append({"engine": engine, "index": self.report.engines.index(engine), "entries": entries})
        return {"tables": tables, "needs_path": [e for e in self.report.engines if ":" in e]}

    def _state(self, k: int, quantity: str) -> list[tuple[str, str]]:
        assert self.states is not None
        return [(name, ", ".join(f"{v:.4g}" for v in value))
                for name, value in reproduce.state_of(self.states, k, quantity).items()]


class ReproduceAny(RobotSection):
    """A form (JavaScript) that builds the command of any row from the embedded states."""

    id, title, template = "reproduce", "Reproduce any row", "sec_robot_reproduce.html"

    def visible(self) -> bool:
        return self.states is not None and bool((self.rows["sample"] >= 0).any())

    def context(self) -> dict[str, Any]:
        assert self.states is not None
        # a run of many chunks: its first chunk's states
        embedded = self.states.head if isinstance(self.states, RunStates) else self.states
        data = {"robot": self.robot.command_spec, "rotor_model": self.report.settings["rotor_model"],
                "engines": [REFERENCE, *self.report.engines], "quantities": self.report.quantities,
                "extra": reproduce.EXTRA, "states": reproduce.states_json(embedded)}
        return {"data": data, "n": len(embedded), "of": len(self.states)}


class Modelling(RobotSection):
    """Declared modelling differences (full rotor model vs armature) with their size."""

    id, title, template = "modelling", "Modelling differences", "sec_robot_modelling.html"

    def visible(self) -> bool:
        return bool((self.rows.verdict == tp.MODELLING).any())

    def context(self) -> dict[str, Any]:
        mod = self.rows[self.rows.verdict == tp.MODELLING]
        entries = []
        for q in self.report.quantities:
            g = mod[mod.quantity == q]
            if len(g):
                rel = pd.to_numeric(g.rel_err, errors="coerce")
                entries.append({"quantity": q, "rel_err": float(rel.max()),
                                "abs_err": float(pd.to_numeric(g.abs_err, errors="coerce").max()),
                                "median": float(rel.median()), "message": g.message.iloc[0]})
        return {"entries": entries}


class Description(RobotSection):
    """The robot as the harness read it: source, DH table or joint list, inertial data."""

    id, title, template = "robot", "The robot", "sec_robot_description.html"

    def context(self) -> dict[str, Any]:
        r = self.robot.robot
        if r is None:
            return {"r": None, "links": [], "dh": None, "dh_rows": [], "cond": None}
        links = [{"i": i + 1, "joint": j.name, "kind": j.kind, "mass": lk.inertial.mass,
                  "com": np.asarray(lk.inertial.com).tolist(), "inertia": np.diag(lk.inertial.inertia).tolist(),
                  "limits": j.limits, "rotor": j.rotor} for i, (j, lk) in enumerate(zip(r.joints, r.links))]
        dh_rows = [{**lk, "joint": row.joint, "a": row.a, "alpha": row.alpha, "d": row.d, "theta": row.theta}
                   for row, lk in zip(r.dh, links)] if r.dh else []
        return {"r": r, "links": links, "dh": r.dh, "dh_rows": dh_rows,
                "cond": self.robot.notes.get("cond_M_max")}
