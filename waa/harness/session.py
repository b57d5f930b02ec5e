"""One episode's harness: the rooms wired together behind the tool registries."""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial
from typing import Any

import numpy as np

from waa.harness.action_handlers import ACTION_HANDLERS
from waa.harness.config import HarnessConfig
from waa.harness.query_handlers import QUERY_HANDLERS
from waa.models.coordinates import get_profile
from waa.motion import MotionBackend
from waa.perception.grounding.base import make_grounding
from waa.perception.sources.base import make_source
from waa.tools import Feedback, MainToolsConfig, ToolCall, ToolRegistry, main_registry, run_tool
from waa.workspace.builder import Overlays, VisualWorkspace
from waa.workspace.canvas import Canvas
from waa.workspace.control import ControlContext
from waa.workspace.ghost import GhostSpec
from waa.workspace.overlays import Anchor, DragArrow, RegionMark
from waa.workspace.references import References
from waa.world.protocol import MujocoWorld

# Outlines are drawn from a subsample: enough for a hull, cheap to project.
_REGION_OUTLINE_POINTS = 400

#: The main agent's function served by the skill library.
SKILL_TOOL = "consult_mmskill"


class Harness:
    """Everything a pilot acts on in one episode.

    Args:
        world: A simulated world, already reset to its task.
        config: Backends, budgets and bounds.
        grounding_config: Settings of the grounding backend (its default when ``None``), e.g.
            :class:`waa.perception.grounding.vlm.VLMGroundingConfig` with the model for ``vlm``.
    """

    def __init__(
        self, world: MujocoWorld, config: HarnessConfig | None = None, grounding_config: Any | None = None
    ) -> None:
        self.world = world
        self.config = config or HarnessConfig()
        c = self.config
        self.motion = MotionBackend(world, c.motion)
        self.source = make_source(c.source)
        self.workspace = VisualWorkspace(self.source, c.workspace)
        self.grounding = make_grounding(c.grounding, grounding_config)
        self.references = References()
        self.control = ControlContext(c.control, self.references)
        self.profile = get_profile(c.profile)
        self.registry = self._main_registry(skills=False)
        #: What the Contact views centre on: the latest located point / detected region.
        self.focus_point: np.ndarray | None = None
        self.focus_points: np.ndarray | None = None
        #: Label of the object the latest grasp proposal approaches (its contact is planned).
        self.grasp_target: str | None = None
        #: The pilot's own verdict from finish_task (None until called).
        self.agent_verdict: bool | None = None
        self.last_arrow: DragArrow | None = None
        self.canvas: Canvas | None = None
        #: What serves ``consult_mmskill`` (a Skill Agent, inline skills), ``None`` without a skill library.
        self.skills: Any | None = None

    def _main_registry(self, skills: bool) -> ToolRegistry:
        """The pilot's tools with the handlers of this harness. ``consult_mmskill`` is offered only with a skill
        library (``skills``): a zero-shot run neither sees the function nor a refusal to call it."""
        full = main_registry(MainToolsConfig(finish_task=self.config.finish_task))
        defs = [d for d in full if skills or d.name != SKILL_TOOL]
        reg = ToolRegistry(full.name, defs)
        for name in reg.names():  # the "not configured" answers of imagine_action / consult_mmskill
            handler = full.handler(name)
            if handler is not None:
                reg.bind(name, handler)
        for name, fn in {**QUERY_HANDLERS, **ACTION_HANDLERS}.items():
            if name in reg:
                reg.bind(name, partial(fn, self))
        return reg

    # ------------------------------------------------------------------ sub-agents
    def enable_imagination(self, agent: Any) -> None:
        """Serve ``imagine_action`` with ``agent`` (anything with ``imagine(harness, args) -> Feedback``,
        e.g. :class:`waa.agents.imagination.ImaginationAgent`) instead of the "not configured" refusal."""
        if not callable(getattr(agent, "imagine", None)):
            raise TypeError(f"an Imagination Agent needs an imagine(harness, args) method, got {type(agent).__name__}")
        self.registry.bind("imagine_action", partial(agent.imagine, self))

    def enable_skills(self, agent: Any) -> None:
        """Offer ``consult_mmskill``, served by ``agent`` (anything with ``consult(harness, args) -> Feedback`` and
        ``catalogue() -> str``: :class:`waa.agents.skill_agent.SkillAgent`, or
        :class:`waa.agents.skill_inline.InlineSkills`, which also has ``images(skill_id, ids)``)."""
        if not callable(getattr(agent, "consult", None)) or not callable(getattr(agent, "catalogue", None)):
            raise TypeError(f"a Skill Agent needs consult(harness, args) and catalogue(), got {type(agent).__name__}")
        if SKILL_TOOL not in self.registry:
            old, self.registry = self.registry, self._main_registry(skills=True)
            for name in old.names():  # keep what was bound since (the Imagination Agent)
                self.registry.bind(name, old.handler(name))
        self.registry.bind(SKILL_TOOL, partial(agent.consult, self))
        self.skills = agent

    def skill_catalogue(self) -> str:
        """``- name: description`` per available skill, or ``""`` when no library is configured."""
        return self.skills.catalogue() if self.skills is not None else ""

    def skill_mode(self) -> str:
        """How a consulted skill reaches the pilot: ``agent`` (Skill Agent guidance) or ``inline``."""
        return getattr(self.skills, "mode", "agent")

    def skill_images(self) -> list[Any]:
        """The labelled reference images of the active inline skill the pilot sees before the Canvas
        (``[]`` in agent mode, where reference images stay in the Skill Agent's context)."""
        ids, active = self.control.skill_references, self.control.active_skill
        images = getattr(self.skills, "images", None)
        if not ids or active is None or not callable(images):
            return []
        return images(active[0], list(ids))

    # ------------------------------------------------------------------ backends
    def backends(self) -> list[tuple[str, str, bool]]:
        """``(role, name, privileged)`` of every backend that produces observations or feedback."""
        return [
            ("point_cloud", self.source.name, bool(getattr(self.source, "privileged", False))),
            ("grounding", self.grounding.name, bool(self.grounding.privileged)),
            # collision checks and contact reports use the simulator's model of the scene
            ("planning_scene", "sim", True),
        ]

    def close(self) -> None:
        self.workspace.close()

    # ------------------------------------------------------------------ the turn
    def build_canvas(self) -> Canvas:
        """Compose this turn's Canvas with the pending proposal, anchors and regions drawn."""
        self.canvas = self.workspace.build_canvas(
            self.world, target=self.focus_point, target_points=self.focus_points, overlays=self._overlays()
        )
        self.grounding.observe_canvas(self.canvas)  # the human backend lifts clicks on it
        return self.canvas

    def _overlays(self) -> Overlays:
        ghost = None
        pending = self.references.pending_action()
        if pending is not None and pending.payload.q_goal is not None:
            ghost = GhostSpec(tuple(float(q) for q in pending.payload.q_goal), label=pending.id)
        anchors = [Anchor(r.id, tuple(float(v) for v in r.payload.position)) for r in self.references.valid("point")]
        regions = []
        # outlines of regions seen since the last physical operation only: older ones may have moved
        fresh = [r for r in self.references.valid("region") if r.epoch == self.references.epoch]
        for r in fresh[-3:]:
            pts = r.payload.points
            if len(pts) > _REGION_OUTLINE_POINTS:
                pts = pts[:: len(pts) // _REGION_OUTLINE_POINTS + 1]
            regions.append(RegionMark(r.id, pts))
        arrows = [self.last_arrow] if self.last_arrow is not None else []
        self.last_arrow = None  # an executed drag is shown on the next Canvas only
        return Overlays(ghost=ghost, anchors=anchors, regions=regions, arrows=arrows)

    def context_text(self) -> str:
        """CONTROL MEMORY, PENDING ACTION, feedback and references, as the prompt shows them."""
        return self.control.render()

    def coordinate_text(self) -> str:
        """The sentence that tells a model how to read Canvas coordinates."""
        if self.canvas is None:
            raise RuntimeError("build_canvas() first")
        return self.profile.describe(self.canvas)

    def call(self, name: str, arguments: str | Mapping[str, Any] | None) -> tuple[ToolCall, Feedback]:
        """Run one tool call and record it in the control memory."""
        call, fb = run_tool(self.registry, name, arguments, self.references)
        self.control.record_feedback(call.name, call.arguments or {}, fb)
        if fb.moved_robot:
            self.grounding.reset()  # cached estimates describe the old scene
        return call, fb

    def refuse_format(self, name: str, message: str, detail: dict[str, Any] | None = None) -> tuple[ToolCall, Feedback]:
        """A reply that broke the one-call format: nothing runs; the message is the feedback and memory entry."""
        call = ToolCall(name=name, raw_arguments=detail or None, arguments={}, error=message, status="format_error")
        fb = Feedback.refused(message)
        self.control.record_feedback(name, {}, fb)
        return call, fb

    @property
    def finished(self) -> bool:
        return self.agent_verdict is not None
