"""Demonstrations from our traces (scripted, agent, Canvas-GUI human) and LIBERO / robomimic HDF5 files.

``read_demonstrations(path)`` takes an episode folder, an ``.hdf5`` file, or a folder holding
either (searched recursively) and returns every demonstration found, in path order.

A demonstration from elsewhere is data: it is found and read through
:class:`~waa.traces.recorded.RecordedFolder` (no link out of the given folder is followed, every path
a file names stays inside, reads are bounded) and nothing in it is executed.
"""

from __future__ import annotations

from pathlib import Path, PurePosixPath

from waa.skills.demos.errors import DemoError
from waa.skills.demos.hdf5 import axis_angle_to_quat, read_hdf5
from waa.skills.demos.trace import read_trace
from waa.skills.demos.types import DemoFrame, Demonstration, PrivilegedObs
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


def read_demonstrations(path: str | Path, restore: bool = True) -> list[Demonstration]:
    """Every demonstration at or under ``path`` (see the module docstring).

    An HDF5 file is read inside ``path`` (or, for a file argument, its folder): its external links and
    virtual-dataset sources must stay there. An episode folder is read inside itself.

    Raises:
        DemoError: For a demonstration that cannot be read or is refused (``FILE: reason``).
    """
    path = Path(path)
    root = _root(path) if path.exists() else None
    out: list[Demonstration] = []
    for p in find_demonstrations(path):
        out += read_hdf5(p, folder=root) if p.is_file() else [read_trace(p, restore=restore)]
    return out


__all__ = [
    "DemoError",
    "DemoFrame",
    "Demonstration",
    "PrivilegedObs",
    "axis_angle_to_quat",
    "find_demonstrations",
    "read_demonstrations",
    "read_hdf5",
    "read_trace",
]
