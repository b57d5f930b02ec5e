"""State changes between consecutive frames of a demonstration.

Each detector compares two frames and names what changed: the gripper closing or opening,
contacts between the robot and something starting or ending, a held object starting or
stopping to move, an object's support changing. An event read from simulator ground truth
(contacts, object poses, supports) is flagged ``privileged``; gripper state and end-effector
motion come from proprioception and are not.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from waa.skills.demos.types import DemoFrame, PrivilegedObs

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
        still_frames: Physical transitions without motion before a held object counts as stopped.
        joint_motion: A scene joint (knob, drawer, door) moved when it changed by more than this (rad or m).
    """

    motion_m: float = 0.005
    empty_opening_m: float = 0.004
    opening_jump_m: float = 0.01
    still_frames: int = 1
    joint_motion: float = 0.02

    def __post_init__(self) -> None:
        if not (self.motion_m > 0 and self.empty_opening_m >= 0 and self.opening_jump_m > 0):
            raise ValueError("motion_m and opening_jump_m must be positive, empty_opening_m >= 0")
        if self.still_frames < 1:
            raise ValueError(f"still_frames must be >= 1, got {self.still_frames}")


#: Thresholds per demonstration source: a trace frame is a whole tool call, an HDF5 frame one control step.
DEFAULT_CONFIGS = {"trace": SegmentConfig(), "hdf5": SegmentConfig(motion_m=0.001, still_frames=5)}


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


def gripper_events(p: DemoFrame, c: DemoFrame, closed_before: bool | None, cfg: SegmentConfig) -> list[StateEvent]:
    """Gripper closing / opening, with what it closed on (or released)."""
    closed_after = _closed(c, p, cfg)
    if closed_before is None or closed_after is None or closed_before == closed_after:
        return []
    if c.partial:
        evidence = "the last tool call's feedback (the state after it is not recorded)"
    else:
        evidence = "commanded gripper state" if c.gripper_closed is not None else "finger opening"
    if closed_after:
        held = sorted(c.privileged.pinched()) if c.privileged else []
        if c.privileged is not None:
            detail = f"closed on {', '.join(held)}" if held else "closed on nothing (no object between the pads)"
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


class ArticulationTracker:
    """A scene joint (knob, drawer slide, door hinge) starting and stopping to move (privileged).

    Counted over physical transitions only, so a knob turned by several pushes is one motion.
    """

    def __init__(self, cfg: SegmentConfig) -> None:
        self.cfg = cfg
        self.moving: dict[str, float] = {}  # joint -> position where its motion started

    def step(self, p: PrivilegedObs, c: PrivilegedObs, i: int, j: int) -> list[StateEvent]:
        out = []
        src = "simulator joint positions"
        for name in sorted(set(p.joints) & set(c.joints)):
            d = c.joints[name] - p.joints[name]
            if abs(d) > self.cfg.joint_motion and name not in self.moving:
                self.moving[name] = p.joints[name]
                out.append(
                    StateEvent("articulation_start", i, j, [name], True, src, f"{name} starts moving ({d:+.3f})")
                )
            elif abs(d) <= self.cfg.joint_motion and name in self.moving:
                start = self.moving.pop(name)
                text = f"{name} stopped at {c.joints[name]:.3f} (moved {c.joints[name] - start:+.3f} in all)"
                out.append(StateEvent("articulation_stop", i, j, [name], True, src, text))
        return out


def support_events(p: PrivilegedObs, c: PrivilegedObs, i: int, j: int) -> list[StateEvent]:
    """An object's support changing, e.g. table -> (held) -> another object (privileged)."""
    out = []
    for obj in sorted(set(p.supports) & set(c.supports)):
        a, b = p.supports[obj], c.supports[obj]
        if a != b:
            text = f"{obj}: on {', '.join(a) or 'nothing'} -> on {', '.join(b) or 'nothing'}"
            objects = [obj, *sorted(set(a) ^ set(b))]
            out.append(StateEvent("support_change", i, j, objects, True, "simulator contacts", text))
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
