"""Tests of the sim grounding backend's rendered views."""

import numpy as np

from waa.perception.grounding.sim_views import render_view
from waa.world import make_world


def test_a_view_of_the_same_instant_is_rendered_once():
    """The same camera at the same instant gives the view rendered before; a moved arm a new one."""
    import mujoco

    world = make_world("robosuite/lift", 0)
    try:
        oracle = world.privileged("test: segmentation views")
        cam = world.camera("agentview", 64, 64)
        first = render_view(oracle, cam)
        assert render_view(oracle, cam) is first
        assert render_view(oracle, world.camera("agentview", 48, 48)) is not first
        q = world.data.qpos[world.arm_qpos_adr].copy()
        world.data.qpos[world.arm_qpos_adr] = q + 0.05
        mujoco.mj_forward(world.model, world.data)
        moved = render_view(oracle, cam)
        assert moved is not first and not np.array_equal(moved.pixels[moved.robot], first.pixels[first.robot])
    finally:
        world.close()
