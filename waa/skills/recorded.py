"""Skill libraries as recorded data: their read limits, the check of a whole folder, reference images.

A library from elsewhere (a colleague's, a paper's) is read like any other recorded data, through
:class:`~waa.traces.recorded.RecordedFolder`: every path a skill names (a reference image, a
calibration) is relative, holds no ``..`` and stays inside the skill's folder after resolving
symlinks; every file read is bounded. What is refused raises
:class:`~waa.traces.errors.RecordedDataError` (``FILE: reason``) and stops the load: a library that
tries to leave its folder or holds something that is no data is not a list of problems to fix but a
reason to read no further. Ordinary authoring mistakes (a missing field, a missing image) stay
:class:`~waa.skills.problems.Problem`\\ s with their line.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from waa.skills.format import MAX_IMAGE_BYTES, Reference, Skill
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import ReadLimits, RecordedFolder, finite

MiB = 1 << 20

#: What one read from a skill library may take: cards and calibrations are small text files, reference
#: images are panel crops (``MAX_IMAGE_BYTES``; 16 MP stops a small PNG that decodes to a huge image).
SKILL_LIMITS = ReadLimits(json_file_bytes=1 * MiB, image_bytes=MAX_IMAGE_BYTES, image_pixels=16_000_000)
#: Visible files one library may hold, and their total size (the content hash reads all of them).
MAX_LIBRARY_FILES = 20_000
MAX_LIBRARY_BYTES = 1024 * MiB


def open_folder(path: str | Path) -> RecordedFolder:
    """``path`` as a skill library or skill folder, read with :data:`SKILL_LIMITS`.

    Raises:
        RecordedDataError: If ``path`` is not a folder.
    """
    return RecordedFolder(path, SKILL_LIMITS)


def check_tree(folder: RecordedFolder) -> None:
    """Refuse a folder in which any entry (hidden ones included) resolves outside it, is no regular file or
    folder (a FIFO, a device), or that is too big.

    A link that stays inside is fine; one that leaves would be followed by every later copy
    (a version snapshot, a staged edit) and read by the content hash, so it is refused here,
    before anything of the library is read.

    Raises:
        RecordedDataError: ``FILE: reason`` for the first link out, or the folder's size over the limits.
    """
    files = total = 0
    for dirpath, dirnames, filenames in os.walk(folder.root, followlinks=False):
        dirnames.sort()
        for name in [*dirnames, *sorted(filenames)]:
            full = Path(dirpath) / name
            rel = full.relative_to(folder.root).as_posix()
            if full.is_symlink() and not folder.inside(full):
                raise RecordedDataError(f"{folder.name(rel)}: a link leading outside {folder.given} is refused")
            if full.exists() and not (full.is_file() or full.is_dir()):  # a FIFO would block every later read
                raise RecordedDataError(f"{folder.name(rel)}: neither a regular file nor a folder; refused")
            if name in filenames and not any(p.startswith(".") for p in rel.split("/")):
                files += 1
                total += full.stat().st_size if full.is_file() else 0
        if files > MAX_LIBRARY_FILES:
            raise RecordedDataError(f"{folder.given}: more than {MAX_LIBRARY_FILES} files; refused")
        if total > MAX_LIBRARY_BYTES:
            raise RecordedDataError(f"{folder.given}: more than {MAX_LIBRARY_BYTES} bytes of files; refused")


def finite_in(value: Any, where: str) -> Any:
    """``value`` unchanged if every number in it is finite; the refusal reads ``WHERE: key.path: nan is not ...``."""
    try:
        return finite(value, "")
    except RecordedDataError as e:
        raise RecordedDataError(f"{where}: {str(e).lstrip('.:').strip()}") from None


def relative_to(folder: RecordedFolder, path: Path) -> str:
    """``path`` (under the folder as given, or under its real path) as the relative path ``folder`` reads it by.

    The path is taken apart by name first, not resolved, so that a link in it is still there for the folder
    to check (and refuse when it leads out).

    Raises:
        RecordedDataError: If ``path`` does not lie under ``folder``.
    """
    for base in (folder.given, folder.root):
        try:
            return Path(path).relative_to(base).as_posix()
        except ValueError:
            continue
    parent = Path(os.path.realpath(Path(path).parent))  # the folder given through another spelling of its path
    try:
        return (parent.relative_to(folder.root) / Path(path).name).as_posix()
    except ValueError:
        raise RecordedDataError(f"{path}: not inside {folder.given}; refused") from None


def reference_rgb(skill: Skill, ref: Reference) -> np.ndarray:
    """The RGB pixels (H, W, 3) of one of ``skill``'s reference images, read through its folder.

    Raises:
        RecordedDataError: If the image left the skill's folder or does not decode within the limits.
    """
    folder = open_folder(skill.folder)
    with folder.open_image(relative_to(folder, ref.image), "reference image") as im:
        return np.asarray(im.convert("RGB"))
