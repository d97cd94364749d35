"""The HTML report of a run: index.html, one robot-<slug>.html per robot, assets beside them.

Self-contained and offline: report.css and report.js are written into the output folder
(no CDN, no external library); every page reads fully without JavaScript, which only adds
sorting, filtering and the "reproduce any row" form. Jinja2 with autoescaping on: robot
names, file names and messages are data, never markup.

The entry point is :func:`render_report`. The modules, from the bottom up:

- :mod:`~reports.html.model`: the :class:`~reports.html.model.Report` the pages share,
  built from the results table and the summary of :func:`reports.run.assemble`;
- :mod:`~reports.html.section`: the :class:`~reports.html.section.Section` base class;
- :mod:`~reports.html.svgplot`: the error-distribution plots (SVG);
- :mod:`~reports.html.templating`: the Jinja2 environment over ``templates/``;
- :mod:`~reports.html.headline`: the verdict banner of each page;
- :mod:`~reports.html.index_sections`, :mod:`~reports.html.properties` and
  :mod:`~reports.html.robot_sections`: the sections;
- :mod:`~reports.html.pages`: the pages, each with its list of sections, and the writing.
"""

from reports.html.pages import render_report

__all__ = ["render_report"]
