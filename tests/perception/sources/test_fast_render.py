"""The one-pass renderer: depth and geom ids as the simulator's own two-pass render gives them."""

import numpy as np
import pytest

from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.world import make_world


@pytest.mark.parametrize("camera", ["agentview", "robot0_eye_in_hand"])
def test_one_draw_gives_the_oracle_depth_and_geoms(camera):
    """Depth and the geom id per pixel from one segmentation draw equal the two-pass render's,
    also for a close-up view, where the geoms outside the view are not drawn at all."""
    world = make_world("robosuite/lift", 0)
    r = FastRGBDRenderer(world.model, world.T_world_base)
    try:
        cam = world.camera(camera, 96, 96)
        depth, geoms = world.privileged("test: reference render").depth_and_geoms(cam)
        d1, g1 = r.render_depth_geoms(world.data, cam)
        hit = np.isfinite(depth)
        assert hit.mean() > 0.5 and np.array_equal(np.isfinite(d1), hit)
        assert np.allclose(d1[hit], depth[hit], atol=1e-4)
        assert (g1 == geoms).mean() > 0.999 and len(np.unique(g1)) > 3
    finally:
        r.close()
        world.close()
