"""The main agent's request for one turn: system prompt + one user message (text + the latest Canvas).

Every pilot's turn is recorded with this request in the trace: exactly as sent for a model
pilot, and as a model would have been sent it for the scripted and human pilots — so any
trace is SFT data as it stands, and a branch can hand any turn to a model.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from waa.agents.pilot import PilotView
from waa.models.prompts import load_prompt

#: The skill-mode block of the system prompt per ``skills.mode``.
_SKILL_PROMPTS = {"agent": "skill_mode", "inline": "skill_inline"}

#: How the main agent is asked to answer: ``reasoned`` (OBSERVED / INTENT lines, then one call: what a
#: hosted model is asked) or ``call`` (the call alone: what a student distilled on call-only targets was
#: trained on, so it is served the prompt it learned from; ``waa.train.sample`` rewrites recorded
#: requests with the same wordings).
ANSWER_FORMATS = ("reasoned", "call")
#: Label of the line in which a reasoned pilot is shown its own previous INTENT.
PREVIOUS_INTENT = "YOUR PREVIOUS INTENT:"
#: The call-only ANSWER FORMAT block of the system prompt.
CALL_ONLY_FORMAT = "ANSWER FORMAT\nExactly one function call, with no text before or after it."
#: ``(asks for OBSERVED / INTENT, asks for the call alone)`` in the user text and format notes.
CALL_ONLY_PHRASES = (
    ("Reply with OBSERVED / INTENT and exactly one function call.", "Reply with exactly one function call."),
    (
        "Write OBSERVED / INTENT, then call exactly one of the listed functions.",
        "Call exactly one of the listed functions.",
    ),
)
#: The ANSWER FORMAT block of the main system prompt: its header line up to a blank line or the end.
_FORMAT_BLOCK = re.compile(r"(?m)^ANSWER FORMAT[ \t]*\n(?:[^\n]+(?:\n|$))*")


def call_only(text: str) -> str:
    """``text`` with every known request for OBSERVED / INTENT reworded to ask for the call alone."""
    out = _FORMAT_BLOCK.sub(lambda m: CALL_ONLY_FORMAT + ("\n" if m.group(0).endswith("\n") else ""), text)
    for asked, alone in CALL_ONLY_PHRASES:
        out = out.replace(asked, alone)
    return out


def skills_section(catalogue: str, mode: str = "agent") -> str:
    """The skill catalogue and the rules of skill ``mode`` for the system prompt (``""`` without a library:
    a zero-shot run is told nothing about skills)."""
    if not catalogue.strip():
        return ""
    return load_prompt(_SKILL_PROMPTS[mode], catalogue=catalogue.strip()) + "\n"


def system_prompt(view: PilotView, answer: str = "reasoned") -> str:
    """The main agent's system prompt with the active coordinate profile (and skill catalogue) filled in;
    ``answer``: one of :data:`ANSWER_FORMATS`."""
    text = load_prompt(
        "main",
        profile_name=view.profile.name,
        coordinate_text=view.coordinate_text,
        skills_section=skills_section(view.skills, view.skill_mode),
    )
    text = re.sub(r"\n{3,}", "\n\n", text)  # no gap where the skills section is empty
    return call_only(text) if answer == "call" else text


def user_text(
    view: PilotView, note: str = "", last_intent: str = "", references: int = 0, answer: str = "reasoned"
) -> str:
    """The text part of the turn's user message (``references``: reference images placed before the Canvas;
    ``answer``: one of :data:`ANSWER_FORMATS`, a call-only pilot is shown no earlier INTENT)."""
    parts = [f"TASK: {view.instruction}", view.context]
    if last_intent and answer == "reasoned":
        parts.append(f"{PREVIOUS_INTENT} {last_intent}")
    if note:
        parts.append(f"FORMAT NOTE: {note}")
    if references:
        parts.append(
            f"{references} REFERENCE image(s) of the active skill follow, from past episodes (not this scene), "
            "then the latest Canvas. Reply with OBSERVED / INTENT and exactly one function call."
        )
    else:
        parts.append("The latest Canvas follows. Reply with OBSERVED / INTENT and exactly one function call.")
    text = "\n".join(parts)
    return call_only(text) if answer == "call" else text


def build_messages(
    view: PilotView,
    image_part: dict[str, Any],
    note: str = "",
    last_intent: str = "",
    encode: Callable[[NDArray[np.uint8]], dict[str, Any]] | None = None,
    answer: str = "reasoned",
) -> list[dict[str, Any]]:
    """The whole request of one turn: system prompt + one user message (text, the inline skill's reference
    images when there are any, then the latest Canvas).

    Args:
        view: What the pilot is given this turn.
        image_part: The Canvas as a content part.
        note: A format note about the previous reply.
        last_intent: The pilot's own previous INTENT line.
        encode: Turns a reference image into a content part; without it ``view.skill_images`` are left out
            (the request then is what a pilot without inline references sees).
        answer: How the model is asked to answer (:data:`ANSWER_FORMATS`).
    """
    refs = view.skill_images if encode is not None else []
    content: list[dict[str, Any]] = [{"type": "text", "text": user_text(view, note, last_intent, len(refs), answer)}]
    for r in refs:
        content += [{"type": "text", "text": f"REFERENCE {r.label}"}, encode(r.image)]
    if refs:
        content.append({"type": "text", "text": "LATEST CANVAS (the current scene):"})
    content.append(image_part)
    return [{"role": "system", "content": system_prompt(view, answer)}, {"role": "user", "content": content}]
