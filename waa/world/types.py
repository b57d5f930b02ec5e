"""Plain data exchanged with a :class:`~waa.world.base.World`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera


@dataclass
class CameraFrame:
    """One rendered camera: RGB (H, W, 3) uint8, metric z-depth (H, W) float32 with
    ``inf`` where nothing was hit, and the calibration that produced them."""

    camera: Camera
    rgb: NDArray[np.uint8]
    depth: NDArray[np.float32]


@dataclass
class RobotState:
    """Proprioception in the robot base frame.

    Attributes:
        joint_positions: Arm joint angles (rad), shape (7,).
        gripper_opening: Distance between the finger pads (m).
        tcp_position: Finger-pad midpoint (m), shape (3,).
        tcp_quat_xyzw: Tool orientation; tool +Z points from the hand towards the
            fingertips (the approach direction).
    """

    joint_positions: NDArray[np.float64]
    gripper_opening: float
    tcp_position: NDArray[np.float64]
    tcp_quat_xyzw: NDArray[np.float64]

    @property
    def tcp_matrix(self) -> NDArray[np.float64]:
        """4x4 TCP pose in the base frame."""
        from scipy.spatial.transform import Rotation

        T = np.eye(4)
        T[:3, :3] = Rotation.from_quat(self.tcp_quat_xyzw).as_matrix()
        T[:3, 3] = self.tcp_position
        return T


@dataclass
class Observation:
    """What :meth:`World.observe` returns: the requested camera frames and the robot."""

    frames: dict[str, CameraFrame]
    robot: RobotState
    sim_time: float = 0.0


@dataclass
class PathResult:
    """Outcome of following a joint-space path.

    Attributes:
        reached: Whether the final configuration was reached within tolerance.
        steps: Control steps used.
        final_joint_error: Max absolute joint error at the end (rad).
        contacts: Names of the things the robot touched on the way (not itself).
        stopped_reason: Why execution stopped early, empty when it did not.
    """

    reached: bool
    steps: int
    final_joint_error: float
    contacts: list[str] = field(default_factory=list)
    stopped_reason: str = ""


@dataclass
class GripperResult:
    """Outcome of an open/close command: final finger-pad opening and whether the
    fingers came to rest."""

    opening: float
    settled: bool
    steps: int
