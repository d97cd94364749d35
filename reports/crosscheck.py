"""The cross-check: every available quantity of every engine against the reference.

For a robot, engines and N seeded states (q within limits, qd, qdd, tau, wrench; see
:func:`refmodel.sampling.sample_states`), each engine's quantities are compared with the
reference (:class:`adapters.refmodel_.RefmodelEngine`, in the rotor model the engines
represent) under the policy of :mod:`reports.tolerances`. Results: a tidy DataFrame, one
row per (robot, engine, build mode, quantity, sample) with abs_err, rel_err, tol, verdict, seed and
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
from refmodel.state import State
from reports import tolerances as tp
from reports.importer import blame_importers
from reports.rows import COLUMNS, as_loaded, from_codes, split_label

#: quantity -> (engine method, state fields it takes). fk splits into fk_pos and fk_rot.
QUANTITIES = QUANTITY_METHODS
ALL_QUANTITIES = tuple(QUANTITIES)
#: Why qdd is not compared on a robot whose B(q) is singular.
SINGULAR_B = ("B(q) is singular: a joint moves no mass (links without <inertial>, kinematics only), "
              "so forward dynamics is undefined")
#: Quantities that change between the full and the armature rotor model.
ROTOR_SENSITIVE = ("M", "C", "bias", "tau", "qdd", "T")


def row_quantities(quantity: str) -> tuple[str, ...]:
    """The rows' quantities of a protocol quantity: fk gives fk_pos and fk_rot, the others themselves."""
    return ("fk_pos", "fk_rot") if quantity == "fk" else (quantity,)


@dataclass
class Evaluation:
    """Values of one quantity over the samples (NaN where a sample failed)."""

    values: np.ndarray | None  # (N, ...) or None when not available
    errors: dict[int, str] = field(default_factory=dict)
    status: str = "ok"  # "ok" | "not available" | "error"
    message: str = ""


def _call(fn: Callable[..., Any], args: list[np.ndarray]) -> np.ndarray:
    return np.asarray(fn(*args), dtype=float)


def engine_values(engine: Any, quantity: str, states: State) -> Evaluation:
    """The values of one quantity of ``engine`` over all samples of ``states``: in one call for
    engines that say they are batched, else (or when that call fails) one sample at a time, so
    that a failure is attributed to its sample."""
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
    d = np.subtract(val, ref).reshape(len(ref), -1)
    np.abs(d, out=d)
    err = d.max(axis=1, initial=0.0)  # NaN propagates through max
    err[np.isnan(err)] = np.inf  # a non-finite value is an infinite error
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
    cond: np.ndarray | None = None  # cond_2(B_ref) per sample (scales the qdd tolerance)


def crosscheck_robot(
    robot: Robot,
    label: str,
    engines: dict[str, Any],
    states: State,
    *,
    seed: int,
    rotor_model: RotorModel = "armature",
    quantities: tuple[str, ...] = ALL_QUANTITIES,
    localise: bool = True,
    tol: float = tp.TOL,
) -> RobotResult:
    """Compare ``engines`` with the reference on ``states``.

    ``engines`` maps an engine label (:func:`reports.rows.engine_label`: ``"pinocchio"`` for the
    model the adapter built, ``"pinocchio (native)"`` for the one its importer read) to the
    engine; the rows' ``engine`` and ``build`` columns come from the label, the localisation is
    keyed by it."""
    ref_engine = RefmodelEngine(robot, rotor_model)
    ref = {q: engine_values(ref_engine, q, states) for q in quantities}
    scales = tp.robot_scales(robot)
    M_ref = ref["M"].values if "M" in ref else engine_values(ref_engine, "M", states).values
    cond = tp.condition_numbers(M_ref) if M_ref is not None else None
    if "qdd" in ref and ref["qdd"].values is None and cond is not None and \
            not (cond < 1 / np.finfo(float).eps).all():  # the reference could not solve B qdd = tau
        ref["qdd"] = Evaluation(None, status=tp.NOT_AVAILABLE, message=SINGULAR_B)
    rows: list[Block] = []
    results: dict[str, dict[str, Evaluation]] = {}
    scale_of: dict[str, float] = {}
    for name, engine in engines.items():
        results[name] = {}
        for quantity in quantities:
            ev = engine_values(engine, quantity, states)
            results[name][quantity] = ev
            rows += _rows(name, quantity, ev, ref[quantity], scales, cond, tol, scale_of)
    if rotor_model == "armature" and any(j.rotor is not None and j.rotor.inertia for j in robot.joints):
        rows += _rotor_rows(robot, states, ref, scales, quantities)
    df = rows_table(label, seed, rows)
    result = RobotResult(robot, label, df, ref, results, cond=cond)
    if localise:
        from reports.localise import localise_engine

        for name, engine in engines.items():
            engine_name, build = split_label(name)
            bad = df[(df.engine == engine_name) & (df.build == build) & (df.verdict == tp.DISCREPANCY)]
            if len(bad):
                result.localisation[name] = localise_engine(robot, ref_engine, engine, states, bad, rotor_model)
        origin = {name: src.origin for name, e in engines.items() if (src := getattr(e, "native_source", None))}
        blame_importers(robot, df, result.localisation, origin)
    return result


