"""Privileged simulator information: object names, true poses, segmentation.

Nothing here exists on a real robot. Code reaches it only through
:meth:`SimWorld.privileged`, which records the access so every trace can say that
privileged information was used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.world.camera import Camera
from waa.world.errors import WorldError
from waa.world.pointcloud import PointCloud, fuse_frames
from waa.world.types import CameraFrame

if TYPE_CHECKING:
    from waa.world.sim import SimWorld


class SimOracle:
    """Ground truth of a :class:`SimWorld` (see the module docstring)."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world

    @property
    def label_names(self) -> list[str]:
        """Distinct labels: ``robot``, ``table``, object and fixture names."""
        return sorted(set(self.world.geom_labels))

    def object_names(self) -> list[str]:
        """Movable objects (those on a free joint), by label."""
        return sorted(self._free_joints())

    def _free_joints(self) -> dict[str, int]:
        m = self.world.model
        out = {}
        for j in range(m.njnt):
            if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                label = self.world.geom_labels_by_body[int(m.jnt_bodyid[j])]
                if label != "robot":
                    out[label] = j
        return out

    def object_pose(self, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Position and quaternion (xyzw) of a movable object's body, base frame."""
        j = self._joint(name)
        w = self.world
        q = w.data.qpos[w.model.jnt_qposadr[j] : w.model.jnt_qposadr[j] + 7]
        from scipy.spatial.transform import Rotation

        R = w.T_base_world[:3, :3] @ Rotation.from_quat(q[3:7], scalar_first=True).as_matrix()
        return w.to_base(q[:3]), Rotation.from_matrix(R).as_quat()

    def set_object_pose(self, name: str, position: ArrayLike, quat_xyzw: ArrayLike | None = None) -> None:
        """Teleport a movable object (base frame); velocities are zeroed."""
        from scipy.spatial.transform import Rotation

        w = self.world
        j = self._joint(name)
        adr, dadr = w.model.jnt_qposadr[j], w.model.jnt_dofadr[j]
        p_world = w.T_world_base[:3, :3] @ np.asarray(position, float) + w.T_world_base[:3, 3]
        if quat_xyzw is None:
            q_wxyz = w.data.qpos[adr + 3 : adr + 7].copy()
        else:
            R = w.T_world_base[:3, :3] @ Rotation.from_quat(quat_xyzw).as_matrix()
            q_wxyz = Rotation.from_matrix(R).as_quat(scalar_first=True)
        w.data.qpos[adr : adr + 3] = p_world
        w.data.qpos[adr + 3 : adr + 7] = q_wxyz
        w.data.qvel[dadr : dadr + 6] = 0.0
        mujoco.mj_forward(w.model, w.data)

    def set_joint(self, joint_name: str, value: float) -> None:
        """Set a scene joint (drawer slide, stove knob …) by its MuJoCo name."""
        w = self.world
        j = mujoco.mj_name2id(w.model, mujoco.mjtObj.mjOBJ_JOINT, joint_name)
        if j < 0:
            raise WorldError(f"unknown joint {joint_name!r}")
        w.data.qpos[w.model.jnt_qposadr[j]] = value
        mujoco.mj_forward(w.model, w.data)

    def site_position(self, name: str) -> NDArray[np.float64]:
        """Base-frame position of a named MuJoCo site (e.g. a LIBERO goal region)."""
        w = self.world
        sid = mujoco.mj_name2id(w.model, mujoco.mjtObj.mjOBJ_SITE, name)
        if sid < 0:
            raise WorldError(f"unknown site {name!r}")
        return w.to_base(w.data.site_xpos[sid])

    def object_aabb(self, name: str) -> NDArray[np.float64]:
        """Axis-aligned box ``[min_xyz, max_xyz]`` (base frame) around an object's geoms."""
        w = self.world
        m, d = w.model, w.data
        geoms = [g for g in range(m.ngeom) if w.geom_labels[g] == name]
        if not geoms:
            raise WorldError(f"no object {name!r}; labels are: {', '.join(self.label_names)}")
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        corners = []
        for g in geoms:
            c, h = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
            local = c + signs * h
            corners.append(local @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g])
        pts = w.to_base(np.concatenate(corners))
        return np.stack([pts.min(axis=0), pts.max(axis=0)])

    def goal_predicates(self) -> list[list[str]]:
        """The task's goal as the benchmark defines it (LIBERO: the BDDL goal state)."""
        return self.world.benchmark_goal()

    def _joint(self, name: str) -> int:
        joints = self._free_joints()
        if name not in joints:
            raise WorldError(f"no movable object {name!r}; objects are: {', '.join(sorted(joints))}")
        return joints[name]

    def segmentation(self, camera: Camera) -> NDArray[np.int32]:
        """Per-pixel label index into :attr:`label_names` (-1 for background)."""
        view = self.world.renderer().render(self.world.data, camera, rgb=False, depth=False, segmentation=True)
        names = self.label_names
        lut = np.array([names.index(lbl) for lbl in self.world.geom_labels] + [-1], dtype=np.int32)
        return lut[np.where(view.geom_ids >= 0, view.geom_ids, -1)]

    def geom_segmentation(self, camera: Camera) -> NDArray[np.int32]:
        """Per-pixel MuJoCo geom id (-1 for background), for part-level labels
        (a drawer, its handle, a stove knob) that :meth:`segmentation` merges into
        their fixture's label; ``world.model.geom_bodyid`` maps ids to bodies."""
        return self.depth_and_geoms(camera, depth=False)[1]

    def depth_and_geoms(
        self, camera: Camera, depth: bool = True
    ) -> tuple[NDArray[np.float32] | None, NDArray[np.int32]]:
        """Metric depth (``inf`` where nothing was hit; ``None`` unless asked for) and
        the geom id per pixel (see :meth:`geom_segmentation`), without rendering colour."""
        view = self.world.renderer().render(self.world.data, camera, rgb=False, depth=depth, segmentation=True)
        return view.depth, np.where(view.geom_ids >= 0, view.geom_ids, -1).astype(np.int32)

    def labelled_point_cloud(
        self, cameras: list[Camera], voxel: float | None = 0.004, bounds: NDArray[np.float64] | None = None
    ) -> PointCloud:
        """The fused scene cloud with a label per point."""
        frames: list[CameraFrame] = [self.world.render(c) for c in cameras]
        segs = [self.segmentation(c) for c in cameras]
        cloud, labels = fuse_frames(frames, voxel=voxel, bounds=bounds, labels=segs)
        cloud.labels = labels
        cloud.label_names = self.label_names
        return cloud
