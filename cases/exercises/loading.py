"""Exercise files (TOML): loading and validation, no SymPy.

An **exercise** (``cases/exercises/NAME.toml``) states a task on a robot and the form of
the answer::

    name = "dynamics_deluca_2r"
    title = "B(q), C(q, qd), g(q) of the 2R arm in the vertical plane"
    source = "De Luca, Robotics 2, 'Dynamic model of a 2R robot' (seed 000)"
    task = "..."                       # shown by `robocheck exercise show`

    [model]                            # a symbolic DH robot (or robot = "bundled_name",
                                       # or from = "other_exercise" to reuse its model)
    parameters = { l1 = "positive", d1 = "real", ... }   # domain: positive | nonnegative | real
    gravity = ["0", "-g0", "0"]        # g_0 in base axes (dynamics only)
    coefficients = { a1 = "I_c1zz + m1 d1^2 + ...", ... }  # optional dynamic coefficients
    instance = { robot = "deluca_2r", values = { l1 = 1.0, ... } }  # optional numeric twin

    [[model.links]]                    # one per DH row, A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)
    joint = "revolute"                 # the joint variable adds to theta (revolute) or d (prismatic)
    a = "l1"; alpha = "0"; d = "0"; theta = "0"
    mass = "m1"; com = ["-l1 + d1", "0", "0"]; inertia = { zz = "I_c1zz" }  # dynamics only

    [[entries]]                        # what the answer must contain
    key = "B"                          # the key in the answer's [answer] table
    kind = "matrix"                    # matrix | dh_table | ik_solutions | condition | factorisation | text
    quantity = "B"                     # fk | J | B | B_link | C | c | g | T | U   (matrix kind)
    rows = [1, 2, 6]                   # optional 1-based row / column selection (cols likewise)
    link = 3                           # B_link: contribution of link 3 to B
    space = "physical"                 # or "coefficients": compare in a1..ak as free symbols
    subs = { a2 = "0" }                # optional substitution applied to the reference
    points = 2                         # grading (robocheck exercise grade): the entry's points,
                                       # default 1 (text entries 0: graded by hand, see below)
    partial = "items"                  # "none" (default: all or nothing) or "items": points x the
                                       # fraction of its items right (elements, DH rows, solutions)

Expressions follow :mod:`cases.exercises.parser`. ``model.robot`` is a bundled robot or a
robot file (a relative path is relative to the exercise's folder), loaded with the exercise
so that its problems are reported as that field's; ``ik_solutions`` entries need it (a
spherical wrist, with a ``[target]``), every other kind but ``text`` needs
``[[model.links]]``. Limits: :data:`MAX_JOINTS` joints, :data:`MAX_DYNAMICS_JOINTS` for C, c,
g, T, U and factorisations (as ``robocheck exercise derive``). Every problem raises
:class:`ExerciseError` with ``FILE: FIELD: problem`` (exit code 2 in the CLI), through the
field reader of :mod:`refmodel.toml_fields`. Answer files are read by
:mod:`cases.exercises.answer_files`, with the same file limits (:func:`read_toml`: a regular
UTF-8 file of at most :data:`MAX_FILE_BYTES`, no dotted key of more than
:data:`refmodel.toml_fields.MAX_DOTTED_PARTS` parts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cases.exercises.parser import AnswerError, Namespace, Parsed, ParseError, check_name, parse_expression
from refmodel.errors import RobocheckError
from refmodel.file_reading import brief, read_regular_file
from refmodel.toml_fields import FieldReader, parse_toml

EXERCISES_DIR = Path(__file__).parent
ANSWERS_DIR = EXERCISES_DIR / "answers"

MAX_FILE_BYTES = 256_000
#: Joints of an exercise's robot: the closed forms of a 6-joint arm (fk, J, B element by
#: element: the Stanford arm's m_11) take seconds, of 7 joints (full B) most of a minute.
MAX_JOINTS = 6
#: Joints for C, c, g, T, U and factorisations (SymPy's full dynamic model: ~15 s at n = 4,
#: ~95 s at n = 5); the same limit as ``robocheck exercise derive``.
MAX_DYNAMICS_JOINTS = 4

DOMAINS = ("positive", "nonnegative", "real")
KINDS = ("matrix", "dh_table", "ik_solutions", "condition", "factorisation", "text")
QUANTITIES = ("fk", "J", "B", "B_link", "C", "c", "g", "T", "U")
CHECKS = ("vanish", "positive_definite", "diagonal_positive")
PARTIAL = ("none", "items")
#: The largest points an entry may carry (a typo such as 1e9 points is refused).
MAX_POINTS = 1000.0


class ExerciseError(AnswerError):
    """A malformed exercise file (``FILE: FIELD: problem``)."""


# --------------------------------------------------------------------------- data


@dataclass(frozen=True)
class LinkModel:
    """One DH row of a symbolic model with its (optional) inertial data."""

    joint: str
    a: Parsed
    alpha: Parsed
    d: Parsed
    theta: Parsed
    mass: Parsed | None = None
    com: tuple[Parsed, ...] | None = None
    inertia: dict[str, Parsed] | None = None  # xx yy zz xy xz yz (missing = 0)


@dataclass(frozen=True)
class Model:
    """The robot of an exercise: symbolic DH links, or a bundled robot by name."""

    parameters: dict[str, str]
    links: tuple[LinkModel, ...] = ()
    robot: str | None = None
    n_robot: int = 0
    gravity: tuple[Parsed, ...] | None = None
    coefficients: dict[str, Parsed] = field(default_factory=dict)
    instance: dict[str, Any] | None = None

    @property
    def n(self) -> int:
        return len(self.links) if self.links else self.n_robot

    @property
    def dynamic(self) -> bool:
        return bool(self.links) and all(lk.mass is not None for lk in self.links)


@dataclass(frozen=True)
class EntrySpec:
    """One entry the answer must give (see the module docstring for the fields)."""

    key: str
    kind: str
    title: str = ""
    quantity: str | None = None
    rows: tuple[int, ...] | None = None
    cols: tuple[int, ...] | None = None
    link: int | None = None
    space: str = "physical"
    subs: dict[str, Parsed] = field(default_factory=dict)
    check: str | None = None
    targets: tuple[Parsed, ...] = ()
    require: str = "equivalent"
    box: dict[str, tuple[float, float]] = field(default_factory=dict)
    skew: bool | None = None
    count: int | None = None
    shape: tuple[int, int] = (1, 1)
    namespace: Namespace = field(default_factory=Namespace)
    points: float = 1.0
    partial: str = "none"


@dataclass(frozen=True)
class Exercise:
    name: str
    title: str
    source: str
    task: str
    path: Path
    model: Model
    entries: tuple[EntrySpec, ...]
    target_names: tuple[str, ...] = ()
    target_rotation: tuple[tuple[float, ...], ...] | None = None
    target_tolerance: float = 1e-8

    def entry(self, key: str) -> EntrySpec:
        return next(e for e in self.entries if e.key == key)

    def all_names(self) -> Namespace:
        """The broadest namespace (answer definitions are parsed against it)."""
        return Namespace(self.model.n, True, (*self.model.parameters, *self.model.coefficients, *self.target_names))


# --------------------------------------------------------------------------- TOML reading


def read_toml(path: Path, error: type[AnswerError]) -> dict[str, Any]:
    """The parsed TOML of an exercise or answer file: a regular file (not a directory, a pipe
    or a device such as /dev/zero, which would hang or fill the memory) of at most
    MAX_FILE_BYTES UTF-8 bytes (a UTF-8 byte order mark is allowed), never read beyond that, and
    then valid TOML (:func:`refmodel.toml_fields.parse_toml`, as robot files)."""
    name = str(path)
    what = "an answer file" if error is AnswerError else "an exercise file"
    raw = read_regular_file(name, path, limit=MAX_FILE_BYTES, what=what, error=error)
    return parse_toml(name, raw, error)


class ExpressionFields(FieldReader[AnswerError]):
    """The field reader of exercise and answer files, with expressions and names."""

    def text(self, value: Any, where: str) -> str:
        """``value`` if it is a string."""
        if not isinstance(value, str):
            raise self.fail(where, f"expected a string, got {type(value).__name__}")
        return value

    def expr(self, value: Any, where: str, ns: Namespace) -> Parsed:
        """``value`` parsed as an expression in the names of ``ns``."""
        try:
            return parse_expression(value, ns)
        except ParseError as e:
            raise self.fail(where, str(e)) from None

    def triple(self, value: Any, where: str, ns: Namespace) -> tuple[Parsed, ...]:
        """A list of 3 expressions (a vector in some frame's axes)."""
        if not isinstance(value, list) or len(value) != 3:
            raise self.fail(where, "expected a list of 3 expressions")
        return tuple(self.expr(v, f"{where}[{j + 1}]", ns) for j, v in enumerate(value))

    def ints(self, value: Any, where: str, lo: int, hi: int) -> tuple[int, ...]:
        """A non-empty list of integers in lo..hi (1-based indices)."""
        if not isinstance(value, list) or not value or not all(type(v) is int and lo <= v <= hi for v in value) \
                or len(set(value)) != len(value):
            raise self.fail(where, f"expected a non-empty list of distinct integers in {lo}..{hi}")
        return tuple(value)

    def name(self, name: str, where: str, what: str) -> str:
        """``name`` if it may be declared as a ``what`` (parameter, coefficient)."""
        try:
            check_name(name, what)
        except ParseError as e:
            raise self.fail(where, str(e)) from None
        return name


# --------------------------------------------------------------------------- exercises


def exercise_names() -> list[str]:
    return sorted(p.stem for p in EXERCISES_DIR.glob("*.toml"))


def exercise_path(spec: str) -> Path:
    """A bundled exercise by name, or a path to an exercise file."""
    if spec in exercise_names():
        return EXERCISES_DIR / f"{spec}.toml"
    path = Path(spec)
    if path.suffix.lower() == ".toml":
        return path
    raise ExerciseError(spec, "exercise", f"not a bundled exercise ({', '.join(exercise_names())}) nor a .toml path")


def _parameters(f: ExpressionFields, m: dict[str, Any]) -> dict[str, str]:
    """[model.parameters]: name -> domain."""
    params = f.table(m.get("parameters", {}), "model.parameters")
    for name, dom in params.items():
        f.name(name, f"model.parameters.{name}", "parameter")
        if dom not in DOMAINS:
            raise f.fail(f"model.parameters.{name}", f"domain must be one of {', '.join(DOMAINS)}, got {dom!r}")
    return params


def _link(f: ExpressionFields, raw: Any, w: str, ns: Namespace) -> LinkModel:
    """One [[model.links]] table: the DH row and, when ``mass`` is given, the inertial data."""
    lk = f.table(raw, w, {"joint", "a", "alpha", "d", "theta", "mass", "com", "inertia", "name"})
    if lk.get("joint") not in ("revolute", "prismatic"):
        raise f.fail(f"{w}.joint", "expected 'revolute' or 'prismatic'")
    geo = {k: f.expr(lk.get(k, "0"), f"{w}.{k}", ns) for k in ("a", "alpha", "d", "theta")}
    mass = com = inertia = None
    if "mass" in lk:
        mass = f.expr(lk["mass"], f"{w}.mass", ns)
        com = f.triple(lk.get("com", ["0", "0", "0"]), f"{w}.com", ns)
        it = f.table(lk.get("inertia", {}), f"{w}.inertia", {"xx", "yy", "zz", "xy", "xz", "yz"})
        inertia = {k: f.expr(v, f"{w}.inertia.{k}", ns) for k, v in it.items()}
    return LinkModel(lk["joint"], geo["a"], geo["alpha"], geo["d"], geo["theta"], mass, com, inertia)


def _coefficients(f: ExpressionFields, m: dict[str, Any], params: dict[str, str],
                  ns: Namespace) -> dict[str, Parsed]:
    """[model.coefficients]: name -> definition in the parameters."""
    coeffs = {}
    for name, v in f.table(m.get("coefficients", {}), "model.coefficients").items():
        f.name(name, f"model.coefficients.{name}", "coefficient")
        if name in params:
            raise f.fail(f"model.coefficients.{name}", "a coefficient may not have the name of a parameter")
        coeffs[name] = f.expr(v, f"model.coefficients.{name}", ns)
    return coeffs


def _model(f: ExpressionFields, raw: dict[str, Any]) -> Model:
    m = f.table(raw, "model", {"parameters", "links", "robot", "gravity", "coefficients", "instance", "convention",
                               "from"})
    if "from" in m:  # the model of another bundled exercise
        if len(m) != 1:
            raise f.fail("model.from", "'from' replaces the whole [model] table")
        name = f.text(m["from"], "model.from")
        if name not in exercise_names() or name == Path(f.file).stem:
            raise f.fail("model.from", f"not another bundled exercise ({', '.join(exercise_names())})")
        return load_exercise(name).model
    if m.get("convention", "dh") != "dh":
        raise f.fail("model.convention", "symbolic models are standard DH tables ('dh')")
    params = _parameters(f, m)
    ns = Namespace(0, False, tuple(params))
    if "robot" in m:
        if "links" in m:
            raise f.fail("model.robot", "give either model.robot or [[model.links]], not both")
        robot, n = _robot(f, f.text(m["robot"], "model.robot"))
        return Model(dict(params), robot=robot, n_robot=n)
    raw_links = m.get("links")
    if not isinstance(raw_links, list) or not raw_links or not all(isinstance(lk, dict) for lk in raw_links):
        raise f.fail("model.links", "expected a non-empty list of [[model.links]] tables (or model.robot)")
    if len(raw_links) > MAX_JOINTS:
        raise f.fail("model.links", f"{len(raw_links)} links: exercises are checked for at most {MAX_JOINTS} joints "
                                    "(the closed forms grow too large)")
    links = [_link(f, lk, f"model.links[{i + 1}]", ns) for i, lk in enumerate(raw_links)]
    gravity = f.triple(m["gravity"], "model.gravity", ns) if "gravity" in m else None
    coeffs = _coefficients(f, m, params, ns)
    instance = f.table(m["instance"], "model.instance", {"robot", "values"}) if "instance" in m else None
    return Model(dict(params), tuple(links), None, 0, gravity, coeffs, instance)


def _robot(f: ExpressionFields, name: str) -> tuple[str, int]:
    """model.robot: a bundled robot, or a robot file (a relative path is relative to the
    exercise's folder), loaded here so that its problems are reported as this field's
    (``EX.toml: model.robot: cannot load 'arm.urdf': arm.urdf: ...``). Returns the name to
    resolve it by and its number of joints."""
    from cases.catalog import case_names, resolve_robot  # imports numpy: only when a robot is named

    spec = name
    if name not in case_names() and not Path(name).is_absolute():
        spec = str(Path(f.file).parent / name)
    try:
        robot = resolve_robot(spec)
    except RobocheckError as e:
        raise f.fail("model.robot", f"cannot load {name!r}: {e}") from None
    if robot.n > MAX_JOINTS:
        raise f.fail("model.robot", f"{name!r} has {robot.n} joints: exercises are checked for at most "
                                    f"{MAX_JOINTS} joints (the closed forms grow too large)")
    return spec, robot.n


def entry_shape(quantity: str, n: int) -> tuple[int, int]:
    """(rows, cols) of the whole matrix of ``quantity`` for n joints."""
    return {"fk": (4, 4), "J": (6, n), "B": (n, n), "B_link": (n, n), "C": (n, n), "c": (n, 1), "g": (n, 1),
            "T": (1, 1), "U": (1, 1)}[quantity]


def _matrix_fields(f: ExpressionFields, e: dict[str, Any], w: str, kind: str, n: int,
                   model: Model) -> dict[str, Any]:
    """quantity, rows, cols, link, shape (and skew) of a matrix or factorisation entry."""
    quantity = e.get("quantity", "C" if kind == "factorisation" else None)
    if quantity not in QUANTITIES:
        raise f.fail(f"{w}.quantity", f"expected one of {', '.join(QUANTITIES)}, got {quantity!r}")
    if quantity != "fk" and quantity != "J" and not model.dynamic:
        raise f.fail(f"{w}.quantity", f"{quantity} needs inertial data in model.links")
    if (quantity in ("C", "c", "g", "T", "U") or kind == "factorisation") and n > MAX_DYNAMICS_JOINTS:
        raise f.fail(f"{w}.quantity", f"{quantity} of a {n}-joint model: C, c, g, T, U and factorisations are "
                                      f"checked for n <= {MAX_DYNAMICS_JOINTS} only (the expressions grow too large)")
    r, c = entry_shape(quantity, n)
    rows = f.ints(e["rows"], f"{w}.rows", 1, r) if "rows" in e else None
    cols = f.ints(e["cols"], f"{w}.cols", 1, c) if "cols" in e else None
    link = e.get("link")
    if quantity == "B_link" and not (type(link) is int and 1 <= link <= n):
        raise f.fail(f"{w}.link", f"B_link needs link = 1..{n}")
    kw: dict[str, Any] = {"quantity": quantity, "rows": rows, "cols": cols, "link": link,
                          "shape": (len(rows) if rows else r, len(cols) if cols else c)}
    if kind == "factorisation":
        if type(e.get("skew")) is not bool:
            raise f.fail(f"{w}.skew", "expected true (B-dot - 2S skew-symmetric) or false")
        kw["skew"] = e["skew"]
    return kw


def _box(f: ExpressionFields, e: dict[str, Any], w: str, model: Model) -> dict[str, tuple[float, float]]:
    """The sampling box {coefficient: (low, high)} of a definiteness condition."""
    box = f.table(e.get("box", {}), f"{w}.box", set(model.coefficients))
    out = {}
    for k, v in box.items():
        if not (isinstance(v, list) and len(v) == 2
                and all(isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) for x in v)
                and v[0] < v[1]):
            raise f.fail(f"{w}.box.{k}", "expected [low, high], finite numbers with low < high")
        out[k] = (float(v[0]), float(v[1]))
    return out


