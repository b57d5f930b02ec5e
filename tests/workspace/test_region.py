"""Tests of the interaction region."""

import numpy as np

from tests.workspace.synthetic import TCP, box_points, scene_cloud
from waa.perception.sources.labels import PointLabel
from waa.workspace.region import interaction_region


def test_region_below_the_gripper_is_the_object_top():
    """Without a target the region is the top surface right below the gripper."""
    r = interaction_region(scene_cloud(), TCP)
    assert len(r.points) > 20 and np.allclose(r.points[:, 2], 0.06, atol=0.031)
    assert np.all(np.linalg.norm(r.points[:, :2] - TCP[:2], axis=1) < 0.05)
    obj_box = box_points([TCP[0], TCP[1], 0.03], [0.025, 0.025, 0.03])
    assert r.points[:, 2].max() <= obj_box[:, 2].max() + 1e-9


def test_located_target_and_gripper_parts():
    """With a target point the region is the scene around it; the gripper part is robot points near the TCP."""
    cloud = scene_cloud()
    target = np.array([TCP[0] + 0.2, TCP[1], 0.0])
    r = interaction_region(cloud, TCP, target=target)
    assert np.all(np.linalg.norm(r.points - target, axis=1) < 0.05)
    robot = cloud.points[cloud.labels == int(PointLabel.ROBOT)]
    assert len(r.gripper) > 50 and np.isin(r.gripper.view("f8,f8,f8"), robot.view("f8,f8,f8")).all()
    assert r.radius >= np.linalg.norm(target - r.center) - 1e-9


def test_occluders_exclude_region_and_gripper():
    """Occluders never contain region or gripper points."""
    r = interaction_region(scene_cloud(), TCP)
    near = lambda a, b: (np.linalg.norm(a[:, None] - b[None], axis=2) < 1e-9).any(axis=1)  # noqa: E731
    assert not near(r.occluders, r.points).any() and not near(r.occluders, r.gripper).any()
