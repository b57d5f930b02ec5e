"""Tests of waa.export.sched: an encoder leaves the calling thread's CPU scheduling as it found it."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import numpy as np
import pytest

from waa.export.lerobot_video import VideoWriter
from waa.export.sched import kept_scheduling

pytestmark = pytest.mark.skipif(not hasattr(os, "sched_getscheduler"), reason="no POSIX scheduling calls here")


def in_thread(fn):
    """``fn()``'s result, run in a thread of its own so that a failure cannot leave this process's policy changed."""
    out: dict = {}
    t = threading.Thread(target=lambda: out.update(value=fn()))
    t.start()
    t.join()
    return out["value"]


def test_a_policy_changed_inside_the_block_is_restored():
    """A thread switched to SCHED_BATCH inside the block is back on its policy after it."""

    def run():
        before = os.sched_getscheduler(0)
        with kept_scheduling():
            os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
            inside = os.sched_getscheduler(0)
        return before, inside, os.sched_getscheduler(0)

    before, inside, after = in_thread(run)
    assert inside == os.SCHED_BATCH and after == before


def test_writing_an_av1_video_keeps_the_writers_scheduling(tmp_path):
    """libsvtav1 raises the thread that opens an encoder to SCHED_FIFO when run as root; the writer undoes that."""

    def run():
        before = (os.sched_getscheduler(0), os.sched_getparam(0))
        w = VideoWriter(Path(tmp_path) / "v.mp4", fps=20, size=64)
        for i in range(8):
            w.add(np.full((64, 64, 3), 30 * i, dtype=np.uint8))
        w.close()
        return before, (os.sched_getscheduler(0), os.sched_getparam(0)), w.frames

    before, after, frames = in_thread(run)
    assert frames == 8 and after == before
