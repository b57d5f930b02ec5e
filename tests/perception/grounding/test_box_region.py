"""A box on a view becomes a region: the supporting surface is dropped, an empty box is refused."""

import numpy as np
import pytest

from waa.perception.grounding.base import NotVisibleError
from waa.perception.grounding.box_region import BoxLift, region_from_box
from waa.world.camera import Camera


def overhead() -> Camera:
    """A camera 1 m above the origin looking straight down (base frame z up)."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[2, 3] = 1.0
    return Camera.from_fovy("top", 64, 64, 60.0, T)


def test_support_is_dropped_and_empty_boxes_are_refused():
    """A 2 cm block on a table: the region keeps the block's top, not the table; a box over nothing fails."""
    cam = overhead()
    depth = np.full((64, 64), 1.0, np.float32)  # the table at z = 0
    depth[28:36, 28:36] = 0.98  # a block 2 cm high
    r = region_from_box(
        cam, depth, (24, 24, 40, 40), query="block", label="block", backend="test", note="n", lift=BoxLift()
    )
    assert np.allclose(r.points[:, 2], 0.02, atol=1e-4) and len(r.points) == 64
    empty = np.full((64, 64), np.inf, np.float32)
    with pytest.raises(NotVisibleError, match="no depth inside the box for 'block'"):
        region_from_box(cam, empty, (24, 24, 40, 40), query="block", label="b", backend="t", note="n", lift=BoxLift())
