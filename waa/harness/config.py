"""Settings of one harness (which backends, budgets, the coordinate profile)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from waa.config_flags import flag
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

    Pure data: the sub-agents (Imagination, Skill Agent) and the grounding model are built
    from the episode config's ``models`` section by :mod:`waa.episode.build`.
    """

    source: str = field(default="sim", metadata=flag("--source", "point-cloud source: sim | rgbd"))
    grounding: str = field(
        default="sim", metadata=flag("--grounding", "grounding backend: sim (privileged) | vlm | human")
    )
    profile: str = field(
        default="pixel_xy", metadata=flag("--profile", "Canvas coordinates: pixel_xy | norm_xy_1000 | norm_yx_1000")
    )
    finish_task: bool = field(
        default=True, metadata=flag("--no-finish-task", "remove finish_task from the tools", invert=True)
    )
    grasp_approach_m: float = 0.06
    max_grasp_seeds: int = 5
    control: ControlConfig = field(default_factory=ControlConfig)
    workspace: WorkspaceConfig = field(default_factory=WorkspaceConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)

    def __post_init__(self) -> None:
        from waa.models.coordinates import get_profile
        from waa.perception.grounding.base import BACKENDS as GROUNDING
        from waa.perception.sources.base import SOURCES

        get_profile(self.profile)
        if self.source not in SOURCES.names():
            raise ValueError(f"unknown point-cloud source {self.source!r}; sources are: {', '.join(SOURCES.names())}")
        if self.grounding not in GROUNDING.names():
            raise ValueError(
                f"unknown grounding backend {self.grounding!r}; backends are: {', '.join(GROUNDING.names())}"
            )
        if not 0.0 <= self.grasp_approach_m <= 0.2:
            raise ValueError(f"grasp_approach_m must be in [0, 0.2] m, got {self.grasp_approach_m}")
        if self.max_grasp_seeds < 1:
            raise ValueError("max_grasp_seeds must be >= 1")
        # one profile and one set of motion bounds for the Canvas, the drags and the motions
        drag = replace(self.workspace.drag, bounds=self.motion.bounds)
        self.workspace = replace(self.workspace, profile=self.profile, drag=drag)
