"""The cube-restack task, defined on robosuite's ``Stack``.

Start: the green cube B rests on the red cube A. Goal: A rests on B — robosuite's
stack criterion (A touches B, the gripper does not hold A) with A above B and neither
cube in the air (B on the table, A supported by B).
"""

from __future__ import annotations

import numpy as np
from robosuite.environments.manipulation.stack import Stack


class Restack(Stack):
    """robosuite ``Stack`` with B initially on A and the order-reversed goal."""

    def _reset_internal(self) -> None:
        super()._reset_internal()  # samples both cubes on the table
        if self.deterministic_reset:
            return
        # body_xpos is stale until the next forward pass: read A's joint instead
        a_pos = np.array(self.sim.data.get_joint_qpos(self.cubeA.joints[0])[:3])
        half_a = self.cubeA.size[2]
        half_b = self.cubeB.size[2]
        yaw = np.random.uniform(0.0, 2.0 * np.pi)
        quat_wxyz = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        b_pos = a_pos + np.array([0.0, 0.0, half_a + half_b + 1e-4])
        self.sim.data.set_joint_qpos(self.cubeB.joints[0], np.concatenate([b_pos, quat_wxyz]))
        self.sim.forward()

    def _check_success(self) -> bool:
        a = self.sim.data.body_xpos[self.cubeA_body_id]
        b = self.sim.data.body_xpos[self.cubeB_body_id]
        table_z = self.table_offset[2]
        half_a, half_b = self.cubeA.size[2], self.cubeB.size[2]
        b_on_table = abs(b[2] - (table_z + half_b)) < 0.01
        a_on_b = abs(a[2] - (b[2] + half_b + half_a)) < 0.01
        touching = self.check_contact(self.cubeA, self.cubeB)
        held = self._check_grasp(gripper=self.robots[0].gripper, object_geoms=self.cubeA)
        return bool(b_on_table and a_on_b and touching and not held)
