"""Tests of camera frames drawn over a kept layer of the unmovable geoms: the one-pass image, pixel for pixel."""

import mujoco
import numpy as np
import pytest

from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.workspace.static_layer import StaticLayers, has_visible_transparency, movable_geoms
from waa.world import make_world


@pytest.fixture(scope="module")
def world():
    w = make_world("libero_pro/spatial_swap/0", 0)
    yield w
    w.close()


def test_layered_frames_equal_one_pass_frames(world):
    """Over several arm poses, the layered agentview (colour and depth) is the one-pass image; the wrist
    camera, which moves with the arm, is never layered."""
    renderer = FastRGBDRenderer(world.model, world.T_world_base)
    layers = StaticLayers(renderer)
    q0 = world.data.qpos[world.arm_qpos_adr].copy()
    rng = np.random.default_rng(0)
    try:
        assert layers.layered
        for k in range(4):
            world.data.qpos[world.arm_qpos_adr] = q0 + rng.uniform(-0.1, 0.1, 7)
            mujoco.mj_forward(world.model, world.data)
            for name in ("agentview", "robot0_eye_in_hand"):
                cam = world.camera(name, 200, 160)
                got, want = layers.render(world.data, cam), renderer.render_rgbd(world.data, cam)
                assert np.array_equal(got.rgb, want.rgb) and np.array_equal(got.depth, want.depth)
            assert ("agentview" in layers._kept) == (k > 0) and "robot0_eye_in_hand" not in layers._kept
    finally:
        world.data.qpos[world.arm_qpos_adr] = q0
        mujoco.mj_forward(world.model, world.data)
        renderer.close()


def test_the_arm_and_loose_objects_move_the_table_does_not(world):
    """Geoms of bodies with a joint on their way to the world are movable: arm links and objects, not the table."""
    moving = movable_geoms(world.model)
    robot = np.asarray(world.robot_geom, bool)
    assert moving[robot].mean() > 0.5 and moving[~robot].any() and not moving.all()
    table = [g for g in range(world.model.ngeom) if "table" in (world.model.geom(g).name or "")]
    assert table and not moving[table].any()


def test_a_translucent_geom_turns_layers_off():
    """A scene drawing a translucent geom is drawn in one pass (it would blend with what lies behind it)."""
    xml = """<mujoco><worldbody>
      <geom type="plane" size="1 1 0.1"/>
      <body><joint type="free"/><geom type="box" size="0.1 0.1 0.1" rgba="1 0 0 0.5"/></body>
    </worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    groups = np.ones(6, np.uint8)
    assert has_visible_transparency(model, groups)
    groups[0] = 0  # the box's group hidden: nothing translucent is drawn
    assert not has_visible_transparency(model, groups)
