"""Feature statistics in lerobot's form: min, max, mean, std, count and the quantiles q01..q99.

Vectors get one value per component (shape ``(D,)``); images and videos one per colour channel
scaled to [0, 1] (shape ``(3, 1, 1)``); ``count`` is always ``[n]``. Video statistics are taken over
at most ``max_frames`` evenly spaced frames, as lerobot samples images for its own.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

QUANTILES = {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}


def vector_stats(values: NDArray[Any]) -> dict[str, list[Any]]:
    """Statistics of (N,) or (N, D) values, per component."""
    a = np.asarray(values, dtype=np.float64)
    a = a.reshape(len(a), -1)
    out: dict[str, Any] = {
        "min": a.min(axis=0),
        "max": a.max(axis=0),
        "mean": a.mean(axis=0),
        "std": a.std(axis=0),
    }
    for name, q in QUANTILES.items():
        out[name] = np.quantile(a, q, axis=0)
    stats = {k: v.tolist() for k, v in out.items()}
    stats["count"] = [len(a)]
    return stats


def sample_frames(frames: list[NDArray[np.uint8]], max_frames: int = 100) -> NDArray[np.uint8]:
    """At most ``max_frames`` evenly spaced frames, stacked (N, H, W, 3)."""
    idx = np.unique(np.linspace(0, len(frames) - 1, min(len(frames), max_frames)).round().astype(int))
    return np.stack([frames[i] for i in idx])


def image_stats(frames: NDArray[np.uint8], count: int) -> dict[str, list[Any]]:
    """Per-channel statistics of (N, H, W, 3) uint8 frames in [0, 1], each ``(3, 1, 1)``; ``count`` frames."""
    px = frames.reshape(-1, 3).astype(np.float64) / 255.0
    stats = vector_stats(px)
    out = {k: [[[v]] for v in vals] for k, vals in stats.items() if k != "count"}
    out["count"] = [int(count)]
    return out
