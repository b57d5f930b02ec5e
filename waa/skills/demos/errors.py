"""Errors of the demonstration readers."""

from __future__ import annotations

from waa.skills.errors import SkillError


class DemoError(SkillError):
    """A demonstration could not be read (missing file, unknown layout, bad values)."""
