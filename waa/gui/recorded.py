"""Recorded episodes the page may list, open, scrub and continue: read from under one runs folder only.

Every read goes through :class:`~waa.traces.recorded.RecordedFolder`, rooted at the runs folder: the
path the page names and every path named inside the episode (its Canvas images, states, snapshots)
must be relative, without ``..``, and stay inside after links are resolved; what is read is bounded
(:class:`~waa.traces.recorded.ReadLimits`: bytes per JSON line and document, turns per episode, image
bytes and pixels). The list does not descend into linked folders. A refusal is a
:class:`~waa.gui.errors.RecordedError` with a one-line reason and the HTTP status to answer it with.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

from PIL import Image

from waa.gui.errors import RecordedError
from waa.traces.errors import TraceFormatError
from waa.traces.recorded import RecordedFolder, check_relative, decode_image
from waa.traces.records import EPISODE_FILE, TURNS_FILE, TurnRecord

MAX_LISTED = 500
#: Largest ``turns.jsonl`` the GUI reads whole (besides the per-line and per-episode turn limits).
MAX_TURNS_FILE_BYTES = 512 << 20
_PATH_FIELDS = ("canvas", "state", "session")


@contextlib.contextmanager
def refusals(status: int, what: str) -> Iterator[None]:
    """Turn what reading recorded data may raise into a :class:`RecordedError` of ``status``."""
    try:
        yield
    except RecordedError:
        raise
    except TraceFormatError as e:  # RecordedDataError: 'FILE: reason'
        raise RecordedError(status, str(e)) from None
    except OSError as e:  # permission denied, a file that vanished under us
        raise RecordedError(status, f"{what} cannot be read: {e.strerror or e}") from None


def runs_folder(root: str | Path) -> RecordedFolder:
    """The runs folder as a :class:`RecordedFolder`.

    Raises:
        RecordedError: 404 when it is not a folder.
    """
    with refusals(404, f"runs folder {root}"):
        return RecordedFolder(root)


@dataclass
class RecordedEpisode:
    """One episode folder inside the runs folder, read through its :class:`RecordedFolder`.

    Attributes:
        folder: The episode folder (every path its records name is resolved by it).
        rel: Its path relative to the runs folder (what the page names it by).
        episode: The decoded ``episode.json`` (a JSON object).
        turns: Every readable turn, in order.
        problems: Lines of ``turns.jsonl`` that were skipped, and why.
    """

    folder: RecordedFolder
    rel: str
    episode: dict[str, Any]
    turns: list[TurnRecord]
    problems: list[str]

    def get(self, key: str, kind: type | tuple[type, ...]) -> Any:
        """``episode[key]`` when it is of ``kind`` (a header from elsewhere may hold anything), else ``None``."""
        v = self.episode.get(key)
        return v if isinstance(v, kind) else None

    @property
    def first(self) -> int:
        """The first turn number (a branch starts after its parent's turn)."""
        if self.turns:
            return self.turns[0].turn
        turn = (self.get("parent", dict) or {}).get("turn")
        return turn if isinstance(turn, int) and not isinstance(turn, bool) and turn >= 1 else 1

    @property
    def last(self) -> int:
        """The last recorded turn number (``first - 1`` when none was recorded)."""
        return self.turns[-1].turn if self.turns else self.first - 1

    def turn(self, n: int) -> TurnRecord:
        """The turn numbered ``n``.

        Raises:
            RecordedError: 404 when the episode has no such turn.
        """
        for t in self.turns:
            if t.turn == n:
                return t
        have = f"turns {self.first}..{self.last}" if self.turns else "no readable turns"
        raise RecordedError(404, f"turn {n} is not in {self.rel!r} (it has {have})")


def _turn_record(d: Any) -> TurnRecord:
    """A decoded ``turns.jsonl`` line as a :class:`TurnRecord`, its fields' types checked."""
    if not isinstance(d, dict):
        raise ValueError(f"not a JSON object but {type(d).__name__}")
    n = d.get("turn")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"'turn' must be a positive integer, got {n!r:.40}")
    for k in ("call", "feedback"):
        if not isinstance(d.get(k), dict):
            raise ValueError(f"{k!r} must be a JSON object")
    for k in _PATH_FIELDS:
        if d.get(k) is not None and not isinstance(d[k], str):
            raise ValueError(f"{k!r} must be a relative path or null")
    try:
        return TurnRecord.from_dict(d)
    except TypeError as e:  # a required field is missing
        raise ValueError(str(e)) from None


def _episode_rel(rel: str) -> str:
    """``rel`` as the page names an episode: a relative path inside the runs folder (``.``: the folder itself)."""
    with refusals(400, repr(rel)):
        return check_relative(rel, "path").as_posix()


