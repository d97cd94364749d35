"""Glue between the test modules, the checks, Hypothesis and the counterexample files.

:data:`PROPERTIES` lists every property (name -> check, the ``robocheck eval``
quantities that show it, the robots it runs on and its extra draws); :func:`cases` is the
Hypothesis strategy of a property's examples; :func:`run` runs one example on one engine
spec and raises :class:`PropertyViolation` on failure. In Hypothesis' final replay of the
shrunk example it first looks for a smaller failing robot (:func:`reduce_by_deleting_joints`,
:func:`search_smaller`), then writes the counterexample files and ends the message with
the command that reproduces it. :func:`suite_settings` applies the chosen settings
profile (the pytest plugin's ``ci`` by default).

Build mode (:func:`suite_build`): by default the engines build their models from the
generated DH robots (``built``). With ``ROBOCHECK_BUILD=native`` in the environment the
examples are URDF robots of :func:`cases.strategies.urdf_robots` written to files
(:mod:`cases.properties.robot_files`) and each engine's own importer reads them
(``make_engine(..., build="native")``); an engine without an importer for URDF skips
every property. Run it as ``ROBOCHECK_BUILD=native pytest --pyargs cases.properties
--robocheck-engine pinocchio``.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import os
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

from adapters.native_source import BUILD_MODES, BuildMode, NativeSourceUnavailable
from adapters.registry import engine_factory, make_engine
from cases.properties import checks, robot_files
from cases.properties.checks import Comparison, Context, ProtocolViolation
from cases.properties.counterexamples import write_counterexample
from cases.properties.variants import with_gravity
from cases.pytest_plugin import BUILD_ENV
from cases.strategies import gravities, robots_with_states, states, urdf_robots
from refmodel.robot import Robot, robot_from_dh
from refmodel.state import State

VERTICAL_GRAVITY = st.one_of(st.just((0.0, 0.0, -9.81)),
                             st.floats(-20.0, 20.0).map(lambda gz: (0.0, 0.0, float(gz))))


@dataclass(frozen=True)
class Property:
    """One identity: its ``check``, the ``quantities`` and state ``inputs`` of the reproducing
    ``robocheck eval`` command, keyword arguments of :func:`cases.strategies.robots`, and
    the ``extras`` it draws besides robot and state."""

    name: str
    check: Callable[[Context], list[Comparison]]
    quantities: tuple[str, ...]
    inputs: tuple[str, ...] = ("q",)
    robot_options: dict[str, Any] = field(default_factory=dict)
    extras: tuple[str, ...] = ()


PROPERTIES: dict[str, Property] = {p.name: p for p in (
    Property("B_symmetric_positive_definite", checks.mass_matrix_spd, ("M",)),
    Property("Bdot_minus_2C_skew", checks.mass_matrix_dot_skew, ("M", "C"), ("q", "qd")),
    Property("qd_N_qd_zero", checks.power_identity, ("M", "bias"), ("q", "qd")),
    Property("static_torque_JT_gamma", checks.static_torque_duality, ("static_torque", "J"), ("q", "wrench")),
    Property("virtual_work", checks.virtual_work, ("static_torque", "fk"), ("q", "wrench")),
    Property("tau_B_qdd_C_qd_g", checks.inverse_dynamics_equation, ("tau", "M", "C", "g", "bias"),
             ("q", "qd", "qdd")),
    Property("forward_inverts_inverse", checks.forward_inverts_inverse, ("tau", "qdd", "M"),
             ("q", "qd", "qdd", "tau")),
    Property("J_is_dFK_dq", checks.jacobian_fk, ("J", "fk")),
    Property("g_is_dU_dq", checks.gravity_gradient, ("g", "U")),
    Property("T_half_qd_B_qd", checks.kinetic_energy_form, ("T", "M"), ("q", "qd")),
    # Coulomb friction makes the motion non-smooth (stick-slip chattering of sgn(qd) under a
    # fixed-step integrator); the equations of motion check it, the energy balance does not.
    Property("energy_balance", checks.energy_balance, ("qdd", "T", "U"), ("q", "qd", "tau"),
             robot_options={"friction": "viscous"}),
    Property("B_independent_of_q1", checks.mass_matrix_q1_invariance, ("M",), extras=("q1",)),
    Property("g_linear_in_g0", checks.gravity_linearity, ("g",), extras=("gravity_scale",)),
    Property("base_rotation_invariance", checks.base_rotation_invariance, ("M", "g", "bias"), ("q", "qd"),
             robot_options={"gravity": VERTICAL_GRAVITY}, extras=("psi",)),
)}

#: (property, engine spec) -> number of examples run (the robots tried), in this process
EXAMPLES: Counter[tuple[str, str]] = Counter()
#: (property, engine spec) -> reason, for engines without a quantity of the property
SKIPPED: dict[tuple[str, str], str] = {}


class PropertyViolation(AssertionError):
    """A property does not hold within its tolerance; the message names the files and the command."""


class NativeBuildUnavailable(NotImplementedError):
    """The engine has no importer for the example's robot file (native build mode): a skip."""




