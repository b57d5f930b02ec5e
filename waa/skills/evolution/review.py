"""The Editor ⇄ Reviewer loop for one candidate: at most K review rounds, then defer.

The Editor (one context per candidate) sees the candidate, its source frames, the library's
skills and a bounded number of their reference images, and proposes add / revise / retire /
defer. Each proposal is staged into a scratch copy of the library and validated; validation
problems go back to the Editor as corrections. The Reviewer (its own context) sees the
candidate, the source frames, the skill as it is and as proposed, and accepts or returns
concrete issues. Only an accepted, valid staged library leaves this module.
"""

from __future__ import annotations

import json
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waa.models.client import ChatBackend
from waa.models.errors import EndpointError
from waa.models.prompts import load_prompt
from waa.skills.demos.types import Demonstration
from waa.skills.errors import SkillError
from waa.skills.evolution.apply import stage_edit
from waa.skills.evolution.candidates import KnowledgeCandidate
from waa.skills.evolution.config import EvolutionConfig
from waa.skills.evolution.edits import EditProposal, check_proposal
from waa.skills.evolution.evidence import frame_parts
from waa.skills.evolution.replies import Conversation
from waa.skills.format import Reference, Skill
from waa.skills.library import SkillLibrary
from waa.skills.recorded import reference_rgb


@dataclass
class EditOutcome:
    """What became of one candidate.

    Attributes:
        status: ``accepted`` or ``deferred``.
        operation: The accepted operation (``add`` / ``revise`` / ``retire``), else ``defer``.
        proposal: The last proposal (``None`` when the Editor never gave a usable one).
        staged: The validated library with the edit applied (accepted only; the caller commits or removes it).
        version: The version the staged library carries.
        rounds: One entry per review round: the proposal and the Reviewer's verdict and issues.
        reason: Why it was deferred.
    """

    status: str
    operation: str = "defer"
    proposal: EditProposal | None = None
    staged: Path | None = None
    version: str | None = None
    rounds: list[dict[str, Any]] = field(default_factory=list)
    reason: str = ""


def skill_text(skill: Skill) -> str:
    """A skill as the roles read it: text, then its state cards."""
    rows = [skill.text, "STATE CARDS"]
    for card in skill.states.values():
        rows.append(f"- {card.id}: {card.holds}")
        rows += [f"    check: {c}" for c in card.checks]
        rows += [f"    image {r.id} ({r.polarity}): {r.caption}" for r in card.references]
    return "\n".join(rows)


def proposal_text(p: EditProposal, existing: Skill | None) -> str:
    """A proposal as the Reviewer reads it."""
    if p.operation == "retire":
        return f"RETIRE skill {p.skill}: {p.rationale} (evidence frames {p.evidence_frames})"
    rows = [f"{p.operation.upper()} skill {p.skill}", f"description: {p.description}", f"when_to_use: {p.when_to_use}"]
    if existing is not None and p.when_to_use != existing.when_to_use:
        rows.append(f"applicability changed; the Editor's reason: {p.applicability_change or '(none given)'}")
    rows += [f"## {k}\n{v}" for k, v in p.sections.items()]
    for s in p.states:
        refs = ", ".join(
            f"frame {r['frame']} {r.get('polarity', 'positive')}: {r.get('caption', '')}" for r in s.references
        )
        rows.append(f"state {s.id}: {s.holds}; checks: {'; '.join(s.checks)}; references: {refs or 'none'}")
    rows.append(f"rationale: {p.rationale}; evidence frames {p.evidence_frames}")
    return "\n".join(rows)


def _words(text: str) -> set[str]:
    return {w for w in re.findall(r"[a-z]{4,}", text.lower())}


def related_references(
    library: SkillLibrary, cand: KnowledgeCandidate, limit: int
) -> list[tuple[str, Skill, Reference]]:
    """Reference images of the skills closest in words to the candidate: (label, skill, reference)."""
    words = _words(f"{cand.title} {cand.applies_when}")
    ranked = sorted(library.skills.values(), key=lambda s: -len(words & _words(f"{s.name} {s.description}")))
    out = []
    for s in ranked:
        for rid, (_card, ref) in s.references().items():
            out.append((f"{s.name}/{rid} ({ref.polarity})", s, ref))
    return out[:limit]


def canvas_panels(demo: Demonstration, frames: list[int]) -> list[str] | None:
    """Panel names recorded with the Canvas of ``frames`` (``None`` when none was recorded)."""
    names: list[str] = []
    for i in frames:
        cal = demo.frame(i).calibration if i in demo.frame_indices else None
        names += [str(p.get("name")) for p in (cal or {}).get("panels") or []]
    return list(dict.fromkeys(names)) or None


def _editor_content(cand, demo, library, backend, cfg) -> list[dict[str, Any]]:
    texts = "\n\n".join(skill_text(s) for s in library.skills.values()) or "(the library is empty)"
    head = (
        f"KNOWLEDGE CANDIDATE from demonstration {demo.name} (task: {demo.instruction}):\n"
        f"{json.dumps(cand.to_dict(), indent=1, ensure_ascii=False)}\n\n"
        f"LIBRARY {library.info.name} version {library.info.version}; catalogue:\n{library.catalogue()}\n\n"
        f"EXISTING SKILLS\n{texts}\n\nCanvas panels of the source frames: "
        f"{', '.join(canvas_panels(demo, cand.source_frames) or ['none recorded (references keep the whole frame)'])}."
        "\nThe candidate's source frames follow, then existing reference images."
    )
    parts: list[dict[str, Any]] = [{"type": "text", "text": head}]
    parts += frame_parts(demo, cand.source_frames[: cfg.max_evidence_images], backend, label="SOURCE FRAME")
    for label, skill, ref in related_references(library, cand, cfg.max_reference_images):
        img = reference_rgb(skill, ref)  # read through the skill's folder, as every library file is
        parts += [{"type": "text", "text": f"REFERENCE {label}: {ref.caption}"}, backend.image_part(img)]
    return parts


