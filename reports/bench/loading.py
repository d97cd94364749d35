"""Loading time of long serial chains from robot files: linear in the number of joints.

``python -m reports.bench.loading [N ...]`` writes a chain of N revolute joints (default
1,000, 2,000, 5,000 and 10,000) as a URDF, an MJCF (bodies nested N deep) and a TOML DH
file into a temporary folder, loads each with :func:`refmodel.loading.load_robot` (the
minimum of ``--repeat`` loads) and prints the seconds, the microseconds per joint and the
growth exponent between consecutive sizes (1: linear, 2: quadratic). A figure, not a test:
no time target is asserted anywhere.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

FORMATS = ("urdf", "xml", "toml")
SIZES = (1000, 2000, 5000, 10000)


def chain_urdf(n: int) -> str:
    """A URDF chain of ``n`` revolute joints (axes alternating y and z), 1 kg links."""
    parts = ['<robot name="chain">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(f'<link name="l{i}"><inertial><origin xyz="0 0 0.05"/><mass value="1"/>'
                     '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>')
        parts.append(f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
                     f'<origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 {i % 2} {(i + 1) % 2}"/>'
                     '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    return "\n".join([*parts, "</robot>"]) + "\n"


def chain_mjcf(n: int) -> str:
    """The same chain in MJCF: ``n`` bodies nested ``n`` deep."""
    bodies = "\n".join(f'<body name="b{i}" pos="0 0 0.1"><joint name="j{i}" type="hinge" '
                       f'axis="0 {i % 2} {(i + 1) % 2}" range="-1 1"/>'
                       '<inertial pos="0 0 0.05" mass="1" diaginertia="0.01 0.01 0.01"/>' for i in range(1, n + 1))
    return ('<mujoco model="chain"><compiler angle="radian"/><worldbody>' + bodies + "</body>" * n
            + "</worldbody></mujoco>\n")


def chain_toml(n: int) -> str:
    """A DH table of ``n`` revolute joints."""
    link = ("\n[[links]]\njoint = \"revolute\"\na = 0.1\nalpha = 0.3\nd = 0.0\ntheta = 0.0\nmass = 1.0\n"
            "com = [-0.05, 0.0, 0.0]\ninertia = { xx = 0.01, yy = 0.01, zz = 0.01, xy = 0.0, xz = 0.0, yz = 0.0 }\n"
            "limits = [-1.0, 1.0]\n")
    return 'name = "chain"\nconvention = "dh"\n' + link * n


WRITERS = {"urdf": chain_urdf, "xml": chain_mjcf, "toml": chain_toml}


def time_load(path: Path, repeat: int) -> float:
    """The shortest of ``repeat`` loads of ``path``, in seconds."""
    from refmodel.loading import load_robot

    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        load_robot(path)
        best = min(best, time.perf_counter() - t0)
    return best


def measure(sizes: tuple[int, ...], repeat: int) -> dict[str, dict[int, float | str]]:
    """Seconds to load each format at each size (or the name of the exception a load raised:
    a loader that fails on long chains is a figure too)."""
    out: dict[str, dict[int, float | str]] = {f: {} for f in FORMATS}
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            for fmt in FORMATS:
                path = Path(tmp) / f"chain{n}.{fmt}"
                path.write_text(WRITERS[fmt](n), encoding="utf-8")
                try:
                    out[fmt][n] = time_load(path, repeat)
                except Exception as e:  # reported in the table (e.g. a RecursionError), not raised
                    out[fmt][n] = type(e).__name__
    return out


def report(res: dict[str, dict[int, float | str]]) -> str:
    """The table: per format and size, seconds, us per joint and the growth exponent."""
    lines = [f"{'format':<6} {'joints':>7} {'load s':>8} {'us/joint':>9} {'exponent':>9}"]
    for fmt, by_n in res.items():
        prev: tuple[int, float] | None = None
        for n, t in by_n.items():
            if isinstance(t, str):
                lines.append(f"{fmt:<6} {n:>7} {t:>28}")
                prev = None
                continue
            exp = f"{math.log(t / prev[1]) / math.log(n / prev[0]):.2f}" if prev else "-"
            lines.append(f"{fmt:<6} {n:>7} {t:>8.3f} {1e6 * t / n:>9.1f} {exp:>9}")
            prev = (n, t)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reports.bench.loading", description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int, default=list(SIZES), help="numbers of joints")
    parser.add_argument("--repeat", type=int, default=1, help="loads per file, minimum kept (default 1)")
    args = parser.parse_args(argv)
    if not args.sizes or min(args.sizes) < 1 or args.repeat < 1:
        parser.error("sizes and --repeat must be positive")
    print("Loading a serial chain of N revolute joints (refmodel.loading.load_robot)")
    print(report(measure(tuple(sorted(args.sizes)), args.repeat)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
