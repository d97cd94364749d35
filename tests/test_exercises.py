"""Exercises and their checker (cases/exercises/, robocheck exercise).

Expected values: the bundled correct answers are typed from the seeds' closed forms
(Siciliano's T_3^0, J of the planar arm, the ZYZ inverse of the wrist; De Luca's B, C, g in
a_1..a_5 and the answers to Q1..Q4) or derived by hand (Stanford m_11, see the answer file);
each wrong answer carries one typical mistake, so the entry it must flag and the hint it
should get are known from its construction. The exercise models themselves are checked
against the numeric reference (Jacobian-based Lagrange, a different algorithm from the
symbolic moving frames) at the bundled robots' numbers, and the 2R model against
refmodel.symbolic.deluca_2r.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from cases.catalog import resolve_robot
from cases.exercises.answer_files import load_answer
from cases.exercises.budget import AnswerBudget, expanded_size, space_sizes
from cases.exercises.checking import check_answer, format_result
from cases.exercises.evaluation import to_sympy
from cases.exercises.hints import factor_hint, matrix_hint
from cases.exercises.hints import show as hints_show
from cases.exercises.loading import ANSWERS_DIR, EXERCISES_DIR, ExerciseError, exercise_names, load_exercise
from cases.exercises.parser import AnswerError, Namespace, parse_expression
from cases.exercises.reference import Reference
from cases.exercises.results import CORRECT, MISSING, NOT_CHECKED, NUMERIC, SYMBOLIC, WRONG
from cases.exercises.trig_canonical import canonical, is_zero, simplify_is_zero
from refmodel import coriolis, jacobians, kinematics, lagrange
from refmodel import symbolic as rs

ROOT = Path(__file__).resolve().parents[1]
EXERCISES = exercise_names()


def check(name: str, seed: int = 0):
    exercise = name.split(".")[0]
    return check_answer(load_answer(ANSWERS_DIR / f"{name}.toml", load_exercise(exercise)), seed=seed)


def robocheck(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "reports.cli", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=600)


# --------------------------------------------------------------------------- bundled files


def test_the_bundled_exercises_include_the_seed_exercises():
    assert {"dh_fk_anthropomorphic", "jacobian_planar_3r", "ik_spherical_wrist", "dynamics_deluca_2r",
            "stanford_m11", "deluca_q1", "deluca_q2", "deluca_q3", "deluca_q4"} <= set(EXERCISES)


@pytest.mark.parametrize("name", EXERCISES)
def test_every_exercise_has_a_correct_and_three_wrong_answers(name):
    ex = load_exercise(name)
    assert ex.title and ex.source and ex.task.strip()
    assert (ANSWERS_DIR / f"{name}.toml").is_file()
    assert len(list(ANSWERS_DIR.glob(f"{name}.wrong_*.toml"))) >= 3


@pytest.mark.parametrize("name", EXERCISES)
def test_bundled_correct_answer_passes(name):
    res = check(name)
    assert res.ok, format_result(res)
    for e in res.entries:
        assert e.verdict in (CORRECT, NOT_CHECKED)
        ex = load_exercise(name)
        if ex.entry(e.key).kind in ("matrix", "dh_table", "factorisation") and name != "ik_spherical_wrist":
            assert e.method == SYMBOLIC, (e.key, e.method)  # trigonometric polynomials: decided exactly


#: wrong answer -> {entry: piece of the hint (or None: any message)}; all other entries are correct
WRONG_ANSWERS: dict[str, dict[str, str | None]] = {
    "dynamics_deluca_2r.wrong_sign": {"C": "opposite sign"},
    "dynamics_deluca_2r.wrong_missing_term": {"B": "missing parallel-axis term m2 d2^2"},
    "dynamics_deluca_2r.wrong_factor": {"B": "the term 2 a2 c2 is written a2 c2", "g": "differs by a factor 2"},
    "dynamics_deluca_2r.wrong_transposed": {"C": "transposed"},
    "dh_fk_anthropomorphic.wrong_sign": {"dh": "alpha is -pi/2, expected pi/2", "T30": "opposite sign"},
    "dh_fk_anthropomorphic.wrong_missing_term": {"T30": "missing term a2 s2"},
    "dh_fk_anthropomorphic.wrong_swapped": {"dh": "a and d swapped", "T30": "rotation part is transposed"},
    "jacobian_planar_3r.wrong_sign": {"J": "opposite sign"},
    "jacobian_planar_3r.wrong_missing_term": {"J": "missing term -a3 s123"},
    "jacobian_planar_3r.wrong_transposed": {"J": "transposed"},
    "jacobian_planar_3r.wrong_factor": {"J": "differs by a factor 2"},
    "ik_spherical_wrist.wrong_sign": {"solutions": "theta_6: off by pi"},
    "ik_spherical_wrist.wrong_missing": {"solutions": "missing a reference solution (1 of 2 given)"},
    "ik_spherical_wrist.wrong_transposed": {"solutions": "reaches R^T instead of R"},
    "ik_spherical_wrist_numeric.wrong_sign": {"solutions": "theta_5: opposite sign"},
    "ik_spherical_wrist_numeric.wrong_missing": {"solutions": "missing a reference solution"},
    "ik_spherical_wrist_numeric.wrong_swapped": {"solutions": "theta_4 and theta_6 swapped"},
    "stanford_m11.wrong_missing_term": {"m11": None, "m11_link2": "missing terms m2 cy2^2, 2 m2 d2 cy2"},
    "stanford_m11.wrong_sign": {"m11": None, "m11_link4": "yours - reference = "},
    "stanford_m11.wrong_factor": {"m11": None, "m11_link1": "differs by a factor 2"},
    "stanford_m11.wrong_swapped": {"m11": None, "m11_link4": None},
    "deluca_q1.wrong_degenerate": {"condition": "every alternative is degenerate"},
    "deluca_q1.wrong_condition": {"condition": "does not make a2 vanish", "B": "extra term 2 a2 c2"},
    "deluca_q1.wrong_missing_term": {"c": "should be 0"},
    "deluca_q2.wrong_insufficient": {"condition": "does not make a4 vanish"},
    "deluca_q2.wrong_sign": {"condition": "does not make a4 vanish"},
    "deluca_q2.wrong_degenerate": {"condition": "degenerate", "g": "should be 0"},
    "deluca_q3.wrong_not_sufficient": {"positive_definite": "does not imply B(q) positive definite",
                                       "diagonal": "does not imply b_ii(q) > 0"},
    "deluca_q3.wrong_missing_term": {"positive_definite": "does not imply"},
    "deluca_q3.wrong_too_strong": {"positive_definite": "stronger than B(q) positive definite"},
    "deluca_q4.wrong_swapped": {"S_skew": "not skew-symmetric", "S_not_skew": "does satisfy the property"},
    "deluca_q4.wrong_sign": {"S_skew": "(S qd)[2] differs from c[2]"},
    "deluca_q4.wrong_transposed": {"S_skew": "differs from c", "S_not_skew": "differs from c"},
}


def test_every_bundled_wrong_answer_is_in_the_table():
    files = {p.stem for p in ANSWERS_DIR.glob("*.wrong_*.toml")}
    assert files == set(WRONG_ANSWERS)


@pytest.mark.parametrize("name", sorted(WRONG_ANSWERS))
def test_wrong_answer_flags_the_right_entry_with_a_counterexample(name):
    res = check(name)
    expected = WRONG_ANSWERS[name]
    assert not res.ok
    for e in res.entries:
        if e.key not in expected:
            assert e.verdict in (CORRECT, NOT_CHECKED), (name, e.key, format_result(res))
            continue
        assert e.verdict == WRONG, (name, e.key, format_result(res))
        assert e.wrong_findings, (name, e.key)
        f0 = e.wrong_findings[0]
        if not f0.message.startswith("every alternative is degenerate"):
            assert any(f.counterexample for f in e.wrong_findings), (name, e.key)
        hint = expected[e.key]
        if hint is not None:
            texts = [f.message for f in e.wrong_findings] + e.notes
            assert any(hint in t for t in texts), (name, e.key, hint, texts)


def test_counterexamples_are_true_counterexamples():
    """The values printed for a wrong B[1,1] are those of the seed's formula at that sample."""
    res = check("dynamics_deluca_2r.wrong_missing_term")
    f = res.entry("B").wrong_findings[0]
    where, values = f.counterexample.removeprefix("at ").split(": ")
    v = {k: float(x) for k, x in (kv.split("=") for kv in where.split(", "))}
    got = {k: float(x) for k, x in (part.split(" ") for part in values.split(", "))}
    a1 = v["I_c1zz"] + v["m1"] * v["d1"] ** 2 + v["I_c2zz"] + v["m2"] * v["d2"] ** 2 + v["m2"] * v["l1"] ** 2
    a2 = v["m2"] * v["l1"] * v["d2"]
    ref = a1 + 2 * a2 * np.cos(v["q2"])
    yours = ref - v["m2"] * v["d2"] ** 2
    np.testing.assert_allclose([got["reference"], got["yours"]], [ref, yours], rtol=1e-4)  # printed to 6 digits


