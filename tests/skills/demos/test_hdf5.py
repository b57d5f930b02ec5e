"""LIBERO / robomimic HDF5 demonstrations, read from a small file the test writes in that layout."""

import h5py
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.skills.demo_files import CLOSE_AT, OPEN_AT, T, libero_file
from waa.skills.demos import DemoError, axis_angle_to_quat, read_demonstrations, read_hdf5
from waa.skills.segment import detect_events


def test_axis_angle_to_quaternion():
    """A rotation vector converts to the quaternion of the same rotation."""
    v = np.array([0.1, -0.4, 0.3])
    q = axis_angle_to_quat(v)
    assert np.allclose(Rotation.from_quat(q).as_rotvec(), v)
    assert axis_angle_to_quat(np.zeros((5, 3))).shape == (5, 4)


def test_reads_every_demo_with_quaternions_and_gripper(tmp_path):
    """Each demo_* becomes a demonstration; orientation becomes xyzw, fingers an opening, actions a command."""
    path = libero_file(tmp_path / "stove_demo.hdf5")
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
    demo = read_demonstrations(libero_file(tmp_path / "d.hdf5", n_demos=1))[0]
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
    path = libero_file(tmp_path / "bad.hdf5", n_demos=1)
    with h5py.File(path, "a") as h:
        del h["data/demo_0/obs/ee_pos"]
        h["data/demo_0/obs/ee_pos"] = np.zeros((T - 1, 3))
    with pytest.raises(DemoError, match="has 39 rows but actions has 40"):
        read_hdf5(path)
    with pytest.raises(DemoError, match="no camera 'frontview'"):
        read_hdf5(libero_file(tmp_path / "c.hdf5", 1), camera="frontview")
