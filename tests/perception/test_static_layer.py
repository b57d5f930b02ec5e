"""The static layer: a fixed camera's frame from its kept static scene plus the moving geoms."""

import mujoco
import numpy as np
import pytest

from waa.perception.fast_render import FastRGBDRenderer
from waa.perception.rgbd_source import RGBDSourceConfig, side_cameras
from waa.perception.static_layer import StaticLayer, layerable, static_geoms
from waa.world import make_world


@pytest.fixture(scope="module")
def scene():
    world = make_world("libero/90/5", 0)
    r = FastRGBDRenderer(world.model, world.T_world_base)
    yield world, r
    r.close()
    world.close()


def _cameras(world):
    return [world.camera("agentview", 128, 128), *side_cameras(world.workspace_center(), RGBDSourceConfig(size=128))]


def _same(a, b) -> None:
    assert np.array_equal(np.isfinite(a.depth), np.isfinite(b.depth))
    assert np.array_equal(a.depth[np.isfinite(a.depth)], b.depth[np.isfinite(b.depth)])
    assert np.array_equal(a.rgb, b.rgb)


def test_the_layered_frame_is_the_whole_draw(scene):
    """Colour and depth equal one draw of the whole scene, before and after an object moved, with
    the robot hidden or not; the static layer is drawn once per camera and then kept."""
    world, r = scene
    layer = StaticLayer(r)
    assert layer.enabled
    robot = frozenset(int(g) for g in np.flatnonzero(np.char.startswith(_names(world.model), "robot0")))
    for hidden in (frozenset(), robot):
        for cam in _cameras(world):
            _same(layer.render_rgbd(world.data, cam, hidden), r.render_rgbd(world.data, cam, hidden=hidden))
    kept = dict(layer._kept)
    m = world.model
    free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    body = {j: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.jnt_bodyid[j]) for j in free}
    pudding = [j for j in free if "chocolate_pudding" in body[j]]
    adr = m.jnt_qposadr[pudding[0]]
    saved = world.data.qpos.copy()
    try:
        world.data.qpos[adr : adr + 2] += [0.03, -0.02]
        mujoco.mj_forward(world.model, world.data)
        for cam in _cameras(world):
            _same(layer.render_rgbd(world.data, cam, robot), r.render_rgbd(world.data, cam, hidden=robot))
        assert layer._kept.keys() == kept.keys()  # the object moved, the static scene did not
    finally:
        world.data.qpos[:] = saved
        mujoco.mj_forward(world.model, world.data)


def _names(model) -> np.ndarray:
    return np.array([mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(model.ngeom)])


def test_only_geoms_welded_to_the_world_are_static(scene):
    """The table and the cabinet's carcass are static; a free object, a drawer on its slide and the arm are not."""
    world, _ = scene
    m = world.model
    static = set(static_geoms(m).tolist())
    by_body = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(b)) for b in m.geom_bodyid[list(static)]}
    assert any("table" in b for b in by_body)
    moving = [int(m.geom_bodyid[g]) for g in range(m.ngeom) if g not in static]
    moving_bodies = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in moving}
    assert "chocolate_pudding_1_main" in moving_bodies and any(b.startswith("robot0_link") for b in moving_bodies)
    assert "wooden_cabinet_1_cabinet_top" in moving_bodies and "wooden_cabinet_1_base" in by_body


def test_a_translucent_drawn_geom_turns_layering_off(scene):
    """Blending depends on drawing order, so a scene with a translucent drawn geom is drawn whole."""
    world, r = scene
    m = world.model
    drawn = np.flatnonzero(np.asarray(r._option.geomgroup, bool)[np.clip(m.geom_group, 0, 5)] & (m.geom_matid < 0))
    assert layerable(m, r._option)
    g = int(drawn[0])
    saved = m.geom_rgba[g].copy()
    try:
        m.geom_rgba[g, 3] = 0.5
        assert not layerable(m, r._option)
        assert not StaticLayer(r).enabled
    finally:
        m.geom_rgba[g] = saved
