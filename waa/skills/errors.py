"""Errors of the skills room."""

from __future__ import annotations

from collections.abc import Sequence

from waa.skills.problems import Problem


class SkillError(Exception):
    """Base class of every skills error."""


class SkillValidationError(SkillError):
    """A skill or library has problems; nothing of it was loaded.

    Attributes:
        problems: Every problem found, each with its file and line.
    """

    def __init__(self, what: str, problems: Sequence[Problem]) -> None:
        self.problems = list(problems)
        lines = "\n".join(f"  {p}" for p in self.problems)
        super().__init__(f"{what}: {len(self.problems)} problem(s); nothing was loaded\n{lines}")


class SkillNotFound(SkillError, KeyError):
    """No skill (or state, or reference) of that name."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class CaptureError(SkillError):
    """A Canvas panel could not be captured from a trace into a state card."""
