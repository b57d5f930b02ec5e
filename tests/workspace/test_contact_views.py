"""Tests of Contact-view selection: feasibility, determinism, occlusion and stability."""

import numpy as np
import pytest

from tests.workspace.synthetic import TCP, scene_cloud
from waa.workspace.contact_terms import horizontal_angle_deg, stability_penalty
from waa.workspace.contact_views import ContactViewConfig, candidate_views, select_contact_views
from waa.workspace.errors import ViewSelectionError
from waa.workspace.region import InteractionRegion, interaction_region
from waa.world.camera import Camera
from waa.world.pointcloud import PointCloud

GLOBAL = Camera.look_at("agentview", [1.3, 0.0, 0.7], [0.5, 0.0, 0.0], 320, 320, 45.0)


@pytest.fixture(scope="module")
def region():
    return interaction_region(scene_cloud(), TCP)


def test_selected_views_are_horizontally_orthogonal(region):
    """The two views' horizontal viewing directions differ by 90 deg (within the tolerance)."""
    cfg = ContactViewConfig()
    v = select_contact_views(region, GLOBAL, None, cfg)
    assert abs(horizontal_angle_deg(v.front, v.side) - 90.0) <= cfg.orthogonal_tol_deg
    assert v.front.name == "contact_front" and v.side.name == "contact_side"


def test_selection_is_deterministic(region):
    """Selecting twice from the same input gives identical cameras."""
    a = select_contact_views(region, GLOBAL)
    b = select_contact_views(region, GLOBAL)
    assert np.array_equal(a.front.T_base_cam, b.front.T_base_cam)
    assert np.array_equal(a.side.T_base_cam, b.side.T_base_cam)


def test_selected_views_look_at_the_region(region):
    """Region and gripper points project inside both selected images."""
    v = select_contact_views(region, GLOBAL)
    for cam in (v.front, v.side):
        uv, z = cam.project(np.concatenate([region.points, region.gripper]))
        assert (z > 0).all() and cam.in_image(uv).mean() > 0.95


def test_an_obstacle_moves_the_selection_away(region):
    """A wall in front of the chosen front view makes the selection avoid that direction."""
    v = select_contact_views(region, GLOBAL)
    d = v.front.position - region.center
    d[2] = 0.0
    d /= np.linalg.norm(d)
    side = np.cross([0, 0, 1.0], d)
    wall_c = region.center + 0.15 * d + [0, 0, 0.05]
    grid = np.stack(np.meshgrid(np.arange(-0.2, 0.2, 0.008), np.arange(-0.15, 0.25, 0.008)), -1).reshape(-1, 2)
    wall = wall_c + grid[:, :1] * side + grid[:, 1:] * np.array([0, 0, 1.0])
    blocked = InteractionRegion(
        region.center, region.radius, region.points, region.gripper, np.concatenate([region.occluders, wall])
    )
    w = select_contact_views(blocked, GLOBAL)
    for cam in (w.front, w.side):
        h = cam.position - region.center
        h[2] = 0.0
        assert h @ d / np.linalg.norm(h) < 0.9  # no longer looking from behind the wall


def test_small_scene_change_moves_views_only_slightly():
    """With the previous views given, a 5 mm shift of the scene barely moves the selection."""
    r0 = interaction_region(scene_cloud(), TCP)
    v0 = select_contact_views(r0, GLOBAL)
    c = scene_cloud(TCP + [0.005, 0.003, 0.0])
    r1 = interaction_region(PointCloud(c.points + [0.0, 0.0, 0.0], c.colors, c.labels), TCP + [0.005, 0.003, 0.0])
    v1 = select_contact_views(r1, GLOBAL, previous=v0)
    assert stability_penalty(v1.front, v0.front) < 0.1
    assert stability_penalty(v1.side, v0.side) < 0.1


def test_stability_term_keeps_previous_views():
    """A strong stability weight keeps an arbitrary previous pair's directions."""
    r = interaction_region(scene_cloud(), TCP)
    cands = candidate_views(r, ContactViewConfig())
    by_az = {int(a): c for a, e, c in cands if e == 40.0}
    prev = select_contact_views(r, GLOBAL)
    prev.front, prev.side = by_az[135], by_az[225]
    v = select_contact_views(r, GLOBAL, previous=prev, config=ContactViewConfig(lambda_stab=50.0))
    assert stability_penalty(v.front, prev.front) < 0.05 and stability_penalty(v.side, prev.side) < 0.05


def test_bad_config_and_empty_region_are_refused():
    """Invalid weights and an empty region give clear errors."""
    with pytest.raises(ValueError, match=r"eq\. 2 weights must be non-negative"):
        ContactViewConfig(lambda_red=-1.0)
    empty = InteractionRegion(np.zeros(3), 0.05, np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(ViewSelectionError, match=r"the interaction region is empty"):
        select_contact_views(empty)
