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
    query: str = arg("What to find, in words (e.g. 'the black bowl next to the plate').", min_chars=1)
    within_region_id: str | None = arg("Only search inside this earlier region.", optional=True, ref="region")


@dataclass(frozen=True)
class ProposeGraspsArgs:
    region_id: str = arg("Region (from detect_region) of the object to grasp.", ref="region")


@dataclass(frozen=True)
class LocatePointArgs:
    query: str = arg("The spot to anchor, in words (e.g. 'centre of the plate').", min_chars=1)
    within_region_id: str | None = arg("Only look inside this region.", optional=True, ref="region")
    force_refresh: bool | None = arg("Recompute instead of reusing a cached estimate.", optional=True)


@dataclass(frozen=True)
class PreviewPoseArgs:
    point_id: str = arg("Anchor point (from locate_point).", ref="point")
    offset_xyz_m: list[float] = arg(
        "Offset of the TCP target from the anchor, base frame, metres.",
        length=3,
        minimum=-MAX_POSE_OFFSET_M,
        maximum=MAX_POSE_OFFSET_M,
    )
    quaternion_xyzw: list[float] | None = arg(
        "Absolute hand orientation as a unit quaternion [x, y, z, w]; omit to keep the current one.",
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
    seed_id: str = arg("Grasp candidate (from propose_grasps).", ref="seed")


@dataclass(frozen=True)
class ImagineActionArgs:
    instruction: str = arg("What to check or adjust about the proposal.", min_chars=1, max_chars=500)
    action_id: str | None = arg(
        "Proposal to start from; omit to start at the current TCP.", optional=True, ref="action"
    )


@dataclass(frozen=True)
class MoveTcpDeltaArgs:
    axis: Literal["horizontal", "vertical", "diagonal"] = arg(
        "Which image direction of the drag is used: horizontal only, vertical only, or both."
    )
    end: list[float] = arg("Drag end point on the full Canvas (see DRAG COORDINATES).", length=2, minimum=0.0)
    start: list[float] | None = arg(
        "Drag start on the full Canvas; omit to start at the midpoint of the finger pads.",
        optional=True,
        length=2,
        minimum=0.0,
    )


@dataclass(frozen=True)
class RotateTcpDeltaArgs:
    angle_deg: float = arg(
        "Rotation about the tool's own +Z axis, degrees, right-hand rule.",
        minimum=-MAX_ROTATION_DEG,
        maximum=MAX_ROTATION_DEG,
    )


@dataclass(frozen=True)
class NoArgs:
    pass


@dataclass(frozen=True)
class ActionIdArgs:
    action_id: str = arg("Pending action (from preview_pose, preview_grasp or imagine_action).", ref="action")


@dataclass(frozen=True)
class ConsultMmskillArgs:
    skill_id: str = arg("Skill to consult, as listed under available skills.", min_chars=1)
    question: str | None = arg("What is currently uncertain.", optional=True, max_chars=500)


@dataclass(frozen=True)
class FinishTaskArgs:
    success: bool = arg("Your own judgement of whether the task is done.")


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
            "Find and segment something in the latest observation. Answers a region id and, when depth is "
            "available, the centroid of its visible points (base frame, m). Nothing moves.",
            DetectRegionArgs,
            {"query": "black bowl"},
        ),
        ToolDefinition(
            "propose_grasps",
            _Q,
            "Sample grasp candidates for a region. Answers seed ids with approach direction and opening "
            "width; turn one into an executable action with preview_grasp.",
            ProposeGraspsArgs,
            {"region_id": "region_1"},
        ),
        ToolDefinition(
            "locate_point",
            _Q,
            "Estimate a 3-D anchor for a described spot and mark it on the Canvas. Answers a point id "
            "for preview_pose. Nothing moves.",
            LocatePointArgs,
            {"query": "centre of the plate"},
        ),
        ToolDefinition(
            "preview_pose",
            _P,
            "Propose moving the TCP to a point plus a base-frame offset, optionally with a new absolute "
            "orientation. Plans the motion and shows a ghost gripper; answers an action id. Nothing moves.",
            PreviewPoseArgs,
            {"point_id": "point_2", "offset_xyz_m": [0.0, 0.0, 0.1]},
        ),
        ToolDefinition(
            "preview_grasp",
            _P,
            "Turn a grasp candidate into a planned pending action shown as a ghost gripper. Answers an "
            "action id; neither executes nor closes the gripper.",
            PreviewGraspArgs,
            {"seed_id": "seed_3"},
        ),
        ToolDefinition(
            "imagine_action",
            _P,
            "Ask the Imagination Agent to inspect and refine a proposal (or the current TCP pose) in "
            "virtual views. Answers a refined preview; nothing moves.",
            ImagineActionArgs,
            {"instruction": "check that both fingers clear the bowl rim", "action_id": "action_4"},
        ),
        ToolDefinition(
            "move_tcp_delta",
            _E,
            "Move the gripper now by a drag drawn inside one Contact view, converted through that view's "
            "calibration. At most 3 cm sideways or down, 8 cm up, 8 cm diagonally; longer drags are "
            "shortened. Orientation is kept; the pending preview is left as is.",
            MoveTcpDeltaArgs,
            {"axis": "vertical", "end": [500.0, 400.0]},
            moves_robot=True,
            arg_overrides={"end": drag, "start": drag},
        ),
        ToolDefinition(
            "rotate_tcp_delta",
            _E,
            "Rotate the gripper now about its own approach (+Z) axis by at most 10 degrees.",
            RotateTcpDeltaArgs,
            {"angle_deg": 5.0},
            moves_robot=True,
        ),
        ToolDefinition(
            "open_gripper",
            _E,
            "Open the gripper where it is now; does not execute a pending action first.",
            NoArgs,
            {},
            moves_robot=True,
        ),
        ToolDefinition(
            "close_gripper",
            _E,
            "Close the gripper where it is now; closing alone does not prove a grasp — check the views.",
            NoArgs,
            {},
            moves_robot=True,
        ),
        ToolDefinition(
            "discard_action",
            _P,
            "Drop a pending action without executing it.",
            ActionIdArgs,
            {"action_id": "action_4"},
        ),
        ToolDefinition(
            "execute_action",
            _E,
            "Carry out a pending action's planned motion and refresh the views. Takes an action id, not a grasp seed.",
            ActionIdArgs,
            {"action_id": "action_4"},
            moves_robot=True,
        ),
        ToolDefinition(
            "consult_mmskill",
            _Q,
            "Ask for guidance from an available skill, optionally with a question about the current "
            "uncertainty. Never moves the robot.",
            ConsultMmskillArgs,
            {"skill_id": "pick_place", "question": "is the bowl held firmly?"},
        ),
        ToolDefinition(
            "finish_task",
            _E,
            "End the episode with your judgement of success (the benchmark checks separately).",
            FinishTaskArgs,
            {"success": True},
            terminal=True,
        ),
    ]
