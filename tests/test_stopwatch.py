"""Tests of the Canvas build's stopwatch."""

from waa.stopwatch import Stopwatch


def test_stages_add_up_and_total_has_wall_and_cpu():
    """A repeated stage sums its blocks; ``total`` adds the wall and CPU figures."""
    sw = Stopwatch()
    for _ in range(2):
        with sw.stage("a"):
            sum(range(1000))
    with sw.stage("b"):
        pass
    t = sw.total()
    assert set(t) == {"a", "b", "total", "cpu"}
    assert 0 <= t["a"] <= t["total"] and t["b"] >= 0 and t["cpu"] >= 0
