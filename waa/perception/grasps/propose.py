"""Grasp proposals from a region's points: a geometric sampler for a parallel gripper.

:func:`propose_grasps` generates top-down, rim and side candidates
(:mod:`waa.perception.grasps.candidates`), centres each between the pads on the object
points it would pinch, and keeps only those whose pinched width fits the open gripper with a
margin and whose finger and palm boxes (:class:`~waa.perception.grasps.gripper_model.GripperModel`),
swept back along the approach, are free of scene points (the object's own points count too,
except those between the fingers; the checks, vectorised over the candidates that share a
rotation, are in :mod:`waa.perception.grasps.checks`). Survivors are scored — top-down preferred, centred on the
footprint, deep enough, far from other points, narrow — and returned best first as
:class:`GraspSeed` poses in the tool convention of :class:`~waa.world.types.RobotState`
(+Z approach, +X closing).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from waa.perception.grasps.candidates import (
    Candidate,
    Footprint,
    edge_candidates,
    footprint,
    rim_candidates,
    side_candidates,
    top_down_candidates,
)
from waa.perception.grasps.checks import Fit, check_candidates, clearance
from waa.perception.grasps.types import GraspConfig, GraspSeed, NoGraspError
from waa.perception.grounding.base import EmptyRegionError
from waa.perception.grounding.types import Region

#: Clearance (m) above which the score no longer rewards more of it.
_CLEAR_ENOUGH = 0.008


@dataclass
class _Scored:
    cand: Candidate
    position: NDArray[np.float64]
    width: float
    clearance: float
    score: float


def _scored(c: Candidate, fit: Fit, fp: Footprint, cfg: GraspConfig) -> _Scored:
    """A candidate that passed the checks, with its score."""
    return _Scored(
        c, fit.position, fit.width, fit.clearance, _score(c, fit.position, fit.width, fit.clearance, fp, cfg)
    )


def _score(c: Candidate, pos: NDArray, width: float, clear: float, fp: Footprint, cfg: GraspConfig) -> float:
    """Top-down first, then centred, deep enough, clear of other points and narrow."""
    size = max(0.5 * float(np.linalg.norm(fp.extent)), 0.01)
    off_centre = float(np.linalg.norm(pos[:2] - fp.centre)) / size
    if c.kind == "side":  # for a side grasp "centred" means at the footprint's lateral centre
        lateral = (pos[:2] - fp.centre) - ((pos[:2] - fp.centre) @ c.R[:2, 2]) * c.R[:2, 2]
        off_centre = float(np.linalg.norm(lateral)) / size
    kind_bonus = {"top-down": 0.4, "rim": 0.3, "side": 0.0, "tilted-rim": 0.15, "edge": -0.1}[c.kind]
    depth_term = min(c.depth / 0.015, 1.0)
    if c.kind == "edge":  # the lower the fingertips, the more of the edge they hold: lowest first
        return kind_bonus - 0.6 * off_centre - 20.0 * (float(pos[2]) - fp.z_min)
    return (
        kind_bonus
        - 0.6 * off_centre
        + 0.3 * depth_term
        + 0.2 * min(clear / _CLEAR_ENOUGH, 1.0)
        - 0.2 * width / cfg.gripper.max_opening
    )


def _describe(seed_kind: str, yaw: float, width: float, depth: float, approach: NDArray) -> str:
    if seed_kind == "side":
        a = ", ".join(f"{v:+.2f}" for v in approach)
        head = f"{seed_kind}, approach [{a}]"
    else:
        head = f"{seed_kind}, yaw {yaw:.0f}°"
    return f"{head}, width {width * 100:.1f} cm, depth {depth * 100:.1f} cm"


def propose_grasps(
    region: Region, config: GraspConfig | None = None, scene: ArrayLike | None = None
) -> list[GraspSeed]:
    """Grasp seeds for ``region``, best first (see the module docstring).

    Args:
        region: A detected region; its ``points`` are the object, its ``context`` the scene
            around it.
        config: Sampler settings.
        scene: Scene points (N, 3) to check against instead of ``region.context``; points
            within 4 mm of the region's own points are ignored.

    Raises:
        EmptyRegionError: The region has too few points.
        NoGraspError: The region is a goal region (a place), or nothing fits (the message
            counts the reasons).
    """
    cfg = config or GraspConfig()
    if region.kind == "site":
        raise NoGraspError(
            f"{region.label!r} is a goal region, not a thing to hold: detect the object (or the part, "
            "e.g. a handle) to grasp, and use this region as where to put it"
        )
    obj = np.asarray(region.points, dtype=np.float64).reshape(-1, 3)
    if len(obj) < cfg.min_points:
        raise EmptyRegionError(
            f"region {region.label!r} has {len(obj)} visible points (need {cfg.min_points}); "
            "detect it again from a view that shows it"
        )
    ctx = _context(obj, region.context if scene is None else scene, scene is not None)
    fp = footprint(obj)
    # the deepest top-down pinch whose fingertips still clear the surface the object rests on
    deepest = fp.z_max - fp.z_min - cfg.gripper.finger_tip - cfg.tip_clearance
    depths = tuple(sorted(set(cfg.depths) | ({round(deepest, 4)} if 0 < deepest < max(cfg.depths) else set())))
    cands = top_down_candidates(fp, cfg.yaw_steps, depths)
    cands += rim_candidates(obj, fp, cfg.rim_samples, depths, tilts=cfg.rim_tilts_deg)
    cands += side_candidates(obj, fp, np.asarray(cfg.robot_xy, float), cfg.side_heights, cfg.side_depths)
    if fp.z_max - fp.z_min < cfg.flat_height and float(fp.extent.min()) > cfg.gripper.max_opening:
        cands += edge_candidates(obj, fp, cfg.rim_samples, cfg.edge_heights, cfg.edge_inset)
    reasons: Counter[str] = Counter()
    good: list[_Scored] = []
    # clearances beyond _CLEAR_ENOUGH score the same: only the kept seeds' are measured beyond it
    for c, r in zip(cands, check_candidates(cands, obj, ctx, cfg, _CLEAR_ENOUGH), strict=True):
        if isinstance(r, str):
            reasons[r] += 1
        else:
            good.append(_scored(c, r, fp, cfg))
    if not good:
        why = ", ".join(f"{n} {r}" for r, n in reasons.most_common())
        raise NoGraspError(
            f"no grasp for {region.label!r} among {len(cands)} candidates ({why}); the object is "
            f"{fp.extent[0] * 100:.1f} x {fp.extent[1] * 100:.1f} cm across: try a part of it (a rim, a handle) "
            "or push it instead"
        )
    good.sort(key=lambda s: (-s.score, s.cand.kind, tuple(np.round(s.position, 4))))
    kept = _distinct(good, cfg.max_seeds)
    for s in kept:
        if not np.isfinite(s.clearance):
            s.clearance = clearance(ctx, s.cand.R, s.position, cfg.gripper.body_boxes())
    return [_seed(s, region.label) for s in kept]


def _context(obj: NDArray, scene: ArrayLike, drop_own: bool) -> NDArray[np.float64]:
    ctx = np.asarray(scene, dtype=np.float64).reshape(-1, 3)
    if len(ctx) and drop_own:
        from scipy.spatial import cKDTree

        d, _ = cKDTree(obj).query(ctx, distance_upper_bound=0.004)
        ctx = ctx[~np.isfinite(d)]
    # the gripper (hand, fingers, approach) reaches ~0.21 m from a TCP placed near the object
    lo, hi = obj.min(axis=0) - 0.25, obj.max(axis=0) + 0.25
    return ctx[np.all((ctx >= lo) & (ctx <= hi), axis=1)]


def _distinct(good: list[_Scored], n: int) -> list[_Scored]:
    """Best seeds that differ: 1 cm apart or 15 degrees in closing/approach direction."""
    out: list[_Scored] = []
    for s in good:
        same = any(
            np.linalg.norm(s.position - o.position) < 0.01
            and abs(s.cand.R[:, 0] @ o.cand.R[:, 0]) > np.cos(np.deg2rad(15))
            and s.cand.R[:, 2] @ o.cand.R[:, 2] > np.cos(np.deg2rad(15))
            for o in out
        )
        if not same:
            out.append(s)
        if len(out) == n:
            break
    return out


def _seed(s: _Scored, label: str) -> GraspSeed:
    R = s.cand.R
    yaw = float(np.rad2deg(np.arctan2(R[1, 0], R[0, 0])))
    return GraspSeed(
        position=s.position,
        quat_xyzw=Rotation.from_matrix(R).as_quat(),
        approach=R[:, 2].copy(),
        closing=R[:, 0].copy(),
        width=s.width,
        depth=s.cand.depth,
        kind=s.cand.kind,
        yaw_deg=yaw,
        clearance=s.clearance,
        score=float(s.score),
        region=label,
        description=_describe(s.cand.kind, yaw, s.width, s.cand.depth, R[:, 2]),
    )


__all__ = ["GraspConfig", "GraspSeed", "NoGraspError", "propose_grasps"]
