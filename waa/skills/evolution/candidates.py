"""Knowledge candidates: what the Learner extracts from one demonstration, each citing its frames."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

KINDS = ("procedure", "recovery", "check")
GUIDANCE_KEYS = ("approach", "align", "verify", "recover")
MAX_TEXT = 600


@dataclass
class KnowledgeCandidate:
    """One piece of procedural knowledge, not yet in the library.

    Attributes:
        id: Unique within its demonstration (``c1`` ...).
        kind: ``procedure``, ``recovery`` or ``check``.
        title: A few words.
        applies_when: When it applies, from what is visible.
        relations: The relations between gripper, object and target the demonstration establishes.
        guidance: Text per procedure phase (``approach``, ``align``, ``verify``, ``recover``), any subset.
        outcome_checks: Observable checks that the step worked.
        source_frames: Frames of the demonstration that show it (at least one).
        demonstration: Name of the source demonstration.
        contrast: Teaching only: ``{"relation", "failed", "corrected"}``.
    """

    id: str
    kind: str
    title: str
    applies_when: str
    relations: list[str]
    guidance: dict[str, str]
    outcome_checks: list[str]
    source_frames: list[int]
    demonstration: str = ""
    contrast: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _texts(raw: Any, key: str, problems: list[str], where: str) -> list[str]:
    v = raw.get(key, [])
    if not isinstance(v, list) or not all(isinstance(x, str) and x.strip() for x in v):
        problems.append(f"{where}: '{key}' must be a list of non-empty strings")
        return []
    return [" ".join(x.split()) for x in v]


def check_candidate(raw: Any, i: int, frames: set[int], teaching: bool) -> tuple[KnowledgeCandidate | None, list[str]]:
    """One candidate object; problems name the field and what to write instead."""
    where = f"candidates[{i}]"
    if not isinstance(raw, dict):
        return None, [f"{where} must be an object"]
    problems: list[str] = []
    for key in ("title", "applies_when"):
        v = raw.get(key)
        if not isinstance(v, str) or not v.strip():
            problems.append(f"{where}: '{key}' must be a non-empty string")
        elif len(v) > MAX_TEXT:
            problems.append(f"{where}: '{key}' is {len(v)} characters; at most {MAX_TEXT}")
    kind = raw.get("kind")
    if kind not in KINDS:
        problems.append(f"{where}: 'kind' must be one of {', '.join(KINDS)} (got {kind!r})")
    guidance = raw.get("guidance")
    if not isinstance(guidance, dict) or not guidance:
        problems.append(f"{where}: 'guidance' must be an object with some of {', '.join(GUIDANCE_KEYS)}")
        guidance = {}
    bad = [k for k, v in guidance.items() if k not in GUIDANCE_KEYS or not isinstance(v, str) or not v.strip()]
    if bad:
        problems.append(f"{where}: guidance keys must be {', '.join(GUIDANCE_KEYS)} with text values (bad: {bad})")
    src = raw.get("source_frames")
    if not isinstance(src, list) or not src or not all(isinstance(f, int) and not isinstance(f, bool) for f in src):
        problems.append(f"{where}: 'source_frames' must be a non-empty list of frame numbers")
        src = []
    unknown = sorted(set(src) - frames)
    if unknown:
        problems.append(f"{where}: source frames {unknown} are not frames of the demonstration ({sorted(frames)})")
    relations = _texts(raw, "relations", problems, where)
    checks = _texts(raw, "outcome_checks", problems, where)
    contrast = raw.get("contrast") or {}
    if teaching and (
        not isinstance(contrast, dict) or not all(contrast.get(k) for k in ("relation", "failed", "corrected"))
    ):
        problems.append(
            f"{where}: 'contrast' must give 'relation', 'failed' and 'corrected' (the relation behind the difference)"
        )
    if problems:
        return None, problems
    cand = KnowledgeCandidate(
        id=str(raw.get("id") or f"c{i + 1}"),
        kind=str(kind),
        title=" ".join(raw["title"].split()),
        applies_when=" ".join(raw["applies_when"].split()),
        relations=relations,
        guidance={k: " ".join(v.split()) for k, v in guidance.items()},
        outcome_checks=checks,
        source_frames=sorted(set(src)),
        contrast={k: str(v) for k, v in contrast.items()} if isinstance(contrast, dict) else {},
    )
    return cand, []


def check_candidates(
    obj: dict[str, Any], frames: set[int], limit: int, teaching: bool = False
) -> tuple[list[KnowledgeCandidate], list[str]]:
    """The ``candidates`` list of a Learner reply, with every problem found."""
    raw = obj.get("candidates")
    if not isinstance(raw, list):
        return [], ["the reply must be an object with a 'candidates' list"]
    if len(raw) > limit:
        return [], [f"{len(raw)} candidates; give at most {limit}, the best supported ones"]
    out, problems = [], []
    for i, r in enumerate(raw):
        c, p = check_candidate(r, i, frames, teaching)
        problems += p
        if c is not None:
            out.append(c)
    ids = [c.id for c in out]
    if len(set(ids)) != len(ids):
        problems.append(f"candidate ids must be unique (got {ids})")
    return out, problems
