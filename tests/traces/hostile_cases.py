"""Crafted episode folders for the loaders of the traces room: the reader and branching (``waa run --branch``).

Each case copies one recorded scripted episode (robosuite/lift, recorded once per test session) and
damages it in one way; the command branches from turn 2, which reads the header, the turns, the
state, the session snapshot and the inherited memory.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from tests.hostile import HostileCase, Scratch, gadget_pickle
from waa.agents.pilot import make_pilot
from waa.episode.loop import run_task

TURN = 2
_PRISTINE: list[Path] = []


def pristine() -> Path:
    """A recorded scripted lift episode (made on first use, kept for the session)."""
    if not _PRISTINE:
        folder = Path(tempfile.mkdtemp(prefix="waa-hostile-")) / "lift"
        r = run_task("robosuite/lift", 0, make_pilot("scripted"), folder)
        assert r.turns > TURN, "the pristine episode needs more than two turns"
        _PRISTINE.append(folder)
    return _PRISTINE[0]


def _episode(s: Scratch) -> Path:
    ep = s.data / "ep"
    shutil.copytree(pristine(), ep)
    return ep


def _branch(ep: Path, s: Scratch) -> list[str]:
    return ["run", "--branch", str(ep), "--turn", str(TURN), "--out", str(s.out / "branch")]


def _edit_turn(ep: Path, **fields: object) -> None:
    """Set fields of turn ``TURN``'s record in turns.jsonl."""
    lines = (ep / "turns.jsonl").read_text().splitlines()
    rec = json.loads(lines[TURN - 1])
    rec.update(fields)
    lines[TURN - 1] = json.dumps(rec)
    (ep / "turns.jsonl").write_text("\n".join(lines) + "\n")


def _edit_header(ep: Path, **fields: object) -> None:
    d = json.loads((ep / "episode.json").read_text())
    d.update(fields)
    (ep / "episode.json").write_text(json.dumps(d))


def _state(ep: Path) -> Path:
    return ep / f"states/turn_{TURN:04d}.npz"


def _session(ep: Path) -> Path:
    return ep / f"states/turn_{TURN:04d}.session.json"


def _case(name: str, damage: Callable[[Path, Scratch], None]) -> HostileCase:
    def build(s: Scratch) -> list[str]:
        ep = _episode(s)
        damage(ep, s)
        return _branch(ep, s)

    return HostileCase(f"traces/{name}", build)


def _final(ep: Path, s: Scratch) -> list[str]:
    """Branch at the end (the turn after the last): reads the final state and session."""
    n = len((ep / "turns.jsonl").read_text().splitlines())
    return ["run", "--branch", str(ep), "--turn", str(n + 1), "--out", str(s.out / "branch")]


def _final_case(name: str, damage: Callable[[Path, Scratch], None]) -> HostileCase:
    def build(s: Scratch) -> list[str]:
        ep = _episode(s)
        damage(ep, s)
        return _final(ep, s)

    return HostileCase(f"traces/{name}", build)


def _pickle_session(ep: Path, s: Scratch) -> None:
    (ep / "states/turn_0002.session.pkl").write_bytes(gadget_pickle(s.marker))
    _edit_turn(ep, session="states/turn_0002.session.pkl")


def _object_array_npz(s: Scratch) -> bytes:
    """An ``.npz`` whose array is of dtype object: its ``.npy`` holds a pickle that starts a process."""
    buf = io.BytesIO()
    np.savez(buf, focus_points=np.array([_Touch(str(s.marker))], dtype=object))
    return buf.getvalue()


class _Touch:
    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _rewrite_state(ep: Path, change: Callable[[dict], None]) -> None:
    from waa.traces.states import load_state, save_state

    state = load_state(_state(ep))
    change(state)
    save_state(state, _state(ep))


def _session_doc(ep: Path, change: Callable[[dict], None]) -> None:
    doc = json.loads(_session(ep).read_text())
    change(doc)
    _session(ep).write_text(json.dumps(doc))


