"""Page messages: every shape a page may send is checked; anything else is a MessageError with the reason."""

from __future__ import annotations

import json

import pytest

from waa.gui.messages import MAX_DEPTH, MAX_MESSAGE_BYTES, MessageError, parse


def text(msg: object) -> dict:
    """The ASGI receive event of a text frame holding ``msg`` as JSON."""
    return {"type": "websocket.receive", "text": json.dumps(msg)}


def test_the_pages_own_messages_are_taken_with_defaults_filled_in():
    """A call, a drag preview and a start as the page sends them come back checked, with defaults."""
    r = parse(text({"type": "call", "name": "open_gripper", "arguments": {}}))
    assert (r.kind, r.id, r.args) == ("call", None, {"name": "open_gripper", "arguments": {}, "text": None})
    r = parse(text({"type": "preview_drag", "id": 3, "start": [1, 2.5], "end": [4, 5]}))
    assert r.id == 3 and r.args == {"start": [1.0, 2.5], "end": [4.0, 5.0], "axis": "auto", "from_tcp": True}
    r = parse(text({"type": "start", "pilot": "scripted", "task": None, "init": None, "future_field": 1}))
    assert r.args == {"pilot": "scripted", "task": None, "init": None, "options": None}


@pytest.mark.parametrize(
    ("event", "reason"),
    [
        ({"type": "websocket.receive", "text": "nope"}, "not JSON"),
        ({"type": "websocket.receive", "text": "[1, 2]"}, "must be a JSON object"),
        ({"type": "websocket.receive", "text": "NaN"}, "not a finite number"),
        ({"type": "websocket.receive", "text": '{"type": "stop", "x": 1e999}'}, "not finite"),
        ({"type": "websocket.receive", "text": "[" * 100_000}, "nested more than"),
        ({"type": "websocket.receive", "text": '{"x": ' * (MAX_DEPTH + 1) + "1" + "}" * (MAX_DEPTH + 1)}, "nested"),
        ({"type": "websocket.receive", "text": "9" * 5000}, "not JSON"),
        ({"type": "websocket.receive", "bytes": b"\x00\x01"}, "binary message"),
        ({"type": "websocket.receive", "text": " " * (MAX_MESSAGE_BYTES + 1)}, "over the limit of 1048576 bytes"),
        ({"type": "websocket.receive", "text": "é" * (MAX_MESSAGE_BYTES // 2 + 1)}, "over the limit"),
    ],
)
def test_malformed_messages_are_refused_with_the_reason(event, reason):
    """Non-JSON, non-object, non-finite, too deep, binary and oversized messages raise MessageError."""
    with pytest.raises(MessageError, match=reason):
        parse(event)


@pytest.mark.parametrize(
    ("msg", "reason"),
    [
        ({"type": "zap"}, "unknown message type 'zap'"),
        ({"type": 5}, "unknown message type 5"),
        ({}, "unknown message type None"),
        ({"type": "call"}, "a call message needs 'name'"),
        ({"type": "call", "name": 5}, "name must be a string"),
        ({"type": "call", "name": ""}, "name must not be empty"),
        ({"type": "call", "name": "x" * 101}, "at most 100"),
        ({"type": "call", "name": "open_gripper", "arguments": [1]}, "arguments must be a JSON object"),
        ({"type": "preview_drag", "start": [1], "end": [1, 2]}, r"start must be a pixel \[x, y\]"),
        ({"type": "preview_drag", "start": [1, "a"], "end": [1, 2]}, r"start\[1\] must be a number"),
        ({"type": "preview_drag", "start": [1, True], "end": [1, 2]}, r"start\[1\] must be a number"),
        ({"type": "preview_drag", "start": [1, 1e9], "end": [1, 2]}, r"start\[1\] must be in"),
        ({"type": "preview_drag", "start": [1, 2], "end": [1, 2], "axis": "up"}, "axis must be one of"),
        ({"type": "preview_drag", "start": [1, 2], "end": [1, 2], "from_tcp": "yes"}, "from_tcp must be true or false"),
        ({"type": "control", "action": "explode"}, "action must be one of pause"),
        ({"type": "start", "init": -1}, r"init must be in 0..1000000"),
        ({"type": "start", "init": 1.5}, "init must be an integer"),
        ({"type": "start", "init": True}, "init must be an integer"),
        ({"type": "branch", "path": "a", "turn": 0}, "turn must be in 1..1000000000"),
        ({"type": "branch", "path": "a", "turn": 10**30}, "turn must be in"),
        ({"type": "frame_ack", "seq": -1, "t_client": 0}, "seq must be in"),
        ({"type": "stop", "id": {"a": 1}}, "id must be a string or integer"),
    ],
)
def test_unknown_types_and_ill_typed_or_out_of_range_fields_are_refused(msg, reason):
    """Each field is checked for type and range before anything acts on it."""
    with pytest.raises(MessageError, match=reason):
        parse(text(msg))


def test_a_refusal_names_the_request_and_id_it_could_read_and_quotes_values_short():
    """The error carries the message's type and id (so the page can match it); a long value is shortened."""
    with pytest.raises(MessageError, match="action must be one of") as e:
        parse(text({"type": "control", "id": "a7", "action": "explode"}))
    assert (e.value.kind, e.value.id) == ("control", "a7")
    with pytest.raises(MessageError, match=r"unknown message type 'yyy.*\.\.\.:") as e:
        parse(text({"type": "y" * 10_000}))
    assert len(str(e.value)) < 300
