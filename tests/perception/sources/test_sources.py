"""Tests of the point-cloud sources (sim and rgbd) on a LIBERO-Pro scene."""

import numpy as np
import pytest

from waa.perception import PointLabel, UnknownSourceError, make_source, source_names
from waa.perception.sources.rgbd import WRIST_CAMERA, RGBDSourceConfig
from waa.workspace.splat import SplatConfig, render_points
from waa.world import make_world

TASK = "libero_pro/spatial_swap/0"


@pytest.fixture(scope="module")
def world():
    w = make_world(TASK, 0)
    yield w
    w.close()


@pytest.fixture(scope="module")
def sources():
    s = {name: make_source(name) for name in ("sim", "rgbd")}
    yield s
    for src in s.values():
        src.close()


def test_registry_lists_both_and_rejects_unknown():
    """Both sources are registered; an unknown name lists the valid ones."""
    assert {"sim", "rgbd"} <= set(source_names())
    with pytest.raises(UnknownSourceError, match="rgbd"):
        make_source("vggt_typo")


def test_wrong_config_type_is_refused():
    """A source refuses another source's config."""
    from waa.perception import SimSourceConfig

    with pytest.raises(TypeError, match=r"RGBDSource takes a RGBDSourceConfig, got .*SimSourceConfig"):
        make_source("rgbd", SimSourceConfig())


@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize("name", ["sim", "rgbd"])
def test_capture_is_labelled_and_has_the_gripper(world, sources, name):
    """Each cloud carries labels, robot points around the TCP and scene points on the table."""
    cap = sources[name].capture(world)
    c = cap.cloud
    assert c.labels is not None and len(c.labels) == len(c.points) > 10_000
    tcp = cap.robot.tcp_position
    robot = c.points[cap.mask(PointLabel.ROBOT)]
    assert (np.linalg.norm(robot - tcp, axis=1) < 0.05).sum() > 50
    table_z = world.workspace_center()[2]
    scene = c.points[cap.mask(PointLabel.SCENE)]
    assert (np.abs(scene[:, 2] - table_z) < 0.005).sum() > 1000
    assert not cap.mask(PointLabel.HELD).any()  # the gripper starts open


def test_rgbd_is_not_privileged_and_keeps_rig_frames(world, sources):
    """The rgbd source uses no simulator-only information and returns agentview and wrist images."""
    cap = sources["rgbd"].capture(world)
    assert not cap.privileged
    assert {"agentview", WRIST_CAMERA, "rig_left", "rig_right"} <= set(cap.frames)


def test_rgbd_render_thread_gives_the_same_cloud(world, sources):
    """Side cameras drawn and lifted in the render thread give the cloud and frames of one thread."""
    import mujoco

    one = make_source("rgbd", RGBDSourceConfig(render_threads=1))
    q = world.data.qpos[world.arm_qpos_adr].copy()
    try:
        world.data.qpos[world.arm_qpos_adr] = q + 0.03  # the arm in a pose no other test captured
        mujoco.mj_forward(world.model, world.data)
        a, b = one.capture(world), sources["rgbd"].capture(world)
        assert sources["rgbd"].config.render_threads == 2 and len(a.cloud) > 10_000
        for attr in ("points", "colors", "labels", "spacing"):
            assert np.array_equal(getattr(a.cloud, attr), getattr(b.cloud, attr))
        assert a.frames.keys() == b.frames.keys()
        assert all(np.array_equal(a.frames[n].depth, b.frames[n].depth) for n in a.frames)
    finally:
        one.close()
        world.data.qpos[world.arm_qpos_adr] = q
        mujoco.mj_forward(world.model, world.data)


def test_rgbd_capture_that_fails_here_waits_for_the_render_thread(world, sources, monkeypatch):
    """A frame that fails in the capturing thread ends the capture only once the render thread's
    frames are done, so nothing reads the world after the capture has returned."""
    import time

    import mujoco

    src = sources["rgbd"]
    src.capture(world)  # bound, render thread up
    done = []

    def frame(renderer, world, cam, robot):
        if cam.name.startswith("rig_"):
            time.sleep(0.3)
            done.append(cam.name)
        raise RuntimeError(f"{cam.name} failed")

    monkeypatch.setattr(src, "_frame", frame)
    q = world.data.qpos[world.arm_qpos_adr].copy()
    try:
        world.data.qpos[world.arm_qpos_adr] = q - 0.02  # not the instant of the last capture
        mujoco.mj_forward(world.model, world.data)
        with pytest.raises(RuntimeError, match="agentview failed"):
            src.capture(world)
        assert sorted(done) == ["rig_left", "rig_right"]
    finally:
        world.data.qpos[world.arm_qpos_adr] = q
        mujoco.mj_forward(world.model, world.data)


def test_rgbd_config_refuses_other_thread_counts():
    """Only one or two render threads exist."""
    with pytest.raises(ValueError, match="render_threads must be 1 or 2"):
        RGBDSourceConfig(render_threads=3)


def test_rgbd_points_carry_their_measuring_pixels_footprint(world, sources):
    """Every rgbd point has a sample spacing: a measured one its pixel's width at its depth (at
    least a millimetre at these ranges), the FK robot samples none of their own."""
    cap = sources["rgbd"].capture(world)
    spacing, robot = cap.cloud.spacing, cap.mask(PointLabel.ROBOT)
    assert spacing is not None and len(spacing) == len(cap.cloud.points)
    fk = len(sources["rgbd"].surface.points(world.data))
    assert (spacing[-fk:] == 0).all() and (spacing[:-fk] > 0.001).all() and (spacing[:-fk] < 0.02).all()
    assert robot[-fk:].all()


