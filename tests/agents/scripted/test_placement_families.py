"""Placement families the scripted expert solves since the LIBERO-90 init-2 run (issue 16), one episode each."""

import pytest

from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.loop import run_task

#: (task, init, family): each family checked here at a dev init other than the one its fix was read off.
PLACEMENT_FAMILIES = [
    ("libero/90/78", 2, "a book into a caddy's narrow compartment: the hand turned so the book fits the slot"),
    (
        "libero/90/86",
        2,
        "a book into a shelf layer under a board: pitched with the hand and pushed in from the open side",
    ),
    ("libero/90/77", 0, "the back compartment, its anchor off-centre towards the walls seen: rehearsed shifted across"),
    ("libero/90/88", 1, "a book that may pivot between the pads as the hand pitches: re-measured at the opening"),
    ("libero/90/85", 2, "'to the right compartment of the caddy' is the table right of the caddy"),
]


@pytest.mark.slow
@pytest.mark.parametrize(("task", "init", "family"), PLACEMENT_FAMILIES, ids=[t for t, _, _ in PLACEMENT_FAMILIES])
def test_placement_family(tmp_path, task, init, family):
    """One episode per placement family (see ``PLACEMENT_FAMILIES``); the benchmark's check decides."""
    res = run_task(task, init, ScriptedPilot(), tmp_path / "ep")
    assert res.success, f"{family}: {res.failure_reason}"
