"""Sensitivity of the default policy: the smallest relative parameter error it detects, and
down to which size the localisation names the parameter.

A real engine (Pinocchio by default) is built on a copy of the robot with one parameter off
by a relative ``eps`` (the mass of the heaviest or of the lightest link, the centre of mass
or the tensor of the heaviest, the length of one link's placement), and cross-checked with
the reference on the true robot: 100 seeded states, default tolerance. For each parameter
the table gives the smallest ``eps`` (powers of ten) that is detected (some discrepancy) and
the smallest that is named (a finding on that link and parameter). docs/tolerances.md
quotes it ("Sensitivity")::

    python -m reports.bench.sensitivity [--robot puma560] [--engine pinocchio] [--n 100]
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable

import numpy as np

from adapters.registry import make_engine
from cases.catalog import resolve_robot
from refmodel.robot import Inertial, Robot
from refmodel.sampling import sample_states
from reports.crosscheck import crosscheck_robot

EPSILONS = tuple(10.0 ** -k for k in range(2, 12))
Perturb = Callable[[Robot, float], tuple[Robot, int, str]]


def _link(robot: Robot, i: int, inertial: Inertial) -> Robot:
    links = list(robot.links)
    links[i] = dataclasses.replace(links[i], inertial=inertial)
    return dataclasses.replace(robot, links=tuple(links))


def _heaviest(robot: Robot) -> int:
    return int(np.argmax([lk.inertial.mass for lk in robot.links]))


def _lightest(robot: Robot) -> int:
    """The lightest link after the first: link 1 turns about the fixed axis 1, so its mass is not
    observable when its COM lies on that axis (the Puma's 1 g link 1)."""
    return 1 + int(np.argmin([lk.inertial.mass if lk.inertial.mass > 0 else np.inf for lk in robot.links[1:]]))


def mass_of(pick: Callable[[Robot], int]) -> Perturb:
    def perturb(robot: Robot, eps: float) -> tuple[Robot, int, str]:
        i = pick(robot)
        I = robot.links[i].inertial
        return _link(robot, i, Inertial(I.mass * (1 + eps), I.com, I.inertia)), i + 1, "mass"
    return perturb


def com_of_heaviest(robot: Robot, eps: float) -> tuple[Robot, int, str]:
    """The COM moved by eps times its distance from the link frame origin (or eps x 0.1 m)."""
    i = _heaviest(robot)
    I = robot.links[i].inertial
    c = np.asarray(I.com, dtype=float)
    shift = c * eps if np.linalg.norm(c) > 0 else np.array([0.1 * eps, 0, 0])
    return _link(robot, i, Inertial(I.mass, c + shift, I.inertia)), i + 1, "com"


def inertia_of_heaviest(robot: Robot, eps: float) -> tuple[Robot, int, str]:
    i = _heaviest(robot)
    I = robot.links[i].inertial
    return _link(robot, i, Inertial(I.mass, I.com, np.asarray(I.inertia) * (1 + eps))), i + 1, "inertia"


def placement_length(robot: Robot, eps: float) -> tuple[Robot, int, str]:
    """The longest joint placement (a link length) scaled by 1 + eps."""
    i = int(np.argmax([np.linalg.norm(j.placement[:3, 3]) for j in robot.joints]))
    joints = list(robot.joints)
    P = np.array(joints[i].placement, dtype=float)
    P[:3, 3] *= 1 + eps
    joints[i] = dataclasses.replace(joints[i], placement=P)
    return dataclasses.replace(robot, joints=tuple(joints)), i + 1, "placement"


PARAMETERS: dict[str, Perturb] = {
    "mass, heaviest link": mass_of(_heaviest),
    "mass, lightest link": mass_of(_lightest),
    "centre of mass, heaviest link": com_of_heaviest,
    "inertia tensor, heaviest link": inertia_of_heaviest,
    "link length (joint placement)": placement_length,
}


def probe(robot: Robot, perturb: Perturb, eps: float, engine: str, n: int, seed: int = 0) -> tuple[bool, bool]:
    """(detected, named) for one parameter error of relative size ``eps``."""
    wrong, link, parameter = perturb(robot, eps)
    res = crosscheck_robot(robot, robot.name, {engine: make_engine(engine, wrong, "armature")},
                           sample_states(robot, n, seed=seed), seed=seed)
    detected = bool((res.rows.verdict == "discrepancy").any())
    named = any(f["link"] == link and f["parameter"] == parameter for f in res.localisation.get(engine, []))
    return detected, named


def sensitivity(robot: Robot, engine: str = "pinocchio", n: int = 100) -> dict[str, dict[float, tuple[bool, bool]]]:
    """parameter -> eps -> (detected, named), over :data:`EPSILONS`."""
    return {name: {eps: probe(robot, p, eps, engine, n) for eps in EPSILONS} for name, p in PARAMETERS.items()}


def _smallest(cells: dict[float, tuple[bool, bool]], which: int) -> str:
    ok = [eps for eps, v in cells.items() if v[which]]
    return f"{min(ok):.0e}" if ok else "-"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m reports.bench.sensitivity", description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default="puma560")
    ap.add_argument("--engine", default="pinocchio")
    ap.add_argument("--n", type=int, default=100)
    args = ap.parse_args(argv)
    robot = resolve_robot(args.robot)
    table = sensitivity(robot, args.engine, args.n)
    print(f"Sensitivity on {args.robot} ({args.engine}, {args.n} states, default tolerance): smallest relative "
          "parameter error detected / named")
    print(f"  {'parameter':32s} {'detected':>9s} {'named':>9s}   eps: " + " ".join(f"{e:.0e}" for e in EPSILONS))
    for name, cells in table.items():
        marks = " ".join(f"{'N' if v[1] else ('d' if v[0] else '.'):>5s}" for v in cells.values())
        print(f"  {name:32s} {_smallest(cells, 0):>9s} {_smallest(cells, 1):>9s}        {marks}")
    print("  (N detected and named, d detected only, . not detected)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
