"""The GUI's hostile cases (tests/gui/hostile_cases.py): refused in one line, nothing run, nothing read outside."""

from __future__ import annotations

import pytest

from tests.gui.hostile_cases import CASES
from tests.hostile import run_case


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_hostile_input_is_refused_without_running_or_reading_outside(case, tmp_path):
    """The probe answers a one-line error (or, for partial reads, accepts), with no process started, no pickle
    resolved, no file opened outside the runs folder and no traceback."""
    outcome = run_case(case, tmp_path)
    assert outcome.problems(case.expect_error) == []