def test_rgbd_filters_the_measured_robot(world, sources):
    """The rig's own measurements of the arm are dropped: no measured point lies within the
    self-filter radius of the FK samples, which are all in the cloud as robot."""
    from scipy.spatial import cKDTree

    src = sources["rgbd"]
    cap = src.capture(world)
    fk = src.surface.points(world.data)
    measured, appended = cap.cloud.points[: -len(fk)], cap.cloud.points[-len(fk) :]
    assert np.allclose(appended, fk) and np.all(cap.cloud.labels[-len(fk) :] == int(PointLabel.ROBOT))
    d, _ = cKDTree(fk).query(measured)
    assert d.min() > src.config.self_filter


def test_rgbd_side_cameras_see_nothing_through_the_arm(world, sources):
    """The side cameras, drawn without the arm and masked by its FK surface, keep no pixel where
    the simulator's own render shows the arm, and lose under 2 % of the rest."""
    src = sources["rgbd"]
    cap = src.capture(world)
    arm = np.zeros(world.model.ngeom, bool)
    arm[src.surface.geoms] = True
    for name in ("rig_left", "rig_right"):
        f = cap.frames[name]
        true_depth, geoms = src._renderer.render_depth_geoms(world.data, f.camera)
        on_arm = (geoms >= 0) & arm[np.clip(geoms, 0, None)]
        rest = ~on_arm & np.isfinite(true_depth)
        assert on_arm.sum() > 500
        assert not np.any(on_arm & np.isfinite(f.depth))
        assert np.mean(~np.isfinite(f.depth[rest])) < 0.02


def test_sim_cloud_matches_the_simulator_depth(world, sources):
    """The sim cloud seen through agentview agrees with the simulator's own depth image."""
    cam = world.camera("agentview", 128, 128)
    truth = world.render(cam).depth
    c = sources["sim"].capture(world).cloud
    pr = render_points(cam, c.points, c.colors, c.labels, SplatConfig(scale=1.0, max_size=3))
    both = np.isfinite(truth) & np.isfinite(pr.depth) & (truth < 1.6)
    assert both.mean() > 0.5
    assert np.median(np.abs(pr.depth[both] - truth[both])) < 0.01


def test_sim_moves_objects_without_rendering(world, sources):
    """A second sim capture re-renders nothing; a moved object is posed by its body, still without rendering."""
    src = sources["sim"]
    src.capture(world)
    assert "render" not in src.capture(world).timings
    oracle = world.privileged("test: move an object")
    name = oracle.object_names()[0]
    pos, quat = oracle.object_pose(name)
    state = world.get_state()
    lift = np.array([0.0, 0.0, 0.05])

    def top(cap):
        """Highest scene point in a 2 cm column over the object."""
        pts = cap.cloud.points[cap.cloud.labels != int(PointLabel.ROBOT)]
        return pts[np.linalg.norm(pts[:, :2] - pos[:2], axis=1) < 0.02, 2].max()

    try:
        before = src.capture(world)
        oracle.set_object_pose(name, pos + lift, quat)
        after = src.capture(world)
        assert "render" not in after.timings and "objects" not in after.timings
        assert top(after) - top(before) == pytest.approx(lift[2], abs=0.005)
    finally:
        world.set_state(state)


def test_sim_poses_an_opened_drawer_without_rendering(world, sources):
    """An opened drawer is posed by its body like an object: no render, and the cloud still
    agrees with the simulator's depth where the drawer now stands."""
    src = sources["sim"]
    src.capture(world)
    state = world.get_state()
    cam = world.camera("agentview", 128, 128)
    try:
        world.privileged("test: open a drawer").set_joint("wooden_cabinet_1_top_level", -0.14)
        cap = src.capture(world)
        assert "render" not in cap.timings and "objects" not in cap.timings
        truth = world.render(cam).depth
        c = cap.cloud
        pr = render_points(cam, c.points, c.colors, c.labels, SplatConfig(scale=1.0, max_size=3))
    finally:
        world.set_state(state)
    closed = world.render(cam).depth
    moved = np.isfinite(truth) & (np.abs(truth - closed) > 0.02)  # pixels the drawer's motion changed
    assert moved.sum() > 20
    seen = moved & np.isfinite(pr.depth)
    assert seen.mean() / moved.mean() > 0.8
    assert np.median(np.abs(pr.depth[seen] - truth[seen])) < 0.01


@pytest.mark.parametrize("name", ["sim", "rgbd"])
def test_capture_of_the_same_instant_is_reused(world, sources, name):
    """A capture of an unchanged state is the previous one; a moved arm or a new gripper
    command gives a fresh capture."""
    import mujoco

    src = sources[name]
    first = src.capture(world)
    again = src.capture(world)
    assert again is first and again.timings.get("reused") == 1.0
    q = world.data.qpos[world.arm_qpos_adr].copy()
    closed = world._gripper_closed
    try:
        world.data.qpos[world.arm_qpos_adr] = q + 0.01
        mujoco.mj_forward(world.model, world.data)
        moved = src.capture(world)
        assert moved is not first and "reused" not in moved.timings
        assert not np.allclose(moved.robot.tcp_position, first.robot.tcp_position)
        world._gripper_closed = not closed  # the held-object label depends on the command
        assert src.capture(world) is not moved
    finally:
        world._gripper_closed = closed
        world.data.qpos[world.arm_qpos_adr] = q
        mujoco.mj_forward(world.model, world.data)
