"""Task families the scripted expert solves since issue 16, each at an init no tuning used."""

import json

import pytest

from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.loop import run_task


def _calls(folder) -> list[dict]:
    return [json.loads(line) for line in (folder / "turns.jsonl").read_text().splitlines()]


@pytest.mark.slow
def test_flat_plate_goes_on_the_cabinet(tmp_path):
    """'put the plate on the top of the drawer' (goal_task/4, init 6): held by an edge pinch and set down on top."""
    res = run_task("libero_pro/goal_task/4", 6, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
    turns = _calls(res.folder)
    grasps = [t for t in turns if t["call"]["name"] == "propose_grasps"]
    assert grasps and "edge" in grasps[0]["feedback"]["message"]


#: LIBERO-90 families the expert solves since the LIBERO-90 coverage run (init 0, commit e473189),
#: each at init 2, which no tuning used (the fixes were read off init-0 traces, checked at init 1);
#: all succeeded in the init-2 LIBERO-90 run at commit 0707524 (README, "LIBERO-90 coverage").
LIBERO_90_FAMILIES = [
    ("libero/90/18", "an object the scene names otherwise: 'frying pan' is chefmate_8_frypan_1"),
    ("libero/90/47", "a flat box whose grasps graze the table: the same grasp a few mm higher"),
    ("libero/90/4", "into the top drawer's inside region, then 'close it': the drawer just used"),
    ("libero/90/37", "a region beside an object: 'to the right of the plate'"),
    ("libero/90/60", "'on the left' as the scene camera sees it (-y of the robot base)"),
    ("libero/90/15", "a leading side word picks a look-alike: 'the middle black bowl'"),
    ("libero/90/67", "'the white mug' is the plain one, not the yellow-and-white mug"),
    ("libero/90/16", "a look-alike target: 'on the black bowl in the middle'"),
]


@pytest.mark.slow
@pytest.mark.parametrize(("task", "family"), LIBERO_90_FAMILIES, ids=[t for t, _ in LIBERO_90_FAMILIES])
def test_libero_90_family(tmp_path, task, family):
    """One episode per newly solved LIBERO-90 family (see ``LIBERO_90_FAMILIES``), at init 2."""
    res = run_task(task, 2, ScriptedPilot(), tmp_path / "ep")
    assert res.success, f"{family}: {res.failure_reason}"
