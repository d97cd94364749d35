"""The pages of the report and their sections: index.html, one robot-<slug>.html per robot, the assets.

Each page is page.html around a headline (:mod:`reports.html.headline`) and the sections
listed here, in this order: :data:`INDEX_SECTIONS` for index.html, :data:`ROBOT_SECTIONS`
for every robot page. A section that is not visible for the run is left out.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import jinja2
import pandas as pd

from reports.html.headline import headline, robot_headline
from reports.html.index_sections import Matrix, Problems, Settings
from reports.html.model import Report, RobotInfo, build_report
from reports.html.properties import Properties
from reports.html.robot_sections import (
    Description,
    Distributions,
    Localisation,
    Modelling,
    ReproduceAny,
    Verdicts,
    WorstSamples,
)
from reports.html.section import Section
from reports.html.templating import ASSETS, TEMPLATES, environment
from reports.rows import LABEL_COLUMNS

#: The sections of index.html, in page order.
INDEX_SECTIONS: tuple[type[Section], ...] = (Problems, Matrix, Properties, Settings)
#: The sections of every robot page, in page order.
ROBOT_SECTIONS: tuple[type[Section], ...] = (Verdicts, Localisation, Distributions, WorstSamples, ReproduceAny,
                                              Modelling, Description)


def render_page(env: jinja2.Environment, kinds: tuple[type[Section], ...], report: Report,
                robot: RobotInfo | None, title: str, banner: dict[str, Any]) -> str:
    """One page: page.html with the headline ``banner``, a table of contents and the visible sections of
    ``kinds``."""
    sections = [s for s in (k(report, robot) for k in kinds) if s.visible()]
    return env.get_template("page.html").render(
        report=report, robot=robot, title=title, headline=banner,
        sections=[(s, s.render(env)) for s in sections])


def render_index(env: jinja2.Environment, report: Report) -> str:
    """index.html: the run's headline and :data:`INDEX_SECTIONS`."""
    return render_page(env, INDEX_SECTIONS, report, None, "robocheck report", headline(report))


def render_robot_page(env: jinja2.Environment, report: Report, robot: RobotInfo) -> str:
    """robot-<slug>.html: the robot's headline and :data:`ROBOT_SECTIONS`."""
    return render_page(env, ROBOT_SECTIONS, report, robot, f"robocheck: {robot.label}",
                       robot_headline(report, robot))


def _write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def render_report(out: Path, df: pd.DataFrame, summary: dict[str, Any]) -> Path:
    """Write index.html, the robot pages and the assets into ``out``; returns the index's path.

    ``df``: the results table (results.csv); ``summary``: the run's summary
    (:func:`reports.run.assemble`). Robot pages of an earlier run into ``out`` that this run
    has not written are removed.
    """
    # The pages select rows by robot, engine, quantity and verdict over and over: as categories
    # (reports.rows; a no-op for the run's own tables) these comparisons run on integer codes.
    df = df.astype({c: "category" for c in LABEL_COLUMNS if c in df.columns})
    report = build_report(out, df, summary)
    env = environment()
    for name in ASSETS:
        _write(out / name, (TEMPLATES / name).read_text(encoding="utf-8"))
    pages = set()
    for info in report.robots:
        _write(out / info.page, render_robot_page(env, report, info))
        pages.add(info.page)
    for stale in out.glob("robot-*.html"):  # pages of an earlier run into the same folder
        if stale.name not in pages:
            stale.unlink()
    _write(out / "index.html", render_index(env, report))
    return out / "index.html"
