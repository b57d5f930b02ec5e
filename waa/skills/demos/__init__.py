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

from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from waa.skills.demos.errors import DemoError
from waa.skills.demos.hdf5 import axis_angle_to_quat, hdf5_demos, read_hdf5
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


@dataclass(frozen=True)
class DemoSource:
    """One demonstration to read: an episode folder, or one demo of an HDF5 file (read when asked, one at a time).

    Attributes:
        path: The episode folder or the HDF5 file.
        key: The file's demo group (``demo_0``); ``None`` for an episode folder.
        task: The registry task of a file's demonstrations (``None``: unknown or none of ours).
        root: The folder the file was found in (its links must stay inside).
    """

    path: Path
    key: str | None = None
    task: str | None = None
    root: RecordedFolder | None = field(default=None, compare=False)

    @property
    def name(self) -> str:
        return f"{self.path.name}#{self.key}" if self.key else self.path.name

    def read(self, restore: bool = True, canvas: bool = True, replayer: Replayer | None = None) -> Demonstration:
        """The demonstration (replayed, for a file with states; see :func:`read_demonstrations`).

        Raises:
            DemoError: If it cannot be read or is refused.
        """
        if self.key is None:
            return read_trace(self.path, restore=restore)
        (demo,) = read_hdf5(
            self.path, folder=self.root, restore=restore, replayer=replayer, canvas=canvas, demos=[self.key]
        )
        return demo


def list_demonstrations(path: str | Path, per_task: int = ALL, quota: TaskQuota | None = None) -> list[DemoSource]:
    """What :func:`read_demonstrations` would read under ``path``, without reading (nor replaying) any of it.

    Raises:
        DemoError: As :func:`find_demonstrations`, or for a file that cannot be opened.
    """
    path = Path(path)
    root = _root(path) if path.exists() else None
    quota = quota or TaskQuota(per_task)
    out: list[DemoSource] = []
    for p in find_demonstrations(path):
        if p.is_file():
            match, keys = hdf5_demos(p, folder=root, quota=quota)
            out += [DemoSource(p, k, match.task, root) for k in keys]
        else:
            out.append(DemoSource(p))
    return out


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
    own = replayer is None
    replayer = replayer or Replayer()
    try:
        return [s.read(restore, canvas, replayer) for s in list_demonstrations(path, per_task, quota)]
    finally:
        if own:
            replayer.close()


__all__ = [
    "ALL",
    "DemoError",
    "DemoFrame",
    "DemoSource",
    "Demonstration",
    "PrivilegedObs",
    "ReplayCanvas",
    "Replayer",
    "TaskQuota",
    "axis_angle_to_quat",
    "find_demonstrations",
    "list_demonstrations",
    "read_demonstrations",
    "read_hdf5",
    "read_trace",
]
