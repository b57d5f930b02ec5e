"""Crafted episode folders for `waa export lerobot` and `waa export rerun`: the steps/ stream and the turns.

Each case copies one scripted lift episode recorded with ``--record-steps 20`` (recorded once per
test session) and damages it in one way.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from tests.hostile import HostileCase, Scratch, gadget_pickle

_PRISTINE: list[Path] = []


def pristine() -> Path:
    """A recorded lift episode with a control-rate stream (made on first use, kept for the session)."""
    if not _PRISTINE:
        from tests.lift_episodes import run_lift

        folder = Path(tempfile.mkdtemp(prefix="waa-hostile-export-")) / "lift"
        run_lift(folder, 20.0)
        _PRISTINE.append(folder)
    return _PRISTINE[0]


def _episode(s: Scratch) -> Path:
    ep = s.data / "ep"
    shutil.copytree(pristine(), ep)
    return ep


def _chunk(ep: Path) -> Path:
    return ep / "steps/chunk_0000.npz"


class _Touch:
    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _object_array_chunk(ep: Path, s: Scratch) -> None:
    with np.load(_chunk(ep), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["t"] = np.array([_Touch(str(s.marker))] * len(arrays["t"]), dtype=object)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    _chunk(ep).write_bytes(buf.getvalue())


def _bad_offsets(ep: Path, s: Scratch) -> None:
    with np.load(_chunk(ep), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["jpeg_end/agentview"] = arrays["jpeg_end/agentview"] + 10**9
    np.savez(_chunk(ep), **arrays)


def _edit_turn(ep: Path, turn: int, **fields: object) -> None:
    lines = (ep / "turns.jsonl").read_text().splitlines()
    rec = json.loads(lines[turn - 1])
    rec.update(fields)
    lines[turn - 1] = json.dumps(rec)
    (ep / "turns.jsonl").write_text("\n".join(lines) + "\n")


def _lerobot(name: str, damage) -> HostileCase:
    def build(s: Scratch) -> list[str]:
        ep = _episode(s)
        damage(ep, s)
        return ["export", "lerobot", str(ep), "--out", str(s.out / "ds")]

    return HostileCase(f"export/lerobot-{name}", build)


def _rerun(name: str, damage) -> HostileCase:
    def build(s: Scratch) -> list[str]:
        ep = _episode(s)
        damage(ep, s)
        return ["export", "rerun", str(ep), "--out", str(s.out / "ep.rrd"), "--no-sim"]

    return HostileCase(f"export/rerun-{name}", build)


def _header(ep: Path) -> Path:
    return ep / "steps/steps.json"


CASES = [
    _lerobot("gadget-as-chunk", lambda ep, s: _chunk(ep).write_bytes(gadget_pickle(s.marker))),
    _lerobot("object-array-in-chunk", _object_array_chunk),
    _lerobot("chunk-symlink-out", lambda ep, s: (_chunk(ep).unlink(), _chunk(ep).symlink_to(s.secret))),
    _lerobot(
        "steps-folder-symlink-out", lambda ep, s: (shutil.rmtree(ep / "steps"), (ep / "steps").symlink_to(s.outside))
    ),
    _lerobot("header-symlink-out", lambda ep, s: (_header(ep).unlink(), _header(ep).symlink_to(s.secret))),
    _lerobot(
        "header-nan-rate", lambda ep, s: _header(ep).write_text(_header(ep).read_text().replace("20.0", "NaN", 1))
    ),
    _lerobot("frame-offsets-past-the-data", _bad_offsets),
    _lerobot("truncated-chunk", lambda ep, s: _chunk(ep).write_bytes(_chunk(ep).read_bytes()[:300])),
    _rerun("canvas-traversal", lambda ep, s: _edit_turn(ep, 2, canvas="../../outside/secret.png")),
    _rerun(
        "canvas-symlink-out",
        lambda ep, s: ((ep / "canvas/turn_0002.png").unlink(), (ep / "canvas/turn_0002.png").symlink_to(s.secret)),
    ),
    _rerun("state-absolute", lambda ep, s: _edit_turn(ep, 3, state=str(s.secret))),
    _rerun("gadget-as-chunk", lambda ep, s: _chunk(ep).write_bytes(gadget_pickle(s.marker))),
]
