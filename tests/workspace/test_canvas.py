"""Tests of Canvas composition, lookup and saving."""

import json

import numpy as np
import pytest

from tests.workspace.canvas_fixture import SIZE, make_canvas
from waa.workspace.canvas import GAP, TITLE_HEIGHT, Panel, compose_canvas
from waa.workspace.errors import CoordinateError
from waa.world.camera import Camera


@pytest.fixture(scope="module")
def canvas():
    return make_canvas()


def test_layout_places_panels_in_a_grid_without_overlap(canvas):
    """Panels sit in a 2-column grid below their captions and never overlap."""
    rects = [p.rect for p in canvas.panels]
    assert rects[0] == (GAP, GAP + TITLE_HEIGHT, SIZE, SIZE)
    assert rects[1][0] == 2 * GAP + SIZE and rects[2][1] > rects[0][1] + SIZE
    assert canvas.image.shape == (canvas.height, canvas.width, 3)
    for a in range(len(rects)):
        for b in range(a + 1, len(rects)):
            (x0, y0, w0, h0), (x1, y1, w1, h1) = rects[a], rects[b]
            assert x0 + w0 <= x1 or x1 + w1 <= x0 or y0 + h0 <= y1 or y1 + h1 <= y0


def test_panel_pixels_are_copied_unscaled(canvas):
    """The canvas image holds each panel's pixels at its rectangle."""
    for p in canvas.panels:
        x0, y0, w, h = p.rect
        assert np.array_equal(canvas.image[y0 : y0 + h, x0 : x0 + w], p.rgb)


def test_locate_and_to_canvas_are_inverse(canvas):
    """Canvas pixel -> (panel, uv) -> canvas pixel returns the same point."""
    p = canvas.panels[2]
    xy = np.array([p.rect[0] + 17.25, p.rect[1] + 99.5])
    panel, uv = canvas.locate(*xy)
    assert panel.name == p.name and np.allclose(canvas.to_canvas(panel.name, uv), xy)


def test_caption_bar_and_gaps_are_outside_every_panel(canvas):
    """Points on a caption bar or outside the image raise CoordinateError."""
    with pytest.raises(CoordinateError, match="in no panel"):
        canvas.locate(GAP + 5, GAP + 5)
    with pytest.raises(CoordinateError, match=rf"canvas pixel \({canvas.width + 10:.1f}, 10\.0\) is in no panel"):
        canvas.locate(canvas.width + 10, 10)


def test_save_writes_png_and_calibration(canvas, tmp_path):
    """save() writes the PNG and a JSON with every panel's calibration and rectangle."""
    path = canvas.save(tmp_path / "c.png")
    meta = json.loads(path.with_suffix(".json").read_text())
    assert path.stat().st_size > 1000
    assert [p["name"] for p in meta["panels"]] == ["now", "contact_front", "contact_side"]
    assert meta["panels"][1]["contact"] and meta["panels"][1]["camera"]["width"] == SIZE


def test_caption_bars_grow_with_the_panel_scale():
    """A Canvas composed for panels three times the reference size has caption bars and gaps three times as tall."""
    cam = Camera.look_at("c", [0.6, 0.0, 0.4], [0.0, 0.0, 0.0], 96, 96, 40.0)
    panel = Panel("now", "NOW", cam, np.zeros((96, 96, 3), np.uint8), np.full((96, 96), np.inf, np.float32), None)
    canvas = compose_canvas([panel], columns=1, scale=3.0)
    assert panel.rect == (3 * GAP, 3 * GAP + 3 * TITLE_HEIGHT, 96, 96)
    assert canvas.height == 96 + 3 * TITLE_HEIGHT + 2 * 3 * GAP
