"""The templates' Jinja2 environment: autoescape on, strict undefined, the report's filters and globals.

The templates, report.css and report.js are package data in :data:`TEMPLATES`. Robot
names, file names and messages are data, never markup: every variable is escaped unless a
section hands over :class:`markupsafe.Markup` (its own rendered template, an SVG plot).
"""

from __future__ import annotations

import functools
from pathlib import Path

import jinja2

from adapters.registry import REFERENCE
from reports import tolerances as tp
from reports.summary import DERIVED

#: The folder of the templates and the assets.
TEMPLATES = Path(__file__).parent / "templates"
#: Files copied beside the pages.
ASSETS = ("report.css", "report.js")
#: CSS class of each verdict (the templates' ``css``).
CSS_CLASS = {tp.AGREES: "ok", tp.DISCREPANCY: "bad", tp.ERROR: "err", tp.MODELLING: "mod",
             tp.NOT_AVAILABLE: "na"}


def sci(x: float | None, digits: int = 0) -> str:
    """Compact scientific notation (3e-15, 2.79e-1), plain between 1 and 1000 (11.7), 0, inf, or a dash."""
    if x is None or x != x:
        return "\u2013"
    if x == 0:
        return "0"
    if x == float("inf"):
        return "inf"
    if digits and 1 <= abs(x) < 1000:
        return f"{x:.{digits + 1}g}"
    return f"{x:.{digits}e}".replace("e-0", "e-").replace("e+0", "e+").replace("e+", "e")


@functools.cache
def environment() -> jinja2.Environment:
    """The templates' environment, built once per process (jinja2 compiles each template on
    first use, ~10 ms each, and re-reads it only when its file changes)."""
    env = jinja2.Environment(loader=jinja2.PackageLoader("reports.html", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "xml"]),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters["sci"] = sci
    env.globals["css"] = CSS_CLASS
    env.globals["reference"] = REFERENCE
    env.globals["derived_note"] = DERIVED
    return env
