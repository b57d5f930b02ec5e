"""Human teaching: a failed agent attempt and a human correction branched from the same state.

The Learner sees both, from the branch point on, and names the relation (contact location,
alignment direction, release timing ...) that explains why one failed and the other worked; its
recovery candidates then pass through the same Editor ⇄ Reviewer loop as any other.
"""

from __future__ import annotations

from pathlib import Path

from waa.models.client import ChatBackend
from waa.models.prompts import load_prompt
from waa.skills.demos.types import Demonstration
from waa.skills.evolution.candidates import check_candidates
from waa.skills.evolution.config import EvolutionConfig
from waa.skills.evolution.evidence import action_log, frame_parts, key_frames, segment_text, vocabulary
from waa.skills.evolution.learner import LearnerResult
from waa.skills.evolution.replies import Conversation
from waa.skills.segment import segment


def branch_turn(correction: Demonstration, attempts: list[Demonstration]) -> tuple[Demonstration, int] | None:
    """The attempt ``correction`` was branched from, and the turn, when it is among ``attempts``."""
    parent = correction.parent or {}
    run_dir, turn = parent.get("run_dir"), parent.get("turn")
    if not run_dir or not isinstance(turn, int):
        return None
    # the parent is recorded as given when branching: relative to that shell, or to the correction's folder
    given = Path(run_dir)
    wanted = {given.resolve(), (Path(correction.path).parent / given).resolve()}
    others = [a for a in attempts if a is not correction]
    for a in others:
        if Path(a.path).resolve() in wanted:
            return a, turn
    same_name = [a for a in others if Path(a.path).name == given.name]
    return (same_name[0], turn) if len(same_name) == 1 else None


def learn_from_teaching(
    attempt: Demonstration, correction: Demonstration, turn: int, backend: ChatBackend, cfg: EvolutionConfig
) -> LearnerResult:
    """Recovery candidates from the contrast of ``attempt`` (failed) and ``correction`` (from ``turn`` on).

    Raises:
        EndpointError: When the endpoint fails.
    """
    tail = [f for f in attempt.frames if f.index >= turn]
    failed = Demonstration(
        attempt.source,
        attempt.path,
        attempt.name,
        attempt.instruction,
        tail or attempt.frames,
        attempt.task,
        attempt.pilot,
        attempt.success,
        attempt.privileged_sources,
        image_loader=attempt.image_loader,
    )
    seg_a, seg_c = segment(failed), segment(correction)
    half = max(1, cfg.max_frames // 2)
    frames_a, frames_c = key_frames(failed, seg_a, half), key_frames(correction, seg_c, half)
    text = (
        f"TASK: {attempt.instruction}\nHUMAN TEACHING. The agent's ATTEMPT {attempt.name} "
        f"(pilot {attempt.pilot}) failed; a person took over from the same state at turn {turn} and the "
        f"CORRECTION {correction.name} (pilot {correction.pilot}) "
        f"{'succeeded' if correction.success else 'did not reach the goal either'}.\n\n"
        f"ATTEMPT from turn {turn}: SEGMENTS\n{segment_text(seg_a)}\nACTIONS\n{action_log(failed)}\n\n"
        f"CORRECTION: SEGMENTS\n{segment_text(seg_c)}\nACTIONS\n{action_log(correction)}\n\n"
        "Contrast the two: which relation (contact location, alignment direction, release timing, approach "
        "height ...) explains the different outcomes? Give recovery guidance as candidates of kind "
        "'recovery', each with 'contrast' filled in; 'source_frames' are CORRECTION frames. "
        f"At most {cfg.max_candidates} candidates. ATTEMPT images first, then CORRECTION images."
    )
    content = [{"type": "text", "text": text}]
    content += frame_parts(failed, frames_a, backend, "ATTEMPT FRAME")
    content += frame_parts(correction, frames_c, backend, "CORRECTION FRAME")
    conv = Conversation(backend, [{"role": "system", "content": load_prompt("learner", vocabulary=vocabulary())}])
    result = LearnerResult(frames=frames_c, conversation=conv)
    allowed = set(correction.frame_indices)

    def validate(obj: dict) -> list[str]:
        cands, problems = check_candidates(obj, allowed, cfg.max_candidates, teaching=True)
        result.candidates = cands if not problems else []
        return problems

    if conv.ask(content, validate, cfg.max_corrections) is None:
        result.candidates, result.problems = [], conv.problems[-1] if conv.problems else []
    for c in result.candidates:
        c.demonstration = correction.name
    return result
