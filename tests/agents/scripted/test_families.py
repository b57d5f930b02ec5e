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