def _condition_fields(f: ExpressionFields, e: dict[str, Any], w: str, n: int, model: Model, space: str,
                      q_ok: bool) -> dict[str, Any]:
    """check and, for ``vanish``, the targets (in the physical parameters), else box and require."""
    check = e.get("check")
    if check not in CHECKS:
        raise f.fail(f"{w}.check", f"expected one of {', '.join(CHECKS)}, got {check!r}")
    kw: dict[str, Any] = {"check": check}
    if check == "vanish":  # a condition on the physical parameters
        kw["namespace"] = Namespace(n, q_ok, tuple(model.parameters))
        t = e.get("targets")
        if not isinstance(t, list) or not t:
            raise f.fail(f"{w}.targets", "expected a list of expressions that the condition must make vanish")
        tns = Namespace(n, False, (*model.parameters, *model.coefficients))
        kw["targets"] = tuple(f.expr(v, f"{w}.targets[{j + 1}]", tns) for j, v in enumerate(t))
        return kw
    if space != "coefficients":
        raise f.fail(f"{w}.space", f"check = {check!r} works in space = 'coefficients'")
    kw["box"] = _box(f, e, w, model)
    if e.get("require", "equivalent") not in ("equivalent", "sufficient"):
        raise f.fail(f"{w}.require", "expected 'equivalent' or 'sufficient'")
    kw["require"] = e.get("require", "equivalent")
    return kw


