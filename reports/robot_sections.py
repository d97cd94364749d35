"""The sections of a robot page (robot-<slug>.html).

In order: the verdicts (engine x quantity), the localisation of each discrepancy (which
link, which parameter), the error distributions (:mod:`reports.svgplot`), the worst
samples with their states and the ``robocheck eval`` commands reproducing them
(:mod:`reports.reproduce`), a form that builds that command for any row, the modelling
differences with their size, and the robot's description (DH table, inertial data).
"""

from __future__ import annotations

from functools import cached_property
from typing import Any

import numpy as np
import pandas as pd

from refmodel.state import State
from reports import reproduce
from reports import tolerances as tp
from reports.sections import Section, robot_section
from reports.svgplot import StripRow, error_strips

REFERENCE = "refmodel"


class RobotSection(Section):
    """A section of a robot page: ``self.robot`` is set, with the robot's rows at hand."""

    @cached_property
    def rows(self) -> pd.DataFrame:
        df = self.report.df
        assert self.robot is not None
        return df[df.robot == self.robot.label]

    def rows_of(self, engine: str, quantity: str) -> pd.DataFrame:
        """The per-sample rows of (engine, quantity) (empty when there are none; Report.sample_rows)."""
        assert self.robot is not None
        got = self.report.sample_rows(self.robot.label).get((engine, quantity))
        return got if got is not None else self.rows.iloc[:0]

    @property
    def states(self) -> State | None:
        return self.report.states(self.robot) if self.robot else None

    def command(self, engine: str, quantity: str, k: int) -> str:
        assert self.robot is not None and self.states is not None
        state = reproduce.state_of(self.states, k, quantity)
        return reproduce.command(self.robot.command_spec, engine, quantity, state,
                                 self.report.settings["rotor_model"])


@robot_section
class Verdicts(RobotSection):
    """This robot's line of the matrix, one row per engine."""

    id, title, template, order = "verdicts", "Verdicts", "sec_robot_verdicts.html", 10

    def context(self) -> dict[str, Any]:
        label = self.robot.label  # type: ignore[union-attr]
        return {"has_rows": not self.robot.notes.get("error"),  # type: ignore[union-attr]
                "has_modelling": any(self.report.cell(label, REFERENCE, q) for q in self.report.modelling_quantities)}


@robot_section
class Localisation(RobotSection):
    """The findings of :mod:`reports.localise` per engine, and engines that failed to build."""

    id, title, template, order = "localisation", "Localisation of the discrepancies", "sec_robot_localisation.html", 20

    def context(self) -> dict[str, Any]:
        notes = self.robot.notes  # type: ignore[union-attr]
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


@robot_section
class Distributions(RobotSection):
    """log10(rel_err) per quantity, one plot per engine, with the tolerance line."""

    id, title, template, order = "distributions", "Error distributions", "sec_robot_distributions.html", 30

    def context(self) -> dict[str, Any]:
        plots = []
        for engine in self.report.engines:
            strips = [_strip(q, g) for q in self.report.quantities if len(g := self.rows_of(engine, q))]
            if strips:
                plots.append({"engine": engine, "svg": error_strips(
                    strips, title=f"{self.robot.label}: {engine} vs reference, relative error per quantity")})  # type: ignore[union-attr]
        mod = {q: g for q in self.report.quantities
               if len(g := self.rows_of(REFERENCE, q)[lambda f: f.verdict == tp.MODELLING])}
        if mod:
            strips = [_strip(q, g, modelling=True) for q, g in mod.items()]
            plots.append({"engine": "modelling difference: full rotor model \u2212 armature model", "svg": error_strips(
                strips, title=f"{self.robot.label}: full rotor model minus armature model")})  # type: ignore[union-attr]
        return {"plots": plots}

    def visible(self) -> bool:
        return bool((self.rows["sample"] >= 0).any())


@robot_section
class WorstSamples(RobotSection):
    """Per engine and quantity the worst sample: its state and the command reproducing it."""

    id, title, template, order = "worst", "Worst samples and how to reproduce them", "sec_robot_worst.html", 40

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
                entries.append({"quantity": q, "sample": k, "rel_err": float(rel[i]),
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


@robot_section
class ReproduceAny(RobotSection):
    """A form (JavaScript) that builds the command of any row from the embedded states."""

    id, title, template, order = "reproduce", "Reproduce any row", "sec_robot_reproduce.html", 50

    def visible(self) -> bool:
        return self.states is not None and bool((self.rows["sample"] >= 0).any())

    def context(self) -> dict[str, Any]:
        assert self.states is not None and self.robot is not None
        data = {"robot": self.robot.command_spec, "rotor_model": self.report.settings["rotor_model"],
                "engines": [REFERENCE, *self.report.engines], "quantities": self.report.quantities,
                "extra": reproduce.EXTRA, "states": reproduce.states_json(self.states)}
        return {"data": data, "n": len(self.states)}


@robot_section
class Modelling(RobotSection):
    """Declared modelling differences (full rotor model vs armature) with their size."""

    id, title, template, order = "modelling", "Modelling differences", "sec_robot_modelling.html", 60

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


@robot_section
class Description(RobotSection):
    """The robot as the harness read it: source, DH table or joint list, inertial data."""

    id, title, template, order = "robot", "The robot", "sec_robot_description.html", 70

    def context(self) -> dict[str, Any]:
        r = self.robot.robot  # type: ignore[union-attr]
        if r is None:
            return {"r": None, "links": [], "dh": None, "dh_rows": [], "cond": None}
        links = [{"i": i + 1, "joint": j.name, "kind": j.kind, "mass": lk.inertial.mass,
                  "com": np.asarray(lk.inertial.com).tolist(), "inertia": np.diag(lk.inertial.inertia).tolist(),
                  "limits": j.limits, "rotor": j.rotor} for i, (j, lk) in enumerate(zip(r.joints, r.links))]
        dh_rows = [{**lk, "joint": row.joint, "a": row.a, "alpha": row.alpha, "d": row.d, "theta": row.theta}
                   for row, lk in zip(r.dh, links)] if r.dh else []
        return {"r": r, "links": links, "dh": r.dh, "dh_rows": dh_rows,
                "cond": self.robot.notes.get("cond_M_max")}  # type: ignore[union-attr]