# --------------------------------------------------------------------------- the Stanford arm's m11


def test_stanford_memo_transcription_result():
    """The JPL memo's m_11 as printed in the seed, mapped onto Siciliano's frames (see the answer
    file): links 1, 2, 3 and 6 agree symbolically; link 4's rotational coefficients cannot be
    right in any frame (their sum, the value for k_411 = k_422 = k_433 = k, is 1/2 (1 + c2^2 +
    s4^2) instead of 1), and link 5 differs by the single cross term 2 zbar5 r3 s2 (s4 c4 - c2 s4) s5
    (the memo's 's th2 s th4 c th4 s th5' where link 6's analogous term has 's th2 c th2 s th4 s th5')."""
    res = check("stanford_m11.jpl_memo")
    verdict = {e.key: e.verdict for e in res.entries}
    assert verdict == {"m11": WRONG, "m11_link1": CORRECT, "m11_link2": CORRECT, "m11_link3": CORRECT,
                       "m11_link4": WRONG, "m11_link5": WRONG, "m11_link6": CORRECT}
    assert all(e.method == SYMBOLIC for e in res.entries)
    msg5 = res.entry("m11_link5").wrong_findings[0].message
    assert msg5 == "yours - reference = -2 m5 cz5 q3 s2 c4 s5 (c2 + s4)"


