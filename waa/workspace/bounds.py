"""Bounds of a drag's displacement (paper: 3 cm per axis, downward included, 8 cm up,
8 cm in total), applied by shortening along the displacement's own direction.

This mirrors ``waa.motion.local.clamp_translation`` with ``MotionBounds`` defaults; it
lives here so the workspace does not import the motion room while that is being
built. Once both exist, callers should use the motion room's bound (one source of
truth) and this function can go.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray


@dataclass(frozen=True)
class DragBounds:
    """Largest displacement per base axis (down included), upward, and in total (m)."""

    max_axis: float = 0.03
    max_up: float = 0.08
    max_total: float = 0.08

    def __post_init__(self) -> None:
        if min(self.max_axis, self.max_up, self.max_total) <= 0:
            raise ValueError("drag bounds must be positive")


def bound_drag_delta(delta: ArrayLike, bounds: DragBounds | None = None) -> tuple[NDArray[np.float64], str]:
    """Shorten ``delta`` along its direction until every bound holds.

    ``scale = min(1, min_i L_i / |d_i|, L_total / |d|)`` with ``L_i`` the per-axis
    limit (``max_up`` for an upward z).

    Returns:
        The bounded displacement and a note ("" when nothing was shortened).
    """
    b = bounds or DragBounds()
    d = np.asarray(delta, dtype=np.float64).reshape(-1)
    if d.shape != (3,) or not np.all(np.isfinite(d)):
        raise ValueError(f"a displacement must be 3 finite numbers (m), got {delta!r}")
    limits = np.array([b.max_axis, b.max_axis, b.max_up if d[2] > 0 else b.max_axis])
    scale = 1.0
    big = np.abs(d) > limits
    if big.any():
        scale = float(np.min(limits[big] / np.abs(d[big])))
    norm = float(np.linalg.norm(d))
    if norm * scale > b.max_total:
        scale = b.max_total / norm
    if scale >= 1.0:
        return d, ""
    out = d * scale
    note = (
        f"drag shortened from {norm * 100:.1f} cm to {np.linalg.norm(out) * 100:.1f} cm along its direction "
        f"(limits: {b.max_axis * 100:.0f} cm per horizontal/downward axis, {b.max_up * 100:.0f} cm up, "
        f"{b.max_total * 100:.0f} cm in total)"
    )
    return out, note