def _grading_fields(f: ExpressionFields, e: dict[str, Any], w: str, kind: str) -> dict[str, Any]:
    """``points`` (default 1, text entries 0: graded by hand) and ``partial`` of an entry."""
    default = 0.0 if kind == "text" else 1.0
    points = f.scalar(f"{w}.points", e["points"]) if "points" in e else default
    if not 0 <= points <= MAX_POINTS:
        raise f.fail(f"{w}.points", f"expected a number of points in 0..{MAX_POINTS:g}, got {points:g}")
    partial = e.get("partial", "none")
    if partial not in PARTIAL:
        raise f.fail(f"{w}.partial", f"expected one of {', '.join(PARTIAL)}, got {brief(repr(partial))}")
    if partial == "items" and kind in ("text", "condition"):
        raise f.fail(f"{w}.partial", f"a {kind} entry has no items to give partial credit for (use 'none')")
    return {"points": points, "partial": partial}


def _entry(f: ExpressionFields, raw: Any, i: int, model: Model, targets: tuple[str, ...]) -> EntrySpec:
    w = f"entries[{i + 1}]"
    e = f.table(raw, w, {"key", "kind", "title", "quantity", "rows", "cols", "link", "space", "subs", "check",
                         "targets", "require", "box", "skew", "count", "depends_on_q", "points", "partial"})
    key = f.text(e.get("key"), f"{w}.key")
    kind = e.get("kind", "matrix")
    if kind not in KINDS:
        raise f.fail(f"{w}.kind", f"expected one of {', '.join(KINDS)}, got {kind!r}")
    n = model.n
    if kind == "ik_solutions" and not model.robot:
        raise f.fail(f"{w}.kind", "ik_solutions entries need a bundled robot (model.robot)")
    if kind not in ("ik_solutions", "text") and not model.links:
        raise f.fail(f"{w}.kind", f"{kind} entries need a symbolic model ([[model.links]]), not model.robot")
    space = e.get("space", "physical")
    if space not in ("physical", "coefficients") or (space == "coefficients" and not model.coefficients):
        raise f.fail(f"{w}.space", "expected 'physical' or 'coefficients' (the latter needs model.coefficients)")
    pnames = tuple(model.coefficients) if space == "coefficients" else (*model.parameters, *model.coefficients)
    q_ok = e.get("depends_on_q", kind not in ("ik_solutions", "condition"))
    if type(q_ok) is not bool:
        raise f.fail(f"{w}.depends_on_q", f"expected true or false, got {type(q_ok).__name__}")
    ns = Namespace(n, q_ok, (*pnames, *targets))
    kw: dict[str, Any] = {"key": key, "kind": kind, "title": f.text(e.get("title", ""), f"{w}.title"), "space": space,
                          "namespace": ns}
    if kind in ("matrix", "factorisation"):
        kw.update(_matrix_fields(f, e, w, kind, n, model))
    elif kind == "dh_table":
        kw["shape"] = (n, 4)
    elif kind == "ik_solutions":
        count = e.get("count")
        if not (type(count) is int and 1 <= count <= 16):
            raise f.fail(f"{w}.count", "expected the number of solutions (1..16)")
        kw.update(count=count, shape=(count, n))
    elif kind == "condition":
        kw.update(_condition_fields(f, e, w, n, model, space, q_ok))
    kw.update(_grading_fields(f, e, w, kind))
    if "subs" in e:
        sns = Namespace(0, False, pnames)
        subs = f.table(e["subs"], f"{w}.subs", set(pnames))
        kw["subs"] = {k: f.expr(v, f"{w}.subs.{k}", sns) for k, v in subs.items()}
    return EntrySpec(**kw)