# --------------------------------------------------------------------------- exercise models vs refmodel


def _instance(name: str):
    ex = load_exercise(name)
    inst = ex.model.instance
    if inst is None:
        return None
    ref = Reference(ex)
    subs = {ref.symbols[k]: sp.Float(v) for k, v in inst["values"].items()}
    return ex, ref, subs, resolve_robot(inst["robot"])


@pytest.mark.parametrize("name", [n for n in EXERCISES if load_exercise(n).model.instance])
def test_exercise_model_agrees_with_the_bundled_robot(name):
    ex, ref, subs, robot = _instance(name)
    rng = np.random.default_rng(11)
    for spec in ex.entries:
        if spec.kind != "matrix" or spec.space != "physical":
            continue
        M = ref.matrix(spec).xreplace(subs)
        syms = list(ref.q) + list(ref.qd)
        f = sp.lambdify(syms, M, "numpy")
        for _ in range(5):
            q = rng.uniform(-np.pi, np.pi, robot.n)
            if "prismatic" in robot.kinds:
                q[list(robot.kinds).index("prismatic")] = rng.uniform(0.3, 1.2)
            qd = rng.uniform(-1, 1, robot.n)
            got = np.asarray(f(*q, *qd), dtype=float)
            rows = [k - 1 for k in spec.rows] if spec.rows else slice(None)
            cols = [k - 1 for k in spec.cols] if spec.cols else slice(None)
            if spec.quantity == "fk":
                want = kinematics.fk(robot, q)
            elif spec.quantity == "J":
                want = jacobians.jacobian(robot, q)
            elif spec.quantity == "B":
                want = lagrange.inertia_matrix(robot, q)
            elif spec.quantity == "B_link":
                lj = lagrange.link_jacobians(robot, q)
                k = spec.link - 1
                J, R = lj.J[k], lj.R[k]
                inert = robot.links[k].inertial
                want = inert.mass * J[:3].T @ J[:3] + J[3:].T @ R @ inert.inertia @ R.T @ J[3:]
            elif spec.quantity == "C":
                want = coriolis.coriolis_matrix(robot, q, qd)
            elif spec.quantity == "g":
                want = lagrange.gravity(robot, q)[:, None]
            else:
                raise AssertionError(spec.quantity)
            want = np.asarray(want)[rows][:, cols] if want.ndim == 2 else want
            np.testing.assert_allclose(got, want, atol=1e-9, err_msg=f"{name}: {spec.key} at q = {q}")


