"""A turn's recorded main-agent request as training messages: system text, user text and parts, images.

Traces carry ``input`` per turn (issue 10): ``{"messages", "tools_ref", "rendered"}`` with the
system prompt as ``{"$ref": ...}`` into ``episode.json`` ``prompts``, the tools in ``tool_sets``
and images as ``waa-image:<path relative to the folder>``. Older traces (no ``input``) fall back
to what they recorded: the episode's system prompt and tools, the turn's ``prompt`` and Canvas.
Image parts become ``{"type": "image"}`` placeholders, in order, with their files listed beside.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waa.traces.reader import EpisodeTrace
from waa.traces.records import TurnRecord
from waa.train.errors import ExportError

IMAGE_SCHEME = "waa-image:"


@dataclass
class Request:
    """One main-agent request, ready for a chat template.

    Attributes:
        messages: ``[{"role": "system", "content": str}?, {"role": "user", "content": [parts]}]``.
        images: Absolute image paths, one per ``{"type": "image"}`` part, in order.
        tools: The tools offered (OpenAI format).
        source: ``input`` (recorded request) or ``prompt`` (older trace without one).
        rendered: Whether the request was rendered for a non-model pilot rather than sent.
    """

    messages: list[dict[str, Any]]
    images: list[Path] = field(default_factory=list)
    tools: list[dict[str, Any]] = field(default_factory=list)
    source: str = "input"
    rendered: bool = False

    def user_text(self) -> str:
        """The text parts of the user message, joined (what the trace recorded as sent)."""
        user = next(m for m in self.messages if m["role"] == "user")
        content = user["content"]
        if isinstance(content, str):
            return content
        return "\n".join(p["text"] for p in content if p.get("type") == "text")


def _recorded_input(turn: TurnRecord) -> dict[str, Any] | None:
    return getattr(turn, "input", None) or (turn.extra or {}).get("input")


def _text(content: Any, prompts: dict[str, str], where: str) -> Any:
    if isinstance(content, dict) and "$ref" in content:
        ref = content["$ref"]
        if ref not in prompts:
            raise ExportError(f"{where}: prompt reference {ref!r} is not in episode.json 'prompts'")
        return prompts[ref]
    return content


def _parts(content: Any, trace: EpisodeTrace, prompts: dict[str, str], where: str) -> tuple[Any, list[Path]]:
    content = _text(content, prompts, where)
    if isinstance(content, str):
        return content, []
    parts, images = [], []
    for part in content:
        kind = part.get("type")
        if kind == "text":
            parts.append({"type": "text", "text": _text(part.get("text"), prompts, where)})
        elif kind in ("image_url", "image"):
            url = (part.get("image_url") or {}).get("url", "") if kind == "image_url" else part.get("image", "")
            if not url.startswith(IMAGE_SCHEME):
                raise ExportError(f"{where}: image part {url[:60]!r} is not a {IMAGE_SCHEME} reference")
            path = trace.folder / url[len(IMAGE_SCHEME) :]
            if not path.is_file():
                raise ExportError(f"{where}: image {path} is missing")
            parts.append({"type": "image"})
            images.append(path)
        else:
            raise ExportError(f"{where}: unsupported message part type {kind!r}")
    return parts, images


def turn_request(trace: EpisodeTrace, turn: TurnRecord) -> Request:
    """The request of ``turn`` (see the module docstring).

    Raises:
        ExportError: If a reference, an image or the user message is missing.
    """
    where = f"{trace.folder} turn {turn.turn}"
    ep = trace.episode
    recorded = _recorded_input(turn)
    if recorded is None:
        messages: list[dict[str, Any]] = []
        if ep.get("system_prompt"):
            messages.append({"role": "system", "content": ep["system_prompt"]})
        content: list[dict[str, Any]] = [{"type": "text", "text": turn.prompt}]
        images = []
        canvas = trace.canvas_path(turn)
        if canvas is not None:
            if not canvas.is_file():
                raise ExportError(f"{where}: Canvas {canvas} is missing")
            content.append({"type": "image"})
            images.append(canvas)
        messages.append({"role": "user", "content": content})
        return Request(messages, images, list(ep.get("tools") or []), "prompt", True)
    prompts = ep.get("prompts") or {}
    messages, images = [], []
    for m in recorded.get("messages") or []:
        content, found = _parts(m.get("content"), trace, prompts, where)
        messages.append({"role": m["role"], "content": content})
        images += found
    if not any(m["role"] == "user" for m in messages):
        raise ExportError(f"{where}: the recorded input has no user message")
    ref = recorded.get("tools_ref")
    tool_sets = ep.get("tool_sets") or {}
    if ref is not None and ref not in tool_sets:
        raise ExportError(f"{where}: tools reference {ref!r} is not in episode.json 'tool_sets'")
    tools = tool_sets[ref] if ref is not None else list(ep.get("tools") or [])
    return Request(messages, images, tools, "input", bool(recorded.get("rendered")))
