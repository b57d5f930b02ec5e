"""Finding the episode folders under the run folders given to ``waa export``."""

from __future__ import annotations

from pathlib import Path

from waa.export.errors import ExportError
from waa.traces.reader import EpisodeTrace
from waa.traces.recorded import RecordedFolder
from waa.traces.records import EPISODE_FILE


def find_episodes(paths: list[str]) -> list[Path]:
    """Every episode folder (one holding ``episode.json``) at or under ``paths``, sorted, without duplicates.

    Folders are walked through :class:`~waa.traces.recorded.RecordedFolder`: a link leading out of
    a given folder is not followed.

    Raises:
        ExportError: If a path does not exist or no episode folder is found.
    """
    found: set[Path] = set()
    for p in map(Path, paths):
        if not p.is_dir():
            raise ExportError(f"{p}: not a folder")
        folder = RecordedFolder(p)
        for rel in folder.walk(EPISODE_FILE):
            found.add((folder.root / rel).parent)
    if not found:
        raise ExportError(f"no episode folders (with {EPISODE_FILE}) under {', '.join(paths)}")
    return sorted(found)


def open_episodes(paths: list[str]) -> list[EpisodeTrace]:
    """The episodes under ``paths``, opened (see :func:`find_episodes`)."""
    return [EpisodeTrace.open(p) for p in find_episodes(paths)]
