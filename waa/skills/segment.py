"""Segmentation of a demonstration at observed state changes.

Boundaries are the state changes of :mod:`waa.skills.segment_events`: gripper close/open,
contact start/end, held-object motion start/stop, support change. A segment runs from the
first frame after one boundary to the last frame before the next; it cites those frames and
the end-effector poses at them, and is flagged privileged when any of its events was read from
simulator ground truth.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from waa.skills.demos.types import DemoFrame, Demonstration
from waa.skills.segment_events import (
    DEFAULT_CONFIGS,
    EVENT_KINDS,
    ArticulationTracker,
    SegmentConfig,
    StateEvent,
    contact_events,
    displacement,
    gripper_events,
    support_events,
)

_HAND = "(held object)"  # what moves with a closed hand when no ground truth names it


@dataclass
class Segment:
    """Frames between two state changes.

    Attributes:
        index: 1-based segment number.
        start: First frame.
        end: Last frame (its action causes ``events``).
        events: The state changes that end the segment (empty for the last one).
        objects: Labels involved in those events.
        ee_poses: End-effector pose ``{"position", "quat_xyzw"}`` at each cited frame (``None`` if unknown).
        actions: Tools called in the segment (traces), in order.
        privileged: Any event was read from simulator ground truth.
    """

    index: int
    start: int
    end: int
    events: list[StateEvent] = field(default_factory=list)
    objects: list[str] = field(default_factory=list)
    ee_poses: dict[int, dict[str, Any] | None] = field(default_factory=dict)
    actions: list[str] = field(default_factory=list)
    privileged: bool = False

    @property
    def frames(self) -> list[int]:
        """Frames this segment cites: its first, its last and the first one after its events."""
        cited = [self.start, self.end, *(e.after for e in self.events[:1])]
        return sorted(set(cited))

    @property
    def label(self) -> str:
        return ", ".join(dict.fromkeys(e.kind for e in self.events)) or "end of demonstration"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["frames"] = self.frames
        d["label"] = self.label
        d["ee_poses"] = {str(k): v for k, v in self.ee_poses.items()}
        return d


def _held(p: DemoFrame, c: DemoFrame, closed: bool | None, cfg: SegmentConfig) -> set[str]:
    if p.privileged is not None and c.privileged is not None:
        return p.privileged.pinched() & c.privileged.pinched()
    if closed and c.gripper_opening is not None and c.gripper_opening > cfg.empty_opening_m:
        return {_HAND}
    return set()


class _MotionTracker:
    """Held-object motion start / stop, counted over physical transitions only."""

    def __init__(self, cfg: SegmentConfig) -> None:
        self.cfg = cfg
        self.moving: dict[str, int] = {}  # object -> still transitions seen since it last moved

    def step(self, p: DemoFrame, c: DemoFrame, held: set[str]) -> list[StateEvent]:
        out = []
        for obj in sorted(held):
            d = displacement(p, c, None if obj == _HAND else obj)
            if d is None:
                continue
            priv = obj != _HAND
            objects = [obj] if priv else []
            src = "simulator object poses" if priv else "end-effector motion with the gripper closed"
            if d > self.cfg.motion_m:
                if obj not in self.moving:
                    text = f"moved {d * 100:.1f} cm"
                    out.append(StateEvent("held_motion_start", p.index, c.index, objects, priv, src, text))
                self.moving[obj] = 0
            elif obj in self.moving:
                self.moving[obj] += 1
                if self.moving[obj] >= self.cfg.still_frames:
                    del self.moving[obj]
                    out.append(StateEvent("held_motion_stop", p.index, c.index, objects, priv, src, "came to rest"))
        for obj in sorted(set(self.moving) - held):
            del self.moving[obj]
            priv = obj != _HAND
            out.append(
                StateEvent(
                    "held_motion_stop",
                    p.index,
                    c.index,
                    [obj] if priv else [],
                    priv,
                    "no longer held",
                    "stopped moving with the hand: released",
                )
            )
        return out


def detect_events(demo: Demonstration, config: SegmentConfig | None = None) -> list[StateEvent]:
    """Every state change of ``demo``, in frame order."""
    cfg = config or DEFAULT_CONFIGS.get(demo.source, SegmentConfig())
    events: list[StateEvent] = []
    motion = _MotionTracker(cfg)
    joints = ArticulationTracker(cfg)
    frames = demo.frames
    closed = frames[0].gripper_closed if frames else None
    touching: set[str] | None = frames[0].privileged.touching_robot() if frames and frames[0].privileged else None
    for p, c in zip(frames, frames[1:], strict=False):
        found = gripper_events(p, c, closed, cfg)
        new_closed = c.gripper_closed if c.gripper_closed is not None else closed
        if any(e.kind == "gripper_close" for e in found):
            new_closed = True
        if any(e.kind == "gripper_open" for e in found):
            new_closed = False
        if p.privileged is not None and c.privileged is not None and touching is not None:
            if p.moved:  # contact counts at rest and on the way (a push that stops short leaves none at rest)
                during = set(p.action.get("touched") or [])
                now = c.privileged.touching_robot() | during
                found += contact_events(touching, now, p.index, c.index, during)
                touching = now
            found += support_events(p.privileged, c.privileged, p.index, c.index)
            if p.moved:
                found += joints.step(p.privileged, c.privileged, p.index, c.index)
        if p.moved:
            found += motion.step(p, c, _held(p, c, closed and new_closed, cfg))
        closed = new_closed
        events += sorted(found, key=lambda e: EVENT_KINDS.index(e.kind))
    return events


def _pose(f: DemoFrame) -> dict[str, Any] | None:
    if f.ee_position is None:
        return None
    return {"position": f.ee_position, "quat_xyzw": f.ee_quat_xyzw}


def segment(demo: Demonstration, config: SegmentConfig | None = None) -> list[Segment]:
    """Cut ``demo`` into segments at its state changes (see the module docstring)."""
    if not demo.frames:
        return []
    by_frame: dict[int, list[StateEvent]] = {}
    for e in detect_events(demo, config):
        by_frame.setdefault(e.frame, []).append(e)
    idx = demo.frame_indices
    segments, start = [], idx[0]
    for end in [i for i in idx if i in by_frame] + ([idx[-1]] if idx[-1] not in by_frame else []):
        events = by_frame.get(end, [])
        segments.append(_make(demo, len(segments) + 1, start, end, events))
        if events:
            start = events[0].after
    last = segments[-1] if segments else None
    if last is not None and last.events and start <= idx[-1] and start != last.end:
        segments.append(_make(demo, len(segments) + 1, start, idx[-1], []))
    return segments


def _make(demo: Demonstration, n: int, start: int, end: int, events: list[StateEvent]) -> Segment:
    seg = Segment(n, start, end, events)
    seg.objects = sorted({o for e in events for o in e.objects})
    seg.privileged = any(e.privileged for e in events)
    seg.actions = [f.action["tool"] for f in demo.frames if start <= f.index <= end and f.action.get("tool")]
    for i in seg.frames:
        try:
            seg.ee_poses[i] = _pose(demo.frame(i))
        except KeyError:
            seg.ee_poses[i] = None
    return seg


def segment_line(seg: Segment) -> str:
    """One printed line: frame range, events, objects, privileged flag."""
    span = f"{seg.start}-{seg.end}" if seg.start != seg.end else f"{seg.start}"
    objects = ", ".join(seg.objects) or "-"
    flag = "  [privileged]" if seg.privileged else ""
    return f"  segment {seg.index:2d}  frames {span:<9} {seg.label:<40} objects: {objects}{flag}"


def segmentation_record(demo: Demonstration, segments: list[Segment]) -> dict[str, Any]:
    """The JSON document ``waa skills segment`` writes."""
    return {
        "demonstration": {
            "name": demo.name,
            "source": demo.source,
            "path": str(demo.path),
            "instruction": demo.instruction,
            "task": demo.task,
            "pilot": demo.pilot,
            "success": demo.success,
            "frames": demo.frame_indices,
            "privileged_sources": demo.privileged_sources,
        },
        "segments": [s.to_dict() for s in segments],
    }


def write_segments(path: Path, record: dict[str, Any]) -> Path:
    """Write ``record`` as JSON atomically (a reader sees the old file or the new one).

    The default ``path`` lies inside the demonstration's folder, which came from elsewhere: the temporary
    file is created fresh (``mkstemp``: never through an existing name or link) and renamed over ``path``,
    which replaces a link there rather than writing through it.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(json.dumps(record, indent=2, ensure_ascii=False))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
