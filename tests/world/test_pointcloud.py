"""Tests for point-cloud fusion and PLY output."""

import numpy as np
import pytest

from waa.world.pointcloud import first_per_key, fuse_frames, read_ply, voxel_indices, voxel_keys


@pytest.fixture(scope="module")
def world(lift_world):
    return lift_world


def test_fused_cloud_lies_on_scene_surfaces(world):
    """Fused points near the cube match the cube's box, and table points lie on the table plane."""
    cloud = world.scene_point_cloud(size=128)
    assert cloud.labels is None  # no privileged labels from the plain call
    c = world.workspace_center()
    near_table = np.abs(cloud.points[:, 2] - c[2]) < 0.003
    assert near_table.sum() > 1000
    box = world.privileged("test").object_aabb("cube")
    inside = np.all((cloud.points > box[0] - 0.002) & (cloud.points < box[1] + 0.002), axis=1)
    assert inside.sum() > 20
    top = cloud.points[inside, 2].max()
    assert top == pytest.approx(box[1, 2], abs=0.004)


def test_labels_only_through_privileged_call(world):
    """Per-point labels come from the privileged oracle, and the access is recorded."""
    world.privileged_uses.clear()
    o = world.privileged("test: labelled cloud")
    cams = world.fusion_cameras(96)
    cloud = o.labelled_point_cloud(cams)
    assert "test: labelled cloud" in world.privileged_uses
    names = cloud.label_names
    cube = names.index("cube")
    box = o.object_aabb("cube")
    pts = cloud.points[cloud.labels == cube]
    assert len(pts) > 10
    assert np.all(np.all((pts > box[0] - 0.005) & (pts < box[1] + 0.005), axis=1))


def test_ply_round_trip(world, tmp_path):
    """A written PLY reads back with the same points and colours."""
    cloud = world.scene_point_cloud(size=64)
    back = read_ply(cloud.write_ply(tmp_path / "c.ply"))
    np.testing.assert_allclose(back.points, cloud.points, atol=1e-6)
    np.testing.assert_array_equal(back.colors, cloud.colors)


def test_voxel_dedup_keeps_one_point_per_voxel():
    """Voxel de-duplication keeps exactly one point per occupied voxel."""
    pts = np.array([[0.001, 0, 0], [0.002, 0, 0], [0.011, 0, 0], [0.0, 0.0, 0.5]])
    assert list(voxel_indices(pts, 0.01)) == [0, 2, 3]


def test_voxel_keys_deduplicate_in_parts_as_at_once():
    """Keeping the first point per voxel in each part, then across the parts, keeps the points
    that :func:`voxel_indices` keeps of all at once, in the same order."""
    rng = np.random.default_rng(0)
    pts = rng.uniform([-0.3, -0.3, 0.0], [0.3, 0.3, 0.2], size=(6000, 3))
    origin = np.array([-0.31, -0.31, -0.01])
    kept = []
    for part in np.array_split(pts, 3):
        keys = voxel_keys(part, 0.02, origin)
        kept.append((part[first_per_key(keys)], keys[first_per_key(keys)]))
    merged = np.concatenate([p for p, _ in kept])[first_per_key(np.concatenate([k for _, k in kept]))]
    expected = pts[voxel_indices(pts, 0.02)]
    assert len(expected) < len(pts) and np.array_equal(merged, expected)


def test_voxel_keys_refuse_points_below_their_origin():
    """A point below the origin would share keys with others: refused."""
    with pytest.raises(ValueError, match="outside"):
        voxel_keys(np.array([[0.0, 0.0, -0.1]]), 0.01, np.zeros(3))


def test_fuse_crops_to_bounds(world):
    """Cropping bounds drop every point outside them."""
    frame = world.render(world.camera("agentview", 64, 64))
    c = world.workspace_center()
    bounds = np.stack([c - 0.1, c + 0.1])
    cloud, _ = fuse_frames([frame], voxel=None, bounds=bounds)
    assert len(cloud) > 0
    assert np.all((cloud.points >= bounds[0]) & (cloud.points <= bounds[1]))
