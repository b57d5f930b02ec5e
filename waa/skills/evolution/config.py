"""Settings of one learning run (pure data)."""

from __future__ import annotations

from dataclasses import dataclass

from waa.skills.evolution.errors import EvolutionError


@dataclass(frozen=True)
class EvolutionConfig:
    """Bounds of the Learner, Editor and Reviewer.

    Attributes:
        max_rounds: Editor -> Reviewer rounds per candidate (K); without acceptance the edit is deferred.
        max_corrections: Replies a role may send back corrected after a malformed answer.
        max_candidates: Knowledge candidates kept per demonstration.
        max_frames: Demonstration frames shown (as images) to the Learner.
        max_evidence_images: Source frames shown to the Editor and the Reviewer per candidate.
        max_reference_images: Existing reference images shown to the Editor per candidate.
    """

    max_rounds: int = 3
    max_corrections: int = 2
    max_candidates: int = 4
    max_frames: int = 8
    max_evidence_images: int = 4
    max_reference_images: int = 4

    def __post_init__(self) -> None:
        for name in ("max_rounds", "max_candidates", "max_frames"):
            if getattr(self, name) < 1:
                raise EvolutionError(f"{name} must be >= 1, got {getattr(self, name)}")
        for name in ("max_corrections", "max_evidence_images", "max_reference_images"):
            if getattr(self, name) < 0:
                raise EvolutionError(f"{name} must be >= 0, got {getattr(self, name)}")
