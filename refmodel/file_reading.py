"""Reading the bytes of a robot file (TOML, URDF, MJCF) with one-line errors.

Before a byte is read, the path must name a regular file (not a directory, a device or a
pipe: a FIFO or ``/dev/zero`` named ``arm.toml`` would hang or fill the memory) of at most
:data:`MAX_ROBOT_FILE_BYTES`. Every problem is a :class:`refmodel.errors.RobotFileError`
``FILE: file: problem``.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path

from refmodel.errors import RobotFileError

#: Largest robot file read, in bytes (32 MiB): a 10,000-joint URDF chain with inertial data
#: is about 3.5 MiB, the same robot as a TOML file about 2 MiB.
MAX_ROBOT_FILE_BYTES = 32 << 20


def brief(text: object, limit: int = 60) -> str:
    """``text`` as a message shows it: at most ``limit`` characters (then "..." and the length),
    control characters escaped, so that a 10 MB attribute or a key with a newline stays one
    short line."""
    s = str(text)
    cut = s if len(s) <= limit else s[:limit]
    shown = "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in cut)  # a newline stays one line
    return shown if len(s) <= limit else f"{shown}... ({len(s)} characters)"


def size_text(n: int) -> str:
    """A size in bytes as a message shows it: "64.0 MiB", "250.0 KiB" or "812 bytes"."""
    if n >= 1 << 20:
        return f"{n / (1 << 20):.1f} MiB"
    return f"{n / 1024:.1f} KiB" if n >= 1024 else f"{n} bytes"


def check_regular_file(file: str, path: Path, *, limit: int, what: str,
                       error: Callable[[str, str, str], Exception] = RobotFileError, hint: str = "") -> int:
    """The size in bytes of the regular file at ``path`` (named ``file`` in errors, ``what`` it
    should be, e.g. "a robot file"); a missing path, a directory, another kind of file (a FIFO
    or a device would hang or fill the memory) or one larger than ``limit`` raises
    ``error(file, "file", problem)``."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(file, "file", "no such file") from None
    except OSError as e:
        raise error(file, "file", f"cannot read ({e.strerror or e})") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(file, "file", f"is a directory, not {what}")
    if not stat.S_ISREG(st.st_mode):
        raise error(file, "file", f"not a regular file (a device, pipe or socket), not {what}")
    if st.st_size > limit:
        raise error(file, "file", f"{size_text(st.st_size)} is more than {what} may have ({size_text(limit)}{hint})")
    return st.st_size


def read_regular_file(file: str, path: Path, *, limit: int, what: str,
                      error: Callable[[str, str, str], Exception] = RobotFileError, hint: str = "") -> bytes:
    """The bytes of the file at ``path`` (checked by :func:`check_regular_file`); never more than
    ``limit``, even if the file grows meanwhile."""
    check_regular_file(file, path, limit=limit, what=what, error=error, hint=hint)
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as e:
        raise error(file, "file", f"cannot read ({e.strerror or e})") from None
    if len(data) > limit:
        raise error(file, "file", f"more than {what} may have ({size_text(limit)})")
    return data


_ROBOT_HINT = "; a 10,000-joint URDF is about 3.5 MiB"


def check_robot_path(file: str, path: Path) -> int:
    """The size of the robot file at ``path``: :func:`check_regular_file` with the robot limit."""
    return check_regular_file(file, path, limit=MAX_ROBOT_FILE_BYTES, what="a robot file", hint=_ROBOT_HINT)


def read_robot_bytes(file: str, path: Path) -> bytes:
    """The bytes of the robot file at ``path``: :func:`read_regular_file` with the robot limit."""
    return read_regular_file(file, path, limit=MAX_ROBOT_FILE_BYTES, what="a robot file", hint=_ROBOT_HINT)
