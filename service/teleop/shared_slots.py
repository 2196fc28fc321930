"""Memory shared between the daemon and its control process that neither side ever waits on.

Both kinds have exactly one writer and never lock: a lock held by a process that the scheduler has
just put to sleep would stall the other side for a whole time slice, and the 1 kHz loop must not
depend on when the daemon's process gets the CPU.

- :class:`SeqlockSlot`: the latest value of a fixed float64 layout (a command, a snapshot). The
  writer makes its sequence number odd, writes, makes it even; a reader that sees the number odd or
  changed during its copy retries, and after a few tries keeps what it had.
- :class:`SharedRing`: a stream of float64 samples (tick times, latencies) with a running count;
  a reader takes what was added since the count it last saw, at most the newest ``size - margin``.

The memory comes from ``multiprocessing.RawArray`` of the spawn context and travels to the child
as an argument of its ``Process``. Ordering relies on the writer's stores reaching the other core
in program order and on aligned 8-byte loads and stores being atomic (x86-64).
"""

from __future__ import annotations

from collections.abc import Sequence
from multiprocessing.context import SpawnContext

import numpy as np

READ_TRIES = 100  # a write takes microseconds; this many failed tries means the writer was preempted mid-write


class Layout:
    """Named runs of float64 values in one flat array: ``layout.view(array, "q")`` is that run."""

    def __init__(self, fields: Sequence[tuple[str, int]]) -> None:
        self._slices: dict[str, slice] = {}
        offset = 0
        for name, size in fields:
            if size < 1 or name in self._slices:
                raise ValueError(f"layout field {name!r}: sizes must be positive and names unique")
            self._slices[name] = slice(offset, offset + size)
            offset += size
        self.size = offset

    def run(self, name: str) -> slice:
        return self._slices[name]

    def view(self, values: np.ndarray, name: str) -> np.ndarray:
        return values[self._slices[name]]

    def scalar(self, values: np.ndarray, name: str) -> float:
        return float(values[self._slices[name].start])

    def put(self, values: np.ndarray, name: str, value: object) -> None:
        values[self._slices[name]] = value


class SeqlockSlot:
    """The latest value of ``layout``, written by one side, read by the other without waiting."""

    def __init__(self, context: SpawnContext, layout: Layout) -> None:
        self.layout = layout
        self._sequence_memory = context.RawArray("q", 1)
        self._values_memory = context.RawArray("d", layout.size)
        self._attach()

    def _attach(self) -> None:
        self._sequence = np.frombuffer(self._sequence_memory, dtype=np.int64)
        self._values = np.frombuffer(self._values_memory, dtype=np.float64)

    def __getstate__(self) -> dict:  # only while spawning the child: the RawArrays carry the memory
        return {"layout": self.layout, "sequence": self._sequence_memory, "values": self._values_memory}

    def __setstate__(self, state: dict) -> None:
        self.layout = state["layout"]
        self._sequence_memory, self._values_memory = state["sequence"], state["values"]
        self._attach()

    @property
    def version(self) -> int:
        """Even and growing by 2 per write: a reader compares it to tell whether anything new came."""
        return int(self._sequence[0])

    def write(self, values: np.ndarray) -> None:
        """Only ever from one thread of one process."""
        sequence = int(self._sequence[0])
        self._sequence[0] = sequence + 1
        self._values[:] = values
        self._sequence[0] = sequence + 2

    def read(self, tries: int = READ_TRIES) -> tuple[int, np.ndarray] | None:
        """(version, a consistent copy), or None when every try met a write under way."""
        for _ in range(tries):
            before = int(self._sequence[0])
            if before & 1:
                continue
            copy = self._values.copy()
            if int(self._sequence[0]) == before:
                return before, copy
        return None


class SharedCounters:
    """A few int64 counters, each written by one side; every value is read whole, not the set together."""

    def __init__(self, context: SpawnContext, size: int) -> None:
        self._memory = context.RawArray("q", size)
        self.values = np.frombuffer(self._memory, dtype=np.int64)

    def __getstate__(self) -> dict:
        return {"memory": self._memory}

    def __setstate__(self, state: dict) -> None:
        self._memory = state["memory"]
        self.values = np.frombuffer(self._memory, dtype=np.int64)


class SharedRing:
    """Samples in a ring of ``size`` with their running count: one writer, any number of readers."""

    def __init__(self, context: SpawnContext, size: int, margin: int = 16) -> None:
        if size <= margin:
            raise ValueError(f"a ring of {size} cannot keep a margin of {margin}")
        self.size, self.margin = size, margin
        self._count_memory = context.RawArray("q", 1)
        self._values_memory = context.RawArray("d", size)
        self._attach()

    def _attach(self) -> None:
        self._count = np.frombuffer(self._count_memory, dtype=np.int64)
        self._values = np.frombuffer(self._values_memory, dtype=np.float64)
        self._written = int(self._count[0])

    def __getstate__(self) -> dict:
        return {"size": self.size, "margin": self.margin, "count": self._count_memory, "values": self._values_memory}

    def __setstate__(self, state: dict) -> None:
        self.size, self.margin = state["size"], state["margin"]
        self._count_memory, self._values_memory = state["count"], state["values"]
        self._attach()

    @property
    def count(self) -> int:
        return int(self._count[0])

    def add(self, value: float) -> None:
        """Only ever from one thread of one process: the value first, then the count that shows it."""
        self._values[self._written % self.size] = value
        self._written += 1
        self._count[0] = self._written

    def since(self, count: int) -> tuple[np.ndarray, int]:
        """The samples added after the first ``count`` (at most the newest ``size - margin``, oldest
        first) and the count to ask from next time. The margin keeps the slots the writer may be
        overwriting during the copy out of it."""
        total = self.count
        new = min(total - count, self.size - self.margin)
        return self.between(total - max(new, 0), total), total

    def between(self, first: int, end: int) -> np.ndarray:
        """Samples number ``first`` to ``end - 1`` (counting from 0); the caller keeps them within the
        newest ``size - margin`` already added."""
        return self._values[np.arange(first, end) % self.size]

    def recent(self) -> np.ndarray:
        """The newest samples the ring holds (all of them until it wraps)."""
        return self.since(0)[0]
