"""A turn's recorded main-agent request as training messages: system text, user text and parts, images.

Traces carry ``input`` per turn (issue 10): ``{"messages", "tools_ref", "rendered"}`` with the
system prompt as ``{"$ref": ...}`` into ``episode.json`` ``prompts``, the tools in ``tool_sets``
and images as ``waa-image:<path relative to the folder>``. Older traces (no ``input``) fall back
to what they recorded: the episode's system prompt and tools, the turn's ``prompt`` and Canvas.
Image parts become ``{"type": "image"}`` placeholders, in order, with their bytes listed beside.

Every image is read through :class:`~waa.traces.recorded.RecordedFolder` (relative, no ``..``, no
link out of the episode folder, bounded) and checked to decode as a PNG, JPEG or WebP image, so
what is copied into a dataset is an image from inside the trace and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from waa.traces.errors import RecordedDataError
from waa.traces.reader import EpisodeTrace
from waa.traces.recorded import RecordedFolder
from waa.traces.records import TURNS_FILE, TurnRecord
from waa.train.errors import ExportError

IMAGE_SCHEME = "waa-image:"


@dataclass(frozen=True)
class RequestImage:
    """One image of a request.

    Attributes:
        name: Its path relative to the episode folder, as the trace names it.
        data: Its bytes, read through the resolver and checked to decode as an image.
    """

    name: str
    data: bytes


@dataclass
class Request:
    """One main-agent request, ready for a chat template.

    Attributes:
        messages: ``[{"role": "system", "content": str}?, {"role": "user", "content": [parts]}]``.
        images: The images, one per ``{"type": "image"}`` part, in order.
        tools: The tools offered (OpenAI format).
        source: ``input`` (recorded request) or ``prompt`` (older trace without one).
        rendered: Whether the request was rendered for a non-model pilot rather than sent.
    """

    messages: list[dict[str, Any]]
    images: list[RequestImage] = field(default_factory=list)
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
        if not isinstance(ref, str) or ref not in prompts:
            raise ExportError(f"{where}: prompt reference {ref!r} is not in episode.json 'prompts'")
        return prompts[ref]
    return content


def _image(folder: RecordedFolder, rel: str, what: str, where: str) -> RequestImage:
    """The image ``rel`` of the episode folder (refused: absolute, ``..``, a link out, too big, not an image)."""
    try:
        return RequestImage(rel, folder.image_bytes(rel, what))
    except RecordedDataError as e:
        raise RecordedDataError(f"{where}: {what}: {e}") from None


def _parts(content: Any, folder: RecordedFolder, prompts: dict[str, str], where: str) -> tuple[Any, list[RequestImage]]:
    content = _text(content, prompts, where)
    if isinstance(content, str):
        return content, []
    if not isinstance(content, list):
        raise ExportError(f"{where}: message content must be text or a list of parts, not {type(content).__name__}")
    parts, images = [], []
    for part in content:
        if not isinstance(part, dict):
            raise ExportError(f"{where}: a message part must be an object, not {type(part).__name__}")
        kind = part.get("type")
        if kind == "text":
            text = _text(part.get("text"), prompts, where)
            if not isinstance(text, str):
                raise ExportError(f"{where}: a text part holds {type(text).__name__}, not text")
            parts.append({"type": "text", "text": text})
        elif kind in ("image_url", "image"):
            holder = part.get("image_url") if kind == "image_url" else {"url": part.get("image", "")}
            url = holder.get("url", "") if isinstance(holder, dict) else holder
            if not isinstance(url, str) or not url.startswith(IMAGE_SCHEME):
                raise ExportError(f"{where}: image part {str(url)[:60]!r} is not a {IMAGE_SCHEME} reference")
            parts.append({"type": "image"})
            images.append(_image(folder, url[len(IMAGE_SCHEME) :], "recorded image", where))
        else:
            raise ExportError(f"{where}: unsupported message part type {kind!r}")
    return parts, images


def turn_request(trace: EpisodeTrace, turn: TurnRecord, folder: RecordedFolder | None = None) -> Request:
    """The request of ``turn`` (see the module docstring).

    Args:
        trace: The episode.
        turn: One of its turns.
        folder: The episode folder's resolver (default: one made for ``trace.folder``).

    Raises:
        ExportError: If a reference or the user message is missing, or a part is malformed.
        RecordedDataError: If an image is missing, leaves the folder, is too big or does not decode.
    """
    folder = folder or RecordedFolder(trace.folder)
    where = f"{folder.name(TURNS_FILE)}: turn {turn.turn}"
    ep = trace.episode
    recorded = _recorded_input(turn)
    if recorded is None:
        messages: list[dict[str, Any]] = []
        if ep.get("system_prompt"):
            messages.append({"role": "system", "content": ep["system_prompt"]})
        content: list[dict[str, Any]] = [{"type": "text", "text": turn.prompt}]
        images = []
        if turn.canvas is not None:
            content.append({"type": "image"})
            images.append(_image(folder, turn.canvas, "Canvas", where))
        messages.append({"role": "user", "content": content})
        return Request(messages, images, list(ep.get("tools") or []), "prompt", True)
    prompts = ep.get("prompts") or {}
    messages, images = [], []
    for m in recorded.get("messages") or []:
        content, found = _parts(m.get("content"), folder, prompts, where)
        messages.append({"role": m["role"], "content": content})
        images += found
        if len(images) > folder.limits.image_refs:
            raise ExportError(f"{where}: more than {folder.limits.image_refs} images in one request; refused")
    if not any(m["role"] == "user" for m in messages):
        raise ExportError(f"{where}: the recorded input has no user message")
    ref = recorded.get("tools_ref")
    tool_sets = ep.get("tool_sets") or {}
    if ref is not None and ref not in tool_sets:
        raise ExportError(f"{where}: tools reference {ref!r} is not in episode.json 'tool_sets'")
    tools = tool_sets[ref] if ref is not None else list(ep.get("tools") or [])
    return Request(messages, images, tools, "input", bool(recorded.get("rendered")))
