"""What the roles are shown of a demonstration: segment text with hand rotation, key frames, vocabulary."""

import numpy as np
from scipy.spatial.transform import Rotation

from tests.skills.demo_files import CLOSE_AT, libero_file
from waa.skills.demos import read_hdf5
from waa.skills.evolution.evidence import key_frames, relative_rotation, segment_text, vocabulary
from waa.skills.segment import segment


def _pose(rotvec):
    return {"position": [0, 0, 0], "quat_xyzw": list(Rotation.from_rotvec(rotvec).as_quat())}


def test_relative_rotation_names_the_turning_direction():
    """A 30 degree turn about the tool's z axis reads as such; its opposite flips the axis; no turn is silent."""
    a = _pose([0.3, 0.0, 0.0])
    b_world = Rotation.from_rotvec([0.3, 0.0, 0.0]) * Rotation.from_rotvec([0, 0, np.radians(30)])
    b = {"position": [0, 0, 0], "quat_xyzw": list(b_world.as_quat())}
    assert (
        relative_rotation(a, b)
        == "turned 30 deg about the tool-frame axis [0.000, 0.000, 1.000] (+z = approach direction)"
    )
    assert "[0.000, 0.000, -1.000]" in relative_rotation(b, a)
    assert relative_rotation(a, a) is None and relative_rotation(None, b) is None


def test_key_frames_around_state_changes(tmp_path):
    """Frames around each state change come first and the number is bounded."""
    demo = read_hdf5(libero_file(tmp_path / "d.hdf5", n_demos=1))[0]
    segs = segment(demo)
    frames = key_frames(demo, segs, 3)
    assert len(frames) == 3 and {CLOSE_AT - 1, CLOSE_AT} <= set(frames)
    assert "gripper_close between frames" in segment_text(segs)


def test_vocabulary_lists_the_tools():
    """The action vocabulary names every main-agent tool with its class."""
    v = vocabulary()
    assert "close_gripper() [execution]" in v and "detect_region(" in v
