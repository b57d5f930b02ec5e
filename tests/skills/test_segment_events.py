"""State-change detectors on hand-built frames: pushes that touch on the way, a knob turned by several pushes."""

from pathlib import Path

from waa.skills.demos.types import DemoFrame, Demonstration, PrivilegedObs
from waa.skills.segment import detect_events, segment
from waa.skills.segment_events import SegmentConfig

REST = [("flat_stove_1", "table")]


def _frame(i, knob, touched=(), tool="move_tcp_delta", moved=True):
    action = {"tool": tool, "moved_robot": moved, "touched": list(touched)}
    obs = PrivilegedObs(contacts=REST, joints={"stove_knob": knob})
    return DemoFrame(
        i, ee_position=[0.5, 0.0, 0.1], gripper_closed=True, gripper_opening=0.001, action=action, privileged=obs
    )


def _demo(frames):
    return Demonstration("trace", Path("x"), "knob", "turn on the stove", frames)


def test_knob_turned_by_several_pushes_is_one_motion():
    """Pushes that touch the knob only on the way give one contact start and one articulation start/stop."""
    frames = [
        _frame(1, 0.0, tool="detect_region", moved=False),
        _frame(2, 0.0, touched=["flat_stove_1"]),
        _frame(3, 0.2, touched=["flat_stove_1"]),
        _frame(4, 0.35, tool="detect_region", moved=False),
        _frame(5, 0.35, touched=["flat_stove_1"]),
        _frame(6, 0.5),
        _frame(7, 0.5),
    ]
    events = [(e.kind, e.frame) for e in detect_events(_demo(frames))]
    assert events == [
        ("contact_start", 2),
        ("articulation_start", 2),
        ("contact_end", 6),
        ("articulation_stop", 6),
    ]
    assert [s.label for s in segment(_demo(frames))][0] == "contact_start, articulation_start"


def test_joint_threshold_comes_from_the_config():
    """A change below joint_motion is no motion."""
    frames = [_frame(1, 0.0), _frame(2, 0.01), _frame(3, 0.01)]
    assert detect_events(_demo(frames)) == []
    cfg = SegmentConfig(joint_motion=0.005)
    assert [e.kind for e in detect_events(_demo(frames), cfg)] == ["articulation_start", "articulation_stop"]


def _step(i, touching=(), pinched=(), knob=0.0, closed=False, supports=("table",)):
    """One control-rate frame of a replay: what the robot and the pads touch, a knob, the cube's support."""
    contacts = [("cube", s) for s in supports] + [("cube", "robot") for _ in touching[:1]]
    contacts += [(t, "robot") for t in touching if t != "cube"]
    obs = PrivilegedObs(
        contacts=sorted({tuple(sorted(c)) for c in contacts}),
        finger_contacts=[list(pinched), list(pinched)],
        object_positions={"cube": [0.5, 0.0, 0.02]},
        supports={"cube": list(supports)},
        joints={"knob": knob},
    )
    return DemoFrame(i, ee_position=[0.5, 0.0, 0.1], gripper_closed=closed, privileged=obs, action={"vector": []})


def _replay(frames):
    return Demonstration("hdf5", Path("x.hdf5"), "x.hdf5#demo_0", "lift the cube", frames)


def test_a_contact_counts_once_it_has_held_and_is_dated_where_it_began():
    """At control rate a one-frame touch is no contact; one held for steady_frames starts where it began."""
    touch = [0, 0, 1, 0, 0, 1, 1, 1, 1, 1]  # a flicker at 2, then contact from 5 on
    frames = [_step(i, touching=("cube",) if t else ()) for i, t in enumerate(touch)]
    events = [(e.kind, e.frame, e.after) for e in detect_events(_replay(frames))]
    assert events == [("contact_start", 4, 5)]
    cfg = SegmentConfig(steady_frames=1)
    starts = [e.after for e in detect_events(_replay(frames), cfg) if e.kind == "contact_start"]
    assert starts == [2, 5]


def test_a_support_change_must_hold_too():
    """The cube leaving the table for one frame is no support change; leaving it for good is one."""
    on = [1, 1, 0, 1, 1, 0, 0, 0, 0]
    frames = [_step(i, supports=("table",) if s else ()) for i, s in enumerate(on)]
    events = detect_events(_replay(frames))
    assert [(e.kind, e.after, e.detail) for e in events] == [("support_change", 5, "cube: on table -> on nothing")]


def test_a_close_names_what_the_pads_pinch_once_they_have_closed():
    """Fingers closing over several control steps: the close names the cube they pinch a few frames later."""
    frames = [_step(i, closed=i >= 3, pinched=("cube",) if i >= 6 else ()) for i in range(10)]
    close = next(e for e in detect_events(_replay(frames)) if e.kind == "gripper_close")
    assert (close.frame, close.after, close.objects) == (2, 3, ["cube"])
    assert "pinched from frame 6" in close.detail
    now = next(e for e in detect_events(_replay(frames), SegmentConfig()) if e.kind == "gripper_close")
    assert now.objects == [] and "closed on nothing" in now.detail


def test_a_knob_turned_a_little_every_step_is_one_motion():
    """A joint creeping 5 mrad per step starts moving once 20 mrad from rest and stops after 5 still steps."""
    knob = [0.0] * 3 + [0.005 * k for k in range(1, 13)] + [0.06] * 8
    frames = [_step(i, knob=q) for i, q in enumerate(knob)]
    events = [(e.kind, e.after) for e in detect_events(_replay(frames))]
    assert events == [("articulation_start", 7), ("articulation_stop", 19)]
    stop = [e for e in detect_events(_replay(frames)) if e.kind == "articulation_stop"][0]
    assert "moved +0.060 in all" in stop.detail
