"""What a robosuite scene's MuJoCo model is made of, looked up once per build.

The Panda's joints and their address ranges, the finger pads and grip site, the robot base
frame, and a label per body and geom: a geom belongs to the top-level body that owns it,
and every part of the robot (arm, gripper, mount) is labelled ``robot``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.world.errors import SimulatorError

ARM_DOF = 7


def root_label(model: mujoco.MjModel, body_id: int) -> str:
    """Name of the top-level body that owns ``body_id`` (robot parts -> ``robot``)."""
    root = int(model.body_rootid[body_id])
    name = model.body(root).name or f"body{root}"
    if name.startswith(("robot0_", "gripper0_", "mount0_")):
        return "robot"
    return name.removesuffix("_main")


@dataclass(frozen=True)
class ModelIndex:
    """Ids and addresses of a scene's robot parts, its base frame and its labels.

    Attributes:
        arm_joint_ids: MuJoCo ids of ``robot0_joint1..7``.
        arm_qpos_adr: Their ``qpos`` addresses.
        arm_dof_adr: Their ``qvel`` addresses.
        joint_limits: ``(7, 2)`` joint ranges (rad).
        finger_qpos_adr: ``qpos`` addresses of the two finger joints.
        pad_geom_ids: Collision geoms of the two finger pads.
        grip_site_id: The site between the fingers (the TCP).
        base_body_id: The robot's base body.
        T_world_base: Pose of the robot base in the world (4x4); ``T_base_world`` its inverse.
        labels_by_body: A label per body (:func:`root_label`).
        geom_labels: A label per geom (its body's).
        robot_geom: Per geom, whether it is part of the robot.
    """

    arm_joint_ids: NDArray[np.int64]
    arm_qpos_adr: NDArray[np.int64]
    arm_dof_adr: NDArray[np.int64]
    joint_limits: NDArray[np.float64]
    finger_qpos_adr: NDArray[np.int64]
    pad_geom_ids: NDArray[np.int64]
    grip_site_id: int
    base_body_id: int
    T_world_base: NDArray[np.float64]
    T_base_world: NDArray[np.float64]
    labels_by_body: list[str]
    geom_labels: list[str]
    robot_geom: NDArray[np.bool_]


def index_model(m: mujoco.MjModel, d: mujoco.MjData) -> ModelIndex:
    """Look up a scene's :class:`ModelIndex` (``d`` is forwarded to read the base pose).

    Raises:
        SimulatorError: The scene has no Panda arm.
    """
    jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"robot0_joint{i}") for i in range(1, ARM_DOF + 1)]
    if min(jids) < 0:
        raise SimulatorError("the scene has no Panda arm joints robot0_joint1..7")
    fj = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"gripper0_finger_joint{i}") for i in (1, 2)]
    base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot0_base")
    mujoco.mj_forward(m, d)
    T = np.eye(4)
    T[:3, :3] = d.xmat[base].reshape(3, 3)
    T[:3, 3] = d.xpos[base]
    by_body = [root_label(m, b) for b in range(m.nbody)]
    geom_labels = [by_body[int(m.geom_bodyid[g])] for g in range(m.ngeom)]
    return ModelIndex(
        arm_joint_ids=np.array(jids),
        arm_qpos_adr=m.jnt_qposadr[jids].copy(),
        arm_dof_adr=m.jnt_dofadr[jids].copy(),
        joint_limits=m.jnt_range[jids].copy(),
        finger_qpos_adr=m.jnt_qposadr[fj].copy(),
        pad_geom_ids=np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"gripper0_finger{i}_pad_collision") for i in (1, 2)]
        ),
        grip_site_id=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "gripper0_grip_site"),
        base_body_id=base,
        T_world_base=T,
        T_base_world=np.linalg.inv(T),
        labels_by_body=by_body,
        geom_labels=geom_labels,
        robot_geom=np.array([lbl == "robot" for lbl in geom_labels]),
    )
