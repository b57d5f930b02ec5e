"""The main agent's request for one turn: system prompt + one user message (text + the latest Canvas).

Every pilot's turn is recorded with this request in the trace: exactly as sent for a model
pilot, and as a model would have been sent it for the scripted and human pilots — so any
trace is SFT data as it stands, and a branch can hand any turn to a model.
"""

from __future__ import annotations

import re
from typing import Any

from waa.agents.pilot import PilotView
from waa.models.prompts import load_prompt


def skills_section(catalogue: str) -> str:
    """The skill catalogue and skill-mode rules for the system prompt (``""`` without a library)."""
    return load_prompt("skill_mode", catalogue=catalogue.strip()) + "\n" if catalogue.strip() else ""


def system_prompt(view: PilotView) -> str:
    """The main agent's system prompt with the active coordinate profile (and skill catalogue) filled in."""
    text = load_prompt(
        "main",
        profile_name=view.profile.name,
        coordinate_text=view.coordinate_text,
        skills_section=skills_section(getattr(view, "skills", "")),
    )
    return re.sub(r"\n{3,}", "\n\n", text)  # no gap where the skills section is empty


def user_text(view: PilotView, note: str = "", last_intent: str = "") -> str:
    """The text part of the turn's user message."""
    parts = [f"TASK: {view.instruction}", view.context]
    if last_intent:
        parts.append(f"YOUR PREVIOUS INTENT: {last_intent}")
    if note:
        parts.append(f"FORMAT NOTE: {note}")
    parts.append("The latest Canvas follows. Reply with OBSERVED / INTENT and exactly one function call.")
    return "\n".join(parts)


def build_messages(
    view: PilotView, image_part: dict[str, Any], note: str = "", last_intent: str = ""
) -> list[dict[str, Any]]:
    """The whole request of one turn: system prompt + one user message (text + the latest Canvas)."""
    return [
        {"role": "system", "content": system_prompt(view)},
        {
            "role": "user",
            "content": [{"type": "text", "text": user_text(view, note, last_intent)}, image_part],
        },
    ]
