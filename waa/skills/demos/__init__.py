"""Demonstrations from our traces (scripted, agent, Canvas-GUI human) and LIBERO / robomimic / robosuite HDF5 files.

``read_demonstrations(path)`` takes an episode folder, an ``.hdf5`` file, or a folder holding
either (searched recursively, e.g. a LIBERO-90 dataset folder ``libero_90/<task>_demo.hdf5``) and
returns the demonstrations found, in path order: every one, or ``per_task`` of each task from the
HDF5 files (episode folders are always all read: a teaching pair needs both of its episodes).
Recorded simulator states are restored in our world (:mod:`~waa.skills.demos.hdf5`).

A demonstration from elsewhere is data: it is found and read through
:class:`~waa.traces.recorded.RecordedFolder` (no link out of the given folder is followed, every path
a file names stays inside, reads are bounded) and nothing in it is executed.
"""

from __future__ import annotations

from pathlib import Path, PurePosixPath

from waa.skills.demos.errors import DemoError
from waa.skills.demos.hdf5 import axis_angle_to_quat, read_hdf5
from waa.skills.demos.quota import ALL, TaskQuota
from waa.skills.demos.replay import Replayer
from waa.skills.demos.trace import read_trace
from waa.skills.demos.types import DemoFrame, Demonstration, PrivilegedObs, ReplayCanvas
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder

HDF5_SUFFIXES = (".hdf5", ".h5")


def _root(path: Path) -> RecordedFolder:
    """The folder a demonstration argument is read inside: itself, or the folder of a file."""
    try:
        return RecordedFolder(path if path.is_dir() else path.parent)
    except RecordedDataError as e:
        raise DemoError(str(e)) from None


def find_demonstrations(path: str | Path) -> list[Path]:
    """Episode folders and HDF5 files at or under ``path`` (links out of it are neither followed nor read).

    Raises:
        DemoError: If ``path`` does not exist, holds no demonstration, or is a link out of its folder.
    """
    path = Path(path)
    if not path.exists():
        raise DemoError(f"{path} does not exist")
    root = _root(path)
    if path.is_file():
        try:
            root.file(path.name, "demonstration file")
        except RecordedDataError as e:
            raise DemoError(str(e)) from None
        if path.suffix.lower() in HDF5_SUFFIXES:
            return [path]
        if path.name == "episode.json":
            return [path.parent]
        raise DemoError(f"{path} is neither an episode folder nor an HDF5 file ({', '.join(HDF5_SUFFIXES)})")
    if root.path("episode.json", must_exist=False).is_file():
        return [path]
    found = set()
    for rel in root.walk():
        name = PurePosixPath(rel)
        if name.name == "episode.json":
            found.add(path / name.parent)
        elif name.suffix.lower() in HDF5_SUFFIXES:
            found.add(path / name)
    if not found:
        raise DemoError(f"{path} holds no episode folder (episode.json) and no HDF5 file")
    return sorted(found)


def read_demonstrations(
    path: str | Path,
    restore: bool = True,
    per_task: int = ALL,
    canvas: bool = True,
    quota: TaskQuota | None = None,
    replayer: Replayer | None = None,
) -> list[Demonstration]:
    """The demonstrations at or under ``path`` (see the module docstring).

    An HDF5 file is read inside ``path`` (or, for a file argument, its folder): its external links and
    virtual-dataset sources must stay there. An episode folder is read inside itself.

    Args:
        restore: Restore recorded simulator states in a world of ours (traces and HDF5 files).
        per_task: The most demonstrations of one task taken from HDF5 files (:data:`ALL`: every one).
        canvas: Compose a replayed demonstration's Canvas at every segment boundary.
        quota: Counts taken demonstrations across several calls (default: this call's own, of ``per_task``).
        replayer: The worlds replays run in, shared across calls (default: this call's own).

    Raises:
        DemoError: For a demonstration that cannot be read or is refused (``FILE: reason``).
    """
    path = Path(path)
    root = _root(path) if path.exists() else None
    quota = quota or TaskQuota(per_task)
    own = replayer is None
    replayer = replayer or Replayer()
    out: list[Demonstration] = []
    try:
        for p in find_demonstrations(path):
            if p.is_file():
                out += read_hdf5(p, folder=root, restore=restore, quota=quota, replayer=replayer, canvas=canvas)
            else:
                out.append(read_trace(p, restore=restore))
    finally:
        if own:
            replayer.close()
    return out


__all__ = [
    "ALL",
    "DemoError",
    "DemoFrame",
    "Demonstration",
    "PrivilegedObs",
    "ReplayCanvas",
    "Replayer",
    "TaskQuota",
    "axis_angle_to_quat",
    "find_demonstrations",
    "read_demonstrations",
    "read_hdf5",
    "read_trace",
]
