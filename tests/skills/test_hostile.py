"""Hostile libraries, traces and demonstrations: refused in one line, nothing executed, nothing outside read."""

from __future__ import annotations

import pytest

from tests.hostile import run_case
from tests.skills.hostile_cases import CASES, REASONS


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_hostile_case(case, tmp_path):
    """The command exits 2 with one 'waa skills <sub>: error: FILE: reason' line naming why; no code ran, no secret."""
    outcome = run_case(case, tmp_path)
    assert outcome.problems(case.expect_error) == []
    if case.expect_error:
        line = next(ln for ln in outcome.stderr.splitlines() if ": error: " in ln)
        assert line.startswith("waa skills "), line
        assert REASONS[case.name] in line, line


def test_case_names_are_unique_and_every_reason_is_given():
    """Each case has its own name and (when it must refuse) the reason its error line must hold."""
    names = [c.name for c in CASES]
    assert len(names) == len(set(names))
    assert all(REASONS[c.name] for c in CASES if c.expect_error)
