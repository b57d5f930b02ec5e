"""Segmentation of a real scripted robosuite/stack trace at its state changes."""

import json

from waa.skills.demos import read_trace
from waa.skills.segment import detect_events, segment, segment_line, segmentation_record


def _turns(folder):
    return [json.loads(line) for line in (folder / "turns.jsonl").read_text().splitlines()]


def _red_cube_label(turns):
    data = next(t["feedback"]["data"] for t in turns if t["call"]["arguments"].get("query") == "red cube")
    return data["privileged_sim"]["label"]


def test_grasp_and_release_of_the_cube_at_the_right_frames(stack_trace, stack_demo):
    """The grasp is the close_gripper turn, the release the open_gripper turn, both on the red cube."""
    turns = _turns(stack_trace)
    cube = _red_cube_label(turns)
    close_turn = next(t["turn"] for t in turns if t["call"]["name"] == "close_gripper")
    open_turn = next(t["turn"] for t in turns if t["call"]["name"] == "open_gripper")
    events = detect_events(stack_demo)
    grasps = [e for e in events if e.kind == "gripper_close"]
    releases = [e for e in events if e.kind == "gripper_open"]
    assert [(g.frame, g.objects) for g in grasps] == [(close_turn, [cube])]
    assert [(r.frame, r.objects) for r in releases] == [(open_turn, [cube])]
    assert grasps[0].privileged and grasps[0].after == close_turn + 1


def test_lift_is_a_support_change_and_held_motion(stack_trace, stack_demo):
    """The first motion after the grasp lifts the cube off the table and starts its held motion."""
    turns = _turns(stack_trace)
    cube = _red_cube_label(turns)
    close_turn = next(t["turn"] for t in turns if t["call"]["name"] == "close_gripper")
    lift_turn = next(t["turn"] for t in turns if t["turn"] > close_turn and t["feedback"]["moved_robot"])
    events = detect_events(stack_demo)
    start = next(e for e in events if e.kind == "held_motion_start")
    support = next(e for e in events if e.kind == "support_change" and e.objects[0] == cube)
    assert start.frame == lift_turn and start.objects == [cube]
    assert support.frame == lift_turn and "table" in support.objects and "on nothing" in support.detail
    stops = [e for e in events if e.kind == "held_motion_stop"]
    assert stops and stops[-1].frame >= lift_turn


def test_segments_cite_frames_and_poses(stack_demo):
    """Segments tile the frames; each cites its frames with the end-effector pose at every observed one."""
    demo = stack_demo
    segs = segment(demo)
    assert segs[0].start == demo.frames[0].index
    for a, b in zip(segs, segs[1:], strict=False):
        assert b.start == a.events[0].after
    for s in segs:
        for i in s.frames:
            observed = not demo.frame(i).partial
            assert (s.ee_poses[i] is not None) == observed
    grasp_seg = next(s for s in segs if "gripper_close" in s.label)
    assert grasp_seg.privileged and "close_gripper" in grasp_seg.actions
    line = segment_line(grasp_seg)
    assert f"frames {grasp_seg.start}-{grasp_seg.end}" in line and "[privileged]" in line
    record = segmentation_record(demo, segs)
    decoded = json.loads(json.dumps(record))
    assert [d["frames"] for d in decoded["segments"]] == [s.frames for s in segs]
    assert decoded["demonstration"]["frames"] == demo.frame_indices


def test_without_restore_gripper_events_are_not_privileged(stack_trace):
    """Read without restoring states, the gripper changes still show, from the commanded state, unflagged."""
    events = detect_events(read_trace(stack_trace, restore=False))
    kinds = [e.kind for e in events]
    assert kinds.count("gripper_close") == 1 and kinds.count("gripper_open") == 1
    assert not any(e.privileged for e in events)
    assert not any(k.startswith("contact") or k == "support_change" for k in kinds)
