"""Tests of drag conversion: round trips per axis and view, and each bad-drag error."""

import numpy as np
import pytest

from tests.workspace.canvas_fixture import SIZE, make_canvas, robot_points
from tests.workspace.synthetic import TCP, scene_cloud
from waa.models.coordinates import get_profile
from waa.motion.config import MotionBounds
from waa.workspace.canvas import Panel, compose_canvas
from waa.workspace.drag import DragConfig, convert_drag, panel_horizontal
from waa.workspace.errors import (
    DragCrossPanelError,
    DragEmptyStartError,
    DragError,
    DragNotInContactViewError,
    DragOccludedStartError,
    DragOutOfCanvasError,
    DragStationaryStartError,
)
from waa.workspace.splat import render_points
from waa.world.camera import Camera


@pytest.fixture(scope="module")
def canvas():
    return make_canvas()


def _delta_for(axis, panel):
    """A displacement the axis mode can express in this panel's view."""
    h = panel_horizontal(panel.camera)
    if axis == "horizontal":
        return -0.021 * h
    if axis == "vertical":
        return np.array([0.0, 0.0, 0.022])
    return 0.02 * h + np.array([0.0, 0.0, -0.015])


@pytest.mark.parametrize("panel_name", ["contact_front", "contact_side"])
def test_diagonal_stroke_with_horizontal_axis_moves_along_the_view(canvas, panel_name):
    """A horizontal drag drawn diagonally moves the TCP only along the panel's horizontal direction."""
    panel = canvas.panel(panel_name)
    h = panel_horizontal(panel.camera)
    uv_tcp, _ = panel.camera.project(TCP)
    uv_side, _ = panel.camera.project(TCP + 0.02 * h)
    end = uv_side + [0.0, -25.0]  # the same column, dragged far up the image as well
    res = convert_drag(canvas, "horizontal", canvas.to_canvas(panel_name, end))
    assert abs(end[1] - uv_tcp[1]) > 20
    assert np.linalg.norm(res.delta - 0.02 * h) < 0.002
    assert abs(res.delta[2]) < 1e-9 and np.linalg.norm(np.cross(res.delta, h)) < 1e-9


def _oblique_canvas():
    """One Contact panel whose horizontal direction runs at 45 degrees to the base axes."""
    cloud = scene_cloud()
    cam = Camera.look_at("contact_front", TCP + [0.25, 0.25, 0.2], TCP, SIZE, SIZE, 45.0)
    pr = render_points(cam, cloud.points, cloud.colors, cloud.labels)
    canvas = compose_canvas([Panel("contact_front", "Contact Front", cam, pr.rgb, pr.depth, pr.label, True)])
    canvas.tcp = TCP.copy()
    return canvas


def test_oversized_oblique_horizontal_drag_stops_at_three_cm():
    """A 10 cm horizontal drag at 45 degrees to the base axes stops at 3 cm of length, not 3 cm per axis."""
    canvas = _oblique_canvas()
    cam = canvas.panel("contact_front").camera
    h = panel_horizontal(cam)
    assert abs(h[0]) > 0.6 and abs(h[1]) > 0.6
    uv, _ = cam.project(TCP + 0.10 * h)
    res = convert_drag(canvas, "horizontal", canvas.to_canvas("contact_front", uv))
    assert res.shortened and np.linalg.norm(res.delta) == pytest.approx(MotionBounds().max_axis, abs=1e-6)
    assert np.linalg.norm(np.cross(res.delta, h)) < 1e-6


@pytest.mark.parametrize("panel_name", ["contact_front", "contact_side"])
@pytest.mark.parametrize("axis", ["horizontal", "vertical", "diagonal"])
@pytest.mark.parametrize("profile", ["pixel_xy", "norm_yx_1000"])
def test_round_trip_from_the_finger_pads(canvas, panel_name, axis, profile):
    """A known TCP displacement drawn from the pad midpoint converts back within 2 mm."""
    panel = canvas.panel(panel_name)
    delta = _delta_for(axis, panel)
    uv, _ = panel.camera.project(TCP + delta)
    prof = get_profile(profile)
    res = convert_drag(canvas, axis, prof.from_panel(panel_name, uv, canvas), profile=profile)
    assert res.start_kind == "tcp" and not res.shortened
    assert np.linalg.norm(res.delta - delta) < 0.002


@pytest.mark.parametrize("panel_name", ["contact_front", "contact_side"])
@pytest.mark.parametrize("axis", ["horizontal", "vertical", "diagonal"])
def test_round_trip_from_a_visible_gripper_point(canvas, panel_name, axis):
    """A drag starting on a visible gripper pixel moves that surface point by the known displacement."""
    panel = canvas.panel(panel_name)
    rows, cols = np.nonzero(panel.label == 1)
    k = len(rows) // 2
    uv0 = np.array([cols[k] + 0.5, rows[k] + 0.5])
    p0 = panel.camera.unproject(uv0, float(panel.depth[rows[k], cols[k]]))
    delta = _delta_for(axis, panel)
    uv1, _ = panel.camera.project(p0 + delta)
    res = convert_drag(canvas, axis, canvas.to_canvas(panel_name, uv1), start=canvas.to_canvas(panel_name, uv0))
    assert res.start_kind == "robot"
    assert np.linalg.norm(res.start_xyz - p0) < 1e-6
    assert np.linalg.norm(res.delta - delta) < 0.002