def test_deluca_model_equals_refmodel_symbolic_deluca_2r():
    ex = load_exercise("dynamics_deluca_2r")
    ref = Reference(ex)
    dl = rs.deluca_2r()
    qs = list(ref.q)
    # the same closed forms in a_1..a_5 (symbols of the two models are matched by name)
    for key, theirs in (("B", dl.regrouped.B), ("C", dl.regrouped.C), ("g", dl.regrouped.g)):
        ours = ref.to_space(ref.full(key), type(ex.entry(key))(key=key, kind="matrix", space="coefficients"))
        theirs = theirs.xreplace({s: ref.symbols[s.name] for s in theirs.free_symbols if s.name in ref.symbols})
        for a, b in zip(ours, theirs):
            assert is_zero(a - b, qs), (key, a, b)


# --------------------------------------------------------------------------- canonical form and hints


def test_canonical_form_decides_trigonometric_identities():
    q1, q2, q3 = sp.symbols("q1:4", real=True)
    a, b = sp.symbols("a b", positive=True)
    qs = [q1, q2, q3]
    s, c = sp.sin, sp.cos
    assert is_zero(s(q1) ** 2 + c(q1) ** 2 - 1, qs)
    assert is_zero(c(q1 + q2) - c(q1) * c(q2) + s(q1) * s(q2), qs)
    assert is_zero(s(2 * q1 - q3) - 2 * s(q1) * c(q1) * c(q3) + (c(q1) ** 2 - s(q1) ** 2) * s(q3), qs)
    assert is_zero(s(q1 + sp.pi / 2) - c(q1), qs)
    assert is_zero(c(q1 + sp.pi / 3) - c(q1) / 2 + sp.sqrt(3) * s(q1) / 2, qs)
    assert is_zero(a / (a + b) + b / (a + b) - 1, qs)
    assert is_zero(a * s(q2) ** 4 - a * (1 - c(q2) ** 2) ** 2, qs)
    assert is_zero(s(q1) ** 2 - c(q1) ** 2, qs) is False
    assert is_zero(s(q1) * c(q1), qs) is False
    assert canonical(sp.atan2(q1, q2), qs) is None  # outside the decidable class
    assert canonical(s(a * q1), qs) is None
    assert canonical(s(q1) / c(q1), qs) is None
    assert simplify_is_zero(s(q1) / c(q1) - sp.tan(q1)) is True  # outside the class, proven by simplify


def test_numeric_hints():
    rng = np.random.default_rng(0)
    r = rng.uniform(-2, 2, 20)
    assert factor_hint(-r, r, 1e-9) == "opposite sign"
    assert factor_hint(2 * r, r, 1e-9) == "differs by a factor 2 (yours = 2 x reference)"
    assert factor_hint(r / 2, r, 1e-9) == "differs by a factor 1/2 (yours = 1/2 x reference)"
    assert factor_hint(r + 1, r, 1e-9) is None
    assert factor_hint(r, 0 * r, 1e-9) == "should be 0"
    R = rng.uniform(-1, 1, (3, 3, 10))
    T = np.swapaxes(R, 0, 1)
    ok = np.abs(T - R).max(axis=-1) < 1e-12
    assert matrix_hint(T, R, ok, 1e-9).startswith("transposed")
    S = R.copy()
    S[0, 1], S[2, 2] = R[2, 2], R[0, 1]
    ok = np.abs(S - R).max(axis=-1) < 1e-12
    assert matrix_hint(S, R, ok, 1e-9) == "entries [1,2] and [3,3] swapped"
    S = R[[1, 0, 2]]
    ok = np.abs(S - R).max(axis=-1) < 1e-12
    assert matrix_hint(S, R, ok, 1e-9) == "rows 1 and 2 swapped"


# --------------------------------------------------------------------------- semantics of the checks


def _answer(tmp_path: Path, exercise: str, body: str) -> Path:
    p = tmp_path / "answer.toml"
    p.write_text(f'exercise = "{exercise}"\n{body}', encoding="utf-8")
    return p


