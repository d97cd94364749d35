"""The states of a run in chunks: the unit of sampling, of a task and of a part file.

A run of N states per robot draws them in chunks of :data:`STATE_CHUNK` states; chunk c
holds samples ``c * STATE_CHUNK`` to ``min((c + 1) * STATE_CHUNK, N) - 1`` and its states are
:func:`refmodel.sampling.sample_states` ``(robot, size_c, seed_c)`` with

    seed_0 = seed,        seed_c = SeedSequence([seed, c]).generate_state(1)[0]   (c >= 1)

(numpy's SeedSequence: independent streams from one 32-bit seed and the chunk number). So

- a run of at most :data:`STATE_CHUNK` states has the states it always had;
- the first chunk of any run is the run of ``STATE_CHUNK`` states with the same seed, and the
  states of sample k depend on (robot, seed, k) and on nothing else: not on N beyond the
  chunk's size, not on the engines, not on how many processes computed the run;
- each chunk is computed (and written as a part, :mod:`reports.parts`) on its own, by one
  process or one Dask task, which bounds the memory of a run of any N and spreads a run of
  one robot over a cluster (:mod:`reports.distributed`).

The rows of a run keep their global sample index and the run's seed; :func:`state_at` gives the
state of any sample back (for ``robocheck eval`` commands and the report).
"""

from __future__ import annotations

import numpy as np

from refmodel.robot import Robot
from refmodel.sampling import sample_states
from refmodel.state import PARTS, State

#: States per chunk. A chunk of the Panda against every engine in both build modes is ~2 min
#: of work, against one engine ~0.1 s (the Dask overhead per task is ~2-10 ms).
STATE_CHUNK = 1000
#: Rows kept for the report from every chunk after the first (those that do not agree, in
#: order): a run of many chunks keeps only its parts' digests in memory, not their rows
#: (reports.run.Done).
SHOWN_PER_CHUNK = 200


def n_chunks(n_samples: int) -> int:
    """The number of chunks of a run of ``n_samples`` states per robot (at least 1)."""
    return max(1, -(-n_samples // STATE_CHUNK))


def chunk_range(n_samples: int, c: int) -> tuple[int, int]:
    """(first sample, one past the last) of chunk ``c`` of a run of ``n_samples`` states."""
    if not 0 <= c < n_chunks(n_samples):
        raise IndexError(f"chunk {c} of a run of {n_samples} states ({n_chunks(n_samples)} chunks)")
    start = c * STATE_CHUNK
    return start, min(start + STATE_CHUNK, n_samples)


def chunk_seed(seed: int, c: int) -> int:
    """The seed of chunk ``c``'s states: the run's seed for chunk 0, else one derived from (seed, c)."""
    if c == 0:
        return seed
    return int(np.random.SeedSequence([seed, c]).generate_state(1, dtype=np.uint32)[0])


def chunk_states(robot: Robot, n_samples: int, seed: int, c: int) -> State:
    """The states of chunk ``c`` of a run of ``n_samples`` states (module docstring)."""
    start, stop = chunk_range(n_samples, c)
    return sample_states(robot, stop - start, chunk_seed(seed, c))


def run_states(robot: Robot, n_samples: int, seed: int, upto: int | None = None) -> State:
    """The states of samples 0 .. ``upto`` - 1 (default: all ``n_samples``) of a run, in order."""
    upto = n_samples if upto is None else min(upto, n_samples)
    chunks = [chunk_states(robot, n_samples, seed, c) for c in range(n_chunks(upto))]
    if len(chunks) == 1 and len(chunks[0]) == upto:
        return chunks[0]
    return State(**{f: np.concatenate([getattr(s, f) for s in chunks])[:upto] for f in PARTS})


class RunStates:
    """The states of a run of many chunks, by sample index, computed chunk by chunk as asked
    (the last few kept): ``states[k]`` is the state of sample k, ``head`` the first chunk's
    batch. For the report of a run too large to hold all its states."""

    KEEP = 4

    def __init__(self, robot: Robot, n_samples: int, seed: int) -> None:
        self.robot, self.n_samples, self.seed = robot, n_samples, seed
        self._chunks: dict[int, State] = {}

    def __len__(self) -> int:
        return self.n_samples

    def chunk(self, c: int) -> State:
        """The batch of chunk ``c``."""
        if c not in self._chunks:
            if len(self._chunks) >= self.KEEP:
                self._chunks.pop(next(iter(self._chunks)))
            self._chunks[c] = chunk_states(self.robot, self.n_samples, self.seed, c)
        return self._chunks[c]

    @property
    def head(self) -> State:
        return self.chunk(0)

    def __getitem__(self, k: int) -> State:
        if not 0 <= k < self.n_samples:
            raise IndexError(f"sample {k} of a run of {self.n_samples} states")
        return self.chunk(k // STATE_CHUNK)[k % STATE_CHUNK]


def state_at(robot: Robot, n_samples: int, seed: int, k: int) -> State:
    """The state of sample ``k`` of a run."""
    return RunStates(robot, n_samples, seed)[k]
