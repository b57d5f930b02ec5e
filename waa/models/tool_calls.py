"""A model's reply as text plus the function calls in it, native or written as text.

Servers with a tool-call parser return ``message.tool_calls``; others (a vLLM/SGLang
server started without one, many fine-tuned Qwen-VL models) write the call into the text
as ``<tool_call>{"name": ..., "arguments": {...}}</tool_call>``. Both are read here into
:class:`ParsedCall`; a call whose JSON does not decode is kept with its raw text and an
``error`` so the harness can refuse it with a precise message.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Any

_TAG = re.compile(r"<tool_call>\s*(.*?)\s*(?:</tool_call>|$)", re.DOTALL)
_NAME = re.compile(r'"name"\s*:\s*"([^"]+)"')


@dataclass
class ParsedCall:
    """One function call found in a reply.

    Attributes:
        name: Function name ('' when none could be read).
        arguments: JSON text or decoded object, as the harness's dispatcher accepts it.
        source: ``native`` (``tool_calls``) or ``text`` (a ``<tool_call>`` block).
        call_id: The endpoint's id for a native call.
        error: Why the call could not be read completely, else ``None``.
    """

    name: str
    arguments: str | dict[str, Any]
    source: str = "native"
    call_id: str | None = None
    error: str | None = None

    def to_record(self) -> dict[str, Any]:
        return {"name": self.name, "arguments": self.arguments, "source": self.source, "error": self.error}


@dataclass
class ModelReply:
    """Text and calls of one completion, with its usage.

    Attributes:
        text: The reply text with any ``<tool_call>`` blocks removed.
        calls: Every call found (native first, else those in the text).
        finish_reason: As reported by the endpoint.
        usage: Numbers of this call (tokens, attempts, latency, cost).
        raw_text: The message content exactly as the endpoint returned it.
    """

    text: str
    calls: list[ParsedCall] = field(default_factory=list)
    finish_reason: str | None = None
    usage: dict[str, float] = field(default_factory=dict)
    raw_text: str = ""


def text_calls(text: str) -> tuple[str, list[ParsedCall]]:
    """``(text without the blocks, calls)`` for ``<tool_call>{json}</tool_call>`` blocks in ``text``."""
    calls = []
    for m in _TAG.finditer(text or ""):
        body = m.group(1).strip()
        calls.append(_decode_block(body))
    rest = _TAG.sub("", text or "").strip()
    return rest, calls


def _decode_block(body: str) -> ParsedCall:
    try:
        obj = json.loads(body)
    except json.JSONDecodeError as e:
        name = _NAME.search(body)
        return ParsedCall(
            name.group(1) if name else "",
            body,
            "text",
            error=f"the <tool_call> block is not valid JSON ({e.msg} at character {e.pos})",
        )
    if not isinstance(obj, dict) or not isinstance(obj.get("name"), str):
        return ParsedCall("", body, "text", error='a <tool_call> block must be {"name": ..., "arguments": {...}}')
    args = obj.get("arguments", obj.get("parameters", {}))
    if args is None:
        args = {}
    if not isinstance(args, dict | str):
        return ParsedCall(obj["name"], json.dumps(args), "text", error="the call's arguments must be a JSON object")
    return ParsedCall(obj["name"].strip(), args, "text")


def native_calls(message: Any) -> list[ParsedCall]:
    """Calls from an SDK ``ChatCompletionMessage`` (``tool_calls`` and the legacy ``function_call``)."""
    out = []
    for tc in getattr(message, "tool_calls", None) or []:
        fn = getattr(tc, "function", None)
        if fn is None:
            continue
        out.append(ParsedCall(str(fn.name or "").strip(), fn.arguments or "", "native", getattr(tc, "id", None)))
    legacy = getattr(message, "function_call", None)
    if not out and legacy is not None:
        out.append(ParsedCall(str(legacy.name or "").strip(), legacy.arguments or "", "native"))
    return out


def parse_message(message: Any) -> tuple[str, list[ParsedCall]]:
    """Text and calls of an SDK message: native calls if any, else ``<tool_call>`` blocks in the text."""
    content = getattr(message, "content", None) or ""
    if not isinstance(content, str):  # some servers answer a list of parts
        content = "".join(p.get("text", "") if isinstance(p, dict) else str(p) for p in content)
    calls = native_calls(message)
    text, in_text = text_calls(content)
    return text, calls or in_text
