"""Symbolic moving-frames model (De Luca, seed 000) against the seed's closed forms and the
numeric Lagrange/Christoffel reference.

Expected values: the seed's slides (velocities, T_1, T_2, B, C_1, C_2, c, g in a_1..a_5,
typed out here), the numeric modules :mod:`refmodel.lagrange` and :mod:`refmodel.coriolis`
(a different algorithm: Jacobians and complex-step derivatives), and the identity
B-dot - 2C skew-symmetric.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
import sympy as sp
from test_moving_frames import deluca_robot, random_dh_robot, random_generic_robot

from refmodel import coriolis, lagrange
from refmodel import symbolic as sym


@pytest.fixture(scope="module")
def dl():
    t0 = time.perf_counter()
    out = sym.deluca_2r()
    elapsed = time.perf_counter() - t0
    assert elapsed < 10.0, f"deluca_2r took {elapsed:.1f} s"
    return out


def _zero(M) -> bool:
    return all(sp.simplify(e) == 0 for e in sp.Matrix(M))


def seed_forms(s):
    """The seed's model in a_1..a_5 ("Robot inertia matrix", "Centrifugal and Coriolis terms",
    "Gravity terms")."""
    a1, a2, a3, a4, a5 = (s[f"a{k}"] for k in range(1, 6))
    q1, q2, qd1, qd2 = s["q1"], s["q2"], s["qd1"], s["qd2"]
    c1, c2, s2, c12 = sp.cos(q1), sp.cos(q2), sp.sin(q2), sp.cos(q1 + q2)
    return {
        "B": sp.Matrix([[a1 + 2 * a2 * c2, a3 + a2 * c2], [a3 + a2 * c2, a3]]),
        "c": sp.Matrix([-a2 * s2 * (qd2**2 + 2 * qd1 * qd2), a2 * s2 * qd1**2]),
        "g": sp.Matrix([a4 * c1 + a5 * c12, a5 * c12]),
        "C1": sp.Matrix([[0, -a2 * s2], [-a2 * s2, -a2 * s2]]),
        "C2": sp.Matrix([[a2 * s2, 0], [0, 0]]),
    }


# ----------------------------------------------------------------------------- seed 000, closed forms


def test_deluca_velocities_and_link_energies(dl):
    s, m = dl.symbols, dl.model
    l1, l2, d1, d2, m1, m2 = (s[k] for k in ["l1", "l2", "d1", "d2", "m1", "m2"])
    q2, qd1, qd2 = s["q2"], s["qd1"], s["qd2"]
    c2, s2 = sp.cos(q2), sp.sin(q2)
    v = m.velocities
    assert _zero(v.w[0] - sp.Matrix([0, 0, qd1]))
    assert _zero(v.w[1] - sp.Matrix([0, 0, qd1 + qd2]))
    assert _zero(v.v[0] - sp.Matrix([0, l1 * qd1, 0]))
    assert _zero(v.v_c[0] - sp.Matrix([0, d1 * qd1, 0]))
    assert _zero(v.v[1] - sp.Matrix([l1 * s2 * qd1, l1 * c2 * qd1 + l2 * (qd1 + qd2), 0]))
    assert _zero(v.v_c[1] - sp.Matrix([l1 * s2 * qd1, l1 * c2 * qd1 + d2 * (qd1 + qd2), 0]))
    T1 = sp.Rational(1, 2) * m1 * d1**2 * qd1**2 + sp.Rational(1, 2) * s["I_c1zz"] * qd1**2
    T2 = (sp.Rational(1, 2) * m2 * (l1**2 * qd1**2 + d2**2 * (qd1 + qd2) ** 2 + 2 * l1 * d2 * c2 * qd1 * (qd1 + qd2))
          + sp.Rational(1, 2) * s["I_c2zz"] * (qd1 + qd2) ** 2)
    assert sp.simplify(m.T_links[0] - T1) == 0
    assert sp.simplify(m.T_links[1] - T2) == 0
    assert m.T_rotors == [0, 0]


def test_deluca_model_in_coefficients(dl):
    want = seed_forms(dl.symbols)
    r = dl.regrouped
    assert _zero(r.B - want["B"])
    assert _zero(r.c - want["c"])
    assert _zero(r.g - want["g"])
    assert _zero(r.christoffel[0] - want["C1"])
    assert _zero(r.christoffel[1] - want["C2"])
    qd = dl.model.qd
    assert _zero(r.C * qd - want["c"])


def test_deluca_physical_model_equals_seed_with_coefficients_substituted(dl):
    want = {k: v.subs(dl.coefficients) for k, v in seed_forms(dl.symbols).items()}
    m = dl.model
    assert _zero(m.B - want["B"])
    assert _zero(m.c - want["c"])
    assert _zero(m.g - want["g"])
    assert _zero(m.christoffel[0] - want["C1"])
    assert _zero(m.christoffel[1] - want["C2"])
    assert _zero(m.C * m.qd - m.c)


def test_deluca_gravity_from_seed_potential(dl):
    """U_1 = m1 g0 d1 s1, U_2 = m2 g0 (l1 s1 + d2 s12) (seed, "Gravity terms")."""
    s = dl.symbols
    q1, q2 = s["q1"], s["q2"]
    U = s["m1"] * s["g0"] * s["d1"] * sp.sin(q1) + s["m2"] * s["g0"] * (s["l1"] * sp.sin(q1)
                                                                         + s["d2"] * sp.sin(q1 + q2))
    assert sp.simplify(dl.model.U - U) == 0


def test_skew_symmetry_of_Bdot_minus_2C(dl):
    """N = B-dot - 2C is skew-symmetric with the Christoffel C (seed 003, Q4 of seed 000)."""
    m = dl.model
    Bdot = sum((m.B.diff(qk) * qdk for qk, qdk in zip(m.q, m.qd)), sp.zeros(2, 2))
    N = Bdot - 2 * m.C
    assert _zero(N + N.T)


def test_deluca_numeric_equals_lagrange(dl):
    vals = dict(l1=0.9, l2=0.6, d1=0.4, d2=0.35, m1=3.0, m2=2.0, Izz1=0.25, Izz2=0.1)
    robot = deluca_robot(**vals)
    s = dl.symbols
    subs = {s["l1"]: 0.9, s["l2"]: 0.6, s["d1"]: 0.4, s["d2"]: 0.35, s["m1"]: 3.0, s["m2"]: 2.0,
            s["I_c1zz"]: 0.25, s["I_c2zz"]: 0.1, s["I_c1xx"]: 0.025, s["I_c1yy"]: 0.25,
            s["I_c2xx"]: 0.01, s["I_c2yy"]: 0.1, s["g0"]: 9.81}
    f = sym.lambdify_model(dl.model, subs)
    _compare(f, robot, np.random.default_rng(40), "full")


def _compare(f, robot, rng, rotor_model, n_points=20):
    for _ in range(n_points):
        q, qd = rng.uniform(-np.pi, np.pi, (2, robot.n))
        B = lagrange.inertia_matrix(robot, q, rotor_model)
        C = coriolis.coriolis_matrix(robot, q, qd, rotor_model)
        scale = max(1.0, np.abs(B).max())
        np.testing.assert_allclose(f["B"](q), B, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(f["C"](q, qd), C, rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(f["c"](q, qd), C @ qd, rtol=0, atol=1e-11 * scale)
        g = lagrange.gravity(robot, q)
        np.testing.assert_allclose(f["g"](q), g, rtol=0, atol=1e-12 * max(1.0, np.abs(g).max()))
        np.testing.assert_allclose(f["T"](q, qd), lagrange.kinetic_energy(robot, q, qd, rotor_model),
                                   rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(f["U"](q), lagrange.potential_energy(robot, q), rtol=1e-12, atol=1e-11)


# ----------------------------------------------------------------------------- generic chains


@pytest.mark.parametrize("rotor_model", ["full", "armature"])
@pytest.mark.parametrize("convention", ["dh", "mdh", "generic"])
def test_from_robot_equals_numeric(convention, rotor_model):
    rng = np.random.default_rng(41)
    if convention == "generic":
        robot = random_generic_robot(rng, 2, rotors=True)
    else:
        robot = random_dh_robot(rng, 3, convention, rotors=True)
    model = sym.dynamic_model(sym.from_robot(robot), rotor_model, simplify=False)
    _compare(sym.lambdify_model(model), robot, rng, rotor_model, n_points=5)


def anthropomorphic(full_inertia: bool):
    """Siciliano's anthropomorphic arm (2.9.4) on symbols, gravity -g0 z."""
    L0, L2, L3 = sp.symbols("L0 L2 L3", positive=True)
    rows = [(0, sp.pi / 2, L0, 0), (L2, 0, 0, 0), (L3, 0, 0, 0)]
    links = []
    for i, (a, alpha, d, theta) in enumerate(rows, start=1):
        m, com, I = sym.link_symbols(i)
        if not full_inertia:
            com, I = sp.Matrix([com[0], 0, 0]), sp.diag(I[0, 0], I[1, 1], I[2, 2])
        links.append(sym.SymLinkSpec("revolute", a, alpha, d, theta, m, com, I))
    return sym.symbolic_robot(links, (0, 0, -sp.Symbol("g0", positive=True)))


