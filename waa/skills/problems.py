"""One validation problem, located by file and line."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Problem:
    """Something wrong in a skill file.

    Attributes:
        path: The file (or folder) at fault.
        line: 1-based line in ``path``; ``0`` when the problem concerns the whole file.
        message: What is wrong and how to fix it.
    """

    path: Path
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: {self.message}" if self.line else f"{self.path}: {self.message}"
