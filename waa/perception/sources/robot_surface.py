"""The robot's own surface from forward kinematics: points sampled on its visual meshes.

On a real robot the same points come from the URDF meshes and the joint encoders, so
they are not privileged. They serve three purposes: the hand geometry added to a
fused RGB-D cloud, the robot-membership label of observed points, and the ghost
preview of a proposal drawn at its goal configuration.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Iterator
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from waa.perception.errors import PerceptionError
from waa.world.pointcloud import voxel_indices


@dataclass(frozen=True)
class RobotSurfaceConfig:
    """Sampling densities (points per square metre of mesh surface) and caps."""

    hand_density: float = 250_000.0  # ~2 mm spacing on the gripper
    arm_density: float = 110_000.0  # ~3 mm spacing on the links: the Contact views' voxel, so no gaps
    max_points_per_geom: int = 6000
    seed: int = 0

    def __post_init__(self) -> None:
        if self.hand_density <= 0 or self.arm_density <= 0 or self.max_points_per_geom <= 0:
            raise ValueError("densities and max_points_per_geom must be positive")


#: Poses whose samples are kept (current robot, ghost, hand-only variants of both).
_KEPT_POSES = 4


def _runs(values: NDArray[np.int32]) -> Iterator[tuple[int, slice]]:
    """``(value, slice)`` of each run of equal consecutive values."""
    starts = np.flatnonzero(np.diff(values)) + 1
    bounds = [0, *starts.tolist(), len(values)]
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        yield int(values[a]), slice(a, b)


def sample_mesh(model: mujoco.MjModel, mesh_id: int, n: int, rng: np.random.Generator) -> NDArray:
    """``n`` area-weighted uniform samples on a mesh's triangles (mesh = geom frame)."""
    va, fa = model.mesh_vertadr[mesh_id], model.mesh_faceadr[mesh_id]
    verts = model.mesh_vert[va : va + model.mesh_vertnum[mesh_id]].astype(np.float64)
    faces = model.mesh_face[fa : fa + model.mesh_facenum[mesh_id]]
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    tri = rng.choice(len(faces), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)  # uniform barycentric sampling
    return (1 - s)[:, None] * a[tri] + (s * (1 - r2))[:, None] * b[tri] + (s * r2)[:, None] * c[tri]


def _even_samples(model: mujoco.MjModel, mesh_id: int, area: float, n: int, rng: np.random.Generator) -> NDArray:
    """About ``n`` samples spread evenly: 4n uniform samples thinned to one per voxel. Plain
    uniform samples clump and leave gaps wider than a splat, through which the far side of
    the hand shows. A surface crosses ~1.1 voxels of edge ``h`` per ``h^2`` of its area, so
    ``h = sqrt(1.1 area / n)`` keeps about ``n``."""
    dense = sample_mesh(model, mesh_id, 4 * n, rng)
    return dense[voxel_indices(dense, float(np.sqrt(1.1 * area / n)))]


def mesh_area(model: mujoco.MjModel, mesh_id: int) -> float:
    """Total area of a mesh's triangles (m^2)."""
    va, fa = model.mesh_vertadr[mesh_id], model.mesh_faceadr[mesh_id]
    verts = model.mesh_vert[va : va + model.mesh_vertnum[mesh_id]].astype(np.float64)
    f = model.mesh_face[fa : fa + model.mesh_facenum[mesh_id]]
    cross = np.cross(verts[f[:, 1]] - verts[f[:, 0]], verts[f[:, 2]] - verts[f[:, 0]])
    return float(0.5 * np.linalg.norm(cross, axis=1).sum())


def _geom_color(model: mujoco.MjModel, g: int) -> NDArray[np.uint8]:
    mat = int(model.geom_matid[g])
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[g]
    return np.clip(np.asarray(rgba[:3]) * 255.0, 0, 255).astype(np.uint8)


