"""What a page may send over its WebSocket, checked before anything acts on it.

Every message is one JSON object in a text frame, at most :data:`MAX_MESSAGE_BYTES` (1 MiB) of
UTF-8, nested at most :data:`MAX_DEPTH` deep, with finite numbers only. Its ``type`` names one of
:data:`SCHEMAS`; each field is checked for its type and range (unknown extra fields are ignored, so
an older server accepts a newer page). Anything else — non-JSON text, JSON that is not an object,
a binary frame, an oversized message, an unknown type, a field of the wrong type or out of range —
raises :class:`MessageError`, which the server answers with an ``error`` frame while the connection
(and the control it holds) stays as it was.

A message over the transport's own limit (:data:`TRANSPORT_MAX_BYTES`, 16 MiB) cannot be buffered:
the WebSocket layer closes that connection with code 1009 before the page's message reaches us.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from waa.gui.errors import GuiError

#: The largest message a page may send (the page's own are under 1 KiB; tool arguments stay small).
MAX_MESSAGE_BYTES = 1 << 20
#: Beyond this the transport closes the connection (1009) instead of handing us the message.
TRANSPORT_MAX_BYTES = 16 << 20
#: Deepest nesting of objects and lists in one message.
MAX_DEPTH = 32
#: Longest value echoed back in an error (a hostile field is quoted, never returned whole).
_QUOTE = 60


class MessageError(GuiError):
    """A page's message that cannot be taken: the reason is sent back in an ``error`` frame.

    Attributes:
        kind: The message's ``type`` when it could be read (``None`` otherwise).
        id: The message's ``id`` when it could be read, so the page can match the answer.
    """

    def __init__(self, reason: str, kind: str | None = None, id: str | int | None = None) -> None:
        super().__init__(reason)
        self.kind, self.id = kind, id


@dataclass(frozen=True)
class Request:
    """One checked message from a page.

    Attributes:
        kind: Its ``type``.
        id: Its ``id`` (a string or integer the page uses to match answers), or ``None``.
        args: Its fields, checked and with defaults filled in (see :data:`SCHEMAS`).
    """

    kind: str
    id: str | int | None
    args: dict[str, Any]


def quote(value: Any) -> str:
    """``repr(value)``, shortened: what an error says about a value the page sent."""
    r = repr(value)
    return r if len(r) <= _QUOTE else r[: _QUOTE - 3] + "..."


# ---------------------------------------------------------------------- field checks
Check = Callable[[str, Any], Any]
_MISSING = object()


def text(max_len: int = 200, choices: tuple[str, ...] | None = None, empty: bool = False) -> Check:
    """A string of at most ``max_len`` characters (one of ``choices`` when given)."""

    def check(name: str, v: Any) -> str:
        if not isinstance(v, str):
            raise ValueError(f"{name} must be a string, got {quote(v)}")
        if not v and not empty:
            raise ValueError(f"{name} must not be empty")
        if len(v) > max_len:
            raise ValueError(f"{name} is {len(v)} characters long; at most {max_len}")
        if choices is not None and v not in choices:
            raise ValueError(f"{name} must be one of {', '.join(choices)}, got {quote(v)}")
        return v

    return check


def integer(lo: int, hi: int) -> Check:
    """An integer in ``[lo, hi]`` (``true`` / ``false`` are not integers here)."""

    def check(name: str, v: Any) -> int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError(f"{name} must be an integer, got {quote(v)}")
        if not lo <= v <= hi:
            raise ValueError(f"{name} must be in {lo}..{hi}, got {quote(v)}")
        return v

    return check


def number(lo: float, hi: float) -> Check:
    """A number in ``[lo, hi]``."""

    def check(name: str, v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ValueError(f"{name} must be a number, got {quote(v)}")
        if not lo <= v <= hi:
            raise ValueError(f"{name} must be in {lo:g}..{hi:g}, got {quote(v)}")
        return float(v)

    return check


def pixel(name: str, v: Any) -> list[float]:
    """A Canvas pixel ``[x, y]``: two numbers (off-Canvas pixels are the drag conversion's to refuse)."""
    if not isinstance(v, list) or len(v) != 2:
        raise ValueError(f"{name} must be a pixel [x, y], got {quote(v)}")
    return [number(-1e6, 1e6)(f"{name}[{i}]", x) for i, x in enumerate(v)]


def boolean(name: str, v: Any) -> bool:
    """``true`` or ``false``."""
    if not isinstance(v, bool):
        raise ValueError(f"{name} must be true or false, got {quote(v)}")
    return v


def obj(name: str, v: Any) -> dict[str, Any]:
    """A JSON object (its contents are checked by whoever takes it: a tool, a pilot's options)."""
    if not isinstance(v, dict):
        raise ValueError(f"{name} must be a JSON object, got {quote(v)}")
    return v


def optional(check: Check) -> Check:
    """``check``, or ``null``."""

    def opt(name: str, v: Any) -> Any:
        return None if v is None else check(name, v)

    return opt


@dataclass(frozen=True)
class Field:
    """One field of a message: its check and its default (:data:`_MISSING`: required)."""

    check: Check
    default: Any = _MISSING


#: Every message type a page may send, with its fields.
SCHEMAS: dict[str, dict[str, Field]] = {
    # a tool call for the waiting turn; the tool itself checks the arguments' contents
    "call": {
        "name": Field(text(100)),
        "arguments": Field(optional(obj), None),
        "text": Field(optional(text(20_000, empty=True)), None),
    },
    "preview_drag": {
        "start": Field(pixel),
        "end": Field(pixel),
        "axis": Field(text(20, ("auto", "horizontal", "vertical", "diagonal")), "auto"),
        "from_tcp": Field(boolean, True),
    },
    "control": {"action": Field(text(20, ("pause", "resume", "take_over", "hand_back")))},
    "start": {
        "pilot": Field(optional(text(100)), None),
        "task": Field(optional(text(200)), None),
        "init": Field(optional(integer(0, 1_000_000)), None),
        "options": Field(optional(obj), None),
    },
    "stop": {},
    "branch": {
        "path": Field(text(4096)),
        "turn": Field(integer(1, 1_000_000_000)),
        "pilot": Field(optional(text(100)), None),
    },
    "take_control": {},
    "frame_ack": {"seq": Field(integer(0, 2**32 - 1)), "t_client": Field(number(0.0, 1e15))},
}


# ---------------------------------------------------------------------- decoding
def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")


def _check_tree(value: Any) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH` and non-finite numbers (``1e400`` decodes to ``inf``)."""
    stack = [(value, 1)]
    while stack:
        v, depth = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            raise MessageError(f"the message holds a number that is not finite ({v})")
        if isinstance(v, dict | list):
            if depth > MAX_DEPTH:
                raise MessageError(f"the message is nested more than {MAX_DEPTH} deep")
            stack.extend((x, depth + 1) for x in (v.values() if isinstance(v, dict) else v))


def decode(event: Mapping[str, Any]) -> dict[str, Any]:
    """The JSON object carried by one ASGI ``websocket.receive`` event.

    Raises:
        MessageError: For a binary frame, an oversized message, text that is not JSON, or JSON
            that is not an object.
    """
    data = event.get("text")
    if data is None:
        size = len(event.get("bytes") or b"")
        raise MessageError(f"a binary message ({size} bytes) was sent; the server takes JSON text messages only")
    # a character is 1..4 bytes of UTF-8: only a long-enough string needs encoding to be measured
    if len(data) > MAX_MESSAGE_BYTES // 4 and len(data.encode("utf-8", "surrogatepass")) > MAX_MESSAGE_BYTES:
        raise MessageError(f"the message is over the limit of {MAX_MESSAGE_BYTES} bytes; it was not read")
    try:
        msg = json.loads(data, parse_constant=_reject_constant)
    except RecursionError:
        raise MessageError(f"the message is nested more than {MAX_DEPTH} deep") from None
    except ValueError as e:  # JSONDecodeError, a non-finite constant, an integer of too many digits
        raise MessageError(f"the message is not JSON: {e}") from None
    if not isinstance(msg, dict):
        raise MessageError(f'a message must be a JSON object {{"type": ...}}, got {type(msg).__name__}')
    _check_tree(msg)
    return msg


def parse(event: Mapping[str, Any]) -> Request:
    """One checked :class:`Request` from an ASGI ``websocket.receive`` event.

    Raises:
        MessageError: With the reason (and the message's ``type`` / ``id`` when they could be read).
    """
    msg = decode(event)
    mid = msg.get("id")
    if mid is not None and (isinstance(mid, bool) or not isinstance(mid, str | int) or len(str(mid)) > 100):
        raise MessageError(f"id must be a string or integer (at most 100 characters), got {quote(mid)}")
    kind = msg.get("type")
    if not isinstance(kind, str) or kind not in SCHEMAS:
        known = ", ".join(SCHEMAS)
        raise MessageError(f"unknown message type {quote(kind)}: one of {known}", None, mid)
    args = {}
    for name, f in SCHEMAS[kind].items():
        v = msg.get(name, _MISSING)
        if v is _MISSING:
            if f.default is _MISSING:
                raise MessageError(f"a {kind} message needs {name!r}", kind, mid)
            args[name] = f.default
            continue
        try:
            args[name] = f.check(name, v)
        except ValueError as e:
            raise MessageError(f"{kind}: {e}", kind, mid) from None
    return Request(kind, mid, args)
