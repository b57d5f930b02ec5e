"""Recorded episodes the page may open and scrub: listed and read from under one root folder.

Paths from the page are resolved inside ``root`` only; anything outside is refused.
Episodes are read with the same :class:`~waa.traces.reader.EpisodeTrace` as every other trace.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from waa.gui.errors import GuiError
from waa.traces.reader import EpisodeTrace
from waa.traces.records import EPISODE_FILE

MAX_LISTED = 500


def resolve(root: str | Path, rel: str) -> Path:
    """``rel`` as an episode folder inside ``root``.

    Raises:
        GuiError: When it leaves ``root`` or holds no episode.
    """
    base = Path(root).resolve()
    p = (base / rel).resolve()
    if p != base and base not in p.parents:
        raise GuiError(f"{rel!r} is outside the runs folder {base}")
    if not (p / EPISODE_FILE).is_file():
        raise GuiError(f"{rel!r} holds no recorded episode ({EPISODE_FILE} is missing)")
    return p


def list_episodes(root: str | Path) -> list[dict[str, Any]]:
    """Every episode folder under ``root`` (newest first), with task, pilot, turns and verdict."""
    base = Path(root).resolve()
    if not base.is_dir():
        return []
    found = sorted(base.rglob(EPISODE_FILE), key=lambda p: p.stat().st_mtime, reverse=True)[:MAX_LISTED]
    out = []
    for f in found:
        try:
            t = EpisodeTrace.open(f.parent)
        except Exception:  # an unreadable folder is left out of the list, not fatal
            continue
        ep = t.episode
        out.append(
            {
                "path": str(f.parent.relative_to(base)),
                "task": ep.get("task"),
                "init": ep.get("init_index"),
                "pilot": (ep.get("pilot") or {}).get("name"),
                "turns": len(t),
                "success": t.success,
                "status": t.status,
                "parent": ep.get("parent"),
            }
        )
    return out


def read_episode(root: str | Path, rel: str) -> dict[str, Any]:
    """Header and turns (call, feedback, context, pilot words) of one recorded episode."""
    t = EpisodeTrace.open(resolve(root, rel))
    turns = [
        {
            "turn": r.turn,
            "call": r.call,
            "feedback": r.feedback,
            "prompt": r.prompt,
            "pilot_output": r.pilot_output,
            "usage": r.usage,
            "has_canvas": bool(r.canvas),
            "has_state": bool(r.state),
        }
        for r in t.turns
    ]
    ep = t.episode
    header = {k: ep.get(k) for k in ("task", "init_index", "instruction", "pilot", "outcome", "parent", "status")}
    return {"path": rel, "episode": header, "turns": turns, "problems": t.problems}


def canvas_file(root: str | Path, rel: str, turn: int) -> Path:
    """The Canvas PNG of ``turn`` of a recorded episode.

    Raises:
        GuiError: When the turn or its Canvas is missing.
    """
    t = EpisodeTrace.open(resolve(root, rel))
    try:
        rec = t.turn(int(turn))
    except KeyError as e:
        raise GuiError(str(e)) from None
    p = t.canvas_path(rec)
    if p is None or not p.is_file():
        raise GuiError(f"turn {turn} of {rel!r} has no Canvas image")
    return p
