"""The panels of a Canvas made by two threads: the caller's, which may draw with GL, and a helper, which may not.

The helper first works out what the splatted panels need (the interaction region, the Contact views),
while the caller draws the camera panels; then each thread takes the next splatted panel left until none
is. MuJoCo's drawing and most of the splatting's numpy work let go of Python's GIL, so on two cores the
two overlap, and whichever thread is free first (the camera panels may be kept ones, or the source's own
images) does the rest.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, wait
from typing import Generic, TypeVar

S = TypeVar("S")
R = TypeVar("R")


class _Shared(Generic[S, R]):
    """The shared jobs: taken in order, each once, by whichever thread asks next."""

    def __init__(self, jobs: Sequence[Callable[[S], R]]) -> None:
        self.jobs = jobs
        self.todo = deque(range(len(jobs)))
        self.done: dict[int, R] = {}
        self.lock = threading.Lock()

    def run(self, setup: S) -> None:
        while True:
            with self.lock:
                if not self.todo:
                    return
                k = self.todo.popleft()
            self.done[k] = self.jobs[k](setup)


def share_jobs(
    pool: ThreadPoolExecutor | None,
    setup: Callable[[], S],
    own: Sequence[Callable[[], R]],
    shared: Sequence[Callable[[S], R]],
) -> tuple[S, list[R], list[R]]:
    """Run ``setup`` and the ``shared`` jobs (which need its result) in the helper, the ``own`` jobs here,
    and then the shared jobs the helper has not taken yet (see the module docstring).

    Args:
        pool: The helper (one worker); ``None``: everything here, in turn (setup, own, shared).
        setup: Runs first, in the helper.
        own: Jobs only this thread may run (they draw with GL).
        shared: Jobs either thread may run, given ``setup``'s result.

    Returns:
        ``(setup's result, own results, shared results)``, each list in its jobs' order.

    Raises:
        Exception: The first failure, here or in the helper, once the helper is done: nothing is
            still running when this returns or raises.
    """
    if pool is None:
        s = setup()
        return s, [job() for job in own], [job(s) for job in shared]
    queue: _Shared[S, R] = _Shared(shared)
    ready = threading.Event()
    result: list[S] = []

    def helper() -> None:
        try:
            result.append(setup())
        finally:
            ready.set()  # this thread must not wait for a setup that failed
        queue.run(result[0])

    future = pool.submit(helper)
    try:
        mine = [job() for job in own]
        ready.wait()
        if result:
            queue.run(result[0])
    finally:
        wait([future])
    future.result()  # the helper's failure, if any
    return result[0], mine, [queue.done[k] for k in range(len(shared))]
