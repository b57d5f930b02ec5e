"""The Imagination Agent: a separate model context that edits one proposal and hands back only the result.

``imagine_action(instruction, action_id?)`` starts from a copy of the pending proposal (or
from the current TCP pose). Each turn the agent sees the Canvas re-rendered with the
edited proposal as the purple ghost, its feasibility and the edits so far, and calls one of
``shift_preview`` / ``rotate_preview`` / ``finish_imagination``. Edits re-plan from the
robot's current state on the planning copy: the physical scene never changes. After at
most ``ControlConfig.max_imagination_turns`` turns, the main agent gets either the revised
proposal (a new action id) or a failure; the session's own messages stay here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from waa.harness.text import fmt_vec
from waa.models.client import ChatBackend
from waa.models.config import ModelConfig
from waa.models.errors import ModelError
from waa.models.prompts import load_prompt
from waa.motion.errors import MotionError
from waa.tools import Feedback, imagination_registry, run_tool
from waa.workspace.ghost import GhostSpec

if TYPE_CHECKING:
    from waa.harness.session import Harness
    from waa.motion.proposal import Proposal


@dataclass
class ImaginationSession:
    """What one ``imagine_action`` call did (returned in the feedback's data)."""

    start: str
    turns: int = 0
    status: str = "running"
    edits: list[str] | None = None
    replies: list[str] | None = None

    def to_record(self) -> dict[str, Any]:
        return {
            "start": self.start,
            "turns": self.turns,
            "status": self.status,
            "edits": list(self.edits or []),
            "replies": list(self.replies or []),
        }


class ImaginationAgent:
    """See the module docstring.

    Args:
        config: The model endpoint of the Imagination Agent.
        max_turns: Turn limit per call; ``None`` uses the harness's ``max_imagination_turns``.
        backend: A pre-built :class:`ChatBackend` (tests).
    """

    def __init__(self, config: ModelConfig, max_turns: int | None = None, backend: ChatBackend | None = None) -> None:
        if max_turns is not None and max_turns < 1:
            raise ValueError(f"max_turns must be >= 1, got {max_turns}")
        self.config = config
        self.max_turns = max_turns
        self.backend = backend or ChatBackend(config, role="imagination")

    def describe(self) -> dict[str, Any]:
        return {"kind": "imagination", **self.config.describe(), "max_turns": self.max_turns}

    def close(self) -> None:
        self.backend.close()

    # ------------------------------------------------------------------ the call
    def imagine(self, h: Harness, args: Any) -> Feedback:
        """Handler of ``imagine_action`` for harness ``h`` (bound by ``Harness.enable_imagination``)."""
        limit = self.max_turns or h.config.control.max_imagination_turns
        start = args.action_id or "current TCP"
        try:
            work = self._start(h, args.action_id)
        except MotionError as e:
            return Feedback.refused(f"imagine_action: cannot start from {start}: {e}")
        session = ImaginationSession(start, edits=[], replies=[])
        registry = imagination_registry()
        registry.bind("shift_preview", lambda a: _shift(work, a, session))
        registry.bind("rotate_preview", lambda a: _rotate(work, a, session))
        registry.bind("finish_imagination", lambda a: _finish(a, session))
        system = load_prompt("imagination", max_turns=str(limit))
        note = ""
        try:
            while session.turns < limit and session.status == "running":
                session.turns += 1
                canvas = h.workspace.build_canvas(h.world, target=work.position, overlays=self._overlays(h, work))
                text = self._user_text(args.instruction, work, session, limit, note)
                messages = [
                    {"role": "system", "content": system},
                    {
                        "role": "user",
                        "content": [{"type": "text", "text": text}, self.backend.image_part(canvas.image)],
                    },
                ]
                reply = self.backend.complete(messages, registry.openai_tools())
                session.replies.append(reply.text[:300])
                if len(reply.calls) != 1:
                    note = f"your reply had {len(reply.calls)} function calls; make exactly one."
                    session.edits.append(f"turn {session.turns}: {len(reply.calls)} calls, nothing done")
                    continue
                call, fb = run_tool(registry, reply.calls[0].name, reply.calls[0].arguments)
                note = "" if fb.ok else f"your last call was refused: {fb.message}"
                if not fb.ok:
                    session.edits.append(f"turn {session.turns}: {call.name} refused: {fb.message}")
        except ModelError as e:
            return Feedback.refused(f"imagine_action: the Imagination Agent's endpoint failed ({e}); nothing changed")
        data = {"imagination": session.to_record(), "usage_total": self.backend.meter.totals()}
        if session.status != "ready":
            why = "it gave up" if session.status == "failed" else f"it did not finish within {limit} turns"
            return Feedback.refused(
                f"imagine_action from {start}: no revised proposal ({why}); the original is unchanged", **data
            )
        return self._register(h, work, args.action_id, session, data)

    # ------------------------------------------------------------------ internals
    def _start(self, h: Harness, action_id: str | None) -> Proposal:
        if action_id is not None:
            return h.references.get(action_id, "action").payload.copy()
        rs = h.world.robot_state()
        return h.motion.propose(rs.tcp_position, rs.tcp_quat_xyzw, 0.0, (h.grasp_target,) if h.grasp_target else ())

    def _overlays(self, h: Harness, work: Proposal):
        ov = h._overlays()
        ghost = None
        if work.q_goal is not None:
            ghost = GhostSpec(tuple(float(q) for q in work.q_goal), label="imagined")
        return replace(ov, ghost=ghost)

    def _user_text(self, instruction: str, work: Proposal, s: ImaginationSession, limit: int, note: str) -> str:
        f = work.feasibility
        lines = [
            f"REQUEST FROM THE MAIN AGENT: {instruction}",
            f"PROPOSAL (started from {s.start}): TCP target {fmt_vec(work.position)} m, quaternion_xyzw "
            f"{fmt_vec(work.quat_xyzw)}; "
            f"{'feasible' if f.ok else 'NOT feasible (' + f.reason.value + ')'}: {f.message}",
            f"TURN {s.turns}/{limit}. EDITS SO FAR: " + ("; ".join(s.edits) if s.edits else "none"),
        ]
        if note:
            lines.append(f"NOTE: {note}")
        lines.append("The Canvas shows the proposal as the purple gripper.")
        return "\n".join(lines)

    def _register(self, h: Harness, work: Proposal, parent: str | None, s: ImaginationSession, data: dict) -> Feedback:
        label = f"imagined from {parent or 'current TCP'}"
        ref = h.references.add("action", work, label=label, parent=parent or "", turn=h.control.turns + 1)
        f = work.feasibility
        verdict = "feasible" if f.ok else f"NOT executable ({f.reason.value})"
        msg = (
            f"{ref.id}: revised proposal after {s.turns} imagination turns, TCP target {fmt_vec(work.position)} m — "
            f"{verdict}: {f.message}. Nothing moved; the purple preview shows it."
        )
        return Feedback(True, msg, {"action_id": ref.id, "feasible": f.ok, **work.summary(), **data})


def _shift(work: Proposal, a: Any, s: ImaginationSession) -> Feedback:
    before = np.array(work.position)
    f = work.shift(a.delta_xyz_m, a.frame)
    s.edits.append(f"shift {fmt_vec(work.position - before)} m -> {'feasible' if f.ok else f.reason.value}")
    return Feedback(True, f"shifted to {fmt_vec(work.position)}: {f.message}")


def _rotate(work: Proposal, a: Any, s: ImaginationSession) -> Feedback:
    f = work.rotate(a.angle_deg)
    s.edits.append(f"rotate {a.angle_deg:+.1f} deg -> {'feasible' if f.ok else f.reason.value}")
    return Feedback(True, f"rotated: {f.message}")


def _finish(a: Any, s: ImaginationSession) -> Feedback:
    s.status = a.status
    return Feedback(True, f"imagination {a.status}")