def test_three_dof_arm_symbolic_fast_and_right():
    t0 = time.perf_counter()
    model = sym.dynamic_model(anthropomorphic(full_inertia=True))
    elapsed = time.perf_counter() - t0
    assert elapsed < 60.0, f"3-DOF symbolic model took {elapsed:.1f} s"
    rng = np.random.default_rng(42)
    from test_moving_frames import random_inertial

    from refmodel.robot import DHRow, LinkSpec, robot_from_dh

    Ls = rng.uniform(0.3, 1.0, 3)
    rows = [DHRow("revolute", 0.0, np.pi / 2, Ls[0], 0.0), DHRow("revolute", Ls[1], 0.0, 0.0, 0.0),
            DHRow("revolute", Ls[2], 0.0, 0.0, 0.0)]
    inertials = [random_inertial(rng) for _ in range(3)]
    robot = robot_from_dh("anthro", rows, [LinkSpec(f"l{i}", x) for i, x in enumerate(inertials)])
    subs = {sp.Symbol("L0", positive=True): Ls[0], sp.Symbol("L2", positive=True): Ls[1],
            sp.Symbol("L3", positive=True): Ls[2], sp.Symbol("g0", positive=True): 9.81}
    for i, x in enumerate(inertials, start=1):
        m, com, I = sym.link_symbols(i)
        subs[m] = x.mass
        subs.update({com[k]: x.com[k] for k in range(3)})
        subs.update({I[a, b]: x.inertia[a, b] for a in range(3) for b in range(3)})
    _compare(sym.lambdify_model(model, subs), robot, rng, "full", n_points=10)