def suite_build() -> BuildMode:
    """The build mode the suite runs in: ``$ROBOCHECK_BUILD`` ("built" or "native"), default "built"."""
    value = os.environ.get(BUILD_ENV, "").strip() or "built"
    if value not in BUILD_MODES:
        raise ValueError(f"{BUILD_ENV}={value}: expected one of {', '.join(BUILD_MODES)}")
    return value  # type: ignore[return-value]


@dataclass(frozen=True, eq=False)
class Case:
    """One example: a robot, a state and the property's extra draws; ``build`` how the
    engines build their model of the robot ("native": from its file, ``robot.source``)."""

    robot: Robot
    state: State
    extras: dict[str, float] = field(default_factory=dict)
    build: BuildMode = "built"

    def __repr__(self) -> str:
        kinds = "".join("R" if k == "revolute" else "P" for k in self.robot.kinds)
        extras = "".join(f", {k}={v!r}" for k, v in self.extras.items())
        where = f" {self.robot.source}, native" if self.build == "native" else ""
        return f"Case(<{_joints(self.robot.n)} {kinds} {self.robot.convention}{where}>, {self.state!r}{extras})"

    def _repr_pretty_(self, p: Any, cycle: bool) -> None:  # Hypothesis' printer: keep it one line
        p.text(repr(self))


def _first_joint_range(robot: Robot) -> tuple[float, float]:
    """Range of q_1: the first joint's limits, else [-pi, pi] rad (revolute) or [-1, 1] m (prismatic)."""
    j = robot.joints[0]
    return j.limits if j.limits else ((-math.pi, math.pi) if j.kind == "revolute" else (-1.0, 1.0))


@functools.cache
def _urdf_texts(max_joints: int, friction: bool | str) -> st.SearchStrategy[str]:
    return urdf_robots(max_joints=max_joints, friction=friction)


_GRAVITIES = gravities()


@st.composite
def _native_robots_with_states(draw: st.DrawFn, prop: Property, max_joints: int | None) -> tuple[Robot, State]:
    """A robot of :func:`cases.strategies.urdf_robots` (1 to 7 joints) loaded from its file,
    under a gravity g0 drawn as for the built robots (URDF cannot say it: the engines set it),
    and a state of it. The property's robot options friction and gravity apply."""
    options = dict(prop.robot_options)
    friction = options.pop("friction", True)
    gravity = options.pop("gravity", None)
    if options:
        raise ValueError(f"property {prop.name}: robot options {sorted(options)} have no URDF form")
    robot = robot_files.load_text(draw(_urdf_texts(7 if max_joints is None else min(max_joints, 7), friction)))
    robot = with_gravity(robot, draw(_GRAVITIES if gravity is None else gravity))
    return robot, draw(states(robot))


