"""Tests of the coordinate profiles: canvas coords -> panel -> pixel -> ray round trips."""

import numpy as np
import pytest

from tests.workspace.canvas_fixture import make_canvas
from tests.workspace.synthetic import TCP
from waa.models.coordinates import PROFILES, get_profile
from waa.workspace.errors import CoordinateError


@pytest.fixture(scope="module")
def canvas():
    return make_canvas()


@pytest.mark.parametrize("name", sorted(PROFILES))
def test_round_trip_through_panel_pixel_and_ray(canvas, name):
    """A 3-D point projected into each panel, written in the profile and read back, lies on its ray."""
    prof = get_profile(name)
    target = TCP + [0.01, -0.02, 0.015]
    for panel in canvas.panels:
        uv, _ = panel.camera.project(target)
        coords = prof.from_panel(panel.name, uv, canvas)
        back, uv2 = prof.to_panel(coords, canvas)
        assert back.name == panel.name and np.allclose(uv2, uv, atol=1e-9)
        pname, o, d = canvas.ray(*prof.to_pixel(coords, canvas))
        assert pname == panel.name
        off = target - o
        assert np.linalg.norm(off - (off @ d) * d) < 1e-9


def test_profiles_differ_as_documented(canvas):
    """The same canvas pixel reads [x, y] px, [x, y]/W,H*1000 and [y, x]/H,W*1000."""
    xy = np.array([canvas.width * 0.25, canvas.height * 0.75])
    assert np.allclose(get_profile("pixel_xy").from_pixel(xy, canvas), xy)
    assert np.allclose(get_profile("norm_xy_1000").from_pixel(xy, canvas), [250, 750])
    assert np.allclose(get_profile("norm_yx_1000").from_pixel(xy, canvas), [750, 250])


@pytest.mark.parametrize("name", sorted(PROFILES))
def test_each_profile_describes_itself(canvas, name):
    """Each profile's sentence names its axis order (and the canvas size for pixels)."""
    text = get_profile(name).describe(canvas)
    assert ("[y, x]" in text) == (name == "norm_yx_1000")
    if name == "pixel_xy":
        assert f"{canvas.width}x{canvas.height}" in text


def test_bad_coordinates_and_unknown_profile(canvas):
    """Malformed coordinates and unknown profile names raise CoordinateError."""
    with pytest.raises(CoordinateError, match=r"two finite numbers, got \[1\.0\]"):
        get_profile("pixel_xy").to_panel([1.0], canvas)
    with pytest.raises(CoordinateError, match=r"two finite numbers, got \[nan, 3\.0\]"):
        get_profile("pixel_xy").to_panel([float("nan"), 3.0], canvas)
    with pytest.raises(CoordinateError, match="norm_yx_1000"):
        get_profile("gemini")
