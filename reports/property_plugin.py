"""A pytest plugin that records the property suite's results for the report (``-p reports.property_plugin``).

Loaded by :func:`reports.property_suite.run_suite` into the pytest subprocess that runs
``cases.properties``. For every test it records the engine (the ``robocheck_engine_spec``
parameter), the properties the test exercised and how many examples (robots) each ran
(the increase of :data:`cases.properties.harness.EXAMPLES` during the test), the outcome
(passed, failed, skipped) and its message; at the end of the session it writes them as a
JSON list to the file named by the environment variable :data:`ENV`. While it runs, the file
``<that name>.progress`` holds "done total" (tests), for the caller's progress bar.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Generator
from pathlib import Path
from typing import Any

import pytest

ENV = "ROBOCHECK_PROPERTY_RESULTS"
_tests: dict[str, dict[str, Any]] = {}


def _examples() -> dict[tuple[str, str], int]:
    harness = sys.modules.get("cases.properties.harness")
    return dict(getattr(harness, "EXAMPLES", {}))


def _entry(item: pytest.Item) -> dict[str, Any]:
    callspec = getattr(item, "callspec", None)
    engine = callspec.params.get("robocheck_engine_spec", "") if callspec is not None else ""
    return _tests.setdefault(item.nodeid, {"nodeid": item.nodeid, "test": getattr(item, "originalname", item.name),
                                           "engine": str(engine), "examples": {}, "outcome": "not run",
                                           "message": ""})


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item: pytest.Item) -> Generator[None, None, None]:
    before = _examples()
    yield
    entry = _entry(item)
    for (prop, _engine), n in _examples().items():
        if n != before.get((prop, _engine), 0):
            entry["examples"][prop] = entry["examples"].get(prop, 0) + n - before.get((prop, _engine), 0)


def _message(report: pytest.TestReport) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple):  # a skip: (file, line, reason)
        return str(longrepr[2]).removeprefix("Skipped: ")
    crash = getattr(longrepr, "reprcrash", None)
    if crash is not None:
        return str(crash.message)
    return str(longrepr or "")


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> None:
    _entry(item)  # so that tests failing in setup are listed too


def _progress() -> None:
    target = os.environ.get(ENV)
    if target:
        done = sum(t["outcome"] != "not run" for t in _tests.values())
        Path(target + ".progress").write_text(f"{done} {_state['total']}", encoding="utf-8")


_state = {"total": 0}


def pytest_collection_finish(session: pytest.Session) -> None:
    _state["total"] = len(session.items)
    _progress()


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    entry = _tests.get(report.nodeid)
    if entry is None:
        return
    relevant = report.when == "call" or report.outcome != "passed"  # setup/teardown count only when not passed
    if relevant and (entry["outcome"] in ("not run", "passed") or report.outcome == "failed"):
        entry["outcome"] = report.outcome
        entry["message"] = _message(report) if report.outcome != "passed" else ""
        _progress()


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    target = os.environ.get(ENV)
    if target:
        Path(target).write_text(json.dumps(list(_tests.values()), indent=2), encoding="utf-8")