@dataclass
class Block:
    """The rows of one (engine, quantity), column-wise: per-sample arrays, verdicts as codes
    into :data:`reports.tolerances.VERDICTS`, the message ``message`` on every row except those in ``messages``
    (row -> text). A DataFrame per block, or a dict per row, costs 5x to 20x more."""

    engine: str
    quantity: str
    sample: np.ndarray
    abs_err: np.ndarray
    rel_err: np.ndarray
    tol: np.ndarray
    verdict: np.ndarray
    message: str = ""
    messages: dict[int, str] = field(default_factory=dict)


def _block(engine: str, quantity: str, err: np.ndarray, scale: float, tol: np.ndarray | float,
           verdict: np.ndarray | str, errors: dict[int, str] | None = None, message: str = "") -> Block:
    """One row per sample; ``verdict`` a string or codes; ``errors`` (sample -> message) become error rows."""
    n = len(err)
    err = np.asarray(err, dtype=float)
    codes = np.full(n, tp.VERDICTS.index(verdict), dtype=np.int8) if isinstance(verdict, str) \
        else np.asarray(verdict, dtype=np.int8).copy()
    for k in errors or {}:
        codes[k] = tp.VERDICTS.index(tp.ERROR)
    return Block(engine, quantity, np.arange(n), err, err / scale, np.broadcast_to(np.asarray(tol, dtype=float), (n,)),
                 codes, message, dict(errors or {}))


def _single(engine: str, quantity: str, verdict: str, message: str) -> Block:
    """The one row (sample -1, no numbers) of a quantity that was not compared."""
    nan = np.array([np.nan])
    return Block(engine, quantity, np.array([-1]), nan, nan, nan, np.array([tp.VERDICTS.index(verdict)], dtype=np.int8),
                 message)


def rows_table(label: str, seed: int, blocks: list[Block]) -> pd.DataFrame:
    """The rows of the blocks as one DataFrame of :data:`COLUMNS` (labels categorical, see :mod:`reports.rows`)."""
    if not blocks:
        return as_loaded(pd.DataFrame(columns=COLUMNS))
    sizes = [len(b.sample) for b in blocks]
    engines = list(dict.fromkeys(b.engine for b in blocks))
    quantities = list(dict.fromkeys(b.quantity for b in blocks))
    code = {m: i for i, m in enumerate(dict.fromkeys(["", *(b.message for b in blocks),
                                                      *(m for b in blocks for m in b.messages.values())]))}
    texts = list(code)  # an engine failing on every sample may give as many messages as samples
    message = np.repeat(np.array([code[b.message] for b in blocks], dtype=np.int32), sizes)
    start = 0
    for b, size in zip(blocks, sizes):
        for k, m in b.messages.items():
            message[start + k] = code[m]
        start += size
    total = sum(sizes)
    names = list(dict.fromkeys(split_label(e)[0] for e in engines))
    builds = list(dict.fromkeys(split_label(e)[1] for e in engines))
    return pd.DataFrame({
        "robot": from_codes(np.zeros(total, dtype=np.int8), [label]),
        "engine": from_codes(np.repeat([names.index(split_label(b.engine)[0]) for b in blocks], sizes), names),
        "build": from_codes(np.repeat([builds.index(split_label(b.engine)[1]) for b in blocks], sizes), builds),
        "quantity": from_codes(np.repeat([quantities.index(b.quantity) for b in blocks], sizes), quantities),
        "sample": np.concatenate([b.sample for b in blocks]).astype(np.int64),
        "abs_err": np.concatenate([b.abs_err for b in blocks]),
        "rel_err": np.concatenate([b.rel_err for b in blocks]),
        "tol": np.concatenate([b.tol for b in blocks]),
        "verdict": from_codes(np.concatenate([b.verdict for b in blocks]), list(tp.VERDICTS)),
        "seed": np.full(total, seed, dtype=np.int64),
        "message": from_codes(message, texts),
    }, columns=COLUMNS)


