"""``robocheck bench --quick`` runs every section and prints its tables (no timing is asserted:
machines are noisy; the figures themselves are in docs/performance.md)."""

from __future__ import annotations

from reports.cli import main


def test_quick_bench_prints_every_table(capsys):
    assert main(["bench", "--quick"]) == 0
    out = capsys.readouterr().out
    for needle in ("Panda (n = 7): time per configuration in us", "ref fast", "ref literal 1x1", "pin call",
                   "mj batch", "fast/pin", "random DH chains, ref fast", "exponent 8-32", "n=32",
                   "configurations fully cross-checked per second", "overhead: run / bare calls",
                   "Peak resident memory", "Targets", "M: batched refmodel / pin crba per call",
                   "cost of M grows no faster than n^2.5", "peak memory, batched reference"):
        assert needle in out, needle
    assert "failed" not in out
