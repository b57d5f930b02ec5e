"""The Learner: knowledge candidates from one demonstration, citing its frames.

It sees the demonstration's segments, its action log, key frames and the harness's action
vocabulary, and never the existing skill text: its function takes no library at all, so new
evidence is not steered by earlier conclusions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from waa.models.client import ChatBackend
from waa.models.prompts import load_prompt
from waa.skills.demos.types import Demonstration
from waa.skills.evolution.candidates import KnowledgeCandidate, check_candidates
from waa.skills.evolution.config import EvolutionConfig
from waa.skills.evolution.evidence import action_log, frame_parts, key_frames, segment_text, vocabulary
from waa.skills.evolution.replies import Conversation
from waa.skills.segment import Segment


@dataclass
class LearnerResult:
    """What the Learner produced for one demonstration.

    Attributes:
        candidates: The accepted candidates (empty when the replies stayed malformed).
        frames: The frames shown as images.
        problems: The problems of the last reply, when no usable answer came.
        conversation: The Learner's context (messages and replies).
    """

    candidates: list[KnowledgeCandidate] = field(default_factory=list)
    frames: list[int] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    conversation: Conversation | None = None


def _header(demo: Demonstration) -> str:
    verdict = {True: "succeeded", False: "failed", None: "has no recorded verdict"}[demo.success]
    return (
        f"TASK: {demo.instruction}\nDEMONSTRATION {demo.name} (source {demo.source}, pilot {demo.pilot}); "
        f"the benchmark says it {verdict}.\nFrames: {demo.frames[0].index}-{demo.frames[-1].index}."
    )


def learner_messages(demo: Demonstration, segments: list[Segment], backend: ChatBackend, cfg: EvolutionConfig):
    """System prompt and the user content for one demonstration; returns (system, content, frames)."""
    frames = key_frames(demo, segments, cfg.max_frames)
    text = "\n\n".join(
        part
        for part in (
            _header(demo),
            "SEGMENTS\n" + segment_text(segments),
            ("ACTIONS\n" + action_log(demo)) if action_log(demo) else "",
            f"Extract at most {cfg.max_candidates} knowledge candidates. The images follow.",
        )
        if part
    )
    content = [{"type": "text", "text": text}, *frame_parts(demo, frames, backend)]
    return load_prompt("learner", vocabulary=vocabulary()), content, frames


def learn_candidates(
    demo: Demonstration, segments: list[Segment], backend: ChatBackend, cfg: EvolutionConfig
) -> LearnerResult:
    """Ask the Learner for candidates from ``demo`` (malformed replies corrected, then given up).

    Raises:
        EndpointError: When the endpoint fails.
    """
    system, content, frames = learner_messages(demo, segments, backend, cfg)
    conv = Conversation(backend, [{"role": "system", "content": system}])
    allowed = set(demo.frame_indices)
    result = LearnerResult(frames=frames, conversation=conv)

    def validate(obj: dict) -> list[str]:
        cands, problems = check_candidates(obj, allowed, cfg.max_candidates)
        result.candidates = cands if not problems else []
        return problems

    if conv.ask(content, validate, cfg.max_corrections) is None:
        result.candidates, result.problems = [], conv.problems[-1] if conv.problems else []
    for c in result.candidates:
        c.demonstration = demo.name
    return result
