"""Hostile inputs for the Canvas-GUI: crafted episode folders under its runs folder, and crafted page messages.

Each case's ``build(scratch)`` writes the input with ``scratch.data`` as the GUI's runs folder and
returns a probe: it serves the GUI on a free port (the real uvicorn server, so a traceback in its log
lands in the case's stderr) and asks it what the page would, answering the one-line error the GUI
gave (``None`` when it accepted). ``tests/test_hostile.py`` and ``tests/gui/test_hostile_gui.py`` run them.
"""

from __future__ import annotations

import io
import json
import os
import struct
import urllib.error
import urllib.parse
import urllib.request
import zipfile
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from tests.hostile import HostileCase, Scratch, gadget_pickle
from waa.gui.auth import new_token
from waa.gui.branch import branch_from
from waa.gui.errors import RecordedError
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession
from waa.tools import Feedback, ToolCall
from waa.traces import EpisodeInfo, EpisodeWriter
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder

Probe = Callable[[], "str | None"]


# ---------------------------------------------------------------------- crafted folders
def episode(folder: Path, turns: int = 2, state: bool = False, **info: Any) -> Path:
    """A ``turns``-turn episode written by the trace writer (Canvas each turn; a simulator state if ``state``)."""
    w = EpisodeWriter(folder, EpisodeInfo("robosuite/lift", 0, "lift the cube", {"name": "human"}, **info))
    for k in range(1, turns + 1):
        call = ToolCall(name="open_gripper", raw_arguments="{}", arguments={})
        w.record_turn(
            prompt="p",
            call=call,
            feedback=Feedback(True, f"opened {k}"),
            canvas=np.full((8, 8, 3), 40 * k, np.uint8),
            state={"qpos": [0.0, float(k)]} if state else None,
        )
    w.finish(success=False, failure_reason="goal not reached", agent_success=None, terminated_by="budget")
    w.close()
    return folder


def set_turns(folder: Path, **fields: Any) -> None:
    """Set ``fields`` in every turn record of ``folder``'s ``turns.jsonl``."""
    p = folder / "turns.jsonl"
    lines = [json.loads(x) for x in p.read_text().splitlines() if x.strip()]
    p.write_text("".join(json.dumps({**d, **fields}) + "\n" for d in lines))


def set_header(folder: Path, **fields: Any) -> None:
    """Set ``fields`` in ``folder``'s ``episode.json``."""
    p = folder / "episode.json"
    p.write_text(json.dumps({**json.loads(p.read_text()), **fields}))


