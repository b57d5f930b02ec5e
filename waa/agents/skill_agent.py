"""The Skill Agent: a separate model context that interprets one skill for the current scene.

``consult_mmskill(skill_id, question?)`` runs two stages on the Skill Agent's own endpoint:

1. **evidence** (role ``skill_evidence``): the skill text, the list of its state cards with
   their reference ids and the current Canvas; *no* reference image. The agent must call
   ``select_skill_evidence`` (at most 2 states, a bounded number of images, each belonging to a
   chosen state, a reason of at most 240 characters). Choosing no image is allowed.
2. **guidance** (role ``skill_guidance``): the task, the question, the latest feedback, the skill text
   (which the main agent also receives, so the guidance need not repeat it), the chosen state cards,
   exactly the chosen reference images (labelled) and the current Canvas last. The agent must call
   ``report_skill_guidance``.

A malformed reply (no call, several, the wrong function, arguments out of bounds, unknown ids)
is answered inside the stage with what was wrong, for at most ``max_turns`` replies per stage;
then the consultation fails and the main agent is told so, never an exception. The main agent
receives the skill text verbatim (as ACTIVE SKILL in its control context) and the guidance
(which expires when the scene or the pending action it was given for changes); reference images
stay in this context.

:class:`InlineSkills` is the paper's inline alternative (``skills.mode: inline``): no Skill Agent and
no model call; ``consult_mmskill`` hands the main agent the skill text and up to
``max_reference_images`` of its reference images, which it then sees before every Canvas until
another skill is consulted.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from waa.models.client import ChatBackend
from waa.models.config import ModelConfig
from waa.models.errors import ModelError
from waa.models.prompts import load_prompt
from waa.models.tool_calls import ModelReply
from waa.skills import Skill, SkillLibrary, SkillNotFound, reference_rgb
from waa.tools import Feedback, run_tool
from waa.tools.limits import MAX_SKILL_REASON_CHARS, MAX_SKILL_STATEMENT_CHARS, MAX_SKILL_STATEMENTS, MAX_SKILL_STATES
from waa.tools.registry import SkillToolsConfig, ToolRegistry, skill_registry
from waa.traces.errors import RecordedDataError

if TYPE_CHECKING:
    from waa.harness.session import Harness

EVIDENCE, GUIDANCE = "select_skill_evidence", "report_skill_guidance"


@dataclass(frozen=True)
class SkillAgentConfig:
    """Bounds of one consultation.

    Attributes:
        max_reference_images: Most reference images one evidence selection may ask for.
        max_turns: Replies per stage (the first one plus corrections) before the consultation fails.
    """

    max_reference_images: int = 4
    max_turns: int = 2

    def __post_init__(self) -> None:
        if self.max_reference_images < 0:
            raise ValueError(f"max_reference_images must be >= 0, got {self.max_reference_images}")
        if self.max_turns < 1:
            raise ValueError(f"max_turns must be >= 1, got {self.max_turns}")


@dataclass
class Consultation:
    """What one ``consult_mmskill`` call did (kept in the feedback's data, never shown as images)."""

    skill: str
    question: str
    mode: str = "agent"
    status: str = "running"
    evidence: dict[str, Any] | None = None
    guidance: dict[str, Any] | None = None
    turns: dict[str, int] = field(default_factory=lambda: {"evidence": 0, "guidance": 0})
    corrections: list[str] = field(default_factory=list)

    def to_record(self) -> dict[str, Any]:
        return {
            "skill": self.skill,
            "question": self.question,
            "mode": self.mode,
            "status": self.status,
            "evidence": self.evidence,
            "guidance": self.guidance,
            "turns": dict(self.turns),
            "corrections": list(self.corrections),
        }


class StageFailed(Exception):
    """A stage ended without a valid call within its turns."""


class SkillAgent:
    """See the module docstring.

    Args:
        library: The validated skill library.
        model: The Skill Agent's endpoint.
        config: Bounds of a consultation.
        backend: A pre-built :class:`ChatBackend` (tests).
    """

    def __init__(
        self,
        library: SkillLibrary,
        model: ModelConfig,
        config: SkillAgentConfig | None = None,
        backend: ChatBackend | None = None,
    ) -> None:
        self.library = library
        self.model = model
        self.config = config or SkillAgentConfig()
        self.backend = backend or ChatBackend(model, role="skill_evidence")

    def describe(self) -> dict[str, Any]:
        return {
            "kind": "skill",
            **self.model.describe(),
            "library": self.library.info.to_record(),
            "max_reference_images": self.config.max_reference_images,
            "max_turns": self.config.max_turns,
        }

    def catalogue(self) -> str:
        return self.library.catalogue()

    def close(self) -> None:
        self.backend.close()

    # ------------------------------------------------------------------ the call
    def consult(self, h: Harness, args: Any) -> Feedback:
        """Handler of ``consult_mmskill`` for harness ``h`` (bound by ``Harness.enable_skills``)."""
        try:
            skill = self.library.get(args.skill_id)
        except SkillNotFound as e:
            return Feedback.refused(f"consult_mmskill: {e}")
        question = args.question or "Does this skill apply now, and what should I check before the next step?"
        canvas = h.canvas if h.canvas is not None else h.build_canvas()
        c = Consultation(skill.name, question)
        lib = self.library.info
        data: dict[str, Any] = {"skill": skill.name, "version": skill.version, "library": lib.to_record()}
        try:
            ev = self._stage(c, "evidence", self._evidence_messages(h, skill, question, canvas.image), skill)
            c.evidence = {"state_ids": list(ev.state_ids), "reference_ids": list(ev.reference_ids), "reason": ev.reason}
            msgs = self._guidance_messages(h, skill, question, ev, canvas.image)
            gd = self._stage(c, "guidance", msgs, skill)
        except (StageFailed, ModelError, RecordedDataError) as e:  # a reference image refused: read through its folder
            c.status = "failed"
            h.control.set_skill_consultation(skill.name, skill.text, None)
            why = f"the Skill Agent's endpoint failed ({e})" if isinstance(e, ModelError) else str(e)
            return Feedback.refused(
                f"consult_mmskill({skill.name}): consultation failed: {why}. The skill text is under ACTIVE SKILL, "
                "without scene-specific guidance.",
                **data,
                consultation=c.to_record(),
            )
        c.status = "ok"
        c.guidance = {
            "applicability": gd.applicability,
            "reference_differences": list(gd.reference_differences),
            "uncertainty": list(gd.uncertainty),
        }
        guidance = _guidance_text(c.guidance, len(ev.reference_ids))
        h.control.set_skill_consultation(skill.name, skill.text, guidance)
        return Feedback(
            True,
            f"consult_mmskill({skill.name}): {guidance} The full skill text follows (also kept under ACTIVE "
            f"SKILL).\n{skill.text}",
            {**data, "consultation": c.to_record()},
        )

    # ------------------------------------------------------------------ stages
    def _stage(self, c: Consultation, stage: str, messages: list[dict[str, Any]], skill: Skill) -> Any:
        tool = EVIDENCE if stage == "evidence" else GUIDANCE
        chosen: list[Any] = []
        registry = self._registry(skill, chosen)
        tools = [t for t in registry.openai_tools() if t["function"]["name"] == tool]
        for _ in range(self.config.max_turns):
            c.turns[stage] += 1
            reply = self.backend.complete(messages, tools, role=f"skill_{stage}")
            problem = self._run(registry, tool, reply)
            if problem is None:
                return chosen[-1]
            c.corrections.append(f"{stage}: {problem}")
            messages = [
                *messages,
                {"role": "assistant", "content": _as_text(reply)},
                {"role": "user", "content": f"That reply was not accepted: {problem} Call {tool} once, correctly."},
            ]
        raise StageFailed(f"no valid {tool} call in {self.config.max_turns} replies (last problem: {problem})")

    def _run(self, registry: ToolRegistry, tool: str, reply: ModelReply) -> str | None:
        """``None`` when the reply held one valid call of ``tool`` (its arguments are then captured)."""
        calls = reply.calls
        if not calls:
            obj = _json_object(reply.text)
            if obj is None:
                return f"the reply had no function call and no JSON object of {tool}'s arguments."
            name, arguments = tool, obj
        elif len(calls) > 1:
            return f"the reply made {len(calls)} function calls; make exactly one."
        else:
            name, arguments = calls[0].name, calls[0].arguments
            if calls[0].error:
                return f"{calls[0].error}."
        if name != tool:
            return f"{name!r} is not the function of this stage; only {tool} is."
        _, fb = run_tool(registry, name, arguments)
        return None if fb.ok else fb.message

    def _registry(self, skill: Skill, chosen: list[Any]) -> ToolRegistry:
        reg = skill_registry(SkillToolsConfig(self.config.max_reference_images))
        reg.bind(EVIDENCE, lambda a: _check_evidence(skill, a, chosen))
        reg.bind(GUIDANCE, lambda a: (chosen.append(a), Feedback(True, "guidance received"))[1])
        return reg

    # ------------------------------------------------------------------ messages
    def _system(self, stage_prompt: str, **fields: str) -> dict[str, Any]:
        text = load_prompt("skill_shared") + "\n\n" + load_prompt(stage_prompt, **fields)
        return {"role": "system", "content": text}

    def _evidence_messages(self, h: Harness, skill: Skill, question: str, canvas: np.ndarray) -> list[dict]:
        lines = [
            *_situation(h, question),
            "SKILL TEXT:",
            skill.text,
            "STATE CARDS:",
            *(_card_lines(skill, with_refs=True) or ["(this skill has no state cards)"]),
            "CURRENT CANVAS follows.",
        ]
        system = self._system(
            "skill_evidence",
            max_states=str(MAX_SKILL_STATES),
            max_references=str(self.config.max_reference_images),
            max_reason=str(MAX_SKILL_REASON_CHARS),
        )
        user = [{"type": "text", "text": "\n".join(lines)}, self.backend.image_part(canvas)]
        return [system, {"role": "user", "content": user}]

    def _guidance_messages(self, h: Harness, skill: Skill, question: str, ev: Any, canvas: np.ndarray) -> list[dict]:
        refs = skill.references()
        lines = [
            *_situation(h, question),
            f"SKILL: {skill.name}: {skill.description}",
            "SKILL TEXT (the main agent receives it too; do not repeat it):",
            skill.text,
            f"YOUR EVIDENCE CHOICE: {ev.reason}",
            "CHOSEN STATE CARDS:",
            *(_card_lines(skill, ev.state_ids, with_refs=False) or ["(none)"]),
        ]
        content: list[dict[str, Any]] = [{"type": "text", "text": "\n".join(lines)}]
        for rid in ev.reference_ids:
            card, r = refs[rid]
            label = f"REFERENCE {r.id} (state {card.id}, {r.polarity}, panel {r.panel}; past episode): {r.caption}"
            content += [{"type": "text", "text": label}, self.backend.image_part(reference_rgb(skill, r))]
        content += [{"type": "text", "text": "CURRENT CANVAS:"}, self.backend.image_part(canvas)]
        system = self._system(
            "skill_guidance", max_statements=str(MAX_SKILL_STATEMENTS), max_chars=str(MAX_SKILL_STATEMENT_CHARS)
        )
        return [system, {"role": "user", "content": content}]


def _situation(h: Harness, question: str) -> list[str]:
    """The task, the question and the latest feedback: what both stages judge the skill against."""
    latest = h.control.memory[-1].message if h.control.memory else "none yet"
    return [
        f"TASK OF THE MAIN AGENT: {h.world.instruction}",
        f"CONSULTATION QUESTION: {question}",
        f"LATEST FEEDBACK: {' '.join(latest.split())[:300]}",
    ]


def _check_evidence(skill: Skill, a: Any, chosen: list[Any]) -> Feedback:
    """Ids must exist, and each image must belong to a chosen state."""
    refs = skill.references()
    problems = []
    for sid in a.state_ids:
        if sid not in skill.states:
            problems.append(f"unknown state {sid!r} (states: {', '.join(skill.states) or 'none'})")
    for rid in a.reference_ids:
        if rid not in refs:
            problems.append(f"unknown reference {rid!r} (references: {', '.join(refs) or 'none'})")
        elif refs[rid][0].id not in a.state_ids:
            problems.append(f"reference {rid!r} belongs to state {refs[rid][0].id!r}: add that state or drop it")
    if len(set(a.reference_ids)) != len(a.reference_ids):
        problems.append("a reference id is listed twice")
    if problems:
        return Feedback.refused(f"{EVIDENCE}: " + "; ".join(problems) + ".")
    chosen.append(a)
    return Feedback(True, "evidence selected")


def _card_lines(skill: Skill, only: Any = None, with_refs: bool = True) -> list[str]:
    out = []
    for card in skill.states.values():
        if only is not None and card.id not in only:
            continue
        out.append(f"- state {card.id}: {card.holds} Checks: {' | '.join(card.checks)}")
        if with_refs:
            for r in card.references:
                out.append(f"    reference {r.id}: {r.polarity}, panel {r.panel}: {r.caption}")
            if not card.references:
                out.append("    (no reference images)")
    return out


def _guidance_text(g: dict[str, Any], n_refs: int) -> str:
    diffs = "; ".join(g["reference_differences"]) or "none"
    unsure = "; ".join(g["uncertainty"]) or "none"
    seen = f"{n_refs} reference image(s)" if n_refs else "the skill text only"
    return (
        f"Skill Agent (compared {seen} with the current Canvas): {g['applicability']}. "
        f"Differences from the references: {diffs}. Cannot be confirmed: {unsure}."
    )


def _as_text(reply: ModelReply) -> str:
    """A refused reply as plain assistant text (its calls written out), so any endpoint accepts the history."""
    calls = [
        f"(called {c.name}({c.arguments if isinstance(c.arguments, str) else json.dumps(c.arguments)}))"
        for c in reply.calls
    ]
    return "\n".join([reply.text.strip(), *calls]).strip() or "(empty reply)"


def _json_object(text: str) -> dict[str, Any] | None:
    """The JSON object in a reply's text (the prompt's fallback for endpoints without function calls)."""
    start, end = text.find("{"), text.rfind("}")
    if start < 0 or end <= start:
        return None
    try:
        obj = json.loads(text[start : end + 1])
    except json.JSONDecodeError:
        return None
    return obj if isinstance(obj, dict) else None
