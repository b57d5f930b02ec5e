"""Errors of skill evolution."""

from __future__ import annotations

from waa.skills.errors import SkillError


class EvolutionError(SkillError):
    """Learning could not run (bad library path, unreadable demonstrations, bad settings)."""
