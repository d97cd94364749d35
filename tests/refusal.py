"""The bad-input contract, checked from outside: a bad input ends with exit code 2, one line on
stderr naming the file and field, no traceback, within a time and memory limit, and nothing
lost or half-written.

Each corpus entry (tests/test_bad_inputs_*.py) is a :class:`BadInput`; :func:`assert_refused`
runs the ``robocheck`` command line on it in a fresh interpreter (``python -m reports.cli``)
with an address-space limit (``RLIMIT_AS``) and a wall-clock timeout, so a hang or a memory
blow-up fails the entry instead of the machine.
"""

from __future__ import annotations

import hashlib
import os
import resource
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MiB = 1 << 20

#: Default limits of one refusal. Importing every engine maps ~0.8 GiB of address space, so
#: 3 GiB leaves room for the work a refusal may do first, and none for a blow-up.
TIMEOUT_S = 60.0
MEMORY_MIB = 3072


@dataclass(frozen=True)
class BadInput:
    """One bad input: the files to write into a fresh folder, the command line (``{dir}`` is
    replaced by that folder), and what the one-line message must contain.

    ``files`` maps a relative path to its text (str) or bytes; ``setup`` may further prepare
    the folder (e.g. damage a report folder) before the command runs. ``watch`` names paths
    (relative to the folder) that must be byte-for-byte unchanged afterwards (or still absent).
    """

    id: str
    argv: tuple[str, ...]
    needles: tuple[str, ...]
    files: dict[str, str | bytes] = field(default_factory=dict)
    setup: Callable[[Path], None] | None = None
    watch: tuple[str, ...] = ()
    timeout: float = TIMEOUT_S
    memory_mib: int = MEMORY_MIB


def _snapshot(root: Path, rel: str) -> object:
    """A comparable picture of a path: absent, a file's digest, or a folder's tree of digests."""
    p = root / rel
    if not p.exists():
        return None
    if p.is_file():
        return hashlib.sha256(p.read_bytes()).hexdigest()
    return sorted((str(f.relative_to(p)), hashlib.sha256(f.read_bytes()).hexdigest() if f.is_file() else "dir")
                  for f in p.rglob("*"))


def _limit(memory_mib: int) -> Callable[[], None]:
    def apply() -> None:
        size = memory_mib * MiB
        resource.setrlimit(resource.RLIMIT_AS, (size, size))
    return apply


def run_cli(argv: list[str], cwd: Path, timeout: float = TIMEOUT_S,
            memory_mib: int = MEMORY_MIB) -> subprocess.CompletedProcess[str]:
    """``robocheck ARGV`` in a fresh interpreter, limited in time and address space."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", "reports.cli", *argv], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=env, preexec_fn=_limit(memory_mib))


def assert_refused(case: BadInput, tmp: Path) -> str:
    """Run ``case`` in ``tmp`` and assert the contract; returns the message line."""
    for rel, content in case.files.items():
        p = tmp / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content)
    if case.setup is not None:
        case.setup(tmp)
    before = {rel: _snapshot(tmp, rel) for rel in case.watch}
    argv = [a.replace("{dir}", str(tmp)) for a in case.argv]
    try:
        r = run_cli(argv, tmp, case.timeout, case.memory_mib)
    except subprocess.TimeoutExpired as e:
        raise AssertionError(f"{case.id}: no answer within {case.timeout:g} s") from e
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert "Traceback" not in r.stderr + r.stdout, f"{case.id}: traceback\n{r.stderr[-3000:]}"
    assert r.returncode == 2, f"{case.id}: exit {r.returncode}, expected 2\n{r.stderr[-3000:]}"
    assert len(lines) == 1, f"{case.id}: {len(lines)} lines on stderr, expected 1:\n{r.stderr[-3000:]}"
    msg = lines[0]
    assert msg.startswith("robocheck: error: "), f"{case.id}: {msg!r}"
    for needle in case.needles:
        assert needle.replace("{dir}", str(tmp)) in msg, f"{case.id}: {needle!r} not in {msg!r}"
    for rel, snap in before.items():
        assert _snapshot(tmp, rel) == snap, f"{case.id}: {rel} changed although the input was refused"
    return msg
