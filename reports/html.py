"""The HTML report of a run: self-contained (CSS written beside the page), autoescaped.

Index: the matrix robots x quantities x engines coloured by verdict with the worst
relative error in each cell, the run's settings, engine versions, seed and duration,
and per robot the localisation of every discrepancy.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import jinja2
import pandas as pd

from reports import tolerances as tp

CSS_CLASS = {tp.AGREES: "ok", tp.DISCREPANCY: "bad", tp.ERROR: "err", tp.MODELLING: "mod",
             tp.NOT_AVAILABLE: "na"}


def _env() -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.PackageLoader("reports", "templates"),
                              autoescape=jinja2.select_autoescape(["html", "xml"]), undefined=jinja2.StrictUndefined)


def render_report(out: Path, df: pd.DataFrame, summary: dict[str, Any]) -> Path:
    """Write index.html and report.css into ``out``; returns the page's path."""
    import os

    cells = summary["cells"]
    robots = list(dict.fromkeys(c["robot"] for c in cells))
    engines = list(dict.fromkeys(c["engine"] for c in cells if c["engine"] != "refmodel"))
    quantities = [q for q in ("fk_pos", "fk_rot", "J", "M", "C", "bias", "g", "tau", "qdd", "static_torque",
                              "T", "U") if any(c["quantity"] == q for c in cells)]
    grid = {(c["robot"], c["engine"], c["quantity"]): c for c in cells}
    modelling = [c for c in cells if c["verdict"] == tp.MODELLING]
    env = _env()
    html = env.get_template("index.html").render(
        summary=summary, robots=robots, engines=engines, quantities=quantities, grid=grid,
        css=CSS_CLASS, modelling=modelling, notes={n["robot"]: n for n in summary["robot_notes"]},
    )
    page = out / "index.html"
    for name, text in (("report.css", (Path(__file__).parent / "templates" / "report.css").read_text()),
                       ("index.html", html)):
        tmp = out / (name + ".part")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, out / name)
    return page