def test_degenerate_alternative_next_to_a_valid_one_is_a_note(tmp_path):
    p = _answer(tmp_path, "deluca_q1", '[answer]\ncondition = "d2 = 0 or m2 = 0 or l1 = 0"\n')
    res = check_answer(load_answer(p, load_exercise("deluca_q1")))
    e = res.entry("condition")
    assert e.verdict == CORRECT
    assert sum("degenerate" in n for n in e.notes) == 2
    assert {x.verdict for x in res.entries if x.key != "condition"} == {MISSING}


def test_conditions_may_be_written_in_several_equivalent_ways(tmp_path):
    for cond in ('"d2 = 0 and d1 = -m2 l1 / m1"', '["m2 d2 = 0", "m1 d1 + m2 l1 = 0"]', '"0 = d2 and m2 l1 = -m1 d1"'):
        p = _answer(tmp_path, "deluca_q2", f"[answer]\ncondition = {cond}\n")
        assert check_answer(load_answer(p, load_exercise("deluca_q2"))).entry("condition").verdict == CORRECT, cond
    for cond in ('"a3 > 0 and a1 a3 > a3^2 + a2^2"', '"0 < a3 and (a1 - a3) a3 - a2^2 > 0 and a1 > 2 abs(a2)"'):
        p = _answer(tmp_path, "deluca_q3", f"[answer]\npositive_definite = {cond}\n")
        assert check_answer(load_answer(p, load_exercise("deluca_q3"))).entry("positive_definite").verdict == CORRECT


def test_answers_may_use_physical_parameters_and_definitions(tmp_path):
    body = """[definitions]
k = "m2 l1 d2"
[answer]
B = [["I_c1zz + m1 d1^2 + I_c2zz + m2 (d2^2 + l1^2) + 2 k cos(q2)", "a3 + k c2"], ["a3 + k*cos(q2)", "a3"]]
C = [["-a2 sin(q2) qd2", "-a2 s2 (qd1 + qd2)"], ["a2 s2 qd1", 0]]
g = [["g0 (m1 d1 + m2 l1) c1 + a5 cos(q1 + q2)"], ["a5 c12"]]
"""
    res = check_answer(load_answer(_answer(tmp_path, "dynamics_deluca_2r", body), load_exercise("dynamics_deluca_2r")))
    assert res.ok, format_result(res)


def test_another_valid_factorisation_is_not_the_christoffel_matrix(tmp_path):
    body = '[answer]\nC = [["-2 a2 s2 qd2", "-a2 s2 qd2"], ["a2 s2 qd1", "0"]]\n'
    res = check_answer(load_answer(_answer(tmp_path, "dynamics_deluca_2r", body), load_exercise("dynamics_deluca_2r")))
    e = res.entry("C")
    assert e.verdict == WRONG and any("valid factorisation" in n for n in e.notes)


def test_checks_are_deterministic_for_a_seed():
    a, b = check("dynamics_deluca_2r.wrong_factor", seed=5), check("dynamics_deluca_2r.wrong_factor", seed=5)
    assert format_result(a).splitlines()[:-1] == format_result(b).splitlines()[:-1]


def test_names_an_entry_may_not_use(tmp_path):
    body = '[definitions]\nk = "q1"\n[answer]\ncondition = "d2 = k"\n'
    with pytest.raises(AnswerError, match=r"uses q1"):
        load_answer(_answer(tmp_path, "deluca_q1", body), load_exercise("deluca_q1"))
    body = '[answer]\nsolutions = [["q1", "0", "0"], ["0", "0", "0"]]\n'
    with pytest.raises(AnswerError, match="unknown name 'q1'"):
        load_answer(_answer(tmp_path, "ik_spherical_wrist", body), load_exercise("ik_spherical_wrist"))


@pytest.mark.parametrize(
    ("patch", "needle"),
    [
        (("a = \"l1\"", "a = \"l1 +\""), "model.links[1].a: expression ends too early"),
        (("d1 = \"real\"", "d1 = \"complex\""), "model.parameters.d1: domain must be one of"),
        (("quantity = \"B\"", "quantity = \"M\""), "entries[1].quantity: expected one of"),
        (("key = \"g\"", "key = \"B\""), "entries: duplicate keys"),
        (("[model]", "colour = \"red\"\n[model]"), "colour: unknown key"),
    ],
)
def test_malformed_exercise_files_exit_2(tmp_path, patch, needle):
    src = (EXERCISES_DIR / "dynamics_deluca_2r.toml").read_text()
    assert patch[0] in src
    p = tmp_path / "ex.toml"
    p.write_text(src.replace(patch[0], patch[1], 1))
    with pytest.raises(ExerciseError, match=None) as e:
        load_exercise(str(p))
    assert needle in str(e.value)
    r = robocheck("exercise", "check", str(p), str(ANSWERS_DIR / "dynamics_deluca_2r.toml"))
    assert r.returncode == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1


