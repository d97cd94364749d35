"""Reproducing a row of ``results.csv``: its state and the ``robocheck eval`` command.

The states of a run are drawn chunk by chunk (:mod:`reports.chunks`: a run of at most
1000 states is :func:`refmodel.sampling.sample_states` ``(robot, N, seed)``),
deterministically, so the state of row (robot, sample k) is recomputed from the run's
settings: q, qd always; qdd for tau, tau for qdd, the wrench for static_torque. The command
evaluates the row's quantity on the row's engine at that state, in the run's rotor model::

    robocheck eval ROBOT --engine ENGINE [--build native] --q ... --qd ... [--qdd|--tau|--wrench ...] \
        --quantities Q --rotor-model R

and the same with ``--engine refmodel`` gives the reference; the row's abs_err is the
error of the first against the second (:func:`reports.crosscheck.errors_of`). Numbers
are printed with ``repr`` (the shortest text that parses back to the same double), so the
command evaluates the engine at exactly the sampled state.
"""

from __future__ import annotations

import base64
import shlex
from typing import Any

import numpy as np

from refmodel.state import State
from reports.chunks import RunStates
from reports.rows import split_label

#: Extra state a (sub)quantity needs besides q and qd, as ``robocheck eval`` options.
EXTRA = {"tau": "qdd", "qdd": "tau", "static_torque": "wrench"}


def eval_quantity(quantity: str) -> str:
    """The ``eval`` quantity of a results row (fk_pos and fk_rot both come from fk)."""
    return "fk" if quantity in ("fk_pos", "fk_rot") else quantity


def vector(x: np.ndarray) -> str:
    """Comma-separated, exactly round-tripping decimal text of a vector."""
    return ",".join(repr(float(v)) for v in np.asarray(x, dtype=float).ravel())


def state_of(states: State | RunStates, k: int, quantity: str) -> dict[str, np.ndarray]:
    """The parts of sample ``k`` that ``quantity`` needs (q, qd, and at most one extra)."""
    state = states[k]
    out = {"q": state.q, "qd": state.qd}
    extra = EXTRA.get(eval_quantity(quantity))
    if extra:
        out[extra] = getattr(state, extra)
    return out


def eval_args(robot_spec: str, engine: str, quantity: str, state: dict[str, np.ndarray],
              rotor_model: str) -> list[str]:
    """The argument list of ``robocheck eval`` reproducing one row (without the program name);
    ``engine`` is the row's engine label (:func:`reports.rows.engine_label`)."""
    name, build = split_label(engine)
    args = ["eval", robot_spec, "--engine", name, *(["--build", build] if build != "built" else [])]
    for name, value in state.items():
        text = vector(value)
        # "--q=-0.1,..." rather than "--q -0.1,...": a leading minus must not read as an option
        args.append(f"--{name}={text}" if text.startswith("-") else f"--{name}")
        if not text.startswith("-"):
            args.append(text)
    args += ["--quantities", eval_quantity(quantity), "--rotor-model", rotor_model]
    return args


def command(robot_spec: str, engine: str, quantity: str, state: dict[str, np.ndarray], rotor_model: str) -> str:
    """The shell command (arguments quoted for a POSIX shell) reproducing one row."""
    return shlex.join(["robocheck", *eval_args(robot_spec, engine, quantity, state, rotor_model)])


def states_json(states: State) -> dict[str, Any]:
    """All states of a robot for the page's 'reproduce any row' form: per field, its row
    length and the float64 values (little-endian, row-major) in base64. Exact, and ~30x
    cheaper to write than JSON numbers (10,000 Panda states: 340k floats, ~0.15 s as JSON);
    report.js decodes it with atob into a Float64Array."""
    out: dict[str, Any] = {"n": len(states)}
    for f in ("q", "qd", "qdd", "tau", "wrench"):
        a = np.ascontiguousarray(getattr(states, f), dtype="<f8")
        out[f] = {"cols": int(a.shape[1]) if a.ndim == 2 else 1, "f64": base64.b64encode(a.tobytes()).decode("ascii")}
    return out
