"""The context of one answer check: the exercise's reference, the random samples, and the
answer's expressions in SymPy and as numbers.

Samples are drawn with ``numpy.random.default_rng(seed)``: revolute q_i uniform in
[-pi, pi], prismatic q_i in [0.2, 2], qd_i in [-2, 2], parameters in [0.5, 2] (positive),
[0, 2] (nonnegative) or [-2, 2] (real), coefficients from their definitions in the
parameters, or uniform in [0.5, 2] for entries in coefficient space (the coefficients are
then free symbols). The answer's ``[definitions]`` are evaluated in order on top of a
sample set; reference values come from ``sympy.lambdify`` of the trusted reference
expressions, answer values from :func:`cases.exercises.evaluation.numeric_values` of the
parsed trees (never from Python evaluation of the answer).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TypeVar

import numpy as np
import sympy as sp
from numpy.typing import NDArray

from cases.exercises import hints
from cases.exercises.answer_files import Answer
from cases.exercises.budget import AnswerBudget, expanded_size, space_sizes
from cases.exercises.evaluation import numeric_values, to_sympy
from cases.exercises.loading import EntrySpec
from cases.exercises.parser import Node, Parsed, Size, free_names
from cases.exercises.reference import Reference
from cases.exercises.trig_canonical import canonical

T = TypeVar("T")


class Context:
    """Reference, random samples and the answer's symbols/values for one check, and the
    answer's symbolic budget (:mod:`cases.exercises.budget`)."""

    def __init__(self, answer: Answer, seed: int, samples: int, budget: AnswerBudget | None = None) -> None:
        self.answer = answer
        self.budget = budget if budget is not None else AnswerBudget()
        self.sizes = space_sizes(answer.exercise.model.coefficients, answer.definitions)
        self.ex = answer.exercise
        self.ref = Reference(self.ex)
        self.N = samples
        self.rng = np.random.default_rng(seed)
        self.qs = list(self.ref.q)
        kinds = [lk.joint for lk in self.ex.model.links] if self.ex.model.links else list(self.ref.numeric_robot.kinds)
        self.kinds = kinds
        self.env_phys = self.draw(samples)
        self.env_coef = dict(self.env_phys)
        for name in self.ex.model.coefficients:
            self.env_coef[name] = self.rng.uniform(0.5, 2.0, samples)
        self.table: dict[str, sp.Basic] = dict(self.ref.symbols)
        for name, p in answer.definitions.items():
            self.table[name] = to_sympy(p.node, self.table)
        self._with_defs: dict[int, dict[str, NDArray]] = {}
        self._def_names: dict[str, set[str]] = {}
        self._depends: dict[sp.Expr, set[str]] = {}
        for name, p in answer.definitions.items():
            self._def_names[name] = self.names_of(p.node)

    def draw(self, N: int, params: bool = True) -> dict[str, NDArray]:
        """Random joint variables, velocities, parameters and derived coefficients (N,)."""
        env: dict[str, NDArray] = {}
        for i, kind in enumerate(self.kinds):
            env[f"q{i + 1}"] = self.rng.uniform(-np.pi, np.pi, N) if kind == "revolute" else self.rng.uniform(0.2, 2, N)
            env[f"qd{i + 1}"] = self.rng.uniform(-2.0, 2.0, N)
        if params:
            for name, dom in self.ex.model.parameters.items():
                lo, hi = {"positive": (0.5, 2.0), "nonnegative": (0.0, 2.0)}.get(dom, (-2.0, 2.0))
                env[name] = self.rng.uniform(lo, hi, N)
            for name, p in self.ex.model.coefficients.items():
                env[name] = numeric_values(p.node, env, N)
        return env

    def env(self, spec: EntrySpec) -> dict[str, NDArray]:
        return self.env_coef if spec.space == "coefficients" else self.env_phys

    def with_definitions(self, env: dict[str, NDArray]) -> dict[str, NDArray]:
        """``env`` extended by the answer's definitions (cached for the two standard sample sets)."""
        standard = env is self.env_phys or env is self.env_coef
        if standard and id(env) in self._with_defs:
            return self._with_defs[id(env)]
        out = dict(env)
        N = len(next(iter(env.values())))
        for name, p in self.answer.definitions.items():
            out[name] = numeric_values(p.node, out, N)
        if standard:
            self._with_defs[id(env)] = out
        return out

    def yours(self, p: Parsed, env: dict[str, NDArray]) -> NDArray:
        full = self.with_definitions(env)
        return numeric_values(p.node, full, len(next(iter(env.values()))))

    def student(self, p: Parsed, spec: EntrySpec) -> sp.Expr:
        """The answer expression in SymPy; in physical space with coefficients substituted."""
        e = to_sympy(p.node, self.table)
        return self.ref.physical(e) if spec.space == "physical" else e

    def names_of(self, node: Node) -> set[str]:
        """The names a tree stands for, through the answer's definitions."""
        out: set[str] = set()
        for name in free_names(node):
            out |= self._def_names.get(name, {name})
        return out

    def depends_on(self, expr: sp.Expr) -> set[str]:
        """The names a reference expression really depends on: the symbols of its
        trigonometric canonical form (:mod:`cases.exercises.trig_canonical`), in which
        c1^2 + s1^2 is 1 and l2 - l2 is 0, so neither q1 nor l2 is named; the plain free
        symbols outside that class. Cached per expression."""
        cache = self._depends
        if expr not in cache:
            form = canonical(expr, self.qs)
            if form is None:
                names = {s.name for s in expr.free_symbols}
            else:
                n = len(self.qs)
                names = {s.name for c in form.values() for s in c.free_symbols}
                names |= {self.qs[i % n].name for m in form for i, k in enumerate(m) if k}
            cache[expr] = names
        return set(cache[expr])

    def size(self, node: Node, spec: EntrySpec) -> Size:
        """Estimated expanded size of an answer tree as the entry compares it."""
        return expanded_size(node, self.sizes.of(spec.space))

    def numeric_only(self, nodes: Sequence[Node], spec: EntrySpec) -> str:
        """Why an item made of these trees is compared at the samples only ("" if it may be
        decided symbolically; its estimated size is then charged to the answer's budget)."""
        terms = sum(self.size(node, spec).cost for node in nodes)
        why = self.budget.admit(Size(terms))
        return f"checked at the samples only: {why}" if why else ""

    def budget_note(self) -> str:
        """"" while the answer's CPU budget lasts, else why the rest is numeric."""
        why = self.budget.note()
        return f"checked at the samples only: {why}" if why else ""

    def symbolic(self, fn: Callable[[], T], default: T) -> T:
        """fn() within the answer's symbolic budget, else ``default``."""
        return self.budget.run(fn, default)

    @staticmethod
    def values(expr: sp.Expr, env: Mapping[str, NDArray]) -> NDArray:
        """Reference values (N,) of a SymPy expression of ours (lambdify of trusted input)."""
        N = len(next(iter(env.values())))
        syms = sorted(expr.free_symbols, key=str)
        f = sp.lambdify(syms, expr, "numpy")
        with np.errstate(all="ignore"):
            return np.broadcast_to(np.asarray(f(*(env[str(s)] for s in syms)), dtype=float), (N,)).copy()

    def sample_text(self, env: Mapping[str, NDArray], j: int, names: Sequence[str]) -> str:
        """'q1=0.31, q2=-1.2, a2=0.71' for sample j (variables first, at most 14 names)."""
        order = {n: k for k, n in enumerate(env)}
        shown = sorted((n for n in set(names) if n in env), key=lambda n: (not n.startswith("q"), order[n]))
        if not shown:
            return "every sample (constant)"
        text = ", ".join(f"{n}={hints.number(float(env[n][j]))}" for n in shown[:14])
        return text + (", ..." if len(shown) > 14 else "")
