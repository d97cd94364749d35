"""Registry of engines by name, filled by guarded imports; "module:attribute" plugs in a
third-party engine class (or factory) taking a :class:`refmodel.robot.Robot`.

What counts as an engine factory (:func:`check_factory`, :func:`check_engine`): a callable
that can be called as ``factory(robot)`` (plus the ``rotor_model``, ``batched`` and
``native`` keywords it declares, see :func:`make_engine`) and returns an object with at least
one method of the Engine protocol (:data:`adapters.protocol.QUANTITY_METHODS`; a method it
lacks is "not available"). Anything else named by ``module:attribute`` (a constant, a
function of other arguments, a class whose instances have no protocol method) is bad input:
:class:`NotAnEngine`, exit code 2 in ``eval`` and, before anything is written, in ``run``.
A factory that raises when called is an engine failing to build (an error row in ``run``;
:class:`EngineFailed` in ``eval``).
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import inspect
import re
import sys
from collections.abc import Callable

from refmodel.errors import EngineNotAvailable, RobocheckError
from refmodel.robot import Robot

#: The engine every other one is compared with: the textbook reference.
REFERENCE = "refmodel"

#: name -> (module, class, pip extra to install (None: a dependency of robocheck itself), Python package it needs)
BUILTIN: dict[str, tuple[str, str, str | None, str | None]] = {
    "refmodel": ("adapters.refmodel_", "RefmodelEngine", None, None),
    "pinocchio": ("adapters.pinocchio_", "PinocchioEngine", None, "pinocchio"),
    "mujoco": ("adapters.mujoco_", "MujocoEngine", None, "mujoco"),
    "pybullet": ("adapters.pybullet_", "PybulletEngine", "pybullet", "pybullet"),
    "drake": ("adapters.drake_", "DrakeEngine", "drake", "pydrake"),
    "idyntree": ("adapters.idyntree_", "IdyntreeEngine", "idyntree", "idyntree"),
    "dart": ("adapters.dart_", "DartEngine", "dart", "dartpy"),
    "rtb": ("adapters.rtb_", "RtbEngine", "rtb", "roboticstoolbox"),
}


class UnknownEngine(RobocheckError, ValueError):
    """An engine name that is neither built in nor of the form module:attribute."""


class UnsupportedRotorModel(RobocheckError, ValueError):
    """An engine asked for a rotor model it cannot represent."""


class NotAnEngine(UnknownEngine):
    """A "module:attribute" that names no engine factory (see the module docstring)."""


class EngineFailed(RobocheckError):
    """An engine's own code raised while it was built or evaluated (``eval``: exit code 1, as
    the error row of ``run``). The message names the engine, the step and the exception."""

    exit_code = 1


#: A dotted Python module name (what "module:attribute" may name).
_MODULE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def available_engines() -> list[str]:
    """Built-in engines whose Python package can be imported here."""
    out = []
    for name, (_, _, _, pkg) in BUILTIN.items():
        if pkg is None or importlib.util.find_spec(pkg) is not None:
            out.append(name)
    return out


def engine_factory(spec: str) -> Callable[..., object]:
    """The class (or factory) behind an engine name or a "module:attribute" string."""
    if spec in BUILTIN:
        module, attr, extra, pkg = BUILTIN[spec]
        if pkg is not None and importlib.util.find_spec(pkg) is None:
            how = f"pip install 'robocheck[{extra}]'" if extra else "reinstall robocheck (pip install robocheck)"
            raise EngineNotAvailable(f"engine {spec!r} needs the Python package {pkg!r}: {how}")
    elif ":" in spec:
        module, attr = spec.split(":", 1)
        if not _MODULE.fullmatch(module) or not attr.isidentifier():
            raise UnknownEngine(f"engine: {spec!r} is not of the form module:attribute (a dotted module name "
                                "and an attribute name, e.g. mypackage.engines:MyEngine)")
    else:
        raise UnknownEngine(
            f"engine: unknown engine {spec!r} (built in: {', '.join(BUILTIN)}; or give module:attribute)"
        )
    try:
        mod = _import(module, quiet=spec in BUILTIN)
    except ImportError as e:
        raise UnknownEngine(f"engine: cannot import module {module!r} of {spec!r}: {e}") from e
    try:
        factory = getattr(mod, attr)
    except AttributeError as e:
        raise UnknownEngine(f"engine: module {module!r} has no attribute {attr!r}") from e
    check_factory(spec, factory)
    return factory  # type: ignore[no-any-return]


def _import(module: str, *, quiet: bool) -> object:
    """Import ``module``; ``quiet``: what its C code prints on import (pybullet's build-time
    banner on stderr) is dropped, so that a refusal stays one line."""
    if not quiet or module in sys.modules:
        return importlib.import_module(module)
    from adapters.engine_output import captured_output

    with captured_output([]):
        return importlib.import_module(module)


def check_factory(spec: str, factory: object, options: tuple[str, ...] = ()) -> None:
    """Raise :class:`NotAnEngine` unless ``factory`` can be called as ``factory(robot, **options)``
    (its signature is checked where Python can tell it; a builtin without one passes)."""
    if not callable(factory):
        raise NotAnEngine(f"engine: {spec!r} is a {type(factory).__name__}, not an engine class or factory "
                          "(a callable taking a robot)")
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):  # builtins without a signature: the call will tell
        return
    try:
        sig.bind(object(), **dict.fromkeys(options))
    except TypeError as e:
        call = ", ".join(["robot", *(f"{k}=..." for k in options)])
        raise NotAnEngine(f"engine: {spec!r} is not an engine factory: it cannot be called as "
                          f"{spec.split(':')[-1]}({call}) (signature {sig}: {e})") from None


def check_engine(spec: str, engine: object) -> None:
    """Raise :class:`NotAnEngine` when what a factory returned has no method of the Engine protocol."""
    from adapters.protocol import QUANTITY_METHODS

    methods = [m for m, _ in QUANTITY_METHODS.values()]
    if not any(callable(getattr(engine, m, None)) for m in methods):
        raise NotAnEngine(f"engine: {spec!r} returned a {type(engine).__name__}, not an engine: it has none "
                          f"of the protocol methods ({', '.join(methods)})")


def make_engine(spec: str, robot: Robot, rotor_model: str | None = None, *, batched: bool = False,
                build: str = "built") -> object:
    """Build the engine ``spec`` for ``robot``, optionally in a given rotor model.

    ``build="native"`` has the engine's own importer read the robot file
    (:mod:`adapters.native_source`): an engine with an importer declares the formats it reads in
    ``native_formats`` (preferred first) and takes a ``native`` keyword (a
    :class:`adapters.native_source.NativeSource`); one without raises
    :class:`adapters.native_source.NativeSourceUnavailable` ("not available" in a run).

    ``batched=True`` asks for an engine whose methods accept whole batches (the engines
    that offer it declare ``batch_option = True`` and take a ``batched`` keyword; others
    are built as usual and evaluated one sample at a time).

    An engine declares the rotor models it can represent in ``rotor_models`` (and then takes
    a ``rotor_model`` keyword); one that declares none is taken to model rotors as armature
    only, like Pinocchio's and MuJoCo's native models. Asking for a model an engine cannot
    represent is an :class:`UnsupportedRotorModel` error (exit code 2 in the CLI).
    """
    factory = engine_factory(spec)
    options: dict[str, object] = {"batched": True} if batched and getattr(factory, "batch_option", False) else {}
    if build == "native":
        from adapters.native_source import NativeSourceUnavailable, native_source

        formats = getattr(factory, "native_formats", None)
        if not formats:
            raise NativeSourceUnavailable(f"engine {spec!r} has no model importer (native build mode)")
        source = native_source(robot, tuple(formats))
        options["native"] = source
    elif build != "built":
        raise RobocheckError(f"--build: expected 'built', 'native' or 'both', got {build!r}")
    engine = _build(spec, factory, robot, rotor_model, options)
    check_engine(spec, engine)
    if build == "native":
        with contextlib.suppress(AttributeError, TypeError):  # a slotted or frozen engine keeps no note
            engine.native_source = source  # type: ignore[attr-defined]  # what its importer read
    return engine


def _build(spec: str, factory: Callable[..., object], robot: Robot, rotor_model: str | None,
           options: dict[str, object]) -> object:
    """The factory called with the rotor model it declares (see :func:`make_engine`)."""
    if rotor_model is None:
        check_factory(spec, factory, tuple(options))
        return factory(robot, **options)
    declared = getattr(factory, "rotor_models", None)
    supported = declared if declared is not None else ("armature",)
    if rotor_model not in supported:
        raise UnsupportedRotorModel(
            f"--rotor-model: engine {spec!r} cannot represent rotor model {rotor_model!r} "
            f"(it supports: {', '.join(supported)})"
        )
    # an engine that declares no rotor models is taken to be armature-only and built as is
    if declared is None:
        check_factory(spec, factory, tuple(options))
        return factory(robot, **options)
    check_factory(spec, factory, ("rotor_model", *options))
    return factory(robot, rotor_model=rotor_model, **options)
