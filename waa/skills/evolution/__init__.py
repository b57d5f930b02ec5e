"""Skill evolution: demonstrations -> Learner -> Editor ⇄ Reviewer -> a versioned library.

``learn(demo_paths, library, learner, editor, reviewer)`` runs it all; each accepted edit is
a new frozen version (:mod:`waa.skills.history`) with its provenance and the calls of every role.
"""

from waa.skills.evolution.candidates import KnowledgeCandidate
from waa.skills.evolution.config import EvolutionConfig
from waa.skills.evolution.edits import EditProposal
from waa.skills.evolution.errors import EvolutionError
from waa.skills.evolution.learn import DemoReport, LearnSummary, learn
from waa.skills.evolution.learner import LearnerResult, learn_candidates
from waa.skills.evolution.review import EditOutcome, review_candidate
from waa.skills.evolution.teaching import learn_from_teaching

__all__ = [
    "DemoReport",
    "EditOutcome",
    "EditProposal",
    "EvolutionConfig",
    "EvolutionError",
    "KnowledgeCandidate",
    "LearnSummary",
    "LearnerResult",
    "learn",
    "learn_candidates",
    "learn_from_teaching",
    "review_candidate",
]