class RobotSurface:
    """Surface samples of the robot's moving visual meshes, posed by forward kinematics.

    Args:
        model: The scene model (only read).
        robot_geom: Boolean mask over geoms that belong to the robot.
        T_base_world: 4x4 transform from MuJoCo's world frame to the robot base frame.
        config: Sampling settings.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot_geom: NDArray[np.bool_],
        T_base_world: NDArray[np.float64],
        config: RobotSurfaceConfig | None = None,
    ) -> None:
        self.config = cfg = config or RobotSurfaceConfig()
        self.model = model
        self.T_base_world = np.asarray(T_base_world, dtype=np.float64)
        rng = np.random.default_rng(cfg.seed)
        local, geom_of, colors, hand = [], [], [], []
        spacing = 0.0
        for g in np.flatnonzero(robot_geom):
            name = model.geom(g).name or ""
            # visual meshes of moving parts only: collision geoms (group 0) double the
            # surface, and the mount never moves
            if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or model.geom_group[g] == 0:
                continue
            if name.startswith("mount0_") or "collision" in name:
                continue
            mesh = int(model.geom_dataid[g])
            is_hand = name.startswith("gripper0_")
            density = cfg.hand_density if is_hand else cfg.arm_density
            area = mesh_area(model, mesh)
            n = int(np.clip(area * density, 16, cfg.max_points_per_geom))
            local.append(_even_samples(model, mesh, area, n, rng))
            n = len(local[-1])
            spacing = max(spacing, float(np.sqrt(area / n)))
            geom_of.append(np.full(n, g, np.int32))
            colors.append(np.broadcast_to(_geom_color(model, g), (n, 3)))
            hand.append(np.full(n, is_hand))
        if not local:
            raise PerceptionError("the robot has no visual mesh geoms to sample")
        self.local = np.concatenate(local)
        #: Typical distance (m) between neighbouring samples on the sparsest geom.
        self.spacing = spacing
        self.geom_of = np.concatenate(geom_of)
        self.colors = np.ascontiguousarray(np.concatenate(colors))
        self.is_hand = np.concatenate(hand)
        self._geoms = np.unique(self.geom_of)
        # samples are stored geom by geom: one (3, 3) @ (3, n) product per geom poses them
        # (a per-point gather of rotations costs ~10x more); columns keep each product one BLAS call
        self._seg_geoms = np.array([g for g, _ in _runs(self.geom_of)], np.intp)
        self._segs = [s for _, s in _runs(self.geom_of)]
        self._local_t = np.ascontiguousarray(self.local.T)
        self._hand_segs = [k for k, s in enumerate(self._segs) if self.is_hand[s.start]]
        self._recent: OrderedDict[tuple, NDArray[np.float64]] = OrderedDict()
        self._data = mujoco.MjData(model)
        self._trees: list[cKDTree] | None = None  # per geom, built on first use (see distance)
        self._spheres: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    def __len__(self) -> int:
        return len(self.local)

    @property
    def geoms(self) -> NDArray[np.intp]:
        """Ids of the geoms the samples stand for (the moving parts' visual meshes)."""
        return self._geoms

    def points(self, data: mujoco.MjData, hand_only: bool = False) -> NDArray[np.float64]:
        """Base-frame samples at the (already computed) kinematics of ``data``.

        The last few results are kept: a turn asks for the same poses more than once (labels,
        the cloud, the ghost of a pending proposal on every Canvas until it runs), and the key
        is the robot geoms' poses themselves, so it is never stale.
        """
        key = (hand_only, data.geom_xpos[self._geoms].tobytes(), data.geom_xmat[self._geoms].tobytes())
        hit = self._recent.get(key)
        if hit is not None:
            self._recent.move_to_end(key)
            return hit.copy()
        R, p = self._poses(data)
        segs = self._hand_segs if hand_only else range(len(self._segs))
        n = sum(self._segs[k].stop - self._segs[k].start for k in segs)
        out_t = np.empty((3, n))
        at = 0
        for k in segs:
            s = self._segs[k]
            part = out_t[:, at : at + s.stop - s.start]
            np.matmul(R[k], self._local_t[:, s], out=part)
            part += p[k][:, None]
            at += s.stop - s.start
        out = np.ascontiguousarray(out_t.T)
        self._recent[key] = out
        while len(self._recent) > _KEPT_POSES:
            self._recent.popitem(last=False)
        return out.copy()

    def _poses(self, data: mujoco.MjData) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Each sampled geom's rotation (G, 3, 3) and position (G, 3) in the base frame."""
        Rb, tb = self.T_base_world[:3, :3], self.T_base_world[:3, 3]
        R = Rb @ data.geom_xmat[self._seg_geoms].reshape(-1, 3, 3)
        return R, data.geom_xpos[self._seg_geoms] @ Rb.T + tb

    def distance(self, data: mujoco.MjData, points: NDArray[np.float64], radius: float) -> NDArray[np.float64]:
        """Distance of each of ``points`` (base frame) to the nearest sample at the kinematics of
        ``data``, ``inf`` beyond ``radius``: the same as :func:`surface_distance` on
        :meth:`points` with no thinning, so exact to the samples.

        The samples are rigid per geom, so each geom's tree is built once in its own frame and
        queried with the points near its bounding sphere moved into that frame; a tree of the
        posed samples would be rebuilt every capture (~25 ms for 70k samples).
        """
        out = np.full(len(points), np.inf)
        if len(points) == 0 or radius <= 0:
            return out
        if self._trees is None:
            centres = np.array([self.local[s].mean(axis=0) for s in self._segs])
            self._spheres = (
                centres,
                np.array(
                    [np.linalg.norm(self.local[s] - c, axis=1).max() for s, c in zip(self._segs, centres, strict=True)]
                ),
            )
            # the trees last: a capture's render thread may ask at the same time, and sees them
            # only once the spheres are there
            self._trees = [cKDTree(self.local[s]) for s in self._segs]
        R, p = self._poses(data)
        centres = np.einsum("gij,gj->gi", R, self._spheres[0]) + p
        reach = self._spheres[1] + radius
        lo, hi = (centres - reach[:, None]).min(axis=0), (centres + reach[:, None]).max(axis=0)
        cand = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
        pc = points[cand]
        # every candidate against every geom's sphere in one product: |x - c|^2 <= reach^2
        sq = (pc**2).sum(axis=1)[None, :] - 2.0 * (centres @ pc.T) + (centres**2).sum(axis=1)[:, None]
        inside = sq <= (reach**2)[:, None]
        for k in np.flatnonzero(inside.any(axis=1)):
            near = np.flatnonzero(inside[k])
            d, _ = self._trees[k].query((pc[near] - p[k]) @ R[k], k=1, distance_upper_bound=radius)
            idx = cand[near]
            out[idx] = np.minimum(out[idx], d)
        return out

    def points_at(
        self,
        qpos: ArrayLike,
        arm_qpos_adr: ArrayLike,
        q_arm: ArrayLike,
        finger_qpos_adr: ArrayLike | None = None,
        gripper_opening: float | None = None,
        hand_only: bool = False,
    ) -> NDArray[np.float64]:
        """Samples with the arm at ``q_arm`` (FK on a private copy of the state).

        Args:
            qpos: Full current ``qpos`` (the rest of the scene stays as it is).
            arm_qpos_adr: Addresses of the 7 arm joints in ``qpos``.
            q_arm: Goal arm joint angles (rad).
            finger_qpos_adr: Addresses of the two finger joints (needed with an opening).
            gripper_opening: Finger-pad distance to draw (m); ``None`` keeps the current one.
            hand_only: Only the gripper's samples.
        """
        q_arm = np.asarray(q_arm, dtype=np.float64).reshape(-1)
        adr = np.asarray(arm_qpos_adr)
        if q_arm.shape != adr.shape or not np.all(np.isfinite(q_arm)):
            raise PerceptionError(f"q_arm must hold {len(adr)} finite joint angles, got {q_arm.tolist()}")
        d = self._data
        d.qpos[:] = qpos
        d.qpos[adr] = q_arm
        if gripper_opening is not None:
            if finger_qpos_adr is None:
                raise PerceptionError("finger_qpos_adr is needed to draw a gripper opening")
            half = 0.5 * float(gripper_opening)
            d.qpos[np.asarray(finger_qpos_adr)] = [half, -half]
        mujoco.mj_kinematics(self.model, d)
        return self.points(d, hand_only=hand_only)


def near_surface(points: NDArray[np.float64], surface: NDArray[np.float64], radius: float) -> NDArray[np.bool_]:
    """Which ``points`` lie within ``radius`` of any ``surface`` sample (up to the
    thinning tolerance of ``0.22 radius``, see :func:`surface_distance`)."""
    return np.isfinite(surface_distance(points, surface, radius))


def surface_distance(points: NDArray[np.float64], surface: NDArray[np.float64], radius: float) -> NDArray[np.float64]:
    """Distance of each of ``points`` to the nearest of the ``surface`` samples thinned to one
    per ``radius / 4`` voxel, ``inf`` beyond ``radius`` plus the thinning tolerance
    (:func:`thinning_tolerance`).

    Thinning keeps the tree small; a returned distance ``d`` bounds the exact one ``e`` by
    ``d - tol <= e <= d``, so no point within ``radius`` is lost. Only points inside the
    surface's bounding box (grown by the reach) are queried, which keeps the cost
    proportional to the robot's neighbourhood, not the scene.
    """
    out = np.full(len(points), np.inf)
    if len(points) == 0 or len(surface) == 0 or radius <= 0:
        return out
    cell = radius / 4.0
    reach = radius + thinning_tolerance(cell)
    lo, hi = surface.min(axis=0) - reach, surface.max(axis=0) + reach
    cand = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
    if len(cand):
        thinned = surface[voxel_indices(surface, cell)]
        out[cand], _ = cKDTree(thinned).query(points[cand], k=1, distance_upper_bound=reach)
    return out


def thinning_tolerance(cell: float) -> float:
    """How much farther than the nearest sample a thinned one can be: half a voxel diagonal."""
    return 0.5 * float(np.sqrt(3.0)) * cell
