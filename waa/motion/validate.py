"""Argument checks shared by proposals and local motions (bad input -> a clear error)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.motion.errors import InvalidTargetError


def as_position(value: ArrayLike, name: str = "position") -> NDArray[np.float64]:
    """A finite 3-vector, or :class:`InvalidTargetError`."""
    try:
        p = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidTargetError(f"{name} must be 3 numbers (metres), got {value!r}") from exc
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InvalidTargetError(f"{name} must be 3 finite numbers (metres), got {value!r}")
    return p


def as_quaternion(value: ArrayLike) -> NDArray[np.float64]:
    """A unit quaternion (x, y, z, w), or :class:`InvalidTargetError`."""
    try:
        q = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidTargetError(f"quaternion_xyzw must be 4 numbers, got {value!r}") from exc
    if q.shape != (4,) or not np.all(np.isfinite(q)):
        raise InvalidTargetError(f"quaternion_xyzw must be 4 finite numbers [x, y, z, w], got {value!r}")
    n = float(np.linalg.norm(q))
    if n < 1e-6:
        raise InvalidTargetError("quaternion_xyzw has zero length; give a unit quaternion [x, y, z, w]")
    return q / n
