"""A recorded request as the input of a training sample (paper sec. 3.3, app. F).

Each sample pairs the pre-action Canvas, the task instruction, the control context and the skill
guidance with the executed call, and nothing of the teacher's reasoning. The recorded request is
exactly what the teacher saw, which holds two things a sample must not:

* **earlier turns' model text**: the ``openai`` pilot repeats its previous INTENT line to the model
  (``YOUR PREVIOUS INTENT: ...``, :func:`waa.agents.main_prompt.user_text`). That line is removed; any
  other verbatim piece of an earlier turn's reply (OBSERVED / INTENT / thinking) found in the input
  leaves the example out (:class:`Leak`), since its place in the text is unknown. Messages before the
  turn's own user message (a pilot with history) are left out too.
* **an answer format the target does not follow**: the prompt asks for OBSERVED / INTENT lines
  before the call; when the targets are the call alone, the system prompt's ANSWER FORMAT block, the
  closing request of the user text and the format notes ask for the call alone
  (:func:`call_only_wording`). Wording this module does not know is refused rather than left asking
  for lines the targets never contain.

The wordings below follow ``waa/models/prompts/main.md`` and :mod:`waa.agents.main_prompt`; a
change there shows as a refused export (and a failing test), never as a silent mismatch. A student
served after training must be prompted with the same call-only wording (see the report of this change).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from waa.agents.main_prompt import PREVIOUS_INTENT, call_only
from waa.train.errors import ExportError

_ASKS_REASONING = re.compile(r"\b(OBSERVED|INTENT)\b")
#: A labelled piece of a reply: ``OBSERVED: ...`` / ``INTENT: ...`` up to the next label or line end.
_REPLY_PIECE = re.compile(r"\b(?:OBSERVED|INTENT)\s*:\s*(.+?)(?=\s*\b(?:OBSERVED|INTENT)\s*:|$)", re.MULTILINE)
#: Shorter pieces of an earlier reply are not searched for (they would match ordinary words of the prompt).
LEAK_MIN_CHARS = 24


class Leak(Exception):
    """An earlier turn's reply text is in a sample's input (the example is left out)."""


@dataclass
class SampleInput:
    """The messages of a sample and what was changed from the recorded request.

    Attributes:
        messages: ``[{"role": "system", ...}?, {"role": "user", ...}]``.
        removed_lines: Lines of earlier turns' model text removed (``YOUR PREVIOUS INTENT: ...``).
        dropped_messages: Recorded messages before the turn's own user message that were left out.
        reworded: Whether the answer-format wording was changed to ask for the call alone.
    """

    messages: list[dict[str, Any]]
    removed_lines: list[str] = field(default_factory=list)
    dropped_messages: int = 0
    reworded: bool = False


def reply_pieces(text: str | None) -> list[str]:
    """The labelled pieces (OBSERVED / INTENT contents) and other lines of a reply, long enough to search for."""
    if not text:
        return []
    pieces = [m.group(1).strip() for m in _REPLY_PIECE.finditer(text)]
    rest = _REPLY_PIECE.sub("", text)
    pieces += [line.strip() for line in rest.splitlines()]
    return [p for p in dict.fromkeys(pieces) if len(p) >= LEAK_MIN_CHARS]


def call_only_wording(text: str, where: str) -> tuple[str, bool]:
    """``text`` asking for the call alone, and whether it changed.

    Raises:
        ExportError: When OBSERVED / INTENT is still asked for in a wording this module does not know.
    """
    out = call_only(text)  # the wordings the served call-only pilot is prompted with (waa.agents.main_prompt)
    if _ASKS_REASONING.search(out):
        found = _ASKS_REASONING.search(out)
        start = max(0, found.start() - 60)
        raise ExportError(
            f"{where}: the prompt asks for {found.group(1)} in a wording the export does not know "
            f"(...{out[start : found.end() + 60]!r}...); the targets drop the teacher's text, so the prompt must "
            "not ask for it: export with --keep-reasoning, or update waa.train.sample's wordings"
        )
    return out, out != text


def _texts(content: Any) -> list[str]:
    if isinstance(content, str):
        return [content]
    return [p["text"] for p in content if p.get("type") == "text"]


def _map_text(content: Any, fn: Any) -> Any:
    if isinstance(content, str):
        return fn(content)
    return [{**p, "text": fn(p["text"])} if p.get("type") == "text" else p for p in content]


def sample_input(
    messages: list[dict[str, Any]],
    earlier_replies: list[str],
    keep_reasoning: bool,
    where: str,
    instruction: str = "",
) -> SampleInput:
    """The input messages of a sample from a recorded request (see the module docstring).

    Args:
        messages: The recorded request's messages (images as ``{"type": "image"}`` parts).
        earlier_replies: The text the pilot wrote beside its call on each earlier turn of the episode.
        keep_reasoning: The targets keep the teacher's OBSERVED / INTENT lines, so the prompt keeps asking for them.
        where: Names the example in messages.
        instruction: The episode's task instruction: a reply piece that only repeats it is no leak.

    Raises:
        Leak: An earlier reply's text is still in the input once its known line is removed.
        ExportError: The request has no user message, or asks for OBSERVED / INTENT in an unknown wording.
    """
    users = [i for i, m in enumerate(messages) if m["role"] == "user"]
    if not users:
        raise ExportError(f"{where}: the recorded request has no user message")
    system = next((m for m in messages if m["role"] == "system"), None)
    user = messages[users[-1]]
    kept = ([system] if system is not None else []) + [user]
    out = SampleInput([], dropped_messages=len(messages) - len(kept))
    removed: list[str] = []

    def strip_previous(text: str) -> str:
        lines = text.split("\n")
        removed.extend(line for line in lines if line.lstrip().startswith(PREVIOUS_INTENT))
        return "\n".join(line for line in lines if not line.lstrip().startswith(PREVIOUS_INTENT))

    new_user = {"role": "user", "content": _map_text(user["content"], strip_previous)}
    out.removed_lines = removed
    new_system = dict(system) if system is not None else None
    if not keep_reasoning:
        changed = False

        def reword(text: str) -> str:
            nonlocal changed
            text, c = call_only_wording(text, where)
            changed |= c
            return text

        if new_system is not None:
            new_system["content"] = _map_text(new_system["content"], reword)
        new_user["content"] = _map_text(new_user["content"], reword)
        out.reworded = changed
    out.messages = ([new_system] if new_system is not None else []) + [new_user]
    text = "\n".join(t for m in out.messages for t in _texts(m["content"]))
    for reply in earlier_replies:
        for piece in reply_pieces(reply):
            if piece in text and piece not in instruction:
                raise Leak(f"{where}: the input holds an earlier turn's reply text ({piece[:60]!r})")
    return out
