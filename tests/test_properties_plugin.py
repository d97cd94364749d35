"""The pytest plugin end to end, as another project's CI uses it: ``pytest --pyargs
cases.properties --robocheck-engine module:attribute`` in a fresh process, with the
worked-example adapter of docs/properties.md (extracted from the document, so the
documentation cannot drift), JUnit XML, a failing engine and a bad engine spec."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "properties.md"


def example_adapter() -> str:
    text = DOC.read_text(encoding="utf-8")
    m = re.search(r"<!-- example: mypkg/adapter.py -->\n```python\n(.*?)```", text, re.S)
    assert m, "docs/properties.md lost its worked example"
    return m.group(1)


def run_suite(tmp_path: Path, *args: str, pythonpath: list[Path]) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env.pop("HYPOTHESIS_PROFILE", None)
    env.pop("ROBOCHECK_COUNTEREXAMPLES", None)
    env["PYTHONPATH"] = os.pathsep.join(str(p) for p in [*pythonpath, ROOT])
    cmd = [sys.executable, "-m", "pytest", "--pyargs", "cases.properties", "-p", "no:cacheprovider",
           "--hypothesis-profile=dev", "-q", *args]
    return subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)


def test_third_party_adapter_runs_the_suite_with_junit_output(tmp_path):
    pytest.importorskip("pinocchio")
    pkg = tmp_path / "mypkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "adapter.py").write_text(example_adapter())
    report = tmp_path / "report.xml"
    res = run_suite(tmp_path, "--robocheck-engine", "mypkg.adapter:MyEngine", f"--junitxml={report}",
                    pythonpath=[tmp_path])
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-2000:]
    assert "13 passed, 1 skipped" in res.stdout
    assert "robocheck property suite" in res.stdout and "wall time" in res.stdout
    assert re.search(r"Bdot_minus_2C_skew\s+skip", res.stdout)
    suite = ET.parse(report).getroot().find("testsuite")
    cases = suite.findall("testcase")
    assert len(cases) == 14
    skipped = [c for c in cases if c.find("skipped") is not None]
    assert len(skipped) == 1 and "no Coriolis matrix" in skipped[0].find("skipped").get("message")
    assert all("[mypkg.adapter:MyEngine]" in c.get("name") for c in cases)


def test_failing_engine_exits_1_with_counterexample_and_command_in_junit(tmp_path):
    report = tmp_path / "report.xml"
    out = tmp_path / "ce"
    res = run_suite(tmp_path, "--robocheck-engine", "faulty_engine:WrenchSign", "-k", "virtual_work",
                    f"--junitxml={report}", f"--robocheck-counterexamples={out}", pythonpath=[ROOT / "tests"])
    assert res.returncode == 1, res.stdout[-3000:]
    failure = ET.parse(report).getroot().find("testsuite").find("testcase").find("failure")
    assert failure is not None
    text = failure.text or ""
    assert "property virtual_work fails on engine 'faulty_engine:WrenchSign'" in text
    command = re.search(r"reproduce: (robocheck eval \S+ --engine faulty_engine:WrenchSign .*)", text)
    assert command, text[:2000]
    assert (out / "virtual_work-faulty_engine_WrenchSign.toml").is_file()
    assert (out / "virtual_work-faulty_engine_WrenchSign.json").is_file()


def test_bad_engine_spec_is_a_usage_error_naming_it(tmp_path):
    res = run_suite(tmp_path, "--robocheck-engine", "nosuchpkg.adapter:Engine", pythonpath=[])
    assert res.returncode == 4
    assert "--robocheck-engine nosuchpkg.adapter:Engine" in res.stderr
    assert "Traceback" not in res.stderr


def test_a_counterexample_with_non_finite_values_is_strict_json(tmp_path, monkeypatch):
    """An engine that returns NaN gives infinite errors: the counterexample's JSON must still be
    JSON (no NaN/Infinity tokens, which json.loads of other languages refuse), the values kept
    as the strings "nan"/"inf"."""
    import json

    import numpy as np

    from cases.catalog import resolve_robot
    from cases.properties import counterexamples

    monkeypatch.setattr(counterexamples, "directory_option", str(tmp_path))
    robot = resolve_robot("planar_2r")
    counterexamples.write_counterexample("B_symmetric_positive_definite", "pinocchio", robot,
                                         {"q": np.array([0.1, 0.2])}, ("M",),
                                         record={"comparisons": [{"error": np.inf, "value": [np.nan, 1.0]}]})
    text = next(tmp_path.glob("*.json")).read_text()
    data = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c} in {text}"))
    assert data["comparisons"] == [{"error": "inf", "value": ["nan", 1.0]}]
    assert data["state"] == {"q": [0.1, 0.2]}
