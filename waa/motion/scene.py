"""A planning copy of a live MuJoCo world: forward kinematics, collisions, a held object.

The copy shares nothing with the live simulation: planning sets arm joints in it and
runs ``mj_kinematics`` + ``mj_collision`` only, so the physical world never changes.

Collision bits are rewritten in the copy so that MuJoCo itself only reports pairs that
matter (scene-vs-scene contacts, e.g. objects resting on the table, are never
generated):

* moving robot geoms (links 1-7, hand, fingers) keep their own bits (self-collision as
  in the live model, adjacent links excluded by MuJoCo) plus bit 2 to meet the scene
  and bit 4 to meet the robot's static base (except link 1, which sits on it);
* the scene -- table, objects -- gets ``contype=0, conaffinity=2`` and the static base
  / mount ``contype=0, conaffinity=4``: they meet moving robot geoms and nothing else;
* a held object becomes part of the robot: ``contype=2|4, conaffinity=1``, and its
  free joint follows the tool frame rigidly.

A clearance is added as geom margin, so "in collision" means "closer than
``clearance``" and the depth reported is ``clearance``-relative penetration
``-dist`` (negative = a gap smaller than the clearance).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from waa.motion.config import CollisionConfig
from waa.motion.errors import UnsupportedWorldError
from waa.perception.grounding.sim_names import SceneNames
from waa.world.protocol import MujocoWorld, missing_members

#: How far (rad) a contact may have pushed a joint past its limit for the scene to plan from
#: the nearest configuration inside the limits (the controller pulls the joint back in on the
#: first waypoint); further out, the start stays invalid and motions are refused.
START_LIMIT_SLACK = 0.05

_LEFT = ("gripper0_leftfinger", "gripper0_finger_joint1_tip")
_RIGHT = ("gripper0_rightfinger", "gripper0_finger_joint2_tip")


def require_mujoco_world(world: Any) -> None:
    """Raise :class:`UnsupportedWorldError` unless ``world`` is a :class:`~waa.world.protocol.MujocoWorld`."""
    if not isinstance(world, MujocoWorld):
        missing = missing_members(world)
        raise UnsupportedWorldError(
            f"{type(world).__name__} exposes no MuJoCo scene model (missing {', '.join(missing)}); "
            "the motion room plans in a simulator copy of the scene"
        )


@dataclass(frozen=True)
class HeldObject:
    """An object carried by the hand: its label, free-joint address and pose in the tool frame."""

    label: str
    qpos_adr: int
    T_tool_obj: NDArray[np.float64]


class PlanningScene:
    """Planning copy of ``world``'s scene; call :meth:`sync` to catch up with the live state.

    Attributes:
        model, data: The private MuJoCo copy.
        arm_qpos_adr: qpos addresses of the 7 arm joints.
        joint_limits: (7, 2) arm joint limits (rad).
        T_world_base: Robot base pose in the world.
        held: The object attached to the hand, if any.
    """

    def __init__(self, world: MujocoWorld, config: CollisionConfig | None = None) -> None:
        require_mujoco_world(world)
        self.config = config or CollisionConfig()
        self.source_model = world.model
        self.model: mujoco.MjModel = copy.deepcopy(world.model)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.arm_qpos_adr = np.asarray(world.arm_qpos_adr, dtype=int)
        self.arm_dof_adr = np.asarray(world.arm_dof_adr, dtype=int)
        self.joint_limits = np.asarray(world.joint_limits, dtype=np.float64)
        self.T_world_base = np.asarray(world.T_world_base, dtype=np.float64)
        self.T_base_world = np.linalg.inv(self.T_world_base)
        self.labels: list[str] = list(world.geom_labels)
        self.body_names = [m.body(b).name for b in range(m.nbody)]
        #: How messages name the scene's labels and bodies (look-alikes numbered as of the last sync).
        self.names = SceneNames(world.model, world.geom_labels_by_body)
        self.site_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "gripper0_grip_site")
        self.pad_ids = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"gripper0_finger{i}_pad_collision") for i in (1, 2)
        ]
        moving_bodies = self._moving_bodies(m, world)
        robot = np.asarray(world.robot_geom, dtype=bool)
        gbody = m.geom_bodyid
        self.robot = robot
        self.moving = robot & moving_bodies[gbody]
        static_robot_body = np.zeros(m.nbody, dtype=bool)
        static_robot_body[gbody[robot & ~self.moving]] = True
        self._on_base = self.moving & static_robot_body[m.body_parentid[gbody]]
        self.gripper = self.moving & np.array([self.body_names[b].startswith("gripper0_") for b in gbody])
        self.left = np.array([self.body_names[b] in _LEFT for b in gbody])
        self.right = np.array([self.body_names[b] in _RIGHT for b in gbody])
        self._contype0 = m.geom_contype.copy()
        self._conaff0 = m.geom_conaffinity.copy()
        self._margin0 = m.geom_margin.copy()
        free = np.flatnonzero(m.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
        #: qpos addresses of every free joint's position (objects), to notice a moved scene.
        self.free_pos_adr = np.array([m.jnt_qposadr[j] + k for j in free for k in range(3)], dtype=int)
        self.held: HeldObject | None = None
        self.held_geoms = np.zeros(m.ngeom, dtype=bool)
        self.tcp_offset = np.zeros(3)
        self._q_sync = np.zeros(len(self.arm_qpos_adr))
        self.sync(world)

    @staticmethod
    def _moving_bodies(m: mujoco.MjModel, world: MujocoWorld) -> NDArray[np.bool_]:
        """Bodies below the first arm joint (they move with the arm)."""
        j1_body = int(m.jnt_bodyid[int(world.arm_joint_ids[0])]) if hasattr(world, "arm_joint_ids") else 0
        out = np.zeros(m.nbody, dtype=bool)
        for b in range(m.nbody):
            p = b
            while p > 0 and p != j1_body:
                p = int(m.body_parentid[p])
            out[b] = p == j1_body and j1_body > 0
        return out

    # ------------------------------------------------------------------ state
    def sync(self, world: MujocoWorld, held: str | None | bool = True) -> None:
        """Copy the live state (objects, fingers, arm) and re-detect the held object.

        Args:
            world: The live world this scene was made from.
            held: ``True`` detects a grasp from live contacts (gripper closed and an
                object touching both fingers); a label forces that object to be held;
                ``None``/``False`` plans with nothing attached.
        """
        live_d = world.data
        d = self.data
        d.qpos[:] = live_d.qpos
        d.qvel[:] = 0.0
        if self.model.nmocap:
            d.mocap_pos[:] = live_d.mocap_pos
            d.mocap_quat[:] = live_d.mocap_quat
        q = live_d.qpos[self.arm_qpos_adr].copy()
        lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
        over = float(np.max(np.maximum(lo - q, q - hi)))
        if 0.0 < over <= START_LIMIT_SLACK:  # pushed past a limit by a contact: plan from just inside it
            q = np.clip(q, lo, hi)
            d.qpos[self.arm_qpos_adr] = q
        mujoco.mj_kinematics(self.model, d)
        self.names.refresh(live_d)  # the live data: its cameras are posed (the copy runs kinematics only)
        self._q_sync = q
        R = d.site_xmat[self.site_id].reshape(3, 3)
        pad_mid = d.geom_xpos[self.pad_ids].mean(axis=0)
        self.tcp_offset = R.T @ (pad_mid - d.site_xpos[self.site_id])
        label = self._detect_held(world) if held is True else (held or None)
        self._attach(label)

    def _detect_held(self, world: MujocoWorld) -> str | None:
        if not getattr(world, "gripper_closed", False):
            return None
        d = world.data
        touching: dict[str, set[str]] = {}
        for g1, g2 in d.contact.geom[: d.ncon]:
            for a, b in ((g1, g2), (g2, g1)):
                if (self.left[a] or self.right[a]) and not self.moving[b] and self.labels[b] != "robot":
                    touching.setdefault(self.labels[b], set()).add("L" if self.left[a] else "R")
        both = [lbl for lbl, sides in touching.items() if sides == {"L", "R"}]
        return both[0] if both else None

    def _attach(self, label: str | None) -> None:
        m = self.model
        m.geom_contype[:] = self._contype0
        m.geom_conaffinity[:] = self._conaff0
        m.geom_margin[:] = self._margin0
        self.held = None
        self.held_geoms = np.zeros(m.ngeom, dtype=bool)
        if label is not None:
            geoms = np.array([lbl == label for lbl in self.labels])
            if not geoms.any():
                raise ValueError(f"cannot attach {label!r}: no such object in the scene")
            root = int(m.body_rootid[int(m.geom_bodyid[np.flatnonzero(geoms)[0]])])
            jadr = int(m.body_jntadr[root])
            if jadr >= 0 and m.jnt_type[jadr] == mujoco.mjtJoint.mjJNT_FREE:
                T_obj = np.eye(4)
                T_obj[:3, 3] = self.data.xpos[root]
                T_obj[:3, :3] = self.data.xmat[root].reshape(3, 3)
                self.held = HeldObject(label, int(m.jnt_qposadr[jadr]), np.linalg.inv(self._T_site()) @ T_obj)
                self.held_geoms = geoms
        collide = (self._contype0 | self._conaff0) > 0
        mov = self.moving & collide
        m.geom_contype[mov] = self._contype0[mov] | 2 | 4
        # the first moving link sits on the static base by design: it never meets it
        m.geom_contype[mov & self._on_base] = self._contype0[mov & self._on_base] | 2
        held = self.held_geoms & collide
        m.geom_contype[held] = 2 | 4
        m.geom_conaffinity[held] = 1
        base = collide & self.robot & ~self.moving
        m.geom_contype[base] = 0
        m.geom_conaffinity[base] = 4
        rest = collide & ~self.robot & ~held
        m.geom_contype[rest] = 0
        m.geom_conaffinity[rest] = 2
        m.geom_margin[mov | held] = self.config.clearance

    # ------------------------------------------------------------------ kinematics
    def _T_site(self) -> NDArray[np.float64]:
        T = np.eye(4)
        T[:3, :3] = self.data.site_xmat[self.site_id].reshape(3, 3)
        T[:3, 3] = self.data.site_xpos[self.site_id]
        return T

    @property
    def q_current(self) -> NDArray[np.float64]:
        """Arm configuration last synced from the live world (or last set)."""
        return self._q_sync.copy()

    def set_arm(self, q: ArrayLike) -> None:
        """Put the arm (and a held object) at ``q`` and run forward kinematics."""
        d = self.data
        d.qpos[self.arm_qpos_adr] = q
        mujoco.mj_kinematics(self.model, d)
        if self.held is not None:
            T = self._T_site() @ self.held.T_tool_obj
            a = self.held.qpos_adr
            d.qpos[a : a + 3] = T[:3, 3]
            quat = Rotation.from_matrix(T[:3, :3]).as_quat()
            d.qpos[a + 3 : a + 7] = quat[[3, 0, 1, 2]]
            mujoco.mj_kinematics(self.model, d)

    def tcp_pose(self, q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """TCP position and rotation in the base frame at arm configuration ``q``."""
        self.set_arm(q)
        return self.tcp_from_site(self._T_site())

    def tcp_from_site(self, T_world_site: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Base-frame TCP pose from a world-frame grip-site pose."""
        R = T_world_site[:3, :3]
        p = T_world_site[:3, 3] + R @ self.tcp_offset
        Rb = self.T_base_world[:3, :3]
        return Rb @ p + self.T_base_world[:3, 3], Rb @ R

    def site_target(self, position: ArrayLike, R_base: ArrayLike) -> NDArray[np.float64]:
        """World-frame grip-site pose that puts the TCP at ``position`` with rotation ``R_base``."""
        T = np.eye(4)
        T[:3, :3] = self.T_world_base[:3, :3] @ np.asarray(R_base)
        tcp_world = self.T_world_base[:3, :3] @ np.asarray(position) + self.T_world_base[:3, 3]
        T[:3, 3] = tcp_world - T[:3, :3] @ self.tcp_offset
        return T
