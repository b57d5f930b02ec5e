"""A turn as a supervised fine-tuning sample: what the pilot saw → what it did (a quick look).

The training datasets come from ``waa sft export`` (:mod:`waa.train.export`: selection rules,
LLaMA-Factory ShareGPT, a ``datasets`` copy, a card). This view reads the recorded request when
the trace has one (format 2) and the episode's prompt, tools and the turn's Canvas otherwise.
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
    system, tools, prompt = ep.get("system_prompt"), ep.get("tools") or [], turn.prompt
    if turn.input:
        messages = trace.turn_messages(turn, images=False)
        system = next((m["content"] for m in messages if m["role"] == "system"), system)
        user = next(m["content"] for m in messages if m["role"] == "user")
        prompt = user if isinstance(user, str) else "\n".join(p["text"] for p in user if p.get("type") == "text")
        tools = trace.tools(turn.input.get("tools_ref")) or tools
    return {
        "system": system,
        "tools": tools,
        "prompt": prompt,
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
