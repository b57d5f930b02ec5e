"""The served GUI under abuse: 1,000 bad WebSocket messages in a row, then the controller still pilots.

A plain WebSocket client against the real uvicorn server, with a person's episode of robosuite/lift
waiting for its first call. Every bad message gets an ``error`` frame; nothing bad acts; the server
logs no traceback.
"""

from __future__ import annotations

import itertools
import json
import logging
import urllib.error
import urllib.request

import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from waa.gui.auth import new_token
from waa.gui.messages import MAX_MESSAGE_BYTES, TRANSPORT_MAX_BYTES
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession
from waa.traces.reader import EpisodeTrace

#: Bad messages: (payload, sent as text). Malformed, oversized, unknown, ill-typed, out of range, refused.
BAD: list[tuple[str | bytes, bool]] = [
    ("nope", True),
    ("", True),
    ("[1, 2]", True),
    ("42", True),
    ('"call"', True),
    ("null", True),
    ("{", True),
    ("NaN", True),
    ('{"type": "call", "name": "open_gripper", "arguments": {"x": 1e999}}', True),
    ("[" * 50_000, True),
    (b"\x00\x01binary", False),
    (json.dumps({"type": "call", "name": "open_gripper"}).encode(), False),  # a call, but binary
    (" " * (MAX_MESSAGE_BYTES + 1), True),
    ('{"type": "zap"}', True),
    ('{"no_type": 1}', True),
    ('{"type": "call"}', True),
    ('{"type": "call", "name": 5}', True),
    ('{"type": "call", "name": "open_gripper", "arguments": [1, 2]}', True),
    ('{"type": "call", "name": "open_gripper", "text": 7}', True),
    ('{"type": "preview_drag", "start": [1], "end": [2, 3]}', True),
    ('{"type": "preview_drag", "start": [1, 2], "end": [2, 3], "axis": "sideways"}', True),
    ('{"type": "control", "action": "explode"}', True),
    ('{"type": "control", "action": "pause"}', True),  # well-formed, but no agent pilots: refused
    ('{"type": "start", "init": -3}', True),
    ('{"type": "start", "task": "nope/7"}', True),  # refused before the live episode is stopped
    ('{"type": "start", "pilot": "nobody"}', True),
    ('{"type": "branch", "path": "../../etc", "turn": 1}', True),
    ('{"type": "branch", "path": "/etc/passwd", "turn": 1}', True),
    ('{"type": "branch", "path": "x", "turn": 0}', True),
    ('{"type": "frame_ack", "seq": "one", "t_client": 0}', True),
    ('{"type": "take_control", "id": [1]}', True),
]


class Collect(logging.Handler):
    """Every log record of the server (uvicorn's loggers, which do not propagate, and the root's), with its
    traceback if any; the test's own WebSocket client (``websockets.client``) is not the server."""

    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        if not record.name.startswith("websockets.client"):
            self.records.append(record)

    def tracebacks(self) -> list[str]:
        return [f"{r.name}: {r.getMessage()}" for r in self.records if r.exc_info or r.exc_text or r.stack_info]


@pytest.fixture
def server_log():
    """The server's log records while the test runs."""
    h = Collect()
    loggers = [logging.getLogger(n) for n in ("uvicorn", "")]
    for lg in loggers:
        lg.addHandler(h)
    yield h
    for lg in loggers:
        lg.removeHandler(h)


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """A GUI session on robosuite/lift with a person's episode started (it waits for turn 1's call)."""
    out = tmp_path_factory.mktemp("gui_abuse")
    session = GuiSession(GuiConfig(task="robosuite/lift", init=0, out_root=str(out), runs_root=str(out)))
    server = GuiServer(session, new_token()).start()
    session.start("human")
    yield server
    session.stop()
    server.stop()


def open_ws(server: GuiServer) -> ClientConnection:
    url = server.base_url.replace("http", "ws") + f"/ws?token={server.token}"
    return connect(url, origin=server.base_url, open_timeout=30, max_size=None)


def next_json(ws: ClientConnection, types: set[str], timeout: float = 120.0) -> dict:
    """The next JSON message of one of ``types`` (Canvas frames and other broadcasts are passed over)."""
    while True:
        m = ws.recv(timeout=timeout)
        if isinstance(m, str) and (d := json.loads(m))["type"] in types:
            return d


def wait_awaiting(ws: ClientConnection, turn: int) -> dict:
    """The view of ``turn`` once it waits for the person's call."""
    while True:
        v = next_json(ws, {"view"})
        if v["turn"] == turn and v["awaiting"]:
            return v


