"""State changes between consecutive frames of a demonstration: the thresholds and the detectors.

Each detector compares two frames and names what changed: the gripper closing or opening,
contacts between the robot and something starting or ending, a held object starting or
stopping to move. Changes that must hold over several frames (contacts and supports at control
rate, scene-joint motion) are followed by :mod:`waa.skills.segment_tracking`. An event read from
simulator ground truth (contacts, object poses, supports) is flagged ``privileged``; gripper
state and end-effector motion come from proprioception and are not.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from waa.skills.demos.types import DemoFrame

#: Every event kind, in the order events at one transition are listed.
EVENT_KINDS = (
    "gripper_close",
    "gripper_open",
    "contact_start",
    "contact_end",
    "held_motion_start",
    "held_motion_stop",
    "support_change",
    "articulation_start",
    "articulation_stop",
)


@dataclass(frozen=True)
class SegmentConfig:
    """Thresholds of the detectors.

    Attributes:
        motion_m: A held object (or, without ground truth, the closed hand) moved when it travelled
            farther than this between two frames.
        empty_opening_m: A gripper closed to this opening or less holds nothing.
        opening_jump_m: Without a commanded state, an opening change this large is a close or open.
        still_frames: Physical transitions without motion before a held object (or a scene joint)
            counts as stopped.
        joint_motion: A scene joint (knob, drawer, door) starts moving when it is farther than this
            (rad or m) from where it last rested.
        joint_still: A moving joint is still over a transition that changes it by this much or less
            (``None``: ``joint_motion``; a control-rate replay moves a turning knob less per step).
        steady_frames: A contact or support change counts once it has held for this many frames in
            a row (a control-rate replay flickers while fingers settle on an object).
        grasp_settle_frames: After a close command, how many more frames may pass before the fingers
            pinch what they closed on (a control-rate replay closes them over several steps).
    """

    motion_m: float = 0.005
    empty_opening_m: float = 0.004
    opening_jump_m: float = 0.01
    still_frames: int = 1
    joint_motion: float = 0.02
    joint_still: float | None = None
    steady_frames: int = 1
    grasp_settle_frames: int = 0

    def __post_init__(self) -> None:
        if not (self.motion_m > 0 and self.empty_opening_m >= 0 and self.opening_jump_m > 0):
            raise ValueError("motion_m and opening_jump_m must be positive, empty_opening_m >= 0")
        if self.still_frames < 1 or self.steady_frames < 1 or self.grasp_settle_frames < 0:
            raise ValueError("still_frames and steady_frames must be >= 1, grasp_settle_frames >= 0")
        if not self.joint_motion > 0 or (self.joint_still is not None and self.joint_still < 0):
            raise ValueError("joint_motion must be positive and joint_still >= 0")

    @property
    def joint_still_at(self) -> float:
        """The per-transition change at or below which a joint is still."""
        return self.joint_motion if self.joint_still is None else self.joint_still


#: Thresholds per demonstration source: a trace frame is a whole tool call, an HDF5 frame one control step
#: (20 Hz for LIBERO and robosuite: 5 frames are a quarter of a second).
DEFAULT_CONFIGS = {
    "trace": SegmentConfig(),
    "hdf5": SegmentConfig(motion_m=0.001, still_frames=5, joint_still=0.002, steady_frames=3, grasp_settle_frames=15),
}


@dataclass
class StateEvent:
    """One observed state change.

    Attributes:
        kind: One of :data:`EVENT_KINDS`.
        frame: The last frame before the change (its action caused it).
        after: The first frame that shows the change.
        objects: What is involved (object and fixture labels; empty when unknown).
        privileged: Read from simulator ground truth.
        evidence: What it was read from (``commanded gripper state``, ``simulator contacts`` ...).
        detail: A short description.
    """

    kind: str
    frame: int
    after: int
    objects: list[str] = field(default_factory=list)
    privileged: bool = False
    evidence: str = ""
    detail: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


def _closed(f: DemoFrame, prev: DemoFrame | None, cfg: SegmentConfig) -> bool | None:
    if f.gripper_closed is not None:
        return f.gripper_closed
    if prev is not None and f.gripper_opening is not None and prev.gripper_opening is not None:
        d = f.gripper_opening - prev.gripper_opening
        if abs(d) >= cfg.opening_jump_m:
            return d < 0
    return None


def gripper_events(
    p: DemoFrame, c: DemoFrame, closed_before: bool | None, cfg: SegmentConfig, settled: DemoFrame | None = None
) -> list[StateEvent]:
    """Gripper closing / opening, with what it closed on (or released).

    Args:
        settled: The frame whose finger contacts say what a close holds (default ``c``: a trace's close
            tool returns when the fingers have settled; a replay's fingers take several frames).
    """
    closed_after = _closed(c, p, cfg)
    if closed_before is None or closed_after is None or closed_before == closed_after:
        return []
    if c.partial:
        evidence = "the last tool call's feedback (the state after it is not recorded)"
    else:
        evidence = "commanded gripper state" if c.gripper_closed is not None else "finger opening"
    if closed_after:
        at = settled if settled is not None and settled.privileged is not None else c
        held = sorted(at.privileged.pinched()) if at.privileged else []
        if at.privileged is not None:
            detail = f"closed on {', '.join(held)}" if held else "closed on nothing (no object between the pads)"
            if held and at is not c:
                detail += f" (pinched from frame {at.index})"
            return [StateEvent("gripper_close", p.index, c.index, held, True, "simulator finger contacts", detail)]
        empty = c.gripper_opening is not None and c.gripper_opening <= cfg.empty_opening_m
        detail = "closed fully: nothing between the fingers" if empty else "closed on something"
        if c.gripper_opening is not None:
            detail += f" (opening {c.gripper_opening * 100:.1f} cm)"
        return [StateEvent("gripper_close", p.index, c.index, [], False, evidence, detail)]
    released = sorted(p.privileged.pinched()) if p.privileged else []
    detail = f"released {', '.join(released)}" if released else "opened"
    return [StateEvent("gripper_open", p.index, c.index, released, p.privileged is not None, evidence, detail)]


def contact_events(before: set[str], after: set[str], i: int, j: int, during: set[str]) -> list[StateEvent]:
    """The robot starting or ending contact with a label (privileged).

    Args:
        before, after: What the robot touches at rest in the two frames (or touched during the motion that
            led to them: a push that stops short leaves no contact at rest).
        during: What it touched on the way from frame ``i`` to ``j``.
    """
    out = []
    for label in sorted(after - before):
        how = "touched on the way" if label in during else "touches"
        out.append(StateEvent("contact_start", i, j, [label], True, "simulator contacts", f"robot {how} {label}"))
    for label in sorted(before - after):
        out.append(StateEvent("contact_end", i, j, [label], True, "simulator contacts", f"robot leaves {label}"))
    return out


def displacement(p: DemoFrame, c: DemoFrame, obj: str | None) -> float | None:
    """How far ``obj`` (ground truth) or, for ``None``, the end effector moved from ``p`` to ``c``."""
    if obj is not None and p.privileged and c.privileged:
        a, b = p.privileged.object_positions.get(obj), c.privileged.object_positions.get(obj)
    else:
        a, b = p.ee_position, c.ee_position
    if a is None or b is None:
        return None
    return float(np.linalg.norm(np.subtract(b, a)))
