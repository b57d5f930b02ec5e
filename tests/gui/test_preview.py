"""Drag previews: the same conversion move_tcp_delta applies, answered before anything moves."""

from __future__ import annotations

import numpy as np

from tests.gui.synthetic import canvas, canvas_pixel
from waa.agents.pilot import PilotView
from waa.gui.preview import auto_axis, preview_drag
from waa.models.coordinates import get_profile
from waa.motion.config import MotionBounds
from waa.workspace.drag import convert_drag

TCP = np.array([0.0, 0.0, 0.2])


def _view(profile: str = "pixel_xy") -> PilotView:
    return PilotView(1, "lift", "", canvas(tuple(TCP)), get_profile(profile), "", [])


def test_auto_axis_follows_the_drag_direction():
    """Mostly sideways: horizontal; mostly up/down: vertical; in between: diagonal."""
    assert auto_axis([0, 0], [30, 4]) == "horizontal"
    assert auto_axis([0, 0], [2, -30]) == "vertical"
    assert auto_axis([0, 0], [20, -20]) == "diagonal"


def test_vertical_preview_matches_the_tool_conversion_and_its_line():
    """The preview's displacement is convert_drag's; the line starts at the finger pads; the call omits start."""
    view = _view("norm_xy_1000")
    a = canvas_pixel(view.canvas, "contact_front", TCP)
    b = a + [0.0, -12.0]
    p = preview_drag(view, a, b)
    assert p["ok"] and p["axis"] == "vertical" and p["panel"] == "contact_front"
    expected = convert_drag(view.canvas, "vertical", p["call"]["arguments"]["end"], None, "norm_xy_1000")
    assert np.allclose(p["delta_m"], expected.delta, atol=1e-4)
    assert p["delta_m"][2] > 0 and np.allclose(p["delta_m"][:2], 0, atol=1e-9)
    assert np.allclose(p["line"][0], a, atol=1e-6)
    assert p["call"]["name"] == "move_tcp_delta" and "start" not in p["call"]["arguments"]
    assert max(p["call"]["arguments"]["end"]) <= 1000


def test_long_drag_is_previewed_clamped_with_the_note():
    """A drag far past the bounds is shortened to the largest upward move, and the preview says so."""
    view = _view()
    a = canvas_pixel(view.canvas, "contact_front", TCP)
    p = preview_drag(view, a, a + [0.0, -30.0], "vertical")
    assert p["ok"] and p["note"]
    assert np.isclose(p["delta_m"][2], MotionBounds().max_up) and p["requested_m"][2] > p["delta_m"][2]
    assert p["line"][1][1] > p["call"]["arguments"]["end"][1], "the line shows the clamped end, not the drawn one"


def test_a_drag_outside_a_contact_view_is_answered_with_the_tools_error():
    """Drawn in NOW: not ok, with the message move_tcp_delta itself would give; a bad axis likewise."""
    view = _view()
    a = canvas_pixel(view.canvas, "now", TCP)
    p = preview_drag(view, a, a + [0, -10], "vertical")
    assert not p["ok"] and p["error"].startswith("move_tcp_delta:") and "Contact view" in p["error"]
    assert "axis must be" in preview_drag(view, a, a, "sideways")["error"]
