"""Tests of one workspace turn on a LIBERO-Pro scene: panels, ghost, drags on the real Canvas."""

import numpy as np
import pytest

from waa.perception.source import make_source
from waa.workspace.builder import Overlays, VisualWorkspace
from waa.workspace.contact_terms import horizontal_angle_deg
from waa.workspace.errors import DragNotInContactViewError
from waa.workspace.ghost import GHOST_COLOR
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


@pytest.mark.parametrize("panel_name", ["contact_front", "contact_side"])
def test_drag_round_trip_on_the_real_canvas(world, workspace, panel_name):
    """A known TCP displacement drawn in each Contact view converts back within 2 mm, per axis."""
    canvas = workspace.build_canvas(world)
    panel = canvas.panel(panel_name)
    tcp = world.robot_state().tcp_position
    f = panel.camera.forward
    h = np.cross([0, 0, 1.0], [f[0], f[1], 0.0])
    h /= np.linalg.norm(h)
    for axis, delta in [
        ("horizontal", np.array([0.015, -0.01, 0.0])),
        ("vertical", np.array([0.0, 0.0, -0.02])),
        ("diagonal", 0.02 * h + [0.0, 0.0, 0.03]),
    ]:
        uv, _ = panel.camera.project(tcp + delta)
        res = workspace.drag(axis, canvas.to_canvas(panel_name, uv))
        assert np.linalg.norm(res.delta - delta) < 0.002, axis


def test_drag_in_the_global_view_is_refused(world, workspace):
    """A drag drawn in NOW gets the not-in-Contact-view error."""
    canvas = workspace.build_canvas(world)
    with pytest.raises(DragNotInContactViewError):
        workspace.drag("vertical", canvas.to_canvas("now", np.array([100.0, 100.0])))
