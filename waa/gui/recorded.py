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
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

from PIL import Image

from waa.gui.errors import RecordedError
from waa.traces.errors import TraceFormatError
from waa.traces.reader import EpisodeTrace, TraceWarning
from waa.traces.recorded import RecordedFolder, check_relative, decode_image
from waa.traces.records import EPISODE_FILE, TurnRecord

MAX_LISTED = 500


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
    """One episode folder inside the runs folder, read by the traces room's reader.

    Attributes:
        trace: The episode as :class:`~waa.traces.reader.EpisodeTrace` reads it (through its
            :class:`RecordedFolder`: every path its records name is resolved inside the folder).
        rel: Its path relative to the runs folder (what the page names it by).
    """

    trace: EpisodeTrace
    rel: str

    @property
    def folder(self) -> RecordedFolder:
        return self.trace.files

    @property
    def episode(self) -> dict[str, Any]:
        return self.trace.episode

    @property
    def turns(self) -> list[TurnRecord]:
        return self.trace.turns

    @property
    def problems(self) -> list[str]:
        return self.trace.problems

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
    if not real.is_dir() or not os.path.lexists(real / EPISODE_FILE):
        raise RecordedError(404, f"{rel!r} holds no recorded episode ({EPISODE_FILE} is missing)")
    with refusals(422, rel), warnings.catch_warnings():
        warnings.simplefilter("ignore", TraceWarning)  # the page gets them as the episode's problems
        trace = EpisodeTrace.open(real, runs.limits)
    return RecordedEpisode(trace, rel)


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
