"""A local OpenAI-compatible chat-completions server on 127.0.0.1 for offline tests.

Real HTTP, spoken to by the real ``openai`` SDK. A ``responder(request_json)`` decides each
answer (a :class:`Answer`: status, JSON body, headers; or a stall: no answer until the client gives up).
"""

from __future__ import annotations

import base64
import io
import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import numpy as np
from PIL import Image

#: How long a stalled answer waits for the client to give up before it is sent after all (a hang guard: a client
#: that never times out gets the stalled answer, and the test sees it instead of hanging).
STALL_GUARD_S = 60.0


@dataclass
class Answer:
    status: int = 200
    body: dict[str, Any] = field(default_factory=dict)
    headers: dict[str, str] = field(default_factory=dict)
    #: Hold this answer until the client sends its next request (it gave up on this one) or the server closes.
    stall: bool = False
    raw: bytes | None = None  # a body that is not JSON (a proxy's HTML error page), sent as text/html


def completion(
    text: str = "", calls: list[tuple[str, Any]] | None = None, prompt_tokens: int = 100, completion_tokens: int = 10
) -> Answer:
    """A 200 answer with ``text`` and native tool calls ``[(name, arguments JSON text or object)]``."""
    msg: dict[str, Any] = {"role": "assistant", "content": text}
    if calls:
        msg["tool_calls"] = [
            {
                "id": f"call_{i}",
                "type": "function",
                "function": {"name": n, "arguments": a if isinstance(a, str) else json.dumps(a)},
            }
            for i, (n, a) in enumerate(calls)
        ]
    return Answer(
        body={
            "id": "chatcmpl-test",
            "object": "chat.completion",
            "created": int(time.time()),
            "model": "test-model",
            "choices": [{"index": 0, "message": msg, "finish_reason": "tool_calls" if calls else "stop"}],
            "usage": {
                "prompt_tokens": prompt_tokens,
                "completion_tokens": completion_tokens,
                "total_tokens": prompt_tokens + completion_tokens,
            },
        }
    )


def error(status: int, message: str = "test error", headers: dict[str, str] | None = None) -> Answer:
    return Answer(status, {"error": {"message": message, "type": "test"}}, dict(headers or {}))


def images_of(request: dict[str, Any]) -> list[np.ndarray]:
    """Every base64 image in the request's messages, decoded."""
    out = []
    for m in request.get("messages", []):
        content = m.get("content")
        if not isinstance(content, list):
            continue
        for part in content:
            if part.get("type") == "image_url":
                url = part["image_url"]["url"]
                assert url.startswith("data:image/"), url[:40]
                data = base64.b64decode(url.split(",", 1)[1])
                out.append(np.asarray(Image.open(io.BytesIO(data)).convert("RGB")))
    return out


def text_of(request: dict[str, Any]) -> str:
    """All text of the request's messages, joined."""
    parts = []
    for m in request.get("messages", []):
        c = m.get("content")
        if isinstance(c, str):
            parts.append(c)
        elif isinstance(c, list):
            parts += [p.get("text", "") for p in c if p.get("type") == "text"]
    return "\n".join(parts)


class FakeOpenAI:
    """The server; ``base_url`` for the SDK, ``requests`` as received (decoded JSON), ``keys`` the bearer
    token of each request (in the same order)."""

    def __init__(self, responder: Callable[[dict[str, Any]], Answer]) -> None:
        self.responder = responder
        self.requests: list[dict[str, Any]] = []
        self.keys: list[str] = []
        self.errors: list[str] = []
        self._arrived = threading.Condition()  # notified on every request and on close
        self._closed = False
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: Any) -> None:  # keep test output clean
                pass

            def do_POST(self) -> None:
                n = int(self.headers.get("content-length", 0))
                req = json.loads(self.rfile.read(n))
                with outer._arrived:
                    outer.keys.append(self.headers.get("authorization", "").removeprefix("Bearer "))
                    outer.requests.append(req)
                    seen = len(outer.requests)
                    outer._arrived.notify_all()
                try:
                    ans = outer.responder(req)
                except Exception as e:  # a failed check in the responder: answer 400 and remember why
                    outer.errors.append(f"{type(e).__name__}: {e}")
                    ans = error(400, f"responder failed: {e}")
                if ans.stall:
                    with outer._arrived:
                        outer._arrived.wait_for(lambda: len(outer.requests) > seen or outer._closed, STALL_GUARD_S)
                payload = ans.raw if ans.raw is not None else json.dumps(ans.body).encode()
                try:
                    self.send_response(ans.status)
                    self.send_header("content-type", "text/html" if ans.raw is not None else "application/json")
                    self.send_header("content-length", str(len(payload)))
                    for k, v in ans.headers.items():
                        self.send_header(k, v)
                    self.end_headers()
                    self.wfile.write(payload)
                except (BrokenPipeError, ConnectionResetError):  # the client timed out first
                    pass

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self._thread.start()

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self._server.server_address[1]}/v1"

    def close(self) -> None:
        with self._arrived:
            self._closed = True
            self._arrived.notify_all()
        self._server.shutdown()
        self._server.server_close()

    def __enter__(self) -> FakeOpenAI:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def closed_port_url() -> str:
    """A base URL on 127.0.0.1 where nothing listens (bind, read the port, close)."""
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return f"http://127.0.0.1:{port}/v1"
