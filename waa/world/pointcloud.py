"""Scene point clouds in the robot base frame, fused from calibrated RGB-D frames."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from waa.world.camera import Camera
from waa.world.types import CameraFrame


@dataclass
class PointCloud:
    """Coloured points in the base frame; ``labels`` (per-point names) only when a
    privileged source produced them; ``spacing`` (per-point sample spacing in m, e.g. a
    measuring pixel's footprint) only when a source knows it, so renderers can close the
    gaps between sparse samples."""

    points: NDArray[np.float64]
    colors: NDArray[np.uint8]
    labels: NDArray[np.int32] | None = None
    label_names: list[str] | None = None
    spacing: NDArray[np.float32] | None = None

    def __len__(self) -> int:
        return len(self.points)

    def select(self, mask: NDArray[np.bool_]) -> PointCloud:
        labels = None if self.labels is None else self.labels[mask]
        spacing = None if self.spacing is None else self.spacing[mask]
        return PointCloud(self.points[mask], self.colors[mask], labels, self.label_names, spacing)

    def write_ply(self, path: str | Path) -> Path:
        """Binary little-endian PLY with x, y, z (float32) and red, green, blue (uint8)."""
        path = Path(path)
        n = len(self.points)
        header = (
            "ply\nformat binary_little_endian 1.0\n"
            f"element vertex {n}\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
        )
        rec = np.empty(n, dtype=[("p", "<f4", 3), ("c", "u1", 3)])
        rec["p"] = self.points
        rec["c"] = self.colors
        with path.open("wb") as f:
            f.write(header.encode("ascii"))
            f.write(rec.tobytes())
        return path


def read_ply(path: str | Path) -> PointCloud:
    """Read a PLY written by :meth:`PointCloud.write_ply`."""
    data = Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    n = int(next(ln.split()[-1] for ln in data[:end].decode().splitlines() if ln.startswith("element vertex")))
    rec = np.frombuffer(data[end:], dtype=[("p", "<f4", 3), ("c", "u1", 3)], count=n)
    return PointCloud(rec["p"].astype(np.float64), rec["c"].copy())


def voxel_indices(points: NDArray[np.float64], voxel: float) -> NDArray[np.intp]:
    """Indices of one point per occupied voxel of edge ``voxel`` (the first seen), sorted.

    The three voxel coordinates are packed into one integer key, which is much faster
    than a row-wise unique on a few hundred thousand points."""
    if len(points) == 0:
        return np.zeros(0, np.intp)
    k = np.floor(points / voxel).astype(np.int64)
    k -= k.min(axis=0)
    span = k.max(axis=0) + 1
    return first_per_key((k[:, 0] * span[1] + k[:, 1]) * span[2] + k[:, 2])


#: Voxels per axis that :func:`voxel_keys` can tell apart (20 bits each).
KEY_SPAN = 1 << 20


def voxel_keys(points: NDArray, voxel: float, origin: NDArray[np.float64]) -> NDArray[np.int64]:
    """One integer per voxel of edge ``voxel``, on the same grid as :func:`voxel_indices`:
    keys of separate calls with the same ``origin`` agree, so point sets can be
    de-duplicated apart (e.g. one per camera, each keeping its first point per voxel) and
    then together, with the same result as all at once.

    Raises:
        ValueError: A point lies below ``origin`` or more than ``KEY_SPAN`` voxels beyond it.
    """
    k = np.floor(np.asarray(points, np.float64) / voxel).astype(np.int64) - np.floor(origin / voxel).astype(np.int64)
    if len(k) and (k.min() < 0 or k.max() >= KEY_SPAN):
        raise ValueError(f"points outside the {KEY_SPAN}-voxel box above origin {origin}")
    return (k[:, 0] << 40) | (k[:, 1] << 20) | k[:, 2]


def first_per_key(keys: NDArray[np.int64]) -> NDArray[np.intp]:
    """Indices of the first occurrence of every distinct key, sorted."""
    _, idx = np.unique(keys, return_index=True)
    return np.sort(idx)


def fuse_frames(
    frames: Sequence[CameraFrame],
    voxel: float | None = 0.004,
    max_depth: float = 3.0,
    bounds: NDArray[np.float64] | None = None,
    stride: int = 1,
    labels: Sequence[NDArray[np.int32]] | None = None,
) -> tuple[PointCloud, NDArray[np.int32] | None]:
    """Fuse RGB-D frames into one base-frame cloud.

    Args:
        frames: Rendered frames with their cameras.
        voxel: Voxel edge (m) for de-duplication; ``None`` keeps every point.
        max_depth: Depth beyond which pixels are dropped (background).
        bounds: Optional (2, 3) array ``[min_xyz, max_xyz]`` to crop to.
        stride: Pixel stride when lifting depth.
        labels: Optional per-frame (H, W) integer label images (privileged).

    Returns:
        The cloud and, when ``labels`` were given, the per-point label of each point.
    """
    pts, cols, labs = [], [], []
    for k, f in enumerate(frames):
        depth = np.where(np.asarray(f.depth) < max_depth, f.depth, np.inf)
        p, flat = f.camera.unproject_depth(depth, stride=stride)
        pts.append(p)
        cols.append(f.rgb.reshape(-1, 3)[flat])
        if labels is not None:
            labs.append(np.asarray(labels[k]).reshape(-1)[flat])
    points = np.concatenate(pts) if pts else np.zeros((0, 3))
    colors = np.concatenate(cols) if cols else np.zeros((0, 3), np.uint8)
    lab = np.concatenate(labs).astype(np.int32) if labels is not None and labs else None
    keep = np.ones(len(points), bool)
    if bounds is not None:
        keep &= np.all((points >= bounds[0]) & (points <= bounds[1]), axis=1)
    points, colors = points[keep], colors[keep]
    lab = None if lab is None else lab[keep]
    if voxel and len(points):
        idx = voxel_indices(points, voxel)
        points, colors = points[idx], colors[idx]
        lab = None if lab is None else lab[idx]
    return PointCloud(points, colors), lab


def ring_cameras(
    center: NDArray[np.float64],
    size: int,
    radius: float = 1.1,
    elevation_deg: float = 50.0,
    azimuths_deg: Sequence[float] = (0.0, 70.0, 145.0, 215.0, 290.0),
    fovy_deg: float = 50.0,
    prefix: str = "ring",
) -> list[Camera]:
    """Virtual cameras on a circle around ``center`` (base frame) looking at it.

    Azimuth 0 looks from +x (in front of the robot, facing it)."""
    cams = []
    el = np.deg2rad(elevation_deg)
    for az_deg in azimuths_deg:
        az = np.deg2rad(az_deg)
        eye = center + radius * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        cams.append(Camera.look_at(f"{prefix}{int(az_deg)}", eye, center, size, size, fovy_deg))
    return cams
