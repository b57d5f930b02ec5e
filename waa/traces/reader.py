"""Reading an episode folder back: header, turns, Canvas images, simulator states and session snapshots.

Every path named inside the folder is resolved by :class:`~waa.traces.recorded.RecordedFolder`
(inside the folder, no ``..``, no links out, bounded sizes), so a folder from elsewhere can be
opened, reported and exported without reading anything outside it. A writer killed mid-write can
leave a partial last line in ``turns.jsonl``; it is skipped with a warning, as is any other
undecodable line, so every finished turn stays readable.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from waa.models.transcript import image_refs, rebuild_messages
from waa.traces.errors import RecordedDataError, TraceFormatError
from waa.traces.recorded import DEFAULT_LIMITS, ReadLimits, RecordedFolder
from waa.traces.records import EPISODE_FILE, SESSION_ARRAYS_SUFFIX, SESSION_SUFFIX, TURNS_FILE, TurnRecord
from waa.traces.states import load_state

#: What a turn record's path fields must be (``None`` or a string); checked before anything is resolved.
_PATH_FIELDS = ("canvas", "state", "session")


class TraceWarning(UserWarning):
    """A trace was readable only in part (e.g. a crash left a partial last line)."""


def _check_record(d: Any) -> TurnRecord:
    """A decoded line as a turn record, refusing fields of the wrong type (a crafted or damaged line)."""
    if not isinstance(d, dict):
        raise ValueError(f"not a JSON object but {type(d).__name__}")
    n = d.get("turn")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"'turn' must be a positive integer, got {n!r:.40}")
    try:
        rec = TurnRecord.from_dict(d)
    except TypeError as e:  # a required field is missing
        raise ValueError(str(e)) from None
    for name in _PATH_FIELDS:
        v = getattr(rec, name)
        if v is not None and not isinstance(v, str):
            raise ValueError(f"{name!r} must be a relative path or null, got {type(v).__name__}")
    for name in ("call", "feedback", "context", "usage", "timing", "extra"):
        if not isinstance(getattr(rec, name), dict):
            raise ValueError(f"{name!r} must be a JSON object")
    if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in rec.timing.values()):
        raise ValueError("timing values must be numbers of seconds")
    if rec.input is not None and not (isinstance(rec.input, dict) and isinstance(rec.input.get("messages"), list)):
        raise ValueError("input must be an object with a messages list")
    return rec


def _read_turns(folder: RecordedFolder) -> tuple[list[TurnRecord], list[str]]:
    if not os.path.lexists(folder.root / TURNS_FILE):  # a link that leads out is refused below, not missing
        return [], [f"{TURNS_FILE} is missing; the episode has no turns"]
    path = folder.file(TURNS_FILE, "turns file", folder.limits.turns_bytes)
    ends_clean = path.stat().st_size == 0 or _ends_with_newline(path)
    turns: list[TurnRecord] = []
    problems: list[tuple[int, str]] = []
    last = 0
    for i, item in folder.read_jsonl(TURNS_FILE, folder.limits.turns, folder.limits.turns_bytes):
        last = i
        try:
            if isinstance(item, RecordedDataError):
                raise item
            turns.append(_check_record(item))
        except (ValueError, TypeError, RecordedDataError) as e:
            problems.append((i, f"skipped unreadable line {i} of {TURNS_FILE}: {e}"))
    partial = f"skipped a partial last line of {TURNS_FILE}: the writer stopped"
    return turns, [partial if i == last and not ends_clean else text for i, text in problems]


def _ends_with_newline(path: Path) -> bool:
    with open(path, "rb") as f:
        f.seek(-1, 2)
        return f.read(1) == b"\n"


class EpisodeTrace:
    """A read-only view of one episode folder.

    Attributes:
        folder: The episode folder.
        files: Its resolver: every path named inside the trace is read through it.
        episode: The decoded ``episode.json``.
        turns: Every readable turn, in order.
        problems: What could not be read (also emitted as :class:`TraceWarning`).
    """

    def __init__(self, folder: Path, episode: dict[str, Any], turns: list[TurnRecord], problems: list[str]):
        self.folder = folder
        self.episode = episode
        self.turns = turns
        self.problems = problems
        self.files = RecordedFolder(folder)

    @classmethod
    def open(cls, path: str | Path, limits: ReadLimits = DEFAULT_LIMITS) -> EpisodeTrace:
        """Open an episode folder (or its ``episode.json``).

        Raises:
            TraceFormatError: If ``episode.json`` is missing or not a JSON object.
            RecordedDataError: If the folder names a path that leaves it, or holds more than
                ``limits.turns`` turns or a file over its size limit.
        """
        folder = Path(path)
        if folder.name == EPISODE_FILE:
            folder = folder.parent
        if not (folder / EPISODE_FILE).exists() and not (folder / EPISODE_FILE).is_symlink():
            raise TraceFormatError(f"{folder} is not an episode folder: {EPISODE_FILE} is missing")
        files = RecordedFolder(folder, limits)
        episode = files.read_json(EPISODE_FILE, "episode header")
        if not isinstance(episode, dict):
            raise RecordedDataError(f"{files.name(EPISODE_FILE)}: not a JSON object but {type(episode).__name__}")
        turns, problems = _read_turns(files)
        for p in problems:
            warnings.warn(f"{folder}: {p}", TraceWarning, stacklevel=2)
        trace = cls(folder, episode, turns, problems)
        trace.files = files
        return trace

    def __len__(self) -> int:
        return len(self.turns)

    def __iter__(self) -> Iterator[TurnRecord]:
        return iter(self.turns)

    def __getitem__(self, i: int) -> TurnRecord:
        return self.turns[i]

    def turn(self, n: int) -> TurnRecord:
        """The turn with 1-based number ``n``."""
        for t in self.turns:
            if t.turn == n:
                return t
        raise KeyError(f"turn {n} is not in {self.folder} (it has {len(self.turns)} readable turns)")

    @property
    def status(self) -> str:
        """``running`` (possibly killed), ``finished`` or ``crashed``."""
        return self.episode.get("status", "unknown")

    @property
    def success(self) -> bool | None:
        """The benchmark's verdict, ``None`` while unknown."""
        return (self.episode.get("outcome") or {}).get("success")

    def canvas_path(self, turn: TurnRecord) -> Path | None:
        """The real path of a turn's Canvas, inside the folder (``None`` if the turn had none).

        Raises:
            RecordedDataError: If the recorded path leaves the folder or the file is missing.
        """
        return self.files.file(turn.canvas, "Canvas", self.files.limits.image_bytes) if turn.canvas else None

    def load_canvas(self, turn: TurnRecord) -> Image.Image | None:
        """The Canvas image of a turn (``None`` if the turn had none)."""
        if not turn.canvas:
            return None
        return self.files.open_image(turn.canvas, f"Canvas of turn {turn.turn}").convert("RGB")

    def _state(self, rel: Any, what: str) -> dict[str, Any]:
        if not isinstance(rel, str):
            raise RecordedDataError(f"{self.files.name(EPISODE_FILE)}: {what} must be a relative path, got {rel!r}")
        real = self.files.file(rel, what)
        return load_state(real, self.files.limits)

    def load_state(self, turn: TurnRecord) -> dict[str, Any] | None:
        """The simulator snapshot of a turn, for ``World.set_state`` (``None`` if not recorded)."""
        return self._state(turn.state, f"simulator state of turn {turn.turn}") if turn.state else None

    def load_final_state(self) -> dict[str, Any] | None:
        """The simulator state after the last turn (``None`` for an unfinished episode or an older trace)."""
        rel = self.episode.get("final_state")
        return self._state(rel, "final simulator state") if rel else None

    def load_session(self, rel: Any) -> tuple[Any, dict[str, np.ndarray]]:
        """A harness session snapshot: its JSON document and its arrays (decoded by :mod:`waa.harness.snapshot`).

        Raises:
            RecordedDataError: For a pickle snapshot (refused: only branching needs it), a path that
                leaves the folder, or a document / array file that does not read.
        """
        if not isinstance(rel, str) or not rel.endswith(SESSION_SUFFIX):
            name = self.files.name(rel) if isinstance(rel, str) else repr(rel)
            raise RecordedDataError(
                f"{name}: session snapshots in executable formats (pickle) are no longer read; this folder can "
                "still be opened, reported and exported, but not branched from"
            )
        doc = self.files.read_json(rel, "session snapshot")
        arrays_rel = rel[: -len(SESSION_SUFFIX)] + SESSION_ARRAYS_SUFFIX
        arrays = self.files.load_npz(arrays_rel, "session arrays") if self.files.exists(arrays_rel) else {}
        return doc, arrays

    def image_bytes(self, rel: str) -> bytes:
        """The bytes of an image the trace names (a ``waa-image:`` reference), checked to decode as one."""
        return self.files.image_bytes(rel, "recorded image")

    def resolve_messages(self, messages: list[dict[str, Any]], images: bool = True) -> list[dict[str, Any]]:
        """Recorded messages as they were sent: system prompts from ``prompts``, images as ``data:`` URLs.

        Args:
            messages: A turn's ``input["messages"]`` or a model call's ``messages``.
            images: Also replace ``waa-image:`` references by the exact bytes (else keep the references).

        Raises:
            TraceFormatError: For a prompt reference missing from ``episode.json``, a message that is not
                an object, more image references than the limit, or an image path that leaves the folder.
        """
        if not isinstance(messages, list) or not all(isinstance(m, dict) for m in messages):
            raise TraceFormatError(f"{self.folder}: recorded messages must be a list of objects")
        prompts = self.episode.get("prompts") or {}
        out = []
        for m in messages:
            content = m.get("content")
            if isinstance(content, dict) and "$ref" in content:
                if not isinstance(content["$ref"], str) or content["$ref"] not in prompts:
                    raise TraceFormatError(f"{self.folder}: prompt {content['$ref']!r} is not in episode.json")
                m = {**m, "content": prompts[content["$ref"]]}
            out.append(m)
        refs = image_refs(out)
        if len(refs) > self.files.limits.image_refs:
            raise RecordedDataError(
                f"{self.files.name(TURNS_FILE)}: {len(refs)} image references in one request, "
                f"over the limit of {self.files.limits.image_refs}"
            )
        return rebuild_messages(out, self.image_bytes) if images else out

    def tools(self, ref: str | None) -> list[dict[str, Any]] | None:
        """The ``tools`` list stored under ``ref`` in ``episode.json``."""
        return None if ref is None else (self.episode.get("tool_sets") or {}).get(ref)

    def turn_messages(self, turn: TurnRecord, images: bool = True) -> list[dict[str, Any]]:
        """The main-agent request of ``turn`` (exactly as sent, or as rendered for a non-model pilot).

        Raises:
            TraceFormatError: For a trace written before inputs were recorded.
        """
        if not turn.input:
            raise TraceFormatError(f"{self.folder}: turn {turn.turn} has no recorded input (trace format < 2)")
        return self.resolve_messages(turn.input["messages"], images)
