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
