"""The property suite's section of index.html (``robocheck run --properties``).

Renders the summary's ``properties`` entry written by :func:`reports.property_suite.run_suite`:
a grid of property x engine with the robots tried and the outcome, then each failure with
its shrunk counterexample (state, reproducing commands and the robot as a DH table).
"""

from __future__ import annotations

from typing import Any

from reports.html.section import Section


class Properties(Section):
    """Property x engine: robots tried and outcome; each shrunk counterexample as a DH table."""

    id, title, template = "properties", "Property suite", "sec_properties.html"

    def visible(self) -> bool:
        return bool(self.report.summary.get("properties"))

    def context(self) -> dict[str, Any]:
        props = self.report.summary["properties"]
        results = [{**r, "anchor": f"cx-{i}"} for i, r in enumerate(props.get("results", []))]
        engines = list(dict.fromkeys([*props.get("engines", []), *(r["engine"] for r in results)]))
        names = list(dict.fromkeys(r["property"] for r in results))
        grid = {(r["property"], r["engine"]): r for r in results}
        return {"props": props, "engines": engines, "names": names, "grid": grid,
                "failures": [r for r in results if r["outcome"] in ("failed", "error")]}