@st.composite
def _cases(draw: st.DrawFn, prop: Property, max_joints: int | None = None, build: BuildMode = "built") -> Case:
    if build == "native":
        robot, state = draw(_native_robots_with_states(prop, max_joints))
    else:
        options = dict(prop.robot_options)
        if max_joints is not None:
            options["max_joints"] = max_joints
        robot, state = draw(robots_with_states(**options))
    extras: dict[str, float] = {}
    if "q1" in prop.extras:
        lo, hi = _first_joint_range(robot)
        extras["q1"] = draw(st.floats(lo, hi, allow_subnormal=False))
    if "gravity_scale" in prop.extras:
        extras["gravity_scale"] = draw(st.one_of(st.just(-1.0), st.floats(-3.0, 3.0, allow_subnormal=False)))
    if "psi" in prop.extras:
        extras["psi"] = draw(st.floats(-math.pi, math.pi, allow_subnormal=False))
    return Case(robot, state, extras, build)


def cases(name: str, build: BuildMode | None = None) -> st.SearchStrategy[Case]:
    """The examples of property ``name``: robots, states and extras. Built mode (default:
    :func:`suite_build`): DH robots of 1 to 8 joints; native: URDF robots of 1 to 7 joints
    read from files by each engine's importer."""
    return _cases_of(name, build or suite_build())


@functools.cache
def _cases_of(name: str, build: BuildMode) -> st.SearchStrategy[Case]:
    return _cases(PROPERTIES[name], None, build)


def suite_settings(test: Callable[..., Any]) -> Callable[..., Any]:
    """Apply the settings profile chosen for the suite (``ci`` unless one is asked for)."""
    from cases.pytest_plugin import register_profiles, suite_profile

    register_profiles()
    parent = settings.get_profile(suite_profile())
    # settings.default is Optional in Hypothesis' annotations but never None once a profile is loaded
    return settings(parent, verbosity=settings.default.verbosity)(test)  # type: ignore[union-attr]


def _inputs(prop: Property, ctx: Context) -> dict[str, Any]:
    values = {k: getattr(ctx.state, k) for k in prop.inputs}
    values.update({k: v for k, v in ctx.inputs.items() if k in prop.inputs})
    return values


def _make(spec: str, robot: Robot, build: BuildMode) -> object:
    """The engine ``spec`` for ``robot`` in build mode ``build`` (no importer: a skip)."""
    try:
        return make_engine(spec, robot, build=build)
    except NativeSourceUnavailable as e:
        raise NativeBuildUnavailable(str(e)) from e


def _evaluate(prop: Property, spec: str, case: Case) -> tuple[Context, list[Comparison]]:
    """Run the check; NotImplementedError propagates, a wrong output shape is a failed comparison."""
    ctx = Context(make=lambda robot: _make(spec, robot, case.build), robot=case.robot, state=case.state,
                  extras=dict(case.extras))
    try:
        return ctx, prop.check(ctx)
    except ProtocolViolation as e:  # wrong output shape, or the engine raised on this valid robot
        return ctx, [Comparison(f"engine protocol: {e}", np.nan, 0.0)]


def representable(case: Case, spec: str) -> Case:
    """The example as engine ``spec`` can represent it: for an engine that declares
    ``models_rotor_inertia = False`` (no joint armature, adapters.protocol) the rotors'
    inertia I_m is set to 0, rotor masses and everything else kept. Applied to the drawn
    example, so every engine is checked on the same draws and nothing is filtered."""
    if getattr(engine_factory(spec), "models_rotor_inertia", True) or not case.robot.armature.any():
        return case
    from cases.properties.variants import without_rotor_inertia

    return Case(without_rotor_inertia(case.robot), case.state, case.extras, case.build)


