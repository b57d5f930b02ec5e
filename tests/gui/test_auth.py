"""Access to a served GUI: the token and the server's own origin are required for HTTP and WebSockets."""

from __future__ import annotations

import json
import urllib.error
import urllib.request

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from waa.gui.auth import COOKIE, HEADER, allowed_hosts, new_token
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A served session with no episode started (no world is needed to check access)."""
    out = tmp_path_factory.mktemp("gui_auth")
    s = GuiServer(GuiSession(GuiConfig(out_root=str(out), runs_root=str(out))), new_token()).start()
    yield s
    s.stop()


def _get(url: str, headers: dict[str, str] | None = None) -> tuple[int, dict, bytes]:
    req = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, dict(r.headers), r.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def test_new_tokens_are_long_and_random():
    """Two tokens differ and carry at least 128 bits."""
    a, b = new_token(), new_token()
    assert a != b and len(a) >= 22


def test_page_without_or_with_a_wrong_token_is_refused(server):
    """No token, a wrong one: 403 with a message pointing at the printed URL."""
    for url in (server.base_url + "/", server.base_url + "/?token=wrong", server.base_url + "/api/state"):
        status, _, body = _get(url)
        assert status == 403
        assert "token" in json.loads(body)["error"]


def test_page_with_the_token_loads_and_sets_the_cookie(server):
    """The printed URL loads the page and sets the token cookie; the header works for the API."""
    status, headers, body = _get(server.url)
    assert status == 200 and b"Canvas-GUI" in body
    assert headers["set-cookie"].startswith(f"{COOKIE}={server.token}") and "HttpOnly" in headers["set-cookie"]
    status, _, body = _get(server.base_url + "/api/state", {HEADER.decode(): server.token})
    assert status == 200 and json.loads(body)["running"] is False
    status, _, _ = _get(server.base_url + "/static/app.js", {"Cookie": f"{COOKIE}={server.token}"})
    assert status == 200


def test_other_origins_and_hosts_are_refused_even_with_the_token(server):
    """A foreign Origin (another site in the browser) or Host (DNS rebinding) gets 403."""
    status, _, body = _get(server.url, {"Origin": "http://evil.example"})
    assert status == 403 and "origin" in json.loads(body)["error"]
    status, _, body = _get(server.url, {"Host": f"evil.example:{server.port}"})
    assert status == 403 and "Host" in json.loads(body)["error"]
    assert _get(server.url, {"Origin": server.base_url})[0] == 200


def test_websocket_needs_the_token_and_the_origin(server):
    """A WebSocket without the token or from another origin is closed before it opens; with both it says hello."""
    ws_url = server.base_url.replace("http", "ws") + "/ws"
    for url, origin in ((ws_url, server.base_url), (ws_url + f"?token={server.token}", "http://evil.example")):
        with pytest.raises(InvalidStatus, match="403"):
            connect(url, origin=origin, open_timeout=10)
    with connect(ws_url + f"?token={server.token}", origin=server.base_url, open_timeout=10) as ws:
        hello = json.loads(ws.recv(timeout=10))
    assert hello["type"] == "hello" and hello["role"] == "control"


def test_allowed_hosts_for_localhost_cover_both_spellings():
    """127.0.0.1 and localhost name the same local server; an IPv6 address is bracketed; another only itself."""
    assert allowed_hosts("127.0.0.1", 8765) == {"127.0.0.1:8765", "localhost:8765"}
    assert allowed_hosts("::1", 8765) == {"[::1]:8765", "localhost:8765"}
    assert allowed_hosts("10.0.0.5", 80) == {"10.0.0.5:80"}


def test_a_server_on_ipv6_loopback_takes_its_bracketed_host(tmp_path):
    """Served on ::1, the page loads under http://[::1]:port (the Host header a browser sends)."""
    session = GuiSession(GuiConfig(out_root=str(tmp_path), runs_root=str(tmp_path)))
    try:
        s = GuiServer(session, new_token(), "::1").start()
    except OSError as e:
        pytest.skip(f"this machine has no IPv6 loopback: {e}")
    try:
        status, _, body = _get(s.url)
    finally:
        s.stop()
    assert s.url.startswith("http://[::1]:") and status == 200 and b"Canvas-GUI" in body
