"""Tests of one workspace turn on a LIBERO-Pro scene: panels, ghost, drags on the real Canvas."""

import numpy as np
import pytest

from waa.perception.sources.base import make_source
from waa.workspace.builder import Overlays, VisualWorkspace, WorkspaceConfig
from waa.workspace.contact_terms import horizontal_angle_deg
from waa.workspace.drag import panel_horizontal
from waa.workspace.errors import DragNotInContactViewError
from waa.workspace.ghost import GHOST_COLOR, ghost_points
from waa.workspace.overlays import Anchor
from waa.workspace.snapshot import sample_proposal_ghost
from waa.world import make_world

TASK = "libero_pro/goal_swap/1"


@pytest.fixture(scope="module")
def world():
    w = make_world(TASK, 0)
    yield w
    w.close()


@pytest.fixture(scope="module")
def workspace():
    ws = VisualWorkspace(make_source("rgbd"))
    yield ws
    ws.close()


@pytest.fixture(scope="module")
def canvas(world, workspace):
    return workspace.build_canvas(world)


def _purple(img):
    return (np.linalg.norm(img.astype(float) - GHOST_COLOR, axis=2) < 60).sum()


def test_canvas_has_the_four_labelled_panels(canvas):
    """NOW, Contact Front, Contact Side and Wrist, Contact panels with depth labels."""
    assert [p.title for p in canvas.panels] == ["NOW", "Contact Front", "Contact Side", "Wrist"]
    contact = [p for p in canvas.panels if p.contact]
    assert [p.name for p in contact] == ["contact_front", "contact_side"]
    for p in contact:
        assert p.label is not None and (p.label == 1).sum() > 200  # the gripper is in view
        assert p.rgb.shape == (p.camera.height, p.camera.width, 3)


def test_contact_views_are_orthogonal_and_stable(world, workspace, canvas):
    """The Contact views are 90 deg apart horizontally and unchanged when nothing moved."""
    front, side = canvas.panel("contact_front").camera, canvas.panel("contact_side").camera
    assert abs(horizontal_angle_deg(front, side) - 90.0) < 5.0
    again = workspace.build_canvas(world)
    assert np.allclose(again.panel("contact_front").camera.T_base_cam, front.T_base_cam)
    assert np.allclose(again.panel("contact_side").camera.T_base_cam, side.T_base_cam)


def test_ghost_is_drawn_and_the_world_is_untouched(world, workspace):
    """A ghost adds purple to every panel and leaves the simulator state as it was."""
    before = world.data.qpos.copy()
    plain = workspace.build_canvas(world)
    ghost, _ = sample_proposal_ghost(world)
    assert ghost is not None
    with_ghost = workspace.build_canvas(world, overlays=Overlays(ghost=ghost, anchors=[Anchor("p1", (0.6, 0, 0))]))
    assert np.array_equal(world.data.qpos, before)
    for a, b in zip(plain.panels, with_ghost.panels, strict=True):
        assert _purple(b.rgb) > _purple(a.rgb) + 100, a.title


def test_ghost_arm_and_hand_appear_wherever_they_project(world, workspace):
    """In every panel, the pixels where the ghost's arm or hand projects are tinted by the ghost."""
    ghost, _ = sample_proposal_ghost(world)
    plain = workspace.build_canvas(world)
    with_ghost = workspace.build_canvas(world, overlays=Overlays(ghost=ghost))
    surface = workspace.source.surface
    pts = ghost_points(world, surface, ghost)
    checked = 0
    for a, b in zip(plain.panels, with_ghost.panels, strict=True):
        tinted = np.abs(b.rgb.astype(int) - a.rgb.astype(int)).sum(axis=2) > 20
        for part, mask in (("hand", surface.is_hand), ("arm", ~surface.is_hand)):
            uv, z = b.camera.project(pts[mask])
            inside = (z > 0) & b.camera.in_image(uv)
            if inside.sum() < 50:  # this part is out of view here
                continue
            cols, rows = uv[inside, 0].astype(int), uv[inside, 1].astype(int)
            assert tinted[rows, cols].mean() > 0.5, (b.title, part)
            checked += 1
    assert checked >= 4  # the arm and the hand, in more than one panel


