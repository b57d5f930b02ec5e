"""Tests of the held-object segmentation and point labels."""

import numpy as np

from waa.perception.sources.labels import LABEL_NAMES, PointLabel, held_object_mask

PADS = np.array([[0.5, -0.02, 0.1], [0.5, 0.02, 0.1]])


def _blob(center, n=200, spread=0.01, seed=0):
    rng = np.random.default_rng(seed)
    return np.asarray(center) + rng.uniform(-spread, spread, size=(n, 3))


def test_label_names_match_enum():
    """LABEL_NAMES is indexed by the PointLabel values."""
    assert [LABEL_NAMES[int(v)] for v in (PointLabel.SCENE, PointLabel.ROBOT, PointLabel.HELD)] == [
        "scene",
        "robot",
        "held",
    ]


def test_object_between_closed_pads_is_held_and_grown():
    """Points between closed pads and the object connected to them are held; a far object is not."""
    obj = np.concatenate([_blob([0.5, 0.0, 0.1]), _blob([0.5, 0.0, 0.085], seed=1)])  # grasped part + body below
    far = _blob([0.8, 0.3, 0.05], seed=2)
    pts = np.concatenate([obj, far])
    held = held_object_mask(pts, np.ones(len(pts), bool), PADS, closed=True)
    assert held[: len(obj)].mean() > 0.95
    assert not held[len(obj) :].any()


def test_open_or_empty_gripper_holds_nothing():
    """An open gripper, or closed pads touching each other, hold nothing."""
    pts = _blob([0.5, 0.0, 0.1])
    free = np.ones(len(pts), bool)
    assert not held_object_mask(pts, free, PADS, closed=False).any()
    touching = np.array([[0.5, -0.001, 0.1], [0.5, 0.001, 0.1]])
    assert not held_object_mask(pts, free, touching, closed=True).any()


def test_robot_points_are_never_held():
    """Points excluded by the free mask (the robot) stay out of the held object."""
    pts = _blob([0.5, 0.0, 0.1])
    free = np.zeros(len(pts), bool)
    assert not held_object_mask(pts, free, PADS, closed=True).any()
