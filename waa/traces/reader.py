"""Reading an episode folder back: header, turns, Canvas images and simulator states.

A writer killed mid-write can leave a partial last line in ``turns.jsonl``; it is skipped
with a warning, as is any other undecodable line, so every finished turn stays readable.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from PIL import Image

from waa.models.transcript import rebuild_messages
from waa.traces.errors import TraceFormatError
from waa.traces.records import EPISODE_FILE, TURNS_FILE, TurnRecord
from waa.traces.states import load_state


class TraceWarning(UserWarning):
    """A trace was readable only in part (e.g. a crash left a partial last line)."""


def _read_turns(path: Path) -> tuple[list[TurnRecord], list[str]]:
    if not path.exists():
        return [], [f"{path.name} is missing; the episode has no turns"]
    raw = path.read_bytes()
    lines = raw.split(b"\n")
    ends_clean = raw.endswith(b"\n") or not raw
    turns, problems = [], []
    for i, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        last = i == len(lines)
        try:
            d = json.loads(line.decode("utf-8"))
            if not isinstance(d, dict):
                raise ValueError("not a JSON object")
            turns.append(TurnRecord.from_dict(d))
        except (ValueError, TypeError, UnicodeDecodeError) as e:
            if last and not ends_clean:
                problems.append(f"skipped a partial last line of {path.name} ({len(line)} bytes): the writer stopped")
            else:
                problems.append(f"skipped unreadable line {i} of {path.name}: {e}")
    return turns, problems


class EpisodeTrace:
    """A read-only view of one episode folder.

    Attributes:
        folder: The episode folder.
        episode: The decoded ``episode.json``.
        turns: Every readable turn, in order.
        problems: What could not be read (also emitted as :class:`TraceWarning`).
    """

    def __init__(self, folder: Path, episode: dict[str, Any], turns: list[TurnRecord], problems: list[str]):
        self.folder = folder
        self.episode = episode
        self.turns = turns
        self.problems = problems

    @classmethod
    def open(cls, path: str | Path) -> EpisodeTrace:
        """Open an episode folder (or its ``episode.json``).

        Raises:
            TraceFormatError: If ``episode.json`` is missing or not JSON.
        """
        folder = Path(path)
        if folder.name == EPISODE_FILE:
            folder = folder.parent
        ep_path = folder / EPISODE_FILE
        try:
            episode = json.loads(ep_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise TraceFormatError(f"{folder} is not an episode folder: {EPISODE_FILE} is missing") from None
        except (ValueError, UnicodeDecodeError) as e:
            raise TraceFormatError(f"{ep_path} is not valid JSON: {e}") from e
        turns, problems = _read_turns(folder / TURNS_FILE)
        for p in problems:
            warnings.warn(f"{folder}: {p}", TraceWarning, stacklevel=2)
        return cls(folder, episode, turns, problems)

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
        return self.folder / turn.canvas if turn.canvas else None

    def load_canvas(self, turn: TurnRecord) -> Image.Image | None:
        """The Canvas image of a turn (``None`` if the turn had none)."""
        p = self.canvas_path(turn)
        if p is None:
            return None
        try:
            with Image.open(p) as im:
                return im.convert("RGB")
        except OSError as e:
            raise TraceFormatError(f"cannot read Canvas of turn {turn.turn} ({p}): {e}") from e

    def load_state(self, turn: TurnRecord) -> dict[str, Any] | None:
        """The simulator snapshot of a turn, for ``World.set_state`` (``None`` if not recorded)."""
        return load_state(self.folder / turn.state) if turn.state else None

    def resolve_messages(self, messages: list[dict[str, Any]], images: bool = True) -> list[dict[str, Any]]:
        """Recorded messages as they were sent: system prompts from ``prompts``, images as ``data:`` URLs.

        Args:
            messages: A turn's ``input["messages"]`` or a model call's ``messages``.
            images: Also replace ``waa-image:`` references by the exact bytes (else keep the references).
        """
        prompts = self.episode.get("prompts") or {}
        out = []
        for m in messages:
            content = m.get("content")
            if isinstance(content, dict) and "$ref" in content:
                if content["$ref"] not in prompts:
                    raise TraceFormatError(f"{self.folder}: prompt {content['$ref']} is not in episode.json")
                m = {**m, "content": prompts[content["$ref"]]}
            out.append(m)
        return rebuild_messages(out, self.folder) if images else out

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

    def load_final_state(self) -> dict[str, Any] | None:
        """The simulator state after the last turn (``None`` for an unfinished episode or an older trace)."""
        rel = self.episode.get("final_state")
        return load_state(self.folder / rel) if rel else None