# --------------------------------------------------------------------------- the CLI


def test_cli_check_exit_codes_json_and_html(tmp_path):
    ok = robocheck("exercise", "check", "jacobian_planar_3r", str(ANSWERS_DIR / "jacobian_planar_3r.toml"))
    assert ok.returncode == 0, ok.stderr
    assert "J  correct (symbolic)" in ok.stdout
    page = tmp_path / "out" / "page.html"
    bad = robocheck("exercise", "check", "jacobian_planar_3r", str(ANSWERS_DIR / "jacobian_planar_3r.wrong_sign.toml"),
                    "--html", str(page))
    assert bad.returncode == 1, bad.stderr
    assert "J[1,3]: opposite sign" in bad.stdout and "counterexample at" in bad.stdout
    html = page.read_text()
    assert "opposite sign" in html and "<style>" in html and 'class="bad"' in html and ".bad" in html
    js = robocheck("exercise", "check", "deluca_q4", str(ANSWERS_DIR / "deluca_q4.wrong_sign.toml"), "--json")
    assert js.returncode == 1
    data = json.loads(js.stdout)
    assert data["ok"] is False and [e["verdict"] for e in data["entries"]] == ["wrong", "correct"]


def test_html_escapes_the_answer(tmp_path):
    p = _answer(tmp_path, "deluca_q1", '[answer]\ncondition = "d2 = 0"\nmeaning = "<script>alert(1)</script>"\n'
                'B = [["a1", "a3"], ["a3", "a3"]]\nc = ["0", "0"]\n')
    page = tmp_path / "p.html"
    r = robocheck("exercise", "check", "deluca_q1", str(p), "--html", str(page))
    assert r.returncode == 0, r.stdout + r.stderr
    html = page.read_text()
    assert "<script>" not in html and "&lt;script&gt;" in html


def test_cli_list_show_and_derive():
    r = robocheck("exercise", "list")
    assert r.returncode == 0 and all(name in r.stdout for name in EXERCISES)
    r = robocheck("exercise", "show", "dynamics_deluca_2r")
    assert r.returncode == 0 and "answer file skeleton" in r.stdout and '[answer]' in r.stdout
    # the seed's B of the bundled 2R instance: a1 = 10.62333..., a2 = m2 l1 d2 = 2.4, a3 = 1.28375
    r = robocheck("exercise", "derive", "deluca_2r", "--quantity", "B")
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["B[1,1] = 4.8 c2 + 10.6233333333", "B[1,2] = 2.4 c2 + 1.28375",
                                     "B[2,1] = 2.4 c2 + 1.28375", "B[2,2] = 1.28375"]
    r = robocheck("exercise", "derive", "dynamics_deluca_2r", "--quantity", "g", "--coefficients")
    assert r.stdout.splitlines() == ["g[1] = a4 c1 + a5 c12", "g[2] = a5 c12"]
    r = robocheck("exercise", "derive", "dh_fk_anthropomorphic", "--quantity", "fk", "--latex")
    assert r.returncode == 0 and r.stdout.startswith("\\left[\\begin{matrix}") and "\\cos" in r.stdout
    r = robocheck("exercise", "derive", "puma560", "--quantity", "B")
    assert r.returncode == 2 and "6 joints" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    r = robocheck("exercise", "derive", "no_such_robot", "--quantity", "B")
    assert r.returncode == 2 and "no_such_robot" in r.stderr


# --------------------------------------------------------------------------- the budget of one answer


