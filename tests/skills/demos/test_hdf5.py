"""LIBERO / robomimic HDF5 demonstrations, read from a small file the test writes in that layout."""

import json

import h5py
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.skills.demos import DemoError, axis_angle_to_quat, read_demonstrations, read_hdf5
from waa.skills.segment import detect_events

T = 40
CLOSE_AT, OPEN_AT = 12, 30  # first timestep with the gripper commanded closed / open again


def _libero_file(path, n_demos=2):
    rng = np.random.default_rng(0)
    with h5py.File(path, "w") as h:
        data = h.create_group("data")
        data.attrs["problem_info"] = json.dumps({"language_instruction": "turn on the stove"})
        for d in range(n_demos):
            g = data.create_group(f"demo_{d}")
            act = np.zeros((T, 7))
            act[:, -1] = -1.0
            act[CLOSE_AT:OPEN_AT, -1] = 1.0
            g["actions"] = act
            obs = g.create_group("obs")
            pos = np.zeros((T, 3)) + [0.4, 0.0, 0.2]
            pos[OPEN_AT - 10 : OPEN_AT, 2] += np.linspace(0.0, 0.1, 10)  # a lift while closed
            obs["ee_pos"] = pos
            obs["ee_ori"] = rng.normal(size=(T, 3)) * 0.5
            fingers = np.where(act[:, -1:] > 0, 0.01, 0.04)
            obs["gripper_states"] = np.concatenate([fingers, -fingers], axis=1)
            img = np.zeros((T, 8, 8, 3), np.uint8)
            img[:, 0, :, 0] = 255  # top row red as stored
            obs["agentview_rgb"] = img
            obs["eye_in_hand_rgb"] = img
    return path


def test_axis_angle_to_quaternion():
    """A rotation vector converts to the quaternion of the same rotation."""
    v = np.array([0.1, -0.4, 0.3])
    q = axis_angle_to_quat(v)
    assert np.allclose(Rotation.from_quat(q).as_rotvec(), v)
    assert axis_angle_to_quat(np.zeros((5, 3))).shape == (5, 4)


def test_reads_every_demo_with_quaternions_and_gripper(tmp_path):
    """Each demo_* becomes a demonstration; orientation becomes xyzw, fingers an opening, actions a command."""
    path = _libero_file(tmp_path / "stove_demo.hdf5")
    demos = read_hdf5(path)
    assert [d.name for d in demos] == ["stove_demo.hdf5#demo_0", "stove_demo.hdf5#demo_1"]
    d = demos[0]
    assert d.instruction == "turn on the stove" and len(d.frames) == T and d.source == "hdf5"
    with h5py.File(path) as h:
        ori = h["data/demo_0/obs/ee_ori"][5]
    assert np.allclose(Rotation.from_quat(d.frame(5).ee_quat_xyzw).as_rotvec(), ori, atol=1e-5)
    assert d.frame(CLOSE_AT).gripper_closed and not d.frame(CLOSE_AT - 1).gripper_closed
    assert d.frame(0).gripper_opening == pytest.approx(0.08)
    img = d.load_image(3)
    assert img.shape == (8, 8, 3) and img[-1, 0, 0] == 255, "robosuite images are stored upside down"


def test_segments_gripper_and_held_motion_without_privileged(tmp_path):
    """Close and open are found at the commanded timesteps; the lift while closed is held motion, none privileged."""
    demo = read_demonstrations(_libero_file(tmp_path / "d.hdf5", n_demos=1))[0]
    events = detect_events(demo)
    kinds = {e.kind: e for e in events}
    assert kinds["gripper_close"].after == CLOSE_AT and kinds["gripper_open"].after == OPEN_AT
    assert "closed on something" in kinds["gripper_close"].detail
    assert OPEN_AT - 10 <= kinds["held_motion_start"].after < OPEN_AT
    assert not any(e.privileged for e in events)


def test_wrong_layout_is_refused(tmp_path):
    """A file without data/demo_* groups or with mismatched rows names the problem."""
    with h5py.File(tmp_path / "empty.hdf5", "w") as h:
        h.create_group("data")
    with pytest.raises(DemoError, match="no demo_"):
        read_hdf5(tmp_path / "empty.hdf5")
    path = _libero_file(tmp_path / "bad.hdf5", n_demos=1)
    with h5py.File(path, "a") as h:
        del h["data/demo_0/obs/ee_pos"]
        h["data/demo_0/obs/ee_pos"] = np.zeros((T - 1, 3))
    with pytest.raises(DemoError, match="has 39 rows but actions has 40"):
        read_hdf5(path)
    with pytest.raises(DemoError, match="no camera 'frontview'"):
        read_hdf5(_libero_file(tmp_path / "c.hdf5", 1), camera="frontview")
