"""Tests of the two-thread panel jobs: every job once, results in order, failures after the helper is done."""

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from waa.workspace.jobs import share_jobs


@pytest.fixture
def pool():
    with ThreadPoolExecutor(max_workers=1) as p:
        yield p


def test_results_come_back_in_order_whoever_ran_them(pool):
    """Own and shared results keep their jobs' order; own jobs run in the calling thread, setup in the helper."""
    here = threading.get_ident()
    where = {}

    def setup():
        where["setup"] = threading.get_ident()
        return 10

    def own(k):
        def job():
            where[f"own{k}"] = threading.get_ident()
            time.sleep(0.02)
            return k

        return job

    shared = [lambda s, k=k: s + k for k in range(5)]
    for p in (pool, None):
        s, mine, theirs = share_jobs(p, setup, [own(0), own(1)], shared)
        assert (s, mine, theirs) == (10, [0, 1], [10, 11, 12, 13, 14])
        assert where["own0"] == where["own1"] == here
        assert (where["setup"] != here) == (p is not None)


def test_a_free_caller_takes_shared_jobs(pool):
    """With no own jobs, the calling thread shares the splatted jobs with the helper."""
    ran_by = []
    pair = threading.Barrier(2, timeout=60)  # each job waits for one running beside it

    def job(s):
        ran_by.append(threading.get_ident())
        pair.wait()
        return s

    _, _, out = share_jobs(pool, lambda: 1, [], [job] * 4)
    assert out == [1, 1, 1, 1] and len(set(ran_by)) == 2


def test_a_failure_is_raised_once_the_helper_is_done(pool):
    """An own job that fails raises only after the helper has finished every shared job; a failed setup
    runs no shared job and raises its own error."""
    done = []

    def slow(s):
        time.sleep(0.05)
        done.append(s)
        return s

    def broken():
        raise RuntimeError("camera broke")

    with pytest.raises(RuntimeError, match="camera broke"):
        share_jobs(pool, lambda: 1, [broken], [slow, slow])
    assert done == [1, 1]

    def bad_setup():
        raise ValueError("no views")

    with pytest.raises(ValueError, match="no views"):
        share_jobs(pool, bad_setup, [lambda: 0], [slow])
    assert done == [1, 1]