def _expanded_answer(tmp_path: Path, exercise: str) -> Path:
    """An answer with every entry the reference's own closed form written out in full
    (expanded, in the physical parameters): as long as a correct answer gets."""
    ex = load_exercise(exercise)
    ref = Reference(ex)
    qs = list(ref.q)
    lines = [f'exercise = "{exercise}"', "[answer]"]
    for spec in ex.entries:
        M = sp.Matrix(ref.dh_rows()) if spec.kind == "dh_table" else ref.matrix(spec)
        rows = [[hints_show(sp.expand(ref.reduced(M[i, j])), qs).replace("**", "^") for j in range(M.cols)]
                for i in range(M.rows)]
        lines.append(f"{spec.key} = " + json.dumps(rows[0][0] if M.shape == (1, 1) else rows))
    p = tmp_path / f"{exercise}.expanded.toml"
    p.write_text("\n".join(lines) + "\n")
    return p


@pytest.mark.parametrize("exercise", ["stanford_m11", "dynamics_deluca_2r", "dh_fk_anthropomorphic"])
def test_long_correct_answers_are_decided_symbolically(tmp_path, exercise):
    """The full m_11 of the Stanford arm (137 terms), B, C, g of the 2R arm in the physical
    parameters, the whole T_3^0: far within the budget, decided symbolically."""
    p = _expanded_answer(tmp_path, exercise)
    res = check_answer(load_answer(p, load_exercise(exercise)))
    assert res.ok, format_result(res)
    assert all(e.method == SYMBOLIC for e in res.entries), format_result(res)
    assert not any("budget" in f.message for e in res.entries for f in e.findings)


def test_expressions_over_the_budget_get_a_numeric_verdict(tmp_path):
    """Issue 15's expression within every parser limit (a degree-10 power of a 10-term sum,
    92,378 terms), five times: each is checked at the samples, with a note, not expanded."""
    bomb = "(q1 + q2 + qd1 + qd2 + l1 + l2 + d1 + d2 + m1 + m2)^10"
    body = f'[answer]\nB = [["{bomb}", "{bomb}"], ["{bomb}", "{bomb}"]]\nC = [["{bomb}", "0"], ["0", "0"]]\n'
    res = check_answer(load_answer(_answer(tmp_path, "dynamics_deluca_2r", body), load_exercise("dynamics_deluca_2r")))
    B = res.entry("B")
    assert B.verdict == WRONG and B.method == NUMERIC
    assert all("about 9.24e+04 terms when expanded, over the symbolic budget of 5000 per item" in f.message
               and f.counterexample for f in B.findings)
    # a right answer in a form too long to expand is right, numerically
    big = "(a1 + 2 a2 c2) (cos(2 q1)^2 + sin(2 q1)^2)^12"
    body = f'[answer]\nB = [["{big}", "a3 + a2 c2"], ["a3 + a2 c2", "a3"]]\n'
    e = check_answer(load_answer(_answer(tmp_path, "dynamics_deluca_2r", body),
                                 load_exercise("dynamics_deluca_2r"))).entry("B")
    assert e.verdict == CORRECT and e.method == NUMERIC
    assert "over the symbolic budget" in e.findings[0].message and e.findings[1].method == SYMBOLIC


def test_the_answer_budget_in_terms_and_in_cpu_time():
    name = "dynamics_deluca_2r"
    answer = load_answer(ANSWERS_DIR / f"{name}.toml", load_exercise(name))
    # terms: the first items are decided, then the rest is numeric, with a note
    res = check_answer(answer, budget=AnswerBudget(terms=12))
    methods = [f.method for f in res.entry("B").findings]
    assert methods[0] == SYMBOLIC and methods[-1] == NUMERIC and res.ok
    assert "the answer's symbolic budget of 12 expanded terms is spent" in res.entry("g").findings[-1].message
    # CPU time: none left, nothing symbolic, the verdicts stand
    res = check_answer(answer, budget=AnswerBudget(seconds=0.0))
    assert res.ok and all(e.method == NUMERIC for e in res.entries)
    assert "symbolic budget of 0 s of CPU is spent" in res.entry("C").findings[0].message
    # a step that outlasts the budget is interrupted (SIGPROF), the default returned
    b = AnswerBudget(seconds=0.2)
    t0 = time.process_time()
    assert b.run(lambda: sum(i * i for i in itertools.count()), "stopped") == "stopped"
    # (the kernel accounts ITIMER_PROF in scheduler ticks: it may fire one tick, <= 10 ms, before 0.2 s)
    assert b.exhausted and 0.19 <= time.process_time() - t0 < 5.0
    assert b.run(lambda: "ran", "skipped") == "skipped"


