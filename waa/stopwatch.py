"""A stopwatch (ground floor: perception and the workspace both time their stages): wall seconds per
named stage, and CPU seconds overall.

Wall times grow with the load of a shared machine; the process's CPU time (all its threads,
llvmpipe's render threads included) does much less, so benchmarks report both.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager


class Stopwatch:
    """Collects ``{stage: wall seconds}``; stages may repeat (their times add up)."""

    def __init__(self) -> None:
        self.times: dict[str, float] = {}
        self._wall0 = time.perf_counter()
        self._cpu0 = time.process_time()

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Time the block as ``name``."""
        t = time.perf_counter()
        try:
            yield
        finally:
            self.times[name] = self.times.get(name, 0.0) + time.perf_counter() - t

    def total(self) -> dict[str, float]:
        """The stages plus ``total`` (wall) and ``cpu`` (process CPU) since the stopwatch started."""
        return {
            **self.times,
            "total": time.perf_counter() - self._wall0,
            "cpu": time.process_time() - self._cpu0,
        }
