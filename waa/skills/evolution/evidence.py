"""What a role is shown of a demonstration: segment summaries, the action log and labelled frame images."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from waa.models.client import ChatBackend
from waa.skills.demos.types import Demonstration
from waa.skills.segment import Segment


def vocabulary() -> str:
    """The harness's action vocabulary: one line per main-agent tool."""
    from waa.tools.main_tools import main_definitions

    return "\n".join(f"- {d.signature} [{d.tool_class.value}]: {d.description}" for d in main_definitions())


def _vec(v: list[float] | None) -> str:
    return "unknown" if v is None else "[" + ", ".join(f"{round(float(x), 3) + 0.0:.3f}" for x in v) + "]"


def relative_rotation(a: dict[str, Any] | None, b: dict[str, Any] | None) -> str | None:
    """How the hand turned from pose ``a`` to ``b``, in its own frame (reveals a turning direction)."""
    if not a or not b or a.get("quat_xyzw") is None or b.get("quat_xyzw") is None:
        return None
    rel = Rotation.from_quat(a["quat_xyzw"]).inv() * Rotation.from_quat(b["quat_xyzw"])
    v = rel.as_rotvec()
    angle = float(np.degrees(np.linalg.norm(v)))
    if angle < 1.0:
        return None
    axis = v / np.linalg.norm(v)
    return f"turned {angle:.0f} deg about the tool-frame axis {_vec(list(axis))} (+z = approach direction)"


def segment_text(segments: list[Segment]) -> str:
    """Segments with their events, objects, privileged flags, end-effector poses and hand rotation."""
    rows = []
    for s in segments:
        rows.append(f"segment {s.index}: frames {s.start}-{s.end}; actions: {', '.join(s.actions) or '-'}")
        turn = relative_rotation(s.ee_poses.get(s.start), s.ee_poses.get(s.end))
        if turn:
            rows.append(f"  from frame {s.start} to {s.end} the end effector {turn}")
        for e in s.events:
            flag = f" [privileged: {e.evidence}]" if e.privileged else f" (from {e.evidence})"
            rows.append(f"  {e.kind} between frames {e.frame} and {e.after}: {e.detail}{flag}")
        for f, pose in s.ee_poses.items():
            if pose is not None:
                rows.append(
                    f"  end effector at frame {f}: position {_vec(pose['position'])} m, "
                    f"orientation xyzw {_vec(pose['quat_xyzw'])}"
                )
    return "\n".join(rows)


def action_log(demo: Demonstration, limit: int = 60) -> str:
    """One line per recorded tool call (traces only; HDF5 frames carry raw action vectors)."""
    rows = []
    for f in demo.frames:
        a = f.action
        if "tool" in a and a["tool"]:
            args = json.dumps(a.get("arguments") or {}, ensure_ascii=False)
            msg = " ".join(str(a.get("message", "")).split())[:160]
            rows.append(f"frame {f.index}: {a['tool']}({args}) -> {'ok' if a.get('ok') else 'refused'}: {msg}")
    if len(rows) > limit:
        rows = rows[: limit // 2] + [f"... {len(rows) - limit} more turns ..."] + rows[-limit // 2 :]
    return "\n".join(rows)


def key_frames(demo: Demonstration, segments: list[Segment], limit: int) -> list[int]:
    """Frames with an image worth showing: those around each state change first, then segment ends."""
    has_image = {f.index for f in demo.frames if f.image}
    first: list[int] = []
    for s in segments:
        for e in s.events:
            first += [e.frame, e.after]
    rest = [i for s in segments for i in (s.start, s.end)]
    ordered = [i for i in dict.fromkeys(first + rest) if i in has_image]
    return sorted(ordered[:limit])


def frame_parts(
    demo: Demonstration, frames: list[int], backend: ChatBackend, label: str = "FRAME"
) -> list[dict[str, Any]]:
    """A text label and the image of each frame, for a user message."""
    parts: list[dict[str, Any]] = []
    for i in frames:
        img = demo.load_image(i)
        if img is None:
            continue
        parts.append({"type": "text", "text": f"{label} {i}:"})
        parts.append(backend.image_part(img))
    return parts
