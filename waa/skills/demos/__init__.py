"""Demonstrations from our traces (scripted, agent, Canvas-GUI human) and LIBERO / robomimic HDF5 files.

``read_demonstrations(path)`` takes an episode folder, an ``.hdf5`` file, or a folder holding
either (searched recursively) and returns every demonstration found, in path order.
"""

from __future__ import annotations

from pathlib import Path

from waa.skills.demos.errors import DemoError
from waa.skills.demos.hdf5 import axis_angle_to_quat, read_hdf5
from waa.skills.demos.trace import read_trace
from waa.skills.demos.types import DemoFrame, Demonstration, PrivilegedObs

HDF5_SUFFIXES = (".hdf5", ".h5")


def find_demonstrations(path: str | Path) -> list[Path]:
    """Episode folders and HDF5 files at or under ``path``.

    Raises:
        DemoError: If ``path`` does not exist or holds no demonstration.
    """
    path = Path(path)
    if not path.exists():
        raise DemoError(f"{path} does not exist")
    if path.is_file():
        if path.suffix.lower() in HDF5_SUFFIXES:
            return [path]
        if path.name == "episode.json":
            return [path.parent]
        raise DemoError(f"{path} is neither an episode folder nor an HDF5 file ({', '.join(HDF5_SUFFIXES)})")
    if (path / "episode.json").is_file():
        return [path]
    episodes = {p.parent for p in path.rglob("episode.json")}
    files = {p for p in path.rglob("*") if p.suffix.lower() in HDF5_SUFFIXES and p.is_file()}
    found = sorted(episodes | files)
    if not found:
        raise DemoError(f"{path} holds no episode folder (episode.json) and no HDF5 file")
    return found


def read_demonstrations(path: str | Path, restore: bool = True) -> list[Demonstration]:
    """Every demonstration at or under ``path`` (see the module docstring)."""
    out: list[Demonstration] = []
    for p in find_demonstrations(path):
        out += read_hdf5(p) if p.is_file() else [read_trace(p, restore=restore)]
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
