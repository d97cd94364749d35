"""The base class of the report's sections: one ``<section id=...>`` of a page.

A page is a list of sections; each has an id (the anchor), a title (its heading and its
entry in the page's table of contents) and a template, rendered with ``report``, ``robot``
and ``section`` plus the variables its :meth:`Section.context` computes. A section whose
:meth:`Section.visible` is False is left out of the page and of its table of contents.

A new part of the report is a subclass listed in the page's tuple of sections
(:data:`reports.html.pages.INDEX_SECTIONS` or :data:`~reports.html.pages.ROBOT_SECTIONS`)::

    class Properties(Section):
        id, title, template = "properties", "Property suite", "sec_properties.html"

        def visible(self) -> bool:
            return bool(self.report.summary.get("properties"))

Sections of a robot page get its :class:`~reports.html.model.RobotInfo` as ``self.robot``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import jinja2
from markupsafe import Markup

if TYPE_CHECKING:
    from reports.html.model import Report, RobotInfo


class Section:
    """One part of a page (see the module docstring)."""

    id: ClassVar[str] = ""
    title: ClassVar[str] = ""
    template: ClassVar[str] = ""

    def __init__(self, report: Report, robot: RobotInfo | None = None) -> None:
        self.report = report
        self.robot = robot

    def visible(self) -> bool:
        """Whether the page shows this section."""
        return True

    def context(self) -> dict[str, Any]:
        """Template variables besides ``report``, ``robot`` and ``section``."""
        return {}

    def render(self, env: jinja2.Environment) -> Markup:
        """The section's body: its template rendered with its context."""
        html = env.get_template(self.template).render(report=self.report, robot=self.robot, section=self,
                                                      **self.context())
        return Markup(html)
