"""Placement families the scripted expert solves since the LIBERO-90 init-2 run (issue 16), one episode each."""

import json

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


def _feedback(folder, tool: str) -> list[str]:
    rows = [json.loads(line) for line in (folder / "turns.jsonl").read_text().splitlines()]
    return [r["feedback"]["message"] for r in rows if r["call"]["name"] == tool and r.get("feedback")]


@pytest.mark.slow
def test_a_bowl_is_lowered_until_it_rests_on_the_other(tmp_path):
    """'stack the black bowl at the front on the black bowl in the middle' (init 2): the last lowering
    ends where the harness finds the held bowl resting on the other one, and only then is it let go."""
    res = run_task("libero/90/16", 2, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
    rests = [m.split(" rests on ", 1)[1] for m in _feedback(res.folder, "move_tcp_delta") if " rests on " in m]
    assert any("akita black bowl" in on.split(";", 1)[0] for on in rests)


@pytest.mark.slow
def test_a_wine_bottle_is_laid_along_the_rack(tmp_path):
    """'put the wine bottle on the wine rack' (init 1, no trace read): held by its neck, the bottle is
    tilted along the rack's narrow goal strip, lowered until it rests there and let go."""
    res = run_task("libero/90/27", 1, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
    assert any("wine_rack_1_top_region" in m for m in _feedback(res.folder, "detect_region"))
