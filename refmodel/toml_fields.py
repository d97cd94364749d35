"""Typed access to parsed TOML tables, with errors of the form ``FILE: FIELD: problem``.

One reader serves every TOML format of robocheck (robot files in
:mod:`refmodel.robot_toml`, the exercise and answer files of ``cases``): it checks the type
of a value, the keys of a table and the presence of required fields, and raises the
caller's error class, built as ``error(file, field, problem)``, with the dotted field
(``links[2].inertia.xx``) at fault.
Numbers are finite floats from TOML integers or floats (a boolean is not a number here).
:func:`parse_toml` reads the text itself, with the same errors (not UTF-8, not TOML, empty,
nested too deeply for the recursive parser of :mod:`tomllib`, a dotted key so long that
tomllib would take minutes: :func:`check_dotted_keys`).
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable, Collection
from typing import Any, Generic, TypeVar

from refmodel.file_reading import brief

E = TypeVar("E", bound=Exception)
T = TypeVar("T")


def parse_toml(file: str, data: bytes | str, error: Callable[[str, str, str], E]) -> dict[str, Any]:
    """The TOML document ``data`` (bytes are UTF-8) of ``file`` as tables; every problem raises
    ``error(file, field, problem)`` with field ``file`` (not UTF-8) or ``toml`` (empty, not
    valid TOML, or arrays / inline tables nested so deeply, hundreds of levels, that the
    recursive parser of :mod:`tomllib` runs out of stack: robocheck's files nest a few)."""
    if isinstance(data, bytes):
        try:
            text = data.decode("utf-8-sig")  # a byte order mark, as some editors write, is allowed
        except UnicodeDecodeError as e:
            raise error(file, "file", f"not UTF-8 text (byte {e.start} is {data[e.start:e.start + 1]!r}): "
                                      "TOML files are UTF-8") from None
    else:
        text = data
    if not text.strip():
        raise error(file, "toml", "empty file (expected a TOML document)")
    check_dotted_keys(file, text, error, "toml")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise error(file, "toml", f"not valid TOML: {brief(e, 200)}") from None
    except RecursionError:
        raise error(file, "toml", "arrays or inline tables nested too deeply to read (hundreds of levels; "
                                  "robocheck's TOML files nest them a few levels at most)") from None


#: Parts of a dotted key (``a.b.c = 1``): tomllib takes time and memory quadratic in them
#: (10,000 parts: 1.3 s and 400 MB; 40,000, an 80 KB line: 40 s and 9 GB).
MAX_DOTTED_PARTS = 64
_STRINGS = re.compile(r'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:\\.|[^"\\\n])*"|\'[^\'\n]*\'|#[^\n]*')
_KEY_PART = r'(?:[A-Za-z0-9_-]++|"")'  # a bare key, or a quoted one (strings are blanked first)
_DOTTED = re.compile(rf"(?<![A-Za-z0-9_-]){_KEY_PART}(?:[ \t]*+\.[ \t]*+{_KEY_PART}){{{MAX_DOTTED_PARTS},}}")


def check_dotted_keys(file: str, text: str, error: Callable[[str, str, str], Exception], field: str) -> None:
    """Refuse, before tomllib reads it, a dotted key of more than :data:`MAX_DOTTED_PARTS` parts
    (strings and comments blanked first; linear: possessive quantifiers, a look-behind)."""
    found = _DOTTED.search(_STRINGS.sub('""', text))
    if found:
        raise error(file, field, f"a dotted key of more than {MAX_DOTTED_PARTS} parts ({brief(found.group(), 40)}): "
                                 "reading it takes time and memory quadratic in its length")


def dotted(field: str, key: str) -> str:
    """``field.key``, or ``key`` alone at the top level (``field`` empty)."""
    return f"{field}.{key}" if field else key


class FieldReader(Generic[E]):
    """Reads the values of one file; every problem raises ``error(file, field, problem)``."""

    def __init__(self, file: str, error: Callable[[str, str, str], E]) -> None:
        self.file = file
        self.error = error

    def fail(self, field: str, problem: str) -> E:
        """The error to raise for ``field`` (returned, so that callers write ``raise r.fail(...)``)."""
        return self.error(self.file, field, problem)

    def table(self, value: Any, field: str, allowed: Collection[str] | None = None) -> dict[str, Any]:
        """``value`` as a table whose keys are all in ``allowed`` (any keys when None)."""
        if not isinstance(value, dict):
            raise self.fail(field, f"expected a table, got {type(value).__name__}")
        if allowed is not None:
            unknown = sorted(set(value) - set(allowed))
            if unknown:
                raise self.fail(dotted(field, brief(unknown[0])),
                                f"unknown key (allowed: {', '.join(sorted(allowed))})")
        return value

    def _default(self, where: str, default: T | None, missing: str) -> T:
        """The default of an absent key; ``missing required ...`` when there is none."""
        if default is None:
            raise self.fail(where, f"missing required {missing}")
        return default

    def scalar(self, where: str, v: Any) -> float:
        """A finite float from a TOML integer or float (bool is not a number here)."""
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(where, f"expected a number, got {type(v).__name__} {brief(repr(v))}")
        try:
            x = float(v)
        except OverflowError:
            raise self.fail(where, "integer too large for a float") from None
        if not math.isfinite(x):
            raise self.fail(where, f"non-finite value {x}")
        return x

    def number(self, table: dict[str, Any], key: str, field: str, default: float | None = None) -> float:
        """``table[key]`` as a finite float, or ``default`` when absent (required when None)."""
        where = dotted(field, key)
        if key not in table:
            return self._default(where, default, "number")
        return self.scalar(where, table[key])

    def vector(self, table: dict[str, Any], key: str, field: str, length: int,
               default: tuple[float, ...] | None = None) -> tuple[float, ...]:
        """``table[key]`` as ``length`` finite floats, or ``default`` when absent (required when None)."""
        where = dotted(field, key)
        if key not in table:
            return self._default(where, default, f"list of {length} numbers")
        v = table[key]
        if not isinstance(v, list) or len(v) != length:
            got = f"list of length {len(v)}" if isinstance(v, list) else type(v).__name__
            raise self.fail(where, f"expected a list of {length} numbers, got {got}")
        return tuple(self.scalar(f"{where}[{i}]", x) for i, x in enumerate(v))

    def string(self, table: dict[str, Any], key: str, field: str, default: str | None = None) -> str:
        """``table[key]`` as a string, or ``default`` when absent (required when None)."""
        where = dotted(field, key)
        if key not in table:
            return self._default(where, default, "string")
        v = table[key]
        if not isinstance(v, str):
            raise self.fail(where, f"expected a string, got {type(v).__name__} {brief(repr(v))}")
        return v
