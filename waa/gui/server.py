"""The FastAPI app: the page, a small JSON API and one WebSocket per page.

WebSocket messages from a page (JSON objects, checked by :mod:`waa.gui.messages`): ``call`` (a tool
call for the waiting turn), ``preview_drag``, ``control`` (pause / resume / take_over / hand_back),
``start``, ``stop``, ``branch``, ``take_control`` and ``frame_ack``. Only the controlling page may send
the ones that act; a watching page's attempt is answered with an ``error``. So is any message that
cannot be taken (not JSON, not an object, binary, over 1 MiB, an unknown type, a field of the wrong
type or out of range): the connection and who controls stay as they were. To a page: ``hello``,
``view`` (JSON) followed by the Canvas (binary: seq + image), ``turn``, ``preview``,
``episode_start`` / ``episode_end``, ``role``, ``error``.

The JSON API serves recorded episodes from the runs folder only (:mod:`waa.gui.recorded`); a refusal
is ``{"error": reason}`` with a 4xx status, a malformed query as well.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
from importlib import resources
from typing import Any

from fastapi import FastAPI, Query, Request, WebSocket, WebSocketDisconnect
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles

from waa.gui.auth import COOKIE, AccessGuard, allowed_hosts
from waa.gui.branch import branch_from
from waa.gui.errors import GuiError, RecordedError
from waa.gui.hub import Client
from waa.gui.messages import TRANSPORT_MAX_BYTES, MessageError, parse
from waa.gui.recorded import canvas_image, list_episodes, read_episode
from waa.gui.session import GuiSession

STATIC = resources.files("waa.gui") / "static"
_ACTING = {"call", "control", "start", "stop", "branch"}


def create_app(session: GuiSession, token: str) -> FastAPI:
    """The app (wrap it with :class:`~waa.gui.auth.AccessGuard` before serving)."""
    app = FastAPI(title="waa Canvas-GUI", docs_url=None, redoc_url=None, openapi_url=None)
    app.mount("/static", StaticFiles(directory=str(STATIC)), name="static")
    root = session.config.runs_root

    @app.get("/")
    def index() -> HTMLResponse:
        page = HTMLResponse((STATIC / "index.html").read_text(encoding="utf-8"))
        page.set_cookie(COOKIE, token, httponly=True, samesite="strict")
        return page

    @app.get("/api/state")
    def state() -> dict[str, Any]:
        return session.state()

    @app.get("/api/episodes")
    def episodes() -> list[dict[str, Any]]:
        return list_episodes(root)

    @app.exception_handler(RequestValidationError)
    async def bad_query(request: Request, exc: RequestValidationError) -> JSONResponse:
        # FastAPI's own answer is a list of dicts; the page shows one line, as for every other refusal
        parts = [f"{'.'.join(map(str, e.get('loc', ())))}: {e.get('msg')}" for e in exc.errors()[:3]]
        return JSONResponse({"error": "; ".join(parts) or "malformed request"}, status_code=422)

    @app.get("/api/episode")
    def episode(path: str = Query(...)) -> Any:
        try:
            return read_episode(root, path)
        except RecordedError as e:
            return JSONResponse({"error": str(e)}, status_code=e.status)

    @app.get("/api/episode/canvas")
    def episode_canvas(path: str = Query(...), turn: int = Query(...)) -> Response:
        try:
            data, media_type = canvas_image(root, path, turn)
        except RecordedError as e:
            return JSONResponse({"error": str(e)}, status_code=e.status)
        return Response(data, media_type=media_type)

    @app.websocket("/ws")
    async def ws(websocket: WebSocket) -> None:
        await websocket.accept()
        hub = session.hub
        client = hub.join()
        writer = asyncio.create_task(_writer(websocket, client))
        hub.send(client, {"type": "hello", "role": hub.role(client), "client": client.id, "state": session.state()})
        if hub.latest is not None:  # a replay: not counted as a live frame's latency
            hub.send(client, {**hub.latest[0], "replay": True})
            hub.send(client, hub.latest[1])
        try:
            while True:
                event = await websocket.receive()
                if event["type"] == "websocket.disconnect":
                    break
                await _handle(session, client, event)
        finally:
            hub.leave(client)
            writer.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await writer

    return app


async def _writer(websocket: WebSocket, client: Client) -> None:
    """Send ``client``'s queue to its page until the connection is gone (then end quietly)."""
    try:
        while True:
            m = await client.queue.get()
            if isinstance(m, bytes):
                await websocket.send_bytes(m)
            else:
                await websocket.send_json(m)
    except (WebSocketDisconnect, OSError, RuntimeError):  # the page went away mid-send; the reader sees the close
        return


def _error(kind: str | None, id: Any, message: str) -> dict[str, Any]:
    """An ``error`` frame: one line (the page shows it as it is), at most 2,000 characters."""
    line = " ".join(message.split()) or "the request failed"
    return {"type": "error", "request": kind, "id": id, "message": line[:2000]}


