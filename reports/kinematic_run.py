"""The interim main job: kinematic identities of the reference on every bundled robot.

Until the cross-check against Pinocchio and MuJoCo lands (adapters issue), ``robocheck
run`` checks refmodel against itself through identities whose derivatives are exact:

- ``J_P``: J_P = d p_e / dq, by complex step (error O(h^2) with h = 1e-20: exact);
- ``J_O``: S(J_O,i) = (dR_e/dq_i) R_e^T, by complex step;
- ``Jdot``: J-dot = dJ/dq qd, by complex step along qd;
- ``R``: R_e^T R_e = I;
- ``IK``: FK(IK(T)) = T for every closed-form solution, where the robot has one (on the
  components the structure controls, see :func:`refmodel.ik.controlled_residual`).

Tolerance: an error is the max-abs difference divided by a scale (the max-abs of the
reference value, at least the robot's characteristic length for lengths); a complex-step
derivative agrees to a few ulps, so ``TOL = 1e-9`` leaves six orders of magnitude for
conditioning and still catches any wrong formula (whose errors are O(1)).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from cases.catalog import bundled_cases, resolve_robot
from refmodel.errors import RobocheckError
from refmodel.jacobians import jacobian, jacobian_dot
from refmodel.kinematics import fk
from refmodel.robot import Robot
from refmodel.rotations import unskew
from refmodel.sampling import sample_configurations

TOL = 1e-9
H = 1e-20


def _scale(ref: np.ndarray, floor: float) -> float:
    return max(float(np.abs(ref).max()), floor)


def _checks(robot: Robot, q: np.ndarray, qd: np.ndarray) -> dict[str, tuple[float, float]]:
    """Return {check: (abs_err, scale)} at one configuration."""
    n = robot.n
    J = jacobian(robot, q)
    T = fk(robot, q)
    L = max(1.0, float(np.abs(T[:3, 3]).max()))
    E = np.eye(n)
    Tc = fk(robot, q[None, :] + 1j * H * E)  # (n, 4, 4), one complex step per joint
    JP_cs = (Tc[:, :3, 3].imag / H).T
    JO_cs = unskew((Tc[:, :3, :3].imag / H) @ T[:3, :3].T).T
    Jd = jacobian_dot(robot, q, qd)
    Jd_cs = jacobian(robot, q + 1j * H * qd).imag / H
    out = {
        "J_P": (float(np.abs(J[:3] - JP_cs).max()), _scale(JP_cs, L)),
        "J_O": (float(np.abs(J[3:] - JO_cs).max()), _scale(JO_cs, 1.0)),
        "Jdot": (float(np.abs(Jd - Jd_cs).max()), _scale(Jd_cs, L)),
        "R": (float(np.abs(T[:3, :3].T @ T[:3, :3] - np.eye(3)).max()), 1.0),
    }
    ik = _ik_check(robot, T)
    if ik is not None:
        out["IK"] = (ik, L)
    return out


def _ik_check(robot: Robot, T: np.ndarray) -> float | None:
    from refmodel.ik import controlled_residual, solve

    try:
        sols = solve(robot, T)
    except (NotImplementedError, RobocheckError):
        return None
    return float(controlled_residual(robot, sols, T).max())


def _atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    tmp = path.with_name(path.name + ".part")
    write(tmp)
    os.replace(tmp, path)


def run_kinematic_checks(robots: list[str] | None, *, n_samples: int, seed: int, out: Path) -> int:
    """Check every robot, write results.csv, summary.json and index.html into ``out``."""
    names = robots if robots is not None else [c.name for c in bundled_cases()]
    loaded = [(spec, resolve_robot(spec)) for spec in names]  # bad input fails before any output
    start = time.perf_counter()
    rows = []
    bundled = {c.name for c in bundled_cases()}
    for spec, robot in loaded:
        label = spec if spec in bundled else robot.name
        rng = np.random.default_rng(seed)
        qs = sample_configurations(robot, n_samples, rng)
        qds = rng.standard_normal((n_samples, robot.n))
        for k in range(n_samples):
            for check, (err, scale) in _checks(robot, qs[k], qds[k]).items():
                rel = err / scale
                rows.append({"robot": label, "spec": spec, "check": check, "sample": k,
                             "abs_err": err, "rel_err": rel, "verdict": "agrees" if rel <= TOL else
                             "discrepancy", "seed": seed})
    df = pd.DataFrame(rows)
    worst = df.groupby(["robot", "check"], sort=False).agg(
        worst_rel=("rel_err", "max"), samples=("sample", "count"),
        failures=("verdict", lambda v: int((v != "agrees").sum()))).reset_index()
    duration = time.perf_counter() - start
    failures = int(worst["failures"].sum())
    out.mkdir(parents=True, exist_ok=True)
    summary = {"robots": len(loaded), "samples_per_robot": n_samples, "seed": seed, "tolerance": TOL,
               "checks": len(df), "discrepancies": failures, "duration_s": round(duration, 3),
               "worst": worst.to_dict(orient="records")}
    _atomic_write(out / "results.csv", lambda p: df.to_csv(p, index=False))
    _atomic_write(out / "summary.json", lambda p: p.write_text(json.dumps(summary, indent=2)))
    html = _render(worst, summary)
    _atomic_write(out / "index.html", lambda p: p.write_text(html, encoding="utf-8"))
    w = max(len(r) for r in worst["robot"])
    for r in worst.itertuples():
        mark = "ok " if r.failures == 0 else "BAD"
        print(f"{mark} {r.robot:<{w}}  {r.check:<5} worst rel err {r.worst_rel:.1e}  ({r.samples} samples)")
    verdict = "all agree" if failures == 0 else f"{failures} discrepancies"
    print(f"robocheck run: {len(loaded)} robots x {n_samples} configurations, {verdict}, "
          f"{duration:.1f} s; report: {out / 'index.html'}")
    return 0 if failures == 0 else 1


def _render(worst: pd.DataFrame, summary: dict[str, object]) -> str:
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader("reports", "templates"),
                             autoescape=jinja2.select_autoescape(["html"]))
    checks = list(dict.fromkeys(worst["check"]))
    cells: dict[str, dict[str, tuple[float, int]]] = {}
    for r in worst.itertuples():
        cells.setdefault(r.robot, {})[r.check] = (r.worst_rel, r.failures)
    return env.get_template("kinematics.html").render(checks=checks, cells=cells, summary=summary)
