"""Contact-view selection (paper eq. 2) over a deterministic candidate set.

Candidates look at the region centre from a grid of azimuths x elevations x framing
distances. Feasible pairs have horizontal viewing directions 90 deg apart (within
``orthogonal_tol_deg``). The pair maximising

    S_vis(a) + S_vis(b) + l1 (S_frame(a) + S_frame(b)) - l2 E_red(a, b)
    - l3 (E_stab(a, front_prev) + E_stab(b, side_prev))

wins; ties go to the first pair in grid order, so the result is deterministic.
"Front" is the view whose horizontal direction is closer to the global view's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from waa.workspace.camera_batch import CameraBatch
from waa.workspace.contact_terms import (
    framing_scores,
    horizontal_angle_deg,
    horizontal_angles_deg,
    redundancy_penalty,
    stability_penalties,
    visibility_scores,
)
from waa.workspace.errors import ViewSelectionError
from waa.workspace.region import InteractionRegion
from waa.world.camera import Camera


@dataclass(frozen=True)
class ContactViewConfig:
    """Weights of eq. 2, the candidate grid and the Contact panels' camera.

    Attributes:
        lambda_frame, lambda_red, lambda_stab: ``l1, l2, l3`` of eq. 2.
        azimuth_step_deg: Azimuth grid step (must divide 90 for exact orthogonality).
        elevations_deg: Candidate elevations above the horizontal.
        fills: Candidate framing: the region's radius over the half field of view.
        orthogonal_tol_deg: Feasible pairs are 90 deg +- this apart horizontally.
        width, height, fovy_deg: Contact camera image and field of view.
        vis_resolution: Z-buffer size of the visibility test (px).
        target_fill: Image fraction the region's bounding box should cover.
        min_distance: Closest a Contact camera comes to the region centre (m).
    """

    lambda_frame: float = 0.5
    lambda_red: float = 0.3
    lambda_stab: float = 0.4
    azimuth_step_deg: float = 15.0
    elevations_deg: Sequence[float] = (20.0, 40.0, 60.0)
    fills: Sequence[float] = (0.55, 0.75)
    orthogonal_tol_deg: float = 5.0
    width: int = 320
    height: int = 320
    fovy_deg: float = 40.0
    vis_resolution: int = 64
    target_fill: float = 0.3
    min_distance: float = 0.3

    def __post_init__(self) -> None:
        if min(self.lambda_frame, self.lambda_red, self.lambda_stab) < 0:
            raise ValueError("eq. 2 weights must be non-negative")
        if not 0 < self.azimuth_step_deg <= 90 or not self.elevations_deg or not self.fills:
            raise ValueError("need 0 < azimuth_step_deg <= 90 and non-empty elevations and fills")
        if any(not 0 < e < 90 for e in self.elevations_deg) or any(not 0 < f <= 1 for f in self.fills):
            raise ValueError("elevations must lie in (0, 90) deg and fills in (0, 1]")
        if not 0 <= self.orthogonal_tol_deg < 45:
            raise ValueError("orthogonal_tol_deg must lie in [0, 45)")


@dataclass
class ContactViews:
    """The chosen pair, with the value of every term for inspection."""

    front: Camera
    side: Camera
    score: float
    terms: dict[str, float] = field(default_factory=dict)


def candidate_grid(region: InteractionRegion, config: ContactViewConfig) -> tuple[NDArray, NDArray, CameraBatch]:
    """``(azimuth_deg, elevation_deg, cameras)`` of every candidate, in grid order
    (framing outermost, then elevation, then azimuth)."""
    half = np.deg2rad(config.fovy_deg) / 2.0
    azs = np.arange(0.0, 360.0, config.azimuth_step_deg)
    az_l, el_l, eyes = [], [], []
    for fill in config.fills:
        dist = max(region.radius / np.sin(half) / fill, config.min_distance)
        for el in config.elevations_deg:
            a, e = np.deg2rad(azs), np.deg2rad(el)
            dirs = np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.full_like(a, np.sin(e))], axis=1)
            eyes.append(region.center + dist * dirs)
            az_l.append(azs)
            el_l.append(np.full_like(azs, el))
    batch = CameraBatch.look_at(np.concatenate(eyes), region.center, config.width, config.height, config.fovy_deg)
    return np.concatenate(az_l), np.concatenate(el_l), batch


def candidate_views(region: InteractionRegion, config: ContactViewConfig) -> list[tuple[float, float, Camera]]:
    """The candidates as ``(azimuth_deg, elevation_deg, Camera)``, in grid order."""
    az, el, batch = candidate_grid(region, config)
    return [
        (float(a), float(e), batch.camera(i, f"contact_a{int(a)}_e{int(e)}"))
        for i, (a, e) in enumerate(zip(az, el, strict=True))
    ]


def select_contact_views(
    region: InteractionRegion,
    global_view: Camera | None = None,
    previous: ContactViews | None = None,
    config: ContactViewConfig | None = None,
) -> ContactViews:
    """Solve eq. 2 over the candidate grid; see the module docstring."""
    cfg = config or ContactViewConfig()
    if len(region.points) == 0 and len(region.gripper) == 0:
        raise ViewSelectionError("the interaction region is empty")
    az, _, cams = candidate_grid(region, cfg)
    # visibility depends on the direction far more than on the framing distance:
    # evaluate it once per (azimuth, elevation), at the first framing
    n_dir = len(cams) // len(cfg.fills)
    vis_dir = visibility_scores(
        cams.subset(np.arange(n_dir)), region.points, region.gripper, region.occluders, cfg.vis_resolution
    )
    vis = np.tile(vis_dir, len(cfg.fills))
    frame = framing_scores(cams, np.concatenate([region.points, region.gripper]), cfg.target_fill)
    fwd = cams.forwards
    unary = vis + cfg.lambda_frame * frame
    # feasible pairs (i, j): j's azimuth is i's + 90 deg (within tolerance), each once
    daz = (az[None, :] - az[:, None]) % 360.0
    ii, jj = np.nonzero(np.abs(daz - 90.0) <= cfg.orthogonal_tol_deg)
    if len(ii) == 0:
        raise ViewSelectionError("no orthogonal pair in the candidate grid: use an azimuth step dividing 90")
    red = redundancy_penalty(fwd[ii], fwd[jj], None if global_view is None else global_view.forward)
    if previous is not None:
        s_front = stability_penalties(cams, previous.front)
        s_side = stability_penalties(cams, previous.side)
        keep, swap = s_front[ii] + s_side[jj], s_front[jj] + s_side[ii]
        swapped = swap < keep
        stab = np.minimum(keep, swap)
    else:
        stab = np.zeros(len(ii))
        if global_view is not None:
            h_ang = horizontal_angles_deg(fwd, global_view.forward)
            swapped = h_ang[jj] < h_ang[ii]  # front: closer to the global view's direction
        else:
            swapped = np.zeros(len(ii), bool)
    total = unary[ii] + unary[jj] - cfg.lambda_red * red - cfg.lambda_stab * stab
    k = int(np.argmax(total))  # first maximum: deterministic
    i, j = (jj[k], ii[k]) if swapped[k] else (ii[k], jj[k])
    front, side = cams.camera(int(i), "contact_front"), cams.camera(int(j), "contact_side")
    terms = {
        "S_vis": float(vis[i] + vis[j]),
        "S_frame": float(frame[i] + frame[j]),
        "E_red": float(red[k]),
        "E_stab": float(stab[k]),
        "horizontal_angle_deg": horizontal_angle_deg(front, side),
    }
    return ContactViews(front, side, float(total[k]), terms)