def test_a_thousand_bad_messages_leave_the_controller_in_control_and_piloting(served, server_log, capfd):
    """1,000 malformed, oversized, unknown, ill-typed and out-of-range messages each get an error frame from
    both pages; then the controller's call is carried out as turn 1, it still controls, and no traceback is logged."""
    controller, watcher = open_ws(served), open_ws(served)
    with controller, watcher:
        assert next_json(controller, {"hello"})["role"] == "control"
        assert next_json(watcher, {"hello"})["role"] == "watch"
        wait_awaiting(controller, 1)
        errors = []
        for payload, as_text in itertools.islice(itertools.cycle(BAD), 1000):
            controller.send(payload, text=as_text)
            errors.append(next_json(controller, {"error", "sent", "role", "preview", "latency", "branched"}))
        assert [e["type"] for e in errors] == ["error"] * 1000, {e["type"] for e in errors}
        assert all(isinstance(e["message"], str) and e["message"] and "\n" not in e["message"] for e in errors)
        by_payload = {p: e["message"] for (p, _), e in zip(BAD, errors, strict=False)}
        assert "over the limit of 1048576 bytes" in by_payload[" " * (MAX_MESSAGE_BYTES + 1)]
        assert "binary message" in by_payload[b"\x00\x01binary"]
        assert "unknown task 'nope/7'" in by_payload['{"type": "start", "task": "nope/7"}']
        assert "'..' is refused" in by_payload['{"type": "branch", "path": "../../etc", "turn": 1}']
        for payload, as_text in BAD:  # the watching page's bad messages are answered the same way
            watcher.send(payload, text=as_text)
            assert next_json(watcher, {"error", "sent", "role"})["type"] == "error"

        assert served.session.running and served.session.state()["awaiting"], "no bad message ended or took the turn"
        controller.send(json.dumps({"type": "call", "name": "open_gripper", "arguments": {}}))
        assert next_json(controller, {"sent", "error"}) == {"type": "sent", "name": "open_gripper"}
        turn = next_json(controller, {"turn"})
        assert (turn["turn"], turn["tool"], turn["ok"]) == (1, "open_gripper", True)
        wait_awaiting(controller, 2)
        controller.send(json.dumps({"type": "take_control"}))
        assert next_json(controller, {"role"})["role"] == "control"
        watcher.send(json.dumps({"type": "call", "name": "close_gripper"}))
        assert "only watches" in next_json(watcher, {"error"})["message"]

    trace = EpisodeTrace.open(served.session.out)
    assert [t.call["name"] for t in trace.turns] == ["open_gripper"], "only the valid call became a turn"
    assert server_log.tracebacks() == []
    assert "Traceback" not in capfd.readouterr().err


def test_protocol_violations_close_only_that_connection_in_one_log_line(served, server_log, capfd):
    """A text frame that is not UTF-8 (1007) or a message over the transport's 16 MiB (1009) closes that page's
    connection, as the WebSocket protocol requires, with at most one log line and no traceback; the controller
    still controls."""
    with open_ws(served) as controller:
        next_json(controller, {"hello"})
        # the oversized one may be reset while the client is still sending, before it reads the close frame
        closed = ((b"\xff\xfe{}", "1007"), (b"x" * (TRANSPORT_MAX_BYTES + 1), "1009|no close frame"))
        for payload, code in closed:
            with open_ws(served) as rogue:
                assert next_json(rogue, {"hello"})["role"] == "watch"
                with pytest.raises(ConnectionClosed, match=code):  # the server may close mid-send
                    rogue.send(payload, text=True)
                    while True:
                        rogue.recv(timeout=60)
        controller.send(json.dumps({"type": "take_control"}))
        assert next_json(controller, {"role"})["role"] == "control"
    assert server_log.tracebacks() == []
    assert [r.getMessage() for r in server_log.records if r.levelno >= logging.WARNING] == [
        "a page sent a text message that is not UTF-8: its connection was closed (1007)"
    ]
    assert "Traceback" not in capfd.readouterr().err


def _get(url: str) -> tuple[int, dict]:
    try:
        with urllib.request.urlopen(url, timeout=30) as r:
            return r.status, {}
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


@pytest.mark.parametrize(
    ("query", "status", "reason"),
    [
        ("/api/episode?path=../../etc", 400, "'..' is refused"),
        ("/api/episode?path=/etc", 400, "absolute path is refused"),
        ("/api/episode?path=nowhere", 404, "holds no recorded episode"),
        ("/api/episode", 422, "query.path: Field required"),
        ("/api/episode/canvas?path=nowhere&turn=one", 422, "query.turn: Input should be a valid integer"),
        ("/api/episode/canvas?path=..%2f..%2fetc&turn=1", 400, "'..' is refused"),
        ("/api/episode/canvas?path=%00&turn=1", 400, "NUL"),
    ],
)
def test_the_api_answers_bad_queries_with_a_one_line_json_error(served, server_log, query, status, reason):
    """Paths out of the runs folder, missing episodes and malformed queries get a 4xx and {"error": one line}."""
    got, body = _get(f"{served.base_url}{query}{'&' if '?' in query else '?'}token={served.token}")
    assert got == status and reason in body["error"] and "\n" not in body["error"], body
    assert server_log.tracebacks() == []
