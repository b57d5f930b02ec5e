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
from waa.skills.segment_events import DEFAULT_CONFIGS, EVENT_KINDS, SegmentConfig, StateEvent, gripper_events
from waa.skills.segment_tracking import (
    HAND,
    ArticulationTracker,
    ContactTracker,
    HeldMotionTracker,
    SupportTracker,
)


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
        return {HAND}
    return set()


def _settled(frames: list[DemoFrame], k: int, cfg: SegmentConfig) -> DemoFrame | None:
    """The frame that says what a close commanded before ``frames[k]`` holds: the first of the next
    ``grasp_settle_frames`` (while the close is still commanded) whose pads pinch something, else ``frames[k]``."""
    for f in frames[k : k + cfg.grasp_settle_frames + 1]:
        if f.gripper_closed is False or f.privileged is None:
            break
        if f.privileged.pinched():
            return f
    return None


def detect_events(demo: Demonstration, config: SegmentConfig | None = None) -> list[StateEvent]:
    """Every state change of ``demo``, in frame order."""
    cfg = config or DEFAULT_CONFIGS.get(demo.source, SegmentConfig())
    events: list[StateEvent] = []
    motion = HeldMotionTracker(cfg)
    joints = ArticulationTracker(cfg)
    frames = demo.frames
    if not frames:
        return []
    closed = frames[0].gripper_closed
    first = frames[0].privileged
    contacts = ContactTracker(first.touching_robot(), cfg) if first is not None else None
    supports = SupportTracker(first, cfg) if first is not None else None
    for k, (p, c) in enumerate(zip(frames, frames[1:], strict=False), start=1):
        closing = cfg.grasp_settle_frames and c.gripper_closed and not closed
        found = gripper_events(p, c, closed, cfg, _settled(frames, k, cfg) if closing else None)
        new_closed = c.gripper_closed if c.gripper_closed is not None else closed
        if any(e.kind == "gripper_close" for e in found):
            new_closed = True
        if any(e.kind == "gripper_open" for e in found):
            new_closed = False
        if p.privileged is not None and c.privileged is not None and contacts is not None and supports is not None:
            if p.moved:  # contact counts at rest and on the way (a push that stops short leaves none at rest)
                during = set(p.action.get("touched") or [])
                found += contacts.step(c.privileged.touching_robot() | during, p.index, c.index, during)
            found += supports.step(c.privileged, p.index, c.index)
            if p.moved:
                found += joints.step(p.privileged, c.privileged, p.index, c.index)
        if p.moved:
            found += motion.step(p, c, _held(p, c, closed and new_closed, cfg))
        closed = new_closed
        events += found
    # a change that had to hold is dated where it began, so the order is restored here
    return sorted(events, key=lambda e: (e.frame, EVENT_KINDS.index(e.kind)))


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


def demo_line(demo: Demonstration, segments: list[Segment]) -> str:
    """The printed header of a demonstration: frames, segments, task, and the world it was replayed in."""
    where = f"; replayed in our {demo.replay['task']} world ({demo.replay['how']})" if demo.replay else ""
    return f"{demo.name}: {len(demo.frames)} frames, {len(segments)} segments ({demo.instruction}){where}"


def segment_line(seg: Segment) -> str:
    """One printed line: frame range, events, objects, privileged flag."""
    span = f"{seg.start}-{seg.end}" if seg.start != seg.end else f"{seg.start}"
    objects = ", ".join(seg.objects) or "-"
    flag = "  [privileged]" if seg.privileged else ""
    return f"  segment {seg.index:2d}  frames {span:<9} {seg.label:<40} objects: {objects}{flag}"


def segmentation_record(
    demo: Demonstration, segments: list[Segment], canvases: dict[str, str] | None = None
) -> dict[str, Any]:
    """The JSON document ``waa skills segment`` writes.

    Args:
        canvases: Frame -> where its Canvas was written (a replay's boundary Canvases), relative to the document.
    """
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
            "replay": demo.replay,
            "canvases": canvases or {},
            "notes": demo.notes,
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
