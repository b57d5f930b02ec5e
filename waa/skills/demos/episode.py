"""An episode folder from elsewhere, opened for the skills room.

:class:`~waa.traces.reader.EpisodeTrace` reads the header and the turn records and resolves what
a turn names (its Canvas, its simulator state) through the episode's
:class:`~waa.traces.recorded.RecordedFolder`: relative, no ``..``, no link out, bounded. This adds
what the skills room reads besides (the calibration beside a Canvas) and names the turn in every
refusal, so ``waa skills capture|segment`` say which turn of which episode was refused.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from PIL import Image

from waa.traces.errors import RecordedDataError
from waa.traces.reader import EpisodeTrace
from waa.traces.recorded import RecordedFolder
from waa.traces.records import TURNS_FILE, TurnRecord

T = TypeVar("T")


@dataclass
class RecordedEpisode:
    """An episode folder and its decoded trace.

    Attributes:
        trace: The decoded header and turns (its ``files`` resolve every path the trace names).
    """

    trace: EpisodeTrace

    @property
    def folder(self) -> RecordedFolder:
        return self.trace.files

    def _of_turn(self, turn: TurnRecord, read: Callable[[], T]) -> T:
        try:
            return read()
        except RecordedDataError as e:
            raise RecordedDataError(f"{self.folder.name(TURNS_FILE)}: turn {turn.turn}: {e}") from None

    def canvas_path(self, turn: TurnRecord) -> Path | None:
        """The real path of the Canvas of ``turn``, checked to lie inside the folder (``None`` if none)."""
        return self._of_turn(turn, lambda: self.trace.canvas_path(turn))

    def canvas(self, turn: TurnRecord) -> Image.Image | None:
        """The Canvas of ``turn`` as RGB (``None`` if it recorded none).

        Raises:
            RecordedDataError: If the path leaves the folder or the image is corrupt or over the limits.
        """
        return self._of_turn(turn, lambda: self.trace.load_canvas(turn))

    def canvas_sidecar(self, turn: TurnRecord) -> Any | None:
        """The calibration JSON beside the Canvas of ``turn`` (``canvas/turn_NNNN.json``), if there is one."""
        if not turn.canvas:
            return None
        rel = Path(turn.canvas).with_suffix(".json").as_posix()

        def read() -> Any | None:
            if not self.folder.path(rel, "Canvas calibration", must_exist=False).is_file():
                return None
            return self.folder.read_json(rel, "Canvas calibration")

        return self._of_turn(turn, read)

    def state(self, turn: TurnRecord) -> dict[str, Any] | None:
        """The simulator snapshot of ``turn`` (``None`` if not recorded): bounded, finite, no pickles."""
        return self._of_turn(turn, lambda: self.trace.load_state(turn))


def open_episode(path: str | Path) -> RecordedEpisode:
    """The episode folder ``path`` (or the folder of an ``episode.json``).

    Raises:
        TraceFormatError: If it is no episode folder (``episode.json`` missing or not JSON).
        RecordedDataError: If its header or turn records leave the folder or are over their limits.
    """
    return RecordedEpisode(EpisodeTrace.open(path))