# ----------------------------------------------------------------------------- regroup, printing


def test_regroup_rejects_what_the_coefficients_cannot_express(dl):
    partial = {k: v for k, v in dl.coefficients.items() if str(k) in ("a1", "a2", "a3")}
    with pytest.raises(ValueError, match="regroup"):
        sym.regroup(dl.model.B, dl.model.C, dl.model.g, partial)  # g needs a4, a5
    B, C, g = sym.regroup(dl.model.B, dl.model.C, dl.model.g, dl.coefficients)
    assert _zero(B - dl.regrouped.B) and _zero(C - dl.regrouped.C) and _zero(g - dl.regrouped.g)


def test_printers(dl):
    text = sym.model_text(dl.regrouped)
    assert "B[1,1] = a1 + 2*a2*cos(q2)" in text
    assert "g[2] = a5*cos(q1 + q2)" in text
    tex = sym.model_latex(dl.model)
    assert tex.startswith("\\begin{align*}") and r"\dot{q}_{1}" in tex and r"I_{c2,zz}" in tex
    assert "cos" in sym.to_text(dl.regrouped.B[0, 0], pretty=True)
    assert sym.to_latex(dl.symbols["qd2"]) == r"\dot{q}_{2}"


def test_bundled_deluca_file_matches_the_coefficient_model(dl):
    """cases/robots/deluca_2r.toml (l1 = 1, l2 = 0.8, d1 = 0.5, d2 = 0.4, m1 = 10, m2 = 6, uniform
    cylinders of radius 0.05) against the seed's a_1..a_5 model with those numbers."""
    from pathlib import Path

    from refmodel import moving_frames as mf
    from refmodel.loading import load_robot

    robot = load_robot(Path(__file__).resolve().parents[1] / "cases" / "robots" / "deluca_2r.toml")
    l1, l2, d1, d2, m1, m2, r, g0 = 1.0, 0.8, 0.5, 0.4, 10.0, 6.0, 0.05, 9.81
    Ic1, Ic2 = m1 * (3 * r**2 + l1**2) / 12, m2 * (3 * r**2 + l2**2) / 12
    a = {dl.symbols["a1"]: Ic1 + m1 * d1**2 + Ic2 + m2 * d2**2 + m2 * l1**2, dl.symbols["a2"]: m2 * l1 * d2,
         dl.symbols["a3"]: Ic2 + m2 * d2**2, dl.symbols["a4"]: g0 * (m1 * d1 + m2 * l1), dl.symbols["a5"]: g0 * m2 * d2}
    q = list(dl.model.q)
    B = sp.lambdify([q], dl.regrouped.B.xreplace(a))
    g = sp.lambdify([q], dl.regrouped.g.xreplace(a))
    for qv in np.random.default_rng(43).uniform(-np.pi, np.pi, (20, 2)):
        np.testing.assert_allclose(mf.inertia_matrix_mf(robot, qv), np.array(B(list(qv)), dtype=float),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(lagrange.gravity(robot, qv), np.array(g(list(qv)), dtype=float).ravel(),
                                   rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("convention", ["dh", "mdh"])
def test_symbolic_tables_equal_numeric_tables(convention):
    """symbolic_robot's own DH/MDH construction (not from_robot) against robot_from_dh."""
    from test_moving_frames import random_inertial, random_rotor

    from refmodel.robot import DHRow, LinkSpec, robot_from_dh

    rng = np.random.default_rng(44)
    kinds = ["revolute", "prismatic", "revolute"]
    rows = [DHRow(k, *rng.uniform(-1, 1, 4)) for k in kinds]
    inertials = [random_inertial(rng) for _ in kinds]
    rotors = [random_rotor(rng) for _ in kinds]
    robot = robot_from_dh("t", rows, [LinkSpec(f"l{i}", x, rotor=r) for i, (x, r) in enumerate(zip(inertials, rotors))],
                          convention=convention, gravity=(0.0, 0.0, -9.81))
    specs = [sym.SymLinkSpec(r.joint, sp.Float(r.a), sp.Float(r.alpha), sp.Float(r.d), sp.Float(r.theta),
                             sp.Float(x.mass), [sp.Float(c) for c in x.com], sp.Matrix(x.inertia.tolist()),
                             (sp.Float(ro.inertia), sp.Float(ro.gear_ratio), sp.Float(ro.mass)))
             for r, x, ro in zip(rows, inertials, rotors)]
    model = sym.dynamic_model(sym.symbolic_robot(specs, (0, 0, -9.81), convention=convention), simplify=False)
    _compare(sym.lambdify_model(model), robot, rng, "full", n_points=5)
