"""Turning a model's tool call into a name and an arguments dict: JSON only, never code.

Models send arguments as a JSON string (OpenAI format) or as an already-decoded object.
Anything else — Python literals, ``NaN``/``Infinity`` tokens, a non-object — is refused with a
message saying what was wrong, so the pilot can resend.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from waa.models.errors import ToolCallParseError


def _reject_constant(token: str) -> Any:
    raise ToolCallParseError(f"arguments contain the non-finite number {token}; send finite numbers")


def parse_arguments(raw: str | bytes | Mapping[str, Any] | None) -> dict[str, Any]:
    """Decode the arguments of one call.

    Args:
        raw: A JSON text of an object, an already-decoded mapping, or ``None``/empty for no arguments.

    Raises:
        ToolCallParseError: If the text is not JSON, not an object, or holds non-finite numbers.
    """
    if raw is None:
        return {}
    if isinstance(raw, Mapping):
        return dict(raw)
    if isinstance(raw, bytes):
        raw = raw.decode("utf-8", errors="replace")
    if not isinstance(raw, str):
        raise ToolCallParseError(f"arguments must be a JSON object, got {type(raw).__name__}")
    text = raw.strip()
    if not text:
        return {}
    try:
        value = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as e:
        snippet = text if len(text) <= 80 else text[:77] + "..."
        raise ToolCallParseError(
            f"arguments are not valid JSON ({e.msg} at character {e.pos}): {snippet!r}; "
            'send a JSON object such as {"action_id": "action_4"}'
        ) from None
    if not isinstance(value, dict):
        raise ToolCallParseError(f"arguments must be a JSON object of named arguments, got {type(value).__name__}")
    return value


def parse_tool_call(call: Mapping[str, Any]) -> tuple[str, dict[str, Any]]:
    """Name and arguments of an OpenAI-style call ``{"name", "arguments"}`` (or ``{"function": {...}}``).

    Raises:
        ToolCallParseError: If the name is missing or the arguments do not decode.
    """
    fn = call.get("function", call)
    if not isinstance(fn, Mapping):
        raise ToolCallParseError("tool call has no function object")
    name = fn.get("name")
    if not isinstance(name, str) or not name.strip():
        raise ToolCallParseError("tool call has no function name")
    return name.strip(), parse_arguments(fn.get("arguments"))
