"""An episode folder from elsewhere, opened for the skills room: every file it names read through its folder.

:class:`~waa.traces.reader.EpisodeTrace` decodes the header and the turn records; what a turn names
(its Canvas image, the calibration beside it, its simulator state) is resolved here by the episode's
:class:`~waa.traces.recorded.RecordedFolder`: relative, no ``..``, no link out, bounded.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from PIL import Image

from waa.skills.recorded import finite_in
from waa.traces.errors import RecordedDataError
from waa.traces.reader import EpisodeTrace
from waa.traces.recorded import RecordedFolder, check_relative
from waa.traces.records import EPISODE_FILE, TURNS_FILE, TurnRecord
from waa.traces.states import load_state

#: Largest ``turns.jsonl`` read (the reader holds it in memory); ~5,000 turns of 200 KB.
MAX_TURNS_BYTES = 1 << 30


@dataclass
class RecordedEpisode:
    """An episode folder and its decoded trace.

    Attributes:
        folder: Resolves every path the trace names.
        trace: The decoded header and turns.
    """

    folder: RecordedFolder
    trace: EpisodeTrace

    def named(self, turn: TurnRecord, rel: str, what: str) -> str:
        """``rel`` (a path ``turn`` names) checked to stay inside the folder; the refusal names the turn.

        Raises:
            RecordedDataError: ``.../turns.jsonl: turn N: reason`` for an absolute path, a ``..`` or a link out.
        """
        try:
            check_relative(rel, what)
            self.folder.path(rel, what, must_exist=False)
        except RecordedDataError as e:
            raise RecordedDataError(f"{self.folder.name(TURNS_FILE)}: turn {turn.turn}: {e}") from None
        return rel

    def canvas(self, turn: TurnRecord) -> Image.Image | None:
        """The Canvas of ``turn`` as RGB (``None`` if it recorded none).

        Raises:
            RecordedDataError: If the path leaves the folder or the image is corrupt or over the limits.
        """
        if not turn.canvas:
            return None
        with self.folder.open_image(self.named(turn, turn.canvas, "Canvas"), "Canvas") as im:
            return im.convert("RGB")

    def canvas_sidecar(self, turn: TurnRecord) -> Any | None:
        """The calibration JSON beside the Canvas of ``turn`` (``canvas/turn_NNNN.json``), if there is one."""
        if not turn.canvas:
            return None
        rel = Path(self.named(turn, turn.canvas, "Canvas")).with_suffix(".json").as_posix()
        if not self.folder.path(rel, "Canvas calibration", must_exist=False).is_file():
            return None
        return self.folder.read_json(rel, "Canvas calibration")

    def state(self, turn: TurnRecord) -> dict[str, Any] | None:
        """The simulator snapshot of ``turn`` (``None`` if not recorded), its arrays' declared size bounded."""
        if not turn.state:
            return None
        real = self.folder.file(self.named(turn, turn.state, "simulator state"), "simulator state")
        where = self.folder.name(turn.state)
        try:
            with zipfile.ZipFile(real) as z:
                total = sum(i.file_size for i in z.infolist())
        except (OSError, zipfile.BadZipFile) as e:
            raise RecordedDataError(f"{where}: not a readable simulator state: {e}") from None
        if total > self.folder.limits.array_bytes:
            raise RecordedDataError(
                f"{where}: arrays of {total} bytes, over the limit of {self.folder.limits.array_bytes}"
            )
        return finite_in(load_state(real), where)


def open_episode(path: str | Path) -> RecordedEpisode:
    """The episode folder ``path`` (or the folder of an ``episode.json``).

    Raises:
        TraceFormatError: If it is no episode folder (``episode.json`` missing or not JSON).
        RecordedDataError: If its header or turn records leave the folder or are over their limits.
    """
    path = Path(path)
    if path.name == EPISODE_FILE:
        path = path.parent
    folder = RecordedFolder(path)
    if folder.path(EPISODE_FILE, "episode header", must_exist=False).exists():
        folder.file(EPISODE_FILE, "episode header", folder.limits.json_file_bytes)
    if folder.path(TURNS_FILE, "turn records", must_exist=False).exists():
        folder.file(TURNS_FILE, "turn records", MAX_TURNS_BYTES)
    return RecordedEpisode(folder, EpisodeTrace.open(path))