@pytest.mark.parametrize("panel_name", ["contact_front", "contact_side"])
def test_drag_round_trip_on_the_real_canvas(world, workspace, panel_name):
    """A known TCP displacement drawn in each Contact view converts back within 2 mm, per axis."""
    canvas = workspace.build_canvas(world)
    panel = canvas.panel(panel_name)
    tcp = world.robot_state().tcp_position
    h = panel_horizontal(panel.camera)
    for axis, delta in [
        ("horizontal", -0.018 * h),
        ("vertical", np.array([0.0, 0.0, -0.02])),
        ("diagonal", 0.02 * h + [0.0, 0.0, 0.03]),
    ]:
        uv, _ = panel.camera.project(tcp + delta)
        res = workspace.drag(axis, canvas.to_canvas(panel_name, uv))
        assert np.linalg.norm(res.delta - delta) < 0.002, axis


def test_drag_in_the_global_view_is_refused(world, workspace):
    """A drag drawn in NOW gets the not-in-Contact-view error."""
    canvas = workspace.build_canvas(world)
    with pytest.raises(
        DragNotInContactViewError, match=r"the drag end lies in the NOW panel; drags are drawn in a Contact view"
    ):
        workspace.drag("vertical", canvas.to_canvas("now", np.array([100.0, 100.0])))


def test_unchanged_world_reuses_the_previous_canvas_work(world, workspace):
    """A second Canvas of the same instant reuses the panels' renders and shows the same image;
    a moved arm renders afresh."""
    import mujoco

    first = workspace.build_canvas(world)
    again = workspace.build_canvas(world)
    assert workspace.timings["reused"] >= 4  # both camera images and both Contact renders
    assert np.array_equal(first.image, again.image)
    q = world.data.qpos[world.arm_qpos_adr].copy()
    try:
        world.data.qpos[world.arm_qpos_adr] = q + 0.02
        mujoco.mj_forward(world.model, world.data)
        moved = workspace.build_canvas(world)
        assert workspace.timings["reused"] == 0 and not np.array_equal(moved.image, first.image)
    finally:
        world.data.qpos[world.arm_qpos_adr] = q
        mujoco.mj_forward(world.model, world.data)


def test_overlapped_panels_equal_panels_made_in_turn(world):
    """Contact panels splatted in the helper thread beside the camera panels give the Canvas that
    one thread making every panel in turn gives."""
    images = []
    for overlap in (True, False):
        ws = VisualWorkspace(make_source("sim"), WorkspaceConfig(overlap_panels=overlap))
        try:
            images.append(ws.build_canvas(world).image)
        finally:
            ws.close()
    assert np.array_equal(images[0], images[1])


def test_a_failed_camera_panel_raises_after_the_helper_is_done(world, monkeypatch):
    """A camera panel that fails ends the Canvas only once the helper's splats are finished, so
    nothing writes into the reuse memo after the failed turn."""
    import time

    ws = VisualWorkspace(make_source("sim"))
    finished = []

    def slow_splat(camera, capture, region):
        time.sleep(0.3)
        finished.append(camera)

    def broken_panel(world, capture, name):
        raise RuntimeError("camera broke")

    monkeypatch.setattr(ws, "_splat", slow_splat)
    monkeypatch.setattr(ws, "_image_panel", broken_panel)
    try:
        with pytest.raises(RuntimeError, match="camera broke"):
            ws.build_canvas(world)
        assert len(finished) == 2
    finally:
        ws.close()


def test_contact_panels_go_to_whichever_thread_is_free(world, monkeypatch):
    """The helper finds the views and takes a Contact panel; this thread, once its camera panels are
    drawn (or kept, on a Canvas of the same instant), takes the other: both splats run at once."""
    import threading

    ws = VisualWorkspace(make_source("sim"))
    where: list[str] = []
    splat = ws._splat
    both = threading.Barrier(2, timeout=120)  # passes only when two splats are running together

    def together(camera, capture, region):
        where.append(threading.current_thread().name)
        both.wait()
        return splat(camera, capture, region)

    monkeypatch.setattr(ws, "_splat", together)
    try:
        ws.build_canvas(world)
        ws.build_canvas(world, target=ws.last_capture.robot.tcp_position + [0.05, 0.0, 0.0])  # new region
        here = threading.current_thread().name
        assert len(where) == 4
        assert sorted(n == here for n in where[:2]) == sorted(n == here for n in where[2:]) == [False, True]
    finally:
        ws.close()
