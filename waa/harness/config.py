"""Settings of one harness (which backends, budgets, the coordinate profile)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from waa.motion.config import MotionConfig
from waa.workspace.builder import WorkspaceConfig
from waa.workspace.control import ControlConfig


@dataclass
class HarnessConfig:
    """Everything that shapes the workspace a pilot sees and the tools it gets.

    Attributes:
        source: Point-cloud source (``sim``: simulator views; ``rgbd``: the rig's
            RGB-D cameras + hand geometry).
        grounding: Grounding backend for detect_region / locate_point (``sim`` is
            privileged and recorded as such).
        profile: Coordinate profile of the Canvas (``pixel_xy``, ``norm_xy_1000``, ``norm_yx_1000``).
        finish_task: Whether the pilot may end the episode with ``finish_task``.
        grasp_approach_m: Pre-grasp distance back along the tool axis for ``preview_grasp``.
        max_grasp_seeds: Most grasp candidates ``propose_grasps`` returns.
        control: Budgets and context rendering.
        workspace: Canvas, Contact views and drags.
        motion: IK, planning and motion bounds.
        grounding_config: Settings object of the grounding backend (its default when ``None``),
            e.g. :class:`waa.perception.grounding_vlm.VLMGroundingConfig` for ``vlm``.
        imagination: An Imagination Agent serving ``imagine_action`` (``None``: the tool answers
            that none is configured); see :meth:`waa.harness.Harness.enable_imagination`.
    """

    source: str = "sim"
    grounding: str = "sim"
    profile: str = "pixel_xy"
    finish_task: bool = True
    grasp_approach_m: float = 0.06
    max_grasp_seeds: int = 5
    control: ControlConfig = field(default_factory=ControlConfig)
    workspace: WorkspaceConfig = field(default_factory=WorkspaceConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    grounding_config: Any | None = None
    imagination: Any | None = None

    def __post_init__(self) -> None:
        if not 0.0 <= self.grasp_approach_m <= 0.2:
            raise ValueError(f"grasp_approach_m must be in [0, 0.2] m, got {self.grasp_approach_m}")
        if self.max_grasp_seeds < 1:
            raise ValueError("max_grasp_seeds must be >= 1")
        # one profile and one set of motion bounds for the Canvas, the drags and the motions
        drag = replace(self.workspace.drag, bounds=self.motion.bounds)
        self.workspace = replace(self.workspace, profile=self.profile, drag=drag)
