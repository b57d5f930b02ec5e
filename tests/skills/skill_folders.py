"""Test helpers: a writable copy of shipped skills, a library around it, and edits located by line."""

from __future__ import annotations

import shutil
from pathlib import Path

from waa.skills.library import MANIFEST, builtin_path


def copy_library(tmp: Path, names: tuple[str, ...] = ("stack", "pick_place")) -> Path:
    """A library folder in ``tmp`` holding copies of the expert library's skills (they carry state cards)."""
    root = tmp / "lib"
    root.mkdir()
    (root / MANIFEST).write_text("name: test-lib\nversion: '3'\ndescription: copies of seed skills\n")
    for n in names:
        shutil.copytree(builtin_path("expert") / n, root / n)
    return root


def line_of(path: Path, text: str) -> int:
    """1-based line of the first line of ``path`` containing ``text``."""
    for i, row in enumerate(path.read_text().split("\n"), start=1):
        if text in row:
            return i
    raise AssertionError(f"{text!r} not in {path}")


def replace_in(path: Path, old: str, new: str) -> None:
    s = path.read_text()
    assert old in s, old
    path.write_text(s.replace(old, new, 1))
