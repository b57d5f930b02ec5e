"""The record of every model call: exactly what was sent and what came back.

A :class:`Transcript` collects :class:`ModelCall` records. The episode loop opens one per
turn (``with transcript.recording() as t:``); every :class:`~waa.models.client.ChatBackend`
used meanwhile — the main agent, the Imagination Agent, VLM grounding, the Skill Agent —
appends its calls to it, whoever made them, so a sub-agent needs no plumbing to be traced.

Records are JSON-able as they stand, with two kinds of reference that keep a trace small
and still exact:

* images: a ``data:`` URL part is stored as ``waa-image:images/<sha256>.<ext>``; the bytes
  travel in :attr:`ModelCall.images` until the trace writer saves them under that name;
* the ``tools`` list is stored once per episode, referenced by ``tools_ref``.

:func:`rebuild_messages` puts the images back, byte for byte.
"""

from __future__ import annotations

import base64
import contextlib
import contextvars
import copy
import hashlib
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

IMAGE_SCHEME = "waa-image:"
IMAGES_DIR = "images"
_EXT = {"image/png": "png", "image/jpeg": "jpg", "image/webp": "webp"}
_MIME = {v: k for k, v in _EXT.items()}

_ACTIVE: contextvars.ContextVar[Transcript | None] = contextvars.ContextVar("waa_transcript", default=None)


def content_ref(obj: Any) -> str:
    """A short stable reference of a JSON-able object (its canonical JSON's sha256)."""
    text = obj if isinstance(obj, str) else json.dumps(obj, sort_keys=True, ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _image_parts(messages: list[dict[str, Any]], scheme: str) -> Iterator[tuple[dict[str, Any], str]]:
    """``(part, url)`` of every image part whose URL starts with ``scheme``."""
    for m in messages:
        content = m.get("content")
        for part in content if isinstance(content, list) else []:
            url = part.get("image_url", {}).get("url", "") if isinstance(part, dict) else ""
            if url.startswith(scheme):
                yield part, url


def split_images(messages: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], dict[str, bytes]]:
    """``messages`` with every ``data:`` image replaced by a ``waa-image:`` reference, and the bytes by reference."""
    out, images = copy.deepcopy(messages), {}
    for part, url in _image_parts(out, "data:"):
        header, _, b64 = url.partition(",")
        mime = header[5:].split(";", 1)[0]
        data = base64.b64decode(b64)
        name = f"{IMAGES_DIR}/{hashlib.sha256(data).hexdigest()[:24]}.{_EXT.get(mime, 'bin')}"
        images[name] = data
        part["image_url"] = {**part["image_url"], "url": IMAGE_SCHEME + name}
    return out, images


def rebuild_messages(messages: list[dict[str, Any]], read: Callable[[str], bytes]) -> list[dict[str, Any]]:
    """``messages`` with every ``waa-image:`` reference replaced by the ``data:`` URL that was sent.

    Args:
        messages: Recorded messages (with image references).
        read: The bytes of a reference's path (relative to its episode folder); a trace reader passes
            its folder's resolver, which refuses paths that leave the folder.
    """
    out = copy.deepcopy(messages)
    for part, url in _image_parts(out, IMAGE_SCHEME):
        rel = url[len(IMAGE_SCHEME) :]
        data = read(rel)
        mime = _MIME.get(rel.rsplit(".", 1)[-1], "application/octet-stream")
        part["image_url"] = {**part["image_url"], "url": f"data:{mime};base64,{base64.b64encode(data).decode()}"}
    return out


def image_refs(messages: list[dict[str, Any]]) -> list[str]:
    """The relative paths of the images referenced in ``messages``, in order."""
    return [url[len(IMAGE_SCHEME) :] for _, url in _image_parts(messages, IMAGE_SCHEME)]


@dataclass
class ModelCall:
    """One chat completion as sent and answered.

    Attributes:
        role: Who made it: ``main``, ``imagination``, ``grounding``, ``skill_evidence``, ...
        model: Model name; ``base_url``: endpoint (no key).
        messages: The messages exactly as sent, images as ``waa-image:`` references.
        tools: The ``tools`` list sent (replaced by ``tools_ref`` in a trace).
        params: The other request fields (``tool_choice``, ``temperature``, ``max_tokens``).
        reply: ``text`` (as the model wrote it), ``calls`` (as parsed), ``finish_reason``.
        usage: Tokens, attempts, latency, cost.
        error: Why no usable reply came back (the call still counts), else ``None``.
        images: Image bytes by reference (not part of the record; the writer stores them).
    """

    role: str
    model: str
    base_url: str | None
    messages: list[dict[str, Any]]
    tools: list[dict[str, Any]] | None = None
    params: dict[str, Any] = field(default_factory=dict)
    reply: dict[str, Any] | None = None
    usage: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    images: dict[str, bytes] = field(default_factory=dict, repr=False)

    @classmethod
    def sent(cls, role: str, model: str, base_url: str | None, request: dict[str, Any]) -> ModelCall:
        """The record of ``request`` (the keyword arguments given to ``chat.completions.create``)."""
        messages, images = split_images(request["messages"])
        params = {k: v for k, v in request.items() if k not in ("messages", "tools", "model")}
        return cls(role, model, base_url, messages, request.get("tools"), params, images=images)

    def to_record(self, tools_ref: Callable[[list[dict[str, Any]]], str] | None = None) -> dict[str, Any]:
        """JSON-able record; ``tools_ref`` (if given) turns the tools list into a reference."""
        out: dict[str, Any] = {
            "role": self.role,
            "model": self.model,
            "base_url": self.base_url,
            "messages": self.messages,
            "params": self.params,
            "reply": self.reply,
            "usage": self.usage,
            "error": self.error,
        }
        if self.tools is not None:
            if tools_ref is not None:
                out["tools_ref"] = tools_ref(self.tools)
            else:
                out["tools"] = self.tools
        return out


def numeric_counters(usage: dict[str, Any]) -> dict[str, float]:
    """The numeric entries of a usage dict (booleans and text left out)."""
    return {k: v for k, v in usage.items() if isinstance(v, int | float) and not isinstance(v, bool)}


class Transcript:
    """The model calls of one span (a turn), in the order they were made."""

    def __init__(self) -> None:
        self.calls: list[ModelCall] = []

    def add(self, call: ModelCall) -> None:
        self.calls.append(call)

    def usage_by_role(self) -> dict[str, dict[str, float]]:
        """Summed numeric usage per role."""
        out: dict[str, dict[str, float]] = {}
        for c in self.calls:
            acc = out.setdefault(c.role, {})
            for k, v in c.usage.items():
                if isinstance(v, int | float) and not isinstance(v, bool):
                    acc[k] = acc.get(k, 0) + v
        return out

    @contextlib.contextmanager
    def recording(self) -> Iterator[Transcript]:
        """Make this the transcript every backend appends to, for the ``with`` block."""
        token = _ACTIVE.set(self)
        try:
            yield self
        finally:
            _ACTIVE.reset(token)


def active() -> Transcript | None:
    """The transcript being recorded into, if any."""
    return _ACTIVE.get()