def _rows(engine: str, quantity: str, ev: Evaluation, ref: Evaluation, scales: tp.RobotScales,
          cond: np.ndarray | None, base_tol: float = tp.TOL, scale_of: dict[str, float] | None = None) -> list[Block]:
    """The rows of one engine's quantity. ``scale_of``: the sweep's scale per (sub-)quantity,
    filled on first use (it depends on the reference only, so engines share it)."""
    scale_of = {} if scale_of is None else scale_of
    subs = row_quantities(quantity)
    if ev.values is None or ref.values is None:
        status = ev.status if ev.values is None else ref.status
        msg = ev.message if ev.values is None else f"reference: {ref.message}"
        return [_single(engine, s, status, msg) for s in subs]
    if ev.values.shape != ref.values.shape:
        msg = f"shape {ev.values.shape[1:]}, expected {ref.values.shape[1:]}"
        return [_single(engine, s, tp.DISCREPANCY, msg) for s in subs]
    out = []
    for sub, err in errors_of(quantity, ref.values, ev.values).items():
        if sub not in scale_of:
            scale_of[sub] = _scale(sub, ref.values, scales)
        scale = scale_of[sub]
        tol = base_tol * np.asarray(cond, dtype=float) if quantity == "qdd" and cond is not None else base_tol
        rel = np.asarray(err, dtype=float) / scale
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(rel) & (rel <= tol)  # tp.verdict, vectorised
        verdict = np.where(ok, tp.VERDICTS.index(tp.AGREES), tp.VERDICTS.index(tp.DISCREPANCY))
        if sub == "U" and not ok.all():
            datum = _datum_offset(ref.values, ev.values, scale * base_tol)
            if datum is not None:
                out.append(_block(engine, sub, err, scale, tol, tp.MODELLING, ev.errors, message=datum))
                continue
        out.append(_block(engine, sub, err, scale, tol, verdict, ev.errors))
    return out


def _datum_offset(ref: np.ndarray, val: np.ndarray, atol: float) -> str | None:
    """The message of a potential energy that differs by one constant on every sample (another
    datum, the zero of U: Siciliano 7.1.3 defines U up to a constant, and g = dU/dq does not see
    it), None when the difference is not a constant within ``atol``."""
    d = np.asarray(val, dtype=float) - np.asarray(ref, dtype=float)
    if len(d) < 2 or not np.isfinite(d).all():
        return None
    c = float(np.median(d))
    if np.abs(d - c).max() > atol:
        return None
    return (f"potential energy datum: U differs by the constant {c:.6g} J on every sample (another zero of U; "
            "g = dU/dq is the same)")


def _rotor_rows(robot: Robot, states: State, ref: dict[str, Evaluation], scales: tp.RobotScales,
                quantities: tuple[str, ...]) -> list[Block]:
    """Size of the full rotor model minus the armature model (a declared modelling difference)."""
    full = RefmodelEngine(robot, "full")
    out = []
    for quantity in (q for q in ROTOR_SENSITIVE if q in quantities):
        ev = engine_values(full, quantity, states)
        ref_values = ref[quantity].values
        if ev.values is None or ref_values is None:
            continue
        err = errors_of(quantity, ref_values, ev.values)[quantity]
        scale = _scale(quantity, ref_values, scales)
        out.append(_block("refmodel", quantity, err, scale, np.nan, tp.MODELLING,
                          message="full rotor model (textbook coupling) minus armature model diag(k_r^2 I_m)"))
    return out
