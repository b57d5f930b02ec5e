"""Asking a role for one JSON object, with bounded corrections of malformed answers.

A reply is never executed: its JSON object is parsed and checked; when it cannot be read or
breaks a rule, the exact problems go back to the same context and the role answers again,
at most ``max_corrections`` times. After that the caller gets ``None`` and defers.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from waa.models.client import ChatBackend

_FENCE = re.compile(r"```(?:json)?\s*(.*?)```", re.DOTALL)

#: Checks a decoded object; returns the problems (empty when it is acceptable).
Validator = Callable[[dict[str, Any]], list[str]]


def extract_json(text: str) -> dict[str, Any]:
    """The JSON object in a reply: a fenced block, else the text from the first ``{`` to the last ``}``.

    Raises:
        ValueError: If no JSON object can be read.
    """
    candidates = [m.group(1) for m in _FENCE.finditer(text or "")]
    start, end = (text or "").find("{"), (text or "").rfind("}")
    if start >= 0 and end > start:
        candidates.append(text[start : end + 1])
    last = "the reply holds no JSON object"
    for c in candidates:
        try:
            obj = json.loads(c)
        except ValueError as e:
            last = f"the JSON does not parse: {e}"
            continue
        if isinstance(obj, dict):
            return obj
        last = "the reply's JSON is not an object"
    raise ValueError(last)


@dataclass
class Conversation:
    """One role's context: the messages so far and every reply it gave."""

    backend: ChatBackend
    messages: list[dict[str, Any]] = field(default_factory=list)
    replies: list[str] = field(default_factory=list)
    problems: list[list[str]] = field(default_factory=list)

    def ask(self, content: Any, validate: Validator, max_corrections: int) -> dict[str, Any] | None:
        """Send ``content`` as a user turn and return the first acceptable JSON object, or ``None``.

        Raises:
            EndpointError: When the endpoint fails (callers defer on it).
        """
        self.messages.append({"role": "user", "content": content})
        for attempt in range(max_corrections + 1):
            reply = self.backend.complete(self.messages)
            text = reply.raw_text or reply.text
            self.replies.append(text)
            self.messages.append({"role": "assistant", "content": text})
            try:
                obj = extract_json(text)
                problems = validate(obj)
            except ValueError as e:
                obj, problems = None, [str(e)]
            self.problems.append(problems)
            if not problems:
                return obj
            if attempt == max_corrections:
                return None
            fix = "\n".join(f"- {p}" for p in problems)
            self.messages.append(
                {
                    "role": "user",
                    "content": f"Your answer could not be used:\n{fix}\nAnswer again with one corrected JSON object.",
                }
            )
        return None
