"""Our own episode folders (scripted, agent or Canvas-GUI human episodes) as demonstrations.

Frames are turns: the Canvas and the simulator state the pilot saw before acting, and the tool
call it made. With ``restore`` every state is restored in a fresh world of the same task to read
the TCP pose and finger opening (proprioception) and the privileged contacts and supports.
The state after the last turn is not recorded; when that turn moved the robot, one *partial*
frame is added from its feedback (gripper state and opening only).

Every file a turn names (Canvas, state) is resolved inside the episode folder
(:mod:`waa.skills.demos.episode`); a refused one makes the whole episode a :class:`DemoError`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from waa.perception.grounding.sim_names import PRIVILEGED_KEY
from waa.skills.demos.episode import open_episode
from waa.skills.demos.errors import DemoError
from waa.skills.demos.sim_probe import PRIVILEGED_PURPOSE, StateProbe
from waa.skills.demos.types import DemoFrame, Demonstration
from waa.skills.recorded import finite_in
from waa.traces import TraceFormatError
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder

_GRIPPER_TOOLS = {"close_gripper": True, "open_gripper": False}


def _action(call: dict[str, Any], feedback: dict[str, Any]) -> dict[str, Any]:
    data = feedback.get("data") or {}
    execution = data.get("execution") if isinstance(data.get("execution"), dict) else data
    # what was touched, by the simulator's names (privileged; the record's own "contacts" are words)
    names = execution.get(PRIVILEGED_KEY) if isinstance(execution, dict) else None
    touched = names.get("contacts") if isinstance(names, dict) else None
    return {
        "tool": call.get("name"),
        "arguments": call.get("arguments") or {},
        "ok": bool(feedback.get("ok")),
        "message": feedback.get("message", ""),
        "moved_robot": bool(feedback.get("moved_robot")),
        "touched": sorted(str(t) for t in touched) if isinstance(touched, list) else [],
    }


def _after_last(frame: DemoFrame) -> DemoFrame | None:
    """What the last turn's feedback says about the state after it (``None`` if it moved nothing)."""
    act = frame.action
    if not (act.get("ok") and act.get("moved_robot")):
        return None
    closed = _GRIPPER_TOOLS.get(act.get("tool"), frame.gripper_closed)
    opening = act.get("opening_m", frame.gripper_opening if act.get("tool") not in _GRIPPER_TOOLS else None)
    return DemoFrame(frame.index + 1, gripper_closed=closed, gripper_opening=opening, partial=True)


def _loader(folder: RecordedFolder):
    def load(frame: DemoFrame) -> np.ndarray | None:
        if not frame.image:
            return None
        try:
            with folder.open_image(frame.image, "Canvas") as im:
                return np.asarray(im.convert("RGB"))
        except RecordedDataError as e:
            raise DemoError(f"cannot read the Canvas of frame {frame.index}: {e}") from None

    return load


def read_trace(folder: str | Path, restore: bool = True) -> Demonstration:
    """Read an episode folder as a demonstration.

    Args:
        folder: The episode folder (with ``episode.json`` and ``turns.jsonl``).
        restore: Restore every state in a world to read poses and privileged contacts.

    Raises:
        DemoError: If the folder is no readable episode, has no turns, or a state cannot be restored.
    """
    folder = Path(folder)
    try:
        episode = open_episode(folder)
    except TraceFormatError as e:
        raise DemoError(str(e)) from None
    trace = episode.trace
    if not trace.turns:
        raise DemoError(f"{folder} has no readable turns: nothing to learn from")
    ep = trace.episode
    task = ep.get("task")
    sources = sorted(f"{b['role']}: {b['name']}" for b in ep.get("backends", []) if b.get("privileged"))
    probe = None
    if restore and task and any(t.state for t in trace.turns):
        try:
            probe = StateProbe(task, int(ep.get("init_index", 0)))
        except Exception as e:  # an unknown task or a missing simulator: say how to read it anyway
            raise DemoError(
                f"cannot build a world of {task!r} to restore {folder}'s states ({e}); "
                "read it without restoring (restore=False / --no-restore)"
            ) from e
        sources.append(PRIVILEGED_PURPOSE)
    frames: list[DemoFrame] = []
    try:
        for t in trace.turns:
            if t.canvas:
                episode.canvas_path(t)  # inside the folder (read when a role looks at it)
            f = DemoFrame(t.turn, action=_action(t.call, t.feedback), image=t.canvas)
            cal = (t.extra or {}).get("canvas_calibration") or (t.extra or {}).get("canvas_panels")
            f.calibration = (
                finite_in(cal, f"{folder}: turn {t.turn} Canvas calibration") if isinstance(cal, dict) else None
            )
            data = (t.feedback or {}).get("data") or {}
            if isinstance(data.get("opening_m"), int | float):
                f.action["opening_m"] = float(data["opening_m"])
            if t.state:
                state = episode.state(t)
                f.gripper_closed = bool(state.get("gripper_closed")) if "gripper_closed" in state else None
                if probe is not None:
                    proprio, f.privileged = probe.read(state)
                    f.ee_position, f.ee_quat_xyzw = proprio["ee_position"], proprio["ee_quat_xyzw"]
                    f.gripper_opening = proprio["gripper_opening"]
            frames.append(f)
    except TraceFormatError as e:
        raise DemoError(str(e)) from None
    finally:
        if probe is not None:
            probe.close()
    last = _after_last(frames[-1])
    if last is not None:
        frames.append(last)
    pilot = ep.get("pilot") or {}
    return Demonstration(
        source="trace",
        path=folder,
        name=folder.name,
        instruction=ep.get("instruction", ""),
        frames=frames,
        task=task,
        pilot=str(pilot.get("name", "unknown")),
        success=trace.success,
        privileged_sources=sources,
        parent=ep.get("parent"),
        image_loader=_loader(episode.folder),
    )
