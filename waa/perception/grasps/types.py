"""What grasp proposals are made of: the sampler's settings and the seeds it returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from waa.perception.errors import PerceptionError
from waa.perception.grasps.gripper_model import GripperModel


class NoGraspError(PerceptionError):
    """No candidate fits the gripper and is free of collision; the message counts why."""


@dataclass(frozen=True)
class GraspConfig:
    """Settings of :func:`propose_grasps`.

    Attributes:
        gripper: Box model of the open gripper.
        width_margin: Free gap required between the object and each open pad (m).
        min_width: Narrowest pinch that counts as holding something (m).
        clearance: Growth of the gripper boxes against points (m).
        tip_clearance: Free space required past the fingertips (m): small, so a flat box
            can be pinched just above the surface it rests on.
        approach_distance: Length of the straight approach checked behind the pose (m).
        yaw_steps: Top-down closing directions over 180 degrees (plus the principal axes).
        depths: Top-down and rim depths of the TCP below the object's top (m).
        rim_samples: Rim points tried.
        rim_tilts_deg: Leans of the tilted rim pinches (degrees; empty: straight ones only).
        side_heights: Side-grasp heights as fractions of the object's height.
        side_depths: Side-grasp TCP depths past the object's near face (m).
        robot_xy: Robot base position (x, y); side grasps come from its side.
        flat_height: Objects lower than this (m) and wider than the opening get edge pinches.
        edge_heights: TCP heights of edge pinches above the object's lowest point (m).
        edge_inset: How far inside the object's outermost points an edge pinch is centred (m).
        min_points: Fewest region points accepted.
        max_seeds: Most seeds returned.
    """

    gripper: GripperModel = field(default_factory=GripperModel)
    width_margin: float = 0.005
    min_width: float = 0.003
    clearance: float = 0.002
    tip_clearance: float = 0.0005
    approach_distance: float = 0.05
    yaw_steps: int = 6
    depths: tuple[float, ...] = (0.0, 0.005, 0.01, 0.015, 0.02)
    rim_samples: int = 12
    rim_tilts_deg: tuple[float, ...] = (30.0,)
    side_heights: tuple[float, ...] = (0.35, 0.5, 0.65)
    side_depths: tuple[float, ...] = (0.0, 0.008, 0.015, 0.025)
    robot_xy: tuple[float, float] = (0.0, 0.0)
    flat_height: float = 0.04
    edge_heights: tuple[float, ...] = (0.011, 0.013, 0.016, 0.019)
    edge_inset: float = 0.004
    min_points: int = 20
    max_seeds: int = 8

    def __post_init__(self) -> None:
        if self.width_margin < 0 or self.clearance < 0 or self.approach_distance < 0:
            raise ValueError("width_margin, clearance and approach_distance must be >= 0")
        if self.gripper.max_opening - 2 * self.width_margin <= self.min_width:
            raise ValueError("the gripper's opening leaves no room for an object with these margins")
        if self.yaw_steps < 1 or self.rim_samples < 0 or self.max_seeds < 1 or self.min_points < 1:
            raise ValueError("yaw_steps, max_seeds and min_points must be >= 1, rim_samples >= 0")
        if not self.depths or any(d < 0 for d in self.depths + self.side_depths):
            raise ValueError("depths must be non-empty and >= 0")
        if any(not 0.0 <= f <= 1.0 for f in self.side_heights):
            raise ValueError("side_heights are fractions in [0, 1]")

    @property
    def max_width(self) -> float:
        """Widest object the gripper takes with its margins (m)."""
        return self.gripper.max_opening - 2 * self.width_margin


@dataclass(frozen=True)
class GraspSeed:
    """One scored grasp pose.

    Attributes:
        position: TCP (finger-pad midpoint) at the grasp (3,), base frame.
        quat_xyzw: Tool orientation: +Z the approach direction, +X the closing direction.
        approach: Unit approach direction (3,) (tool +Z).
        closing: Unit closing direction (3,) (tool +X).
        width: Width of the object between the pads (m).
        depth: How far the TCP lies inside the object from where the fingers meet it (m).
        kind: ``top-down``, ``rim``, ``tilted-rim``, ``side`` or ``edge``.
        yaw_deg: Angle of the closing direction in the base x-y plane (top-down and rim).
        clearance: Distance from the gripper boxes to the nearest other point (m).
        score: Higher is better.
        region: Label of the region it grasps.
        description: One line for the pilot.
    """

    position: NDArray[np.float64]
    quat_xyzw: NDArray[np.float64]
    approach: NDArray[np.float64]
    closing: NDArray[np.float64]
    width: float
    depth: float
    kind: str
    yaw_deg: float
    clearance: float
    score: float
    region: str
    description: str

    @property
    def matrix(self) -> NDArray[np.float64]:
        """4x4 TCP pose in the base frame."""
        T = np.eye(4)
        T[:3, :3] = Rotation.from_quat(self.quat_xyzw).as_matrix()
        T[:3, 3] = self.position
        return T

    def pregrasp(self, distance: float = 0.08) -> NDArray[np.float64]:
        """TCP position ``distance`` back along the approach (where the approach starts)."""
        return self.position - distance * self.approach
