"""Tests of the scripted grasp's rehearsals."""

import json

import pytest

from waa.agents.scripted.grasping import ABOVE, CLOSE_ABOVE, _rehearsed, _retried
from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.loop import run_task


def test_a_grasp_rehearsal_opens_closed_fingers_first():
    """With the fingers closed (after a push), the grasp skill opens them before rehearsing a candidate."""
    p = ScriptedPilot()
    p.fingers_closed = True
    gen = _rehearsed(p, {"seed_id": "seed_3"}, "bowl", {"table": [], "prepose": []})
    assert next(gen)[0] == "open_gripper"
    p.fingers_closed = False
    assert next(_rehearsed(p, {"seed_id": "seed_3"}, "bowl", {"table": [], "prepose": []}))[0] == "preview_grasp"


def test_a_candidate_refused_at_its_pre_pose_is_tried_from_closer_above():
    """After the candidates, one refused where its approach starts is planned to CLOSE_ABOVE over the
    grasp (not the usual ABOVE) with its own orientation; each kind of retry runs once."""
    from waa.tools import Feedback

    seed = {"seed_id": "seed_2", "position": [0.6, 0.03, 0.011], "quaternion_xyzw": [0.706, 0.7082, 0.0, 0.0]}
    retry = {"table": [], "prepose": [seed]}
    gen = _retried(ScriptedPilot(), "pudding", retry)
    assert next(gen)[0] == "locate_point"
    anchor = [0.6, 0.03, 0.016]
    tool, args, _ = gen.send(Feedback(True, "point_9", {"point_id": "point_9", "position": anchor}))
    assert tool == "preview_pose"
    assert args["offset_xyz_m"][2] == pytest.approx(seed["position"][2] + CLOSE_ABOVE - anchor[2])
    assert CLOSE_ABOVE < ABOVE
    assert args["quaternion_xyzw"] == seed["quaternion_xyzw"]
    with pytest.raises(StopIteration) as refused:
        gen.send(Feedback(True, "NOT executable", {"feasible": False}))
    assert refused.value.value is None  # this retry failed: the grasp goes on to the next one
    assert retry == {"table": [], "prepose": []}  # the pre-pose retry is used up
    with pytest.raises(StopIteration) as none_left:
        next(_retried(ScriptedPilot(), "pudding", retry))
    assert none_left.value.value is False


@pytest.mark.slow
def test_an_object_beside_a_cabinet_is_lifted_as_far_as_is_free(tmp_path):
    """'put the chocolate pudding in the top drawer of the cabinet and close it' (init 9, failed before
    the fix, its trace not read): the lift after the grasp meets the cabinet's upper drawers part of
    the way up; the pudding is lifted as far as was free and carried on from there."""
    res = run_task("libero/90/5", 9, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
    rows = [json.loads(line) for line in (res.folder / "turns.jsonl").read_text().splitlines()]
    lifts = [(r["pilot_output"], r["feedback"]["ok"]) for r in rows if "INTENT: lift" in r["pilot_output"]]
    first = next(i for i, (_, ok) in enumerate(lifts) if not ok)
    assert "lift 8 cm" in lifts[first][0] and lifts[first + 1][1] and "lift 8 cm" not in lifts[first + 1][0]
