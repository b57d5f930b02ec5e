"""The Imagination Agent's functions (paper appendix E, second table): they edit virtual proposals only."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from waa.tools.definition import ToolClass, ToolDefinition
from waa.tools.fields import arg
from waa.tools.limits import MAX_AXIS_STEP_M, MAX_ROTATION_DEG, MAX_UP_STEP_M


@dataclass(frozen=True)
class ShiftPreviewArgs:
    delta_xyz_m: list[float] = arg(
        "Translation of the virtual target, metres, in the chosen frame. Each component at most 0.03 in "
        "magnitude, except +z of the base frame, which may reach 0.08.",
        length=3,
        minimum=-MAX_AXIS_STEP_M,
        maximum=MAX_UP_STEP_M,
    )
    frame: Literal["base", "tool"] = arg("Frame of the translation: robot base or the target's tool frame.")

    def check(self) -> list[str]:
        # Only the base frame's +z has the larger bound; tool-frame components all have the small one.
        problems = []
        for i, c in enumerate(self.delta_xyz_m):
            hi = MAX_UP_STEP_M if (self.frame == "base" and i == 2) else MAX_AXIS_STEP_M
            if not -MAX_AXIS_STEP_M <= c <= hi:
                problems.append(
                    f"'delta_xyz_m[{i}]' must be between {-MAX_AXIS_STEP_M:g} and {hi:g} in the "
                    f"{self.frame} frame, got {c:g}"
                )
        return problems


@dataclass(frozen=True)
class RotatePreviewArgs:
    angle_deg: float = arg(
        "Rotation of the virtual target about its own +Z axis, degrees, right-hand rule.",
        minimum=-MAX_ROTATION_DEG,
        maximum=MAX_ROTATION_DEG,
    )


@dataclass(frozen=True)
class FinishImaginationArgs:
    status: Literal["ready", "failed"] = arg(
        "'ready' returns the current preview; 'failed' abandons this session's edits."
    )


def imagination_definitions() -> list[ToolDefinition]:
    """Definitions of the Imagination Agent's functions."""
    p = ToolClass.PROPOSAL
    return [
        ToolDefinition(
            "shift_preview",
            p,
            "Translate the virtual target by a small step and redraw the ghost for inspection. Never moves the robot.",
            ShiftPreviewArgs,
            {"delta_xyz_m": [0.0, 0.01, 0.0], "frame": "base"},
        ),
        ToolDefinition(
            "rotate_preview",
            p,
            "Rotate the virtual target about its approach axis by at most 10 degrees and redraw the ghost.",
            RotatePreviewArgs,
            {"angle_deg": -5.0},
        ),
        ToolDefinition(
            "finish_imagination",
            p,
            "End the rehearsal: hand back the current preview ('ready') or drop the edits ('failed'). "
            "Ready means inspected, not executed or successful.",
            FinishImaginationArgs,
            {"status": "ready"},
            terminal=True,
        ),
    ]
