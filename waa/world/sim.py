"""Machinery shared by the MuJoCo worlds built on robosuite (LIBERO-Pro, robosuite).

Subclasses say how to build an environment for a task, how to put it in an init
state and what the instruction is; everything a :class:`World` promises (rendering,
calibration, proprioception, path following, gripper, snapshots) lives here.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from waa.world.base import World, joint_path_array
from waa.world.camera import Camera
from waa.world.errors import SimulatorError, WorldError
from waa.world.model_index import ARM_DOF, index_model
from waa.world.pointcloud import PointCloud, fuse_frames, ring_cameras
from waa.world.privileged import SimOracle
from waa.world.registry import TaskSpec, get_task
from waa.world.render import MujocoRenderer
from waa.world.sim_config import SimWorldConfig
from waa.world.state_check import check_state
from waa.world.steps import StepCommand
from waa.world.types import CameraFrame, GripperResult, Observation, PathResult, RobotState

# MuJoCo cameras look along -z with y up; OpenCV cameras along +z with y down.
_MJ_TO_CV = np.diag([1.0, -1.0, -1.0])


class SimWorld(World):
    """A robosuite-based MuJoCo world; see the module docstring."""

    #: Registry families this world runs.
    families: tuple[str, ...] = ()
    default_cameras = ("agentview", "robot0_eye_in_hand")

    def __init__(self, config: SimWorldConfig | None = None) -> None:
        self.config = config or SimWorldConfig()
        self._env: Any = None
        self._spec: TaskSpec | None = None
        self._renderer: MujocoRenderer | None = None
        self._q_hold = np.zeros(ARM_DOF)
        self._gripper_closed = False
        self._init_index = -1
        #: Purposes for which privileged simulator information was read.
        self.privileged_uses: set[str] = set()

    # ------------------------------------------------------------------ subclass hooks
    @abstractmethod
    def _build_env(self, spec: TaskSpec) -> Any:
        """Build the robosuite environment for ``spec`` (camera observations off)."""

    @abstractmethod
    def _load_init_state(self, spec: TaskSpec, init_index: int) -> None:
        """Put the built environment into init state ``init_index``."""

    @abstractmethod
    def _check_success(self) -> bool:
        """The benchmark's own success predicate."""

    def benchmark_goal(self) -> list[list[str]]:
        """Goal predicates of the task when the benchmark states them; privileged: read through
        ``privileged().goal_predicates()``, which records the access."""
        return []

    def _env_kwargs(self) -> dict[str, Any]:
        """robosuite constructor arguments every world uses: a Panda on our joint
        controller, no camera observations or renderer of robosuite's own (we render on
        demand), no episode horizon, and soft resets (init states are loaded explicitly)."""
        return {
            "robots": ["Panda"],
            "controller_configs": self._controller_config(),
            "use_camera_obs": False,
            "has_renderer": False,
            "has_offscreen_renderer": False,
            "ignore_done": True,
            "horizon": 10**7,
            "hard_reset": False,
            "control_freq": self.config.control_freq,
        }

    def _controller_config(self) -> dict[str, Any]:
        import robosuite

        cfg = robosuite.load_controller_config(default_controller="JOINT_POSITION")
        cfg["kp"] = self.config.kp
        cfg["output_max"] = self.config.max_joint_step
        cfg["output_min"] = -self.config.max_joint_step
        return cfg

    # ------------------------------------------------------------------ lifecycle
    def reset(self, task: str, init_index: int = 0) -> Observation:
        spec = get_task(task)
        if spec.family not in self.families:
            raise WorldError(f"{task} belongs to the {spec.family!r} world, not {type(self).__name__}")
        spec.check_init_index(init_index)
        try:
            if self._spec is None or self._spec.name != spec.name:
                self.close()
                self._env = self._build_env(spec)
                self._spec = spec
                self._index_model()
            self._load_init_state(spec, init_index)
            mujoco.mj_forward(self.model, self.data)
        except WorldError:
            raise
        except Exception as exc:  # the simulator's own errors carry little context
            self.close()
            raise SimulatorError(f"could not reset {task} (init {init_index}): {exc!r}") from exc
        self._init_index = init_index
        self._q_hold = self._arm_q().copy()
        self._gripper_closed = False
        for _ in range(self.config.init_settle_steps):
            self._step()
        return self.observe([])

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._env is not None:
            try:
                self._env.close()
            except Exception:  # closing a half-built env must not mask the real error
                pass
        self._env = None
        self._spec = None

    @property
    def task(self) -> TaskSpec:
        if self._spec is None:
            raise WorldError("no task loaded: call reset(task, init_index) first")
        return self._spec

    @property
    def init_index(self) -> int:
        return self._init_index

    @property
    def instruction(self) -> str:
        return self.task.instruction

    @property
    def env(self) -> Any:
        """The underlying robosuite environment (for world-room code only)."""
        if self._env is None:
            raise WorldError("no task loaded: call reset(task, init_index) first")
        return self._env

    @property
    def sim(self) -> Any:
        return self.env.sim

    @property
    def model(self) -> mujoco.MjModel:
        return self.sim.model._model

    @property
    def data(self) -> mujoco.MjData:
        return self.sim.data._data

    @property
    def sim_time(self) -> float:
        return float(self.data.time) if self._env is not None else 0.0

    def _index_model(self) -> None:
        index = index_model(self.model, self.data)
        self.arm_joint_ids, self.arm_qpos_adr, self.arm_dof_adr = (
            index.arm_joint_ids,
            index.arm_qpos_adr,
            index.arm_dof_adr,
        )
        self.joint_limits, self.finger_qpos_adr, self.pad_geom_ids = (
            index.joint_limits,
            index.finger_qpos_adr,
            index.pad_geom_ids,
        )
        self.grip_site_id, self.base_body_id = index.grip_site_id, index.base_body_id
        self.T_world_base, self.T_base_world = index.T_world_base, index.T_base_world
        self.geom_labels_by_body, self.geom_labels, self.robot_geom = (
            index.labels_by_body,
            index.geom_labels,
            index.robot_geom,
        )

    # ------------------------------------------------------------------ cameras
    def camera_names(self) -> list[str]:
        return [self.model.camera(i).name for i in range(self.model.ncam)]

    def camera(self, name: str, width: int = 256, height: int = 256) -> Camera:
        cid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        if cid < 0:
            raise WorldError(f"unknown camera {name!r}; cameras are: {', '.join(self.camera_names())}")
        T_world_cam = np.eye(4)
        T_world_cam[:3, :3] = self.data.cam_xmat[cid].reshape(3, 3) @ _MJ_TO_CV
        T_world_cam[:3, 3] = self.data.cam_xpos[cid]
        fovy = float(self.model.cam_fovy[cid])
        return Camera.from_fovy(name, width, height, fovy, self.T_base_world @ T_world_cam)

    def render(self, camera: Camera) -> CameraFrame:
        view = self.renderer().render(self.data, camera, rgb=True, depth=True)
        return CameraFrame(camera, view.rgb, view.depth)

    def renderer(self) -> MujocoRenderer:
        """The offscreen renderer of this world's model (made at first use; the oracle renders segmentation with it)."""
        if self._renderer is None:
            self._renderer = MujocoRenderer(self.model, self.T_world_base, self.config.show_collision_geoms)
        return self._renderer

    def workspace_center(self) -> NDArray[np.float64]:
        """A point on the table top in front of the robot (base frame)."""
        return self.to_base(self._table_center_world())

    @abstractmethod
    def _table_center_world(self) -> NDArray[np.float64]:
        """World-frame centre of the table top."""

    def to_base(self, p_world: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(p_world, dtype=np.float64)
        return p @ self.T_base_world[:3, :3].T + self.T_base_world[:3, 3]

    def fusion_cameras(self, size: int = 256) -> list[Camera]:
        """Cameras fused into the scene point cloud: the scene's agentview plus a
        ring of virtual viewpoints around the workspace."""
        return [self.camera("agentview", size, size), *ring_cameras(self.workspace_center(), size)]

    def scene_point_cloud(
        self, cameras: list[Camera] | None = None, size: int = 256, voxel: float | None = 0.004
    ) -> PointCloud:
        """Coloured base-frame cloud fused from ``cameras`` (default: :meth:`fusion_cameras`)."""
        frames = [self.render(c) for c in (cameras or self.fusion_cameras(size))]
        return fuse_frames(frames, voxel=voxel)[0]

    def privileged(self, purpose: str) -> SimOracle:
        """Ground-truth access (object names, poses, segmentation); the access is
        recorded in :attr:`privileged_uses` for the episode trace."""
        self.privileged_uses.add(purpose)
        return SimOracle(self)

    # ------------------------------------------------------------------ robot
    def _arm_q(self) -> NDArray[np.float64]:
        return self.data.qpos[self.arm_qpos_adr]

    def gripper_opening(self) -> float:
        q = self.data.qpos[self.finger_qpos_adr]
        return float(q[0] - q[1])

    def tcp_pose_world(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Finger-pad midpoint and tool rotation (world frame)."""
        pos = self.data.geom_xpos[self.pad_geom_ids].mean(axis=0)
        R = self.data.site_xmat[self.grip_site_id].reshape(3, 3)
        return pos.copy(), R.copy()

    def robot_state(self) -> RobotState:
        pos, R = self.tcp_pose_world()
        Rb = self.T_base_world[:3, :3] @ R
        return RobotState(
            joint_positions=self._arm_q().copy(),
            gripper_opening=self.gripper_opening(),
            tcp_position=self.to_base(pos),
            tcp_quat_xyzw=Rotation.from_matrix(Rb).as_quat(),
        )

    # ------------------------------------------------------------------ control
    def _step(self, q_target: NDArray[np.float64] | None = None) -> None:
        q_target = self._q_hold if q_target is None else q_target
        delta = np.clip((q_target - self._arm_q()) / self.config.max_joint_step, -1.0, 1.0)
        action = np.concatenate([delta, [1.0 if self._gripper_closed else -1.0]])
        for observe in self.step_observers:  # control-rate recording (waa.world.step_recorder); none by default
            observe(self, StepCommand(q_target.copy(), self._gripper_closed, action.copy()))
        try:
            self.env.step(action)
        except Exception as exc:
            raise SimulatorError(f"simulator step failed: {exc!r}") from exc
        if not np.all(np.isfinite(self.data.qpos)):
            raise SimulatorError("simulation became unstable (non-finite state)")

    def _robot_contacts(self) -> set[str]:
        d = self.data
        out: set[str] = set()
        for i in range(d.ncon):
            g1, g2 = int(d.contact[i].geom1), int(d.contact[i].geom2)
            r1, r2 = self.robot_geom[g1], self.robot_geom[g2]
            if r1 != r2:
                out.add(self.geom_labels[g2 if r1 else g1])
        return out

    def follow_joint_path(self, path: ArrayLike, settle: bool = True) -> PathResult:
        """Feed the path one waypoint per control step, then converge on its end."""
        waypoints = joint_path_array(path, ARM_DOF)
        lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
        if np.any(waypoints < lo - 1e-6) or np.any(waypoints > hi + 1e-6):
            raise WorldError("joint path leaves the arm's joint limits; nothing was executed")
        contacts: set[str] = set()
        steps = 0
        for q in waypoints:
            self._step(q)
            steps += 1
            contacts |= self._robot_contacts()
        goal = waypoints[-1]
        self._q_hold = goal.copy()
        if settle:
            for _ in range(self.config.settle_steps):
                err = np.max(np.abs(self._arm_q() - goal))
                if err < self.config.settle_tol and np.max(np.abs(self.data.qvel[self.arm_dof_adr])) < 0.02:
                    break
                self._step(goal)
                steps += 1
                contacts |= self._robot_contacts()
        err = float(np.max(np.abs(self._arm_q() - goal)))
        reached = err < max(self.config.settle_tol * 2.5, 5e-3)
        reason = "" if reached else f"stopped {err:.3f} rad from the goal (blocked or too slow)"
        return PathResult(reached, steps, err, sorted(contacts), reason)

    def set_gripper(self, closed: bool) -> GripperResult:
        self._gripper_closed = bool(closed)
        prev = self.gripper_opening()
        still = 0
        for step in range(1, self.config.gripper_steps + 1):
            self._step()
            now = self.gripper_opening()
            still = still + 1 if abs(now - prev) < 2e-4 else 0
            prev = now
            if still >= 3 and step >= 5:
                return GripperResult(now, True, step)
        return GripperResult(self.gripper_opening(), False, self.config.gripper_steps)

    @property
    def gripper_closed(self) -> bool:
        """The last gripper command (True = close)."""
        return self._gripper_closed

    def success(self) -> bool:
        return bool(self._check_success())

    # ------------------------------------------------------------------ snapshots
    def _gripper_model(self) -> Any:
        return self.env.robots[0].gripper

    def get_state(self) -> dict[str, Any]:
        return {
            "task": self.task.name,
            "init_index": self._init_index,
            "mujoco": self.sim.get_state().flatten().tolist(),
            "q_hold": self._q_hold.tolist(),
            "gripper_closed": self._gripper_closed,
            # robosuite ramps the finger command towards the target step by step: without it a
            # restored grasp starts from a weak command and the held object slips out
            "gripper_action": self._gripper_model().current_action.tolist(),
        }

    def reload_model(self, xml: str) -> None:
        """Replace the scene with the MuJoCo model ``xml`` (same task and robot; a checked model: see
        :mod:`waa.world.recorded_scene`), then index it again as a freshly built world is."""
        self.env.reset_from_xml_string(xml)
        self.env.sim.forward()
        if self._renderer is not None:  # drawn for the old model
            self._renderer.close()
            self._renderer = None
        self._index_model()
        mujoco.mj_forward(self.model, self.data)
        self._q_hold = self._arm_q().copy()

    def set_state(self, state: dict[str, Any]) -> None:
        if not isinstance(state, dict) or state.get("task") != self.task.name:
            task = state.get("task") if isinstance(state, dict) else None
            raise WorldError(f"snapshot is of task {task!r}, the world runs {self.task.name!r}")
        check_state(state, self.get_state())
        self.sim.set_state_from_flattened(np.asarray(state["mujoco"], dtype=np.float64))
        self.sim.forward()
        self._q_hold = np.asarray(state["q_hold"], dtype=np.float64)
        self._gripper_closed = bool(state["gripper_closed"])
        if "gripper_action" in state:
            self._gripper_model().current_action = np.asarray(state["gripper_action"], dtype=np.float64)
        self._init_index = int(state.get("init_index", self._init_index))