@pytest.mark.parametrize("panel_name", ["contact_front", "contact_side"])
def test_oversized_drag_is_shortened_and_reported(canvas, panel_name):
    """A 10 cm horizontal drag becomes 3 cm along the same direction, with a note."""
    panel = canvas.panel(panel_name)
    h = panel_horizontal(panel.camera)
    uv, _ = panel.camera.project(TCP + 0.10 * h)
    res = convert_drag(canvas, "horizontal", canvas.to_canvas(panel.name, uv))
    assert res.shortened and "shortened" in res.note
    assert np.allclose(res.delta, MotionBounds().max_axis * h, atol=0.002)


def _px(canvas, name, uv):
    return canvas.to_canvas(name, np.asarray(uv, float))


def test_cross_panel_drag(canvas):
    """Start and end in different Contact views raise DragCrossPanelError."""
    with pytest.raises(DragCrossPanelError, match="one Contact view"):
        convert_drag(
            canvas, "horizontal", _px(canvas, "contact_side", [50, 50]), _px(canvas, "contact_front", [50, 50])
        )


def test_drag_outside_the_canvas(canvas):
    """An endpoint outside every panel raises DragOutOfCanvasError."""
    with pytest.raises(DragOutOfCanvasError, match=r"the drag end \[.*\] lies outside every panel: .* is in no panel"):
        convert_drag(canvas, "vertical", [canvas.width + 50, 10])


def test_drag_in_the_global_view(canvas):
    """A drag drawn in NOW raises DragNotInContactViewError naming the Contact views."""
    with pytest.raises(DragNotInContactViewError, match="Contact Front"):
        convert_drag(canvas, "vertical", _px(canvas, "now", [100, 100]))


def test_empty_space_start(canvas):
    """A start on background pixels raises DragEmptyStartError."""
    panel = canvas.panel("contact_front")
    rows, cols = np.nonzero(~np.isfinite(panel.depth))
    uv = [cols[0] + 0.5, rows[0] + 0.5]
    with pytest.raises(DragEmptyStartError, match=r"the drag start shows empty space"):
        convert_drag(canvas, "horizontal", _px(canvas, panel.name, [100, 100]), _px(canvas, panel.name, uv))


def test_stationary_start(canvas):
    """A start on the table (far from the gripper) raises DragStationaryStartError."""
    panel = canvas.panel("contact_front")
    tcp_uv, _ = panel.camera.project(TCP)
    rows, cols = np.nonzero(panel.label == 0)
    k = np.argmax((rows - tcp_uv[1]) ** 2 + (cols - tcp_uv[0]) ** 2)
    uv = [cols[k] + 0.5, rows[k] + 0.5]
    with pytest.raises(DragStationaryStartError, match=r"the drag start lies on a stationary object"):
        convert_drag(canvas, "horizontal", _px(canvas, panel.name, [100, 100]), _px(canvas, panel.name, uv))


def test_occluded_start(canvas):
    """A start where the gripper is hidden behind a scene point raises DragOccludedStartError."""
    panel = canvas.panel("contact_front")
    uv, _ = panel.camera.project(TCP + [0.0, 0.03, 0.0])  # a finger
    lab = panel.label.copy()
    depth = panel.depth.copy()
    r, c = int(uv[1]), int(uv[0])
    lab[r - 4 : r + 5, c - 4 : c + 5] = 0  # a scene surface in front of the pads
    depth[r - 4 : r + 5, c - 4 : c + 5] = 0.1
    panel_copy = type(panel)(panel.name, panel.title, panel.camera, panel.rgb, depth, lab, True, panel.rect)
    canvas2 = type(canvas)(canvas.image, [panel_copy], canvas.tcp)
    with pytest.raises(DragOccludedStartError, match=r"the gripper is hidden behind the scene at the drag start"):
        convert_drag(
            canvas2,
            "vertical",
            _px(canvas, panel.name, [100, 60]),
            _px(canvas, panel.name, uv),
            robot_points=robot_points(),
        )


def test_unknown_axis_and_error_reasons(canvas):
    """An unknown axis is refused; each error class has its own reason code."""
    with pytest.raises(DragError, match="horizontal"):
        convert_drag(canvas, "sideways", _px(canvas, "contact_front", [100, 100]))
    reasons = {
        e.reason
        for e in (
            DragCrossPanelError,
            DragEmptyStartError,
            DragNotInContactViewError,
            DragOccludedStartError,
            DragOutOfCanvasError,
            DragStationaryStartError,
        )
    }
    assert len(reasons) == 6
    with pytest.raises(
        ValueError, match=r"snap_px >= 0, occlusion_tol > 0 and 0 < min_ray_angle_deg < 90 are required"
    ):
        DragConfig(occlusion_tol=0.0)


def test_start_on_the_held_object(canvas):
    """A start on a held-object pixel is accepted and reported as such."""
    panel = canvas.panel("contact_front")
    rows, cols = np.nonzero(panel.label == 0)
    tcp_uv, _ = panel.camera.project(TCP)
    k = np.argmin((rows - tcp_uv[1] - 25) ** 2 + (cols - tcp_uv[0]) ** 2)  # a scene pixel below the pads
    r, c = rows[k], cols[k]
    lab = panel.label.copy()
    lab[r - 1 : r + 2, c - 1 : c + 2] = 2  # pretend the gripper holds what is there
    held = type(panel)(panel.name, panel.title, panel.camera, panel.rgb, panel.depth, lab, True, panel.rect)
    canvas2 = type(canvas)(canvas.image, [held], canvas.tcp)
    res = convert_drag(
        canvas2, "vertical", _px(canvas, panel.name, [c + 0.5, r - 20]), _px(canvas, panel.name, [c + 0.5, r + 0.5])
    )
    assert res.start_kind == "held" and res.requested[2] > 0 and abs(res.requested[0]) < 1e-9
