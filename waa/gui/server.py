"""The FastAPI app: the page, a small JSON API and one WebSocket per page.

WebSocket messages from a page (JSON): ``call`` (a tool call for the waiting turn),
``preview_drag``, ``control`` (pause / resume / take_over / hand_back), ``start``, ``stop``,
``branch``, ``take_control`` and ``frame_ack``. Only the controlling page may send the ones
that act; a watching page's attempt is answered with an ``error``. To a page: ``hello``,
``view`` (JSON) followed by the Canvas (binary: seq + image), ``turn``, ``preview``,
``episode_start`` / ``episode_end``, ``role``, ``error``.
"""

from __future__ import annotations

import asyncio
import socket
from importlib import resources
from typing import Any

from fastapi import FastAPI, Query, WebSocket, WebSocketDisconnect
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles

from waa.gui.auth import COOKIE, AccessGuard, allowed_hosts
from waa.gui.branch import branch_from
from waa.gui.errors import GuiError
from waa.gui.hub import Client
from waa.gui.recorded import canvas_file, list_episodes, read_episode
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

    @app.get("/api/episode")
    def episode(path: str = Query(...)) -> Any:
        try:
            return read_episode(root, path)
        except GuiError as e:
            return JSONResponse({"error": str(e)}, status_code=404)

    @app.get("/api/episode/canvas")
    def episode_canvas(path: str = Query(...), turn: int = Query(...)) -> Response:
        try:
            return FileResponse(canvas_file(root, path, turn), media_type="image/png")
        except GuiError as e:
            return JSONResponse({"error": str(e)}, status_code=404)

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
                msg = await websocket.receive_json()
                await _handle(session, client, msg)
        except WebSocketDisconnect:
            pass
        finally:
            hub.leave(client)
            writer.cancel()

    return app


async def _writer(websocket: WebSocket, client: Client) -> None:
    while True:
        m = await client.queue.get()
        if isinstance(m, bytes):
            await websocket.send_bytes(m)
        else:
            await websocket.send_json(m)


async def _handle(session: GuiSession, client: Client, msg: Any) -> None:
    hub = session.hub
    kind = msg.get("type") if isinstance(msg, dict) else None
    try:
        if kind in _ACTING:
            hub.require_control(client)
        if kind == "call":
            session.submit(msg.get("name"), msg.get("arguments"), str(msg.get("text") or ""))
            hub.send(client, {"type": "sent", "name": msg.get("name")})
        elif kind == "preview_drag":
            p = session.preview(msg["start"], msg["end"], msg.get("axis", "auto"), bool(msg.get("from_tcp", True)))
            hub.send(client, {"type": "preview", "id": msg.get("id"), **p})
        elif kind == "control":
            session.control(str(msg.get("action")))
        elif kind == "start":
            options = msg.get("options") or {}
            await asyncio.to_thread(session.stop)
            session.start(str(msg.get("pilot") or "human"), msg.get("task"), msg.get("init"), **options)
        elif kind == "stop":
            await asyncio.to_thread(session.stop)
        elif kind == "branch":
            out = await asyncio.to_thread(
                branch_from, session, str(msg.get("path")), int(msg.get("turn")), str(msg.get("pilot") or "human")
            )
            hub.send(client, {"type": "branched", "out": str(out)})
        elif kind == "take_control":
            hub.take_control(client)
            hub.send(client, {"type": "role", "role": hub.role(client), "client": client.id})
        elif kind == "frame_ack":
            ms = session.frame_ack(msg.get("seq", -1), float(msg.get("t_client", 0.0)) / 1000.0)
            hub.send(client, {"type": "latency", "seq": msg.get("seq"), "ms": ms})
        else:
            raise GuiError(f"unknown message type {kind!r}")
    except (GuiError, KeyError, TypeError, ValueError) as e:
        hub.send(client, {"type": "error", "request": kind, "id": _id(msg), "message": str(e)})
    except Exception as e:  # a bad request never ends the page's connection
        hub.send(client, {"type": "error", "request": kind, "id": _id(msg), "message": f"{type(e).__name__}: {e}"})


def _id(msg: Any) -> Any:
    return msg.get("id") if isinstance(msg, dict) else None


def bind(host: str = "127.0.0.1", port: int = 0) -> socket.socket:
    """A listening socket (``port=0`` picks a free port)."""
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(64)
    return sock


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
        config = uvicorn.Config(
            app, log_level="warning", ws="websockets-sansio", ws_per_message_deflate=False, lifespan="off"
        )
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