def load_exercise(spec: str | Path) -> Exercise:
    """Read and validate an exercise (bundled name or path)."""
    path = spec if isinstance(spec, Path) else exercise_path(spec)
    raw = read_toml(path, ExerciseError)
    f = ExpressionFields(str(path), ExerciseError)
    f.table(raw, "", {"name", "title", "source", "task", "model", "target", "entries"})
    model = _model(f, raw.get("model", {}))
    targets: tuple[str, ...] = ()
    target_rotation = None
    target_tol = 1e-8
    if "target" in raw:
        t = f.table(raw["target"], "target", {"kind", "R", "tolerance"})
        tol = t.get("tolerance", 1e-8)
        if not (isinstance(tol, int | float) and not isinstance(tol, bool) and 0 < tol < 0.1):
            raise f.fail("target.tolerance", "expected a number in (0, 0.1) (rad)")
        target_tol = float(tol)
        if t.get("kind") != "rotation" or not model.robot:
            raise f.fail("target.kind", "only kind = 'rotation' (names r11..r33) on a bundled model.robot")
        targets = tuple(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3))
        if "R" in t:
            R = t["R"]
            if not (isinstance(R, list) and len(R) == 3 and all(isinstance(r, list) and len(r) == 3 for r in R)
                    and all(isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                            for r in R for x in r)):
                raise f.fail("target.R", "expected a 3 x 3 list of finite numbers")
            target_rotation = tuple(tuple(float(x) for x in r) for r in R)
    raw_entries = raw.get("entries")
    if not isinstance(raw_entries, list) or not raw_entries:
        raise f.fail("entries", "expected a non-empty list of [[entries]] tables")
    entries = tuple(_entry(f, e, i, model, targets) for i, e in enumerate(raw_entries))
    keys = [e.key for e in entries]
    if len(set(keys)) != len(keys):
        raise f.fail("entries", f"duplicate keys in {keys}")
    if any(e.kind == "ik_solutions" for e in entries):
        if not targets:
            raise f.fail("target", "ik_solutions entries need a [target] table (kind = 'rotation')")
        _check_wrist(f, str(model.robot))
    text = {k: f.text(raw.get(k, ""), k) for k in ("title", "source", "task")}
    return Exercise(f.text(raw.get("name", path.stem), "name"), text["title"], text["source"], text["task"], path,
                    model, entries, targets, target_rotation, target_tol)


def _check_wrist(f: ExpressionFields, robot: str) -> None:
    """ik_solutions entries solve for a rotation target: the robot must be a spherical wrist."""
    from cases.catalog import resolve_robot
    from refmodel.ik import identify_structure

    try:
        structure = identify_structure(resolve_robot(robot)).name
    except NotImplementedError:
        structure = "no structure with a closed-form inverse"
    if structure != "spherical_wrist":
        raise f.fail("model.robot", f"{Path(robot).name!r} is not a spherical wrist ({structure.replace('_', ' ')}): "
                                    "ik_solutions entries solve for a rotation target (Siciliano 2.12.5)")

