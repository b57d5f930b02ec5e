"""Access to the GUI: a random token, and only this page's own origin.

Every HTTP request and WebSocket must carry the token, as ``?token=`` in the URL (the printed
link), the ``X-WAA-Token`` header, or the cookie the page sets on first load. A request whose
``Origin`` is not the server's own address (another site in the person's browser) or whose
``Host`` is not one the server listens under (DNS rebinding) is refused as well.
"""

from __future__ import annotations

import hmac
import json
import secrets
from http.cookies import SimpleCookie
from typing import Any
from urllib.parse import parse_qs

COOKIE = "waa_token"
#: The addresses that reach this machine only (``waa gui`` needs ``--allow-remote`` for any other).
LOOPBACK = frozenset({"127.0.0.1", "::1", "localhost"})
HEADER = b"x-waa-token"


def new_token() -> str:
    """A fresh random access token (URL-safe)."""
    return secrets.token_urlsafe(24)


def allowed_hosts(host: str, port: int) -> set[str]:
    """``host:port`` spellings a browser on this machine may use for the server."""
    names = {host}
    # bandit B104 kept: this compares the host to list its spellings and binds nothing (binding beyond
    # loopback needs --allow-remote, see waa.gui.command)
    if host in ("127.0.0.1", "localhost", "0.0.0.0"):  # nosec B104
        names |= {"127.0.0.1", "localhost"}
    if host in ("::1", "::"):
        names |= {"::1", "localhost"}
    # an IPv6 address is written in brackets in a Host header
    return {f"[{n}]:{port}" if ":" in n else f"{n}:{port}" for n in names}


class AccessGuard:
    """ASGI middleware: refuses HTTP (403) and WebSocket (close before accept) without the token.

    Args:
        app: The wrapped ASGI app.
        token: The access token.
        hosts: Allowed ``Host`` values (``host:port``); origins are ``http://`` + these.
    """

    def __init__(self, app: Any, token: str, hosts: set[str]) -> None:
        self.app, self.token, self.hosts = app, token, set(hosts)
        self.origins = {f"http://{h}" for h in self.hosts}

    def check(self, scope: dict[str, Any]) -> str | None:
        """Why the request is refused, or ``None`` when it may pass."""
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}
        if headers.get("host") not in self.hosts:
            return f"unexpected Host {headers.get('host')!r}"
        origin = headers.get("origin")
        if origin is not None and origin not in self.origins:
            return f"requests from origin {origin!r} are refused"
        given = parse_qs(scope.get("query_string", b"").decode("latin-1")).get("token", [None])[0]
        given = given or headers.get(HEADER.decode())
        if not given and "cookie" in headers:
            morsel = SimpleCookie(headers["cookie"]).get(COOKIE)
            given = morsel.value if morsel else None
        if not given or not hmac.compare_digest(given, self.token):
            return "missing or wrong access token: open the URL that `waa gui` printed"
        return None

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        reason = self.check(scope)
        if reason is None:
            await self.app(scope, receive, send)
        elif scope["type"] == "websocket":
            await receive()  # the connect event
            await send({"type": "websocket.close", "code": 4403, "reason": reason[:120]})
        else:
            body = json.dumps({"error": reason}).encode()
            headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
            await send({"type": "http.response.start", "status": 403, "headers": headers})
            await send({"type": "http.response.body", "body": body})