def keep_joints(case: Case, keep: tuple[int, ...]) -> Case:
    """The example with only the joints ``keep`` (0-based, in order): their DH rows, link data
    and state entries (same base, tool, gravity and wrench); q_1 of the extras kept within
    the new first joint's range."""
    from cases.properties.variants import link_specs

    robot = case.robot
    specs = link_specs(robot)
    rows = [robot.dh[i] for i in keep]  # type: ignore[index]
    tag = "".join("R" if r.joint == "revolute" else "P" for r in rows)
    reduced = robot_from_dh(f"hypothesis_{tag}_{robot.convention}", rows,
                            [dataclasses.replace(specs[i], name=f"link{j + 1}") for j, i in enumerate(keep)],
                            convention=robot.convention, gravity=robot.gravity,  # type: ignore[arg-type]
                            base=robot.base_xyz_rpy, tool=robot.tool_xyz_rpy, source=robot.source)
    idx = list(keep)
    st_ = case.state
    state = State(q=st_.q[idx], qd=st_.qd[idx], qdd=st_.qdd[idx], tau=st_.tau[idx], wrench=st_.wrench)
    extras = dict(case.extras)
    if "q1" in extras:
        lo, hi = _first_joint_range(reduced)
        extras["q1"] = min(hi, max(lo, extras["q1"]))
    return Case(reduced, state, extras, case.build)


def reduce_by_deleting_joints(prop: Property, spec: str, case: Case) -> tuple[Case, list[int]]:
    """The smallest sub-chain that still fails: keep 1, then 2, ... of the n joints (every
    subset, in order; at most 2^n - 2 checks, only for the final shrunk example).

    Hypothesis' shrinker deletes leading and trailing joints but cannot delete interior
    joints that together only add geometry; this finds, e.g., the 2-joint robot inside a
    shrunk 5-joint one. Returns the reduced example and the (1-based) joints deleted.
    A robot without a DH table (a URDF file, native build mode) is returned as it is.
    """
    if case.robot.dh is None:
        return case, []
    n = case.robot.n
    for size in range(1, n):
        for keep in itertools.combinations(range(n), size):
            candidate = keep_joints(case, keep)
            try:
                _, comparisons = _evaluate(prop, spec, candidate)
            except Exception:  # a candidate the engine cannot evaluate is not a counterexample
                continue
            if any(not c.ok for c in comparisons):
                return candidate, [i + 1 for i in range(n) if i not in keep]
    return case, []


#: Examples per size of the search for a smaller counterexample (final replay only).
SMALLER_SEARCH_EXAMPLES = 200


def _fails(prop: Property, spec: str, case: Case) -> bool:
    try:
        _, comparisons = _evaluate(prop, spec, case)
    except Exception:  # an example the engine cannot evaluate is not a counterexample
        return False
    return any(not c.ok for c in comparisons)


def search_smaller(prop: Property, spec: str, n: int, build: BuildMode = "built") -> Case | None:
    """A failing example with fewer than ``n`` joints, by a fresh Hypothesis search over robots
    of 1, 2, ... n - 1 joints (:data:`SMALLER_SEARCH_EXAMPLES` each, derandomised, shrunk).

    Shrinking only simplifies values and deletes joints; a robot of n joints whose bug
    needs fewer, but whose every smaller sub-chain passes (the geometry sits in interior
    joints, e.g. an angle carried by a joint that deleting would lose), is a local minimum
    for it. None when no smaller failing robot is found (or Hypothesis refuses the nested run).
    """
    from hypothesis import HealthCheck, Phase, find
    from hypothesis.errors import NoSuchExample

    search = settings(max_examples=SMALLER_SEARCH_EXAMPLES, derandomize=True, database=None, deadline=None,
                      phases=[Phase.generate, Phase.shrink], suppress_health_check=list(HealthCheck))
    for k in range(1, n):
        try:
            return find(_cases(prop, k, build).map(lambda c: representable(c, spec)), lambda c: _fails(prop, spec, c),
                        settings=search)
        except NoSuchExample:
            continue
        except Exception:  # e.g. FailedHealthCheck(nested_given) under a profile that does not suppress it
            return None
    return None