def review_candidate(
    cand: KnowledgeCandidate,
    demo: Demonstration,
    library: SkillLibrary,
    editor: ChatBackend,
    reviewer: ChatBackend,
    cfg: EvolutionConfig,
    provenance: dict[str, Any],
) -> EditOutcome:
    """Run the loop for one candidate (see the module docstring). Endpoint failures defer, never raise."""
    root = library.root
    existing_names = set(library.names())
    frames = set(cand.source_frames)
    panels = canvas_panels(demo, cand.source_frames)
    scratch = Path(tempfile.mkdtemp(prefix="waa-edit-"))
    staged: dict[str, Any] = {}

    def check_edit(obj: dict[str, Any]) -> list[str]:
        proposal, problems = check_proposal(obj, existing_names, frames, panels)
        if problems or proposal is None or proposal.operation == "defer":
            staged.update(proposal=proposal, path=None)
            return problems
        target = scratch / f"try{len(list(scratch.iterdir()))}"
        prov = dict(provenance, frames=proposal.evidence_frames, candidate=cand.id)
        existing = library.skills.get(proposal.skill)
        try:
            version, found = stage_edit(root, target, proposal, demo, prov, existing)
        except (SkillError, OSError, ValueError) as e:  # e.g. a frame image that cannot be read
            shutil.rmtree(target, ignore_errors=True)
            return [f"the edit could not be staged: {e}"]
        if found:
            shutil.rmtree(target, ignore_errors=True)
            return [f"the edited skill does not validate: {p.path.name}:{p.line}: {p.message}" for p in found]
        staged.update(proposal=proposal, path=target, version=version)
        return []

    def check_verdict(obj: dict[str, Any]) -> list[str]:
        verdict, issues = obj.get("verdict"), obj.get("issues", [])
        if verdict not in ("accept", "revise"):
            return [f"'verdict' must be 'accept' or 'revise' (got {verdict!r})"]
        if not isinstance(issues, list) or not all(isinstance(i, str) and i.strip() for i in issues):
            return ["'issues' must be a list of strings"]
        if verdict == "revise" and not issues:
            return ["a 'revise' verdict needs at least one concrete issue"]
        if verdict == "accept" and issues:
            return ["'accept' means nothing needs to change: leave 'issues' empty, or answer 'revise'"]
        return []

    ed = Conversation(editor, [{"role": "system", "content": load_prompt("editor")}])
    rv = Conversation(reviewer, [{"role": "system", "content": load_prompt("reviewer")}])
    outcome = EditOutcome("deferred")
    try:
        request: Any = _editor_content(cand, demo, library, editor, cfg)
        for rnd in range(cfg.max_rounds):
            if ed.ask(request, check_edit, cfg.max_corrections) is None:
                outcome.reason = "the Editor's replies stayed malformed: " + "; ".join(ed.problems[-1])
                break
            proposal: EditProposal = staged["proposal"]
            outcome.proposal = proposal
            if proposal.operation == "defer":
                outcome.reason = f"the Editor deferred: {proposal.rationale}"
                break
            existing = library.skills.get(proposal.skill)
            text = (
                f"CANDIDATE\n{json.dumps(cand.to_dict(), indent=1, ensure_ascii=False)}\n\n"
                f"SKILL NOW\n{skill_text(existing) if existing else '(new skill)'}\n\n"
                f"PROPOSED (round {rnd + 1})\n{proposal_text(proposal, existing)}"
            )
            content: Any = [{"type": "text", "text": text}]
            if rnd == 0:
                content += frame_parts(
                    demo, proposal.evidence_frames[: cfg.max_evidence_images], reviewer, "SOURCE FRAME"
                )
            verdict = rv.ask(content, check_verdict, cfg.max_corrections)
            if verdict is None:
                outcome.reason = "the Reviewer's replies stayed malformed: " + "; ".join(rv.problems[-1])
                break
            outcome.rounds.append({"round": rnd + 1, "proposal": proposal.to_dict(), **verdict})
            if verdict["verdict"] == "accept":
                outcome.status, outcome.operation = "accepted", proposal.operation
                outcome.staged, outcome.version = staged["path"], staged["version"]
                break
            issues = "\n".join(f"- {i}" for i in verdict["issues"])
            request = f"The Reviewer returned these issues:\n{issues}\nAnswer with the complete corrected proposal."
        else:
            outcome.reason = f"not accepted within {cfg.max_rounds} review rounds; last issues: " + "; ".join(
                outcome.rounds[-1]["issues"] if outcome.rounds else []
            )
    except EndpointError as e:
        outcome = EditOutcome("deferred", proposal=outcome.proposal, rounds=outcome.rounds, reason=str(e))
    keep = outcome.staged
    for p in scratch.iterdir():
        if p != keep:
            shutil.rmtree(p, ignore_errors=True)
    if keep is None:
        shutil.rmtree(scratch, ignore_errors=True)
    return outcome
