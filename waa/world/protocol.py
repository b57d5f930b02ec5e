"""What the motion and perception rooms need of a world whose scene is a MuJoCo model.

Rehearsal plans in a copy of the simulator's scene, and the simulator point-cloud source
renders it; both read the model through this protocol rather than an untyped world. A real
robot implements :class:`~waa.world.base.World` only; it would need a perceived scene model
(a different planning backend) instead.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.world.camera import Camera
from waa.world.types import GripperResult, PathResult, RobotState


@runtime_checkable
class MujocoWorld(Protocol):
    """A world backed by a live MuJoCo model (``SimWorld`` and its benchmarks).

    Attributes:
        model, data: The live simulator (read-only for callers: planning works on copies).
        arm_joint_ids, arm_qpos_adr, arm_dof_adr: The 7 arm joints and their qpos / dof addresses.
        finger_qpos_adr: qpos addresses of the two finger joints.
        joint_limits: (7, 2) arm joint limits, rad.
        robot_geom: Per-geom mask of the robot's geoms.
        geom_labels: Object label per geom; ``geom_labels_by_body`` the same per body.
        pad_geom_ids: The two finger-pad collision geoms.
        T_world_base, T_base_world: Robot base pose in the world and its inverse.
    """

    model: mujoco.MjModel
    data: mujoco.MjData
    arm_joint_ids: NDArray[np.intp]
    arm_qpos_adr: NDArray[np.intp]
    arm_dof_adr: NDArray[np.intp]
    finger_qpos_adr: NDArray[np.intp]
    joint_limits: NDArray[np.float64]
    robot_geom: NDArray[np.bool_]
    geom_labels: list[str]
    geom_labels_by_body: Any
    pad_geom_ids: Any
    T_world_base: NDArray[np.float64]
    T_base_world: NDArray[np.float64]

    def robot_state(self) -> RobotState: ...

    def follow_joint_path(self, path: ArrayLike, settle: bool = True) -> PathResult: ...

    def set_gripper(self, closed: bool) -> GripperResult: ...

    def camera(self, name: str, width: int = 256, height: int = 256) -> Camera: ...

    def render(self, camera: Camera) -> Any: ...

    def to_base(self, p_world: ArrayLike) -> NDArray[np.float64]: ...

    def privileged(self, purpose: str) -> Any: ...


def missing_members(world: Any) -> list[str]:
    """Members of :class:`MujocoWorld` that ``world`` lacks (empty when it is one)."""
    names = [*MujocoWorld.__annotations__, *(n for n, v in vars(MujocoWorld).items() if callable(v) and n[0] != "_")]
    return [n for n in names if not hasattr(world, n)]
