"""Reading the root element of an XML robot file (URDF, MJCF) with one-line errors.

Both robot formats robocheck reads are XML; a file that cannot be read (missing, a
directory, too large: :mod:`refmodel.file_reading`), is not well-formed (expat's own limits
refuse entity expansion bombs) or has another root element than its format's is a
:class:`refmodel.errors.RobotFileError` ``FILE: FIELD: problem`` (``file``, ``xml`` or the
expected root tag). Deep nesting is no problem here: the parser and the tree are not
recursive (the readers walk the tree without recursion too).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from refmodel.errors import RobotFileError
from refmodel.file_reading import brief, read_robot_bytes

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NONFINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def parse_number(text: str) -> float:
    """The finite number an XML attribute writes (a decimal literal: no hex, no underscores);
    ``ValueError`` with the problem otherwise (non-finite, overflowing, not a number)."""
    t = text.strip()
    if _NUMBER.fullmatch(t):
        value = float(t)
        if math.isfinite(value):
            return value
        raise ValueError(f"non-finite value '{brief(t)}' (overflows a double)")
    if _NONFINITE.fullmatch(t):
        raise ValueError(f"non-finite value '{brief(t)}'")
    hint = " (unexpanded xacro?)" if "$" in t else ""
    raise ValueError(f"could not parse '{brief(t)}' as a number{hint}")


def local_name(tag: object) -> str:
    """Tag without an XML namespace ("{ns}robot" -> "robot"); "" for comments and the like."""
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def read_root(file: str, path: Path, expected: str) -> ET.Element:
    """The root element of the XML file at ``path`` (named ``file`` in errors), which must be
    ``<expected>``."""
    data = read_robot_bytes(file, path)
    if not data.strip():
        raise RobotFileError(file, "xml", "empty file (expected an XML document)")
    try:
        root = ET.fromstring(data)
    except (ET.ParseError, ValueError, LookupError) as e:
        raise RobotFileError(file, "xml", f"not well-formed XML ({e})") from None
    if local_name(root.tag) != expected:
        raise RobotFileError(file, expected, f"root element is <{local_name(root.tag)}>, expected <{expected}>")
    return root
