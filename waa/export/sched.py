"""Keep the calling thread's CPU scheduling across calls into an encoder that changes it.

SVT-AV1 (``libsvtav1``, the codec LeRobotDataset videos use) switches the thread that opens
an encoder to real-time ``SCHED_FIFO`` priority 99 when the process runs as root, and leaves
it there. Everything that thread does afterwards then preempts the rest of the machine, and
every process it starts inherits the policy: on a 2-core machine two such busy processes (a
browser and its driver, say) starve everything else, the process itself included, so not even
a SIGALRM-based timeout runs. Measured: after one export in a root process, a headless
chromium started from it ran at SCHED_FIFO 99 and hung the GUI tests for the whole CI limit.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def kept_scheduling() -> Iterator[None]:
    """Restore the calling thread's scheduling policy and priority on leaving the block.

    A no-op where the platform has no ``sched_getscheduler`` (macOS, Windows).
    """
    if not hasattr(os, "sched_getscheduler"):
        yield
        return
    policy, param = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        yield
    finally:
        if (os.sched_getscheduler(0), os.sched_getparam(0)) != (policy, param):
            os.sched_setscheduler(0, policy, param)
