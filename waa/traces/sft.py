"""A turn as a supervised fine-tuning sample: what the pilot saw → what it did.

Richer exports (LLaMA-Factory ShareGPT files, multi-turn conversations) build on this view.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from waa.traces.reader import EpisodeTrace
from waa.traces.records import TurnRecord


def sft_sample(trace: EpisodeTrace, turn: TurnRecord) -> dict[str, Any]:
    """One sample.

    Returns:
        ``{"system", "tools", "prompt", "image", "response": {"text", "tool_call"}, "meta"}``;
        ``image`` is the absolute path of the Canvas PNG (or ``None``) and ``tool_call`` the
        validated call (or, for a refused call, the raw one as sent).
    """
    ep = trace.episode
    call = turn.call or {}
    arguments = call.get("arguments") or {}
    if call.get("error") and not arguments:
        arguments = call.get("raw_arguments")
    image = trace.canvas_path(turn)
    return {
        "system": ep.get("system_prompt"),
        "tools": ep.get("tools") or [],
        "prompt": turn.prompt,
        "image": str(image.resolve()) if image else None,
        "response": {
            "text": turn.pilot_output,
            "tool_call": {"name": call.get("name"), "arguments": arguments},
        },
        "meta": {
            "task": ep.get("task"),
            "init_index": ep.get("init_index"),
            "turn": turn.turn,
            "call_ok": bool((turn.feedback or {}).get("ok")),
            "episode_success": (ep.get("outcome") or {}).get("success"),
        },
    }


def sft_samples(trace: EpisodeTrace, only_ok: bool = False) -> Iterator[dict[str, Any]]:
    """Samples of every turn (or only of calls whose feedback was ok)."""
    for t in trace:
        if not only_ok or (t.feedback or {}).get("ok"):
            yield sft_sample(trace, t)
