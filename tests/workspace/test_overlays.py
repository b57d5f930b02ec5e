"""Tests of the overlay marks (TCP marker, anchors, regions, arrows)."""

import numpy as np
from PIL import Image, ImageDraw

from waa.workspace.overlays import (
    ANCHOR_COLOR,
    ARROW_COLOR,
    REGION_COLOR,
    TCP_COLOR,
    Anchor,
    DragArrow,
    RegionMark,
    draw_anchor,
    draw_arrow,
    draw_region,
    draw_tcp_marker,
)
from waa.world.camera import Camera

CAM = Camera.look_at("c", [0.6, 0.0, 0.4], [0.0, 0.0, 0.0], 96, 96, 40.0)


def _draw(fn, *args):
    img = Image.new("RGB", (96, 96), (0, 0, 0))
    fn(ImageDraw.Draw(img), CAM, *args)
    return np.asarray(img)


def _has(img, color):
    return (np.abs(img.astype(int) - color).sum(axis=2) == 0).sum()


def test_each_mark_is_drawn_in_its_colour_where_it_projects():
    """TCP marker, anchor, region outline and arrow all appear near their projections."""
    img = _draw(draw_tcp_marker, np.zeros(3))
    (u, v), _ = CAM.project(np.zeros(3))
    ys, xs = np.nonzero((img == TCP_COLOR).all(axis=2))
    assert len(xs) and abs(xs.mean() - u) < 2 and abs(ys.mean() - v) < 2
    assert _has(_draw(draw_anchor, Anchor("p1", (0.0, 0.0, 0.0))), ANCHOR_COLOR) > 10
    ring = np.array([[np.cos(a) * 0.05, np.sin(a) * 0.05, 0.0] for a in np.linspace(0, 6.2, 12)])
    assert _has(_draw(draw_region, RegionMark("r1", ring)), REGION_COLOR) > 30
    assert _has(_draw(draw_arrow, DragArrow((0, 0, 0), (0, 0.05, 0.0))), ARROW_COLOR) > 10


def test_marks_behind_the_camera_are_skipped():
    """Nothing is drawn for a mark behind the camera."""
    behind = 2 * CAM.position
    assert not _draw(draw_tcp_marker, behind).any()
    assert not _draw(draw_anchor, Anchor("p", tuple(behind))).any()


def test_marks_grow_with_the_panel_scale():
    """Drawn for a panel three times wider, a mark covers about nine times the pixels; at scale 1 it is unchanged."""
    big = Camera.look_at("c", [0.6, 0.0, 0.4], [0.0, 0.0, 0.0], 288, 288, 40.0)

    def pixels(cam, size, scale, fn, *args):
        img = Image.new("RGB", (size, size), (0, 0, 0))
        fn(ImageDraw.Draw(img), cam, *args, scale=scale)
        return (np.asarray(img).sum(axis=2) > 0).sum()

    for fn, arg in ((draw_tcp_marker, np.zeros(3)), (draw_anchor, Anchor("p1", (0.0, 0.0, 0.0)))):
        assert pixels(CAM, 96, 1.0, fn, arg) == (_draw(fn, arg).sum(axis=2) > 0).sum()
        ratio = pixels(big, 288, 3.0, fn, arg) / pixels(CAM, 96, 1.0, fn, arg)
        assert 5.0 < ratio < 13.0