def png_header(width: int, height: int) -> bytes:
    """A PNG that declares ``width`` x ``height`` pixels and holds none (a decompression bomb's header)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b"")


HARNESS = {"harness": {}}  # enough for the branch check to get past the config (it refuses earlier)


# ---------------------------------------------------------------------- probes
def _session(s: Scratch) -> GuiSession:
    return GuiSession(GuiConfig(out_root=str(s.out / "gui"), runs_root=str(s.data)))


def _answer(status: int, body: bytes, what: str) -> str | None:
    if status == 200:
        return None
    error = json.loads(body)["error"]
    if not 400 <= status < 500 or "\n" in error:
        raise AssertionError(f"{what}: HTTP {status} {error!r}: expected a 4xx with a one-line reason")
    return error


def api(s: Scratch, endpoint: str, **query: Any) -> Probe:
    """A probe that GETs ``endpoint?query`` from a served GUI whose runs folder is ``s.data``."""

    def probe() -> str | None:
        server = GuiServer(_session(s), new_token()).start()
        url = f"{server.base_url}{endpoint}?{urllib.parse.urlencode({**query, 'token': server.token})}"
        try:
            with urllib.request.urlopen(url, timeout=60) as r:
                status, body = r.status, r.read()
        except urllib.error.HTTPError as e:
            status, body = e.code, e.read()
        finally:
            server.stop()
        return _answer(status, body, f"GET {endpoint} {query}")

    return probe


def listed(s: Scratch, expect: list[str]) -> Probe:
    """A probe that lists the recorded episodes and checks that exactly ``expect`` are listed."""

    def probe() -> str | None:
        server = GuiServer(_session(s), new_token()).start()
        try:
            with urllib.request.urlopen(f"{server.base_url}/api/episodes?token={server.token}", timeout=60) as r:
                paths = [e["path"] for e in json.loads(r.read())]
        finally:
            server.stop()
        assert paths == expect, f"listed {paths}, expected {expect}"
        return None

    return probe


def branch(s: Scratch, path: str, turn: int = 1) -> Probe:
    """A probe that asks to continue recorded episode ``path`` from ``turn`` (what the page's button sends)."""

    def probe() -> str | None:
        session = _session(s)
        try:
            branch_from(session, path, turn)
        except RecordedError as e:  # the GUI answers the page with this message
            return str(e)
        finally:
            session.stop(timeout=60)
        return None

    return probe


def ws(s: Scratch, *messages: str | bytes) -> Probe:
    """A probe that sends ``messages`` on a page's WebSocket; answers the last error, after checking that the
    page still controls (``take_control`` answers ``control``)."""

    def probe() -> str | None:
        from websockets.sync.client import connect

        server = GuiServer(_session(s), new_token()).start()
        url = server.base_url.replace("http", "ws") + f"/ws?token={server.token}"
        try:
            with connect(url, origin=server.base_url, open_timeout=30, max_size=None) as c:
                assert json.loads(c.recv(timeout=30))["role"] == "control"
                errors = []
                for m in messages:
                    c.send(m, text=isinstance(m, str))
                    reply = json.loads(c.recv(timeout=30))
                    assert reply["type"] == "error", reply
                    errors.append(reply["message"])
                c.send(json.dumps({"type": "take_control"}))
                assert json.loads(c.recv(timeout=30)) == {"type": "role", "role": "control", "client": 1}
        finally:
            server.stop()
        return errors[-1] if errors else None

    return probe


def _load_npz_probe(path: Path) -> Probe:
    def probe() -> str | None:
        try:
            RecordedFolder(path.parent).load_npz(path.name)
        except RecordedDataError as e:
            return str(e)
        return None

    return probe


# ---------------------------------------------------------------------- the cases
def _canvas_link_out(s: Scratch) -> Probe:
    ep = episode(s.data / "ep")
    (ep / "canvas" / "turn_0001.png").unlink()
    os.symlink(s.secret, ep / "canvas" / "turn_0001.png")
    return api(s, "/api/episode/canvas", path="ep", turn=1)


def _canvas_dotdot(s: Scratch) -> Probe:
    set_turns(episode(s.data / "ep"), canvas="../../outside/secret.png")
    return api(s, "/api/episode/canvas", path="ep", turn=1)


def _canvas_absolute(s: Scratch) -> Probe:
    set_turns(episode(s.data / "ep"), canvas=str(s.secret))
    return api(s, "/api/episode/canvas", path="ep", turn=1)


def _canvas_etc_passwd(s: Scratch) -> Probe:
    set_turns(episode(s.data / "ep"), canvas="../../etc/passwd")
    return api(s, "/api/episode/canvas", path="ep", turn=2)


def _canvas_corrupt(s: Scratch) -> Probe:
    ep = episode(s.data / "ep")
    (ep / "canvas" / "turn_0001.png").write_bytes(b"\x89PNG\r\n\x1a\n" + os.urandom(256))
    return api(s, "/api/episode/canvas", path="ep", turn=1)


def _canvas_bomb(s: Scratch) -> Probe:
    ep = episode(s.data / "ep")
    (ep / "canvas" / "turn_0001.png").write_bytes(png_header(100_000, 100_000))
    return api(s, "/api/episode/canvas", path="ep", turn=1)


def _turns_100k(s: Scratch) -> Probe:
    ep = episode(s.data / "ep", turns=1)
    line = (ep / "turns.jsonl").read_text().splitlines()[0]
    (ep / "turns.jsonl").write_text((line + "\n") * 100_000)
    return api(s, "/api/episode", path="ep")


def _header_not_json(s: Scratch) -> Probe:
    (episode(s.data / "ep") / "episode.json").write_text("{this is not json")
    return api(s, "/api/episode", path="ep")


def _header_not_object(s: Scratch) -> Probe:
    (episode(s.data / "ep") / "episode.json").write_text('["a", "list"]')
    return api(s, "/api/episode", path="ep")


def _header_nan(s: Scratch) -> Probe:
    (episode(s.data / "ep") / "episode.json").write_text('{"task": NaN}')
    return api(s, "/api/episode", path="ep")


def _path_dotdot(s: Scratch) -> Probe:
    episode(s.outside / "ep")
    return api(s, "/api/episode", path="../outside/ep")


def _path_absolute(s: Scratch) -> Probe:
    return api(s, "/api/episode", path=str(episode(s.outside / "ep")))


def _folder_link_out(s: Scratch) -> Probe:
    os.symlink(episode(s.outside / "ep"), s.data / "linked")
    return api(s, "/api/episode/canvas", path="linked", turn=1)


def _list_skips(s: Scratch) -> Probe:
    episode(s.data / "good")
    os.symlink(episode(s.outside / "ep"), s.data / "linked")  # a linked folder is not followed
    (s.data / "deep").mkdir()
    os.symlink(s.outside, s.data / "deep" / "out")
    (episode(s.data / "broken") / "episode.json").write_text("{")  # unreadable: left out
    return listed(s, ["good"])


def _branch_state_link_out(s: Scratch) -> Probe:
    ep = episode(s.data / "ep", state=True, config=HARNESS)
    state = ep / "states" / "turn_0001.npz"
    np.savez(s.outside / "state.npz", qpos=np.zeros(2))
    state.unlink()
    os.symlink(s.outside / "state.npz", state)
    return branch(s, "ep")


def _branch_state_dotdot(s: Scratch) -> Probe:
    set_turns(episode(s.data / "ep", state=True, config=HARNESS), state="../../outside/secret.png")
    return branch(s, "ep")


def _branch_state_pickle(s: Scratch) -> Probe:
    ep = episode(s.data / "ep", state=True, config=HARNESS)
    # an object array whose data is a pickle that starts a process: what np.load(allow_pickle=True) would run
    npy = io.BytesIO()
    np.lib.format.write_array_header_1_0(npy, {"descr": "|O", "fortran_order": False, "shape": (1,)})
    npy.write(gadget_pickle(s.marker))
    with zipfile.ZipFile(ep / "states" / "turn_0001.npz", "w") as z:
        z.writestr("qpos.npy", npy.getvalue())
    return branch(s, "ep")


def _branch_parent_outside(s: Scratch) -> Probe:
    parent = episode(s.outside / "parent", state=True, config=HARNESS)
    episode(s.data / "ep", state=True, config=HARNESS, parent={"run_dir": str(parent), "turn": 1})
    return branch(s, "ep")


def _branch_turn_missing(s: Scratch) -> Probe:
    episode(s.data / "ep", state=True, config=HARNESS)
    return branch(s, "ep", turn=9)


def _ws_branch_absolute(s: Scratch) -> Probe:
    episode(s.outside / "ep", state=True, config=HARNESS)
    return ws(s, json.dumps({"type": "branch", "path": str(s.outside / "ep"), "turn": 1}))


CASES: list[HostileCase] = [
    HostileCase("gui/canvas-link-out", _canvas_link_out),
    HostileCase("gui/canvas-dotdot", _canvas_dotdot),
    HostileCase("gui/canvas-absolute", _canvas_absolute),
    HostileCase("gui/canvas-etc-passwd", _canvas_etc_passwd),
    HostileCase("gui/canvas-corrupt-png", _canvas_corrupt),
    HostileCase("gui/canvas-pixel-bomb", _canvas_bomb),
    HostileCase("gui/turns-100k", _turns_100k),
    HostileCase("gui/episode-json-not-json", _header_not_json),
    HostileCase("gui/episode-json-not-object", _header_not_object),
    HostileCase("gui/episode-json-nan", _header_nan),
    HostileCase("gui/path-dotdot", _path_dotdot),
    HostileCase("gui/path-absolute", _path_absolute),
    HostileCase("gui/folder-link-out", _folder_link_out),
    HostileCase("gui/list-skips-links-and-unreadable", _list_skips, expect_error=False),
    HostileCase("gui/branch-state-link-out", _branch_state_link_out),
    HostileCase("gui/branch-state-dotdot", _branch_state_dotdot),
    HostileCase("gui/branch-state-pickle", _branch_state_pickle),
    HostileCase("gui/branch-parent-outside", _branch_parent_outside),
    HostileCase("gui/branch-turn-missing", _branch_turn_missing),
    HostileCase("gui/ws-not-json", lambda s: ws(s, "{not json", "[1]", b"\x00binary")),
    HostileCase("gui/ws-oversized", lambda s: ws(s, "x" * ((1 << 20) + 1))),
    HostileCase("gui/ws-ill-typed", lambda s: ws(s, '{"type": "branch", "path": "../../etc", "turn": -1}')),
    HostileCase("gui/ws-branch-absolute", _ws_branch_absolute),
]
