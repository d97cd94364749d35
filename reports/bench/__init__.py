"""``robocheck bench``: the reference and the engines timed side by side, in one run, on the same states.

Sections printed (docs/performance.md explains the figures):

1. the Panda: per-configuration time (us) of fk, J, M, C, g, bias, tau for every subject of
   :mod:`reports.bench.subjects` (refmodel fast/literal, batched and one at a time;
   Pinocchio and MuJoCo, bare call per configuration and batched adapter), with the
   ratio batched refmodel / Pinocchio call (:mod:`reports.bench.per_configuration`);
2. random DH chains of n = 2, 4, 8, 16, 32 joints: the same per subject and the growth
   exponent of each cost in n (least squares of log t on log n over n = 8, 16, 32);
3. the end-to-end ``robocheck run`` on the Panda: configurations cross-checked per second,
   its split, and the overhead ratio run time / bare engine calls (the time of every
   engine evaluation the run makes, reference included, measured alone on the same states),
   both measured side by side in a fresh interpreter, as a ``robocheck run`` is
   (:mod:`reports.bench.end_to_end`);
4. peak resident memory (VmHWM of a fresh subprocess) of the batched reference evaluating every
   quantity on N = 100,000 Panda states, and of the whole cross-check on them
   (:mod:`reports.bench.memory`);
5. the library path: refmodel.fast's batched B and C against Pinocchio's crba and
   computeCoriolisMatrix per call, in fresh interpreters with glibc's default allocator
   settings (as a notebook, the pytest plugin or a Dask worker) and with the thresholds
   raised, side by side (:mod:`reports.bench.library_path`, also runnable alone);
6. the performance targets (docs/performance.md) with PASS/FAIL (:mod:`reports.bench.targets`,
   and the library-path targets of :mod:`reports.bench.library_path`).

Every time is the minimum over ``--repeat`` runs (fewer when one run exceeds a few seconds),
measured with time.perf_counter (:mod:`reports.bench.measure`). The command itself (options,
sections in order, printing) is :mod:`reports.bench.command`. Timing is never asserted in
tests: machines are noisy.
"""