def _int_points(ep: Path, s: Scratch) -> None:
    arrays_path = ep / f"states/turn_{TURN:04d}.session.npz"
    with np.load(arrays_path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["bogus"] = np.zeros((3, 3), dtype=np.int64)
    np.savez(arrays_path, **arrays)
    _session_doc(ep, lambda d: d.__setitem__("focus_points", {"$array": "bogus"}))


def _huge_line(ep: Path, s: Scratch) -> None:
    lines = (ep / "turns.jsonl").read_bytes().split(b"\n")
    with open(ep / "turns.jsonl", "wb") as f:
        for i, line in enumerate(lines):
            if i == TURN - 1:
                f.write(b'{"turn": 2, "prompt": "' + b"x" * (100 * 1024 * 1024) + b'"}\n')
            elif line:
                f.write(line + b"\n")


def _many_turns(ep: Path, s: Scratch) -> None:
    line = (ep / "turns.jsonl").read_text().splitlines()[0]
    with open(ep / "turns.jsonl", "w") as f:
        f.write((line + "\n") * 100_000)


CASES = [
    _final_case("gadget-as-final-state", lambda ep, s: (ep / "states/final.npz").write_bytes(gadget_pickle(s.marker))),
    _final_case(
        "gadget-as-final-session", lambda ep, s: (ep / "states/final.session.json").write_bytes(gadget_pickle(s.marker))
    ),
    _final_case("final-session-pickle", lambda ep, s: _edit_header(ep, final_session="states/final.session.pkl")),
    _final_case("final-state-absolute", lambda ep, s: _edit_header(ep, final_state=str(s.secret))),
    _case("gadget-pickle-session", _pickle_session),
    _case("gadget-as-session-json", lambda ep, s: _session(ep).write_bytes(gadget_pickle(s.marker))),
    _case("gadget-as-state-npz", lambda ep, s: _state(ep).write_bytes(gadget_pickle(s.marker))),
    _case(
        "object-array-in-session-npz",
        lambda ep, s: (ep / f"states/turn_{TURN:04d}.session.npz").write_bytes(_object_array_npz(s)),
    ),
    _case("state-traversal", lambda ep, s: _edit_turn(ep, state="../../outside/secret.png")),
    _case("state-absolute", lambda ep, s: _edit_turn(ep, state=str(s.secret))),
    _case("state-symlink-out", lambda ep, s: (_state(ep).unlink(), _state(ep).symlink_to(s.secret))),
    _case("session-symlink-out", lambda ep, s: (_session(ep).unlink(), _session(ep).symlink_to(s.secret))),
    _case("session-traversal", lambda ep, s: _edit_turn(ep, session="../../outside/secret.session.json")),
    _case(
        "states-folder-symlink-out", lambda ep, s: (shutil.rmtree(ep / "states"), (ep / "states").symlink_to(s.outside))
    ),
    _case("truncated-state-npz", lambda ep, s: _state(ep).write_bytes(_state(ep).read_bytes()[:200])),
    _case(
        "corrupt-session-npz", lambda ep, s: (ep / f"states/turn_{TURN:04d}.session.npz").write_bytes(b"PK\x03\x04junk")
    ),
    _case("nan-joint-values", lambda ep, s: _rewrite_state(ep, lambda st: st["q_hold"].__setitem__(0, float("nan")))),
    _case("inf-mujoco-state", lambda ep, s: _rewrite_state(ep, lambda st: st["mujoco"].__setitem__(3, float("inf")))),
    _case("wrong-shape-state", lambda ep, s: _rewrite_state(ep, lambda st: st.__setitem__("mujoco", st["mujoco"][:7]))),
    _case("wrong-type-gripper-flag", lambda ep, s: _rewrite_state(ep, lambda st: st.__setitem__("q_hold", "rm -rf"))),
    _case(
        "session-nan-literal",
        lambda ep, s: _session(ep).write_text(
            _session(ep).read_text().replace('"focus_point": [', '"focus_point": [NaN, ')
        ),
    ),
    _case("session-wrong-dtype-array", _int_points),
    _case(
        "session-unknown-kind",
        lambda ep, s: _session_doc(ep, lambda d: d["references"]["records"][0].__setitem__("kind", "os.system")),
    ),
    _case(
        "session-wrong-shape-camera",
        lambda ep, s: _session_doc(
            ep, lambda d: d["references"]["records"][0]["payload"]["view"].__setitem__("K", [1, 2])
        ),
    ),
    _case("huge-line", _huge_line),
    _case("1e5-turns", _many_turns),
    _case("episode-json-not-json", lambda ep, s: (ep / "episode.json").write_bytes(b"\x80\x04\x95 not json")),
    _case(
        "episode-json-symlink-out",
        lambda ep, s: ((ep / "episode.json").unlink(), (ep / "episode.json").symlink_to(s.secret)),
    ),
    _case("episode-json-a-list", lambda ep, s: (ep / "episode.json").write_text("[1, 2, 3]")),
    _case("turn-path-of-wrong-type", lambda ep, s: _edit_turn(ep, state={"$gadget": "os.system"})),
    _case(
        "inherited-traversal",
        lambda ep, s: _edit_header(
            ep, parent={"run_dir": str(s.outside), "turn": 1, "inherited": "../../outside/secret.png"}
        ),
    ),
    _case("old-branch-parent-outside", lambda ep, s: _edit_header(ep, parent={"run_dir": str(s.outside), "turn": 1})),
]
