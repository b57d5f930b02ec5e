"""Local execution: ``workers`` threads, each driving one episode process at a time.

The threads only wait on their processes; every process has its own interpreter, MuJoCo
model and EGL rendering context. A batch whose process died part-way is re-queued for the
episodes it did not reach.
"""

from __future__ import annotations

import queue
import threading
from collections import deque
from collections.abc import Iterator
from pathlib import Path

from waa.eval.config import EvalConfig
from waa.eval.launch import run_process
from waa.eval.plan import EpisodeJob
from waa.eval.results import EpisodeRow

_DONE = object()


class LocalBackend:
    """Runs batches on this machine with ``config.workers`` (default 1) processes at once."""

    def __init__(self, config: EvalConfig, run_dir: Path) -> None:
        self.config = config
        self.run_dir = run_dir
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self.workers = config.workers or 1

    def describe(self) -> str:
        return f"{self.workers} local worker process(es)"

    def run(self, batches: list[list[EpisodeJob]]) -> Iterator[EpisodeRow]:
        """Yield rows as episodes finish (in completion order)."""
        pending: deque[list[EpisodeJob]] = deque(batches)
        lock = threading.Lock()
        out: queue.Queue = queue.Queue()

        def drive() -> None:
            try:
                while not self._stop.is_set():
                    with lock:
                        if not pending:
                            return
                        batch = pending.popleft()
                    rows = run_process(batch, self.config, self.run_dir, self._stop)
                    for row in rows:
                        if row is not None:
                            out.put(row)
                    missed = [j for j, r in zip(batch, rows, strict=True) if r is None]
                    if missed and not self._stop.is_set():
                        with lock:
                            pending.appendleft(missed)
            except BaseException as e:  # surfaced in the main thread, never silently lost
                out.put(e)
            finally:
                out.put(_DONE)

        n = min(self.workers, len(batches))
        self._threads = [threading.Thread(target=drive, name=f"waa-eval-{i}", daemon=True) for i in range(n)]
        for t in self._threads:
            t.start()
        alive = n
        while alive:
            try:
                item = out.get(timeout=0.5)
            except queue.Empty:
                continue
            if item is _DONE:
                alive -= 1
            elif isinstance(item, BaseException):
                self.stop()
                raise item
            else:
                yield item

    def stop(self) -> None:
        """Kill running episode processes and wait for the threads (episodes in flight are not recorded)."""
        self._stop.set()
        for t in self._threads:
            t.join(timeout=30)