def _is_final() -> bool:
    """True in Hypothesis' final replay of the shrunk example (or when that cannot be told)."""
    try:
        from hypothesis.control import current_build_context

        return bool(getattr(current_build_context(), "is_final", True))
    except Exception:  # outside a Hypothesis test (a direct call): behave as final
        return True


def run(name: str, spec: str, case: Case, *, write: bool = True) -> None:
    """Check property ``name`` on engine ``spec`` for one example (a pytest test body).

    An engine without one of the property's quantities (NotImplementedError), or without an
    importer for the example's file in the native build mode, skips the test. A violation
    raises :class:`PropertyViolation`; in Hypothesis' final replay of the shrunk example the
    example is first reduced further by deleting joints
    (:func:`reduce_by_deleting_joints`), then written out as a counterexample whose
    reproducing command ends the message. ``write=False`` (a task of ``robocheck sweep``,
    whose client replays and shrinks the failure itself) never reduces nor writes: the
    message lists the failed comparisons.
    """
    prop = PROPERTIES[name]
    EXAMPLES[(name, spec)] += 1
    case = representable(case, spec)
    try:
        ctx, comparisons = _evaluate(prop, spec, case)
    except NotImplementedError as e:
        import pytest

        if isinstance(e, NativeBuildUnavailable):
            reason = f"engine {spec!r} has no native build (model importer) for the robot file: {e}"
        else:
            reason = f"engine {spec!r} does not provide a quantity of {name}: {e or 'not available'}"
        SKIPPED[(name, spec)] = reason
        pytest.skip(reason)
    if all(c.ok for c in comparisons):
        return
    message = f"property {name} fails on engine {spec!r}"
    if not write:
        message += f" for {case.robot.name} ({_joints(case.robot.n)}):\n" + "\n".join(
            f"  {c}" for c in comparisons if not c.ok)
    elif _is_final():
        message = _write(prop, spec, case, ctx, comparisons)
    raise PropertyViolation(message)


def _joints(n: int) -> str:
    return f"{n} joint" if n == 1 else f"{n} joints"


def _write(prop: Property, spec: str, case: Case, ctx: Context, comparisons: list[Comparison]) -> str:
    """Reduce, write the counterexample files, and return the failure message."""
    shrunk_n = case.robot.n
    reduced, deleted = reduce_by_deleting_joints(prop, spec, case)
    how = ""
    if deleted:
        case = reduced
        how = f"it still fails without its joints {', '.join(map(str, deleted))}"
    if case.robot.n > 1:
        smaller = search_smaller(prop, spec, case.robot.n, case.build)
        if smaller is not None:
            case, deleted = smaller, []
            how = "a search over robots with fewer joints found this one"
    if how:
        ctx, comparisons = _evaluate(prop, spec, case)
    failed = [c for c in comparisons if not c.ok]
    robot = case.robot
    head = f"property {prop.name} fails on engine {spec!r} for {robot.name} ({_joints(robot.n)})"
    if how:
        head += f" (Hypothesis shrank the failing robot to {_joints(shrunk_n)}; {how})"
    head += ":"
    body = "\n".join(f"  {c}" for c in failed)
    record = {"extras": case.extras, "message": f"{head}\n{body}", "shrunk_joints": shrunk_n,
              "deleted_joints": deleted,
              "comparisons": [{"what": c.what, "error": c.error, "tolerance": c.tolerance} for c in comparisons]}
    path, commands = write_counterexample(prop.name, spec, robot, _inputs(prop, ctx), prop.quantities,
                                          variants=ctx.variants, record=record, build=case.build)
    also = "".join(f"\n  and: {c}" for c in commands[1:])
    return (f"{head}\n{body}\ncounterexample: {path} (state: {path.with_suffix('.json')})\n"
            f"reproduce: {commands[0]}{also}")
