"""Restoring recorded simulator states to read what the recording did not write down.

A trace keeps ``World.get_state()`` for every turn; a demonstration file (LIBERO, robomimic,
robosuite's own collection format) keeps the flattened MuJoCo state of every timestep. Restored
with ``World.set_state`` either gives the robot's proprioception (TCP pose, finger opening: what a
real robot also knows) and, through the world's privileged oracle, contacts, object positions,
supports and scene-joint positions (what only a simulator knows: flagged as privileged wherever it
is used).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from waa.skills.demos.types import PrivilegedObs

#: Purpose recorded in the world's ``privileged_uses`` when the segmenter reads ground truth.
PRIVILEGED_PURPOSE = "skill segmentation: contacts, object poses and supports of restored states"


class StateProbe:
    """Restores snapshots of one task into one world and reads each of them.

    Args:
        task: Registry task name of the snapshots.
        init_index: Init state to build the world at (the snapshot replaces it).
        model_xml: The recorded scene to build instead of the task's own (checked by
            :func:`~waa.skills.demos.model_xml.checked_model_xml`).
    """

    def __init__(self, task: str, init_index: int = 0, model_xml: str | None = None) -> None:
        from waa.world import make_world
        from waa.world.recorded_scene import make_recorded_world

        self.task = task
        self.model_xml = model_xml
        self.world = make_world(task, init_index) if model_xml is None else make_recorded_world(task, model_xml)

    def load_model(self, model_xml: str) -> None:
        """Rebuild the scene from another recorded model of the same task (one per robosuite demonstration)."""
        from waa.world.recorded_scene import load_model_xml

        if model_xml != self.model_xml:
            load_model_xml(self.world, model_xml)
            self.model_xml = model_xml

    def snapshot(self, flat: np.ndarray, gripper_closed: bool) -> dict[str, Any]:
        """A ``World.get_state()`` snapshot holding a recorded flattened MuJoCo state ``[time, qpos, qvel]``.

        Raises:
            WorldError: If the state does not have this world's length (another scene or robot).
        """
        from waa.world import WorldError

        w = self.world
        template = w.get_state()
        flat = np.asarray(flat, dtype=np.float64)
        if flat.shape != (len(template["mujoco"]),):
            raise WorldError(
                f"a recorded state has {flat.size} numbers; a state of our {w.task.name} world has "
                f"{len(template['mujoco'])} (another scene or robot)"
            )
        template.pop("gripper_action", None)  # not recorded: the finger command ramp is only needed to step on
        # the arm holds where the state has it ([time, qpos...]: qpos addresses shift by one)
        template.update(mujoco=flat.tolist(), gripper_closed=bool(gripper_closed))
        template["q_hold"] = flat[1 + np.asarray(w.arm_qpos_adr)].tolist()
        return template

    def read(self, state: dict[str, Any]) -> tuple[dict[str, Any], PrivilegedObs]:
        """Restore ``state``; returns the proprioception and the privileged observation."""
        w = self.world
        w.set_state(state)
        robot = w.robot_state()
        proprio = {
            "ee_position": [round(float(v), 5) for v in robot.tcp_position],
            "ee_quat_xyzw": [round(float(v), 5) for v in robot.tcp_quat_xyzw],
            "gripper_opening": round(float(robot.gripper_opening), 5),
        }
        return proprio, self._privileged()

    def _privileged(self) -> PrivilegedObs:
        w = self.world
        oracle = w.privileged(PRIVILEGED_PURPOSE)
        d = w.data
        labels = w.geom_labels
        pads = [int(g) for g in w.pad_geom_ids]
        objects = oracle.object_names()
        centres = {o: oracle.object_pose(o)[0] for o in objects}
        pairs: set[tuple[str, str]] = set()
        fingers: list[set[str]] = [set(), set()]
        supports: dict[str, set[str]] = {o: set() for o in objects}
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            a, b = labels[g1], labels[g2]
            if a == b:
                continue
            pairs.add((min(a, b), max(a, b)))
            for k, pad in enumerate(pads):
                if pad in (g1, g2):
                    other = b if g1 == pad else a
                    if other != "robot":
                        fingers[k].add(other)
            z = float(w.to_base(c.pos)[2])
            for obj, other in ((a, b), (b, a)):
                # a support touches the object below its centre; the robot holds, it does not support
                if obj in supports and other != "robot" and z < centres[obj][2] - 1e-3:
                    supports[obj].add(other)
        return PrivilegedObs(
            joints=self._scene_joints(),
            contacts=sorted(pairs),
            finger_contacts=[sorted(f) for f in fingers],
            object_positions={o: [round(float(v), 5) for v in np.asarray(p)] for o, p in centres.items()},
            supports={o: sorted(s) for o, s in supports.items()},
        )

    def _scene_joints(self) -> dict[str, float]:
        import mujoco

        w = self.world
        m, d = w.model, w.data
        out = {}
        for j in range(m.njnt):
            if int(m.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                continue
            if w.geom_labels_by_body[int(m.jnt_bodyid[j])] == "robot":
                continue
            out[mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint_{j}"] = round(
                float(d.qpos[m.jnt_qposadr[j]]), 5
            )
        return out

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> StateProbe:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