@pytest.mark.parametrize("name", ["dh_fk_anthropomorphic", "deluca_q4", "deluca_q1"])
def test_every_entry_kind_has_a_numeric_path(name):
    """With no symbolic budget per item, matrices, DH tables and factorisations are checked
    at the samples (still correct); a 'vanish' condition cannot be solved, and says so."""
    res = check_answer(load_answer(ANSWERS_DIR / f"{name}.toml", load_exercise(name)),
                       budget=AnswerBudget(item_terms=0))
    for e in res.entries:
        if e.kind in ("matrix", "dh_table", "factorisation"):
            assert e.verdict == CORRECT and e.method == NUMERIC, format_result(res)
            assert all("over the symbolic budget of 0 per item" in f.message for f in e.findings)
        elif e.kind == "condition":
            assert e.verdict == WRONG and "the equations are too large to solve" in e.findings[0].message


@pytest.mark.parametrize(
    ("text", "actual"),
    [("(a1 + a2 + a3)^3", 10), ("cos(12 q1)", 7), ("sin(6 q1 + 6 q2)", 24), ("c12 s12", 4),
     ("1/(a1 + a2) + 1/(a3 + q1)", 8), ("(q1/(a1 + 1))^2 (q2/(a2 + 2))^2", 10), ("sqrt(a1 + a2 + a3)^3", 3),
     ("(a1 + a2)^(5/2)", 3), ("abs(a1 + a2)^2", 3), ("sqrt((a1 + a2 + a3)^4)", 6)],
)
def test_size_estimates_bound_the_expansion(text, actual):
    """expanded_size().cost bounds the terms SymPy produces (numerator and denominator over a
    common denominator, sin/cos of multiples expanded): ``actual`` counted by hand here and
    by SymPy below."""
    ns = Namespace(n=2, parameters=("a1", "a2", "a3"))
    p = parse_expression(text, ns)
    qs = sp.symbols("q1:3", real=True)
    table = {str(s): s for s in (*qs, *sp.symbols("qd1:3 a1:4", real=True))}
    e = sp.together(sp.expand_trig(to_sympy(p.node, table)))
    num, den = sp.fraction(e)
    n_den = len(sp.Add.make_args(sp.expand(den)))
    counted = len(sp.Add.make_args(sp.expand(num))) + (n_den if n_den > 1 else 0)
    assert counted == actual
    assert expanded_size(p.node, {}).cost >= actual


def test_a_coefficient_counts_as_its_definition():
    ex = load_exercise("dynamics_deluca_2r")
    p = parse_expression("a1^2", ex.all_names())
    sizes = space_sizes(ex.model.coefficients, {})
    assert expanded_size(p.node, sizes.coefficients).cost == 1
    assert expanded_size(p.node, sizes.physical).cost == 15  # a1 has 5 terms: C(6, 2) monomials


def test_more_ik_solutions_than_asked_are_checked(tmp_path):
    """13 solutions (more than the 12 of a matrix) are checked and reported, not refused."""
    sol = '["atan2(r23, r13)", "atan2(sqrt(r13^2 + r23^2), r33)", "atan2(r32, -r31)"]'
    body = "[answer]\nsolutions = [" + ", ".join([sol] * 13) + "]\n"
    res = check_answer(load_answer(_answer(tmp_path, "ik_spherical_wrist", body), load_exercise("ik_spherical_wrist")))
    e = res.entry("solutions")
    assert e.verdict == WRONG and "13 solutions given, 2 expected" in e.notes


def test_a_relative_robot_path_is_relative_to_the_exercise(tmp_path):
    from cases.catalog import bundled_cases

    wrist = next(c for c in bundled_cases() if c.name == "spherical_wrist")
    folder = tmp_path / "course"
    folder.mkdir()
    (folder / f"wrist{wrist.path.suffix}").write_bytes(wrist.path.read_bytes())
    text = (EXERCISES_DIR / "ik_spherical_wrist.toml").read_text()
    (folder / "ik.toml").write_text(text.replace('robot = "spherical_wrist"', f'robot = "wrist{wrist.path.suffix}"'))
    ex = load_exercise(str(folder / "ik.toml"))  # found next to the exercise, whatever the working directory
    assert check_answer(load_answer(ANSWERS_DIR / "ik_spherical_wrist.toml", ex)).ok
