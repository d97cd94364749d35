"""Sections of the report's pages: a base class, two registries, and the index's sections.

A page is a list of sections, each one ``<section id=...>`` with a title, rendered from its
own template with the context it computes. A new part of the report plugs in by
subclassing :class:`Section` and registering it::

    @index_section
    class Properties(Section):
        id, title, template, order = "properties", "Property suite", "sec_properties.html", 50

        def visible(self) -> bool:
            return bool(self.report.summary.get("properties"))

Robot pages (``robot_section``) get the :class:`~reports.html.RobotInfo` as ``self.robot``.
Sections appear in increasing ``order``; those whose :meth:`Section.visible` is False are
left out (and out of the page's table of contents).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import jinja2
from markupsafe import Markup

from reports import tolerances as tp

if TYPE_CHECKING:
    from reports.html import Report, RobotInfo


class Section:
    """One part of a page (see the module docstring)."""

    id: ClassVar[str] = ""
    title: ClassVar[str] = ""
    template: ClassVar[str] = ""
    order: ClassVar[int] = 100

    def __init__(self, report: Report, robot: RobotInfo | None = None) -> None:
        self.report = report
        self.robot = robot

    def visible(self) -> bool:
        return True

    def context(self) -> dict[str, Any]:
        """Template variables besides ``report``, ``robot`` and ``section``."""
        return {}

    def render(self, env: jinja2.Environment) -> Markup:
        html = env.get_template(self.template).render(report=self.report, robot=self.robot, section=self,
                                                      **self.context())
        return Markup(html)


INDEX_SECTIONS: list[type[Section]] = []
ROBOT_SECTIONS: list[type[Section]] = []


def index_section(cls: type[Section]) -> type[Section]:
    """Register a section of index.html."""
    INDEX_SECTIONS.append(cls)
    return cls


def robot_section(cls: type[Section]) -> type[Section]:
    """Register a section of every robot page."""
    ROBOT_SECTIONS.append(cls)
    return cls


def _render_page(env: jinja2.Environment, kinds: list[type[Section]], report: Report, robot: RobotInfo | None,
                 title: str, headline: dict[str, Any]) -> str:
    sections = [s for s in (k(report, robot) for k in sorted(kinds, key=lambda k: k.order)) if s.visible()]
    return env.get_template("page.html").render(
        report=report, robot=robot, title=title, headline=headline,
        sections=[(s, s.render(env)) for s in sections])


def render_index(env: jinja2.Environment, report: Report) -> str:
    import reports.properties  # registers the property-suite section
    import reports.robot_sections  # noqa: F401 - registers the robot page sections

    return _render_page(env, INDEX_SECTIONS, report, None, "robocheck report", headline(report))


def render_robot_page(env: jinja2.Environment, report: Report, robot: RobotInfo) -> str:
    import reports.robot_sections  # noqa: F401

    return _render_page(env, ROBOT_SECTIONS, report, robot, f"robocheck: {robot.label}",
                        robot_headline(report, robot))


# ---------------------------------------------------------------------------------- headline

def headline(report: Report) -> dict[str, Any]:
    """The verdict of the whole run: status (ok | bad | err), a title and a one-line scope."""
    s = report.settings
    problems = report.problems()
    props = report.summary.get("properties") or {}
    failed_props = [p for p in props.get("results", []) if p["outcome"] in ("failed", "error")]
    scope = (f"{len(report.robots)} robots \u00d7 {len(report.engines)} engines ({', '.join(report.engines)}) "
             f"\u00d7 {len(report.quantities)} quantities \u00d7 {s['n_samples']} states, tolerance {s['tol']:g}")
    if any(p["verdict"] == tp.DISCREPANCY for p in problems) or failed_props:
        engines = sorted({p["engine"] for p in problems if p["verdict"] == tp.DISCREPANCY})
        robots = {p["robot"].label for p in problems if p["verdict"] == tp.DISCREPANCY}
        parts = []
        if engines:
            parts.append(f"{', '.join(engines)} disagree{'s' if len(engines) == 1 else ''} with the reference "
                         f"on {len(robots)} of {len(report.robots)} robots")
        if failed_props:
            parts.append(f"{len(failed_props)} property check{'s' if len(failed_props) > 1 else ''} failed")
        return {"status": "bad", "title": "Discrepancies found", "text": "; ".join(parts), "scope": scope}
    if problems:
        return {"status": "err", "title": "Errors", "text": f"{len(problems)} robot \u00d7 engine pairs could not "
                "be checked completely (see below); everything that ran agrees", "scope": scope}
    return {"status": "ok", "title": "All engines agree with the reference",
            "text": "every quantity of every robot is within tolerance" + _largest(report.summary["cells"]),
            "scope": scope}


def _largest(cells: list[dict[str, Any]]) -> str:
    """'; largest relative error 2.1e-13 (robot, engine, quantity)' over the agreeing cells."""
    ok = [c for c in cells if c["verdict"] == tp.AGREES and c["worst_rel_err"] is not None]
    if not ok:
        return ""
    c = max(ok, key=lambda c: c["worst_rel_err"])
    return f"; largest relative error {c['worst_rel_err']:.1e} ({c['robot']}, {c['engine']}, {c['quantity']})"


def robot_headline(report: Report, robot: RobotInfo) -> dict[str, Any]:
    verdicts = {e: report.robot_verdict(robot, e) for e in report.engines}
    bad = [e for e, v in verdicts.items() if v == tp.DISCREPANCY]
    err = [e for e, v in verdicts.items() if v == tp.ERROR]
    scope = f"{report.settings['n_samples']} states, seed {report.settings['seed']}"
    if bad:
        return {"status": "bad", "title": f"{', '.join(bad)} disagree{'s' if len(bad) == 1 else ''} with the "
                "reference", "text": "see the localisation below", "scope": scope}
    if err:
        return {"status": "err", "title": "Errors", "text": f"{', '.join(err)}: see below", "scope": scope}
    cells = [c for c in report.summary["cells"] if c["robot"] == robot.label]
    return {"status": "ok", "title": "All engines agree with the reference", "text": _largest(cells)[2:],
            "scope": scope}


# ---------------------------------------------------------------------------------- index sections

#: Column headers of the matrix (the full names are in the tooltips and in results.csv).
SHORT = {"fk_pos": "fk pos", "fk_rot": "fk rot", "static_torque": "statics"}
SHORT = {q: SHORT.get(q, q) for q in ("fk_pos", "fk_rot", "J", "M", "C", "bias", "g", "tau", "qdd", "static_torque",
                                      "T", "U")}

@index_section
class Problems(Section):
    """What disagrees, on which robot, and the localised cause; links to the robot pages."""

    id, title, template, order = "problems", "What disagrees or failed", "sec_problems.html", 10

    def visible(self) -> bool:
        return bool(self.report.problems())

    def context(self) -> dict[str, Any]:
        return {"problems": self.report.problems()}


@index_section
class Matrix(Section):
    """Robots x (engine x quantity), coloured by verdict, worst relative error in each cell."""

    id, title, template, order = "matrix-section", "Robots \u00d7 quantities \u00d7 engines", "sec_matrix.html", 20

    def context(self) -> dict[str, Any]:
        r = self.report
        rows = []
        for info in r.robots:
            verdicts = [r.robot_verdict(info, e) for e in r.engines]
            mod = [c for q in r.modelling_quantities if (c := r.cell(info.label, "refmodel", q))]
            worst = max(mod, key=lambda c: c["worst_rel_err"] or 0.0, default=None)
            if worst is not None:
                worst = {**worst, "message": "largest in " + worst["quantity"] + "; " + ", ".join(
                    f"{c['quantity']} {c['worst_rel_err']:.2g}" for c in mod)}
            rows.append({"info": info, "ok": all(v in (tp.AGREES, tp.NOT_AVAILABLE) for v in verdicts),
                         "modelling": worst})
        return {"rows": rows, "short": SHORT}


@index_section
class Settings(Section):
    """The run's settings, tolerance policy, versions and output files."""

    id, title, template, order = "settings", "Settings and versions", "sec_settings.html", 90

    def context(self) -> dict[str, Any]:
        import shlex

        s = self.report.settings
        args = ["robocheck", "run", "--robots", ",".join(r.command_spec for r in self.report.robots),
                "--engines", ",".join(s["engines"]), "--n", str(s["n_samples"]), "--seed", str(s["seed"]),
                "--quantities", ",".join(s["quantities"]), "--tol", repr(s["tol"]), "--rotor-model", s["rotor_model"]]
        if self.report.summary.get("properties"):
            args += ["--properties", "--properties-profile", self.report.summary["properties"]["profile"]]
        return {"rerun": shlex.join(args)}
