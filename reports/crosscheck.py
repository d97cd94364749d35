"""The cross-check: every available quantity of every engine against the reference.

For a robot, engines and N seeded states (q within limits, qd, qdd, tau, wrench; see
:func:`refmodel.sampling.sample_states`), each engine's quantities are compared with the
reference (:class:`adapters.refmodel_.RefmodelEngine`, in the rotor model the engines
represent) under the policy of :mod:`reports.tolerances`. Results: a tidy DataFrame, one
row per (robot, engine, quantity, sample) with abs_err, rel_err, tol, verdict, seed and
message. Discrepancies are then localised (:mod:`reports.localise`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from adapters.protocol import QUANTITY_METHODS
from adapters.refmodel_ import RefmodelEngine
from refmodel.lagrange import RotorModel
from refmodel.robot import Robot
from refmodel.sampling import States
from reports import tolerances as tp

#: quantity -> (engine method, state fields it takes). fk splits into fk_pos and fk_rot.
QUANTITIES = QUANTITY_METHODS
ALL_QUANTITIES = tuple(QUANTITIES)
#: Quantities that change between the full and the armature rotor model.
ROTOR_SENSITIVE = ("M", "C", "bias", "tau", "qdd", "T")
COLUMNS = ["robot", "engine", "quantity", "sample", "abs_err", "rel_err", "tol", "verdict", "seed", "message"]


@dataclass
class Evaluation:
    """Values of one quantity over the samples (NaN where a sample failed)."""

    values: np.ndarray | None  # (N, ...) or None when not available
    errors: dict[int, str] = field(default_factory=dict)
    status: str = "ok"  # "ok" | "not available" | "error"
    message: str = ""


def _call(fn: Callable[..., Any], args: list[np.ndarray]) -> np.ndarray:
    return np.asarray(fn(*args), dtype=float)


def evaluate(engine: Any, quantity: str, states: States) -> Evaluation:
    """Evaluate one quantity over all samples (batched for engines that say so)."""
    method, needs = QUANTITIES[quantity]
    fn = getattr(engine, method, None)
    if fn is None:
        return Evaluation(None, status=tp.NOT_AVAILABLE, message=f"{type(engine).__name__} has no {method}")
    columns = [getattr(states, f) for f in needs]
    if getattr(engine, "batched", False):
        try:
            return Evaluation(_call(fn, columns))
        except NotImplementedError as e:
            return Evaluation(None, status=tp.NOT_AVAILABLE, message=str(e))
        except Exception:
            pass  # retried below one sample at a time, so that the failure is attributed
    out: list[np.ndarray | None] = []
    errors: dict[int, str] = {}
    for k in range(len(states)):
        try:
            out.append(_call(fn, [c[k] for c in columns]))
        except NotImplementedError as e:
            return Evaluation(None, status=tp.NOT_AVAILABLE, message=str(e))
        except Exception as e:  # an engine crashing on one sample is a result, not a stop
            errors[k] = f"{type(e).__name__}: {e}"
            out.append(None)
    shape = next((v.shape for v in out if v is not None), None)
    if shape is None:
        return Evaluation(None, errors, status=tp.ERROR, message=next(iter(errors.values()), ""))
    values = np.stack([v if v is not None and v.shape == shape else np.full(shape, np.nan) for v in out])
    for k, v in enumerate(out):
        if v is not None and v.shape != shape:
            errors[k] = f"shape {v.shape}, expected {shape}"
    return Evaluation(values, errors)


def errors_of(quantity: str, ref: np.ndarray, val: np.ndarray) -> dict[str, np.ndarray]:
    """Per-sample absolute errors; fk gives position distance and rotation angle."""
    if quantity == "fk":
        dp = np.linalg.norm(val[:, :3, 3] - ref[:, :3, 3], axis=-1)
        Rrel = np.swapaxes(ref[:, :3, :3], -1, -2) @ val[:, :3, :3]
        cos = np.clip((np.trace(Rrel, axis1=-2, axis2=-1) - 1) / 2, -1, 1)
        # arccos is ill-conditioned near 0: use the norm of the skew part for small angles
        skew = 0.5 * (Rrel - np.swapaxes(Rrel, -1, -2))
        ang = np.where(cos > 0.99, np.arcsin(np.clip(np.linalg.norm(skew, axis=(-2, -1)) / np.sqrt(2), 0, 1)),
                       np.arccos(cos))
        bad = ~np.isfinite(val).all(axis=(-2, -1))
        return {"fk_pos": np.where(bad, np.inf, dp), "fk_rot": np.where(bad, np.inf, ang)}
    d = np.abs(val - ref).reshape(len(ref), -1)
    err = np.where(np.isfinite(d).all(axis=1), d.max(axis=1, initial=0.0), np.inf)
    return {quantity: err}


def _scale(quantity: str, ref: np.ndarray, scales: tp.RobotScales) -> float:
    if quantity == "fk_pos":
        mag = float(np.abs(ref[:, :3, 3]).max())
    elif quantity == "fk_rot":
        mag = 1.0
    else:
        mag = float(np.nanmax(np.abs(ref))) if ref.size else 0.0
    return max(mag, scales.floor(quantity))


@dataclass
class RobotResult:
    """Everything the cross-check found for one robot."""

    robot: Robot
    label: str
    rows: pd.DataFrame
    reference: dict[str, Evaluation]
    engines: dict[str, dict[str, Evaluation]]
    localisation: dict[str, list[dict[str, Any]]] = field(default_factory=dict)


def crosscheck_robot(
    robot: Robot,
    label: str,
    engines: dict[str, Any],
    states: States,
    *,
    seed: int,
    rotor_model: RotorModel = "armature",
    quantities: tuple[str, ...] = ALL_QUANTITIES,
    localise: bool = True,
    tol: float = tp.TOL,
) -> RobotResult:
    """Compare ``engines`` (name -> built engine) with the reference on ``states``."""
    ref_engine = RefmodelEngine(robot, rotor_model)
    ref = {q: evaluate(ref_engine, q, states) for q in quantities}
    scales = tp.robot_scales(robot)
    M_ref = ref["M"].values if "M" in ref else evaluate(ref_engine, "M", states).values
    cond = np.linalg.cond(M_ref) if M_ref is not None else None
    rows: list[pd.DataFrame] = []
    results: dict[str, dict[str, Evaluation]] = {}
    for name, engine in engines.items():
        results[name] = {}
        for quantity in quantities:
            ev = evaluate(engine, quantity, states)
            results[name][quantity] = ev
            rows += _rows(label, name, quantity, ev, ref[quantity], scales, cond, seed, tol)
    if rotor_model == "armature" and any(j.rotor is not None and j.rotor.inertia for j in robot.joints):
        rows += _rotor_rows(robot, label, states, ref, scales, seed, quantities)
    df = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(columns=COLUMNS)
    result = RobotResult(robot, label, df, ref, results)
    if localise:
        from reports.localise import localise_engine

        for name, engine in engines.items():
            bad = df[(df.engine == name) & (df.verdict == tp.DISCREPANCY)]
            if len(bad):
                result.localisation[name] = localise_engine(robot, ref_engine, engine, states, bad, rotor_model)
    return result


def _frame(base: dict[str, Any], quantity: str, err: np.ndarray, scale: float, tol: np.ndarray | float,
           verdict: np.ndarray | str, errors: dict[int, str] | None = None) -> pd.DataFrame:
    """One row per sample (columns of COLUMNS), built column-wise (a dict per row is ~20x slower)."""
    n = len(err)
    err = np.asarray(err, dtype=float)
    message = np.full(n, "", dtype=object)
    verdicts = np.array(np.broadcast_to(np.asarray(verdict, dtype=object), (n,)))
    for k, msg in (errors or {}).items():
        verdicts[k], message[k] = tp.ERROR, msg
    return pd.DataFrame({"robot": base["robot"], "engine": base["engine"], "quantity": quantity,
                         "sample": np.arange(n), "abs_err": err, "rel_err": err / scale,
                         "tol": np.broadcast_to(np.asarray(tol, dtype=float), (n,)), "verdict": verdicts,
                         "seed": base["seed"], "message": message}, columns=COLUMNS)


def _rows(label: str, engine: str, quantity: str, ev: Evaluation, ref: Evaluation, scales: tp.RobotScales,
          cond: np.ndarray | None, seed: int, base_tol: float = tp.TOL) -> list[pd.DataFrame]:
    base = {"robot": label, "engine": engine, "seed": seed}
    subs = ("fk_pos", "fk_rot") if quantity == "fk" else (quantity,)
    if ev.values is None or ref.values is None:
        status = ev.status if ev.values is None else ref.status
        msg = ev.message if ev.values is None else f"reference: {ref.message}"
        return [pd.DataFrame([{**base, "quantity": s, "sample": -1, "abs_err": np.nan, "rel_err": np.nan,
                               "tol": np.nan, "verdict": status, "message": msg} for s in subs], columns=COLUMNS)]
    if ev.values.shape != ref.values.shape:
        return [pd.DataFrame([{**base, "quantity": s, "sample": -1, "abs_err": np.nan, "rel_err": np.nan,
                               "tol": np.nan, "verdict": tp.DISCREPANCY, "message": f"shape {ev.values.shape[1:]}, "
                               f"expected {ref.values.shape[1:]}"} for s in subs], columns=COLUMNS)]
    out = []
    for sub, err in errors_of(quantity, ref.values, ev.values).items():
        scale = _scale(sub, ref.values, scales)
        tol = base_tol * np.asarray(cond, dtype=float) if quantity == "qdd" and cond is not None else base_tol
        rel = np.asarray(err, dtype=float) / scale
        with np.errstate(invalid="ignore"):
            verdict = np.where(np.isfinite(rel) & (rel <= tol), tp.AGREES, tp.DISCREPANCY)  # tp.verdict, vectorised
        out.append(_frame(base, sub, err, scale, tol, verdict.astype(object), ev.errors))
    return out


def _rotor_rows(robot: Robot, label: str, states: States, ref: dict[str, Evaluation], scales: tp.RobotScales,
                seed: int, quantities: tuple[str, ...]) -> list[pd.DataFrame]:
    """Size of the full rotor model minus the armature model (a declared modelling difference)."""
    full = RefmodelEngine(robot, "full")
    out = []
    base = {"robot": label, "engine": "refmodel", "seed": seed}
    for quantity in (q for q in ROTOR_SENSITIVE if q in quantities):
        ev = evaluate(full, quantity, states)
        if ev.values is None or ref[quantity].values is None:
            continue
        err = errors_of(quantity, ref[quantity].values, ev.values)[quantity]
        scale = _scale(quantity, ref[quantity].values, scales)
        frame = _frame(base, quantity, err, scale, np.nan, tp.MODELLING)
        frame["message"] = "full rotor model (textbook coupling) minus armature model diag(k_r^2 I_m)"
        out.append(frame)
    return out