async def _handle(session: GuiSession, client: Client, event: dict[str, Any]) -> None:
    """Carry out one message from a page; whatever goes wrong is answered with an ``error`` frame."""
    hub = session.hub
    try:
        req = parse(event)
    except MessageError as e:
        hub.send(client, _error(e.kind, e.id, str(e)))
        return
    kind, a = req.kind, req.args
    try:
        if kind in _ACTING:
            hub.require_control(client)
        if kind == "call":
            session.submit(a["name"], a["arguments"], a["text"] or "")
            hub.send(client, {"type": "sent", "name": a["name"]})
        elif kind == "preview_drag":
            p = session.preview(a["start"], a["end"], a["axis"], a["from_tcp"])
            hub.send(client, {"type": "preview", "id": req.id, **p})
        elif kind == "control":
            session.control(a["action"])
        elif kind == "start":
            session.check_start(a["pilot"] or "human", a["task"], a["init"])  # a bad start leaves the episode be
            await asyncio.to_thread(session.stop)
            session.start(a["pilot"] or "human", a["task"], a["init"], **(a["options"] or {}))
        elif kind == "stop":
            await asyncio.to_thread(session.stop)
        elif kind == "branch":
            out = await asyncio.to_thread(branch_from, session, a["path"], a["turn"], a["pilot"] or "human")
            hub.send(client, {"type": "branched", "out": str(out)})
        elif kind == "take_control":
            hub.take_control(client)
            hub.send(client, {"type": "role", "role": hub.role(client), "client": client.id})
        elif kind == "frame_ack":
            ms = session.frame_ack(a["seq"], a["t_client"] / 1000.0)
            hub.send(client, {"type": "latency", "seq": a["seq"], "ms": ms})
    except (GuiError, KeyError, TypeError, ValueError) as e:
        hub.send(client, _error(kind, req.id, str(e)))
    except Exception as e:  # a bad request never ends the page's connection
        hub.send(client, _error(kind, req.id, f"{type(e).__name__}: {e}"))


def bind(host: str = "127.0.0.1", port: int = 0) -> socket.socket:
    """A listening socket (``port=0`` picks a free port)."""
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(64)
    return sock


class _OneLineProtocolErrors(logging.Filter):
    """uvicorn logs a text frame that is not UTF-8 with a traceback; it is the client's fault, not the server's.

    The WebSocket protocol requires closing such a connection (1007), which uvicorn does; the log
    says so in one line instead.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        if record.exc_info and str(record.msg).startswith("Invalid UTF-8"):
            record.exc_info, record.exc_text, record.args = None, None, ()
            record.msg = "a page sent a text message that is not UTF-8: its connection was closed (1007)"
            record.levelno, record.levelname = logging.WARNING, "WARNING"
        return True


def _quiet_protocol_errors() -> None:
    log = logging.getLogger("uvicorn.error")
    if not any(isinstance(f, _OneLineProtocolErrors) for f in log.filters):
        log.addFilter(_OneLineProtocolErrors())


class GuiServer:
    """The guarded app on a socket, served by uvicorn (blocking :meth:`run`, or :meth:`start` in a thread).

    Args:
        session: The GUI session to serve.
        token: The access token.
        host, port: Where to listen (``port=0``: a free port).
    """

    def __init__(self, session: GuiSession, token: str, host: str = "127.0.0.1", port: int = 0) -> None:
        import uvicorn

        self.session, self.token, self.host = session, token, host
        self.sock = bind(host, port)
        self.port = int(self.sock.getsockname()[1])
        app = AccessGuard(create_app(session, token), token, allowed_hosts(host, self.port))
        # no per-message deflate: compressing each Canvas frame costs ~200 ms; on localhost size is free
        # messages over the transport's limit close the connection (1009); up to it, the app answers
        # oversized ones (over waa.gui.messages.MAX_MESSAGE_BYTES) with an error frame
        config = uvicorn.Config(
            app,
            log_level="warning",
            ws="websockets-sansio",
            ws_per_message_deflate=False,
            ws_max_size=TRANSPORT_MAX_BYTES,
            lifespan="off",
        )
        _quiet_protocol_errors()  # after uvicorn.Config, which (re)configures its loggers
        self.server = uvicorn.Server(config)
        self.thread = None

    @property
    def base_url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}"

    @property
    def url(self) -> str:
        """The page's address with the token (what ``waa gui`` prints)."""
        return f"{self.base_url}/?token={self.token}"

    def run(self) -> None:
        self.server.run(sockets=[self.sock])

    def start(self) -> GuiServer:
        import threading
        import time

        self.thread = threading.Thread(target=self.run, name="waa-gui-server", daemon=True)
        self.thread.start()
        while not self.server.started and self.thread.is_alive():
            time.sleep(0.01)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        if self.thread is not None:
            self.thread.join(10)
        self.sock.close()
