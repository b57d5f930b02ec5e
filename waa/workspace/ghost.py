"""The ghost preview: the robot drawn translucent purple at a proposal's goal configuration.

The goal is a 7-joint arm configuration ``q_goal`` (and optionally a gripper opening),
which is what a motion proposal carries; forward kinematics runs on a private copy of
the MuJoCo state, so the world itself never moves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.ndimage import binary_erosion

from waa.perception.sources.robot_surface import RobotSurface
from waa.workspace.splat import SplatConfig, zbuffer_splat
from waa.world.camera import Camera

GHOST_COLOR = (170, 70, 230)


@dataclass(frozen=True)
class GhostSpec:
    """A goal configuration to preview: 7 arm angles (rad) and an optional opening (m)."""

    q_goal: tuple[float, ...]
    gripper_opening: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        q = np.asarray(self.q_goal, dtype=np.float64)
        if q.shape != (7,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q_goal must be 7 finite joint angles, got {list(self.q_goal)}")
        if self.gripper_opening is not None and not 0.0 <= self.gripper_opening <= 0.1:
            raise ValueError(f"gripper_opening must lie in [0, 0.1] m, got {self.gripper_opening}")


def ghost_points(world, surface: RobotSurface, ghost: GhostSpec, hand_only: bool = False) -> NDArray[np.float64]:
    """Base-frame robot surface samples at the ghost's configuration (world untouched)."""
    return surface.points_at(
        world.data.qpos,
        world.arm_qpos_adr,
        ghost.q_goal,
        finger_qpos_adr=world.finger_qpos_adr,
        gripper_opening=ghost.gripper_opening,
        hand_only=hand_only,
    )


#: Splatting of the ghost's samples (every other surface sample, ~4 mm apart).
GHOST_SPLAT = SplatConfig(voxel=0.005, max_size=48, fill_passes=1)


def ghost_splat(
    camera: Camera, points: ArrayLike, splat: SplatConfig | None = None
) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """The ghost's depth (H, W) and coverage (H, W) in ``camera``'s image."""
    gdepth, winner = zbuffer_splat(camera, np.asarray(points, dtype=np.float64), splat or GHOST_SPLAT)
    return gdepth, winner >= 0


def draw_ghost(
    rgb: NDArray[np.uint8],
    depth: NDArray[np.float32],
    camera: Camera,
    points: ArrayLike,
    color: tuple[int, int, int] = GHOST_COLOR,
    alpha_front: float = 0.45,
    alpha_behind: float = 0.2,
    alpha_outline: float = 0.9,
    splat: SplatConfig | None = None,
    max_cover: float = 0.35,
) -> NDArray[np.uint8]:
    """Blend the ghost into a panel image.

    Ghost pixels in front of the panel's depth (within 5 mm) are blended with
    ``alpha_front``, those hidden behind the scene with ``alpha_behind``, so the
    preview stays visible without pretending to occlude what is in front of it; the
    silhouette's rim is drawn nearly opaque so the goal pose reads at a glance. A ghost
    covering more than ``max_cover`` of the panel (the goal hand right in front of a wrist
    camera) is filled more faintly, in proportion, so the scene behind stays readable.
    """
    gdepth, hit = ghost_splat(camera, points, splat)
    return blend_ghost(rgb, depth, gdepth, hit, color, alpha_front, alpha_behind, alpha_outline, max_cover)


def blend_ghost(
    rgb: NDArray[np.uint8],
    depth: NDArray[np.float32],
    gdepth: NDArray[np.float32],
    hit: NDArray[np.bool_],
    color: tuple[int, int, int] = GHOST_COLOR,
    alpha_front: float = 0.45,
    alpha_behind: float = 0.2,
    alpha_outline: float = 0.9,
    max_cover: float = 0.35,
) -> NDArray[np.uint8]:
    """:func:`draw_ghost` from a splat :func:`ghost_splat` already made."""
    rows, cols = np.flatnonzero(hit.any(axis=1)), np.flatnonzero(hit.any(axis=0))
    if not len(rows):
        return rgb.copy()
    fade = min(1.0, max_cover / max(float(hit.mean()), 1e-9))
    # only the ghost's bounding box changes (the rim test looks one pixel beyond it, which the border
    # value of the erosion stands for: outside the box nothing is hit)
    box = np.s_[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    hit, gdepth, depth = hit[box], gdepth[box], depth[box]
    out = rgb[box].astype(np.float32)
    front = hit & (gdepth <= depth + 0.005)
    behind = hit & ~front
    col = np.asarray(color, np.float32)
    out[front] = (1 - alpha_front * fade) * out[front] + alpha_front * fade * col
    out[behind] = (1 - alpha_behind * fade) * out[behind] + alpha_behind * fade * col
    rim = hit & ~binary_erosion(hit, iterations=1, border_value=0)
    out[rim] = (1 - alpha_outline) * out[rim] + alpha_outline * col
    blended = rgb.copy()
    blended[box] = np.clip(out, 0, 255).astype(np.uint8)
    return blended
