"""The control context sent to the pilot every turn: memory, pending action, feedback, budgets.

CONTROL MEMORY lists what was *commanded* and the immediate feedback — not verified physical
effects (the Canvas is the evidence for those). The budgets follow the paper's protocol:
50 main-agent turns, 50 physical operations and one hour per episode, at most 6 turns per
Imagination call. The rendering is deliberately terse because it is sent on every turn.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from waa.config_flags import flag
from waa.workspace.references import KIND_INFO, References


@dataclass(frozen=True)
class ControlConfig:
    """Budgets and rendering limits of the control context.

    Attributes:
        max_turns: Main-agent turns per episode.
        max_physical_ops: Physical operations (calls that moved the robot or gripper) per episode.
        max_wall_s: Wall time per episode, seconds.
        max_imagination_turns: Turns one Imagination Agent call may use.
        memory_shown: Most recent memory entries rendered in the prompt (older ones are counted).
        feedback_chars: Longest feedback text rendered per entry (the latest feedback gets 3x).
        refs_shown: Most ids listed per reference kind.
    """

    max_turns: int = field(default=50, metadata=flag("--max-turns", "main-agent turn budget"))
    max_physical_ops: int = field(default=50, metadata=flag("--max-ops", "physical-operation budget"))
    max_wall_s: float = field(default=3600.0, metadata=flag("--max-wall-s", "episode wall-time budget, s"))
    max_imagination_turns: int = 6
    memory_shown: int = 10
    feedback_chars: int = 100
    refs_shown: int = 6

    def __post_init__(self) -> None:
        for name in ("max_turns", "max_physical_ops", "max_imagination_turns", "memory_shown", "refs_shown"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not self.max_wall_s > 0:
            raise ValueError(f"max_wall_s must be positive, got {self.max_wall_s}")
        if self.feedback_chars < 20:
            raise ValueError(f"feedback_chars must be >= 20, got {self.feedback_chars}")


@dataclass(frozen=True)
class MemoryEntry:
    """One commanded call and its immediate feedback."""

    turn: int
    tool: str
    arguments: dict[str, Any]
    ok: bool
    message: str
    moved_robot: bool

    def to_record(self) -> dict[str, Any]:
        return {
            "turn": self.turn,
            "tool": self.tool,
            "arguments": self.arguments,
            "ok": self.ok,
            "message": self.message,
            "moved_robot": self.moved_robot,
        }


def _short(text: str, n: int) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else text[: n - 1] + "…"


def _call_text(tool: str, arguments: Mapping[str, Any]) -> str:
    parts = []
    for k, v in arguments.items():
        if isinstance(v, list | tuple) and all(isinstance(x, float | int) for x in v):
            v = "[" + ",".join(f"{x:.3g}" for x in v) + "]"
        elif isinstance(v, float):
            v = f"{v:.3g}"
        else:
            v = json.dumps(v, ensure_ascii=False)
        parts.append(f"{k}={v}")
    return f"{tool}({', '.join(parts)})"


#: The skill fields of a :class:`ControlContext` kept across a branch (session snapshots save them as
#: they stand, so each holds JSON-able values only: ``None``, strings, numbers or lists of them).
SKILL_STATE = (
    "active_skill",
    "skill_guidance",
    "skill_guidance_turn",
    "skill_guidance_expired",
    "skill_guidance_basis",
    "skill_references",
)


class ControlContext:
    """Control memory, budgets and references of one episode.

    Args:
        config: Budgets and rendering limits.
        references: The episode's reference registry (a new one if omitted); its epoch is
            advanced after every call that moved the robot.
        clock: Monotonic clock in seconds (injectable for tests).
    """

    def __init__(
        self,
        config: ControlConfig | None = None,
        references: References | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.config = config or ControlConfig()
        self.references = references if references is not None else References()
        self._clock = clock
        self._t0 = clock()
        self.memory: list[MemoryEntry] = []
        self.physical_ops = 0
        self.skill_guidance: str | None = None
        #: ``(skill id, full text)`` of the skill last consulted, shown verbatim until replaced.
        self.active_skill: tuple[str, str] | None = None
        #: Turn whose consultation produced scene-specific ``skill_guidance`` (``None``: guidance that stays
        #: until replaced, as the inline skill note).
        self.skill_guidance_turn: int | None = None
        #: Why the last guidance is gone (shown until the next consultation).
        self.skill_guidance_expired: str | None = None
        #: The state scene-specific guidance was given for, ``[epoch, pending action id]`` (see
        #: :meth:`guidance_basis`); the guidance expires as soon as the state differs.
        self.skill_guidance_basis: list[int | str | None] | None = None
        #: Reference ids of the active skill whose images the main agent sees itself (inline skill mode).
        self.skill_references: list[str] | None = None

    @property
    def turns(self) -> int:
        """Main-agent turns recorded so far."""
        return len(self.memory)

    @property
    def elapsed_s(self) -> float:
        return self._clock() - self._t0

    def record(self, tool: str, arguments: Mapping[str, Any], ok: bool, message: str, moved_robot: bool) -> MemoryEntry:
        """Append one turn's call and feedback; a call that moved the robot starts a new epoch, and skill
        guidance given for another state than the one now expires."""
        entry = MemoryEntry(self.turns + 1, tool, dict(arguments), bool(ok), message, bool(moved_robot))
        self.memory.append(entry)
        if entry.moved_robot:
            self.physical_ops += 1
            self.references.advance()
        self._expire_skill_guidance(entry)
        return entry

    def guidance_basis(self) -> list[int | str | None]:
        """The observation and control state scene-specific guidance is tied to: ``[epoch, pending action id]``.

        The epoch counts physical operations (the robot or an object moved: the Canvas is another scene);
        the pending action is the proposal drawn as the ghost in every view (a new, discarded, executed or
        imagined proposal is another plan to judge).
        """
        pending = self.references.pending_action()
        return [self.references.epoch, pending.id if pending is not None else None]

    def _expire_skill_guidance(self, entry: MemoryEntry) -> None:
        # guidance describes the scene and plan it was given for; it must not outlive either
        if self.skill_guidance is None or self.skill_guidance_turn is None:
            return
        basis = self.skill_guidance_basis
        now = self.guidance_basis()
        if basis is not None and list(basis) == now and not entry.moved_robot:
            return
        if basis is None and not entry.moved_robot:
            return  # a state saved without its basis: only a physical operation is known to change the scene
        if entry.moved_robot or (basis is not None and basis[0] != now[0]):
            why = "moved the robot"
        else:
            before, after = basis[1] or "none", now[1] or "none"
            why = f"changed the pending action ({before} -> {after})"
        skill = self.active_skill[0] if self.active_skill else "the skill"
        self.skill_guidance_expired = (
            f"the guidance for {skill} from turn {self.skill_guidance_turn} expired when turn {entry.turn} "
            f"({entry.tool}) {why}; call consult_mmskill again for advice on the current scene"
        )
        self.skill_guidance = self.skill_guidance_turn = self.skill_guidance_basis = None

    def record_feedback(self, tool: str, arguments: Mapping[str, Any], feedback: Any) -> MemoryEntry:
        """:meth:`record` from any object with ``ok``, ``message`` and ``moved_robot`` (a tools Feedback)."""
        return self.record(tool, arguments, feedback.ok, feedback.message, feedback.moved_robot)

    def set_skill_guidance(self, text: str | None) -> None:
        """Skill text or guidance shown until replaced (``None`` clears it)."""
        self.skill_guidance = text

    def set_skill_consultation(self, skill_id: str, text: str, guidance: str | None) -> None:
        """A Skill Agent consultation's result: the skill text (kept until another skill is consulted) and the
        scene-specific guidance (``None`` when the consultation failed), which expires when the state it was
        given for changes (:meth:`guidance_basis`)."""
        self.active_skill = (skill_id, text)
        self.skill_guidance = guidance
        self.skill_guidance_turn = self.turns + 1 if guidance is not None else None
        self.skill_guidance_basis = self.guidance_basis() if guidance is not None else None
        self.skill_guidance_expired = None
        self.skill_references = None

    def set_inline_skill(self, skill_id: str, text: str, note: str, reference_ids: list[str]) -> None:
        """An inline consultation: the skill text and ``reference_ids`` (whose images the main agent is shown
        with every Canvas) stay until another skill is consulted; ``note`` says what they are. Nothing in it is
        about the current scene, so nothing expires."""
        self.active_skill = (skill_id, text)
        self.skill_guidance = note
        self.skill_guidance_turn = self.skill_guidance_basis = self.skill_guidance_expired = None
        self.skill_references = list(reference_ids)

    def budget_exhausted(self) -> str | None:
        """Why the episode must stop now, or ``None`` while every budget has room."""
        c = self.config
        if self.turns >= c.max_turns:
            return f"turn budget used ({self.turns}/{c.max_turns} main-agent turns)"
        if self.physical_ops >= c.max_physical_ops:
            return f"physical-operation budget used ({self.physical_ops}/{c.max_physical_ops})"
        if self.elapsed_s >= c.max_wall_s:
            return f"time budget used ({self.elapsed_s:.0f} s of {c.max_wall_s:.0f} s)"
        return None

    def render(self) -> str:
        """Compact text for the prompt: budgets, memory, pending action, latest feedback, references."""
        c = self.config
        mins, secs = divmod(int(self.elapsed_s), 60)
        lines = [
            f"BUDGET: turn {self.turns + 1}/{c.max_turns}, "
            f"physical ops {self.physical_ops}/{c.max_physical_ops}, "
            f"time {mins}:{secs:02d}/{int(c.max_wall_s // 60)}:00",
            "CONTROL MEMORY (commanded, not verified):",
        ]
        shown = self.memory[-c.memory_shown :]
        if len(self.memory) > len(shown):
            lines.append(f"  ({len(self.memory) - len(shown)} earlier turns omitted)")
        for e in shown:
            tag = ("ok" if e.ok else "failed") + (", moved" if e.moved_robot else "")
            text = _short(e.message, c.feedback_chars)
            lines.append(f"  t{e.turn} {_call_text(e.tool, e.arguments)} -> {tag}: {text}")
        if not self.memory:
            lines.append("  (none yet)")
        pending = self.references.pending_action()
        if pending is None:
            lines.append("PENDING ACTION: none")
        else:
            lines.append(f"PENDING ACTION: {pending.id} {pending.label} (not executed)".rstrip())
        if self.memory:
            lines.append(f"LATEST FEEDBACK: {_short(self.memory[-1].message, 3 * c.feedback_chars)}")
        lines.append("VALID REFERENCES: " + self._refs_text())
        if self.active_skill is not None:
            lines.append("ACTIVE SKILL (past experience, kept verbatim; check it against the latest Canvas):")
            lines.append(self.active_skill[1])
        if self.skill_guidance and self.skill_guidance_turn is not None:
            lines.append(
                f"SKILL GUIDANCE (turn {self.skill_guidance_turn}, for the scene and pending action of then; it "
                f"expires when either changes): {self.skill_guidance}"
            )
        elif self.skill_guidance:
            label = "SKILL REFERENCES (inline)" if self.skill_references is not None else "SKILL GUIDANCE"
            lines.append(f"{label}: {self.skill_guidance}")
        elif self.skill_guidance_expired:
            lines.append(f"SKILL GUIDANCE: expired: {self.skill_guidance_expired}")
        return "\n".join(lines)

    def _refs_text(self) -> str:
        parts = []
        for kind in KIND_INFO:
            refs = self.references.valid(kind)
            if not refs:
                continue
            shown = refs[-self.config.refs_shown :]
            items = [f"{r.id}" + (f" ({_short(r.label, 40)})" if r.label else "") for r in shown]
            more = f" +{len(refs) - len(shown)} older" if len(refs) > len(shown) else ""
            parts.append(", ".join(items) + more)
        return "; ".join(parts) if parts else "none"

    def snapshot(self) -> dict[str, Any]:
        """JSON-able state for the trace (memory entries as shown, counters, references)."""
        pending = self.references.pending_action()
        return {
            "turn": self.turns + 1,
            "physical_ops": self.physical_ops,
            "elapsed_s": round(self.elapsed_s, 3),
            "budgets": {
                "max_turns": self.config.max_turns,
                "max_physical_ops": self.config.max_physical_ops,
                "max_wall_s": self.config.max_wall_s,
                "max_imagination_turns": self.config.max_imagination_turns,
            },
            "memory": [e.to_record() for e in self.memory[-self.config.memory_shown :]],
            "pending_action": pending.summary() if pending else None,
            "latest_feedback": self.memory[-1].message if self.memory else None,
            "references": self.references.snapshot(),
            "skill_guidance": self.skill_guidance,
            "active_skill": self.active_skill[0] if self.active_skill else None,
            "skill_guidance_turn": self.skill_guidance_turn,
            "skill_guidance_expired": self.skill_guidance_expired,
            "skill_guidance_basis": self.skill_guidance_basis,
            "skill_references": self.skill_references,
        }