def open_episode(runs: RecordedFolder, rel: str) -> RecordedEpisode:
    """The episode folder ``rel`` inside ``runs``, with its header and turns.

    Raises:
        RecordedError: 400 for a path that is absolute, holds ``..`` or leads out through a link;
            404 when it holds no episode; 422 when ``episode.json`` or ``turns.jsonl`` is refused
            (not JSON, not an object, over a size limit, more turns than allowed).
    """
    rel = _episode_rel(rel)
    with refusals(400, rel):
        real = runs.path(rel, "episode folder", must_exist=False)
    if not real.is_dir() or not (real / EPISODE_FILE).exists():
        raise RecordedError(404, f"{rel!r} holds no recorded episode ({EPISODE_FILE} is missing)")
    with refusals(422, rel):
        folder = runs.subfolder(rel)
        episode = folder.read_json(EPISODE_FILE, "episode header")
        if not isinstance(episode, dict):
            raise RecordedError(422, f"{folder.name(EPISODE_FILE)}: not a JSON object but {type(episode).__name__}")
        turns, problems = [], []
        # a turns file that leads out is refused, not taken for a missing one
        if folder.path(TURNS_FILE, "turns file", must_exist=False).exists():
            folder.file(TURNS_FILE, "turns file", MAX_TURNS_FILE_BYTES)
            for i, d in folder.read_jsonl(TURNS_FILE, folder.limits.turns):
                if isinstance(d, Exception):  # not JSON, or a line over the limit: 'FILE: line N: reason'
                    problems.append(f"skipped {' '.join(str(d).split())}")
                    continue
                try:
                    turns.append(_turn_record(d))
                except ValueError as e:
                    problems.append(f"skipped {folder.name(TURNS_FILE)}: line {i}: {' '.join(str(e).split())}")
        else:
            problems.append(f"{TURNS_FILE} is missing; the episode has no turns")
    return RecordedEpisode(folder, rel, episode, turns, problems)


def list_episodes(root: str | Path) -> list[dict[str, Any]]:
    """Every readable episode folder under ``root`` (newest first), with task, pilot, turns and verdict.

    Folders that cannot be read are left out; linked folders are not followed.
    """
    try:
        runs = runs_folder(root)
    except RecordedError:
        return []
    found = []
    for f in runs.walk(EPISODE_FILE):
        with contextlib.suppress(OSError):
            found.append(((runs.root / f).stat().st_mtime, PurePosixPath(f).parent.as_posix()))
    found.sort(reverse=True)
    out = []
    for _, rel in found[:MAX_LISTED]:
        try:
            ep = open_episode(runs, rel)
        except RecordedError:  # an unreadable folder is left out of the list, not fatal
            continue
        outcome = ep.get("outcome", dict) or {}
        out.append(
            {
                "path": rel,
                "task": ep.get("task", str),
                "init": ep.get("init_index", int),
                "pilot": (ep.get("pilot", dict) or {}).get("name"),
                "turns": len(ep.turns),
                "success": outcome.get("success") if isinstance(outcome.get("success"), bool) else None,
                "status": ep.get("status", str) or "unknown",
                "parent": ep.get("parent", dict),
            }
        )
    return out


def read_episode(root: str | Path, rel: str) -> dict[str, Any]:
    """Header and turns (call, feedback, prompt, pilot words) of one recorded episode.

    Raises:
        RecordedError: See :func:`open_episode`.
    """
    ep = open_episode(runs_folder(root), rel)
    turns = [
        {
            "turn": r.turn,
            "call": r.call,
            "feedback": r.feedback,
            "prompt": r.prompt,
            "pilot_output": r.pilot_output,
            "usage": r.usage,
            "has_canvas": bool(r.canvas),
            "has_state": bool(r.state),
        }
        for r in ep.turns
    ]
    header = {k: ep.episode.get(k) for k in ("task", "init_index", "instruction", "pilot", "outcome", "status")}
    header["parent"] = ep.get("parent", dict)
    return {"path": ep.rel, "episode": header, "turns": turns, "problems": ep.problems}


def recorded_file(ep: RecordedEpisode, rel: str | None, what: str, limit: int) -> str:
    """``rel``, a path named inside ``ep``, checked: inside the episode folder, a regular file, at most ``limit``.

    Returns the same relative path, for the folder's readers.

    Raises:
        RecordedError: 404 when it is not recorded or missing; 422 when it is refused (absolute,
            ``..``, a link out, not a regular file, over ``limit``).
    """
    if not rel:
        raise RecordedError(404, f"{ep.rel!r} records no {what}")
    with refusals(422, ep.folder.name(rel)):
        real = ep.folder.path(rel, what, must_exist=False)
    if not os.path.lexists(real):
        raise RecordedError(404, f"{ep.folder.name(rel)}: {what} is missing")
    with refusals(422, ep.folder.name(rel)):
        ep.folder.file(rel, what, limit)
    return rel


def canvas_image(root: str | Path, rel: str, turn: int) -> tuple[bytes, str]:
    """The Canvas image of ``turn`` of a recorded episode, checked to decode, and its media type.

    Raises:
        RecordedError: 404 when the episode, the turn or its Canvas is missing; 422 when the Canvas
            is refused (a path leading out, corrupt, over the image limits).
    """
    ep = open_episode(runs_folder(root), rel)
    rec = ep.turn(turn)
    limits = ep.folder.limits
    path = recorded_file(ep, rec.canvas, f"Canvas of turn {turn}", limits.image_bytes)
    with refusals(422, ep.folder.name(path)):
        data = ep.folder.read_bytes(path, "Canvas", limits.image_bytes)
        im = decode_image(data, ep.folder.name(path), limits)
    return data, Image.MIME.get(im.format or "", "application/octet-stream")
