"""The main agent's functions (paper appendix E, first table): arguments and definitions."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from waa.tools.definition import ToolClass, ToolDefinition
from waa.tools.fields import arg
from waa.tools.limits import MAX_POSE_OFFSET_M, MAX_ROTATION_DEG, QUATERNION_NORM_RANGE

_Q, _P, _E = ToolClass.QUERY, ToolClass.PROPOSAL, ToolClass.EXECUTION


@dataclass(frozen=True)
class DetectRegionArgs:
    query: str = arg("What to find, in words.", min_chars=1)
    within_region_id: str | None = arg("Search only inside this region.", optional=True, ref="region")


@dataclass(frozen=True)
class ProposeGraspsArgs:
    region_id: str = arg("Region of the object (detect_region).", ref="region")


@dataclass(frozen=True)
class LocatePointArgs:
    query: str = arg("The spot, in words.", min_chars=1)
    within_region_id: str | None = arg("Look only inside this region.", optional=True, ref="region")
    force_refresh: bool | None = arg("Recompute, do not reuse.", optional=True)


@dataclass(frozen=True)
class PreviewPoseArgs:
    point_id: str = arg("Anchor (locate_point).", ref="point")
    offset_xyz_m: list[float] = arg(
        "TCP target minus anchor, base frame, m.",
        length=3,
        minimum=-MAX_POSE_OFFSET_M,
        maximum=MAX_POSE_OFFSET_M,
    )
    quaternion_xyzw: list[float] | None = arg(
        "Absolute hand orientation [x, y, z, w]; omit to keep it.",
        optional=True,
        length=4,
        minimum=-1.1,
        maximum=1.1,
    )

    def check(self) -> list[str]:
        if self.quaternion_xyzw is None:
            return []
        norm = math.sqrt(sum(c * c for c in self.quaternion_xyzw))
        lo, hi = QUATERNION_NORM_RANGE
        if not lo <= norm <= hi:
            return [f"'quaternion_xyzw' must be a unit quaternion [x, y, z, w], got norm {norm:.3g}"]
        return []


@dataclass(frozen=True)
class PreviewGraspArgs:
    seed_id: str = arg("Candidate (propose_grasps).", ref="seed")


@dataclass(frozen=True)
class ImagineActionArgs:
    instruction: str = arg("What to check or adjust.", min_chars=1, max_chars=500)
    action_id: str | None = arg("Action to start from; omit: the current TCP.", optional=True, ref="action")


@dataclass(frozen=True)
class MoveTcpDeltaArgs:
    axis: Literal["horizontal", "vertical", "diagonal"] = arg(
        "horizontal: along the view's horizontal only; vertical: up/down only; diagonal: both."
    )
    end: list[float] = arg("End point, full-Canvas coordinates.", length=2, minimum=0.0)
    start: list[float] | None = arg(
        "A visible point on the gripper or held object; omit: the finger-pad midpoint.",
        optional=True,
        length=2,
        minimum=0.0,
    )


@dataclass(frozen=True)
class RotateTcpDeltaArgs:
    angle_deg: float = arg(
        "Degrees about tool +Z, right-hand rule.",
        minimum=-MAX_ROTATION_DEG,
        maximum=MAX_ROTATION_DEG,
    )


@dataclass(frozen=True)
class NoArgs:
    pass


@dataclass(frozen=True)
class ActionIdArgs:
    action_id: str = arg("Pending action id.", ref="action")


@dataclass(frozen=True)
class ConsultMmskillArgs:
    skill_id: str = arg("Skill id, as listed.", min_chars=1)
    question: str | None = arg("What is uncertain.", optional=True, max_chars=500)


@dataclass(frozen=True)
class FinishTaskArgs:
    success: bool = arg("Whether you judge the task done.")


def main_definitions(drag_coordinate_max: float | None = None) -> list[ToolDefinition]:
    """Definitions of the main agent's functions, in the paper's order.

    Args:
        drag_coordinate_max: Upper bound of a drag coordinate in the active coordinate profile
            (e.g. 1000 for a normalised profile); ``None`` leaves the check to the drag handler,
            which knows the Canvas size.
    """
    drag = {"maximum": drag_coordinate_max}
    return [
        ToolDefinition(
            "detect_region",
            _Q,
            "Find and segment something in the latest views: a region id and its visible points' centroid (m).",
            DetectRegionArgs,
            {"query": "black bowl"},
        ),
        ToolDefinition(
            "propose_grasps",
            _Q,
            "Grasp candidates for a region: seed ids with approach and opening, for preview_grasp.",
            ProposeGraspsArgs,
            {"region_id": "region_1"},
        ),
        ToolDefinition(
            "locate_point",
            _Q,
            "A 3-D anchor for a described spot, marked on the Canvas: a point id for preview_pose.",
            LocatePointArgs,
            {"query": "centre of the plate"},
        ),
        ToolDefinition(
            "preview_pose",
            _P,
            "Plan the TCP to anchor + offset (optionally a new orientation): ghost robot, feasibility, action id.",
            PreviewPoseArgs,
            {"point_id": "point_2", "offset_xyz_m": [0.0, 0.0, 0.1]},
        ),
        ToolDefinition(
            "preview_grasp",
            _P,
            "Plan a grasp candidate as a pending action (ghost robot, action id); moves and closes nothing.",
            PreviewGraspArgs,
            {"seed_id": "seed_3"},
        ),
        ToolDefinition(
            "imagine_action",
            _P,
            "The Imagination Agent inspects and refines a proposal (or the current pose) virtually.",
            ImagineActionArgs,
            {"instruction": "check that both fingers clear the bowl rim", "action_id": "action_4"},
        ),
        ToolDefinition(
            "move_tcp_delta",
            _E,
            "Move the gripper now by a drag inside one Contact view. Horizontal moves along that view's "
            "horizontal direction (only the end's horizontal image position counts), vertical moves up or "
            "down (only its vertical position counts). At most 3 cm horizontal or down, 8 cm up, 8 cm in "
            "total; longer drags are shortened. Orientation and the pending preview are kept.",
            MoveTcpDeltaArgs,
            {"axis": "vertical", "end": [500.0, 400.0]},
            moves_robot=True,
            arg_overrides={"end": drag, "start": drag},
        ),
        ToolDefinition(
            "rotate_tcp_delta",
            _E,
            "Rotate the hand now about its approach (+Z) axis, at most 10 degrees.",
            RotateTcpDeltaArgs,
            {"angle_deg": 5.0},
            moves_robot=True,
        ),
        ToolDefinition(
            "open_gripper",
            _E,
            "Open the gripper where it is now.",
            NoArgs,
            {},
            moves_robot=True,
        ),
        ToolDefinition(
            "close_gripper",
            _E,
            "Close the gripper where it is now; closing is not grasping: check the views.",
            NoArgs,
            {},
            moves_robot=True,
        ),
        ToolDefinition(
            "discard_action",
            _P,
            "Drop a pending action.",
            ActionIdArgs,
            {"action_id": "action_4"},
        ),
        ToolDefinition(
            "execute_action",
            _E,
            "Run a pending action's plan (an action id, not a seed id).",
            ActionIdArgs,
            {"action_id": "action_4"},
            moves_robot=True,
        ),
        ToolDefinition(
            "consult_mmskill",
            _Q,
            "Guidance from an available skill, optionally on a question. No motion.",
            ConsultMmskillArgs,
            {"skill_id": "pick_place", "question": "is the bowl held firmly?"},
        ),
        ToolDefinition(
            "finish_task",
            _E,
            "End the episode with your own success judgement.",
            FinishTaskArgs,
            {"success": True},
            terminal=True,
        ),
    ]
