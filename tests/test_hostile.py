"""Every loader of recorded data against the crafted inputs of every room: nothing runs, nothing outside is read."""

import importlib
from pathlib import Path

import pytest

from tests.hostile import HostileCase, run_case

ROOMS = sorted(p.parent.name for p in Path(__file__).parent.glob("*/hostile_cases.py"))


def all_cases() -> list[HostileCase]:
    """The ``CASES`` of every ``tests/<room>/hostile_cases.py``."""
    return [c for room in ROOMS for c in importlib.import_module(f"tests.{room}.hostile_cases").CASES]


def test_every_hostile_input_is_refused_in_one_line(tmp_path, capsys):
    """Each case: exit 2 with one 'waa <cmd>: error: FILE: reason' line (or read in part), no process started,
    no pickle resolved, nothing outside its folder read, no traceback; the summary line is printed."""
    cases = all_cases()
    assert len(cases) >= 20 and len({c.name for c in cases}) == len(cases)
    failures, executed, outside, tracebacks = {}, 0, 0, 0
    for i, case in enumerate(cases):
        outcome = run_case(case, tmp_path / f"case{i}")
        executed += bool(outcome.executed)
        outside += bool(outcome.outside_reads)
        tracebacks += bool(outcome.traceback)
        problems = outcome.problems(case.expect_error)
        if problems:
            failures[case.name] = problems
    with capsys.disabled():
        print(f"\n{len(cases)} hostile inputs: {executed} executed, {outside} outside reads, {tracebacks} tracebacks")
    assert not failures, "\n".join(f"{k}: {v}" for k, v in failures.items())


@pytest.mark.parametrize("room", ROOMS)
def test_each_room_lists_cases(room):
    """Every room that reads recorded data names its crafted inputs."""
    assert importlib.import_module(f"tests.{room}.hostile_cases").CASES
