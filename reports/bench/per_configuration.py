"""Per-configuration times (us) of every subject: on the Panda, and on random DH chains of growing n.

A batched subject is timed on the whole batch of states (or the first ``n_max``), a
one-at-a-time subject on ``n_single`` of them; the time is divided by the number of
configurations. On the chains, the growth exponent of each cost is the slope of the
least-squares line through (log n, log t) over n = 8, 16, 32.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from typing import Any

from reports.bench.measure import best_time
from reports.bench.subjects import (
    QUANTITIES,
    Subject,
    adapter_subjects,
    mujoco_subjects,
    pinocchio_subjects,
    random_chain,
    refmodel_subjects,
)

CHAINS = (2, 4, 8, 16, 32)
FIT = (8, 16, 32)


def time_subject(subject: Subject, states: tuple[Any, Any, Any], n_single: int, repeat: int,
                 n_max: int | None = None) -> dict[str, float]:
    """Per-configuration time (us) of each quantity; batched subjects on all rows (or ``n_max``)."""
    Q, V, A = states
    k = (n_max or len(Q)) if subject.batched else min(n_single, subject.max_single or n_single)
    Q, V, A = Q[:k], V[:k], A[:k]
    out = {}
    for quantity, fn in subject.calls.items():
        fn(Q[:2], V[:2], A[:2])  # warm-up: constants, pools, caches

        def call(fn: Callable[..., object] = fn) -> object:
            return fn(Q, V, A)

        out[quantity] = best_time(call, repeat) / len(Q) * 1e6
    return out


def states_for(robot: Any, n: int, seed: int = 1) -> tuple[Any, Any, Any]:
    """(q, qd, qdd) of ``n`` sampled states (:func:`refmodel.sampling.sample_states`)."""
    from refmodel.sampling import sample_states

    s = sample_states(robot, n, seed)
    return s.q, s.qd, s.qdd


def subjects_for(robot: Any, *, adapters: bool = False) -> list[Subject]:
    """The subjects on ``robot``: refmodel always, Pinocchio and MuJoCo when installed, and
    with ``adapters`` the five more engines through their adapters."""
    out = refmodel_subjects(robot)
    for make in (pinocchio_subjects, mujoco_subjects):
        with contextlib.suppress(ImportError):  # engine not installed: its columns are left out
            out += make(robot)
    return out + adapter_subjects(robot) if adapters else out


def panda_section(cfg: dict[str, Any]) -> dict[str, dict[str, float]]:
    """subject -> quantity -> time per configuration (us) on the Panda."""
    from cases.catalog import resolve_robot

    robot = resolve_robot("panda")
    states = states_for(robot, cfg["n_batch"])
    return {s.name: time_subject(s, states, cfg["n_single"], cfg["repeat"])
            for s in subjects_for(robot, adapters=True)}


def literal_cap(n: int, n_batch: int) -> int:
    """Batch of the literal reference in the scaling section: its C is O(n^4) in time and memory."""
    return min(n_batch, 2000 if n <= 8 else 300 if n <= 16 else 40, max(4, n_batch // (n * n // 8 + 1)))


def chains_section(cfg: dict[str, Any]) -> dict[int, dict[str, dict[str, float]]]:
    """n -> subject -> quantity -> time per configuration (us) on a random chain of n joints."""
    out: dict[int, dict[str, dict[str, float]]] = {}
    for n in CHAINS:
        robot = random_chain(n, seed=n)
        states = states_for(robot, cfg["n_batch"])
        single = max(5, cfg["n_single"] // (4 if n >= 16 else 1))
        out[n] = {}
        for s in subjects_for(robot):
            if s.name == "ref literal 1x1" and n > 8:
                continue  # minutes at n = 32; the batched literal is shown
            cap = literal_cap(n, cfg["n_batch"]) if s.name == "ref literal" else None
            out[n][s.name] = time_subject(s, states, single, cfg["repeat"], cap)
    return out


def growth_exponent(ns: tuple[int, ...], ts: list[float]) -> float:
    """Slope of the least-squares line through (log n, log t)."""
    import numpy as np

    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def growth_exponents(chains: dict[int, dict[str, dict[str, float]]]) -> dict[str, dict[str, float]]:
    """subject -> quantity -> growth exponent over n = 8, 16, 32 (where the subject ran at all three)."""
    exps: dict[str, dict[str, float]] = {}
    for s in chains[CHAINS[-1]]:
        exps[s] = {}
        for q in QUANTITIES:
            fit = [chains[n][s][q] for n in FIT if s in chains[n]]
            if len(fit) == len(FIT):
                exps[s][q] = growth_exponent(FIT, fit)
    return exps
